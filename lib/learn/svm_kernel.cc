#include "learn/svm_kernel.h"

#include <cassert>
#include <cmath>

namespace rmx::learn {

KernelInputs KernelInputs::Observed(const Eigen::MatrixXd& values) {
  return {values, Eigen::MatrixXd::Zero(values.rows(), values.cols())};
}

KernelInputs KernelInputs::Columns(const std::vector<long>& cols) const {
  KernelInputs out{Eigen::MatrixXd(dims(), long(cols.size())), Eigen::MatrixXd(dims(), long(cols.size()))};
  for (size_t i = 0; i < cols.size(); i++) {
    out.mean.col(long(i)) = mean.col(cols[i]);
    out.var.col(long(i)) = var.col(cols[i]);
  }
  return out;
}

double KernelValue(const KernelSpec& k, const double* ma, const double* va, const double* mb, const double* vb,
                   long d) {
  if (k.type == SvmKernel::kLinear) {
    double s = 0;
    for (long i = 0; i < d; i++)
      if (!std::isnan(ma[i]) && !std::isnan(mb[i])) s += ma[i] * mb[i];
    return s;
  }
  const double s2 = 0.5 / k.gamma;
  double log_k = 0, scale = 1;
  for (long i = 0; i < d; i++) {
    if (std::isnan(ma[i]) || std::isnan(mb[i])) continue;
    const double t = ma[i] - mb[i], v = va[i] + vb[i];
    if (v == 0) {
      log_k -= k.gamma * t * t;
    } else {  // Muandet et al. 2012: the RBF between two Gaussians' mean embeddings
      const double w = s2 + v;
      log_k -= t * t / (2 * w);
      scale *= std::sqrt(s2 / w);
    }
  }
  return scale * std::exp(log_k);
}

double KernelValue(const KernelSpec& k, const KernelInputs& a, long i, const KernelInputs& b, long j) {
  assert(a.dims() == b.dims());
  return KernelValue(k, a.mean.col(i).data(), a.var.col(i).data(), b.mean.col(j).data(), b.var.col(j).data(),
                     a.dims());
}

Eigen::MatrixXd GramMatrix(const KernelSpec& k, const KernelInputs& x) {
  const long n = x.size();
  Eigen::MatrixXd g(n, n);
  for (long i = 0; i < n; i++)
    for (long j = 0; j <= i; j++) g(i, j) = g(j, i) = KernelValue(k, x, i, x, j);
  return g;
}

double MembershipTransform(double s, double temperature) {
  if (temperature <= 0 || std::isnan(s)) return s;
  return std::pow(std::max(s, 0.0), 1.0 / temperature);
}

double MembershipInverse(double u, double temperature) {
  if (temperature <= 0 || std::isnan(u)) return u;
  return std::pow(std::max(u, 0.0), temperature);
}

}  // namespace rmx::learn
