// The built-in simulated data source: its checks of profile, learner and domain, and the batches it
// generates (labelled, the learner's dimensions, the same for the same seeds and robot id).
#include "sim_source.h"

#include <gtest/gtest.h>

#include "sim/sensor.h"
#include "unit/core/test_util.h"

namespace rmx::daemon {
namespace {

core::Config SimConfig(const std::string& robot = "r1") {
  core::Config c;
  c.robot_id = robot;
  c.domains["color.rgb"] = *sim::DomainDims("color.rgb");
  c.domains["color.hsv"] = *sim::DomainDims("color.hsv");
  core::LearnerConfig l;
  l.name = "colour";
  l.kind = "toy";
  l.domain = "color.rgb";
  c.learners.push_back(l);
  core::LearnerConfig chained;
  chained.name = "upper";
  chained.kind = "toy";
  chained.inputs_from = {"colour"};
  c.learners.push_back(chained);
  return c;
}

core::SourceConfig Source(const std::string& learner = "colour", const std::string& profile = "rgb-camera") {
  core::SourceConfig s;
  s.type = "sim";
  s.learner = learner;
  s.profile = profile;
  s.instances_per_property = 4;
  return s;
}

TEST(SimSource, AcceptsAProfileThatSensesTheLearnersDomain) {
  EXPECT_TRUE(CheckSimSource(SimConfig(), Source()).ok());
}

TEST(SimSource, RefusesAnUnknownProfileOrLearner) {
  EXPECT_TRUE(test::IsError(CheckSimSource(SimConfig(), Source("colour", "x-ray")), Code::kInvalidArgument, "profile:"));
  EXPECT_TRUE(test::IsError(CheckSimSource(SimConfig(), Source("nobody")), Code::kInvalidArgument,
                            "learner: no learner named \"nobody\""));
}

TEST(SimSource, RefusesALearnerFedByOtherLearners) {
  EXPECT_TRUE(test::IsError(CheckSimSource(SimConfig(), Source("upper")), Code::kInvalidArgument,
                            "reads other learners' scores"));
}

TEST(SimSource, RefusesAProfileThatDoesNotSenseTheDomain) {
  core::Config c = SimConfig();
  c.learners[0].domain = "color.hsv";
  // An rgb camera senses color.rgb, not color.hsv; the error lists what it does sense.
  Status s = CheckSimSource(c, Source());
  EXPECT_TRUE(test::IsError(s, Code::kInvalidArgument, "does not sense domain color.hsv"));
  EXPECT_TRUE(test::Contains(s.message(), "color.rgb"));
  EXPECT_TRUE(CheckSimSource(c, Source("colour", "hsv-camera")).ok());
}

TEST(SimSource, RefusesADomainWhoseDimensionsDifferFromTheSimulators) {
  core::Config c = SimConfig();
  c.domains["color.rgb"] = {"red", "green", "blue"};
  EXPECT_TRUE(test::IsError(CheckSimSource(c, Source()), Code::kInvalidArgument,
                            "must have the simulator's dimensions [r,g,b]"));
}

TEST(SimSource, GeneratesLabelledRowsInTheLearnersDimensions) {
  auto batch = GenerateSimBatch(SimConfig(), Source());
  ASSERT_TRUE(batch.ok()) << batch.status().ToString();
  EXPECT_TRUE(batch->Validate().ok());
  EXPECT_EQ(batch->features, *sim::DomainDims("color.rgb"));
  ASSERT_GT(batch->size(), 0);
  EXPECT_GT(batch->Classes().size(), 1u);
  for (const auto& label : batch->labels) EXPECT_FALSE(label.empty());
  EXPECT_TRUE(batch->x.allFinite());
}

TEST(SimSource, TheSameRobotAndSeedsGiveTheSameBatchAndAnotherRobotOtherNoise) {
  auto a = GenerateSimBatch(SimConfig("r1"), Source());
  auto again = GenerateSimBatch(SimConfig("r1"), Source());
  auto other = GenerateSimBatch(SimConfig("r2"), Source());
  ASSERT_TRUE(a.ok() && again.ok() && other.ok());
  EXPECT_EQ(a->x, again->x);
  EXPECT_EQ(a->labels, again->labels);
  ASSERT_EQ(a->x.rows(), other->x.rows());
  EXPECT_NE(a->x, other->x);  // sensor noise derived from the robot id
  // An explicit sensor seed overrides the robot id: two robots see with the same noise.
  core::SourceConfig fixed = Source();
  fixed.sensor_seed = 77;
  auto f1 = GenerateSimBatch(SimConfig("r1"), fixed), f2 = GenerateSimBatch(SimConfig("r2"), fixed);
  ASSERT_TRUE(f1.ok() && f2.ok());
  EXPECT_EQ(f1->x, f2->x);
}

TEST(SimSource, GenerateRefusesWhatCheckRefuses) {
  EXPECT_TRUE(test::IsError(GenerateSimBatch(SimConfig(), Source("upper")), Code::kInvalidArgument, "learner:"));
}

}  // namespace
}  // namespace rmx::daemon
