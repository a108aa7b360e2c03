#include "features/image.h"

#include <gtest/gtest.h>

#include "unit/core/test_util.h"

namespace rmx::features {
namespace {

TEST(ImageRow, RoundTripWithMask) {
  const ImageGeometry g{3, 2, 4};
  Eigen::VectorXd row(g.size());
  for (long i = 0; i < row.size(); i++) row[i] = (i % 4 == 3) ? (i % 8 == 3 ? 255 : 0) : double(i * 7 % 256);
  auto img = RowToImage(row, g);
  ASSERT_TRUE(img.ok());
  // First pixel: R = row[0], G = row[1], B = row[2], stored BGR by OpenCV.
  EXPECT_EQ(img->bgr.at<cv::Vec3b>(0, 0)[2], uint8_t(row[0]));
  EXPECT_EQ(img->bgr.at<cv::Vec3b>(0, 0)[0], uint8_t(row[2]));
  EXPECT_EQ(img->mask.at<uint8_t>(0, 0), 255);
  EXPECT_EQ(img->mask.at<uint8_t>(0, 1), 0);
  EXPECT_EQ(ImageToRow(*img, g), row);
}

TEST(ImageRow, RefusesWrongSizeAndNaN) {
  const ImageGeometry g{2, 2, 3};
  EXPECT_TRUE(test::IsError(RowToImage(Eigen::VectorXd::Zero(11), g), Code::kInvalidArgument, "geometry needs 12"));
  Eigen::VectorXd nan = Eigen::VectorXd::Zero(12);
  nan[3] = std::nan("");
  EXPECT_TRUE(test::IsError(RowToImage(nan, g), Code::kInvalidArgument, "NaN"));
  EXPECT_EQ(PixelNames(g).size(), 12u);
  EXPECT_EQ(PixelNames(g)[11], "px11");
}

}  // namespace
}  // namespace rmx::features
