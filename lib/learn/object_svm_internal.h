// Internals of the object-svm learner (object_svm_learner.h) shared by its files: fitting with the
// training guard (object_svm_fit.cc) and translation of a peer's model (object_svm_translation.cc).
// Not part of the learner's interface.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "core/dataset.h"
#include "core/mapping.h"
#include "learn/object_svm_learner.h"
#include "learn/object_svm_state.h"

namespace rmx::learn::object_svm {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using State = ObjectSvmState;
using Classifier = ObjectSvmState::Classifier;
using Transferred = ObjectSvmState::Transferred;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kMembershipSlack = 1e-9;  // memberships are in (0,1]; rounding may overshoot

inline std::string Fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

inline std::string Shortest(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

inline long IndexOf(const std::vector<std::string>& v, const std::string& s) {
  const auto it = std::find(v.begin(), v.end(), s);
  return it == v.end() ? -1 : long(it - v.begin());
}

inline bool AnyPresent(const double* p, long n) {
  for (long k = 0; k < n; k++)
    if (!std::isnan(p[k])) return true;
  return false;
}

// Under a temperature the inputs are memberships: in [0, 1] (or missing).
inline bool MembershipsInRange(const double* p, long n, double temperature) {
  if (temperature <= 0) return true;
  for (long k = 0; k < n; k++)
    if (!std::isnan(p[k]) && (p[k] < -kMembershipSlack || p[k] > 1 + kMembershipSlack)) return false;
  return true;
}

// ---- fitting (object_svm_fit.cc) ----

// c.support from its support vectors: call after any change to them.
void Prepare(Classifier& c);
// f_c(x) and all of them, in class order; the accuracy of argmax f on x (rows) against truth.
double Decision(const Classifier& c, const VectorXd& x);
std::vector<double> Decisions(const State& s, const VectorXd& x);
double Accuracy(const State& s, const MatrixXd& x, const std::vector<std::string>& truth);

// Rows of the own instances and of the transferred groups, as one training set.
struct Rows {
  MatrixXd x;
  std::vector<std::string> labels;
};

// What a fit over own and transferred instances rests on (ObjectSvmLearner::Train).
enum class Basis { kBoth, kOwn, kTransferred };
const char* BasisName(Basis b);
Rows RowsFor(Basis basis, const MatrixXd& own_x, const std::vector<std::string>& own_labels,
             const std::vector<Transferred>& transferred, long d);

// base with classifiers fitted on rows in place of those of the classes fitted, except received
// ("transfer") ones; other classes keep theirs. *gamma, when given, gets the γ used.
Result<State> Compose(const State& base, const Rows& rows, const ObjectSvmOptions& o, uint64_t seed,
                      double* gamma = nullptr);

// The guard's split of the own instances: guard_holdout of each class (rounded, always leaving one).
struct HeldOut {
  MatrixXd train_x, held_x;
  std::vector<std::string> train_labels, held_labels;
};
std::optional<HeldOut> HoldOut(const core::Dataset& own, double fraction, uint64_t seed);
// Why the guard cannot check, or "" when it can.
std::string GuardUnavailable(const core::Dataset& own, const ObjectSvmOptions& o, const std::optional<HeldOut>& split);

// A fit of the classifiers on own instances and transferred groups, guarded when there are
// transferred instances (the basis chosen on held-out own instances, `why` says how).
struct GuardedFit {
  State state;
  std::string why;
  double gamma = 0;
};
Result<GuardedFit> FitGuarded(const State& base, const core::Dataset& own, const ObjectSvmOptions& o, uint64_t seed);

// The peer models the state's classifiers rest on.
std::vector<core::ModelSource> SourcesInEffect(const State& s);

// ---- translation (object_svm_translation.cc) ----

// Peer feature j -> own feature own_index[j] (-1: dropped), and the mapping's value map if it has
// one (core::ValueMap: how paired values correspond on the two robots).
struct Translation {
  std::vector<long> own_index;
  long mapped = 0;
  std::vector<std::string> peer_names;
  const core::ValueMap* values = nullptr;
  std::vector<long> value_rows;  // own index of each row of *values

  // A peer instance (peer features, NaN = missing) in the own space: paired values carried through
  // the value map where all its inputs are present, else copied; unmapped own features are NaN.
  VectorXd Carry(const VectorXd& peer_x, long d) const;
};

// kInvalidArgument as ObjectSvmLearner::Merge says (names in neither space, two peer features on
// one own feature, no mapped feature, a value map naming an own feature that is not an input).
// The result points into m: m must outlive it.
Result<Translation> MakeTranslation(const std::vector<std::string>& peer, const std::vector<std::string>& own,
                                    const core::Mapping& m);
// A peer classifier in the own space, used as it is ("transfer").
Classifier TranslateClassifier(const Classifier& c, const Translation& t, long d, const core::ModelSource& source);
// The peer's distinct support vectors in the own space: the instances of "transfer+learn".
Transferred TranslateInstances(const State& theirs, const Translation& t, long d, const core::ModelSource& source);
// base with `group` in place of the transferred instances of an earlier version of its learner.
State WithGroup(const State& base, const Transferred& group);
// base with the given classifiers in place of (or beside) its own for those classes.
State WithClassifiers(const State& base, const std::vector<std::string>& classes, const std::vector<Classifier>& cls);

}  // namespace rmx::learn::object_svm
