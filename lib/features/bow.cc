#include "features/bow.h"

#include <algorithm>
#include <numeric>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

namespace rmx::features {

Result<cv::Mat> DenseSift(const Image& image, const SiftOptions& o) {
  try {
    cv::Mat gray, mask;
    cv::cvtColor(image.bgr, gray, cv::COLOR_BGR2GRAY);
    mask = image.mask;
    const int side = std::min(gray.rows, gray.cols);
    if (side < o.min_side) {
      const double f = double(o.min_side) / side;
      cv::resize(gray, gray, cv::Size(), f, f, cv::INTER_LINEAR);
      cv::resize(mask, mask, gray.size(), 0, 0, cv::INTER_NEAREST);
    }
    std::vector<cv::KeyPoint> kps;
    const int margin = int(o.size / 2);
    for (int y = margin; y + margin <= gray.rows; y += o.step)
      for (int x = margin; x + margin <= gray.cols; x += o.step)
        if (mask.at<uint8_t>(std::min(y, mask.rows - 1), std::min(x, mask.cols - 1)))
          kps.emplace_back(float(x), float(y), o.size);
    cv::Mat desc;
    if (kps.empty()) return cv::Mat(0, 128, CV_32F);
    static thread_local cv::Ptr<cv::SIFT> sift = cv::SIFT::create();
    sift->compute(gray, kps, desc);
    if (desc.empty()) return cv::Mat(0, 128, CV_32F);
    return desc;
  } catch (const cv::Exception& e) {
    return Status::Internal(std::string("SIFT: ") + e.what());
  }
}

Result<Vocabulary> Vocabulary::Train(const cv::Mat& descriptors, int k, uint64_t seed, int max_samples, int iterations) {
  if (k < 1) return Status::InvalidArgument("vocabulary size must be at least 1");
  if (descriptors.rows < k)
    return Status::InvalidArgument("vocabulary of " + std::to_string(k) + " words needs at least as many descriptors, got " +
                                   std::to_string(descriptors.rows));
  cv::Mat sample = descriptors;
  if (descriptors.rows > max_samples) {
    std::vector<int> idx(size_t(descriptors.rows));
    std::iota(idx.begin(), idx.end(), 0);
    std::mt19937_64 rng(seed);
    std::shuffle(idx.begin(), idx.end(), rng);
    sample = cv::Mat(max_samples, descriptors.cols, CV_32F);
    for (int i = 0; i < max_samples; i++) descriptors.row(idx[size_t(i)]).copyTo(sample.row(i));
  }
  try {
    cv::setRNGSeed(int(seed & 0x7fffffff));
    cv::Mat labels;
    Vocabulary v;
    cv::kmeans(sample, k, labels, cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, iterations, 1e-3),
               /*attempts=*/1, cv::KMEANS_PP_CENTERS, v.centres_);
    return v;
  } catch (const cv::Exception& e) {
    return Status::Internal(std::string("k-means: ") + e.what());
  }
}

Result<Vocabulary> Vocabulary::FromCentres(const Eigen::MatrixXd& c) {
  if (c.rows() == 0 || c.cols() == 0) return Status::InvalidArgument("vocabulary: no centres");
  if (!c.allFinite()) return Status::InvalidArgument("vocabulary: centres are not finite");
  Vocabulary v;
  v.centres_ = cv::Mat(int(c.rows()), int(c.cols()), CV_32F);
  for (int i = 0; i < v.centres_.rows; i++)
    for (int j = 0; j < v.centres_.cols; j++) v.centres_.at<float>(i, j) = float(c(i, j));
  return v;
}

Eigen::MatrixXd Vocabulary::Centres() const {
  Eigen::MatrixXd c(centres_.rows, centres_.cols);
  for (int i = 0; i < centres_.rows; i++)
    for (int j = 0; j < centres_.cols; j++) c(i, j) = centres_.at<float>(i, j);
  return c;
}

std::vector<double> Vocabulary::Encode(const cv::Mat& descriptors) const {
  std::vector<double> h(size_t(centres_.rows), 0.0);
  if (descriptors.empty() || centres_.empty()) return h;
  cv::BFMatcher matcher(cv::NORM_L2);
  std::vector<cv::DMatch> matches;
  matcher.match(descriptors, centres_, matches);
  for (const auto& m : matches) h[size_t(m.trainIdx)] += 1.0;
  for (double& v : h) v /= double(matches.size());
  return h;
}

}  // namespace rmx::features
