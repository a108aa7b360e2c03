#include "learn/svm_kernel.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <random>

#include "learn/svm_inputs.h"

namespace rmx::learn {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(SvmKernel, ObservedInputsGiveTheGaussianRbfAndTheDotProduct) {
  MatrixXd x(3, 2);
  x << 0.1, 0.4,  //
      0.5, 0.2,   //
      0.9, 0.9;
  const KernelInputs in = KernelInputs::Observed(x);
  const double d2 = 0.09 + 0.09 + 0;
  EXPECT_NEAR(KernelValue({SvmKernel::kRbf, 2.0}, in, 0, in, 1), std::exp(-2.0 * d2), 1e-15);
  EXPECT_NEAR(KernelValue({SvmKernel::kLinear, 0}, in, 0, in, 1), 0.04 + 0.1 + 0.81, 1e-15);
  EXPECT_DOUBLE_EQ(KernelValue({SvmKernel::kRbf, 2.0}, in, 0, in, 0), 1.0);
}

TEST(SvmKernel, AnAbsentFeatureIsLeftOut) {
  const double a[] = {0.2, kNaN}, b[] = {0.5, 0.9}, zero[] = {0, 0};
  EXPECT_NEAR(KernelValue({SvmKernel::kRbf, 1.0}, a, zero, b, zero, 2), std::exp(-0.09), 1e-15);
  EXPECT_NEAR(KernelValue({SvmKernel::kLinear, 0}, a, zero, b, zero, 2), 0.1, 1e-15);
}

// E over x ~ N(m, v) of exp(-γ (x - b)²), by the trapezoidal rule on ±10 sd.
double NumericExpectation(double gamma, double m, double v, double b) {
  const int steps = 20000;
  const double sd = std::sqrt(v), lo = m - 10 * sd, h = 20 * sd / steps;
  double sum = 0;
  for (int i = 0; i <= steps; i++) {
    const double x = lo + i * h;
    const double w = (i == 0 || i == steps) ? 0.5 : 1.0;
    sum += w * std::exp(-gamma * (x - b) * (x - b)) * std::exp(-0.5 * (x - m) * (x - m) / v) / std::sqrt(2 * M_PI * v);
  }
  return sum * h;
}

TEST(SvmKernel, AnImputedValueGivesTheExpectedRbfInClosedForm) {
  // One Gaussian input against an observed one: K = E_x[exp(-γ (x - b)²)].
  for (double gamma : {0.5, 2.0, 8.0})
    for (double v : {0.01, 0.1, 1.0}) {
      const double m = 0.3, b = 0.8, zero = 0;
      EXPECT_NEAR(KernelValue({SvmKernel::kRbf, gamma}, &m, &v, &b, &zero, 1), NumericExpectation(gamma, m, v, b), 1e-9)
          << "gamma " << gamma << " var " << v;
    }
  // Two Gaussian inputs: the variances add (the difference of independent Gaussians).
  const double m1 = 0.3, v1 = 0.05, m2 = 0.7, v2 = 0.15;
  const double both = KernelValue({SvmKernel::kRbf, 2.0}, &m1, &v1, &m2, &v2, 1);
  const double d = 0, vd = v1 + v2, md = m1 - m2;
  EXPECT_NEAR(both, KernelValue({SvmKernel::kRbf, 2.0}, &md, &vd, &d, &d, 1), 1e-15);
}

double SmallestEigenvalue(const MatrixXd& g) {
  Eigen::SelfAdjointEigenSolver<MatrixXd> es(g);
  return es.eigenvalues().minCoeff();
}

// Random instances with missing values in a random pattern per row, labelled in 3 classes.
MatrixXd RandomRowsWithGaps(std::mt19937_64& rng, long n, long d, double missing) {
  std::uniform_real_distribution<double> u(0, 1);
  MatrixXd x(n, d);
  for (long i = 0; i < n; i++)
    for (long k = 0; k < d; k++) x(i, k) = u(rng) < missing ? kNaN : u(rng);
  return x;
}

TEST(SvmKernel, TheTrainingGramMatrixIsPositiveSemiDefiniteWithMissingValues) {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 40; trial++) {
    const long n = 30 + trial, d = 2 + trial % 6;
    const MatrixXd x = RandomRowsWithGaps(rng, n, d, 0.1 + 0.02 * (trial % 20));
    std::vector<std::string> labels;
    for (long i = 0; i < n; i++) labels.push_back(std::string(1, char('A' + i % 3)));
    const TrainingInputs in = BuildTrainingInputs(x, labels, trial % 2 ? 8.0 : 0.0);
    for (const KernelSpec& k : {KernelSpec{SvmKernel::kRbf, 0.5}, KernelSpec{SvmKernel::kRbf, 20.0},
                                KernelSpec{SvmKernel::kLinear, 0}}) {
      const MatrixXd g = GramMatrix(k, in.x);
      EXPECT_GE(SmallestEigenvalue(g), -1e-10 * std::max(1.0, g.diagonal().maxCoeff())) << "trial " << trial;
    }
  }
}

TEST(SvmKernel, LeavingMixedMissingFeaturesOutIsNotPositiveSemiDefinite) {
  // Why training imputes: with a feature missing in one row only, leaving it out of that row's
  // kernel values gives an indefinite matrix (Schur: [[1,1,1],[1,1,k],[1,k,1]] has det -(1-k)²).
  MatrixXd x(1, 3);
  x << kNaN, 0.0, 1.0;
  const KernelInputs in = KernelInputs::Observed(x);
  const MatrixXd g = GramMatrix({SvmKernel::kRbf, 1.0}, in);
  EXPECT_LT(SmallestEigenvalue(g), -1e-3);
}

TEST(SvmKernel, TheMembershipTransformWidensTheRegionAndInvertsBack) {
  const double d2 = 9;  // three standard deviations
  const double s = std::exp(-d2 / 2);
  EXPECT_NEAR(MembershipTransform(s, 8), std::exp(-d2 / 16), 1e-12);
  EXPECT_NEAR(MembershipInverse(MembershipTransform(s, 8), 8), s, 1e-15);
  EXPECT_EQ(MembershipTransform(0.3, 0), 0.3);
  EXPECT_TRUE(std::isnan(MembershipTransform(kNaN, 8)));
}

}  // namespace
}  // namespace rmx::learn
