// SIFT descriptors and a bag of visual words (Potnis 2018 §4.3: SIFT + k-means vocabulary, k = 500,
// then a linear SVM over the word histograms). Descriptors are computed on a dense grid of keypoints
// over the masked object: small images (20×20 digits, 32×32 objects) give the SIFT detector too few
// keypoints to describe every image. Thread-safe once built.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/status.h"
#include "features/image.h"

namespace rmx::features {

struct SiftOptions {
  int min_side = 64;   // the grey image is upscaled until its shorter side is at least this
  int step = 8;        // grid step in (upscaled) pixels
  float size = 16.0f;  // keypoint diameter
};

// One 128-value SIFT descriptor per grid keypoint inside the mask (CV_32F rows). An image whose mask
// covers no grid point yields 0 rows. kInternal when OpenCV fails (the message names its reason).
Result<cv::Mat> DenseSift(const Image& image, const SiftOptions& options);

class Vocabulary {
 public:
  Vocabulary() = default;
  // k-means (cv::kmeans, k-means++ seeding from `seed`) over the rows of `descriptors` (CV_32F),
  // using at most `max_samples` rows chosen at random. kInvalidArgument when there are fewer rows
  // than k or k < 1.
  static Result<Vocabulary> Train(const cv::Mat& descriptors, int k, uint64_t seed, int max_samples = 20000,
                                  int iterations = 20);
  // From stored centres (k × dims, one word per row); kInvalidArgument when empty or not finite.
  static Result<Vocabulary> FromCentres(const Eigen::MatrixXd& centres);
  Eigen::MatrixXd Centres() const;

  int size() const { return centres_.rows; }
  // Normalised histogram (sums to 1; all zeros for no descriptor) of nearest words.
  std::vector<double> Encode(const cv::Mat& descriptors) const;

 private:
  cv::Mat centres_;  // CV_32F, k × dims
};

}  // namespace rmx::features
