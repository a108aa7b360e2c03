// Q-value reuse over DDS (Barrett, Taylor & Stone 2010) between rmxd processes: a source robot
// learns the 2-joint arm task and publishes its Q-function; a target robot learning the 4-joint task
// agrees χX/χA with it over rmx/Mapping from the names both declare, merges the source's model and
// learns only a correction on top. Its early-episode reward is compared with a robot learning from
// scratch with the same seeds (paired over seeds).
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "integration/harness.h"

namespace rmx::test {
namespace {

constexpr int kSeeds = 6;
const Json kArm2State = {"shoulder_pitch", "shoulder_pitch_vel", "shoulder_roll", "shoulder_roll_vel"};
const Json kArm4State = {"shoulder_pitch", "shoulder_pitch_vel", "shoulder_roll", "shoulder_roll_vel",
                         "elbow_roll",     "elbow_roll_vel",     "elbow_yaw",     "elbow_yaw_vel"};

Json Learner(const std::string& name, const std::string& task, int seed, int episodes) {
  return {{"name", name}, {"kind", "q-reuse"}, {"domain", "arm"}, {"seed", seed},
          {"options", {{"task", task}, {"episodes_per_train", episodes}}}};
}

Json Source(int domain, const std::string& store) {
  return {{"robot_id", "source"}, {"domain", domain}, {"store", store}, {"liveliness_lease_ms", 1000},
          {"domains", {{"arm", kArm2State}}}, {"learners", {Learner("arm", "arm2-sim", 7, 300)}},
          {"merge", {{"policy", "off"}}}};
}

// kSeeds learners of the 4-joint task, seeds 1..kSeeds; `reuse`: they merge the source's model.
Json Target(const std::string& id, int domain, const std::string& store, bool reuse) {
  Json learners = Json::array();
  for (int s = 1; s <= kSeeds; s++) {
    Json l = Learner("arm" + std::to_string(s), "arm4-sim", s, 25);
    if (reuse) l["merge_from"] = {"source"};
    // The scratch robot declares a correspondence naming a variable the source does not have.
    else l["correspondence"] = {{"elbow_yaw_vel", "elbow_yaw_vel"}};
    learners.push_back(l);
  }
  return {{"robot_id", id}, {"domain", domain}, {"store", store}, {"liveliness_lease_ms", 1000},
          {"domains", {{"arm", kArm4State}}}, {"learners", learners},
          {"merge", {{"policy", reuse ? "auto" : "off"}}}};
}

double Figure(const Json& stats, const std::string& learner, const std::string& figure) {
  for (const auto& l : stats["learners"])
    if (l["name"] == learner) return l["figures"][figure].get<double>();
  ADD_FAILURE() << "no learner " << learner;
  return NAN;
}

TEST(QReuse, TargetReusingTheSourcesQFunctionBeatsLearningFromScratchEarly) {
  const int kDomain = 185;
  TempDir dir;
  auto source = StartRmxd(dir, Source(kDomain, dir.File("s.db")));
  auto target = StartRmxd(dir, Target("target", kDomain, dir.File("t.db"), true));
  auto scratch = StartRmxd(dir, Target("scratch", kDomain, dir.File("x.db"), false));
  ASSERT_GE(WaitUntil([&] {
    CmdResult r = Ctl(kDomain, "target", {"peers"});
    return r.rc == 0 && r.json.size() == 2;
  }, 20), 0) << target->Log();

  CmdResult st = Ctl(kDomain, "source", {"train", "arm"});  // 300 episodes of the 2-joint task
  ASSERT_EQ(st.rc, 0) << st.err;
  ASSERT_GE(WaitUntil([&] {
    CmdResult m = Ctl(kDomain, "target", {"models", "--peer", "source"});
    return m.rc == 0 && !m.json.empty();
  }, 20), 0);
  // No merge before χ is agreed.
  CmdResult shown = Ctl(kDomain, "target", {"show", "arm1"});
  EXPECT_NE(shown.rc, 0) << "arm1 has a model before any agreement";

  // A correspondence naming what the source does not declare is refused by the source, with the name.
  CmdResult bad = Ctl(kDomain, "scratch", {"negotiate", "source", "--kind", "q-reuse"});
  EXPECT_EQ(bad.rc, 1);
  EXPECT_NE(bad.err.find("elbow_yaw_vel"), std::string::npos) << bad.err;

  CmdResult n = Ctl(kDomain, "target", {"negotiate", "source", "--kind", "q-reuse"});
  ASSERT_EQ(n.rc, 0) << n.err << target->Log();
  EXPECT_EQ(n.json["pairs"].size(), 9u);  // 4 state variables and 5 actions, equal names
  EXPECT_EQ(n.json["pairs"]["a:shoulder_roll+"], "a:shoulder_roll+");
  // Every target learner merged the source (a version that rests on it).
  ASSERT_GE(WaitUntil([&] {
    CmdResult s = Ctl(kDomain, "target", {"stats"});
    if (s.rc != 0) return false;
    for (int k = 1; k <= kSeeds; k++)
      if (Figure(s.json, "arm" + std::to_string(k), "sources") != 1) return false;
    return true;
  }, 30), 0) << target->Log();
  CmdResult show = Ctl(kDomain, "target", {"show", "arm1"});
  ASSERT_EQ(show.rc, 0);
  EXPECT_EQ(show.json["provenance"]["sources"][0]["owner"], "source");

  // 25 episodes each, same seeds: the first 25 episodes' mean reward.
  ASSERT_EQ(Ctl(kDomain, "target", {"train"}).rc, 0);
  ASSERT_EQ(Ctl(kDomain, "scratch", {"train"}).rc, 0);
  CmdResult ts = Ctl(kDomain, "target", {"stats"}), xs = Ctl(kDomain, "scratch", {"stats"});
  ASSERT_EQ(ts.rc, 0);
  ASSERT_EQ(xs.rc, 0);
  std::vector<double> diff;
  std::printf("measured: mean reward of episodes 1-25 (transfer vs scratch):");
  for (int k = 1; k <= kSeeds; k++) {
    const std::string l = "arm" + std::to_string(k);
    EXPECT_EQ(Figure(ts.json, l, "episodes"), 25);
    const double with = Figure(ts.json, l, "running_reward"), without = Figure(xs.json, l, "running_reward");
    std::printf(" %.1f/%.1f", with, without);
    diff.push_back(with - without);
  }
  const double mean = std::accumulate(diff.begin(), diff.end(), 0.0) / kSeeds;
  double var = 0;
  for (double d : diff) var += (d - mean) * (d - mean) / (kSeeds - 1);
  const double t = mean / std::sqrt(var / kSeeds);
  std::printf("\nmeasured: paired difference %.1f, t = %.2f over %d seeds\n", mean, t, kSeeds);
  // One-sided paired t-test at 5 % with 5 degrees of freedom: t > 2.015.
  EXPECT_GT(t, 2.015);
}

}  // namespace
}  // namespace rmx::test
