#include "features/gabor.h"

#include <gtest/gtest.h>

#include "unit/core/test_util.h"

namespace rmx::features {
namespace {

Image Stripes(bool vertical, int period) {
  Image img{cv::Mat(32, 32, CV_8UC3), cv::Mat(32, 32, CV_8UC1, cv::Scalar(255))};
  for (int y = 0; y < 32; y++)
    for (int x = 0; x < 32; x++) {
      const int t = vertical ? x : y;
      const uint8_t v = (t % period) < period / 2 ? 255 : 0;
      img.bgr.at<cv::Vec3b>(y, x) = {v, v, v};
    }
  return img;
}

TEST(Gabor, FlatImageHasNoTexture) {
  GaborBank bank;
  Image flat{cv::Mat(16, 16, CV_8UC3, cv::Scalar(100, 100, 100)), cv::Mat(16, 16, CV_8UC1, cv::Scalar(255))};
  auto f = bank.Features(flat);
  ASSERT_TRUE(f.ok());
  ASSERT_EQ(f->size(), 2 * bank.kernels());
  // The kernels are zero-mean: a flat image answers 0 everywhere (mean and std).
  for (size_t k = 0; k < f->size(); k++) EXPECT_NEAR((*f)[k], 0.0, 1e-5) << k;
}

TEST(Gabor, OrientationOfStripesIsFound) {
  // Bank order: wavelength-major, orientations {0, 45°, 90°, 135°}. theta = 0 has its wave along x: it
  // answers vertical stripes (varying in x) strongly and horizontal ones weakly; theta = 90° the reverse.
  GaborBankOptions o;
  o.wavelengths = {8.0};
  GaborBank bank(o);
  auto v = bank.Features(Stripes(true, 8));
  auto h = bank.Features(Stripes(false, 8));
  ASSERT_TRUE(v.ok() && h.ok());
  EXPECT_GT((*v)[0], 3 * (*v)[4]);  // mean |response|, theta 0 vs theta 90°
  EXPECT_GT((*h)[4], 3 * (*h)[0]);
}

TEST(Gabor, EmptyMaskIsAnError) {
  Image img{cv::Mat(8, 8, CV_8UC3, cv::Scalar(1, 2, 3)), cv::Mat(8, 8, CV_8UC1, cv::Scalar(0))};
  EXPECT_TRUE(test::IsError(GaborBank().Features(img), Code::kInvalidArgument, "mask is empty"));
}

}  // namespace
}  // namespace rmx::features
