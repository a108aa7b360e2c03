#include "features/color.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "unit/core/test_util.h"

namespace rmx::features {
namespace {

// A 10×10 image: left half `a`, right half `b` (BGR), mask over the left half only when `mask_left`.
Image Halves(cv::Scalar a, cv::Scalar b, bool mask_left) {
  Image img{cv::Mat(10, 10, CV_8UC3, b), cv::Mat(10, 10, CV_8UC1, cv::Scalar(mask_left ? 0 : 255))};
  img.bgr(cv::Rect(0, 0, 5, 10)).setTo(a);
  if (mask_left) img.mask(cv::Rect(0, 0, 5, 10)).setTo(255);
  return img;
}

TEST(MeanRgb, AveragesOnlyMaskedPixels) {
  // Left half pure red (BGR 0,0,255), right half pure blue: the mask keeps red only.
  auto m = MeanRgb(Halves({0, 0, 255}, {255, 0, 0}, true));
  ASSERT_TRUE(m.ok());
  EXPECT_DOUBLE_EQ((*m)[0], 255);
  EXPECT_DOUBLE_EQ((*m)[1], 0);
  EXPECT_DOUBLE_EQ((*m)[2], 0);
  // Without the mask: half red, half blue = (127.5, 0, 127.5).
  auto all = MeanRgb(Halves({0, 0, 255}, {255, 0, 0}, false));
  ASSERT_TRUE(all.ok());
  EXPECT_DOUBLE_EQ((*all)[0], 127.5);
  EXPECT_DOUBLE_EQ((*all)[2], 127.5);
}

TEST(MeanHsv, KnownHues) {
  // Pure green: H 120°, S 1, V 1 (OpenCV's 256-step hue: 120° = 85.33 steps, rounded to 85 = 119.5°).
  Image green{cv::Mat(4, 4, CV_8UC3, cv::Scalar(0, 255, 0)), cv::Mat(4, 4, CV_8UC1, cv::Scalar(255))};
  auto g = MeanHsv(green);
  ASSERT_TRUE(g.ok());
  EXPECT_NEAR((*g)[0], 120.0, 1.0);
  EXPECT_NEAR((*g)[1], 1.0, 1e-9);
  EXPECT_NEAR((*g)[2], 1.0, 1e-9);
  // Hues 350° and 10° average to 0°, not 180° (circular mean). BGR for 350°: (43, 0, 255); 10°: (0, 43, 255).
  auto r = MeanHsv(Halves({43, 0, 255}, {0, 43, 255}, false));
  ASSERT_TRUE(r.ok());
  const double h = (*r)[0] > 180 ? (*r)[0] - 360 : (*r)[0];
  EXPECT_NEAR(h, 0.0, 1.5);
}

TEST(MeanHsv, GreyHasNoHueAndZeroSaturation) {
  Image grey{cv::Mat(4, 4, CV_8UC3, cv::Scalar(128, 128, 128)), cv::Mat(4, 4, CV_8UC1, cv::Scalar(255))};
  auto g = MeanHsv(grey);
  ASSERT_TRUE(g.ok());
  EXPECT_DOUBLE_EQ((*g)[0], 0);
  EXPECT_DOUBLE_EQ((*g)[1], 0);
  EXPECT_NEAR((*g)[2], 128 / 255.0, 1e-9);
  auto c = MeanHsvCartesian(grey);
  ASSERT_TRUE(c.ok());
  EXPECT_DOUBLE_EQ((*c)[0], 0);
  EXPECT_DOUBLE_EQ((*c)[1], 0);
}

TEST(MeanColour, EmptyMaskIsAnError) {
  Image img{cv::Mat(4, 4, CV_8UC3, cv::Scalar(1, 2, 3)), cv::Mat(4, 4, CV_8UC1, cv::Scalar(0))};
  EXPECT_TRUE(test::IsError(MeanRgb(img), Code::kInvalidArgument, "mask is empty"));
  EXPECT_TRUE(test::IsError(MeanHsv(img), Code::kInvalidArgument, "mask is empty"));
}

}  // namespace
}  // namespace rmx::features
