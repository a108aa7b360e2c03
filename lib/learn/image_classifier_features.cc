// How an image becomes a feature vector: the extractors of a spec, a robot's camera, the vocabulary.
#include <algorithm>
#include <cmath>

#include "features/color.h"
#include "features/gabor.h"
#include "learn/image_classifier_state.h"

namespace rmx::learn::image_classifier {
namespace {

using Eigen::VectorXd;
using State = ImageClassifierState;

const char* const kExtractors[] = {"mean-rgb", "mean-hsv", "gabor", "sift-bow"};

std::vector<std::string> SplitSpec(const std::string& spec) {
  std::vector<std::string> out;
  size_t start = 0;
  while (true) {
    const size_t plus = spec.find('+', start);
    out.push_back(spec.substr(start, plus == std::string::npos ? std::string::npos : plus - start));
    if (plus == std::string::npos) break;
    start = plus + 1;
  }
  return out;
}

// The seed of an image's camera noise: its pixels, so that the same scene is sensed the same way
// every time this robot sees it.
uint64_t ImageSeed(const Eigen::Ref<const VectorXd>& row, uint64_t seed) {
  uint64_t h = seed * 0x9e3779b97f4a7c15ULL + 1;
  for (long i = 0; i < row.size(); i++) h = (h ^ uint64_t(std::llround(row[i]))) * 0x100000001b3ULL;
  return h;
}

}  // namespace

Status CheckSpec(const std::string& spec) {
  for (const auto& part : SplitSpec(spec))
    if (std::none_of(std::begin(kExtractors), std::end(kExtractors), [&](const char* e) { return part == e; }))
      return Status::InvalidArgument("features: unknown extractor '" + part +
                                     "' (known: mean-rgb, mean-hsv, gabor, sift-bow, joined by +)");
  return Status::Ok();
}

bool UsesSift(const std::string& spec) {
  const auto parts = SplitSpec(spec);
  return std::find(parts.begin(), parts.end(), "sift-bow") != parts.end();
}

Result<features::Image> Sense(const Eigen::Ref<const VectorXd>& row, const features::ImageGeometry& g,
                              const features::CameraProfile& camera, uint64_t seed) {
  RMX_ASSIGN_OR_RETURN(features::Image img, features::RowToImage(row, g));
  return features::Degrade(img, camera, ImageSeed(row, seed));
}

Result<std::vector<double>> DirectFeatures(const features::Image& img, const std::string& spec) {
  std::vector<double> f;
  for (const auto& part : SplitSpec(spec)) {
    if (part == "mean-rgb") {
      RMX_ASSIGN_OR_RETURN(auto m, features::MeanRgb(img));
      for (double v : m) f.push_back(v / 255.0);
    } else if (part == "mean-hsv") {
      RMX_ASSIGN_OR_RETURN(auto m, features::MeanHsvCartesian(img));
      f.insert(f.end(), m.begin(), m.end());
    } else if (part == "gabor") {
      static const features::GaborBank kBank;
      RMX_ASSIGN_OR_RETURN(auto g, kBank.Features(img));
      f.insert(f.end(), g.begin(), g.end());
    }
  }
  return f;
}

Result<std::vector<double>> Describe(const State& s, const features::Image& img) {
  RMX_ASSIGN_OR_RETURN(std::vector<double> f, DirectFeatures(img, s.features));
  if (s.vocabulary) {
    RMX_ASSIGN_OR_RETURN(cv::Mat d, features::DenseSift(img, s.sift));
    if (d.rows == 0) return Status::InvalidArgument("no SIFT keypoint inside the mask");
    auto h = s.vocabulary->Encode(d);
    f.insert(f.end(), h.begin(), h.end());
  }
  return f;
}

}  // namespace rmx::learn::image_classifier
