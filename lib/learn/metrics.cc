#include "learn/metrics.h"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace rmx::learn {

ClassificationReport Evaluate(const std::vector<std::string>& truth, const std::vector<std::string>& predicted) {
  assert(truth.size() == predicted.size());
  ClassificationReport r;
  std::vector<std::string> labels;
  auto index = [&](const std::string& l) {
    auto it = std::find(labels.begin(), labels.end(), l);
    if (it != labels.end()) return long(it - labels.begin());
    labels.push_back(l);
    return long(labels.size() - 1);
  };
  for (const auto& t : truth) index(t);
  for (const auto& p : predicted)
    if (!p.empty()) index(p);
  const long k = long(labels.size());
  r.confusion = Eigen::MatrixXi::Zero(k, k);
  r.total = long(truth.size());
  for (size_t i = 0; i < truth.size(); i++) {
    if (predicted[i].empty()) continue;
    r.confusion(index(truth[i]), index(predicted[i]))++;
    if (truth[i] == predicted[i]) r.correct++;
  }
  r.accuracy = r.total ? double(r.correct) / double(r.total) : 0.0;
  long with_support = 0;
  for (long c = 0; c < k; c++) {
    ClassFigures f;
    f.label = labels[c];
    f.true_positive = r.confusion(c, c);
    f.support = 0;
    for (const auto& t : truth) f.support += t == labels[c];
    f.predicted = r.confusion.col(c).sum();
    f.precision = f.predicted ? double(f.true_positive) / double(f.predicted) : 0.0;
    f.recall = f.support ? double(f.true_positive) / double(f.support) : 0.0;
    f.f1 = f.precision + f.recall > 0 ? 2 * f.precision * f.recall / (f.precision + f.recall) : 0.0;
    if (f.support > 0) {
      with_support++;
      r.macro_precision += f.precision;
      r.macro_recall += f.recall;
      r.macro_f1 += f.f1;
    }
    r.classes.push_back(f);
  }
  if (with_support) {
    r.macro_precision /= double(with_support);
    r.macro_recall /= double(with_support);
    r.macro_f1 /= double(with_support);
  }
  return r;
}

RegressionReport EvaluateRegression(const std::vector<double>& truth, const std::vector<double>& predicted) {
  assert(truth.size() == predicted.size());
  RegressionReport r;
  r.total = long(truth.size());
  double se = 0, ae = 0;
  for (size_t i = 0; i < truth.size(); i++) {
    if (!std::isfinite(truth[i])) {
      r.unlabelled++;
      continue;
    }
    if (!std::isfinite(predicted[i])) {
      r.failed++;
      continue;
    }
    const double e = predicted[i] - truth[i];
    se += e * e;
    ae += std::abs(e);
    r.evaluated++;
  }
  if (r.evaluated > 0) r.mse = se / double(r.evaluated), r.mae = ae / double(r.evaluated);
  return r;
}

}  // namespace rmx::learn
