#include "features/bow.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>

#include "unit/core/test_util.h"

namespace rmx::features {
namespace {

Image Checker(int cell, int size = 32) {
  Image img{cv::Mat(size, size, CV_8UC3), cv::Mat(size, size, CV_8UC1, cv::Scalar(255))};
  for (int y = 0; y < size; y++)
    for (int x = 0; x < size; x++) {
      const uint8_t v = ((x / cell + y / cell) % 2) ? 255 : 0;
      img.bgr.at<cv::Vec3b>(y, x) = {v, v, v};
    }
  return img;
}

TEST(DenseSift, GridInsideTheMask) {
  SiftOptions o;  // 32×32 upscaled to 64×64, step 8, size 16: centres 8..56 -> 7×7 = 49 points
  auto d = DenseSift(Checker(4), o);
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d->rows, 49);
  EXPECT_EQ(d->cols, 128);
  Image none = Checker(4);
  none.mask.setTo(0);
  auto e = DenseSift(none, o);
  ASSERT_TRUE(e.ok());
  EXPECT_EQ(e->rows, 0);
}

// Two well-separated blobs of descriptors: a 2-word vocabulary puts each blob in its own word.
TEST(Vocabulary, SeparatesClustersAndEncodesHistograms) {
  std::mt19937 rng(3);
  std::normal_distribution<float> n(0, 0.1f);
  cv::Mat d(200, 4, CV_32F);
  for (int i = 0; i < 200; i++)
    for (int j = 0; j < 4; j++) d.at<float>(i, j) = (i < 100 ? 0.0f : 10.0f) + n(rng);
  auto v = Vocabulary::Train(d, 2, 7);
  ASSERT_TRUE(v.ok()) << v.status().ToString();
  EXPECT_EQ(v->size(), 2);
  // 30 rows from the first blob and 10 from the second: histogram {0.75, 0.25} in some word order.
  cv::Mat q;
  cv::vconcat(d.rowRange(0, 30), d.rowRange(100, 110), q);
  auto h = v->Encode(q);
  ASSERT_EQ(h.size(), 2u);
  EXPECT_DOUBLE_EQ(std::max(h[0], h[1]), 0.75);
  EXPECT_DOUBLE_EQ(std::min(h[0], h[1]), 0.25);
  EXPECT_EQ(v->Encode(cv::Mat(0, 4, CV_32F)), std::vector<double>({0, 0}));
}

TEST(Vocabulary, RoundTripThroughCentresEncodesTheSame) {
  cv::Mat all;
  for (int cell : {2, 4, 8}) {
    auto d = DenseSift(Checker(cell), SiftOptions{});
    ASSERT_TRUE(d.ok());
    all.push_back(*d);
  }
  auto v = Vocabulary::Train(all, 10, 1);
  ASSERT_TRUE(v.ok());
  auto back = Vocabulary::FromCentres(v->Centres());
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->Centres(), v->Centres());  // float -> double -> float is exact
  auto q = DenseSift(Checker(3), SiftOptions{});
  ASSERT_TRUE(q.ok());
  EXPECT_EQ(back->Encode(*q), v->Encode(*q));
}

TEST(Vocabulary, RefusesBadInput) {
  EXPECT_TRUE(test::IsError(Vocabulary::Train(cv::Mat(3, 4, CV_32F, cv::Scalar(0)), 5, 1), Code::kInvalidArgument,
                            "at least as many descriptors"));
  EXPECT_TRUE(test::IsError(Vocabulary::FromCentres(Eigen::MatrixXd()), Code::kInvalidArgument, "no centres"));
  Eigen::MatrixXd nan = Eigen::MatrixXd::Zero(2, 2);
  nan(1, 1) = std::nan("");
  EXPECT_TRUE(test::IsError(Vocabulary::FromCentres(nan), Code::kInvalidArgument, "not finite"));
}

}  // namespace
}  // namespace rmx::features
