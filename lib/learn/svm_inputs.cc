#include "learn/svm_inputs.h"

#include <cmath>
#include <map>

namespace rmx::learn {
namespace {

constexpr double kVarianceFloor = 1e-6;  // an imputed value is never certain: var > 0 marks it

}  // namespace

TrainingInputs BuildTrainingInputs(const Eigen::MatrixXd& rows, const std::vector<std::string>& labels,
                                   double temperature) {
  const long n = rows.rows(), d = rows.cols();
  TrainingInputs out;
  out.x.mean.resize(d, n);
  out.x.var = Eigen::MatrixXd::Zero(d, n);
  for (long i = 0; i < n; i++)
    for (long k = 0; k < d; k++) out.x.mean(k, i) = MembershipTransform(rows(i, k), temperature);
  out.fill.mean = Eigen::VectorXd::Constant(d, NAN);
  out.fill.var = Eigen::VectorXd::Zero(d);

  std::map<std::string, int> class_of;
  std::vector<int> cls(static_cast<size_t>(n));
  for (long i = 0; i < n; i++) cls[size_t(i)] = class_of.emplace(labels[size_t(i)], int(class_of.size())).first->second;
  const int classes = int(class_of.size());
  for (long k = 0; k < d; k++) {
    // Per class and overall: count, sum and sum of squares of the observed values.
    std::vector<double> cnt(size_t(classes), 0), sum(size_t(classes), 0), sq(size_t(classes), 0);
    double all_n = 0, all_sum = 0, all_sq = 0;
    for (long i = 0; i < n; i++) {
      const double u = out.x.mean(k, i);
      if (std::isnan(u)) continue;
      const size_t c = size_t(cls[size_t(i)]);
      cnt[c]++, sum[c] += u, sq[c] += u * u;
      all_n++, all_sum += u, all_sq += u * u;
    }
    if (all_n == 0) continue;  // absent everywhere
    const double mu = all_sum / all_n;
    const double tau2 = std::max(all_sq / all_n - mu * mu, 0.0) + kVarianceFloor;
    double within = 0, dof = 0;
    for (int c = 0; c < classes; c++)
      if (cnt[size_t(c)] > 1) {
        within += sq[size_t(c)] - sum[size_t(c)] * sum[size_t(c)] / cnt[size_t(c)];
        dof += cnt[size_t(c)] - 1;
      }
    const double sigma2 = dof > 0 ? std::max(within / dof, 0.0) + kVarianceFloor : tau2;
    out.fill.mean[k] = mu;
    out.fill.var[k] = tau2;
    for (long i = 0; i < n; i++) {
      if (!std::isnan(out.x.mean(k, i))) continue;
      const size_t c = size_t(cls[size_t(i)]);
      const bool known = cnt[c] > 0;
      out.x.mean(k, i) = known ? sum[c] / cnt[c] : mu;
      out.x.var(k, i) = known ? sigma2 : tau2;
    }
  }
  return out;
}

KernelInputs PredictionInput(const Eigen::VectorXd& x, const FeatureFill& fill, double temperature) {
  const long d = x.size();
  KernelInputs in{Eigen::MatrixXd(d, 1), Eigen::MatrixXd::Zero(d, 1)};
  for (long k = 0; k < d; k++) {
    const double u = MembershipTransform(x[k], temperature);
    if (!std::isnan(u)) {
      in.mean(k, 0) = u;
    } else if (k < fill.mean.size() && !std::isnan(fill.mean[k])) {
      in.mean(k, 0) = fill.mean[k];
      in.var(k, 0) = fill.var[k];
    } else {
      in.mean(k, 0) = NAN;  // absent
    }
  }
  return in;
}

}  // namespace rmx::learn
