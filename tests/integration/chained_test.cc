// Chained learning over DDS between three rmxd processes (Potnis 2018): robot A is taught from
// labelled images, labels the shared scenes it sees (rmx/Label); B, with a degraded camera, trains on
// its own view of those scenes with A's labels and labels them in turn for C. C's accuracy on objects
// of other kinds is measured and must beat chance; its model's provenance shows depth 2.
#include <gtest/gtest.h>

#include "integration/harness.h"

namespace rmx::test {
namespace {

constexpr int kSide = 24;

Json Robot(const std::string& id, int domain, const std::string& store, const std::string& camera,
           const std::string& teacher) {
  Json learner = {{"name", "objects"}, {"kind", "image-classifier"}, {"domain", "camera"},
                  {"options", {{"width", kSide}, {"height", kSide}, {"channels", 4}, {"features", "mean-hsv"},
                               {"camera", camera}}}};
  if (!teacher.empty()) learner["teacher"] = teacher;
  return {{"robot_id", id},
          {"domain", domain},
          {"store", store},
          {"liveliness_lease_ms", 1000},
          {"image_domains", {{"camera", {{"width", kSide}, {"height", kSide}, {"channels", 4}}}}},
          {"learners", {learner}}};
}

std::string Images(const TempDir& dir, const std::string& name, const std::string& kinds, int per_class, int seed) {
  const std::string out = dir.File(name);
  CmdResult r = RunCommand({Bin("rmx-images"), "colours", "--out", out, "--kinds", kinds, "--per-class",
                            std::to_string(per_class), "--seed", std::to_string(seed), "--size", std::to_string(kSide),
                            "--prefix", name + "-"}, 30);
  EXPECT_EQ(r.rc, 0) << r.err;
  return out;
}

long Counter(int domain, const std::string& robot, const std::string& name) {
  CmdResult r = Ctl(domain, robot, {"stats"});
  if (r.rc != 0 || !r.json.contains("counters")) return -1;
  return r.json["counters"].value(name, 0L);
}

bool Alive(int domain, const std::string& robot, const std::string& peer) {
  CmdResult r = Ctl(domain, robot, {"peers"});
  if (r.rc != 0) return false;
  for (const auto& p : r.json)
    if (p["robot_id"] == peer && p["alive"] == true) return true;
  return false;
}

// Teaches until `student` holds `n` labels (labels written before the student's reader matched are
// lost; teaching again is harmless: the student keeps the last label per scene).
bool TeachUntil(int domain, const std::string& teacher, const std::string& student, long n) {
  for (int attempt = 0; attempt < 5; attempt++) {
    CmdResult t = Ctl(domain, teacher, {"teach", "objects"});
    if (t.rc != 0) return false;
    if (WaitUntil([&] { return Counter(domain, student, "labels_received") >= n * (attempt + 1); }, 8) >= 0) return true;
  }
  return false;
}

TEST(Chained, ThreeRobotsATeachesBTeachesC) {
  const int kDomain = 170;
  TempDir dir;
  const std::string train = Images(dir, "train", "train", 12, 1);
  const std::string shared = Images(dir, "shared", "train", 15, 2);   // 90 scenes all three see
  const std::string holdout = Images(dir, "holdout", "train", 4, 3);  // C's own labelled hold-out
  const std::string test = Images(dir, "test", "test", 10, 4);        // other kinds of object

  auto a = StartRmxd(dir, Robot("robot-a", kDomain, dir.File("a.db"), "good", ""));
  auto b = StartRmxd(dir, Robot("robot-b", kDomain, dir.File("b.db"), "degraded", "robot-a"));
  auto c = StartRmxd(dir, Robot("robot-c", kDomain, dir.File("c.db"), "degraded", "robot-b"));
  ASSERT_GE(WaitUntil([&] { return Alive(kDomain, "robot-b", "robot-a") && Alive(kDomain, "robot-c", "robot-b"); }, 20), 0)
      << a->Log() << b->Log() << c->Log();

  // A is taught by people.
  CmdResult ing = Ctl(kDomain, "robot-a", {"ingest", "objects", train});
  ASSERT_EQ(ing.rc, 0) << ing.err;
  EXPECT_EQ(ing.json["stored"], 72);
  ASSERT_EQ(Ctl(kDomain, "robot-a", {"train", "objects"}).rc, 0) << a->Log();
  for (const char* r : {"robot-a", "robot-b", "robot-c"}) {
    CmdResult s = Ctl(kDomain, r, {"ingest", "objects", shared, "--shared"});
    ASSERT_EQ(s.rc, 0) << r << ": " << s.err;
    EXPECT_EQ(s.json["total"], 90);
  }
  // A student without labels cannot train yet, and says why.
  CmdResult early = Ctl(kDomain, "robot-b", {"train", "objects"});
  EXPECT_NE(early.rc, 0);
  EXPECT_NE(early.err.find("no labels from teacher robot-a"), std::string::npos) << early.err;

  ASSERT_TRUE(TeachUntil(kDomain, "robot-a", "robot-b", 90)) << a->Log() << b->Log();
  CmdResult tb = Ctl(kDomain, "robot-b", {"train", "objects"});
  ASSERT_EQ(tb.rc, 0) << tb.err << b->Log();
  ASSERT_TRUE(TeachUntil(kDomain, "robot-b", "robot-c", 90)) << b->Log() << c->Log();
  ASSERT_EQ(Ctl(kDomain, "robot-c", {"ingest", "objects", holdout}).rc, 0);
  CmdResult tc = Ctl(kDomain, "robot-c", {"train", "objects"});
  ASSERT_EQ(tc.rc, 0) << tc.err << c->Log();

  CmdResult show = Ctl(kDomain, "robot-c", {"show", "objects"});
  ASSERT_EQ(show.rc, 0) << show.err;
  const Json& prov = show.json["provenance"];
  EXPECT_EQ(prov["depth"], 2);
  ASSERT_EQ(prov["sources"].size(), 1u);
  EXPECT_EQ(prov["sources"][0]["owner"], "robot-b");
  EXPECT_EQ(prov["notes"]["labelled_by"], "robot-b/objects");
  const Json chain = Json::parse(prov["notes"]["chain"].get<std::string>());
  ASSERT_EQ(chain.size(), 3u) << chain.dump();
  EXPECT_EQ(chain[0]["robot"], "robot-a");
  EXPECT_EQ(chain[1]["robot"], "robot-b");
  EXPECT_EQ(chain[2]["robot"], "robot-c");
  EXPECT_EQ(chain[2]["depth"], 2);
  ASSERT_TRUE(chain[2]["holdout_accuracy"].is_number()) << chain.dump();  // C had a hold-out; B had none
  EXPECT_TRUE(chain[1]["holdout_accuracy"].is_null());

  const double chance = 1.0 / 6.0;
  for (const char* r : {"robot-a", "robot-b", "robot-c"}) {
    CmdResult ev = Ctl(kDomain, r, {"eval", "objects", test});
    ASSERT_EQ(ev.rc, 0) << r << ": " << ev.err;
    std::printf("measured: %s accuracy %.3f on %d test objects of unseen kinds (chance %.3f)\n", r,
                ev.json["accuracy"].get<double>(), ev.json["total"].get<int>(), chance);
    if (std::string(r) == "robot-c") {
      EXPECT_GT(ev.json["accuracy"].get<double>(), chance);
    }
  }
  std::printf("measured: robot-c hold-out accuracy %.3f (provenance)\n", chain[2]["holdout_accuracy"].get<double>());
}

}  // namespace
}  // namespace rmx::test
