#include "features/gabor.h"

#include <opencv2/imgproc.hpp>

namespace rmx::features {

GaborBank::GaborBank(const GaborBankOptions& o) {
  for (double lambda : o.wavelengths)
    for (double theta : o.orientations) {
      cv::Mat k = cv::getGaborKernel(cv::Size(o.kernel_size, o.kernel_size), o.sigma, theta, lambda, o.gamma,
                                     /*psi=*/0, CV_32F);
      // The cosine kernel has a DC part that answers plain brightness; without it, a flat region
      // answers 0 and the bank measures texture only.
      k -= cv::mean(k)[0];
      kernels_.push_back(k);
    }
}

Result<std::vector<double>> GaborBank::Features(const Image& image) const {
  if (cv::countNonZero(image.mask) == 0) return Status::InvalidArgument("gabor: the mask is empty");
  cv::Mat gray, f;
  cv::cvtColor(image.bgr, gray, cv::COLOR_BGR2GRAY);
  gray.convertTo(f, CV_32F, 1.0 / 255.0);
  std::vector<double> out;
  out.reserve(2 * kernels_.size());
  for (const cv::Mat& k : kernels_) {
    cv::Mat r;
    cv::filter2D(f, r, CV_32F, k, cv::Point(-1, -1), 0, cv::BORDER_REFLECT);
    r = cv::abs(r);
    cv::Scalar mean, std;
    cv::meanStdDev(r, mean, std, image.mask);
    out.push_back(mean[0]);
    out.push_back(std[0]);
  }
  return out;
}

}  // namespace rmx::features
