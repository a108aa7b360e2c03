#include "learn/metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace rmx::learn {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(RegressionReportTest, MseAndMaeByHand) {
  // Errors: +1, -2, +0.5 -> MSE (1 + 4 + 0.25) / 3 = 1.75, MAE 3.5 / 3.
  const auto r = EvaluateRegression({1, 2, 3}, {2, 0, 3.5});
  EXPECT_EQ(r.total, 3);
  EXPECT_EQ(r.evaluated, 3);
  EXPECT_DOUBLE_EQ(r.mse, 1.75);
  EXPECT_DOUBLE_EQ(r.mae, 3.5 / 3);
}

TEST(RegressionReportTest, UnlabelledAndFailedRowsAreCountedNotScored) {
  const auto r = EvaluateRegression({kNaN, 1, 4, 5}, {3, kNaN, 2, 5});
  EXPECT_EQ(r.total, 4);
  EXPECT_EQ(r.unlabelled, 1);
  EXPECT_EQ(r.failed, 1);
  EXPECT_EQ(r.evaluated, 2);
  EXPECT_DOUBLE_EQ(r.mse, 2.0);  // (4 + 0) / 2
  EXPECT_DOUBLE_EQ(r.mae, 1.0);
}

TEST(RegressionReportTest, NothingEvaluatedGivesZerosNotNaN) {
  const auto r = EvaluateRegression({kNaN}, {1});
  EXPECT_EQ(r.evaluated, 0);
  EXPECT_EQ(r.mse, 0);
  EXPECT_EQ(r.mae, 0);
  EXPECT_EQ(EvaluateRegression({}, {}).total, 0);
}

}  // namespace
}  // namespace rmx::learn
