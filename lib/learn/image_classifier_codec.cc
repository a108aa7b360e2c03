// The image classifier's payload (see image_classifier_state.h for its fields).
#include "core/cbor.h"
#include "learn/image_classifier_state.h"

namespace rmx::learn::image_classifier {
namespace {

using core::Json;
using Eigen::MatrixXd;
using Eigen::VectorXd;
using State = ImageClassifierState;

Json OptionalMatrix(const MatrixXd& m) { return m.size() ? core::BinaryMatrix(m) : Json(nullptr); }

// A square d×d matrix field, null or absent = empty. kCorrupt otherwise.
Result<MatrixXd> OptionalSquare(const Json& j, const std::string& key, long d) {
  if (!j.contains(key) || j.at(key).is_null()) return MatrixXd();
  RMX_ASSIGN_OR_RETURN(MatrixXd m, core::ReadMatrix(j.at(key), key, d, d));
  if (!m.allFinite()) return Status::Corrupt(key + " is not finite");
  return m;
}

Status DecodeCalibration(const Json& p, State* s) {
  if (!p.contains("calibration") || p.at("calibration").is_null()) return Status::Ok();
  const Json& c = p.at("calibration");
  const long d = s->mean.size();
  RMX_ASSIGN_OR_RETURN(s->own_mean, core::ReadVector(c.at("mean"), "calibration mean", d));
  RMX_ASSIGN_OR_RETURN(s->own_scale, core::ReadVector(c.at("scale"), "calibration scale", d));
  RMX_ASSIGN_OR_RETURN(s->own_cov, OptionalSquare(c, "cov", d));
  RMX_ASSIGN_OR_RETURN(s->calibration_images, core::IntField(c, "images"));
  RMX_ASSIGN_OR_RETURN(s->calibrated_camera, core::StringField(c, "camera"));
  if (!s->own_mean.allFinite() || !s->own_scale.allFinite() || (s->own_scale.array() <= 0).any() ||
      s->calibration_images < 2)
    return Status::Corrupt("calibration: non-finite or non-positive numbers, or fewer than two images");
  return Status::Ok();
}

Status DecodeSift(const Json& p, State* s) {
  const auto& sift = p.at("sift");
  s->sift.min_side = sift.at("min_side").get<int>();
  s->sift.step = sift.at("step").get<int>();
  s->sift.size = sift.at("size").get<float>();
  if (s->sift.step < 1 || !(s->sift.size > 0)) return Status::Corrupt("bad SIFT settings");
  if (!p.at("vocabulary").is_null()) {
    RMX_ASSIGN_OR_RETURN(MatrixXd centres, core::ReadMatrix(p.at("vocabulary"), "vocabulary"));
    auto v = features::Vocabulary::FromCentres(centres);
    if (!v.ok()) return Status::Corrupt(v.status().message());
    s->vocabulary = std::move(v).value();
  }
  if (s->vocabulary.has_value() != UsesSift(s->features)) return Status::Corrupt("vocabulary does not match features");
  return Status::Ok();
}

Result<State> Decode(const Json& p, uint32_t schema) {
  State s;
  const auto& g = p.at("geometry");
  if (!g.is_array() || g.size() != 3) return Status::Corrupt("geometry is not [w, h, c]");
  s.geometry = {g[0].get<int>(), g[1].get<int>(), g[2].get<int>()};
  if (s.geometry.width <= 0 || s.geometry.height <= 0 ||
      (s.geometry.channels != 1 && s.geometry.channels != 3 && s.geometry.channels != 4))
    return Status::Corrupt("bad geometry");
  RMX_ASSIGN_OR_RETURN(s.features, core::StringField(p, "features"));
  if (Status st = CheckSpec(s.features); !st.ok()) return Status::Corrupt(st.message());
  RMX_RETURN_IF_ERROR(DecodeSift(p, &s));
  RMX_ASSIGN_OR_RETURN(s.classes, core::StringsField(p, "classes"));
  const long k = long(s.classes.size());
  RMX_ASSIGN_OR_RETURN(s.mean, core::ReadVector(p.at("mean"), "mean"));
  RMX_ASSIGN_OR_RETURN(s.scale, core::ReadVector(p.at("scale"), "scale", s.mean.size()));
  RMX_ASSIGN_OR_RETURN(s.weights, core::ReadMatrix(p.at("weights"), "weights", k, s.mean.size()));
  RMX_ASSIGN_OR_RETURN(s.bias, core::ReadVector(p.at("bias"), "bias", k));
  if (!s.mean.allFinite() || !s.scale.allFinite() || (s.scale.array() <= 0).any() || !s.weights.allFinite() ||
      !s.bias.allFinite())
    return Status::Corrupt("non-finite or non-positive numbers");
  RMX_ASSIGN_OR_RETURN(s.trained_instances, core::IntField(p, "trained_instances"));
  RMX_ASSIGN_OR_RETURN(s.trained_camera, core::StringField(p, "camera"));
  if (schema >= 2) {
    RMX_ASSIGN_OR_RETURN(s.cov, OptionalSquare(p, "cov", s.mean.size()));
    RMX_RETURN_IF_ERROR(DecodeCalibration(p, &s));
  }
  DeriveCoral(&s);
  return s;
}

}  // namespace

core::Bytes EncodeState(const State& s) {
  const Json calibration =
      s.own_mean.size() == 0
          ? Json(nullptr)
          : Json{{"mean", core::BinaryVector(s.own_mean)}, {"scale", core::BinaryVector(s.own_scale)},
                 {"cov", OptionalMatrix(s.own_cov)}, {"images", s.calibration_images}, {"camera", s.calibrated_camera}};
  const Json payload = {
      {"geometry", {s.geometry.width, s.geometry.height, s.geometry.channels}},
      {"features", s.features},
      {"sift", {{"min_side", s.sift.min_side}, {"step", s.sift.step}, {"size", s.sift.size}}},
      {"vocabulary", s.vocabulary ? core::BinaryMatrix(s.vocabulary->Centres()) : Json(nullptr)},
      {"mean", core::BinaryVector(s.mean)},
      {"scale", core::BinaryVector(s.scale)},
      {"cov", OptionalMatrix(s.cov)},
      {"classes", s.classes},
      {"weights", core::BinaryMatrix(s.weights)},
      {"bias", core::BinaryVector(s.bias)},
      {"trained_instances", s.trained_instances},
      {"camera", s.trained_camera},
      {"calibration", calibration}};
  return core::ToCbor(payload);
}

Result<State> DecodeState(const core::Bytes& bytes, uint32_t schema) {
  RMX_ASSIGN_OR_RETURN(Json p, core::FromCbor(bytes));
  try {
    return Decode(p, schema);
  } catch (const std::exception& e) {
    return Status::Corrupt(std::string("image-classifier payload: ") + e.what());
  }
}

}  // namespace rmx::learn::image_classifier
