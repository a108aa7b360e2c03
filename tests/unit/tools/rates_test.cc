#include "bench/rates.h"

#include <gtest/gtest.h>

namespace rmx::bench {
namespace {

TEST(SustainedRate, CountsOnlyTheBatchesAfterTheWarmUp) {
  // 10 models of 100 bytes committed in batches of 2 at 0, 10, 20, 30, 40 ms. The warm-up (first fifth)
  // ends with the batch at 0 ms; the 8 models of the four later batches took 40 ms.
  const std::vector<double> ms = {40, 0, 10, 0, 20, 30, 10, 20, 30, 40};
  auto r = SustainedBytesPerMs(ms, 100);
  ASSERT_TRUE(r.has_value());
  EXPECT_DOUBLE_EQ(*r, 8 * 100 / 40.0);
}

TEST(SustainedRate, EvenCommitsGiveTheirRate) {
  std::vector<double> ms;
  for (int i = 0; i < 100; i++) ms.push_back(5.0 + 2.0 * i);  // one model every 2 ms
  auto r = SustainedBytesPerMs(ms, 64, 0.5);
  ASSERT_TRUE(r.has_value());
  EXPECT_DOUBLE_EQ(*r, 32.0);  // 64 bytes per 2 ms
}

TEST(SustainedRate, NoRateWithoutALaterBatchOrWithBadInput) {
  EXPECT_FALSE(SustainedBytesPerMs({7, 7, 7, 7, 7}, 100).has_value());  // one batch
  EXPECT_FALSE(SustainedBytesPerMs({7}, 100).has_value());
  EXPECT_FALSE(SustainedBytesPerMs({}, 100).has_value());
  EXPECT_FALSE(SustainedBytesPerMs({1, 2, 3}, 0).has_value());
  EXPECT_FALSE(SustainedBytesPerMs({1, 2, 3}, 10, 1.0).has_value());
  EXPECT_FALSE(SustainedBytesPerMs({1, 2, 3}, 10, -0.1).has_value());
}

TEST(SustainedRate, TwoBatchesGiveTheSecondOnesRate) {
  auto r = SustainedBytesPerMs({0, 0, 0, 12, 12}, 300, 0.0);
  ASSERT_TRUE(r.has_value());
  EXPECT_DOUBLE_EQ(*r, 2 * 300 / 12.0);
}

}  // namespace
}  // namespace rmx::bench
