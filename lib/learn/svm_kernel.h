// The kernels of the object-svm learner over inputs with missing values (Kira 2010 §3.2: properties
// a robot lacks are missing attributes). Each feature of an input is
//   observed   a value, mean = x_k, var = 0;
//   imputed    unknown, but distributed as N(mean, var) with var > 0 (see svm_inputs.h);
//   absent     left out of the kernel altogether: mean = NaN.
// K(a, b) is the inner product of the two inputs' mean embeddings (Muandet et al., "Learning from
// distributions via support measure machines", NIPS 2012): with a Gaussian RBF and Gaussian inputs
//
//   rbf:    K(a,b) = Π_k sqrt(s² / (s² + va_k + vb_k)) · exp(−(ma_k − mb_k)² / (2 (s² + va_k + vb_k))),
//           s² = 1 / (2γ), the product over the features present in both (= exp(−γ Σ (a_k − b_k)²)
//           when every feature is observed);
//   linear: K(a,b) = Σ_k ma_k · mb_k over the features present in both.
//
// Over a set of inputs in which each feature is present in all or absent in all, K is positive
// semi-definite (an inner product of embeddings); the learner builds its training inputs that way.
// Mixed absence (present in some inputs, absent in others) is not PSD in general and only occurs
// when a decision function is evaluated, never in a training Gram matrix.
#pragma once

#include <Eigen/Core>

namespace rmx::learn {

enum class SvmKernel { kRbf, kLinear };

struct KernelSpec {
  SvmKernel type = SvmKernel::kRbf;
  double gamma = 1;  // rbf width; unused by linear
};

// Inputs in kernel space, one per column: mean (NaN = absent) and var (0 = observed).
struct KernelInputs {
  Eigen::MatrixXd mean;
  Eigen::MatrixXd var;

  long dims() const { return mean.rows(); }
  long size() const { return mean.cols(); }
  // Every feature observed: var = 0.
  static KernelInputs Observed(const Eigen::MatrixXd& values);
  // Columns `cols`, in that order.
  KernelInputs Columns(const std::vector<long>& cols) const;
};

// K between column i of a and column j of b. Precondition: equal dims.
double KernelValue(const KernelSpec& k, const KernelInputs& a, long i, const KernelInputs& b, long j);
// The same for raw pointers to d means and d variances each.
double KernelValue(const KernelSpec& k, const double* ma, const double* va, const double* mb, const double* vb, long d);

// The n × n matrix K(x_i, x_j).
Eigen::MatrixXd GramMatrix(const KernelSpec& k, const KernelInputs& x);

// The membership transform the kernel reads property memberships through: u = s^(1/T) for T > 0
// (the membership in a region √T times as wide: exp(−d²/2) becomes exp(−d²/(2T)), so that far
// properties still tell instances apart); T = 0 leaves values as they are (raw features). NaN stays
// NaN. Precondition for T > 0: s in [0, 1] or NaN.
double MembershipTransform(double s, double temperature);
// Its inverse: s = u^T (T > 0), u otherwise.
double MembershipInverse(double u, double temperature);

}  // namespace rmx::learn
