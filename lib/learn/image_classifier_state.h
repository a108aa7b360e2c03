// The parts of an "image-classifier" model (learn/image_classifier_learner.h) below the learner:
// its state, how an image becomes a feature vector, the payload codec, and the camera-shift
// correction a robot fits on its own unlabelled images after adopting another robot's model.
// Internal to the image classifier's files. Values; not thread-safe to mutate.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "core/model.h"
#include "core/status.h"
#include "features/bow.h"
#include "features/camera.h"
#include "features/image.h"

namespace rmx::learn {

// CORAL carries a covariance of the features; above this many it corrects per feature only.
inline constexpr long kMaxCoralDims = 64;

struct ImageClassifierState {
  features::ImageGeometry geometry;
  std::string features;  // extractor spec, e.g. "mean-hsv" or "mean-rgb+gabor"
  features::SiftOptions sift;
  std::optional<features::Vocabulary> vocabulary;  // set when features use sift-bow
  Eigen::VectorXd mean, scale;                     // standardisation z = (f - mean) / scale
  Eigen::MatrixXd cov;  // the trainer's feature covariance (at most kMaxCoralDims features), or empty
  std::vector<std::string> classes;
  Eigen::MatrixXd weights;  // classes × dims
  Eigen::VectorXd bias;     // classes
  long trained_instances = 0;
  std::string trained_camera;  // the camera profile of the learner that trained it
  // The correction (adapt): this robot's own features of unlabelled images, seen through its camera
  // with the adopted model's extractor. Empty = none.
  Eigen::VectorXd own_mean, own_scale;
  Eigen::MatrixXd own_cov;
  long calibration_images = 0;
  std::string calibrated_camera;
  Eigen::MatrixXd coral;  // C_trainer^½ C_own^-½, derived from the two covariances (not stored)
};

namespace image_classifier {

// kInvalidArgument naming the unknown extractor.
Status CheckSpec(const std::string& spec);
bool UsesSift(const std::string& spec);
// The image of a row as a robot with `camera` senses it; its noise seeded by the pixels and `seed`,
// so one robot senses one scene the same way every time.
Result<features::Image> Sense(const Eigen::Ref<const Eigen::VectorXd>& row, const features::ImageGeometry& g,
                              const features::CameraProfile& camera, uint64_t seed);
// Every extractor of the spec but the bag of words, which needs the vocabulary (appended after).
Result<std::vector<double>> DirectFeatures(const features::Image& img, const std::string& spec);
// One image's feature vector under state `s` (its vocabulary).
Result<std::vector<double>> Describe(const ImageClassifierState& s, const features::Image& img);

// How an adopted model corrects for this robot's camera: off; standardise (this robot's own mean and
// sd per feature in place of the trainer's); coral (CORAL, Sun et al. 2016: own features whitened
// and recoloured with the trainer's covariance, then standardised as the trainer's; per feature as
// standardise when either covariance is missing).
enum class Adapt { kOff, kStandardise, kCoral };
// The standardised features z the classifiers read, with the correction when calibrated.
Result<Eigen::VectorXd> Standardise(const ImageClassifierState& s, const std::vector<double>& f, Adapt adapt);
// Fits the correction to the rows of `own` (this robot's features of unlabelled images).
// kInvalidArgument for fewer than two rows or a size other than the model's.
Status Calibrate(ImageClassifierState* s, const Eigen::MatrixXd& own, const std::string& camera);
// Recomputes s->coral from the two covariances (after a restore or a new adopted model).
void DeriveCoral(ImageClassifierState* s);

// Payload, schema 2 (CBOR; numeric arrays binary, core/cbor.h):
//   {"geometry": [w, h, c], "features": spec, "sift": {"min_side", "step", "size"},
//    "vocabulary": k×128 matrix or null, "mean": d, "scale": d, "cov": d×d or null,
//    "classes": [K names], "weights": K×d matrix, "bias": K, "trained_instances": n,
//    "camera": trainer's camera profile,
//    "calibration": {"mean": d, "scale": d, "cov": d×d or null, "images": n, "camera"} or null}
// Schema 1 had no "cov" and no "calibration".
core::Bytes EncodeState(const ImageClassifierState& s);
// kCorrupt naming the problem.
Result<ImageClassifierState> DecodeState(const core::Bytes& bytes, uint32_t schema);

}  // namespace image_classifier
}  // namespace rmx::learn
