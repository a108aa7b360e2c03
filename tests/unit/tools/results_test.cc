#include "common/results.h"

#include <gtest/gtest.h>

#include <cmath>

namespace rmx::tools {
namespace {

TEST(TwoSidedP, MatchesTheClosedFormsForOneAndTwoDegreesOfFreedom) {
  for (double t : {0.0, 0.3, 1.0, 2.5, 12.0, -4.0}) {
    // df = 1 is the Cauchy distribution; df = 2 has P(|T| >= t) = 1 - |t| / sqrt(2 + t²).
    EXPECT_NEAR(TwoSidedP(t, 1), 1 - 2 * std::atan(std::fabs(t)) / M_PI, 1e-12) << t;
    EXPECT_NEAR(TwoSidedP(t, 2), 1 - std::fabs(t) / std::sqrt(2 + t * t), 1e-12) << t;
  }
  EXPECT_EQ(TwoSidedP(INFINITY, 5), 0);
  EXPECT_TRUE(std::isnan(TwoSidedP(NAN, 5)));
  EXPECT_TRUE(std::isnan(TwoSidedP(1, 0)));
}

TEST(TwoSidedP, ApproachesTheNormalForManyDegreesOfFreedom) {
  EXPECT_NEAR(TwoSidedP(1.959964, 1e7), 0.05, 1e-5);
  EXPECT_NEAR(TwoSidedP(2.575829, 1e7), 0.01, 1e-5);
}

TEST(CriticalT, GivesTheTablesValues) {
  // Student's t table, two-sided: df 29 at 5 % 2.0452, at 1 % 2.7564; df 4 at 5 % 2.7764.
  EXPECT_NEAR(CriticalT(0.05, 29), 2.0452, 1e-4);
  EXPECT_NEAR(CriticalT(0.01, 29), 2.7564, 1e-4);
  EXPECT_NEAR(CriticalT(0.05, 4), 2.7764, 1e-4);
}

TEST(PairedT, IsTheMeanDifferenceOverItsStandardError) {
  // d = {1, 2, 3}: mean 2, sd 1, t = 2 / (1 / sqrt 3).
  EXPECT_NEAR(PairedT({2, 4, 6}, {1, 2, 3}), 2 * std::sqrt(3.0), 1e-12);
  EXPECT_TRUE(std::isnan(PairedT({1}, {0})));
  EXPECT_TRUE(std::isinf(PairedT({2, 3}, {1, 2})));                  // every difference 1
  EXPECT_NEAR(PairedT({2, 4, 6, NAN}, {1, 2, 3, 0}), 2 * std::sqrt(3.0), 1e-12);  // the NaN pair is left out
}

TEST(WelchT, MatchesAHandComputedExample) {
  // a: mean 2, var 1 (n 3); b: mean 5, var 4 (n 3): t = -3 / sqrt(1/3 + 4/3), df = (5/3)² / ((1/9 + 16/9) / 2).
  const auto [t, df] = WelchT({1, 2, 3}, {3, 5, 7});
  EXPECT_NEAR(t, -3 / std::sqrt(5.0 / 3), 1e-12);
  EXPECT_NEAR(df, (25.0 / 9) / (17.0 / 18), 1e-12);
}

TEST(Summarise, LeavesNaNsOutAndUsesTheSampleSd) {
  const SeedSummary s = Summarise({1, 2, 3, NAN});
  EXPECT_EQ(s.n, 3);
  EXPECT_DOUBLE_EQ(s.mean, 2);
  EXPECT_DOUBLE_EQ(s.sd, 1);
  EXPECT_EQ(Summarise({}).n, 0);
  EXPECT_EQ(Summarise({4}).sd, 0);
}

TEST(ResultsJson, HoldsEveryFigureWithItsSeedsAndThePapersValue) {
  ResultsJson r("demo");
  r.Set("command", "repro-demo --seeds 2");
  r.Add("Table 1", "after", {0.9, 1.0}, 0.87, {{"unit", "accuracy"}});
  r.Add("Table 1", "ours only", {0.5, NAN});
  const nlohmann::json j = r.ToJson();
  EXPECT_EQ(j["name"], "demo");
  EXPECT_EQ(j["command"], "repro-demo --seeds 2");
  ASSERT_EQ(j["figures"].size(), 2u);
  const auto& f = j["figures"][0];
  EXPECT_EQ(f["condition"], "after");
  EXPECT_EQ(f["seeds"], 2);
  EXPECT_NEAR(f["mean"].get<double>(), 0.95, 1e-12);
  EXPECT_NEAR(f["sd"].get<double>(), std::sqrt(0.005), 1e-12);
  EXPECT_EQ(f["paper"], 0.87);
  EXPECT_EQ(f["unit"], "accuracy");
  EXPECT_TRUE(j["figures"][1]["paper"].is_null());
  EXPECT_TRUE(j["figures"][1]["values"][1].is_null());
  EXPECT_EQ(j["figures"][1]["seeds"], 1);
}

}  // namespace
}  // namespace rmx::tools
