#include <algorithm>
#include <map>

#include "learn/model_checks.h"
#include "learn/object_svm_internal.h"

namespace rmx::learn::object_svm {



Result<Translation> MakeTranslation(const std::vector<std::string>& peer, const std::vector<std::string>& own,
                                    const core::Mapping& m) {
  Translation t;
  t.own_index.assign(peer.size(), -1);
  if (m.pairs.empty() && m.version == 0) {  // the identity: equal names
    for (size_t j = 0; j < peer.size(); j++) t.own_index[j] = IndexOf(own, peer[j]);
  } else {
    std::vector<std::string> unknown;
    for (const auto& [p, o] : m.pairs) {
      if (IndexOf(peer, p) < 0) unknown.push_back("'" + p + "' (not a feature of the peer's model)");
      if (IndexOf(own, o) < 0) unknown.push_back("'" + o + "' (not an input of this learner)");
    }
    if (!unknown.empty())
      return Status::InvalidArgument("mapping " + m.Id() + " names features in neither space: " + JoinNames(unknown));
    for (const auto& [p, o] : m.pairs) t.own_index[size_t(IndexOf(peer, p))] = IndexOf(own, o);
  }
  std::vector<int> hits(own.size(), 0);
  for (long k : t.own_index) {
    if (k < 0) continue;
    if (++hits[size_t(k)] > 1)
      return Status::InvalidArgument("mapping " + m.Id() + " maps two peer features onto '" + own[size_t(k)] + "'");
    t.mapped++;
  }
  if (t.mapped == 0)
    return Status::InvalidArgument("no mapped feature: mapping " + m.Id() + " maps none of the peer model's features " +
                                   JoinNames(peer) + " onto this learner's inputs " + JoinNames(own));
  t.peer_names = peer;
  if (!m.values.empty()) {
    for (const auto& o : m.values.own) {
      const long at = IndexOf(own, o);
      if (at < 0) return Status::InvalidArgument("mapping " + m.Id() + "'s value map names '" + o + "', not an input");
      t.value_rows.push_back(at);
    }
    t.values = &m.values;
  }
  return t;
}

VectorXd Translation::Carry(const VectorXd& peer_x, long d) const {
  VectorXd out = VectorXd::Constant(d, kNaN);
  for (size_t j = 0; j < own_index.size(); j++)
    if (own_index[j] >= 0) out[own_index[j]] = peer_x[long(j)];
  if (values) {
    const VectorXd carried = values->Apply(peer_names, peer_x);
    for (size_t i = 0; i < value_rows.size(); i++)
      if (std::isfinite(carried[long(i)])) out[value_rows[i]] = carried[long(i)];
  }
  return out;
}

// Rows of a peer's matrix (peer features × k) in the own space; unmapped own features take `fill`.
MatrixXd TranslateRows(const MatrixXd& peer, const Translation& t, long d, double fill) {
  MatrixXd out = MatrixXd::Constant(d, peer.cols(), fill);
  for (size_t j = 0; j < t.own_index.size(); j++)
    if (t.own_index[j] >= 0) out.row(t.own_index[j]) = peer.row(long(j));
  return out;
}

VectorXd TranslateVector(const VectorXd& peer, const Translation& t, long d, double fill) {
  VectorXd out = VectorXd::Constant(d, fill);
  for (size_t j = 0; j < t.own_index.size(); j++)
    if (t.own_index[j] >= 0) out[t.own_index[j]] = peer[long(j)];
  return out;
}

// A peer classifier in the own space, used as it is. A peer feature without a pair is missing in
// every input the receiver can give it, so its expected contribution is folded in: for rbf each
// α_i takes the factor E[K_k] of that feature between support vector i and the peer's population
// of it (svm_kernel.h: mean embeddings), for linear ρ takes Σ α_i m_ik μ_k; the translated f is then
// exactly the peer's f with that feature missing. Own features the peer lacks are absent.
Classifier TranslateClassifier(const Classifier& c, const Translation& t, long d, const core::ModelSource& source) {
  Classifier mine = c;
  const KernelInputs peer_support = c.SupportInputs();
  for (size_t j = 0; j < t.own_index.size(); j++) {
    if (t.own_index[j] >= 0 || j >= size_t(c.fill.mean.size()) || std::isnan(c.fill.mean[long(j)])) continue;
    const double mu = c.fill.mean[long(j)], tau2 = c.fill.var[long(j)];
    for (long i = 0; i < peer_support.size(); i++) {
      const double m = peer_support.mean(long(j), i), v = peer_support.var(long(j), i);
      if (std::isnan(m)) continue;
      if (c.kernel.type == SvmKernel::kLinear) {
        mine.rho -= c.alpha[i] * m * mu;
      } else {
        mine.alpha[i] *= KernelValue(c.kernel, &m, &v, &mu, &tau2, 1);
      }
    }
  }
  mine.sv.resize(d, c.sv.cols());
  for (long i = 0; i < c.sv.cols(); i++) mine.sv.col(i) = t.Carry(c.sv.col(i), d);
  mine.imputed = TranslateRows(c.imputed, t, d, kNaN);
  mine.imputed_var = TranslateRows(c.imputed_var, t, d, 0.0);
  mine.fill = {TranslateVector(c.fill.mean, t, d, kNaN), TranslateVector(c.fill.var, t, d, 0.0)};
  mine.source = source;
  Prepare(mine);
  return mine;
}

// The peer's distinct support vectors in the own space, in the peer's class order: the instances of
// "transfer+learn". Imputed values are the peer's guesses, so they are missing here.
Transferred TranslateInstances(const State& theirs, const Translation& t, long d, const core::ModelSource& source) {
  Transferred g;
  g.source = source;
  std::vector<std::pair<long, VectorXd>> rows;  // (class index, own-space instance)
  std::map<std::string, bool> seen;
  for (const auto& c : theirs.classifiers)
    for (long i = 0; i < c.sv.cols(); i++) {
      const VectorXd x = t.Carry(c.sv.col(i), d);
      const std::string key = std::string(reinterpret_cast<const char*>(c.sv.col(i).data()),
                                          size_t(c.sv.rows()) * sizeof(double)) + c.sv_labels[size_t(i)];
      if (!AnyPresent(x.data(), d) || !seen.emplace(key, true).second) continue;
      rows.emplace_back(IndexOf(theirs.classes, c.sv_labels[size_t(i)]), x);
    }
  std::stable_sort(rows.begin(), rows.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  g.x.resize(long(rows.size()), d);
  for (size_t i = 0; i < rows.size(); i++) {
    g.x.row(long(i)) = rows[i].second.transpose();
    g.labels.push_back(theirs.classes[size_t(rows[i].first)]);
  }
  return g;
}

// base with `group` in place of the transferred instances of an earlier version of its learner.
State WithGroup(const State& base, const Transferred& group) {
  State out = base;
  auto& t = out.transferred;
  t.erase(std::remove_if(t.begin(), t.end(),
                         [&](const Transferred& g) {
                           return g.source.owner == group.source.owner && g.source.learner == group.source.learner;
                         }),
          t.end());
  t.push_back(group);
  return out;
}

// base with the given classifiers in place of (or beside) its own for those classes.
State WithClassifiers(const State& base, const std::vector<std::string>& classes, const std::vector<Classifier>& cls) {
  State out = base;
  for (size_t i = 0; i < classes.size(); i++) {
    const long at = IndexOf(out.classes, classes[i]);
    if (at < 0) {
      out.classes.push_back(classes[i]);
      out.classifiers.push_back(cls[i]);
    } else {
      out.classifiers[size_t(at)] = cls[i];
    }
  }
  return out;
}


}  // namespace rmx::learn::object_svm
