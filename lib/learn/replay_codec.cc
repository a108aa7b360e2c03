#include "learn/replay_codec.h"

#include <algorithm>

#include "core/cbor.h"
#include "learn/model_checks.h"

namespace rmx::learn {

using core::Json;
using Eigen::MatrixXd;
using Eigen::RowVectorXd;

namespace {

Json OptionalVector(const RowVectorXd& v) { return v.size() ? core::BinaryVector(v.transpose()) : Json(nullptr); }

Json EncodeMixture(const ReplayClass& c) {
  if (c.mixture_weight.size() == 0) return nullptr;
  return {{"weight", core::BinaryVector(c.mixture_weight)},
          {"mean", core::BinaryMatrix(c.mixture_mean)},
          {"sd", core::BinaryMatrix(c.mixture_sd)}};
}

Status DecodeMixture(const Json& j, long latent, const std::string& at, ReplayClass* c) {
  if (!j.contains("mixture") || j["mixture"].is_null()) return Status::Ok();
  const Json& m = j["mixture"];
  RMX_ASSIGN_OR_RETURN(c->mixture_weight, core::ReadVector(m.value("weight", Json()), at + " mixture weight"));
  const long k = c->mixture_weight.size();
  RMX_ASSIGN_OR_RETURN(c->mixture_mean, core::ReadMatrix(m.value("mean", Json()), at + " mixture mean", k, latent));
  RMX_ASSIGN_OR_RETURN(c->mixture_sd, core::ReadMatrix(m.value("sd", Json()), at + " mixture sd", k, latent));
  if (k == 0 || !c->mixture_weight.allFinite() || (c->mixture_weight.array() < 0).any() || !c->mixture_mean.allFinite() ||
      !c->mixture_sd.allFinite() || (c->mixture_sd.array() < 0).any())
    return Status::Corrupt(at + ": a code mixture needs finite means, non-negative weights and sds");
  return Status::Ok();
}

Result<std::vector<std::string>> DistinctNames(const Json& j, const std::string& key, bool allow_empty_list) {
  RMX_ASSIGN_OR_RETURN(std::vector<std::string> names, core::StringsField(j, key));
  if (!allow_empty_list && names.empty()) return Status::Corrupt("no " + key);
  for (const auto& n : names)
    if (n.empty() || std::count(names.begin(), names.end(), n) > 1)
      return Status::Corrupt(key + " must be distinct, non-empty names");
  return names;
}

// An optional D-vector field: absent or null = empty.
Result<RowVectorXd> OptionalRow(const Json& j, const std::string& key, long dims, const std::string& at) {
  if (!j.contains(key) || j[key].is_null()) return RowVectorXd();
  RMX_ASSIGN_OR_RETURN(Eigen::VectorXd v, core::ReadVector(j[key], at + " " + key, dims));
  if (!v.allFinite()) return Status::Corrupt(at + ": " + key + " is not finite");
  return RowVectorXd(v.transpose());
}

Status DecodeNets(const Json& j, long dims, const std::string& at, ReplayClass* c) {
  Mlp nets[3];
  const char* keys[3] = {"encoder", "decoder", "discriminator"};
  for (int i = 0; i < 3; i++) {
    RMX_ASSIGN_OR_RETURN(const Json* nj, core::Field(j, keys[i]));
    RMX_ASSIGN_OR_RETURN(nets[i], DecodeMlp(*nj, at + " " + keys[i]));
  }
  const Mlp &e = nets[0], &d = nets[1], &f = nets[2];
  if (e.inputs() != dims || d.outputs() != dims || f.inputs() != dims)
    return Status::Corrupt(at + ": its nets do not take " + std::to_string(dims) + " inputs");
  if (e.outputs() != d.inputs()) return Status::Corrupt(at + ": the encoder's code does not fit the decoder");
  if (f.outputs() != 2 || f.output_activation() != Activation::kSoftmax)
    return Status::Corrupt(at + ": the discriminator must end in a 2-way softmax");
  std::vector<DenseLayer> ae = e.layers();
  ae.insert(ae.end(), d.layers().begin(), d.layers().end());
  c->autoencoder = *Mlp::FromLayers(std::move(ae));
  c->encoder_layers = e.layers().size();
  c->discriminator = f;
  return Status::Ok();
}

// kCorrupt naming the class and the problem.
Result<ReplayClass> DecodeClass(const Json& j, long dims, uint32_t schema) {
  ReplayClass c;
  RMX_ASSIGN_OR_RETURN(c.name, core::StringField(j, "name"));
  if (c.name.empty()) return Status::Corrupt("a class has an empty name");
  const std::string at = "class '" + c.name + "'";
  RMX_ASSIGN_OR_RETURN(c.count, core::IntField(j, "count"));
  if (c.count < 0) return Status::Corrupt(at + ": negative count");
  RMX_RETURN_IF_ERROR(DecodeNets(j, dims, at, &c));
  c.support = c.count;
  if (schema < 2) return c;
  RMX_ASSIGN_OR_RETURN(c.support, core::IntField(j, "support"));
  if (c.support < 0) return Status::Corrupt(at + ": negative support");
  RMX_ASSIGN_OR_RETURN(c.residual, OptionalRow(j, "residual", dims, at));
  RMX_RETURN_IF_ERROR(DecodeMixture(j, c.latent(), at, &c));
  if ((c.residual.array() < 0).any()) return Status::Corrupt(at + ": negative residual");
  if (j.contains("reservoir") && !j["reservoir"].is_null()) {
    RMX_ASSIGN_OR_RETURN(c.reservoir, core::ReadMatrix(j["reservoir"], at + " reservoir", -1, dims));
    if (!c.reservoir.allFinite()) return Status::Corrupt(at + ": reservoir is not finite");
  }
  RMX_ASSIGN_OR_RETURN(c.reservoir_seen, core::IntField(j, "reservoir_seen"));
  if (c.reservoir_seen < c.reservoir.rows()) return Status::Corrupt(at + ": reservoir_seen below its rows");
  return c;
}

Result<ReplayScaler> DecodeScaler(const Json& j, long dims) {
  ReplayScaler s;
  if (!j.contains("scaler") || j["scaler"].is_null()) return s;
  const Json& sj = j["scaler"];
  RMX_ASSIGN_OR_RETURN(s.mean, OptionalRow(sj, "mean", dims, "scaler"));
  RMX_ASSIGN_OR_RETURN(s.scale, OptionalRow(sj, "scale", dims, "scaler"));
  if (s.mean.size() != dims || s.scale.size() != dims || (s.scale.array() <= 0).any())
    return Status::Corrupt("scaler: mean and a positive scale for every input");
  return s;
}

}  // namespace

core::Bytes EncodeReplayPayload(const ReplayPayload& p) {
  Json classes = Json::array();
  for (const auto& c : p.classes)
    classes.push_back({{"name", c.name},
                       {"count", c.count},
                       {"support", c.support},
                       {"encoder", EncodeMlp(c.Encoder())},
                       {"decoder", EncodeMlp(c.Decoder())},
                       {"discriminator", EncodeMlp(c.discriminator)},
                       {"residual", OptionalVector(c.residual)},
                       {"mixture", EncodeMixture(c)},
                       {"reservoir", c.reservoir.rows() ? core::BinaryMatrix(c.reservoir) : Json(nullptr)},
                       {"reservoir_seen", c.reservoir_seen}});
  const Json scaler =
      p.scaler.identity() ? Json(nullptr)
                          : Json{{"mean", core::BinaryVector(p.scaler.mean.transpose())},
                                 {"scale", core::BinaryVector(p.scaler.scale.transpose())}};
  const Json payload = {{"inputs", p.inputs}, {"labels", p.labels},       {"updates", p.updates},
                        {"scaler", scaler},   {"classes", std::move(classes)}, {"share_reservoir", p.share_reservoir}};
  return core::ToCbor(payload);
}

Result<ReplayPayload> DecodeReplayPayload(const core::Bytes& payload, uint32_t schema) {
  RMX_ASSIGN_OR_RETURN(Json j, core::FromCbor(payload));
  ReplayPayload d;
  RMX_ASSIGN_OR_RETURN(d.inputs, DistinctNames(j, "inputs", false));
  RMX_ASSIGN_OR_RETURN(d.labels, DistinctNames(j, "labels", true));
  RMX_ASSIGN_OR_RETURN(int64_t updates, core::IntField(j, "updates"));
  if (updates < 0) return Status::Corrupt("negative updates");
  d.updates = uint64_t(updates);
  const long dims = long(d.inputs.size());
  if (schema >= 2) {
    RMX_ASSIGN_OR_RETURN(d.scaler, DecodeScaler(j, dims));
    if (j.contains("share_reservoir")) {
      if (!j["share_reservoir"].is_boolean()) return Status::Corrupt("share_reservoir is not a boolean");
      d.share_reservoir = j["share_reservoir"].get<bool>();
    }
  }
  RMX_ASSIGN_OR_RETURN(const Json* cj, core::Field(j, "classes"));
  if (!cj->is_array()) return Status::Corrupt("classes is not an array");
  for (const auto& c : *cj) {
    RMX_ASSIGN_OR_RETURN(ReplayClass rc, DecodeClass(c, dims, schema));
    for (const auto& other : d.classes)
      if (other.name == rc.name) return Status::Corrupt("class '" + rc.name + "' appears twice");
    if (!d.labels.empty() && std::find(d.labels.begin(), d.labels.end(), rc.name) == d.labels.end())
      return Status::Corrupt("class '" + rc.name + "' is not one of its declared labels " + JoinNames(d.labels));
    d.classes.push_back(std::move(rc));
  }
  return d;
}

}  // namespace rmx::learn
