// Traversability cost transfer over DDS (paper §3, eq. 1-3) between two rmxd processes: a student
// (tilt cost) that walked Hall and Chiffon, a teacher (slowdown cost) that walked Hall and Room.
// Both observe Hall and publish rmx/Certainty; the student negotiates κ over rmx/Mapping, merges the
// teacher's model with it, and on Room, which only the teacher knows, its merged MSE is below its
// own.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "integration/harness.h"

namespace rmx::test {
namespace {

Json Robot(const std::string& id, int domain, const std::string& store, bool student) {
  Json dims = Json::array();
  for (int i = 0; i < 64; i++) dims.push_back("e" + std::to_string(i));
  Json learner = {{"name", "cost"}, {"kind", "traversability"}, {"domain", "elevation"}, {"seed", student ? 1 : 2},
                  {"options", {{"channels", 4}, {"regressor_epochs", 150}, {"autoencoder_epochs", 100}}}};
  if (student) learner["merge_from"] = {"teacher"};
  return {{"robot_id", id}, {"domain", domain}, {"store", store}, {"liveliness_lease_ms", 1000},
          {"domains", {{"elevation", dims}}}, {"learners", {learner}},
          {"merge", {{"policy", student ? "auto" : "off"}}}};
}

// A CSV of one area's segments as `observer` senses them, labelled with `policy`'s costs.
std::string Terrain(const TempDir& dir, const std::string& area, const std::string& part, const std::string& policy,
                    int observer) {
  const std::string path = dir.File(area + "-" + part + "-" + policy + "-" + std::to_string(observer) + ".csv");
  CmdResult r = RunCommand({Bin("rmx-sim"), "--what", "terrain", "--area", area, "--part", part, "--policy", policy,
                            "--segments", "150", "--seed", "5", "--sensor-seed", std::to_string(observer)}, 20);
  EXPECT_EQ(r.rc, 0) << r.err;
  std::ofstream(path) << r.out;
  return path;
}

std::string Cat(const TempDir& dir, const std::string& name, const std::string& a, const std::string& b) {
  std::ifstream fa(a), fb(b);
  std::string header, line, out;
  std::getline(fa, header);
  out = header + "\n";
  while (std::getline(fa, line)) out += line + "\n";
  std::getline(fb, line);  // same header
  while (std::getline(fb, line)) out += line + "\n";
  std::ofstream(dir.File(name)) << out;
  return dir.File(name);
}

TEST(Traversability, KappaAgreedOverDdsAndMergedStudentBeatsItselfOnTerrainOnlyTheTeacherKnows) {
  const int kDomain = 180;
  TempDir dir;
  auto student = StartRmxd(dir, Robot("student", kDomain, dir.File("s.db"), true));
  auto teacher = StartRmxd(dir, Robot("teacher", kDomain, dir.File("t.db"), false));
  ASSERT_GE(WaitUntil([&] {
    CmdResult r = Ctl(kDomain, "student", {"peers"});
    return r.rc == 0 && r.json.size() == 1 && r.json[0]["alive"] == true;
  }, 20), 0) << student->Log();

  const std::string s_hall = Terrain(dir, "hall", "train", "tilt", 1);
  const std::string t_hall = Terrain(dir, "hall", "train", "slowdown", 2);
  ASSERT_EQ(Ctl(kDomain, "student", {"ingest", "cost", Cat(dir, "s.csv", s_hall, Terrain(dir, "chiffon", "train", "tilt", 1))}).rc, 0);
  ASSERT_EQ(Ctl(kDomain, "teacher", {"ingest", "cost", Cat(dir, "t.csv", t_hall, Terrain(dir, "room", "train", "slowdown", 2))}).rc, 0);
  CmdResult ts = Ctl(kDomain, "student", {"train", "cost"});
  ASSERT_EQ(ts.rc, 0) << ts.err;
  CmdResult tt = Ctl(kDomain, "teacher", {"train", "cost"});
  ASSERT_EQ(tt.rc, 0) << tt.err;
  const std::string room_test = Terrain(dir, "room", "test", "tilt", 1);
  CmdResult before = Ctl(kDomain, "student", {"eval", "cost", room_test});
  ASSERT_EQ(before.rc, 0) << before.err;
  ASSERT_EQ(before.json["answered_by"]["teacher"], 0);

  // Before any certainty is shared, κ is refused with a reason, not NaN.
  CmdResult early = Ctl(kDomain, "student", {"negotiate", "teacher", "--kind", "traversability"});
  EXPECT_EQ(early.rc, 1);
  EXPECT_NE(early.err.find("no kappa"), std::string::npos) << early.err;

  // Both observe the Hall segments they walked (same context ids) and publish certainty scores.
  CmdResult os = Ctl(kDomain, "student", {"observe", s_hall});
  ASSERT_EQ(os.rc, 0) << os.err;
  EXPECT_EQ(os.json["certainties_published"], 105);
  ASSERT_EQ(Ctl(kDomain, "teacher", {"observe", t_hall}).rc, 0);
  ASSERT_GE(WaitUntil([&] {
    CmdResult m = Ctl(kDomain, "student", {"mappings"});
    return m.rc == 0 && !m.json["peer_observations"].empty() && m.json["peer_observations"][0]["certainties"] == 105;
  }, 20), 0) << student->Log();

  CmdResult n = Ctl(kDomain, "student", {"negotiate", "teacher", "--kind", "traversability"});
  ASSERT_EQ(n.rc, 0) << n.err << student->Log();
  const double kappa = n.json["scalars"]["kappa"];
  EXPECT_LT(kappa, -5);  // the teacher's slowdown cost runs about ten above the student's tilt
  EXPECT_GT(kappa, -15);
  EXPECT_GE(n.json["samples"].get<int>(), 10);
  // The teacher stored the same relation from its side.
  CmdResult tm = Ctl(kDomain, "teacher", {"mappings"});
  ASSERT_EQ(tm.json["mappings"].size(), 1u);
  EXPECT_DOUBLE_EQ(tm.json["mappings"][0]["scalars"]["kappa"].get<double>(), -kappa);

  // The agreement makes the teacher's stored model mergeable: the student's version 2 rests on it.
  ASSERT_GE(WaitUntil([&] {
    CmdResult s = Ctl(kDomain, "student", {"show", "cost"});
    return s.rc == 0 && s.json["version"] == 2;
  }, 30), 0) << student->Log();
  // The teacher (merge policy off) stored the student's model but merged nothing.
  CmdResult tshow = Ctl(kDomain, "teacher", {"show", "cost"});
  EXPECT_EQ(tshow.json["version"], 1) << teacher->Log();
  CmdResult after = Ctl(kDomain, "student", {"eval", "cost", room_test});
  ASSERT_EQ(after.rc, 0) << after.err;
  const double mse_own = before.json["mse"], mse_merged = after.json["mse"];
  std::printf("measured: kappa %.3f from %d certain Hall segments; Room MSE student alone %.3f, merged %.3f "
              "(teacher answered %d of %d)\n", kappa, n.json["samples"].get<int>(), mse_own, mse_merged,
              after.json["answered_by"]["teacher"].get<int>(), after.json["evaluated"].get<int>());
  EXPECT_LT(mse_merged, mse_own);
  EXPECT_GT(after.json["answered_by"]["teacher"].get<int>(), 0);

  CmdResult p = Ctl(kDomain, "student", {"predict", "cost", room_test});
  ASSERT_EQ(p.rc, 0) << p.err;
  ASSERT_EQ(p.json["predictions"].size(), 45u);
  long teacher_rows = 0;
  for (const auto& row : p.json["predictions"]) teacher_rows += row["answered_by"] == "teacher";
  EXPECT_EQ(teacher_rows, after.json["answered_by"]["teacher"].get<long>());
}

TEST(Traversability, ObservingBeforeTrainingIsRefusedAndStoresNothing) {
  const int kDomain = 181;
  TempDir dir;
  auto student = StartRmxd(dir, Robot("student", kDomain, dir.File("s.db"), true));
  ASSERT_GE(WaitUntil([&] { return Ctl(kDomain, "student", {"stats"}).rc == 0; }, 20), 0);
  CmdResult m = Ctl(kDomain, "student", {"mappings"});
  ASSERT_EQ(m.rc, 0);
  EXPECT_EQ(m.json["own_certainties"], 0);
  // Observing before training is refused with the reason, and stores nothing.
  const std::string hall = Terrain(dir, "hall", "train", "tilt", 1);
  CmdResult o = Ctl(kDomain, "student", {"observe", hall});
  EXPECT_EQ(o.rc, 1);
  EXPECT_NE(o.err.find("not trained"), std::string::npos) << o.err;
  EXPECT_EQ(Ctl(kDomain, "student", {"mappings"}).json["own_certainties"], 0);
}

}  // namespace
}  // namespace rmx::test
