#include "learn/replay_learner.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <Eigen/Eigenvalues>

#include "core/cbor.h"
#include "learn/mlp.h"
#include "learn/model_checks.h"
#include "learn/registry.h"

namespace rmx::learn {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// The autoencoder is one net (encoder layers, then decoder layers) so that one backward pass trains
// both; `encoder_layers` says where the code is.
struct ReplayClass {
  std::string name;
  long count = 0;  // |C_l| of its last UPDATE
  Mlp autoencoder;
  size_t encoder_layers = 0;
  Mlp discriminator;  // softmax over {is l, is not l}

  Mlp Part(size_t begin, size_t end) const {
    std::vector<DenseLayer> l(autoencoder.layers().begin() + long(begin), autoencoder.layers().begin() + long(end));
    return *Mlp::FromLayers(std::move(l));
  }
  Mlp Encoder() const { return Part(0, encoder_layers); }
  Mlp Decoder() const { return Part(encoder_layers, autoencoder.layers().size()); }
  long latent() const { return autoencoder.layers()[encoder_layers - 1].w.cols(); }

  // Alg. 1 and 2 decode uniform samples of [-1,1]^Z, but nothing in training makes the codes of a
  // class fill that cube: a tight cluster may code to a small patch of it, and the decoder's
  // extrapolation elsewhere would be replayed as the class. So after training, the code is
  // re-parametrised (exactly: the autoencoder computes the same function) so that the codes of
  // the class's samples x are whitened to the covariance of U[-1,1]^Z, I/3:
  //   z' = (z - mu) T,  T = V diag(1/(sqrt(3) sigma_i)),  with cov(z) = V diag(sigma_i^2) V^T,
  // folded into the encoder's last layer (W T, (b - mu) T) and the decoder's first (T^-1 W, b + mu W).
  void NormaliseCode(const MatrixXd& x) {
    const MatrixXd z = Encoder().Forward(x);
    const Eigen::RowVectorXd mu = z.colwise().mean();
    const MatrixXd centred = z.rowwise() - mu;
    const Eigen::SelfAdjointEigenSolver<MatrixXd> eig(centred.transpose() * centred / double(z.rows()));
    VectorXd sigma = eig.eigenvalues().cwiseMax(0).cwiseSqrt();
    sigma = sigma.cwiseMax(std::max(kMinCodeSd, kMinRelativeCodeSd * sigma.maxCoeff()));
    const MatrixXd t = eig.eigenvectors() * (std::sqrt(3.0) * sigma).cwiseInverse().asDiagonal();
    const MatrixXd t_inv = (std::sqrt(3.0) * sigma).asDiagonal() * eig.eigenvectors().transpose();
    std::vector<DenseLayer> l = autoencoder.layers();
    DenseLayer &enc = l[encoder_layers - 1], &dec = l[encoder_layers];
    enc.w = enc.w * t;
    enc.b = (enc.b - mu) * t;
    dec.b = dec.b + mu * dec.w;
    dec.w = t_inv * dec.w;
    if (auto net = Mlp::FromLayers(std::move(l)); net.ok()) autoencoder = std::move(*net);
  }

  static constexpr double kMinCodeSd = 1e-4;          // code units; the code starts O(1)
  static constexpr double kMinRelativeCodeSd = 1e-3;  // a flat direction is stretched at most 1000x
};

namespace {

// Payload, schema 1 (CBOR; every weight a binary little-endian matrix, core/cbor.h; nets as
// learn/mlp.h EncodeMlp):
//   {"inputs": [dimension names], "labels": [declared labels, maybe none], "updates": UPDATEs so far,
//    "classes": [{"name", "count": samples it last trained on,
//                 "encoder": D -> Z, "decoder": Z -> D, "discriminator": D -> 2 (softmax)}]}

constexpr int kMaxHiddenLayers = 16;
constexpr uint64_t kUpdateSalt = 0x5550444154450000ull;   // "UPDATE"
constexpr uint64_t kExtractSalt = 0x4558545241435400ull;  // "EXTRACT"

// splitmix64: decorrelates the seeds of successive operations.
uint64_t Mix(uint64_t a, uint64_t b) {
  uint64_t z = a + 0x9e3779b97f4a7c15ull * (b + 1);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

// Declared label sets compare as sets: "easy,hard" declares what "hard,easy" does.
bool SameSet(std::vector<std::string> a, std::vector<std::string> b) {
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  return a == b;
}

// Label names that differ only in case, spaces, '_' or '-' are taken for a naming mismatch.
std::string Fold(const std::string& s) {
  std::string out;
  for (unsigned char c : s)
    if (!std::isspace(c) && c != '_' && c != '-') out += char(std::tolower(c));
  return out;
}

MatrixXd Rows(const core::Dataset& d, const std::vector<long>& rows) {
  MatrixXd x(long(rows.size()), d.x.cols());
  for (size_t i = 0; i < rows.size(); i++) x.row(long(i)) = d.x.row(rows[i]);
  return x;
}

MatrixXd Stack(const std::vector<const MatrixXd*>& parts, long cols) {
  long n = 0;
  for (const auto* p : parts) n += p->rows();
  MatrixXd out(n, cols);
  long at = 0;
  for (const auto* p : parts) {
    out.middleRows(at, p->rows()) = *p;
    at += p->rows();
  }
  return out;
}

ReplayClass NewClass(const std::string& name, long dims, const ReplayLearnerOptions& o, Rng& rng) {
  ReplayClass c;
  c.name = name;
  // Encoder D-h1-..-hk-Z and decoder Z-hk-..-h1-D, ReLU inside (§V), linear code and reconstruction
  // (a ReLU there would cut off half of the code cube and clip the reconstruction at 0).
  std::vector<int> enc = {int(dims)};
  enc.insert(enc.end(), o.encoder_hidden.begin(), o.encoder_hidden.end());
  enc.push_back(o.latent);
  std::vector<int> dec(enc.rbegin(), enc.rend());
  const Mlp e(enc, Activation::kRelu, Activation::kLinear, rng);
  const Mlp d(dec, Activation::kRelu, Activation::kLinear, rng);
  std::vector<DenseLayer> ae = e.layers();
  ae.insert(ae.end(), d.layers().begin(), d.layers().end());
  c.autoencoder = *Mlp::FromLayers(std::move(ae));
  c.encoder_layers = e.layers().size();
  std::vector<int> dis = {int(dims)};
  dis.insert(dis.end(), o.discriminator_hidden.begin(), o.discriminator_hidden.end());
  dis.push_back(2);
  c.discriminator = Mlp(dis, Activation::kRelu, Activation::kSoftmax, rng);
  return c;
}

// f_l(x) for every row: the discriminator's "is l" probability.
VectorXd Belief(const ReplayClass& c, const MatrixXd& x) { return c.discriminator.Forward(x).col(0); }

// B_l = {d_l(s) | f_l(d_l(s)) > acceptance, s ∈ S}, |S| = n (Alg. 1 and 2).
MatrixXd Generate(const ReplayClass& c, int n, double acceptance, Rng& rng) {
  MatrixXd s(n, c.latent());
  for (long j = 0; j < s.cols(); j++)
    for (long i = 0; i < n; i++) s(i, j) = 2 * Uniform01(rng) - 1;
  const MatrixXd x = c.Decoder().Forward(s);
  const VectorXd f = Belief(c, x);
  std::vector<long> keep;
  for (long i = 0; i < n; i++)
    if (f[i] > acceptance && x.row(i).allFinite()) keep.push_back(i);
  MatrixXd out(long(keep.size()), x.cols());
  for (size_t i = 0; i < keep.size(); i++) out.row(long(i)) = x.row(keep[i]);
  return out;
}

double MaxReconstructionError(const ReplayClass& c, const MatrixXd& x) {
  return (c.autoencoder.Forward(x) - x).rowwise().norm().maxCoeff();
}

// Alg. 1, the inner loop for one class l against the others k: at most M epochs while some x ∈ C_l
// is reconstructed worse than δ, each an epoch of Adam on the autoencoder (reconstruction J) and on
// f_l (cross-entropy I over C_l as "l" and C_k as "not l"). The two nets share no weight, so
// minimising their sum is minimising each. Returns the epochs run.
long TrainClass(ReplayClass* c, const MatrixXd& positives, const MatrixXd& negatives, const ReplayLearnerOptions& o,
                Rng& rng) {
  const MatrixXd x = Stack({&positives, &negatives}, positives.cols());
  MatrixXd t = MatrixXd::Zero(x.rows(), 2);
  t.topRows(positives.rows()).col(0).setOnes();
  t.bottomRows(negatives.rows()).col(1).setOnes();
  VectorXd w;
  if (o.balance && negatives.rows() > 0) {
    w.resize(x.rows());
    w.head(positives.rows()).setConstant(double(x.rows()) / (2.0 * double(positives.rows())));
    w.tail(negatives.rows()).setConstant(double(x.rows()) / (2.0 * double(negatives.rows())));
  }
  Adam ae(c->autoencoder, AdamOptions{o.learning_rate}), dis(c->discriminator, AdamOptions{o.learning_rate});
  long epochs = 0;
  for (; epochs < o.epochs; epochs++) {
    if (MaxReconstructionError(*c, positives) <= o.delta) break;
    TrainEpoch(&c->autoencoder, &ae, positives, positives, Loss::kMeanSquaredError, o.batch_size, rng);
    TrainEpoch(&c->discriminator, &dis, x, t, Loss::kCrossEntropy, o.batch_size, rng, w);
  }
  return epochs;
}

struct Decoded {
  std::vector<std::string> inputs, labels;
  uint64_t updates = 0;
  std::vector<ReplayClass> classes;
};

Result<std::vector<std::string>> DistinctNames(const core::Json& j, const std::string& key, bool allow_empty_list) {
  RMX_ASSIGN_OR_RETURN(std::vector<std::string> names, core::StringsField(j, key));
  if (!allow_empty_list && names.empty()) return Status::Corrupt("no " + key);
  for (const auto& n : names)
    if (n.empty() || std::count(names.begin(), names.end(), n) > 1)
      return Status::Corrupt(key + " must be distinct, non-empty names");
  return names;
}

// kCorrupt naming the class and the problem.
Result<ReplayClass> DecodeClass(const core::Json& j, long dims) {
  ReplayClass c;
  RMX_ASSIGN_OR_RETURN(c.name, core::StringField(j, "name"));
  if (c.name.empty()) return Status::Corrupt("a class has an empty name");
  const std::string at = "class '" + c.name + "'";
  RMX_ASSIGN_OR_RETURN(c.count, core::IntField(j, "count"));
  if (c.count < 0) return Status::Corrupt(at + ": negative count");
  Mlp nets[3];
  const char* keys[3] = {"encoder", "decoder", "discriminator"};
  for (int i = 0; i < 3; i++) {
    RMX_ASSIGN_OR_RETURN(const core::Json* nj, core::Field(j, keys[i]));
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
  c.autoencoder = *Mlp::FromLayers(std::move(ae));
  c.encoder_layers = e.layers().size();
  c.discriminator = f;
  return c;
}

Result<Decoded> DecodePayload(const core::Bytes& payload) {
  RMX_ASSIGN_OR_RETURN(core::Json j, core::FromCbor(payload));
  Decoded d;
  RMX_ASSIGN_OR_RETURN(d.inputs, DistinctNames(j, "inputs", false));
  RMX_ASSIGN_OR_RETURN(d.labels, DistinctNames(j, "labels", true));
  RMX_ASSIGN_OR_RETURN(int64_t updates, core::IntField(j, "updates"));
  if (updates < 0) return Status::Corrupt("negative updates");
  d.updates = uint64_t(updates);
  RMX_ASSIGN_OR_RETURN(const core::Json* cj, core::Field(j, "classes"));
  if (!cj->is_array()) return Status::Corrupt("classes is not an array");
  for (const auto& c : *cj) {
    RMX_ASSIGN_OR_RETURN(ReplayClass rc, DecodeClass(c, long(d.inputs.size())));
    for (const auto& other : d.classes)
      if (other.name == rc.name) return Status::Corrupt("class '" + rc.name + "' appears twice");
    if (!d.labels.empty() && std::find(d.labels.begin(), d.labels.end(), rc.name) == d.labels.end())
      return Status::Corrupt("class '" + rc.name + "' is not one of its declared labels " + JoinNames(d.labels));
    d.classes.push_back(std::move(rc));
  }
  return d;
}

}  // namespace

Result<std::vector<int>> ParseLayerSizes(const std::string& text, const std::string& option) {
  std::vector<int> sizes;
  size_t at = 0;
  while (at < text.size()) {
    const size_t comma = std::min(text.find(',', at), text.size());
    const std::string item = text.substr(at, comma - at);
    size_t used = 0;
    long v = 0;
    try {
      v = std::stol(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    while (used < item.size() && std::isspace(static_cast<unsigned char>(item[used]))) used++;
    if (used == 0 || used != item.size() || v < 1 || v > 4096)
      return Status::InvalidArgument(option + ": '" + item + "' is not a layer size in 1..4096 (write e.g. \"30,30,15\")");
    sizes.push_back(int(v));
    at = comma + 1;
    if (comma + 1 == text.size()) return Status::InvalidArgument(option + ": trailing comma");
  }
  if (sizes.size() > size_t(kMaxHiddenLayers))
    return Status::InvalidArgument(option + ": at most " + std::to_string(kMaxHiddenLayers) + " hidden layers");
  return sizes;
}

ReplayLearner::ReplayLearner(LearnerContext ctx, ReplayLearnerOptions options)
    : ctx_(std::move(ctx)), options_(std::move(options)), inputs_(ctx_.inputs) {
  assert(options_.latent >= 1 && options_.samples >= 1 && options_.epochs >= 0 && options_.batch_size >= 1);
}

ReplayLearner::~ReplayLearner() = default;

bool ReplayLearner::Trained() const { return !classes_.empty(); }

std::vector<std::string> ReplayLearner::Classes() const {
  std::vector<std::string> out;
  for (const auto& c : classes_) out.push_back(c.name);
  return out;
}

MatrixXd ReplayLearner::KeepOutside(const MatrixXd& replayed, const MatrixXd& conflicting, double epsilon) {
  assert(replayed.cols() == conflicting.cols() || conflicting.rows() == 0);
  std::vector<long> keep;
  for (long i = 0; i < replayed.rows(); i++) {
    bool far = true;
    for (long k = 0; k < conflicting.rows() && far; k++) far = (replayed.row(i) - conflicting.row(k)).norm() > epsilon;
    if (far) keep.push_back(i);
  }
  MatrixXd out(long(keep.size()), replayed.cols());
  for (size_t i = 0; i < keep.size(); i++) out.row(long(i)) = replayed.row(keep[i]);
  return out;
}

Status ReplayLearner::Update(const core::Dataset& data) {
  RMX_RETURN_IF_ERROR(data.Validate());
  if (data.empty()) return Status::InvalidArgument("UPDATE needs at least one new sample");
  const std::vector<std::string>& inputs = inputs_.empty() ? data.features : inputs_;
  if (data.features != inputs)
    return Status::InvalidArgument("features " + JoinNames(data.features) + " do not match the inputs " + JoinNames(inputs));
  for (long i = 0; i < data.size(); i++) {
    const std::string& label = data.labels[size_t(i)];
    if (label.empty() || !data.x.row(i).allFinite())
      return Status::InvalidArgument("row " + std::to_string(i) + " is unlabelled or holds a NaN");
    if (!options_.labels.empty() && std::find(options_.labels.begin(), options_.labels.end(), label) == options_.labels.end())
      return Status::InvalidArgument("label '" + label + "' is not one of the declared labels " + JoinNames(options_.labels));
  }
  const long dims = long(inputs.size());
  Rng rng(Mix(ctx_.seed ^ kUpdateSalt, updates_));

  // The classes after this UPDATE: the known ones, then new labels in first-seen order.
  std::vector<ReplayClass> next = classes_;
  for (long i = 0; i < data.size(); i++) {
    const std::string& label = data.labels[size_t(i)];
    if (std::none_of(next.begin(), next.end(), [&](const ReplayClass& c) { return c.name == label; }))
      next.push_back(NewClass(label, dims, options_, rng));
  }
  const size_t n = next.size();
  std::vector<std::vector<long>> rows(n);
  for (long i = 0; i < data.size(); i++)
    for (size_t l = 0; l < n; l++)
      if (next[l].name == data.labels[size_t(i)]) rows[l].push_back(i);

  ReplayUpdateTrace trace;
  std::vector<MatrixXd> a(n), c(n);
  for (size_t l = 0; l < n; l++) a[l] = Rows(data, rows[l]);
  for (size_t l = 0; l < n; l++) {
    ReplayUpdateTrace::PerClass pc;
    pc.label = next[l].name;
    pc.new_samples = a[l].rows();
    MatrixXd b = l < classes_.size() ? Generate(next[l], options_.samples, options_.acceptance, rng) : MatrixXd(0, dims);
    pc.generated = b.rows();
    // C_l = A_l ∪ {b ∈ B_l | ∀a ∈ A_k, k ≠ l: ||b - a|| > ε}
    std::vector<const MatrixXd*> others;
    for (size_t k = 0; k < n; k++)
      if (k != l) others.push_back(&a[k]);
    pc.kept = KeepOutside(b, Stack(others, dims), options_.epsilon);
    pc.deleted = b.rows() - pc.kept.rows();
    c[l] = Stack({&a[l], &pc.kept}, dims);
    trace.classes.push_back(std::move(pc));
  }

  // A class left with no sample was wholly overwritten by other classes' new data: it is dropped
  // rather than kept with a discriminator that would still claim its old region.
  std::vector<ReplayClass> kept_classes;
  std::vector<MatrixXd> kept_c;
  std::vector<ReplayUpdateTrace::PerClass> kept_trace;
  for (size_t l = 0; l < n; l++) {
    if (c[l].rows() == 0) {
      trace.dropped.push_back(next[l].name);
      continue;
    }
    kept_classes.push_back(std::move(next[l]));
    kept_c.push_back(std::move(c[l]));
    kept_trace.push_back(std::move(trace.classes[l]));
  }
  for (size_t l = 0; l < kept_classes.size(); l++) {
    std::vector<const MatrixXd*> negatives;
    for (size_t k = 0; k < kept_classes.size(); k++)
      if (k != l) negatives.push_back(&kept_c[k]);
    kept_trace[l].epochs = TrainClass(&kept_classes[l], kept_c[l], Stack(negatives, dims), options_, rng);
    if (options_.whiten_code) kept_classes[l].NormaliseCode(kept_c[l]);
    kept_classes[l].count = kept_c[l].rows();
  }
  auto finite = [](const Mlp& net) {
    return std::all_of(net.layers().begin(), net.layers().end(),
                       [](const DenseLayer& l) { return l.w.allFinite() && l.b.allFinite(); });
  };
  for (const auto& cl : kept_classes)
    if (!finite(cl.autoencoder) || !finite(cl.discriminator))
      return Status::Internal("UPDATE diverged (a weight is not finite); learner unchanged");
  trace.classes = std::move(kept_trace);

  inputs_ = inputs;
  classes_ = std::move(kept_classes);
  trace_ = std::move(trace);
  updates_++;
  return Status::Ok();
}

Status ReplayLearner::Train(const core::Dataset& batch) {
  RMX_RETURN_IF_ERROR(batch.Validate());
  const std::vector<std::string>& inputs = inputs_.empty() ? batch.features : inputs_;
  if (inputs.empty()) return Status::InvalidArgument("training batch has no features");
  if (batch.features != inputs)
    return Status::InvalidArgument("batch features " + JoinNames(batch.features) + " do not match the inputs " +
                                   JoinNames(inputs));
  std::vector<long> usable;
  for (long i = 0; i < batch.size(); i++) {
    const std::string& label = batch.labels[size_t(i)];
    if (!label.empty() && batch.x.row(i).allFinite()) usable.push_back(i);
  }
  const long skipped = batch.size() - long(usable.size());
  if (usable.empty())
    return Status::InvalidArgument("no usable training row (" + std::to_string(skipped) + " unlabelled or with NaN)");
  core::Dataset d;
  d.features = batch.features;
  d.x = Rows(batch, usable);
  for (long i : usable) d.labels.push_back(batch.labels[size_t(i)]);
  RMX_RETURN_IF_ERROR(Update(d));
  train_calls_++;
  skipped_rows_ += skipped;
  return Status::Ok();
}

core::Dataset ReplayLearner::Extract(uint64_t seed) const {
  core::Dataset d;
  d.features = inputs_;
  d.x.resize(0, long(inputs_.size()));
  Rng rng(seed);
  std::vector<MatrixXd> parts;
  for (const auto& c : classes_) {
    parts.push_back(Generate(c, options_.samples, options_.acceptance, rng));
    d.labels.insert(d.labels.end(), size_t(parts.back().rows()), c.name);
  }
  std::vector<const MatrixXd*> ptrs;
  for (const auto& p : parts) ptrs.push_back(&p);
  d.x = Stack(ptrs, long(inputs_.size()));
  return d;
}

Status ReplayLearner::CheckObservation(const core::Observation& obs) const {
  if (!Trained()) return Status::FailedPrecondition("replay learner '" + ctx_.name + "' is not trained");
  if (!obs.features.empty() && obs.features != inputs_)
    return Status::InvalidArgument("observation features " + JoinNames(obs.features) + " do not match the inputs " +
                                   JoinNames(inputs_));
  if (obs.x.size() != long(inputs_.size()))
    return Status::InvalidArgument("observation has " + std::to_string(obs.x.size()) + " values, expected " +
                                   std::to_string(inputs_.size()) + " " + JoinNames(inputs_));
  if (!obs.x.allFinite()) return Status::InvalidArgument("observation holds a NaN or infinite value");
  return Status::Ok();
}

Result<core::Prediction> ReplayLearner::Predict(const core::Observation& obs) const {
  RMX_RETURN_IF_ERROR(CheckObservation(obs));
  const MatrixXd x = obs.x.transpose();
  core::Prediction p;
  double best = -1;
  for (const auto& c : classes_) {
    const double f = Belief(c, x)[0];
    p.scores.emplace_back(c.name, f);
    if (f > best) best = f, p.label = c.name;  // F(x) = argmax_l f_l(x) (§IV)
  }
  p.value = p.certainty = best;
  return p;
}

Result<core::Model> ReplayLearner::Snapshot() const {
  if (inputs_.empty()) return Status::FailedPrecondition("replay learner '" + ctx_.name + "' has no feature space yet");
  core::Json classes = core::Json::array();
  for (const auto& c : classes_)
    classes.push_back({{"name", c.name},
                       {"count", c.count},
                       {"encoder", EncodeMlp(c.Encoder())},
                       {"decoder", EncodeMlp(c.Decoder())},
                       {"discriminator", EncodeMlp(c.discriminator)}});
  const core::Json payload = {
      {"inputs", inputs_}, {"labels", options_.labels}, {"updates", updates_}, {"classes", std::move(classes)}};
  core::Model m;
  m.kind = std::string(kReplayKind);
  m.schema = kReplaySchema;
  m.feature_space = inputs_;
  m.provenance = provenance_;
  m.payload = core::ToCbor(payload);
  return m;
}

Status ReplayLearner::Restore(const core::Model& model) {
  RMX_RETURN_IF_ERROR(CheckKindAndSchema(model, kReplayKind, kReplaySchema));
  auto decoded = DecodePayload(model.payload);
  if (!decoded.ok()) return decoded.status().Annotate("replay model");
  if (decoded->inputs != model.feature_space)
    return Status::Corrupt("replay model: payload inputs " + JoinNames(decoded->inputs) + " differ from its feature space " +
                           JoinNames(model.feature_space));
  if (!ctx_.inputs.empty() && decoded->inputs != ctx_.inputs)
    return Status::InvalidArgument("replay model's feature space " + JoinNames(decoded->inputs) +
                                   " does not match this learner's inputs " + JoinNames(ctx_.inputs));
  if (!options_.labels.empty() && !decoded->labels.empty() && !SameSet(decoded->labels, options_.labels))
    return Status::InvalidArgument("replay model declares labels " + JoinNames(decoded->labels) + ", this learner " +
                                   JoinNames(options_.labels));
  if (options_.labels.empty()) options_.labels = decoded->labels;
  inputs_ = std::move(decoded->inputs);
  classes_ = std::move(decoded->classes);
  updates_ = decoded->updates;
  provenance_ = model.provenance;
  trace_ = {};
  return Status::Ok();
}

Result<MergeReport> ReplayLearner::Merge(const core::Model& peer, const core::Mapping& mapping) {
  const std::string id = core::ModelId(peer.owner, peer.learner, peer.version);
  bool identity = mapping.scalars.empty();
  for (const auto& [from, to] : mapping.pairs) identity &= from == to;
  if (!identity)
    return Status::InvalidArgument("replay models merge only under the identity mapping, not " + mapping.Id());
  LearnerContext scratch_ctx;
  scratch_ctx.name = peer.learner;
  ReplayLearner source(scratch_ctx, options_);
  source.options_.labels.clear();  // the peer's own declaration, from its payload
  RMX_RETURN_IF_ERROR(source.Restore(peer).Annotate("peer model " + id));
  if (!inputs_.empty() && source.inputs_ != inputs_)
    return Status::InvalidArgument("peer model " + id + " is in the feature space " + JoinNames(source.inputs_) +
                                   ", this learner in " + JoinNames(inputs_));
  const std::vector<std::string>& peer_labels = source.options_.labels;
  if (!options_.labels.empty() && !peer_labels.empty() && !SameSet(peer_labels, options_.labels))
    return Status::InvalidArgument("peer model " + id + " declares labels " + JoinNames(peer_labels) + ", this learner " +
                                   JoinNames(options_.labels));
  std::vector<std::string> own = options_.labels;
  for (const auto& c : classes_) own.push_back(c.name);
  for (const auto& c : source.classes_) {
    if (!options_.labels.empty() && std::find(options_.labels.begin(), options_.labels.end(), c.name) == options_.labels.end())
      return Status::InvalidArgument("peer model " + id + " has the label '" + c.name + "', not one of " +
                                     JoinNames(options_.labels));
    for (const auto& o : own)
      if (o != c.name && Fold(o) == Fold(c.name))
        return Status::InvalidArgument("peer model " + id + " has the label '" + c.name + "' where this learner has '" +
                                       o + "'");
  }

  MergeReport report;
  if (!source.Trained()) {
    report.summary = "peer model " + id + " has no trained class: nothing to merge";
    return report;
  }
  // The peer's options do not travel: N and the acceptance threshold of EXTRACT are this learner's.
  source.options_ = options_;
  const core::Dataset extracted = source.Extract(Mix(ctx_.seed ^ kExtractSalt, updates_));
  if (extracted.empty()) {
    report.summary = "no sample decoded from peer model " + id + " passed its discriminators: nothing to merge";
    return report;
  }
  RMX_RETURN_IF_ERROR(Update(extracted).Annotate("merge " + id));
  merges_++;

  core::Provenance p = provenance_;
  p.sources.erase(std::remove_if(p.sources.begin(), p.sources.end(),
                                 [&](const core::ModelSource& s) { return s.owner == peer.owner && s.learner == peer.learner; }),
                  p.sources.end());
  p.sources.push_back({peer.owner, peer.learner, peer.version, mapping.Id()});
  p.chain_depth = std::max(p.chain_depth, peer.provenance.chain_depth + 1);
  provenance_ = p;

  long replayed = 0, deleted = 0;
  for (const auto& c : trace_.classes) replayed += c.kept.rows(), deleted += c.deleted;
  report.changed = true;
  report.provenance = std::move(p);
  report.summary = "UPDATE(EXTRACT(" + id + ")): " + std::to_string(extracted.size()) + " extracted, " +
                   std::to_string(replayed) + " replayed, " + std::to_string(deleted) + " deleted within epsilon" +
                   (trace_.dropped.empty() ? "" : ", dropped " + JoinNames(trace_.dropped));
  return report;
}

LearnerStats ReplayLearner::Stats() const {
  LearnerStats s;
  for (const auto& c : classes_) s.trained_instances += c.count;
  s.train_calls = train_calls_;
  long generated = 0, deleted = 0;
  for (const auto& c : trace_.classes) generated += c.generated, deleted += c.deleted;
  s.figures = {{"classes", double(classes_.size())},  {"updates", double(updates_)},
               {"merges", double(merges_)},           {"last_generated", double(generated)},
               {"last_deleted", double(deleted)},     {"skipped_rows", double(skipped_rows_)}};
  return s;
}

KindInfo ReplayLearnerKind() {
  KindInfo k;
  k.kind = std::string(kReplayKind);
  k.description = "per-class autoencoders and discriminators merged by generative replay with deletion "
                  "(ENSGENDEL, Szadkowski et al. 2020)";
  k.schema = kReplaySchema;
  const ReplayLearnerOptions d;
  // clang-format off
  k.options = {
      {"discriminator_hidden", core::OptionType::kString, std::string("30,30,15"),
       "hidden layer sizes of each class's discriminator (inputs-...-2)", 0, 0, {}},
      {"encoder_hidden", core::OptionType::kString, std::string("30,30,15"),
       "hidden layer sizes of each class's encoder (inputs-...-latent); the decoder mirrors them", 0, 0, {}},
      {"latent", core::OptionType::kInt, int64_t{d.latent}, "size Z of the autoencoder's code", 1, 64, {}},
      {"learning_rate", core::OptionType::kNumber, d.learning_rate, "Adam's learning rate", 1e-9, 1, {}},
      {"delta", core::OptionType::kNumber, d.delta,
       "delta: a class stops training once every sample is reconstructed within it", 0, 1e9, {}},
      {"samples", core::OptionType::kInt, int64_t{d.samples},
       "N: latent samples drawn per class to replay and to extract", 1, 1e6, {}},
      {"epochs", core::OptionType::kInt, int64_t{d.epochs}, "M: at most this many epochs per class and update", 0, 1e6, {}},
      {"epsilon", core::OptionType::kNumber, d.epsilon,
       "epsilon: replayed samples this close to new data of another class are deleted", 0, 1e9, {}},
      {"acceptance", core::OptionType::kNumber, d.acceptance,
       "a decoded sample is replayed or extracted when its discriminator exceeds this", 0, 0.999999, {}},
      {"batch_size", core::OptionType::kInt, int64_t{d.batch_size}, "rows per Adam step", 1, 65536, {}},
      {"balance", core::OptionType::kBool, d.balance,
       "weight each discriminator's positives and negatives equally (many classes)", 0, 0, {}},
      {"whiten_code", core::OptionType::kBool, d.whiten_code,
       "after training, re-parametrise each class's code so that its samples' codes fill [-1,1]^Z, the cube "
       "replay and extraction sample (off: the paper's literal generator)", 0, 0, {}},
      {"labels", core::OptionType::kString, std::string(),
       "comma-separated label set; a label outside it is refused in training and merging (empty: any)", 0, 0, {}},
  };
  // clang-format on
  k.create = [](const LearnerContext& ctx, const core::Options& o) -> std::unique_ptr<Learner> {
    ReplayLearnerOptions opts;
    auto disc = ParseLayerSizes(o.GetString("discriminator_hidden"), "discriminator_hidden");
    auto enc = ParseLayerSizes(o.GetString("encoder_hidden"), "encoder_hidden");
    for (const auto* r : {&disc, &enc})
      if (!r->ok()) {
        // Registry::Create can only say "failed to create"; this names the option.
        spdlog::error("replay learner {}: {}", ctx.name, r->status().message());
        return nullptr;
      }
    opts.discriminator_hidden = *disc;
    opts.encoder_hidden = *enc;
    opts.latent = int(o.GetInt("latent"));
    opts.learning_rate = o.GetNumber("learning_rate");
    opts.delta = o.GetNumber("delta");
    opts.samples = int(o.GetInt("samples"));
    opts.epochs = int(o.GetInt("epochs"));
    opts.epsilon = o.GetNumber("epsilon");
    opts.acceptance = o.GetNumber("acceptance");
    opts.batch_size = int(o.GetInt("batch_size"));
    opts.balance = o.GetBool("balance");
    opts.whiten_code = o.GetBool("whiten_code");
    const std::string labels = o.GetString("labels");
    for (size_t at = 0; at < labels.size();) {
      const size_t comma = std::min(labels.find(',', at), labels.size());
      std::string item = labels.substr(at, comma - at);
      item.erase(0, item.find_first_not_of(' '));
      item.erase(item.find_last_not_of(' ') + 1);
      if (item.empty() || std::count(opts.labels.begin(), opts.labels.end(), item)) {
        spdlog::error("replay learner {}: labels: '{}' must be distinct, non-empty names", ctx.name, labels);
        return nullptr;
      }
      opts.labels.push_back(item);
      at = comma + 1;
    }
    return std::make_unique<ReplayLearner>(ctx, std::move(opts));
  };
  return k;
}

}  // namespace rmx::learn
