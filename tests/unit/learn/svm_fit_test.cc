#include "learn/svm_fit.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace rmx::learn {
namespace {

using Eigen::MatrixXd;

// Two concentric rings in 2-D (one column per point): no hyperplane separates them, a narrow RBF does.
KernelInputs Rings(int per_ring, std::vector<int>* label) {
  MatrixXd x(2, 2 * per_ring);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0, 0.03);
  for (int i = 0; i < per_ring; i++) {
    const double t = 2 * M_PI * i / per_ring;
    x.col(2 * i) << 0.2 * std::cos(t) + noise(rng), 0.2 * std::sin(t) + noise(rng);
    x.col(2 * i + 1) << 0.6 * std::cos(t) + noise(rng), 0.6 * std::sin(t) + noise(rng);
    label->push_back(0);
    label->push_back(1);
  }
  return KernelInputs::Observed(x);
}

int Predict(const std::vector<BinarySvm>& svms, const KernelSpec& k, const KernelInputs& x, long j) {
  int best = 0;
  for (size_t c = 1; c < svms.size(); c++)
    if (DecisionValue(svms[c], k, x, x, j) > DecisionValue(svms[size_t(best)], k, x, x, j)) best = int(c);
  return best;
}

TEST(SvmFit, SupportVectorsAreTrainingRowsAndTheSharedGramMatrixChangesNothing) {
  std::vector<int> label;
  const KernelInputs x = Rings(40, &label);
  const KernelSpec k{SvmKernel::kRbf, 20};
  auto shared = FitOneVsRest(x, label, 2, k, 10);
  auto computed = FitOneVsRest(x, label, 2, k, 10, /*max_precomputed=*/0);
  ASSERT_TRUE(shared.ok() && computed.ok());
  for (int c = 0; c < 2; c++) {
    const BinarySvm& a = (*shared)[size_t(c)];
    ASSERT_FALSE(a.rows.empty());
    for (long r : a.rows) {
      EXPECT_GE(r, 0);
      EXPECT_LT(r, x.size());
    }
    for (long j = 0; j < x.size(); j++)
      EXPECT_NEAR(DecisionValue(a, k, x, x, j), DecisionValue((*computed)[size_t(c)], k, x, x, j), 1e-4);
  }
  long correct = 0;
  for (long j = 0; j < x.size(); j++) correct += Predict(*shared, k, x, j) == label[size_t(j)];
  EXPECT_EQ(correct, x.size());
}

TEST(SvmFit, AClassWithNoInstanceIsNeverTheAnswerAndOneWithAllIsConstant) {
  std::vector<int> label;
  const KernelInputs x = Rings(10, &label);
  std::vector<int> all_zero(label.size(), 0);
  auto svms = FitOneVsRest(x, all_zero, 2, {SvmKernel::kRbf, 1}, 10);
  ASSERT_TRUE(svms.ok());
  EXPECT_TRUE((*svms)[0].rows.empty());
  EXPECT_EQ(DecisionValue((*svms)[0], {SvmKernel::kRbf, 1}, x, x, 0), 0);
  EXPECT_EQ(DecisionValue((*svms)[1], {SvmKernel::kRbf, 1}, x, x, 0), -INFINITY);
}

TEST(SvmFit, CrossValidationPicksTheWidthThatSeparatesTheRings) {
  std::vector<int> label;
  const KernelInputs x = Rings(30, &label);
  auto g = SelectGammaByCrossValidation(x, label, 2, SvmKernel::kRbf, 10, {0.01, 30}, 3, 1);
  ASSERT_TRUE(g.ok()) << g.status().ToString();
  EXPECT_EQ(*g, 30);
  std::vector<int> few = {0, 1};
  const KernelInputs two = x.Columns({0, 1});
  EXPECT_EQ(SelectGammaByCrossValidation(two, few, 2, SvmKernel::kRbf, 10, {1}, 3, 1).status().code(),
            Code::kFailedPrecondition);
}

TEST(SvmFit, TheMedianHeuristicIsTheInverseMedianSquaredDistance) {
  MatrixXd x(1, 2);
  x << 0, 0.5;  // the only pair is at squared distance 0.25
  EXPECT_NEAR(MedianHeuristicGamma(KernelInputs::Observed(x), 1), 4.0, 1e-12);
  MatrixXd same = MatrixXd::Zero(3, 4);
  EXPECT_NEAR(MedianHeuristicGamma(KernelInputs::Observed(same), 1), 1.0 / 3, 1e-12);
}

}  // namespace
}  // namespace rmx::learn
