#include "learn/svm_inputs.h"

#include <gtest/gtest.h>

#include <cmath>

namespace rmx::learn {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(SvmInputs, AMissingValueTakesItsClassMeanAndThePooledWithinClassVariance) {
  // Feature 1: class A has 0.2 and 0.4 (mean 0.3), class B has 0.8 and 1.0 (mean 0.9). Pooled
  // within-class variance: (0.01+0.01+0.01+0.01) / (1+1) = 0.02.
  MatrixXd x(6, 2);
  x << 0.1, 0.2,  //
      0.1, 0.4,   //
      0.5, 0.8,   //
      0.5, 1.0,   //
      0.1, kNaN,  // an A
      0.5, kNaN;  // a B
  const TrainingInputs in = BuildTrainingInputs(x, {"A", "A", "B", "B", "A", "B"}, 0);
  EXPECT_NEAR(in.x.mean(1, 4), 0.3, 1e-12);
  EXPECT_NEAR(in.x.mean(1, 5), 0.9, 1e-12);
  EXPECT_NEAR(in.x.var(1, 4), 0.02, 1e-5);
  EXPECT_EQ(in.x.var(1, 0), 0);  // observed
  // The population: mean 0.6, variance of {.2,.4,.8,1} = 0.1.
  EXPECT_NEAR(in.fill.mean[1], 0.6, 1e-12);
  EXPECT_NEAR(in.fill.var[1], 0.1, 1e-5);
}

TEST(SvmInputs, AClassWithoutTheFeatureTakesThePopulationAndAFeatureNobodyHasIsAbsent) {
  MatrixXd x(3, 3);
  x << 0.2, kNaN, 0.5,  //
      0.4, kNaN, 0.7,   //
      0.9, kNaN, kNaN;  // class C never has feature 2
  const TrainingInputs in = BuildTrainingInputs(x, {"A", "B", "C"}, 0);
  EXPECT_NEAR(in.x.mean(2, 2), 0.6, 1e-12);
  EXPECT_NEAR(in.x.var(2, 2), 0.01, 1e-5);
  for (long i = 0; i < 3; i++) EXPECT_TRUE(std::isnan(in.x.mean(1, i)));  // absent in every row
  EXPECT_TRUE(std::isnan(in.fill.mean[1]));
}

TEST(SvmInputs, MembershipsAreReadThroughTheTemperature) {
  MatrixXd x(2, 1);
  x << 0.25, 0.5;
  const TrainingInputs in = BuildTrainingInputs(x, {"A", "A"}, 2);
  EXPECT_NEAR(in.x.mean(0, 0), 0.5, 1e-12);
  EXPECT_NEAR(in.x.mean(0, 1), std::sqrt(0.5), 1e-12);
  const KernelInputs p = PredictionInput((VectorXd(1) << kNaN).finished(), in.fill, 2);
  EXPECT_NEAR(p.mean(0, 0), in.fill.mean[0], 1e-15);
  EXPECT_GT(p.var(0, 0), 0);
}

}  // namespace
}  // namespace rmx::learn
