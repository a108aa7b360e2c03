#include <algorithm>
#include <map>
#include <numeric>
#include <random>

#include "learn/metrics.h"
#include "learn/object_svm_internal.h"
#include "learn/svm_fit.h"
#include "learn/svm_inputs.h"

namespace rmx::learn::object_svm {
namespace {

const std::vector<double> kGammaGrid = {0.5, 1, 2, 4, 8};  // × γ₀ (see the header)
constexpr double kDefaultGammaScale = 2;                   // × γ₀ when there is too little to cross-validate
constexpr int kGammaFolds = 3;
constexpr long kGammaRowsPerClass = 30;  // cross-validation of γ looks at most at this many per class

}  // namespace

void Prepare(Classifier& c) { c.support = c.SupportInputs(); }

double Decision(const Classifier& c, const VectorXd& x) {
  if (c.rho == INFINITY) return -INFINITY;
  const KernelInputs in = PredictionInput(x, c.fill, c.temperature);
  double f = -c.rho;
  for (long i = 0; i < c.support.size(); i++) f += c.alpha[i] * KernelValue(c.kernel, c.support, i, in, 0);
  return f;
}

std::vector<double> Decisions(const State& s, const VectorXd& x) {
  std::vector<double> f;
  f.reserve(s.classifiers.size());
  for (const auto& c : s.classifiers) f.push_back(Decision(c, x));
  return f;
}

double Accuracy(const State& s, const MatrixXd& x, const std::vector<std::string>& truth) {
  std::vector<std::string> predicted;
  for (long i = 0; i < x.rows(); i++) {
    const std::vector<double> f = Decisions(s, x.row(i).transpose());
    predicted.push_back(f.empty() ? "" : s.classes[size_t(std::max_element(f.begin(), f.end()) - f.begin())]);
  }
  return Evaluate(truth, predicted).accuracy;
}

// γ for training inputs x (see the header).
Result<double> ChooseGamma(const KernelInputs& x, const std::vector<int>& label, int classes,
                           const ObjectSvmOptions& o, uint64_t seed) {
  if (o.kernel == SvmKernel::kLinear) return 1.0;
  if (o.gamma > 0) return o.gamma;
  const double g0 = MedianHeuristicGamma(x, seed);
  if (x.size() < long(kGammaFolds) * classes) return kDefaultGammaScale * g0;
  // At most kGammaRowsPerClass of each class, the first ones: the choice needs a sample, not all.
  std::vector<long> keep;
  std::vector<long> taken(size_t(classes), 0);
  for (long i = 0; i < x.size(); i++)
    if (taken[size_t(label[size_t(i)])]++ < kGammaRowsPerClass) keep.push_back(i);
  std::vector<int> kept_label;
  for (long i : keep) kept_label.push_back(label[size_t(i)]);
  std::vector<double> grid;
  for (double m : kGammaGrid) grid.push_back(m * g0);
  auto best = SelectGammaByCrossValidation(x.Columns(keep), kept_label, classes, o.kernel, o.c, grid, kGammaFolds, seed);
  if (best.status().code() == Code::kFailedPrecondition) return kDefaultGammaScale * g0;
  return best;
}

struct Fit {
  std::vector<std::string> classes;  // first-seen order
  std::vector<Classifier> classifiers;
  double gamma = 0;
};

// One-vs-rest SVMs on x (n × d, NaN = missing). kInternal when OpenCV fails.
Result<Fit> FitOneVsRestClassifiers(const MatrixXd& x, const std::vector<std::string>& labels,
                                    const ObjectSvmOptions& o, uint64_t seed) {
  Fit out;
  std::vector<int> label;
  for (const auto& l : labels) {
    long at = IndexOf(out.classes, l);
    if (at < 0) at = long(out.classes.size()), out.classes.push_back(l);
    label.push_back(int(at));
  }
  const long d = x.cols();
  const TrainingInputs in = BuildTrainingInputs(x, labels, o.temperature);
  RMX_ASSIGN_OR_RETURN(out.gamma, ChooseGamma(in.x, label, int(out.classes.size()), o, seed));
  const KernelSpec spec{o.kernel, out.gamma};
  RMX_ASSIGN_OR_RETURN(std::vector<BinarySvm> svms, FitOneVsRest(in.x, label, int(out.classes.size()), spec, o.c));
  for (const BinarySvm& b : svms) {
    Classifier c;
    c.kernel = spec;
    c.temperature = o.temperature;
    c.rho = b.rho;
    c.alpha = b.alpha;
    c.fill = in.fill;
    const long k = long(b.rows.size());
    c.sv.resize(d, k), c.imputed.resize(d, k), c.imputed_var.resize(d, k);
    for (long i = 0; i < k; i++) {
      const long r = b.rows[size_t(i)];
      c.sv.col(i) = x.row(r).transpose();
      for (long f = 0; f < d; f++) {
        const bool missing = std::isnan(x(r, f)) && !std::isnan(in.x.mean(f, r));
        c.imputed(f, i) = missing ? in.x.mean(f, r) : kNaN;
        c.imputed_var(f, i) = missing ? in.x.var(f, r) : 0.0;
      }
      c.sv_labels.push_back(labels[size_t(r)]);
    }
    Prepare(c);
    out.classifiers.push_back(std::move(c));
  }
  return out;
}


const char* BasisName(Basis b) {
  return b == Basis::kBoth ? "own+transferred" : b == Basis::kOwn ? "own" : "transferred";
}

// The rows a basis names (see Train in the header).
Rows RowsFor(Basis basis, const MatrixXd& own_x, const std::vector<std::string>& own_labels,
             const std::vector<Transferred>& transferred, long d) {
  std::vector<std::string> sent_classes;
  for (const auto& g : transferred) sent_classes.insert(sent_classes.end(), g.labels.begin(), g.labels.end());
  const auto has = [](const std::vector<std::string>& v, const std::string& l) { return IndexOf(v, l) >= 0; };
  std::vector<std::pair<const MatrixXd*, long>> picked;
  for (long i = 0; i < own_x.rows(); i++)
    if (basis != Basis::kTransferred || !has(sent_classes, own_labels[size_t(i)])) picked.emplace_back(&own_x, i);
  const long own_picked = long(picked.size());
  for (const auto& g : transferred)
    for (long i = 0; i < g.x.rows(); i++)
      if (basis != Basis::kOwn || !has(own_labels, g.labels[size_t(i)])) picked.emplace_back(&g.x, i);
  Rows out;
  out.x.resize(long(picked.size()), d);
  for (size_t r = 0; r < picked.size(); r++) out.x.row(long(r)) = picked[r].first->row(picked[r].second);
  for (long r = 0; r < own_picked; r++) out.labels.push_back(own_labels[size_t(picked[size_t(r)].second)]);
  for (const auto& g : transferred)
    for (long i = 0; i < g.x.rows(); i++)
      if (basis != Basis::kOwn || !has(own_labels, g.labels[size_t(i)])) out.labels.push_back(g.labels[size_t(i)]);
  return out;
}

// base with classifiers fitted on rows in place of those of the classes fitted, except received
// ("transfer") ones; other classes keep theirs.
Result<State> Compose(const State& base, const Rows& rows, const ObjectSvmOptions& o, uint64_t seed,
                      double* gamma) {
  State out = base;
  if (rows.x.rows() == 0) return out;
  RMX_ASSIGN_OR_RETURN(Fit fit, FitOneVsRestClassifiers(rows.x, rows.labels, o, seed));
  if (gamma) *gamma = fit.gamma;
  for (size_t i = 0; i < fit.classes.size(); i++) {
    const long at = IndexOf(out.classes, fit.classes[i]);
    if (at < 0) {
      out.classes.push_back(fit.classes[i]);
      out.classifiers.push_back(std::move(fit.classifiers[i]));
    } else if (!out.classifiers[size_t(at)].source) {
      out.classifiers[size_t(at)] = std::move(fit.classifiers[i]);
    }
  }
  out.trained_instances = rows.x.rows();
  return out;
}


std::optional<HeldOut> HoldOut(const core::Dataset& own, double fraction, uint64_t seed) {
  const long n = own.size();
  std::vector<long> order(static_cast<size_t>(n));
  std::iota(order.begin(), order.end(), 0L);
  std::mt19937_64 rng(seed);
  std::shuffle(order.begin(), order.end(), rng);
  std::map<std::string, long> quota;
  for (const auto& l : own.labels) quota[l]++;
  for (auto& [l, q] : quota) q = std::min(q - 1, long(std::lround(fraction * double(q))));
  std::vector<long> train, held;
  for (long i : order) {
    long& q = quota[own.labels[size_t(i)]];
    if (q > 0) {
      held.push_back(i);
      q--;
    } else {
      train.push_back(i);
    }
  }
  if (held.empty()) return std::nullopt;
  HeldOut h;
  const auto take = [&](const std::vector<long>& rows, MatrixXd* x, std::vector<std::string>* labels) {
    x->resize(long(rows.size()), own.x.cols());
    for (size_t i = 0; i < rows.size(); i++) {
      x->row(long(i)) = own.x.row(rows[i]);
      labels->push_back(own.labels[size_t(rows[i])]);
    }
  };
  take(train, &h.train_x, &h.train_labels);
  take(held, &h.held_x, &h.held_labels);
  return h;
}

// Why the guard cannot check, or "" when it can.
std::string GuardUnavailable(const core::Dataset& own, const ObjectSvmOptions& o, const std::optional<HeldOut>& split) {
  if (own.size() == 0) return "no own instances to check it on";
  if (own.size() < o.guard_min_instances)
    return "only " + std::to_string(own.size()) + " own instances (the guard needs " +
           std::to_string(o.guard_min_instances) + ")";
  if (!split) return "no class has two own instances to hold one out";
  return "";
}

// The basis of a fit over own and transferred instances, and why (see Train in the header).
struct Choice {
  Basis basis = Basis::kBoth;
  std::string why;
};

Result<Choice> ChooseBasis(const State& base, const core::Dataset& own, const ObjectSvmOptions& o, uint64_t seed) {
  Choice choice;
  const auto split = HoldOut(own, o.guard_holdout, seed);
  const std::string unavailable = GuardUnavailable(own, o, split);
  if (!unavailable.empty()) {
    choice.why = "own+transferred, unchecked: " + unavailable;
    return choice;
  }
  const long d = own.x.cols();
  std::string figures;
  double best = -1;
  for (Basis b : {Basis::kBoth, Basis::kOwn, Basis::kTransferred}) {
    const Rows rows = RowsFor(b, split->train_x, split->train_labels, base.transferred, d);
    RMX_ASSIGN_OR_RETURN(State candidate, Compose(base, rows, o, seed));
    const double acc = Accuracy(candidate, split->held_x, split->held_labels);
    figures += std::string(figures.empty() ? "" : ", ") + BasisName(b) + " " + Fixed(acc, 2);
    // Another basis replaces own+transferred only when it is better by more than the margin.
    const double bar = b == Basis::kBoth ? acc : acc - o.guard_margin - 1e-12;
    if (b == Basis::kBoth) best = acc;
    else if (bar > best) best = acc, choice.basis = b;
  }
  choice.why = std::string(BasisName(choice.basis)) + ": accuracy " + figures + " on " +
               std::to_string(split->held_labels.size()) + " held-out instances (margin " +
               Shortest(o.guard_margin) + ")";
  return choice;
}


Result<GuardedFit> FitGuarded(const State& base, const core::Dataset& own, const ObjectSvmOptions& o, uint64_t seed) {
  GuardedFit out;
  Choice choice;
  if (!base.transferred.empty()) {
    RMX_ASSIGN_OR_RETURN(choice, ChooseBasis(base, own, o, seed));
  }
  const Rows rows = RowsFor(choice.basis, own.x, own.labels, base.transferred, own.x.cols());
  RMX_ASSIGN_OR_RETURN(out.state, Compose(base, rows, o, seed, &out.gamma));
  out.state.basis = base.transferred.empty() ? "own" : BasisName(choice.basis);
  out.why = choice.why;
  return out;
}

std::vector<core::ModelSource> SourcesInEffect(const State& s) {
  std::vector<core::ModelSource> out;
  const auto add = [&](const core::ModelSource& m) {
    if (std::find(out.begin(), out.end(), m) == out.end()) out.push_back(m);
  };
  if (s.basis != "own")
    for (const auto& g : s.transferred) add(g.source);
  for (const auto& c : s.classifiers)
    if (c.source) add(*c.source);
  return out;
}

}  // namespace rmx::learn::object_svm
