// Gabor texture: the mean and standard deviation of the response of a small bank of Gabor filters
// (cv::getGaborKernel, made zero-mean) over the masked pixels of the grey image. Thread-safe.
#pragma once

#include <vector>

#include "core/status.h"
#include "features/image.h"

namespace rmx::features {

struct GaborBankOptions {
  int kernel_size = 9;
  double sigma = 2.0;
  std::vector<double> wavelengths = {4.0, 8.0};                      // lambda, pixels
  std::vector<double> orientations = {0, M_PI / 4, M_PI / 2, 3 * M_PI / 4};  // theta, radians
  double gamma = 0.5;                                                 // aspect ratio
};

class GaborBank {
 public:
  explicit GaborBank(const GaborBankOptions& options = {});
  // 2 × kernels() values: (mean, std) of |response| per kernel, in bank order (wavelength-major).
  // kInvalidArgument for an empty mask.
  Result<std::vector<double>> Features(const Image& image) const;
  size_t kernels() const { return kernels_.size(); }

 private:
  std::vector<cv::Mat> kernels_;
};

}  // namespace rmx::features
