// Images as rows of a core::Dataset: a fixed geometry (width × height × channels), pixels in
// row-major order, channels R, G, B, and optionally a fourth channel that is the object mask
// (0 = background, > 0 = object). Values are 0..255. Free functions, thread-safe.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/status.h"

namespace rmx::features {

struct ImageGeometry {
  int width = 0;
  int height = 0;
  int channels = 3;  // 1 gray, 3 RGB, 4 RGB + mask
  long size() const { return long(width) * height * channels; }
  bool has_mask() const { return channels == 4; }
};

// Dimension names of an image domain: "px0" … "px<size-1>" (core::ImageDomainDimensions).
std::vector<std::string> PixelNames(const ImageGeometry& g);

// An image as the learners see it: 8-bit BGR (OpenCV's order) and an 8-bit mask (all 255 when the
// geometry has no mask channel).
struct Image {
  cv::Mat bgr;   // CV_8UC3
  cv::Mat mask;  // CV_8UC1, same size
};

// kInvalidArgument when `row` does not hold g.size() values.
Result<Image> RowToImage(const Eigen::Ref<const Eigen::VectorXd>& row, const ImageGeometry& g);
// The inverse of RowToImage (a gray geometry keeps the mean of B, G, R).
Eigen::VectorXd ImageToRow(const Image& image, const ImageGeometry& g);

}  // namespace rmx::features
