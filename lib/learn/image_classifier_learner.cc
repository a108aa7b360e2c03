#include "learn/image_classifier_learner.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <opencv2/ml.hpp>
#include <optional>

#include "core/cbor.h"
#include "features/bow.h"
#include "features/camera.h"
#include "features/color.h"
#include "features/gabor.h"
#include "features/image.h"
#include "learn/registry.h"

namespace rmx::learn {

using Eigen::MatrixXd;
using Eigen::VectorXd;

struct ImageClassifierState {
  features::ImageGeometry geometry;
  std::string features;  // extractor spec, e.g. "mean-hsv" or "mean-rgb+gabor"
  features::SiftOptions sift;
  std::optional<features::Vocabulary> vocabulary;  // set when features use sift-bow
  VectorXd mean, scale;                            // standardisation z = (f - mean) / scale
  std::vector<std::string> classes;
  MatrixXd weights;  // classes × dims
  VectorXd bias;     // classes
  long trained_instances = 0;
  std::string trained_camera;  // the camera profile of the learner that trained it
};

namespace {

// Payload, schema 1 (CBOR; numeric arrays binary, core/cbor.h):
//   {"geometry": [w, h, c], "features": spec, "sift": {"min_side", "step", "size"},
//    "vocabulary": k×128 matrix or null, "mean": d, "scale": d, "classes": [K names],
//    "weights": K×d matrix, "bias": K, "trained_instances": n, "camera": trainer's camera profile}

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

// The seed of an image's camera noise: its pixels, so that the same scene is sensed the same way
// every time this robot sees it.
uint64_t ImageSeed(const Eigen::Ref<const VectorXd>& row, uint64_t seed) {
  uint64_t h = seed * 0x9e3779b97f4a7c15ULL + 1;
  for (long i = 0; i < row.size(); i++) h = (h ^ uint64_t(std::llround(row[i]))) * 0x100000001b3ULL;
  return h;
}

// The image as this robot's camera senses it.
Result<features::Image> Sense(const Eigen::Ref<const VectorXd>& row, const features::ImageGeometry& g,
                              const features::CameraProfile& camera, uint64_t seed) {
  RMX_ASSIGN_OR_RETURN(features::Image img, features::RowToImage(row, g));
  return features::Degrade(img, camera, ImageSeed(row, seed));
}

// Every extractor of the spec but the bag of words, which needs the vocabulary (appended after).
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

double Decide(const State& s, long c, const VectorXd& z) { return s.weights.row(c).dot(z) + s.bias[c]; }

Result<VectorXd> Standardise(const State& s, const std::vector<double>& f) {
  if (long(f.size()) != s.mean.size()) return Status::Internal("feature size changed");
  VectorXd z(s.mean.size());
  for (long j = 0; j < z.size(); j++) z[j] = (f[size_t(j)] - s.mean[j]) / s.scale[j];
  return z;
}

// One image's feature vector under state `s` (its vocabulary).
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

// Linear one-vs-rest SVM for class `c` of `labels` over the rows of z; returns (w, b) so that
// w·z + b > 0 for the class. OpenCV's sign convention is checked on the data rather than assumed.
Result<std::pair<VectorXd, double>> FitLinear(const MatrixXd& z, const std::vector<int>& labels, int c, double cost) {
  const long n = z.rows(), d = z.cols();
  cv::Mat samples(int(n), int(d), CV_32F), responses(int(n), 1, CV_32S);
  long pos = 0;
  for (long i = 0; i < n; i++) {
    for (long j = 0; j < d; j++) samples.at<float>(int(i), int(j)) = float(z(i, j));
    responses.at<int>(int(i)) = labels[size_t(i)] == c ? 1 : -1;
    pos += labels[size_t(i)] == c;
  }
  if (pos == 0 || pos == n) return std::make_pair(VectorXd(VectorXd::Zero(d)), pos ? 1.0 : -1.0);
  try {
    auto svm = cv::ml::SVM::create();
    svm->setType(cv::ml::SVM::C_SVC);
    svm->setKernel(cv::ml::SVM::LINEAR);
    svm->setC(cost);
    svm->setTermCriteria(cv::TermCriteria(cv::TermCriteria::MAX_ITER + cv::TermCriteria::EPS, 100000, 1e-5));
    if (!svm->train(cv::ml::TrainData::create(samples, cv::ml::ROW_SAMPLE, responses)))
      return Status::Internal("SVM training failed");
    const cv::Mat sv = svm->getSupportVectors();  // linear: compressed into one vector
    cv::Mat alpha, idx;
    const double rho = svm->getDecisionFunction(0, alpha, idx);
    VectorXd w = VectorXd::Zero(d);
    for (int k = 0; k < alpha.cols; k++) {
      const int row = idx.at<int>(k);
      const double a = alpha.type() == CV_64F ? alpha.at<double>(k) : alpha.at<float>(k);
      for (long j = 0; j < d; j++) w[j] += a * sv.at<float>(row, int(j));
    }
    double b = -rho;
    // Mean decision over the class must be above the mean over the rest; flip otherwise.
    double in = 0, out = 0;
    for (long i = 0; i < n; i++) (labels[size_t(i)] == c ? in : out) += w.dot(z.row(i).transpose()) + b;
    if (in / double(pos) < out / double(n - pos)) w = -w, b = -b;
    return std::make_pair(w, b);
  } catch (const cv::Exception& e) {
    return Status::Internal(std::string("SVM: ") + e.what());
  }
}

Result<State> DecodePayload(const core::Bytes& bytes) {
  RMX_ASSIGN_OR_RETURN(core::Json p, core::FromCbor(bytes));
  try {
    State s;
    const auto& g = p.at("geometry");
    if (!g.is_array() || g.size() != 3) return Status::Corrupt("geometry is not [w, h, c]");
    s.geometry = {g[0].get<int>(), g[1].get<int>(), g[2].get<int>()};
    if (s.geometry.width <= 0 || s.geometry.height <= 0 ||
        (s.geometry.channels != 1 && s.geometry.channels != 3 && s.geometry.channels != 4))
      return Status::Corrupt("bad geometry");
    RMX_ASSIGN_OR_RETURN(s.features, core::StringField(p, "features"));
    if (Status st = CheckSpec(s.features); !st.ok()) return Status::Corrupt(st.message());
    const auto& sift = p.at("sift");
    s.sift.min_side = sift.at("min_side").get<int>();
    s.sift.step = sift.at("step").get<int>();
    s.sift.size = sift.at("size").get<float>();
    if (s.sift.step < 1 || !(s.sift.size > 0)) return Status::Corrupt("bad SIFT settings");
    RMX_ASSIGN_OR_RETURN(s.classes, core::StringsField(p, "classes"));
    const long k = long(s.classes.size());
    if (!p.at("vocabulary").is_null()) {
      RMX_ASSIGN_OR_RETURN(MatrixXd centres, core::ReadMatrix(p.at("vocabulary"), "vocabulary"));
      auto v = features::Vocabulary::FromCentres(centres);
      if (!v.ok()) return Status::Corrupt(v.status().message());
      s.vocabulary = std::move(v).value();
    }
    if (s.vocabulary.has_value() != UsesSift(s.features)) return Status::Corrupt("vocabulary does not match features");
    RMX_ASSIGN_OR_RETURN(s.mean, core::ReadVector(p.at("mean"), "mean"));
    RMX_ASSIGN_OR_RETURN(s.scale, core::ReadVector(p.at("scale"), "scale", s.mean.size()));
    RMX_ASSIGN_OR_RETURN(s.weights, core::ReadMatrix(p.at("weights"), "weights", k, s.mean.size()));
    RMX_ASSIGN_OR_RETURN(s.bias, core::ReadVector(p.at("bias"), "bias", k));
    if (!s.mean.allFinite() || !s.scale.allFinite() || (s.scale.array() <= 0).any() || !s.weights.allFinite() ||
        !s.bias.allFinite())
      return Status::Corrupt("non-finite or non-positive numbers");
    RMX_ASSIGN_OR_RETURN(s.trained_instances, core::IntField(p, "trained_instances"));
    RMX_ASSIGN_OR_RETURN(s.trained_camera, core::StringField(p, "camera"));
    return s;
  } catch (const std::exception& e) {
    return Status::Corrupt(std::string("image-classifier payload: ") + e.what());
  }
}

}  // namespace

ImageClassifierLearner::ImageClassifierLearner(LearnerContext ctx, ImageClassifierOptions options)
    : ctx_(std::move(ctx)), options_(std::move(options)), state_(std::make_unique<State>()) {
  state_->geometry = {options_.width, options_.height, options_.channels};
  state_->features = options_.features;
}

ImageClassifierLearner::~ImageClassifierLearner() = default;

bool ImageClassifierLearner::Trained() const { return !state_->classes.empty(); }

const std::vector<std::string>& ImageClassifierLearner::Classes() const { return state_->classes; }

Status ImageClassifierLearner::Train(const core::Dataset& batch) {
  RMX_RETURN_IF_ERROR(batch.Validate());
  if (batch.features != ctx_.inputs)
    return Status::InvalidArgument("batch features are not this learner's " + std::to_string(ctx_.inputs.size()) +
                                   " pixel inputs");
  const features::ImageGeometry geometry{options_.width, options_.height, options_.channels};
  if (long(ctx_.inputs.size()) != geometry.size())
    return Status::InvalidArgument("image classifier '" + ctx_.name + "': " + std::to_string(ctx_.inputs.size()) +
                                   " inputs, but width*height*channels = " + std::to_string(geometry.size()));
  RMX_ASSIGN_OR_RETURN(features::CameraProfile camera, features::FindCameraProfile(options_.camera));
  State s;
  s.geometry = {options_.width, options_.height, options_.channels};
  s.features = options_.features;
  s.sift = {options_.sift_min_side, options_.sift_step, float(options_.sift_size)};
  s.trained_camera = options_.camera;
  // Sense every labelled image once; descriptors for the vocabulary when the features need one.
  std::vector<features::Image> images;
  std::vector<std::string> labels;
  std::vector<cv::Mat> descriptors;
  long skipped = 0;
  const bool sift = UsesSift(s.features);
  for (long i = 0; i < batch.size(); i++) {
    if (batch.labels[size_t(i)].empty()) {
      skipped++;
      continue;
    }
    auto img = Sense(batch.x.row(i).transpose(), s.geometry, camera, ctx_.seed);
    if (!img.ok() || cv::countNonZero(img->mask) == 0) {
      skipped++;
      continue;
    }
    if (sift) {
      RMX_ASSIGN_OR_RETURN(cv::Mat d, features::DenseSift(*img, s.sift));
      if (d.rows == 0) {
        skipped++;
        continue;
      }
      descriptors.push_back(d);
    }
    images.push_back(std::move(img).value());
    labels.push_back(batch.labels[size_t(i)]);
  }
  if (images.empty()) return Status::InvalidArgument("no usable labelled image in the batch");
  if (sift) {
    cv::Mat all;
    cv::vconcat(descriptors, all);
    RMX_ASSIGN_OR_RETURN(s.vocabulary, features::Vocabulary::Train(all, options_.vocabulary_size, ctx_.seed,
                                                                   options_.vocabulary_samples));
  }
  MatrixXd f;
  for (size_t i = 0; i < images.size(); i++) {
    RMX_ASSIGN_OR_RETURN(std::vector<double> row, DirectFeatures(images[i], s.features));
    if (sift) {
      auto h = s.vocabulary->Encode(descriptors[i]);
      row.insert(row.end(), h.begin(), h.end());
    }
    if (f.size() == 0) f.resize(long(images.size()), long(row.size()));
    f.row(long(i)) = Eigen::Map<const VectorXd>(row.data(), long(row.size())).transpose();
  }
  s.mean = f.colwise().mean().transpose();
  s.scale = ((f.rowwise() - s.mean.transpose()).array().square().colwise().mean().sqrt()).transpose();
  for (long j = 0; j < s.scale.size(); j++)
    if (!(s.scale[j] > 1e-9)) s.scale[j] = 1.0;
  const MatrixXd z = (f.rowwise() - s.mean.transpose()).array().rowwise() / s.scale.transpose().array();
  std::vector<int> y;
  for (const auto& l : labels) {
    auto it = std::find(s.classes.begin(), s.classes.end(), l);
    if (it == s.classes.end()) s.classes.push_back(l), it = s.classes.end() - 1;
    y.push_back(int(it - s.classes.begin()));
  }
  s.weights.resize(long(s.classes.size()), z.cols());
  s.bias.resize(long(s.classes.size()));
  for (size_t c = 0; c < s.classes.size(); c++) {
    RMX_ASSIGN_OR_RETURN(auto wb, FitLinear(z, y, int(c), options_.c));
    s.weights.row(long(c)) = wb.first.transpose();
    s.bias[long(c)] = s.classes.size() == 1 ? 0.0 : wb.second;
  }
  s.trained_instances = long(images.size());
  *state_ = std::move(s);
  provenance_ = {};
  train_calls_++;
  skipped_rows_ += skipped;
  return Status::Ok();
}

Result<core::Prediction> ImageClassifierLearner::Predict(const core::Observation& x) const {
  if (!Trained()) return Status::FailedPrecondition("image classifier '" + ctx_.name + "' is not trained");
  if (x.x.size() != state_->geometry.size())
    return Status::InvalidArgument("observation has " + std::to_string(x.x.size()) + " values, the image needs " +
                                   std::to_string(state_->geometry.size()));
  RMX_ASSIGN_OR_RETURN(features::CameraProfile camera, features::FindCameraProfile(options_.camera));
  RMX_ASSIGN_OR_RETURN(features::Image img, Sense(x.x, state_->geometry, camera, ctx_.seed));
  RMX_ASSIGN_OR_RETURN(std::vector<double> f, Describe(*state_, img));
  RMX_ASSIGN_OR_RETURN(VectorXd z, Standardise(*state_, f));
  core::Prediction p;
  long best = 0;
  double second = -1e300;
  std::vector<double> scores;
  for (long c = 0; c < long(state_->classes.size()); c++) scores.push_back(Decide(*state_, c, z));
  for (long c = 1; c < long(scores.size()); c++)
    if (scores[size_t(c)] > scores[size_t(best)]) best = c;
  for (long c = 0; c < long(scores.size()); c++)
    if (c != best) second = std::max(second, scores[size_t(c)]);
  if (scores.size() == 1) second = 0;
  p.label = state_->classes[size_t(best)];
  p.value = scores[size_t(best)];
  p.certainty = std::tanh(std::max(0.0, scores[size_t(best)] - second) / 2);
  for (size_t c = 0; c < scores.size(); c++) p.scores.emplace_back(state_->classes[c], scores[c]);
  return p;
}

Result<core::Model> ImageClassifierLearner::Snapshot() const {
  if (ctx_.inputs.empty()) return Status::FailedPrecondition("image classifier '" + ctx_.name + "' has no inputs");
  const State& s = *state_;
  const core::Json payload = {
      {"geometry", {s.geometry.width, s.geometry.height, s.geometry.channels}},
      {"features", s.features},
      {"sift", {{"min_side", s.sift.min_side}, {"step", s.sift.step}, {"size", s.sift.size}}},
      {"vocabulary", s.vocabulary ? core::BinaryMatrix(s.vocabulary->Centres()) : core::Json(nullptr)},
      {"mean", core::BinaryVector(s.mean)},
      {"scale", core::BinaryVector(s.scale)},
      {"classes", s.classes},
      {"weights", core::BinaryMatrix(s.weights)},
      {"bias", core::BinaryVector(s.bias)},
      {"trained_instances", s.trained_instances},
      {"camera", s.trained_camera}};
  core::Model m;
  m.kind = std::string(kImageClassifierKind);
  m.schema = kImageClassifierSchema;
  m.feature_space = ctx_.inputs;
  m.provenance = provenance_;
  m.payload = core::ToCbor(payload);
  return m;
}

Status ImageClassifierLearner::Restore(const core::Model& model) {
  if (model.kind != kImageClassifierKind)
    return Status::Unsupported("a '" + model.kind + "' model cannot be restored into an image classifier");
  if (model.schema > kImageClassifierSchema)
    return Status::Unsupported("image-classifier schema " + std::to_string(model.schema) + " is newer than this build's " +
                               std::to_string(kImageClassifierSchema));
  auto decoded = DecodePayload(model.payload);
  if (!decoded.ok()) return decoded.status().Annotate("image-classifier model");
  State s = std::move(decoded).value();
  if (long(model.feature_space.size()) != s.geometry.size())
    return Status::Corrupt("image-classifier model: feature space of " + std::to_string(model.feature_space.size()) +
                           " for a geometry of " + std::to_string(s.geometry.size()));
  if (!ctx_.inputs.empty() && model.feature_space != ctx_.inputs)
    return Status::InvalidArgument("image-classifier model's geometry " + std::to_string(s.geometry.width) + "x" +
                                   std::to_string(s.geometry.height) + "x" + std::to_string(s.geometry.channels) +
                                   " does not match this learner's inputs");
  if (ctx_.inputs.empty()) ctx_.inputs = model.feature_space;
  *state_ = std::move(s);
  provenance_ = model.provenance;
  return Status::Ok();
}

Result<MergeReport> ImageClassifierLearner::Merge(const core::Model& peer, const core::Mapping&) {
  if (!options_.adopt) return Status::Unsupported("image classifier '" + ctx_.name + "' does not adopt models (merge: off)");
  if (peer.kind != kImageClassifierKind) return Status::InvalidArgument("a '" + peer.kind + "' model is not an image classifier");
  if (peer.schema > kImageClassifierSchema) return Status::Unsupported("newer image-classifier schema");
  auto s = DecodePayload(peer.payload);
  if (!s.ok()) return s.status().Annotate("image-classifier model");
  if (peer.feature_space != ctx_.inputs)
    return Status::InvalidArgument("peer model's image geometry " + std::to_string(s->geometry.width) + "x" +
                                   std::to_string(s->geometry.height) + "x" + std::to_string(s->geometry.channels) +
                                   " differs from ours");
  MergeReport r;
  if (s->classes.empty()) {
    r.summary = "peer model has no class";
    return r;
  }
  const std::string peer_camera = s->trained_camera;
  *state_ = std::move(s).value();
  provenance_ = {};
  provenance_.sources.push_back({peer.owner, peer.learner, peer.version, ""});
  provenance_.chain_depth = peer.provenance.chain_depth + 1;
  provenance_.notes["transfer"] = "direct";
  provenance_.notes["trained_on_camera"] = peer_camera;
  provenance_.notes["applied_on_camera"] = options_.camera;
  for (const auto& [k, v] : peer.provenance.notes)
    if (k == "chain") provenance_.notes["chain"] = v;
  r.changed = true;
  r.summary = "adopted " + core::ModelId(peer.owner, peer.learner, peer.version) + " (trained on camera " + peer_camera +
              ", applied on " + options_.camera + ")";
  r.provenance = provenance_;
  return r;
}

LearnerStats ImageClassifierLearner::Stats() const {
  LearnerStats st;
  st.trained_instances = state_->trained_instances;
  st.train_calls = train_calls_;
  st.figures = {{"classes", double(state_->classes.size())},
                {"feature_dims", double(state_->mean.size())},
                {"vocabulary_words", state_->vocabulary ? double(state_->vocabulary->size()) : 0.0},
                {"skipped_rows", double(skipped_rows_)}};
  return st;
}

KindInfo ImageClassifierLearnerKind() {
  KindInfo k;
  k.kind = std::string(kImageClassifierKind);
  k.description =
      "image classifier: masked mean colour, Gabor texture or SIFT bag of visual words, then one-vs-rest linear SVMs; "
      "senses through a named camera profile (Potnis 2018)";
  k.schema = kImageClassifierSchema;
  const std::vector<std::string> specs = {"mean-rgb",          "mean-hsv",          "gabor",
                                          "sift-bow",          "mean-rgb+gabor",    "mean-hsv+gabor",
                                          "mean-rgb+sift-bow", "mean-hsv+sift-bow", "gabor+sift-bow"};
  std::vector<std::string> cameras;
  for (const auto& p : features::CameraProfiles()) cameras.push_back(p.name);
  // clang-format off
  k.options = {
      {"width", core::OptionType::kInt, int64_t{32}, "image width in pixels (the domain holds width*height*channels pixels)", 1, 4096, {}},
      {"height", core::OptionType::kInt, int64_t{32}, "image height in pixels", 1, 4096, {}},
      {"channels", core::OptionType::kInt, int64_t{3}, "1 grey, 3 RGB, 4 RGB + object mask", 1, 4, {}},
      {"features", core::OptionType::kString, std::string("mean-rgb"),
       "feature extractor: masked mean colour (mean-rgb, mean-hsv), Gabor texture (gabor), SIFT bag of visual words (sift-bow), or two joined by +",
       -1e300, 1e300, specs},
      {"camera", core::OptionType::kString, std::string("good"),
       "camera profile the robot senses through (degraded = hue and saturation halved, half resolution)", -1e300, 1e300, cameras},
      {"vocabulary_size", core::OptionType::kInt, int64_t{500}, "visual words (k of the k-means vocabulary)", 1, 100000, {}},
      {"vocabulary_samples", core::OptionType::kInt, int64_t{20000}, "at most this many SIFT descriptors go into k-means", 10, 10000000, {}},
      {"sift_step", core::OptionType::kInt, int64_t{8}, "dense SIFT grid step in pixels (after upscaling)", 1, 1024, {}},
      {"sift_size", core::OptionType::kNumber, 16.0, "dense SIFT keypoint diameter in pixels", 1, 1024, {}},
      {"sift_min_side", core::OptionType::kInt, int64_t{64}, "images are upscaled until their shorter side is at least this before SIFT", 1, 4096, {}},
      {"c", core::OptionType::kNumber, 1.0, "soft-margin cost C of the linear SVMs", 1e-6, 1e6, {}},
      {"merge", core::OptionType::kString, std::string("off"),
       "off: received models are only stored; adopt: a peer's model replaces ours and is applied to our camera's images (non-co-located transfer)",
       -1e300, 1e300, {"off", "adopt"}},
  };
  // clang-format on
  k.create = [](const LearnerContext& ctx, const core::Options& o) -> std::unique_ptr<Learner> {
    ImageClassifierOptions io;
    io.width = int(o.GetInt("width"));
    io.height = int(o.GetInt("height"));
    io.channels = int(o.GetInt("channels"));
    io.features = o.GetString("features");
    io.camera = o.GetString("camera");
    io.vocabulary_size = int(o.GetInt("vocabulary_size"));
    io.vocabulary_samples = int(o.GetInt("vocabulary_samples"));
    io.sift_step = int(o.GetInt("sift_step"));
    io.sift_size = o.GetNumber("sift_size");
    io.sift_min_side = int(o.GetInt("sift_min_side"));
    io.c = o.GetNumber("c");
    io.adopt = o.GetString("merge") == "adopt";
    return std::make_unique<ImageClassifierLearner>(ctx, io);
  };
  return k;
}

}  // namespace rmx::learn
