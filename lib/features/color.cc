#include "features/color.h"

#include <cmath>
#include <opencv2/imgproc.hpp>

namespace rmx::features {

Result<std::array<double, 3>> MeanRgb(const Image& image) {
  if (cv::countNonZero(image.mask) == 0) return Status::InvalidArgument("mean colour: the mask is empty");
  const cv::Scalar m = cv::mean(image.bgr, image.mask);
  return std::array<double, 3>{m[2], m[1], m[0]};
}

namespace {

struct HsvSums {
  double c = 0, s = 0, sat = 0, val = 0, weight = 0;
  long n = 0;
};

HsvSums SumHsv(const Image& image) {
  cv::Mat hsv;
  cv::cvtColor(image.bgr, hsv, cv::COLOR_BGR2HSV_FULL);  // H 0..255 = 0..360°, S, V 0..255
  HsvSums t;
  for (int y = 0; y < hsv.rows; y++)
    for (int x = 0; x < hsv.cols; x++) {
      if (!image.mask.at<uint8_t>(y, x)) continue;
      const cv::Vec3b p = hsv.at<cv::Vec3b>(y, x);
      const double h = p[0] * (2 * M_PI / 256.0), s = p[1] / 255.0;
      t.c += s * std::cos(h);
      t.s += s * std::sin(h);
      t.sat += s;
      t.val += p[2] / 255.0;
      t.n++;
    }
  return t;
}

}  // namespace

Result<std::array<double, 3>> MeanHsv(const Image& image) {
  if (cv::countNonZero(image.mask) == 0) return Status::InvalidArgument("mean colour: the mask is empty");
  const HsvSums t = SumHsv(image);
  double h = std::atan2(t.s, t.c) * 180.0 / M_PI;
  if (h < 0) h += 360.0;
  if (t.sat == 0) h = 0;  // no chromatic pixel: hue is undefined, report 0
  return std::array<double, 3>{h, t.sat / double(t.n), t.val / double(t.n)};
}

Result<std::array<double, 3>> MeanHsvCartesian(const Image& image) {
  if (cv::countNonZero(image.mask) == 0) return Status::InvalidArgument("mean colour: the mask is empty");
  const HsvSums t = SumHsv(image);
  return std::array<double, 3>{t.c / double(t.n), t.s / double(t.n), t.val / double(t.n)};
}

}  // namespace rmx::features
