#include "learn/object_svm_codec.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "core/cbor.h"

namespace rmx::learn {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using Classifier = ObjectSvmState::Classifier;
using Transferred = ObjectSvmState::Transferred;

const char* KernelName(SvmKernel k) { return k == SvmKernel::kLinear ? "linear" : "rbf"; }

std::string Shortest(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

long IndexOf(const std::vector<std::string>& v, const std::string& s) {
  const auto it = std::find(v.begin(), v.end(), s);
  return it == v.end() ? -1 : long(it - v.begin());
}

std::string Bytes(const double* p, long n) { return std::string(reinterpret_cast<const char*>(p), size_t(n) * sizeof(double)); }

// The support vectors of every classifier, each distinct (values, imputation, label) one once.
struct Pool {
  MatrixXd sv, imputed, imputed_var;  // d × n
  std::vector<std::string> labels;
  std::vector<std::vector<long>> index;  // per classifier, per distinct support vector: its column
  std::vector<VectorXd> alpha;           // per classifier, summed over its repeats
};

Pool BuildPool(const ObjectSvmState& s, long d) {
  Pool p;
  std::map<std::string, long> seen;
  std::vector<VectorXd> sv, imp, var;
  for (const auto& c : s.classifiers) {
    std::vector<long> index;
    std::vector<double> alpha;
    for (long i = 0; i < c.sv.cols(); i++) {
      const VectorXd a = c.sv.col(i), b = c.imputed.col(i), v = c.imputed_var.col(i);
      std::string key = Bytes(a.data(), d) + Bytes(b.data(), d) + Bytes(v.data(), d) + c.sv_labels[size_t(i)];
      auto [it, added] = seen.emplace(std::move(key), long(sv.size()));
      if (added) {
        sv.push_back(a), imp.push_back(b), var.push_back(v);
        p.labels.push_back(c.sv_labels[size_t(i)]);
      }
      const auto at = std::find(index.begin(), index.end(), it->second);
      if (at == index.end()) {
        index.push_back(it->second);
        alpha.push_back(c.alpha[i]);
      } else {
        alpha[size_t(at - index.begin())] += c.alpha[i];  // the same column twice: one term of f
      }
    }
    p.index.push_back(std::move(index));
    p.alpha.push_back(Eigen::Map<VectorXd>(alpha.data(), long(alpha.size())));
  }
  p.sv.resize(d, long(sv.size()));
  p.imputed.resize(d, long(sv.size()));
  p.imputed_var.resize(d, long(sv.size()));
  for (size_t i = 0; i < sv.size(); i++) {
    p.sv.col(long(i)) = sv[i];
    p.imputed.col(long(i)) = imp[i];
    p.imputed_var.col(long(i)) = var[i];
  }
  return p;
}

core::Json SourceJson(const core::ModelSource& s) {
  return {{"owner", s.owner}, {"learner", s.learner}, {"version", s.version}, {"mapping", s.mapping}};
}

bool AnyInfinite(const MatrixXd& m) { return m.array().isInf().any(); }

template <typename T>
bool AnyPresent(const T* p, long n) {
  for (long k = 0; k < n; k++)
    if (!std::isnan(p[k])) return true;
  return false;
}

// Distinct, non-empty names; kCorrupt naming `what` otherwise.
Status CheckNames(const std::vector<std::string>& names, const std::string& what) {
  for (const auto& n : names)
    if (n.empty() || std::count(names.begin(), names.end(), n) > 1)
      return Status::Corrupt(what + " must be distinct, non-empty names");
  return Status::Ok();
}

Result<std::vector<long>> ReadIndices(const core::Json& obj, const std::string& key, long bound) {
  RMX_ASSIGN_OR_RETURN(const core::Json* f, core::Field(obj, key));
  if (!f->is_array()) return Status::Corrupt("field '" + key + "' is not an array");
  std::vector<long> out;
  for (const auto& e : *f) {
    if (!e.is_number_integer()) return Status::Corrupt("field '" + key + "' holds a non-integer");
    const int64_t v = e.get<int64_t>();
    if (v < 0 || v >= bound) return Status::Corrupt("field '" + key + "' holds an index out of range");
    out.push_back(long(v));
  }
  return out;
}

Result<core::ModelSource> DecodeSource(const core::Json& j) {
  core::ModelSource s;
  RMX_ASSIGN_OR_RETURN(s.owner, core::StringField(j, "owner"));
  RMX_ASSIGN_OR_RETURN(s.learner, core::StringField(j, "learner"));
  RMX_ASSIGN_OR_RETURN(int64_t version, core::IntField(j, "version"));
  RMX_ASSIGN_OR_RETURN(s.mapping, core::StringField(j, "mapping"));
  if (s.owner.empty() || s.learner.empty() || version < 0) return Status::Corrupt("a source is incomplete");
  s.version = uint64_t(version);
  return s;
}

// The pool read back: support vectors with their imputations, checked against each other.
Result<Pool> DecodePool(const core::Json& j, const std::vector<std::string>& classes, long d, uint32_t schema) {
  Pool pool;
  RMX_ASSIGN_OR_RETURN(const core::Json* svj, core::Field(j, "support_vectors"));
  RMX_ASSIGN_OR_RETURN(pool.sv, core::ReadMatrix(*svj, "support_vectors", d));
  if (AnyInfinite(pool.sv)) return Status::Corrupt("a support vector holds an infinite value");
  const long n = pool.sv.cols();
  pool.imputed = MatrixXd::Constant(d, n, NAN);
  pool.imputed_var = MatrixXd::Zero(d, n);
  if (schema >= 2) {
    RMX_ASSIGN_OR_RETURN(const core::Json* ij, core::Field(j, "imputed"));
    RMX_ASSIGN_OR_RETURN(pool.imputed, core::ReadMatrix(*ij, "imputed", d, n));
    RMX_ASSIGN_OR_RETURN(const core::Json* vj, core::Field(j, "imputed_var"));
    RMX_ASSIGN_OR_RETURN(pool.imputed_var, core::ReadMatrix(*vj, "imputed_var", d, n));
    for (long i = 0; i < n; i++)
      for (long k = 0; k < d; k++) {
        const bool imputed = !std::isnan(pool.imputed(k, i));
        if (imputed && (!std::isnan(pool.sv(k, i)) || !std::isfinite(pool.imputed(k, i)) ||
                        !(pool.imputed_var(k, i) > 0) || !std::isfinite(pool.imputed_var(k, i))))
          return Status::Corrupt("an imputed support vector value is inconsistent");
        if (!imputed && pool.imputed_var(k, i) != 0) return Status::Corrupt("a variance without an imputed value");
      }
  }
  RMX_ASSIGN_OR_RETURN(std::vector<long> sv_labels, ReadIndices(j, "sv_labels", long(classes.size())));
  if (long(sv_labels.size()) != n)
    return Status::Corrupt(std::to_string(sv_labels.size()) + " sv_labels for " + std::to_string(n) + " support vectors");
  for (long l : sv_labels) pool.labels.push_back(classes[size_t(l)]);
  return pool;
}

Result<FeatureFill> DecodeFill(const core::Json& j, long d) {
  FeatureFill f{VectorXd::Constant(d, NAN), VectorXd::Zero(d)};
  if (!j.contains("fill_mean")) return f;
  RMX_ASSIGN_OR_RETURN(f.mean, core::ReadVector(j["fill_mean"], "fill_mean", d));
  RMX_ASSIGN_OR_RETURN(const core::Json* vj, core::Field(j, "fill_var"));
  RMX_ASSIGN_OR_RETURN(f.var, core::ReadVector(*vj, "fill_var", d));
  for (long k = 0; k < d; k++)
    if (f.mean.array().isInf()[k] || !std::isfinite(f.var[k]) || f.var[k] < 0 || (std::isnan(f.mean[k]) && f.var[k] != 0))
      return Status::Corrupt("fill is inconsistent");
  return f;
}

Result<Classifier> DecodeClassifier(const core::Json& j, const std::string& cls, const Pool& pool, long d) {
  const auto bad = [&](const std::string& why) { return Status::Corrupt("classifier of '" + cls + "': " + why); };
  Classifier c;
  RMX_ASSIGN_OR_RETURN(std::string kernel, core::StringField(j, "kernel"));
  if (kernel == "rbf") c.kernel.type = SvmKernel::kRbf;
  else if (kernel == "linear") c.kernel.type = SvmKernel::kLinear;
  else return bad("unknown kernel '" + kernel + "'");
  RMX_ASSIGN_OR_RETURN(c.kernel.gamma, core::NumberField(j, "gamma"));
  if (!std::isfinite(c.kernel.gamma) || c.kernel.gamma < 0 || (c.kernel.type == SvmKernel::kRbf && c.kernel.gamma == 0))
    return bad("gamma " + Shortest(c.kernel.gamma) + " is out of range");
  if (j.contains("temperature")) {
    RMX_ASSIGN_OR_RETURN(c.temperature, core::NumberField(j, "temperature"));
    if (!std::isfinite(c.temperature) || c.temperature < 0) return bad("temperature is out of range");
  }
  RMX_ASSIGN_OR_RETURN(c.rho, core::NumberField(j, "rho"));
  if (std::isnan(c.rho) || c.rho == -INFINITY) return bad("rho is not finite");
  RMX_ASSIGN_OR_RETURN(std::vector<long> index, ReadIndices(j, "sv", pool.sv.cols()));
  std::vector<long> sorted = index;
  std::sort(sorted.begin(), sorted.end());
  if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end()) return bad("a support vector appears twice");
  RMX_ASSIGN_OR_RETURN(const core::Json* aj, core::Field(j, "alpha"));
  RMX_ASSIGN_OR_RETURN(c.alpha, core::ReadVector(*aj, "alpha"));
  if (c.alpha.size() != long(index.size()))
    return bad(std::to_string(c.alpha.size()) + " alphas for " + std::to_string(index.size()) + " support vectors");
  if (!c.alpha.allFinite()) return bad("an alpha is not finite");
  auto fill = DecodeFill(j, d);
  if (!fill.ok()) return bad(fill.status().message());
  c.fill = std::move(fill).value();
  const long k = long(index.size());
  c.sv.resize(d, k), c.imputed.resize(d, k), c.imputed_var.resize(d, k);
  for (long i = 0; i < k; i++) {
    c.sv.col(i) = pool.sv.col(index[size_t(i)]);
    c.imputed.col(i) = pool.imputed.col(index[size_t(i)]);
    c.imputed_var.col(i) = pool.imputed_var.col(index[size_t(i)]);
    c.sv_labels.push_back(pool.labels[size_t(index[size_t(i)])]);
  }
  if (c.temperature > 0 && (c.sv.array() < 0 || c.sv.array() > 1).any())
    return bad("a membership outside [0, 1] under a temperature");
  if (j.contains("source")) {
    auto s = DecodeSource(j["source"]);
    if (!s.ok()) return bad(s.status().message());
    c.source = std::move(s).value();
  }
  return c;
}

Result<Transferred> DecodeTransferred(const core::Json& gj, long d) {
  Transferred g;
  RMX_ASSIGN_OR_RETURN(const core::Json* sj, core::Field(gj, "source"));
  RMX_ASSIGN_OR_RETURN(g.source, DecodeSource(*sj));
  const std::string what = "transferred instances of " + g.source.owner + "/" + g.source.learner;
  RMX_ASSIGN_OR_RETURN(const core::Json* xj, core::Field(gj, "x"));
  RMX_ASSIGN_OR_RETURN(MatrixXd x, core::ReadMatrix(*xj, what, d));
  if (AnyInfinite(x)) return Status::Corrupt(what + ": an infinite value");
  for (long i = 0; i < x.cols(); i++)
    if (!AnyPresent(x.col(i).data(), d)) return Status::Corrupt(what + ": an instance has no present value");
  RMX_ASSIGN_OR_RETURN(g.labels, core::StringsField(gj, "labels"));
  if (long(g.labels.size()) != x.cols())
    return Status::Corrupt(what + ": " + std::to_string(g.labels.size()) + " labels for " + std::to_string(x.cols()) +
                           " instances");
  for (const auto& l : g.labels)
    if (l.empty()) return Status::Corrupt(what + ": an empty label");
  g.x = x.transpose();
  return g;
}

}  // namespace

KernelInputs ObjectSvmState::Classifier::SupportInputs() const {
  KernelInputs in{MatrixXd(sv.rows(), sv.cols()), imputed_var};
  for (long i = 0; i < sv.cols(); i++)
    for (long k = 0; k < sv.rows(); k++)
      in.mean(k, i) = std::isnan(sv(k, i)) ? imputed(k, i) : MembershipTransform(sv(k, i), temperature);
  return in;
}

core::Bytes EncodeObjectSvm(const ObjectSvmState& s, const std::vector<std::string>& inputs) {
  const long d = long(inputs.size());
  const Pool pool = BuildPool(s, d);
  std::vector<int64_t> sv_labels;
  for (const auto& l : pool.labels) sv_labels.push_back(IndexOf(s.classes, l));
  core::Json classifiers = core::Json::array();
  for (size_t i = 0; i < s.classifiers.size(); i++) {
    const Classifier& c = s.classifiers[i];
    core::Json j = {{"kernel", KernelName(c.kernel.type)},
                    {"gamma", c.kernel.gamma},
                    {"temperature", c.temperature},
                    {"rho", c.rho},
                    {"sv", pool.index[i]},
                    {"alpha", core::BinaryVector(pool.alpha[i])},
                    {"fill_mean", core::BinaryVector(c.fill.mean.size() == d ? c.fill.mean : VectorXd::Constant(d, NAN))},
                    {"fill_var", core::BinaryVector(c.fill.var.size() == d ? c.fill.var : VectorXd::Zero(d))}};
    if (c.source) j["source"] = SourceJson(*c.source);
    classifiers.push_back(std::move(j));
  }
  core::Json transferred = core::Json::array();
  for (const auto& g : s.transferred)
    transferred.push_back(
        {{"source", SourceJson(g.source)}, {"x", core::BinaryMatrix(g.x.transpose())}, {"labels", g.labels}});
  const core::Json payload = {{"inputs", inputs},
                              {"classes", s.classes},
                              {"support_vectors", core::BinaryMatrix(pool.sv)},
                              {"imputed", core::BinaryMatrix(pool.imputed)},
                              {"imputed_var", core::BinaryMatrix(pool.imputed_var)},
                              {"sv_labels", sv_labels},
                              {"classifiers", classifiers},
                              {"transferred", transferred},
                              {"trained_instances", s.trained_instances},
                              {"basis", s.basis}};
  return core::ToCbor(payload);
}

Result<DecodedObjectSvm> DecodeObjectSvm(const core::Bytes& payload, uint32_t schema) {
  RMX_ASSIGN_OR_RETURN(core::Json j, core::FromCbor(payload));
  DecodedObjectSvm out;
  ObjectSvmState& s = out.state;
  RMX_ASSIGN_OR_RETURN(out.inputs, core::StringsField(j, "inputs"));
  if (out.inputs.empty()) return Status::Corrupt("no inputs");
  RMX_RETURN_IF_ERROR(CheckNames(out.inputs, "inputs"));
  const long d = long(out.inputs.size());
  RMX_ASSIGN_OR_RETURN(s.classes, core::StringsField(j, "classes"));
  RMX_RETURN_IF_ERROR(CheckNames(s.classes, "classes"));
  RMX_ASSIGN_OR_RETURN(Pool pool, DecodePool(j, s.classes, d, schema));

  RMX_ASSIGN_OR_RETURN(const core::Json* cj, core::Field(j, "classifiers"));
  if (!cj->is_array() || cj->size() != s.classes.size())
    return Status::Corrupt("expected " + std::to_string(s.classes.size()) + " classifiers, one per class");
  for (size_t i = 0; i < s.classes.size(); i++) {
    RMX_ASSIGN_OR_RETURN(Classifier c, DecodeClassifier((*cj)[i], s.classes[i], pool, d));
    s.classifiers.push_back(std::move(c));
  }
  RMX_ASSIGN_OR_RETURN(const core::Json* tj, core::Field(j, "transferred"));
  if (!tj->is_array()) return Status::Corrupt("transferred is not an array");
  for (const auto& gj : *tj) {
    RMX_ASSIGN_OR_RETURN(Transferred g, DecodeTransferred(gj, d));
    for (const auto& other : s.transferred)
      if (other.source.owner == g.source.owner && other.source.learner == g.source.learner)
        return Status::Corrupt("transferred instances of " + g.source.owner + "/" + g.source.learner + " appear twice");
    s.transferred.push_back(std::move(g));
  }
  RMX_ASSIGN_OR_RETURN(int64_t trained, core::IntField(j, "trained_instances"));
  if (trained < 0) return Status::Corrupt("trained_instances is negative");
  s.trained_instances = long(trained);
  if (schema >= 2) {
    RMX_ASSIGN_OR_RETURN(s.basis, core::StringField(j, "basis"));
  }
  return out;
}

}  // namespace rmx::learn
