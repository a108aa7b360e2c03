#include "learn/traversability_learner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <memory>
#include <random>

#include "core/cbor.h"
#include "learn/registry.h"

namespace rmx::learn {
namespace {

using Eigen::VectorXd;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = 180.0 / kPi;
constexpr double kCell = 0.05;  // metres

std::vector<std::string> Names() {
  std::vector<std::string> n;
  for (int i = 0; i < 64; i++) n.push_back("e" + std::to_string(i));
  return n;
}

// A small synthetic terrain (unit_learn does not link lib/sim): a tilted plane (up to 8°) at a
// random height with a low bump and 1 mm noise; with `ripple`, flatter sand (up to 3°) with 1.5 cm
// ripples across it. The student's cost is the plane's angle from level in degrees, plus 2 on
// rippled sand (legs sink).
struct Segment {
  VectorXd t;
  double cost;
};

Segment MakeSegment(std::mt19937_64& rng, bool ripple) {
  std::uniform_real_distribution<double> u(-1, 1), pos(0, 7);
  const double slope = ripple ? 3 : 8;
  const double pitch = slope * u(rng), roll = slope * u(rng), offset = 0.5 * u(rng);
  const double bump = 0.005 * (1 + u(rng)), br = pos(rng), bc = pos(rng), phase = kPi * u(rng);
  Segment s{VectorXd(64), std::acos(std::cos(pitch / kDeg) * std::cos(roll / kDeg)) * kDeg + (ripple ? 2.0 : 0.0)};
  for (int r = 0; r < 8; r++)
    for (int c = 0; c < 8; c++) {
      double h = offset + std::tan(pitch / kDeg) * (c - 3.5) * kCell + std::tan(roll / kDeg) * (r - 3.5) * kCell;
      h += bump * std::exp(-((r - br) * (r - br) + (c - bc) * (c - bc)) / 4.5);
      if (ripple) h += 0.015 * std::sin(2 * kPi * c / 4 + phase);
      s.t[r * 8 + c] = h + 0.001 * u(rng);
    }
  return s;
}

std::vector<Segment> MakeSegments(uint64_t seed, int n, bool ripple) {
  std::mt19937_64 rng(seed);
  std::vector<Segment> out;
  for (int i = 0; i < n; i++) out.push_back(MakeSegment(rng, ripple));
  return out;
}

// Unseen terrain: every cell independent, with the same spread as the familiar segments.
std::vector<VectorXd> Noise(uint64_t seed, int n, double sd) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0, sd);
  std::vector<VectorXd> out;
  for (int i = 0; i < n; i++) {
    VectorXd t(64);
    for (auto& v : t) v = g(rng);
    out.push_back(t);
  }
  return out;
}

core::Dataset ToDataset(const std::vector<Segment>& segs, double cost_offset = 0) {
  core::Dataset d;
  d.features = Names();
  d.x.resize(long(segs.size()), 64);
  for (size_t i = 0; i < segs.size(); i++) {
    d.x.row(long(i)) = segs[i].t.transpose();
    d.labels.push_back(std::to_string(segs[i].cost + cost_offset));
  }
  return d;
}

TraversabilityOptions Small() {
  TraversabilityOptions o;
  o.regressor_epochs = 80;
  o.autoencoder_epochs = 80;
  o.channels = 4;
  o.hidden = 16;
  o.bottleneck = 6;
  o.learning_rate = 3e-3;
  return o;
}

std::unique_ptr<TraversabilityLearner> Make(uint64_t seed, TraversabilityOptions o = Small(),
                                            std::vector<std::string> inputs = Names()) {
  LearnerContext ctx;
  ctx.name = "trav";
  ctx.inputs = std::move(inputs);
  ctx.seed = seed;
  return std::make_unique<TraversabilityLearner>(ctx, o);
}

core::Observation Obs(const VectorXd& t) { return {"", {}, t}; }

double Score(const core::Prediction& p, const std::string& name) {
  for (const auto& [n, v] : p.scores)
    if (n == name) return v;
  ADD_FAILURE() << "no score " << name;
  return NAN;
}

core::Model SnapshotOf(const TraversabilityLearner& l, const std::string& owner = "robot-t", uint64_t version = 1) {
  auto m = l.Snapshot();
  EXPECT_TRUE(m.ok()) << m.status().ToString();
  core::Model model = std::move(m).value();
  model.owner = owner;
  model.learner = "trav";
  model.version = version;
  return model;
}

core::Mapping KappaMap(double kappa, double theta = 3.0) {
  core::Mapping m;
  m.peer = "robot-t";
  m.kind = "traversability";
  m.version = 1;
  m.scalars = {{"kappa", kappa}, {"theta", theta}};
  m.samples = 42;
  return m;
}

// The student knows plain ground; the teacher knows plain ground and rippled sand and reports
// costs 5 higher (κ = -5). Trained once for the suite.
class TraversabilityTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    plain_ = new std::vector<Segment>(MakeSegments(1, 200, false));
    sand_ = new std::vector<Segment>(MakeSegments(2, 100, true));
    plain_test_ = new std::vector<Segment>(MakeSegments(3, 60, false));
    sand_test_ = new std::vector<Segment>(MakeSegments(4, 60, true));
    student_ = Make(11).release();
    ASSERT_TRUE(student_->Train(ToDataset(*plain_)).ok());
    teacher_ = Make(22).release();
    std::vector<Segment> both(plain_->begin(), plain_->begin() + 100);
    both.insert(both.end(), sand_->begin(), sand_->end());
    ASSERT_TRUE(teacher_->Train(ToDataset(both, 5.0)).ok());
  }
  static void TearDownTestSuite() {
    delete student_;
    delete teacher_;
    delete plain_;
    delete sand_;
    delete plain_test_;
    delete sand_test_;
  }

  // A student restored from the suite's one, so that tests may merge into it.
  static std::unique_ptr<TraversabilityLearner> FreshStudent(TraversabilityOptions o = Small()) {
    auto s = Make(11, o);
    EXPECT_TRUE(s->Restore(SnapshotOf(*student_, "robot-s")).ok());
    return s;
  }

  static std::vector<Segment>* plain_;
  static std::vector<Segment>* sand_;
  static std::vector<Segment>* plain_test_;
  static std::vector<Segment>* sand_test_;
  static TraversabilityLearner* student_;
  static TraversabilityLearner* teacher_;
};
std::vector<Segment>* TraversabilityTest::plain_ = nullptr;
std::vector<Segment>* TraversabilityTest::sand_ = nullptr;
std::vector<Segment>* TraversabilityTest::plain_test_ = nullptr;
std::vector<Segment>* TraversabilityTest::sand_test_ = nullptr;
TraversabilityLearner* TraversabilityTest::student_ = nullptr;
TraversabilityLearner* TraversabilityTest::teacher_ = nullptr;

// Everything a snapshot holds, compared by prediction on a few segments.
void ExpectSamePredictions(const TraversabilityLearner& a, const TraversabilityLearner& b,
                           const std::vector<Segment>& segs) {
  for (size_t i = 0; i < std::min<size_t>(segs.size(), 10); i++) {
    auto pa = a.Predict(Obs(segs[i].t)), pb = b.Predict(Obs(segs[i].t));
    ASSERT_TRUE(pa.ok() && pb.ok());
    EXPECT_EQ(pa->value, pb->value);
    EXPECT_EQ(pa->certainty, pb->certainty);
    EXPECT_EQ(pa->scores, pb->scores);
  }
}

TEST(TraversabilityKind, IsRegisteredWithItsOptions) {
  Registry registry;
  RegisterBuiltinKinds(registry);
  const KindInfo* info = registry.Find("traversability");
  ASSERT_NE(info, nullptr);
  EXPECT_EQ(info->schema, kTraversabilitySchema);
  std::vector<std::string> names;
  for (const auto& o : info->options) names.push_back(o.name);
  EXPECT_EQ(names, (std::vector<std::string>{"regressor_epochs", "autoencoder_epochs", "learning_rate", "batch_size",
                                             "channels", "hidden", "bottleneck", "theta", "selection", "margin"}));
  LearnerContext ctx;
  ctx.inputs = Names();
  auto l = registry.Create("traversability", ctx, {{"selection", std::string("strict")}, {"margin", 0.25}});
  ASSERT_TRUE(l.ok()) << l.status().ToString();
  EXPECT_EQ((*l)->Kind(), "traversability");
  EXPECT_FALSE((*l)->Trained());
  EXPECT_EQ(registry.Create("traversability", ctx, {{"selection", std::string("best")}}).status().code(),
            Code::kInvalidArgument);
  EXPECT_EQ(registry.Create("traversability", ctx, {{"bottleneck", int64_t{64}}}).status().code(),
            Code::kInvalidArgument);
}

TEST(TraversabilityKind, CertaintyMapsUAroundTheta) {
  // σ(u - θ) with u = -a: 1/2 at the threshold, 3/4 when e is a third of e^-θ.
  EXPECT_DOUBLE_EQ(CertaintyFromA(-3.0, 3.0), 0.5);
  EXPECT_NEAR(CertaintyFromA(-3.0 - std::log(3.0), 3.0), 0.75, 1e-15);
  EXPECT_NEAR(CertaintyFromA(-3.0 + std::log(3.0), 3.0), 0.25, 1e-15);
  EXPECT_GT(CertaintyFromA(-5, 3), CertaintyFromA(-4, 3));  // lower a = more certain
  EXPECT_EQ(CertaintyFromA(-1000, 3), 1.0);
  EXPECT_EQ(CertaintyFromA(1000, 3), 0.0);
}

TEST(TraversabilityKind, SelectionOfEquation3) {
  const TerrainAssessment student{2.0, -4.0}, teacher{7.0, -3.0};  // u^S = 4 > u^T = 3
  const double kappa = -5, theta = 3;
  CostSelection c = SelectCost(SelectionRule::kPaper, student, teacher, kappa, theta, 0);
  EXPECT_FALSE(c.teacher);
  EXPECT_EQ(c.cost, 2.0);
  EXPECT_EQ(c.a, -4.0);
  // The teacher more certain: c^T + κ.
  c = SelectCost(SelectionRule::kPaper, {2.0, -2.0}, teacher, kappa, theta, 0);
  EXPECT_TRUE(c.teacher);
  EXPECT_EQ(c.cost, 2.0);  // 7 + (-5)
  EXPECT_EQ(c.a, -3.0);
  // A tie is eq. (3)'s "otherwise": the teacher.
  EXPECT_TRUE(SelectCost(SelectionRule::kPaper, {2.0, -3.0}, teacher, kappa, theta, 0).teacher);
}

TEST(TraversabilityKind, StrictSelectionKeepsACertainStudent) {
  const double kappa = -5, theta = 3, margin = 0.5;
  // The student is certain (u^S = 3.2 >= θ): it answers even though the teacher is more certain.
  EXPECT_FALSE(SelectCost(SelectionRule::kStrict, {2.0, -3.2}, {7.0, -4.0}, kappa, theta, margin).teacher);
  EXPECT_TRUE(SelectCost(SelectionRule::kPaper, {2.0, -3.2}, {7.0, -4.0}, kappa, theta, margin).teacher);
  // The student is uncertain (u^S = 2): the teacher needs a lead of more than the margin.
  EXPECT_FALSE(SelectCost(SelectionRule::kStrict, {2.0, -2.0}, {7.0, -2.5}, kappa, theta, margin).teacher);
  const CostSelection c = SelectCost(SelectionRule::kStrict, {2.0, -2.0}, {7.0, -2.6}, kappa, theta, margin);
  EXPECT_TRUE(c.teacher);
  EXPECT_EQ(c.cost, 2.0);
  // Ties go to the student.
  EXPECT_FALSE(SelectCost(SelectionRule::kStrict, {2.0, -2.0}, {7.0, -2.0}, kappa, theta, 0).teacher);
}

TEST_F(TraversabilityTest, RegressesTheCostOfFamiliarTerrain) {
  double mse = 0, var = 0, mean = 0;
  for (const auto& s : *plain_test_) mean += s.cost / double(plain_test_->size());
  for (const auto& s : *plain_test_) {
    auto p = student_->Predict(Obs(s.t));
    ASSERT_TRUE(p.ok()) << p.status().ToString();
    mse += std::pow(p->value - s.cost, 2) / double(plain_test_->size());
    var += std::pow(s.cost - mean, 2) / double(plain_test_->size());
    EXPECT_EQ(Score(*p, "teacher"), 0.0);
    EXPECT_EQ(Score(*p, "own_cost"), p->value);
  }
  // Costs spread over ~0..11°: the regressor explains most of their variance on unseen planes.
  EXPECT_LT(mse, 0.2 * var) << "mse " << mse << " variance " << var;
}

TEST_F(TraversabilityTest, FamiliarTerrainIsMoreCertainThanUnseenTerrain) {
  // Unseen: independent cells with the same spread (after centring) as the familiar planes, so that
  // the difference is the structure the autoencoder learned, not the amplitude.
  double spread = 0;
  for (const auto& s : *plain_test_) spread += (s.t.array() - s.t.mean()).square().sum() / 64 / 60;
  const auto noise = Noise(5, 60, std::sqrt(spread));
  std::vector<double> familiar_a;
  double familiar_certainty = 0, unseen_certainty = 0;
  for (const auto& s : *plain_test_) {
    auto p = student_->Predict(Obs(s.t));
    ASSERT_TRUE(p.ok());
    familiar_a.push_back(Score(*p, "a"));
    EXPECT_EQ(Score(*p, "a"), Score(*p, "own_a"));
    EXPECT_EQ(Score(*p, "a"), student_->AssessOwn(s.t)->a);
    EXPECT_DOUBLE_EQ(p->certainty, CertaintyFromA(Score(*p, "a"), Small().theta));
    familiar_certainty += p->certainty / 60;
  }
  std::sort(familiar_a.begin(), familiar_a.end());
  const double familiar_worst_decile = familiar_a[54];
  int above = 0;
  for (const auto& t : noise) {
    auto p = student_->Predict(Obs(t));
    ASSERT_TRUE(p.ok());
    above += Score(*p, "a") > familiar_worst_decile;
    unseen_certainty += p->certainty / 60;
  }
  // Lower a(t) = more certain: nearly every unseen segment reconstructs worse than 90 % of familiar ones.
  EXPECT_GE(above, 54);
  EXPECT_GT(familiar_certainty, unseen_certainty);
  // The teacher, trained on sand, is more certain on sand than the student, which never saw it.
  double student_a = 0, teacher_a = 0;
  for (const auto& s : *sand_test_) {
    student_a += student_->AssessOwn(s.t)->a;
    teacher_a += teacher_->AssessOwn(s.t)->a;
  }
  EXPECT_LT(teacher_a, student_a);
}

TEST_F(TraversabilityTest, TrainingParsesCostLabelsStrictly) {
  auto l = Make(1);
  const std::vector<Segment> few(plain_->begin(), plain_->begin() + 8);
  for (const std::string bad : {"abc", "1.5x", " 1", "1 ", "+1", "nan", "inf", "-inf", "0x10", "1,5"}) {
    core::Dataset d = ToDataset(few);
    d.labels[3] = bad;
    const Status s = l->Train(d);
    EXPECT_EQ(s.code(), Code::kInvalidArgument) << "'" << bad << "'";
    EXPECT_NE(s.message().find("row 3"), std::string::npos) << s.message();
    EXPECT_FALSE(l->Trained());
  }
  // Unlabelled rows and rows with a missing cell are skipped; "-1e-2" and "3" are numbers.
  core::Dataset d = ToDataset(few);
  d.labels[0] = "";
  d.labels[1] = "-1e-2";
  d.labels[2] = "3";
  d.x(4, 10) = NAN;
  TraversabilityOptions quick = Small();
  quick.regressor_epochs = quick.autoencoder_epochs = 2;
  auto q = Make(1, quick);
  ASSERT_TRUE(q->Train(d).ok());
  EXPECT_EQ(q->Stats().trained_instances, 6);
  EXPECT_EQ(q->Stats().train_calls, 1);
  d.labels.assign(8, "");
  EXPECT_EQ(q->Train(d).code(), Code::kInvalidArgument);  // nothing usable
}

TEST_F(TraversabilityTest, TrainingRefusesOtherFeatures) {
  core::Dataset d = ToDataset(std::vector<Segment>(plain_->begin(), plain_->begin() + 4));
  auto renamed = d;
  renamed.features[7] = "x";
  EXPECT_EQ(Make(1)->Train(renamed).code(), Code::kInvalidArgument);
  auto narrow = Make(1, Small(), {});
  core::Dataset small;
  small.features = {"a", "b"};
  small.x = Eigen::MatrixXd::Zero(2, 2);
  small.labels = {"1", "2"};
  EXPECT_EQ(narrow->Train(small).code(), Code::kInvalidArgument);
  EXPECT_TRUE(narrow->FeatureSpace().empty());
}

TEST_F(TraversabilityTest, PredictPreconditions) {
  auto untrained = Make(1);
  EXPECT_EQ(untrained->Predict(Obs((*plain_)[0].t)).status().code(), Code::kFailedPrecondition);
  EXPECT_EQ(student_->Predict(Obs(VectorXd::Zero(63))).status().code(), Code::kInvalidArgument);
  VectorXd nan = (*plain_)[0].t;
  nan[5] = NAN;
  EXPECT_EQ(student_->Predict(Obs(nan)).status().code(), Code::kInvalidArgument);
  core::Observation named{"", Names(), (*plain_)[0].t};
  EXPECT_TRUE(student_->Predict(named).ok());
  named.features[0] = "zz";
  EXPECT_EQ(student_->Predict(named).status().code(), Code::kInvalidArgument);
  EXPECT_EQ(student_->AssessTeacher((*plain_)[0].t).status().code(), Code::kFailedPrecondition);
}

TEST_F(TraversabilityTest, ABatchAssessmentAnswersAsEachSegmentAlone) {
  // 120 segments: one full block of SmallCnn::Forward's columns (64) and a partial one.
  std::vector<Segment> segs = *plain_test_;
  segs.insert(segs.end(), sand_test_->begin(), sand_test_->end());
  ASSERT_GT(segs.size(), size_t(SmallCnn::kForwardBlock));
  ASSERT_NE(segs.size() % size_t(SmallCnn::kForwardBlock), 0u);
  Eigen::MatrixXd batch(kTraversabilityInputs, long(segs.size()));
  for (size_t i = 0; i < segs.size(); i++) batch.col(long(i)) = segs[i].t;
  VectorXd cost, a;
  ASSERT_TRUE(student_->AssessOwnBatch(batch, &cost, &a).ok());
  ASSERT_EQ(cost.size(), batch.cols());
  ASSERT_EQ(a.size(), batch.cols());
  for (size_t i = 0; i < segs.size(); i++) {
    const TerrainAssessment one = *student_->AssessOwn(segs[i].t);
    EXPECT_NEAR(cost[long(i)], one.cost, 1e-9 * std::max(1.0, std::abs(one.cost))) << i;
    EXPECT_NEAR(a[long(i)], one.a, 1e-9 * std::max(1.0, std::abs(one.a))) << i;
  }
  // Errors leave the outputs as they were.
  const VectorXd cost_before = cost, a_before = a;
  EXPECT_EQ(Make(1)->AssessOwnBatch(batch, &cost, &a).code(), Code::kFailedPrecondition);
  EXPECT_EQ(student_->AssessOwnBatch(batch.topRows(63), &cost, &a).code(), Code::kInvalidArgument);
  Eigen::MatrixXd nan = batch;
  nan(5, 3) = NAN;
  EXPECT_EQ(student_->AssessOwnBatch(nan, &cost, &a).code(), Code::kInvalidArgument);
  EXPECT_EQ(cost, cost_before);
  EXPECT_EQ(a, a_before);
}

TEST_F(TraversabilityTest, TrainingIsDeterministicInTheSeed) {
  TraversabilityOptions o = Small();
  o.regressor_epochs = o.autoencoder_epochs = 10;
  const core::Dataset d = ToDataset(std::vector<Segment>(plain_->begin(), plain_->begin() + 50));
  auto a = Make(7, o), b = Make(7, o), c = Make(8, o);
  ASSERT_TRUE(a->Train(d).ok());
  ASSERT_TRUE(b->Train(d).ok());
  ASSERT_TRUE(c->Train(d).ok());
  EXPECT_EQ(a->Snapshot()->payload, b->Snapshot()->payload);
  EXPECT_NE(a->Snapshot()->payload, c->Snapshot()->payload);
}

TEST_F(TraversabilityTest, SnapshotRoundTripIntoAScratchLearner) {
  // As Registry::Validate does: no inputs, default options.
  auto scratch = Make(99, TraversabilityOptions(), {});
  const core::Model m = SnapshotOf(*student_, "robot-s");
  EXPECT_EQ(m.kind, "traversability");
  EXPECT_EQ(m.schema, kTraversabilitySchema);
  EXPECT_EQ(m.feature_space, Names());
  ASSERT_TRUE(scratch->Restore(m).ok());
  EXPECT_TRUE(scratch->Trained());
  EXPECT_EQ(scratch->FeatureSpace(), Names());
  EXPECT_EQ(scratch->Snapshot()->payload, m.payload);
  ExpectSamePredictions(*student_, *scratch, *sand_test_);
  EXPECT_EQ(scratch->Stats().trained_instances, 200);
  // What the daemon's intake does with a peer's model.
  Registry registry;
  RegisterBuiltinKinds(registry);
  const Status valid = registry.Validate(m);
  EXPECT_TRUE(valid.ok()) << valid.ToString();
  core::Model broken = m;
  broken.payload.back() ^= 0xff;
  broken.payload.pop_back();
  EXPECT_EQ(registry.Validate(broken).code(), Code::kCorrupt);

  // An untrained learner with inputs snapshots without nets and restores as untrained.
  auto empty = Make(1);
  auto em = empty->Snapshot();
  ASSERT_TRUE(em.ok());
  auto other = Make(2, Small(), {});
  ASSERT_TRUE(other->Restore(*em).ok());
  EXPECT_FALSE(other->Trained());
  EXPECT_EQ(other->FeatureSpace(), Names());
  EXPECT_EQ(Make(3, Small(), {})->Snapshot().status().code(), Code::kFailedPrecondition);
}

TEST_F(TraversabilityTest, MergedSnapshotRoundTripKeepsTeacherAndKappa) {
  auto s = FreshStudent();
  ASSERT_TRUE(s->Merge(SnapshotOf(*teacher_), KappaMap(-5)).ok());
  auto scratch = Make(99, TraversabilityOptions(), {});
  ASSERT_TRUE(scratch->Restore(SnapshotOf(*s, "robot-s", 2)).ok());
  EXPECT_TRUE(scratch->Merged());
  EXPECT_EQ(scratch->kappa(), -5);
  EXPECT_EQ(scratch->merged_theta(), 3.0);
  ExpectSamePredictions(*s, *scratch, *sand_test_);
  ExpectSamePredictions(*s, *scratch, *plain_test_);
  EXPECT_EQ(scratch->Snapshot()->provenance, s->Snapshot()->provenance);
}

// Decodes a snapshot's payload, lets `edit` change it and re-encodes it.
core::Model Edited(core::Model m, const std::function<void(core::Json&)>& edit) {
  core::Json j = *core::FromCbor(m.payload);
  edit(j);
  m.payload = core::ToCbor(j);
  return m;
}

TEST_F(TraversabilityTest, RestoreRefusesBadModelsAndLeavesTheLearnerUnchanged) {
  auto s = FreshStudent();
  ASSERT_TRUE(s->Merge(SnapshotOf(*teacher_), KappaMap(-5)).ok());
  const core::Model good = SnapshotOf(*s, "robot-s", 2);
  const core::Bytes before = s->Snapshot()->payload;

  struct Case {
    std::string what;
    core::Model model;
    Code code;
  };
  std::vector<Case> cases;
  core::Model m = good;
  m.kind = "property";
  cases.push_back({"other kind", m, Code::kUnsupported});
  m = good;
  m.schema = kTraversabilitySchema + 1;
  cases.push_back({"newer schema", m, Code::kUnsupported});
  m = good;
  m.schema = 0;
  cases.push_back({"schema 0", m, Code::kCorrupt});
  m = good;
  m.payload = {0xff, 0x00, 0x13};
  cases.push_back({"garbage", m, Code::kCorrupt});
  m = good;
  m.payload.resize(m.payload.size() / 2);
  cases.push_back({"truncated", m, Code::kCorrupt});
  m = good;
  m.feature_space[0] = "other";
  cases.push_back({"feature space differs from payload", m, Code::kCorrupt});
  cases.push_back(
      {"63 inputs", Edited(good, [](core::Json& j) { j["inputs"].erase(j["inputs"].begin()); }), Code::kCorrupt});
  cases.push_back({"short regressor", Edited(good, [](core::Json& j) {
                     auto& bin = j["own"]["regressor"].get_binary();
                     bin.resize(bin.size() - 8);
                   }), Code::kCorrupt});
  cases.push_back({"NaN parameter", Edited(good, [](core::Json& j) {
                     auto& bin = j["teacher"]["model"]["autoencoder"].get_binary();
                     const double nan = NAN;
                     std::memcpy(bin.data() + 16, &nan, 8);  // little-endian hosts: the codec's byte order
                   }), Code::kCorrupt});
  cases.push_back({"zero scale", Edited(good, [](core::Json& j) { j["own"]["scale"] = 0.0; }), Code::kCorrupt});
  cases.push_back(
      {"negative cost sd", Edited(good, [](core::Json& j) { j["own"]["cost_std"] = -1.0; }), Code::kCorrupt});
  cases.push_back({"NaN kappa", Edited(good, [](core::Json& j) { j["teacher"]["kappa"] = NAN; }), Code::kCorrupt});
  cases.push_back(
      {"channels out of range", Edited(good, [](core::Json& j) { j["own"]["channels"] = 65; }), Code::kCorrupt});
  cases.push_back({"architecture not matching parameters",
                   Edited(good, [](core::Json& j) { j["own"]["hidden"] = 17; }), Code::kCorrupt});
  cases.push_back({"missing teacher field", Edited(good, [](core::Json& j) { j.erase("teacher"); }), Code::kCorrupt});
  cases.push_back({"teacher without source", Edited(good, [](core::Json& j) { j["teacher"].erase("source"); }),
                   Code::kCorrupt});
  for (const auto& c : cases) {
    const Status st = s->Restore(c.model);
    EXPECT_EQ(st.code(), c.code) << c.what << ": " << st.ToString();
    EXPECT_EQ(s->Snapshot()->payload, before) << c.what;
  }
  // Restoring into a learner configured with other inputs is the caller's mistake.
  std::vector<std::string> other = Names();
  other[0] = "z0";
  EXPECT_EQ(Make(1, Small(), other)->Restore(good).code(), Code::kInvalidArgument);
  // And the good one restores.
  EXPECT_TRUE(Make(1, Small(), {})->Restore(good).ok());
}

TEST_F(TraversabilityTest, MergeNeedsAnAgreedKappa) {
  auto s = FreshStudent();
  const core::Bytes before = s->Snapshot()->payload;
  core::Mapping no_kappa = KappaMap(-5);
  no_kappa.scalars.erase("kappa");
  auto r = s->Merge(SnapshotOf(*teacher_), no_kappa);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), Code::kFailedPrecondition);
  EXPECT_NE(r.status().message().find("no agreed kappa"), std::string::npos) << r.status().message();
  EXPECT_EQ(s->Merge(SnapshotOf(*teacher_), core::Mapping::Identity()).status().code(), Code::kFailedPrecondition);
  EXPECT_FALSE(s->Merged());
  EXPECT_EQ(s->Snapshot()->payload, before);
}

TEST_F(TraversabilityTest, MergingAnEmptyModelChangesNothing) {
  auto s = FreshStudent();
  const core::Bytes before = s->Snapshot()->payload;
  auto r = s->Merge(SnapshotOf(*Make(5)), KappaMap(-5));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_FALSE(r->changed);
  EXPECT_FALSE(s->Merged());
  EXPECT_EQ(s->Snapshot()->payload, before);
}

TEST_F(TraversabilityTest, MergeRefusesCorruptAndForeignModels) {
  auto s = FreshStudent();
  const core::Bytes before = s->Snapshot()->payload;
  core::Model peer = SnapshotOf(*teacher_);
  core::Model m = peer;
  m.payload = {1, 2, 3};
  EXPECT_EQ(s->Merge(m, KappaMap(-5)).status().code(), Code::kCorrupt);
  m = peer;
  m.kind = "property";
  EXPECT_EQ(s->Merge(m, KappaMap(-5)).status().code(), Code::kInvalidArgument);
  m = peer;
  m.schema = kTraversabilitySchema + 1;
  EXPECT_EQ(s->Merge(m, KappaMap(-5)).status().code(), Code::kUnsupported);
  EXPECT_EQ(s->Merge(peer, KappaMap(NAN)).status().code(), Code::kInvalidArgument);
  EXPECT_EQ(s->Merge(peer, KappaMap(-5, INFINITY)).status().code(), Code::kInvalidArgument);
  // A peer over other elevation names.
  std::vector<std::string> other = Names();
  other[3] = "q";
  auto foreign = Make(5, Small(), other);
  EXPECT_EQ(s->Merge(SnapshotOf(*foreign), KappaMap(-5)).status().code(), Code::kInvalidArgument);
  EXPECT_FALSE(s->Merged());
  EXPECT_EQ(s->Snapshot()->payload, before);
}

TEST_F(TraversabilityTest, MergedPredictorFollowsEquation3AndSaysWhoAnswered) {
  auto s = FreshStudent();
  auto r = s->Merge(SnapshotOf(*teacher_, "robot-t", 4), KappaMap(-5));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_TRUE(r->changed);
  ASSERT_EQ(r->provenance.sources.size(), 1u);
  EXPECT_EQ(r->provenance.sources[0], (core::ModelSource{"robot-t", "trav", 4, "robot-t:traversability@1"}));
  EXPECT_EQ(r->provenance.chain_depth, 1u);
  EXPECT_EQ(s->Snapshot()->provenance, r->provenance);
  EXPECT_EQ(s->Stats().figures[0], (std::pair<std::string, double>("merged", 1.0)));
  EXPECT_EQ(s->Stats().figures[1], (std::pair<std::string, double>("kappa", -5.0)));

  double student_mse = 0, merged_mse = 0;
  int teacher_answers = 0;
  for (const auto& seg : *sand_test_) {
    auto p = s->Predict(Obs(seg.t));
    ASSERT_TRUE(p.ok());
    const TerrainAssessment own = *s->AssessOwn(seg.t), teacher = *s->AssessTeacher(seg.t);
    const CostSelection pick = SelectCost(SelectionRule::kPaper, own, teacher, -5, 3, 0);
    EXPECT_EQ(p->value, pick.cost);
    EXPECT_EQ(Score(*p, "teacher"), pick.teacher ? 1.0 : 0.0);
    EXPECT_EQ(Score(*p, "a"), pick.a);
    EXPECT_EQ(Score(*p, "own_cost"), own.cost);
    EXPECT_EQ(Score(*p, "teacher_cost"), teacher.cost);
    EXPECT_EQ(Score(*p, "teacher_a"), teacher.a);
    EXPECT_EQ(Score(*p, "kappa"), -5);
    EXPECT_DOUBLE_EQ(p->certainty, CertaintyFromA(pick.a, 3));
    teacher_answers += pick.teacher;
    student_mse += std::pow(own.cost - seg.cost, 2);
    merged_mse += std::pow(p->value - seg.cost, 2);
  }
  // On sand, which only the teacher knows, the teacher mostly answers, and helps.
  EXPECT_GE(teacher_answers, 45);
  EXPECT_LT(merged_mse, 0.5 * student_mse) << merged_mse / 60 << " vs " << student_mse / 60;

  // The same teacher and κ again: nothing changes; another κ: a new merge.
  auto again = s->Merge(SnapshotOf(*teacher_, "robot-t", 4), KappaMap(-5));
  ASSERT_TRUE(again.ok());
  EXPECT_FALSE(again->changed);
  auto other = s->Merge(SnapshotOf(*teacher_, "robot-t", 4), KappaMap(-4.5));
  ASSERT_TRUE(other.ok());
  EXPECT_TRUE(other->changed);
  EXPECT_EQ(s->kappa(), -4.5);
}

TEST_F(TraversabilityTest, StrictRuleLeavesFamiliarTerrainToTheStudent) {
  TraversabilityOptions strict = Small();
  strict.selection = SelectionRule::kStrict;
  auto s = FreshStudent(strict);
  ASSERT_TRUE(s->Merge(SnapshotOf(*teacher_), KappaMap(-5)).ok());
  for (const auto& seg : *plain_test_) {
    auto p = s->Predict(Obs(seg.t));
    ASSERT_TRUE(p.ok());
    const TerrainAssessment own = *s->AssessOwn(seg.t), teacher = *s->AssessTeacher(seg.t);
    EXPECT_EQ(Score(*p, "teacher") == 1.0, SelectCost(SelectionRule::kStrict, own, teacher, -5, 3, 0).teacher);
    if (-own.a >= 3) {
      EXPECT_EQ(Score(*p, "teacher"), 0.0);
    }
  }
}

TEST_F(TraversabilityTest, RetrainingKeepsTheTeacher) {
  auto s = FreshStudent();
  ASSERT_TRUE(s->Merge(SnapshotOf(*teacher_), KappaMap(-5)).ok());
  ASSERT_TRUE(s->Train(ToDataset(std::vector<Segment>(plain_->begin(), plain_->begin() + 20))).ok());
  EXPECT_TRUE(s->Merged());
  EXPECT_EQ(s->kappa(), -5);
  EXPECT_EQ(s->Stats().trained_instances, 20);
  ASSERT_EQ(s->Snapshot()->provenance.sources.size(), 1u);
}

}  // namespace
}  // namespace rmx::learn
