#include "learn/replay_learner.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "core/cbor.h"
#include "learn/mlp.h"
#include "learn/registry.h"

namespace rmx::learn {
namespace {

using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;

const Vector3d kRed(.72, .16, .18), kWhite(.82, .80, .76), kBlack(.14, .13, .15);

// n frames around `centre` with noise sd .03 per channel (as the hexapod sim), labelled `label`.
core::Dataset Cluster(const Vector3d& centre, const std::string& label, int n, uint64_t seed) {
  Rng rng(seed);
  core::Dataset d;
  d.features = {"r", "g", "b"};
  d.x.resize(n, 3);
  for (int i = 0; i < n; i++) {
    for (int k = 0; k < 3; k++) {
      // Irwin-Hall: the sum of 12 uniforms, minus 6, is close to N(0, 1).
      double z = -6;
      for (int u = 0; u < 12; u++) z += Uniform01(rng);
      d.x(i, k) = centre[k] + .03 * z;
    }
    d.labels.push_back(label);
  }
  return d;
}

core::Dataset Join(core::Dataset a, const core::Dataset& b) {
  EXPECT_TRUE(a.Append(b).ok());
  return a;
}

// The paper's settings (§V), which the tests of Alg. 1 and 2 below check; the defaults differ
// (measured in docs/results/replay.md) and have tests of their own.
ReplayLearnerOptions Paper() {
  ReplayLearnerOptions o;
  o.discriminator_hidden = o.encoder_hidden = {30, 30, 15};
  o.latent = 2;
  o.epochs = 10;
  o.generator_epochs = 0;
  o.acceptance = 0.9;
  o.normalise = o.gaussian_code = o.residual_noise = o.scale_samples = o.distill = false;
  o.reservoir = 0;
  return o;
}

ReplayLearner Make(std::vector<std::string> inputs = {"r", "g", "b"}, ReplayLearnerOptions o = Paper(), uint64_t seed = 1) {
  LearnerContext ctx;
  ctx.robot_id = "robot-a";
  ctx.name = "terrain";
  ctx.inputs = std::move(inputs);
  ctx.seed = seed;
  return ReplayLearner(ctx, std::move(o));
}

core::Observation Obs(const Vector3d& x) { return core::Observation{"", {}, x}; }

std::string Label(const ReplayLearner& l, const Vector3d& x) {
  auto p = l.Predict(Obs(x));
  EXPECT_TRUE(p.ok()) << p.status().ToString();
  return p.ok() ? p->label : "";
}

double Accuracy(const ReplayLearner& l, const core::Dataset& d) {
  long right = 0;
  for (long i = 0; i < d.size(); i++) {
    auto p = l.Predict(core::Observation{"", d.features, d.x.row(i).transpose()});
    right += p.ok() && p->label == d.labels[size_t(i)];
  }
  return double(right) / double(d.size());
}

double Score(const core::Prediction& p, const std::string& label) {
  for (const auto& [l, s] : p.scores)
    if (l == label) return s;
  return NAN;
}

core::Model Snap(const ReplayLearner& l, const std::string& owner = "robot-b", uint64_t version = 1) {
  auto m = l.Snapshot();
  EXPECT_TRUE(m.ok()) << m.status().ToString();
  core::Model out = *m;
  out.owner = owner;
  out.learner = "terrain";
  out.version = version;
  return out;
}

core::Model Edited(core::Model m, const std::function<void(core::Json&)>& edit) {
  core::Json j = *core::FromCbor(m.payload);
  edit(j);
  m.payload = core::ToCbor(j);
  return m;
}

std::vector<int> Sizes(const core::Json& net) { return (*DecodeMlp(net, "net")).Sizes(); }

// A target that knows red is easy and black hard, trained once (shared by several tests).
const ReplayLearner& RedEasyBlackHard() {
  static ReplayLearner* l = [] {
    auto* r = new ReplayLearner(Make());
    EXPECT_TRUE(r->Train(Join(Cluster(kRed, "easy", 150, 1), Cluster(kBlack, "hard", 150, 2))).ok());
    return r;
  }();
  return *l;
}

TEST(ReplayKind, DefaultsAreThoseMeasuredOnRealDataAndThePapersWhereTheyServe) {
  const KindInfo k = ReplayLearnerKind();
  EXPECT_EQ(k.kind, "replay");
  auto o = core::ResolveOptions(k.options, {});
  ASSERT_TRUE(o.ok()) << o.status().ToString();
  // The paper's (§V), kept:
  EXPECT_DOUBLE_EQ(o->GetNumber("learning_rate"), 0.001);
  EXPECT_DOUBLE_EQ(o->GetNumber("delta"), 0.002);
  EXPECT_EQ(o->GetInt("samples"), 200);
  EXPECT_DOUBLE_EQ(o->GetNumber("epsilon"), 0.1);
  // Changed for many classes and real data (docs/results/replay.md, ablations):
  EXPECT_EQ(o->GetString("discriminator_hidden"), "auto");
  EXPECT_EQ(o->GetString("encoder_hidden"), "auto");
  EXPECT_EQ(o->GetInt("latent"), 0);
  EXPECT_EQ(o->GetInt("epochs"), 20);
  EXPECT_EQ(o->GetInt("generator_epochs"), 50);
  EXPECT_DOUBLE_EQ(o->GetNumber("acceptance"), 0.5);
  for (const char* on : {"normalise", "gaussian_code", "residual_noise", "scale_samples", "distill", "share_reservoir"})
    EXPECT_TRUE(o->GetBool(on)) << on;
  for (const char* off : {"consistent", "adopt_classes", "balance"}) EXPECT_FALSE(o->GetBool(off)) << off;
  EXPECT_EQ(o->GetInt("reservoir"), 1000);
  const ReplayLearnerOptions d;  // the struct's defaults are the kind's
  EXPECT_EQ(d.discriminator_hidden, kAutoLayers);
  EXPECT_EQ(d.reservoir, 1000);
  EXPECT_TRUE(d.distill);
  LearnerContext ctx;
  ctx.name = "t";
  EXPECT_NE(k.create(ctx, *o), nullptr);
  o->Set("discriminator_hidden", std::string("30,x"));
  EXPECT_EQ(k.create(ctx, *o), nullptr);  // logged, naming the option
}

TEST(ReplayKind, IsRegisteredAmongTheBuiltinKinds) {
  Registry r;
  RegisterBuiltinKinds(r);
  LearnerContext ctx;
  ctx.name = "t";
  auto l = r.Create("replay", ctx, {{"latent", int64_t{3}}, {"labels", std::string("hard, easy")}});
  ASSERT_TRUE(l.ok()) << l.status().ToString();
  EXPECT_EQ((*l)->Kind(), "replay");
  EXPECT_FALSE(r.Create("replay", ctx, {{"epsilon", -1.0}}).ok());
}

TEST(ParseLayerSizes, AcceptsCommaSeparatedPositiveSizes) {
  EXPECT_EQ(*ParseLayerSizes("30,30,15", "h"), (std::vector<int>{30, 30, 15}));
  EXPECT_EQ(*ParseLayerSizes(" 8, 4", "h"), (std::vector<int>{8, 4}));
  EXPECT_EQ(*ParseLayerSizes("auto", "h"), kAutoLayers);
  EXPECT_TRUE(ParseLayerSizes("", "h")->empty());
  for (const char* bad : {"30,,15", "a", "0", "30,", "5x", "-3"}) {
    auto r = ParseLayerSizes(bad, "encoder_hidden");
    EXPECT_FALSE(r.ok()) << bad;
    if (!r.ok()) {
      EXPECT_NE(r.status().message().find("encoder_hidden"), std::string::npos);
    }
  }
}

TEST(ReplayLearner, NetsHaveThePapersSizesGeneralisedToTheInputs) {
  const core::Json j = *core::FromCbor(Snap(RedEasyBlackHard()).payload);
  ASSERT_EQ(j["classes"].size(), 2u);
  EXPECT_EQ(Sizes(j["classes"][0]["discriminator"]), (std::vector<int>{3, 30, 30, 15, 2}));
  EXPECT_EQ(Sizes(j["classes"][0]["encoder"]), (std::vector<int>{3, 30, 30, 15, 2}));
  EXPECT_EQ(Sizes(j["classes"][0]["decoder"]), (std::vector<int>{2, 15, 30, 30, 3}));

  ReplayLearnerOptions o = Paper();
  o.samples = 20;
  o.epochs = 1;
  ReplayLearner five = Make({"a", "b", "c", "d", "e"}, o);
  core::Dataset d;
  d.features = {"a", "b", "c", "d", "e"};
  d.x = MatrixXd::Constant(4, 5, 0.5);
  d.labels = {"x", "x", "y", "y"};
  d.x.bottomRows(2).array() += 0.3;
  ASSERT_TRUE(five.Train(d).ok());
  const core::Json k = *core::FromCbor(five.Snapshot()->payload);
  EXPECT_EQ(Sizes(k["classes"][1]["discriminator"]), (std::vector<int>{5, 30, 30, 15, 2}));
  EXPECT_EQ(Sizes(k["classes"][1]["decoder"]), (std::vector<int>{2, 15, 30, 30, 5}));
}

TEST(ReplayLearner, SeparatesTwoFabricsAndSaysHowSureItIs) {
  const ReplayLearner& l = RedEasyBlackHard();
  EXPECT_EQ(l.Classes(), (std::vector<std::string>{"easy", "hard"}));
  EXPECT_EQ(Accuracy(l, Join(Cluster(kRed, "easy", 100, 11), Cluster(kBlack, "hard", 100, 12))), 1.0);
  auto p = l.Predict(Obs(kRed));
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(p->label, "easy");
  EXPECT_GT(p->certainty, 0.9);
  EXPECT_EQ(p->certainty, Score(*p, "easy"));
  EXPECT_LT(Score(*p, "hard"), 0.1);
}

TEST(ReplayLearner, PredictRefusesBeforeTrainingAndBadObservations) {
  ReplayLearner l = Make();
  EXPECT_EQ(l.Predict(Obs(kRed)).status().code(), Code::kFailedPrecondition);
  const ReplayLearner& t = RedEasyBlackHard();
  EXPECT_EQ(t.Predict(core::Observation{"", {}, VectorXd::Zero(2)}).status().code(), Code::kInvalidArgument);
  EXPECT_EQ(t.Predict(core::Observation{"", {"h", "s", "v"}, kRed}).status().code(), Code::kInvalidArgument);
  EXPECT_EQ(t.Predict(Obs(Vector3d(NAN, 0, 0))).status().code(), Code::kInvalidArgument);
}

TEST(ReplayLearner, TrainRefusesWrongFeaturesUnusableRowsAndUndeclaredLabels) {
  ReplayLearner l = Make();
  core::Dataset hsv = Cluster(kRed, "easy", 5, 1);
  hsv.features = {"h", "s", "v"};
  EXPECT_EQ(l.Train(hsv).code(), Code::kInvalidArgument);
  core::Dataset unlabelled = Cluster(kRed, "", 5, 1);
  EXPECT_EQ(l.Train(unlabelled).code(), Code::kInvalidArgument);
  EXPECT_FALSE(l.Trained());
  ReplayLearnerOptions o = Paper();
  o.labels = {"hard", "easy"};
  ReplayLearner declared = Make({"r", "g", "b"}, o);
  EXPECT_EQ(declared.Train(Cluster(kRed, "muddy", 5, 1)).code(), Code::kInvalidArgument);
  EXPECT_FALSE(declared.Trained());
}

TEST(ReplayLearner, ExtractedSamplesAreAcceptedByTheirDiscriminator) {
  const ReplayLearner& l = RedEasyBlackHard();
  const core::Dataset d = l.Extract(42);
  EXPECT_EQ(d.features, (std::vector<std::string>{"r", "g", "b"}));
  ASSERT_GT(d.size(), 0);
  EXPECT_LE(d.size(), 2 * l.options().samples);  // at most N per class (Alg. 2)
  long easy = 0;
  for (long i = 0; i < d.size(); i++) {
    auto p = l.Predict(core::Observation{"", d.features, d.x.row(i).transpose()});
    ASSERT_TRUE(p.ok());
    EXPECT_GT(Score(*p, d.labels[size_t(i)]), l.options().acceptance) << "row " << i;
    easy += d.labels[size_t(i)] == "easy";
  }
  EXPECT_GT(easy, 0);
  EXPECT_LT(easy, d.size());
  // The samples resemble the class they replay: on average near its fabric.
  Vector3d mean_easy = Vector3d::Zero();
  for (long i = 0; i < d.size(); i++)
    if (d.labels[size_t(i)] == "easy") mean_easy += d.x.row(i).transpose() / double(easy);
  EXPECT_LT((mean_easy - kRed).norm(), 0.1);
}

TEST(ReplayLearner, ExtractIsDeterministicForASeedAndLeavesTheLearnerAlone) {
  const ReplayLearner& l = RedEasyBlackHard();
  const core::Bytes before = l.Snapshot()->payload;
  const core::Dataset a = l.Extract(7), b = l.Extract(7), c = l.Extract(8);
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.labels, b.labels);
  EXPECT_FALSE(a.x.rows() == c.x.rows() && a.x == c.x);
  EXPECT_EQ(l.Snapshot()->payload, before);
  EXPECT_EQ(Make().Extract(1).size(), 0);
}

TEST(KeepOutside, DeletesReplayedSamplesWithinEpsilonOfConflictingData) {
  MatrixXd b(4, 2), a(2, 2);
  b << 0.0999, 0,  // 0.0999 from a's first row: deleted
      0.1001, 0,   // 0.1001 from it, and 0.8999 from the second: kept
      1, 0.05,     // 0.05 from the second row: deleted
      0.5, 0.5;    // far from both: kept
  a << 0, 0, 1, 0;
  const MatrixXd kept = ReplayLearner::KeepOutside(b, a, 0.1);
  ASSERT_EQ(kept.rows(), 2);
  EXPECT_EQ(kept(0, 0), 0.1001);
  EXPECT_EQ(kept(1, 0), 0.5);
  EXPECT_EQ(ReplayLearner::KeepOutside(b, MatrixXd(0, 2), 0.1).rows(), 4);
}

TEST(ReplayLearner, UpdateDeletesReplayedSamplesNearConflictingNewDataAndFollowsTheNewLabel) {
  // Concept drift: red was easy; new data say red is hard.
  ReplayLearner l = Make();
  ASSERT_TRUE(l.Train(Join(Cluster(kRed, "easy", 150, 1), Cluster(kWhite, "easy", 150, 3))).ok());
  const core::Dataset red_hard = Cluster(kRed, "hard", 150, 4);
  ASSERT_TRUE(l.Train(red_hard).ok());
  const ReplayUpdateTrace& t = l.LastUpdate();
  ASSERT_EQ(t.classes.size(), 2u);
  const auto& easy = t.classes[0];
  EXPECT_EQ(easy.label, "easy");
  EXPECT_EQ(easy.new_samples, 0);
  EXPECT_GT(easy.generated, 0);
  EXPECT_GT(easy.deleted, 0);
  EXPECT_EQ(easy.kept.rows(), easy.generated - easy.deleted);
  for (long i = 0; i < easy.kept.rows(); i++)
    for (long k = 0; k < red_hard.size(); k++)
      ASSERT_GT((easy.kept.row(i) - red_hard.x.row(k)).norm(), l.options().epsilon);
  EXPECT_EQ(t.classes[1].label, "hard");
  EXPECT_EQ(t.classes[1].new_samples, 150);
  // The newer label wins on red; white, which nothing contradicted, stays easy.
  EXPECT_EQ(Accuracy(l, Cluster(kRed, "hard", 100, 5)), 1.0);
  EXPECT_EQ(Accuracy(l, Cluster(kWhite, "easy", 100, 6)), 1.0);
}

TEST(ReplayLearner, UpdateDropsAClassWhoseEverySampleWasOverwritten) {
  ReplayLearner l = Make();
  ASSERT_TRUE(l.Train(Cluster(kRed, "easy", 150, 1)).ok());
  ASSERT_TRUE(l.Train(Cluster(kRed, "hard", 300, 2)).ok());
  const ReplayUpdateTrace& t = l.LastUpdate();
  // Every replayed "easy" sample lies within ε of the new red "hard" data, unless the decoder
  // strayed; either way red is hard now.
  if (t.dropped.empty()) {
    EXPECT_LT(t.classes[0].kept.rows(), t.classes[0].generated / 4);
  } else {
    EXPECT_EQ(t.dropped, std::vector<std::string>{"easy"});
    EXPECT_EQ(l.Classes(), std::vector<std::string>{"hard"});
  }
  EXPECT_EQ(Accuracy(l, Cluster(kRed, "hard", 100, 3)), 1.0);
}

TEST(ReplayLearner, AClassWithoutSpreadReplaysItsOneValue) {
  // 150 copies of one frame: the codes have no variance, the whitening falls back to its floor.
  ReplayLearner l = Make();
  core::Dataset one = Cluster(kWhite, "easy", 150, 1);
  for (long i = 1; i < one.size(); i++) one.x.row(i) = one.x.row(0);
  ASSERT_TRUE(l.Train(one).ok());
  ASSERT_TRUE(l.Train(Cluster(kBlack, "hard", 100, 2)).ok());
  const auto& easy = l.LastUpdate().classes[0];
  ASSERT_GT(easy.kept.rows(), 0);
  EXPECT_LT((easy.kept.rowwise() - one.x.row(0)).rowwise().norm().maxCoeff(), 0.05);
  EXPECT_EQ(Label(l, kWhite), "easy");
  EXPECT_EQ(Label(l, kBlack), "hard");
}

TEST(ReplayLearner, UpdateRefusesUnlabelledOrNaNRows) {
  ReplayLearner l = Make();
  core::Dataset d = Cluster(kRed, "easy", 3, 1);
  d.labels[1] = "";
  EXPECT_EQ(l.Update(d).code(), Code::kInvalidArgument);
  d = Cluster(kRed, "easy", 3, 1);
  d.x(2, 0) = NAN;
  EXPECT_EQ(l.Update(d).code(), Code::kInvalidArgument);
  EXPECT_FALSE(l.Trained());
  EXPECT_TRUE(l.Train(d).ok());  // Train skips such rows
  EXPECT_EQ(l.Stats().figures[5], (std::pair<std::string, double>{"skipped_rows", 1}));
}

TEST(ReplayLearner, UpdateAddsAClassWithoutForgettingTheOthers) {
  ReplayLearner l = Make();
  ASSERT_TRUE(l.Train(Cluster(kRed, "easy", 150, 1)).ok());
  ASSERT_TRUE(l.Train(Cluster(kBlack, "hard", 150, 2)).ok());  // red is only replayed now
  EXPECT_EQ(l.LastUpdate().classes[0].new_samples, 0);
  EXPECT_GT(l.LastUpdate().classes[0].kept.rows(), 0);
  EXPECT_EQ(Accuracy(l, Join(Cluster(kRed, "easy", 100, 3), Cluster(kBlack, "hard", 100, 4))), 1.0);
}

TEST(ReplayLearner, WhiteningTheCodeKeepsTheAutoencodersFunctionAndFillsTheSampledCube) {
  const core::Dataset d = Join(Cluster(kRed, "easy", 200, 1), Cluster(kWhite, "easy", 100, 2));
  ReplayLearnerOptions literal = Paper();
  literal.whiten_code = false;
  ReplayLearner a = Make(), b = Make({"r", "g", "b"}, literal);
  ASSERT_TRUE(a.Train(d).ok());
  ASSERT_TRUE(b.Train(d).ok());
  const core::Json ja = *core::FromCbor(a.Snapshot()->payload), jb = *core::FromCbor(b.Snapshot()->payload);
  // Training is the same until the code is re-parametrised: the discriminators are identical...
  EXPECT_EQ(ja["classes"][0]["discriminator"], jb["classes"][0]["discriminator"]);
  const Mlp ea = *DecodeMlp(ja["classes"][0]["encoder"], "e"), da = *DecodeMlp(ja["classes"][0]["decoder"], "d");
  const Mlp eb = *DecodeMlp(jb["classes"][0]["encoder"], "e"), db = *DecodeMlp(jb["classes"][0]["decoder"], "d");
  // ...and so is d(e(x)), up to rounding in the folded layers.
  EXPECT_LT((da.Forward(ea.Forward(d.x)) - db.Forward(eb.Forward(d.x))).cwiseAbs().maxCoeff(), 1e-9);
  // The whitened codes of the training samples have the moments of U[-1,1]^Z: mean 0, covariance I/3.
  const MatrixXd z = ea.Forward(d.x);
  const Eigen::RowVectorXd mean = z.colwise().mean();
  const MatrixXd cov = (z.rowwise() - mean).transpose() * (z.rowwise() - mean) / double(z.rows());
  EXPECT_LT(mean.cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((cov - MatrixXd::Identity(2, 2) / 3).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(ReplayLearner, SameSeedSameModelOtherSeedOtherModel) {
  const core::Dataset d = Join(Cluster(kRed, "easy", 60, 1), Cluster(kBlack, "hard", 60, 2));
  ReplayLearner a = Make({"r", "g", "b"}, Paper(), 9), b = Make({"r", "g", "b"}, Paper(), 9),
                c = Make({"r", "g", "b"}, Paper(), 10);
  for (ReplayLearner* l : {&a, &b, &c}) {
    ASSERT_TRUE(l->Train(d).ok());
    ASSERT_TRUE(l->Train(Cluster(kWhite, "easy", 60, 3)).ok());
  }
  EXPECT_EQ(a.Snapshot()->payload, b.Snapshot()->payload);
  EXPECT_NE(a.Snapshot()->payload, c.Snapshot()->payload);
  EXPECT_EQ(a.Extract(5).x, b.Extract(5).x);
}

TEST(ReplayLearner, SnapshotRoundTripGivesIdenticalPredictionsOnAScratchLearner) {
  const ReplayLearner& l = RedEasyBlackHard();
  const core::Model m = Snap(l);
  EXPECT_EQ(m.kind, "replay");
  EXPECT_EQ(m.schema, kReplaySchema);
  EXPECT_EQ(m.feature_space, (std::vector<std::string>{"r", "g", "b"}));
  ReplayLearnerOptions other = Paper();  // the restoring learner's options do not matter
  other.latent = 5;
  other.encoder_hidden = {4};
  ReplayLearner scratch = Make({}, other);
  ASSERT_TRUE(scratch.Restore(m).ok());
  EXPECT_EQ(scratch.FeatureSpace(), m.feature_space);
  EXPECT_EQ(scratch.Classes(), l.Classes());
  for (const Vector3d& x : {kRed, kWhite, kBlack, Vector3d(.5, .5, .5)}) {
    const auto p = *l.Predict(Obs(x)), q = *scratch.Predict(Obs(x));
    EXPECT_EQ(p.label, q.label);
    EXPECT_EQ(p.scores, q.scores);  // bit for bit
  }
  EXPECT_EQ(scratch.Snapshot()->payload, m.payload);
  EXPECT_EQ(scratch.Extract(3).x, l.Extract(3).x);
}

TEST(ReplayLearner, RestoreRefusesCorruptNewerOrMismatchedModelsAndStaysUnchanged) {
  const core::Model good = Snap(RedEasyBlackHard());
  ReplayLearner l = Make();
  ASSERT_TRUE(l.Train(Cluster(kWhite, "easy", 50, 1)).ok());
  const core::Bytes before = l.Snapshot()->payload;

  core::Model garbage = good;
  garbage.payload = {0xff, 0x00, 0x12};
  core::Model newer = good;
  newer.schema = kReplaySchema + 1;
  core::Model other_kind = good;
  other_kind.kind = "property";
  const std::vector<std::pair<std::string, core::Model>> corrupt = {
      {"garbage", garbage},
      {"nan weight", Edited(good, [](core::Json& j) {
         MatrixXd w = *core::ReadMatrix(j["classes"][0]["discriminator"]["layers"][1]["w"], "w");
         w(0, 0) = NAN;
         j["classes"][0]["discriminator"]["layers"][1]["w"] = core::BinaryMatrix(w);
       })},
      {"short bias", Edited(good, [](core::Json& j) {
         j["classes"][1]["encoder"]["layers"][0]["b"] = core::BinaryVector(VectorXd::Zero(3));
       })},
      {"code does not fit", Edited(good, [](core::Json& j) {
         j["classes"][0]["decoder"] = j["classes"][0]["discriminator"];
       })},
      {"three-way discriminator", Edited(good, [](core::Json& j) {
         auto& last = j["classes"][0]["discriminator"]["layers"][3];
         last["w"] = core::BinaryMatrix(MatrixXd::Zero(15, 3));
         last["b"] = core::BinaryVector(VectorXd::Zero(3));
       })},
      {"unknown activation", Edited(good, [](core::Json& j) { j["classes"][0]["encoder"]["layers"][0]["activation"] = "gelu"; })},
      {"duplicate class", Edited(good, [](core::Json& j) { j["classes"][1]["name"] = "easy"; })},
      {"empty class name", Edited(good, [](core::Json& j) { j["classes"][1]["name"] = ""; })},
      {"no inputs", Edited(good, [](core::Json& j) { j["inputs"] = core::Json::array(); })},
      {"undeclared class", Edited(good, [](core::Json& j) { j["labels"] = {"muddy"}; })},
      {"missing updates", Edited(good, [](core::Json& j) { j.erase("updates"); })},
  };
  for (const auto& [what, m] : corrupt) {
    Status s = l.Restore(m);
    EXPECT_EQ(s.code(), Code::kCorrupt) << what << ": " << s.ToString();
  }
  EXPECT_EQ(l.Restore(newer).code(), Code::kUnsupported);
  EXPECT_EQ(l.Restore(other_kind).code(), Code::kUnsupported);
  ReplayLearner hsv = Make({"h", "s", "v"});
  EXPECT_EQ(hsv.Restore(good).code(), Code::kInvalidArgument);
  EXPECT_EQ(l.Snapshot()->payload, before);
  EXPECT_EQ(Label(l, kWhite), "easy");
}

TEST(ReplayLearner, MergeAddsThePeersClassAndRecordsProvenance) {
  // ADD: the target knows red is easy, the source that black is hard.
  ReplayLearner target = Make();
  ASSERT_TRUE(target.Train(Cluster(kRed, "easy", 150, 1)).ok());
  ReplayLearner source = Make({"r", "g", "b"}, Paper(), 2);
  ASSERT_TRUE(source.Train(Cluster(kBlack, "hard", 150, 2)).ok());
  core::Model peer = Snap(source, "robot-b", 3);
  peer.provenance.chain_depth = 2;
  auto r = target.Merge(peer, core::Mapping::Identity());
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_TRUE(r->changed);
  ASSERT_EQ(r->provenance.sources.size(), 1u);
  EXPECT_EQ(r->provenance.sources[0], (core::ModelSource{"robot-b", "terrain", 3, "identity"}));
  EXPECT_EQ(r->provenance.chain_depth, 3u);
  EXPECT_EQ(target.Snapshot()->provenance, r->provenance);  // carried into later snapshots
  EXPECT_NE(r->summary.find("robot-b/terrain@3"), std::string::npos);
  EXPECT_EQ(target.Classes(), (std::vector<std::string>{"easy", "hard"}));
  EXPECT_EQ(Accuracy(target, Join(Cluster(kRed, "easy", 100, 3), Cluster(kBlack, "hard", 100, 4))), 1.0);

  // A newer version of the same peer replaces its entry; depth never decreases.
  peer.version = 4;
  peer.provenance.chain_depth = 0;
  auto again = target.Merge(peer, core::Mapping::Identity());
  ASSERT_TRUE(again.ok());
  ASSERT_EQ(again->provenance.sources.size(), 1u);
  EXPECT_EQ(again->provenance.sources[0].version, 4u);
  EXPECT_EQ(again->provenance.chain_depth, 3u);
  EXPECT_EQ(target.Stats().figures[2], (std::pair<std::string, double>{"merges", 2}));
}

TEST(ReplayLearner, MergingIntoAnUntrainedLearnerAdoptsTheExtractedSamples) {
  ReplayLearner empty = Make();
  auto r = empty.Merge(Snap(RedEasyBlackHard()), core::Mapping::Identity());
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_TRUE(r->changed);
  EXPECT_TRUE(empty.Trained());
  EXPECT_EQ(empty.Classes(), (std::vector<std::string>{"easy", "hard"}));
  for (const auto& c : empty.LastUpdate().classes) {
    EXPECT_GT(c.new_samples, 0);  // the extracted samples are its new data
    EXPECT_EQ(c.generated, 0);    // it had nothing to replay
  }
  EXPECT_EQ(Accuracy(empty, Join(Cluster(kRed, "easy", 100, 3), Cluster(kBlack, "hard", 100, 4))), 1.0);
}

TEST(ReplayLearner, MergingAnEmptyModelChangesNothing) {
  ReplayLearner target = Make();
  ASSERT_TRUE(target.Train(Cluster(kRed, "easy", 50, 1)).ok());
  const core::Bytes before = target.Snapshot()->payload;
  auto r = target.Merge(Snap(Make()), core::Mapping::Identity());  // a peer that never trained
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_FALSE(r->changed);
  EXPECT_EQ(target.Snapshot()->payload, before);
  EXPECT_TRUE(target.Snapshot()->provenance.sources.empty());
}

TEST(ReplayLearner, MergeRefusesMismatchesWithTheReasonAndStaysUnchanged) {
  ReplayLearner target = Make();
  ASSERT_TRUE(target.Train(Cluster(kRed, "hard", 50, 1)).ok());
  const core::Bytes before = target.Snapshot()->payload;
  auto refused = [&](const core::Model& peer, const core::Mapping& mapping, const std::string& reason) {
    auto r = target.Merge(peer, mapping);
    ASSERT_FALSE(r.ok()) << reason;
    EXPECT_EQ(r.status().code(), Code::kInvalidArgument) << r.status().ToString();
    EXPECT_NE(r.status().message().find(reason), std::string::npos) << r.status().message();
  };
  ReplayLearner hsv = Make({"h", "s", "v"});
  core::Dataset d = Cluster(kBlack, "easy", 50, 2);
  d.features = {"h", "s", "v"};
  ASSERT_TRUE(hsv.Train(d).ok());
  refused(Snap(hsv), core::Mapping::Identity(), "feature space {h,s,v}");

  ReplayLearner shouty = Make();
  ASSERT_TRUE(shouty.Train(Cluster(kBlack, "Hard", 50, 2)).ok());
  refused(Snap(shouty), core::Mapping::Identity(), "label 'Hard' where this learner has 'hard'");

  core::Mapping renaming;
  renaming.peer = "robot-b";
  renaming.kind = "replay";
  renaming.version = 1;
  renaming.pairs = {{"hard", "easy"}};
  refused(Snap(RedEasyBlackHard()), renaming, "identity mapping");

  ReplayLearnerOptions declared = Paper();
  declared.labels = {"hard", "easy"};
  ReplayLearner strict = Make({"r", "g", "b"}, declared);
  ASSERT_TRUE(strict.Train(Cluster(kRed, "hard", 50, 1)).ok());
  ReplayLearner muddy = Make();
  ASSERT_TRUE(muddy.Train(Cluster(kBlack, "muddy", 50, 2)).ok());
  auto r = strict.Merge(Snap(muddy), core::Mapping::Identity());
  EXPECT_EQ(r.status().code(), Code::kInvalidArgument);
  ReplayLearnerOptions swapped = Paper();
  swapped.labels = {"easy", "hard"};  // the same set in another order merges
  ReplayLearner same_set = Make({"r", "g", "b"}, swapped);
  ASSERT_TRUE(same_set.Train(Cluster(kBlack, "easy", 50, 2)).ok());
  EXPECT_TRUE(strict.Merge(Snap(same_set), core::Mapping::Identity()).ok());
  ReplayLearnerOptions three = Paper();
  three.labels = {"hard", "easy", "muddy"};
  ReplayLearner other_set = Make({"r", "g", "b"}, three);
  ASSERT_TRUE(other_set.Train(Cluster(kBlack, "hard", 50, 2)).ok());
  r = strict.Merge(Snap(other_set), core::Mapping::Identity());
  EXPECT_EQ(r.status().code(), Code::kInvalidArgument);
  EXPECT_NE(r.status().message().find("declares labels"), std::string::npos);

  EXPECT_EQ(target.Merge(Edited(Snap(RedEasyBlackHard()), [](core::Json& j) { j["classes"] = 3; }),
                         core::Mapping::Identity())
                .status()
                .code(),
            Code::kCorrupt);
  EXPECT_EQ(target.Snapshot()->payload, before);
  EXPECT_TRUE(target.Snapshot()->provenance.sources.empty());
}

TEST(ReplayLearner, MergeIsDeterministicForTheSeed) {
  auto merged = [](uint64_t seed) {
    ReplayLearner t = Make({"r", "g", "b"}, Paper(), seed);
    EXPECT_TRUE(t.Train(Cluster(kWhite, "easy", 80, 1)).ok());
    EXPECT_TRUE(t.Merge(Snap(RedEasyBlackHard()), core::Mapping::Identity()).ok());
    return t.Snapshot()->payload;
  };
  EXPECT_EQ(merged(4), merged(4));
  EXPECT_NE(merged(4), merged(5));
}

TEST(ReplayLearner, StatsCountClassesUpdatesAndSamples) {
  const LearnerStats s = RedEasyBlackHard().Stats();
  EXPECT_EQ(s.train_calls, 1);
  EXPECT_EQ(s.trained_instances, 300);  // no replay in the first UPDATE: C_l = A_l
  EXPECT_EQ(s.figures[0], (std::pair<std::string, double>{"classes", 2}));
  EXPECT_EQ(s.figures[1], (std::pair<std::string, double>{"updates", 1}));
}

// ---- beyond the paper: many classes and real data ------------------------------------------

// Small and quick versions of the defaults.
ReplayLearnerOptions Quick() {
  ReplayLearnerOptions o;
  o.epochs = 4;
  o.generator_epochs = 8;
  return o;
}

// n rows of `dims` features around `centre` (sd .3 per feature), labelled `label`.
core::Dataset Blob(const VectorXd& centre, const std::string& label, int n, uint64_t seed) {
  Rng rng(seed);
  core::Dataset d;
  for (long j = 0; j < centre.size(); j++) d.features.push_back("f" + std::to_string(j));
  d.x.resize(n, centre.size());
  for (int i = 0; i < n; i++)
    for (long j = 0; j < centre.size(); j++) d.x(i, j) = centre[j] + .3 * (Uniform01(rng) + Uniform01(rng) - 1) * 2.45;
  d.labels.assign(size_t(n), label);
  return d;
}

TEST(ReplayScaler, StandardisesAndUndoesIt) {
  MatrixXd x(4, 2);
  x << 1, 10, 3, 10, 5, 10, 7, 10;  // the second feature has no spread: scale 1
  const ReplayScaler s = ReplayScaler::Fit(x);
  EXPECT_DOUBLE_EQ(s.mean[0], 4);
  EXPECT_DOUBLE_EQ(s.scale[0], std::sqrt(5.0));
  EXPECT_DOUBLE_EQ(s.scale[1], 1);
  EXPECT_LT((s.FromNet(s.ToNet(x)) - x).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR(s.ToNet(x).col(0).mean(), 0, 1e-12);
  EXPECT_EQ(ReplayScaler().ToNet(x), x);  // empty = identity (schema 1)
}

TEST(ReplayClass, RescaleKeepsEveryNetsFunctionOfRawInputs) {
  Rng rng(3);
  ReplayShape shape;
  shape.encoder_hidden = {6};
  shape.discriminator_hidden = {5, 4};
  ReplayClass c = NewReplayClass("a", 3, shape, rng);
  c.residual = Eigen::RowVector3d(.1, .2, .3);
  MatrixXd x(5, 3);
  x << 1, 2, 3, -1, 0, 2, 4, 4, 4, .5, -2, 1, 0, 0, 0;
  ReplayScaler from = ReplayScaler::Fit(x), to;
  to.mean = Eigen::RowVector3d(5, -1, 2);
  to.scale = Eigen::RowVector3d(2, .5, 4);
  const MatrixXd f0 = c.discriminator.Forward(from.ToNet(x));
  const MatrixXd r0 = from.FromNet(c.autoencoder.Forward(from.ToNet(x)));
  const Eigen::RowVectorXd residual_raw = c.residual.array() * from.scale.array();
  c.Rescale(from, to);
  EXPECT_LT((c.discriminator.Forward(to.ToNet(x)) - f0).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((to.FromNet(c.autoencoder.Forward(to.ToNet(x))) - r0).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT(((c.residual.array() * to.scale.array()).matrix() - residual_raw).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(ReplayClass, ReservoirSamplingKeepsAtMostItsCapacityOfOfferedRows) {
  ReplayClass c;
  Rng rng(5);
  MatrixXd x(100, 1);
  for (long i = 0; i < 100; i++) x(i, 0) = double(i);
  c.OfferToReservoir(x.topRows(30), 50, rng);
  EXPECT_EQ(c.reservoir.rows(), 30);  // under capacity: every row, in order
  EXPECT_EQ(c.reservoir(29, 0), 29);
  c.OfferToReservoir(x.bottomRows(70), 50, rng);
  EXPECT_EQ(c.reservoir.rows(), 50);
  EXPECT_EQ(c.reservoir_seen, 100);
  std::vector<double> kept(c.reservoir.data(), c.reservoir.data() + 50);
  std::sort(kept.begin(), kept.end());
  EXPECT_TRUE(std::adjacent_find(kept.begin(), kept.end()) == kept.end());  // distinct rows of x
  EXPECT_GT(std::count_if(kept.begin(), kept.end(), [](double v) { return v >= 50; }), 10);  // later rows get in
  ReplayClass none;
  none.OfferToReservoir(x, 0, rng);
  EXPECT_EQ(none.reservoir.rows(), 0);
}

TEST(ReplayLearner, AutoShapesGrowWithTheInputs) {
  ReplayLearner l = Make({"f0", "f1", "f2", "f3", "f4", "f5", "f6", "f7", "f8", "f9", "f10", "f11", "f12", "f13", "f14", "f15"}, Quick());
  ASSERT_TRUE(l.Train(Join(Blob(VectorXd::Zero(16), "a", 30, 1), Blob(VectorXd::Ones(16), "b", 30, 2))).ok());
  const core::Json j = *core::FromCbor(l.Snapshot()->payload);
  EXPECT_EQ(Sizes(j["classes"][0]["discriminator"]), (std::vector<int>{16, 64, 32, 2}));
  EXPECT_EQ(Sizes(j["classes"][0]["encoder"]), (std::vector<int>{16, 64, 32, 4}));
  ReplayLearner rgb = Make({"r", "g", "b"}, Quick());
  ASSERT_TRUE(rgb.Train(Cluster(kRed, "easy", 30, 1)).ok());
  const core::Json k = *core::FromCbor(rgb.Snapshot()->payload);
  EXPECT_EQ(Sizes(k["classes"][0]["encoder"]), (std::vector<int>{3, 30, 15, 2}));
}

TEST(ReplayLearner, TheReservoirTravelsAndReplaysRealSamples) {
  ReplayLearnerOptions o = Quick();
  o.reservoir = 40;
  o.share_reservoir = true;
  ReplayLearner l = Make({"r", "g", "b"}, o);
  const core::Dataset red = Cluster(kRed, "easy", 100, 1), black = Cluster(kBlack, "hard", 30, 2);
  ASSERT_TRUE(l.Train(Join(red, black)).ok());
  const core::Model m = Snap(l);
  ReplayLearner back = Make({}, Quick());
  ASSERT_TRUE(back.Restore(m).ok());
  EXPECT_EQ(back.Snapshot()->payload, m.payload);  // the reservoir and its count round-trip
  // EXTRACT: per class max(N, support) - reservoir decoded rows, then the reservoir's, tagged.
  const core::Dataset ex = l.Extract(9);
  long tagged_easy = 0, tagged_hard = 0, decoded_easy = 0;
  for (long i = 0; i < ex.size(); i++) {
    const bool tagged = ex.context_ids[size_t(i)] == kReservoirTag;
    if (tagged) {
      (ex.labels[size_t(i)] == "easy" ? tagged_easy : tagged_hard)++;
      bool found = false;  // a real row, as it came
      for (long k = 0; k < red.size() && !found; k++) found = ex.x.row(i) == red.x.row(k);
      for (long k = 0; k < black.size() && !found; k++) found = ex.x.row(i) == black.x.row(k);
      EXPECT_TRUE(found) << "row " << i;
    } else {
      decoded_easy += ex.labels[size_t(i)] == "easy";
    }
  }
  EXPECT_EQ(tagged_easy, 40);
  EXPECT_EQ(tagged_hard, 30);
  EXPECT_LE(decoded_easy, o.samples - 40);
  EXPECT_GT(decoded_easy, 0);
  o.share_reservoir = false;
  ReplayLearner keeps = Make({"r", "g", "b"}, o);
  ASSERT_TRUE(keeps.Train(Join(red, black)).ok());
  const core::Dataset private_ex = keeps.Extract(9);
  for (const auto& id : private_ex.context_ids) EXPECT_NE(id, kReservoirTag);
  // A model carries its owner's choice: a sharing target merges the rows of a sharing peer only.
  auto reservoir_rows = [](const ReplayLearner& t) { return t.Stats().figures[6].second; };
  for (const bool shares : {true, false}) {
    ReplayLearnerOptions t = o;
    t.share_reservoir = true;
    ReplayLearner target = Make({"r", "g", "b"}, t, 7);
    ASSERT_TRUE(target.Train(Cluster(kWhite, "white", 30, 8)).ok());
    ASSERT_TRUE(target.Merge(Snap(shares ? l : keeps), core::Mapping::Identity()).ok());
    EXPECT_EQ(reservoir_rows(target), shares ? 30 + 40 + 30 : 30) << (shares ? "shared" : "kept");
  }
  // Replay in the next UPDATE includes the reservoir.
  ASSERT_TRUE(l.Train(Cluster(kWhite, "hard", 30, 3)).ok());
  EXPECT_EQ(l.LastUpdate().classes[0].reservoir, 40);
}

TEST(ReplayLearner, ScaleSamplesReplaysAsManyAsTheClassHasRealSamples) {
  ReplayLearnerOptions o = Quick();
  o.reservoir = 0;
  o.samples = 50;
  o.acceptance = 0;
  ReplayLearner l = Make({"r", "g", "b"}, o);
  ASSERT_TRUE(l.Train(Join(Cluster(kRed, "easy", 120, 1), Cluster(kBlack, "hard", 20, 2))).ok());
  const core::Dataset ex = l.Extract(4);
  const long easy = std::count(ex.labels.begin(), ex.labels.end(), "easy");
  EXPECT_EQ(easy, 120);                   // its support
  EXPECT_EQ(long(ex.labels.size()) - easy, 50);  // at least N
  o.scale_samples = false;
  ReplayLearner fixed = Make({"r", "g", "b"}, o);
  ASSERT_TRUE(fixed.Train(Join(Cluster(kRed, "easy", 120, 1), Cluster(kBlack, "hard", 20, 2))).ok());
  EXPECT_EQ(fixed.Extract(4).size(), 100);
}

TEST(ReplayLearner, NormalisationRefitsTheScalerAndKeepsWhatTheModelKnew) {
  // Features on very different scales; the second UPDATE's data move the mean.
  ReplayLearnerOptions o = Quick();
  o.reservoir = 0;
  ReplayLearner l = Make({"a", "b"}, o);
  core::Dataset d;
  d.features = {"a", "b"};
  d.x.resize(80, 2);
  for (long i = 0; i < 80; i++) d.x.row(i) << (i < 40 ? 1000.0 : 1200.0) + double(i % 7), 0.01 * double(i % 5);
  for (long i = 0; i < 80; i++) d.labels.push_back(i < 40 ? "low" : "high");
  ASSERT_TRUE(l.Train(d).ok());
  const core::Json j = *core::FromCbor(l.Snapshot()->payload);
  const VectorXd mean = *core::ReadVector(j["scaler"]["mean"], "mean");
  EXPECT_NEAR(mean[0], 1103, 1.0);
  EXPECT_EQ(Accuracy(l, d), 1.0);
  core::Dataset more = d;
  more.x.col(0).array() += 5000;
  for (auto& label : more.labels) label = "far";
  ASSERT_TRUE(l.Train(more).ok());
  const VectorXd refit = *core::ReadVector((*core::FromCbor(l.Snapshot()->payload))["scaler"]["mean"], "mean");
  EXPECT_GT(refit[0], 1500);  // the far rows and the replayed ones
  EXPECT_EQ(Accuracy(l, d), 1.0);  // "low" and "high" replayed through the new scaler
}

TEST(ReplayLearner, DistillationTrainsDecodedSamplesOnTheirModelsBelief) {
  ReplayLearnerOptions o = Quick();
  o.reservoir = 0;
  ReplayLearner soft = Make({"r", "g", "b"}, o);
  o.distill = false;
  ReplayLearner hard = Make({"r", "g", "b"}, o);
  for (ReplayLearner* l : {&soft, &hard}) {
    ASSERT_TRUE(l->Train(Join(Cluster(kRed, "easy", 80, 1), Cluster(kWhite, "hard", 80, 2))).ok());
    ASSERT_TRUE(l->Train(Cluster(kBlack, "hard", 80, 3)).ok());
  }
  // A replayed "easy" row trains f_easy towards what the model said of it, below 1 but above the
  // acceptance; without distillation towards 1.
  const double target_soft = soft.LastUpdate().classes[0].mean_target, target_hard = hard.LastUpdate().classes[0].mean_target;
  EXPECT_LT(target_soft, 1.0);
  EXPECT_GT(target_soft, soft.options().acceptance);
  EXPECT_EQ(target_hard, 1.0);
  EXPECT_EQ(Label(soft, kRed), "easy");
  EXPECT_EQ(Label(soft, kBlack), "hard");
}

TEST(ReplayLearner, AdoptedClassesStartFromThePeersNetworks) {
  ReplayLearnerOptions o = Quick();
  o.adopt_classes = true;
  o.epochs = 0;  // no training in the merge: the adopted nets are what the target keeps
  o.generator_epochs = 0;
  ReplayLearner target = Make({"r", "g", "b"}, o, 1), source = Make({"r", "g", "b"}, Quick(), 2);
  ASSERT_TRUE(target.Train(Cluster(kRed, "easy", 60, 1)).ok());
  ASSERT_TRUE(source.Train(Join(Cluster(kBlack, "hard", 60, 2), Cluster(kWhite, "white", 60, 3))).ok());
  ASSERT_TRUE(target.Merge(Snap(source), core::Mapping::Identity()).ok());
  for (const Vector3d& x : {kBlack, kWhite, Vector3d(.4, .5, .6)}) {
    const auto p = *source.Predict(Obs(x)), q = *target.Predict(Obs(x));
    EXPECT_NEAR(Score(p, "hard"), Score(q, "hard"), 1e-9);  // the same function of raw inputs
    EXPECT_NEAR(Score(p, "white"), Score(q, "white"), 1e-9);
  }
}

TEST(ReplayLearner, CodeMixtureFitsTheClassesCodesAndDrawsFromThem) {
  ReplayLearnerOptions o = Quick();
  o.code_mixture = 3;
  o.reservoir = 0;
  ReplayLearner l = Make({"r", "g", "b"}, o);
  // One class made of two fabrics: two clumps of codes.
  ASSERT_TRUE(l.Train(Join(Cluster(kRed, "x", 100, 1), Cluster(kWhite, "x", 100, 2))).ok());
  const core::Json j = *core::FromCbor(l.Snapshot()->payload);
  const VectorXd w = *core::ReadVector(j["classes"][0]["mixture"]["weight"], "w");
  EXPECT_EQ(w.size(), 3);
  EXPECT_NEAR(w.sum(), 1, 1e-9);
  const core::Dataset ex = l.Extract(2);
  long near_either = 0;
  for (long i = 0; i < ex.size(); i++)
    near_either += std::min((ex.x.row(i).transpose() - kRed).norm(), (ex.x.row(i).transpose() - kWhite).norm()) < .25;
  EXPECT_GT(double(near_either), 0.8 * double(ex.size()));
}

TEST(ReplayLearner, RestoresSchemaOneModelsAndRefusesBadNewFields) {
  const core::Model good = Snap(RedEasyBlackHard());  // the paper's options: no reservoir, a scaler of none
  core::Model v1 = Edited(good, [](core::Json& j) {
    j.erase("scaler");
    for (auto& c : j["classes"]) {
      for (const char* k : {"support", "residual", "mixture", "reservoir", "reservoir_seen"}) c.erase(k);
    }
  });
  v1.schema = 1;
  ReplayLearner l = Make({}, Quick());
  ASSERT_TRUE(l.Restore(v1).ok());
  EXPECT_EQ(Label(l, kRed), "easy");
  EXPECT_EQ(Label(l, kBlack), "hard");

  ReplayLearnerOptions o = Quick();
  o.reservoir = 5;
  ReplayLearner with = Make({"r", "g", "b"}, o);
  ASSERT_TRUE(with.Train(Join(Cluster(kRed, "easy", 20, 1), Cluster(kBlack, "hard", 20, 2))).ok());
  const core::Model m = Snap(with);
  const std::vector<std::pair<std::string, core::Model>> corrupt = {
      {"negative support", Edited(m, [](core::Json& j) { j["classes"][0]["support"] = -1; })},
      {"short residual", Edited(m, [](core::Json& j) { j["classes"][0]["residual"] = core::BinaryVector(VectorXd::Ones(2)); })},
      {"reservoir of two columns", Edited(m, [](core::Json& j) { j["classes"][0]["reservoir"] = core::BinaryMatrix(MatrixXd::Ones(2, 2)); })},
      {"reservoir above its count", Edited(m, [](core::Json& j) { j["classes"][0]["reservoir_seen"] = 1; })},
      {"zero scale", Edited(m, [](core::Json& j) { j["scaler"]["scale"] = core::BinaryVector(VectorXd::Zero(3)); })},
  };
  for (const auto& [what, bad] : corrupt) EXPECT_EQ(l.Restore(bad).code(), Code::kCorrupt) << what;
  EXPECT_EQ(Label(l, kRed), "easy");  // unchanged by the refusals
}

TEST(ReplayLearner, DefaultsMergeManyClassesAndKeepTheTargetsOwn) {
  // Six 8-D classes, three per robot: the merged model knows all six, and the target's own stay known.
  ReplayLearnerOptions o = Quick();
  std::vector<std::string> names;
  for (int j = 0; j < 8; j++) names.push_back("f" + std::to_string(j));
  ReplayLearner target = Make(names, o, 1), source = Make(names, o, 2);
  core::Dataset mine, theirs, test;
  for (int c = 0; c < 6; c++) {
    VectorXd centre = VectorXd::Zero(8);
    centre[c] = 2.0;
    const std::string label = "c" + std::to_string(c);
    EXPECT_TRUE((c < 3 ? mine : theirs).Append(Blob(centre, label, 60, uint64_t(c + 1))).ok());
    EXPECT_TRUE(test.Append(Blob(centre, label, 30, uint64_t(c + 11))).ok());
  }
  ASSERT_TRUE(target.Train(mine).ok());
  ASSERT_TRUE(source.Train(theirs).ok());
  ASSERT_TRUE(target.Merge(Snap(source), core::Mapping::Identity()).ok());
  EXPECT_EQ(target.Classes().size(), 6u);
  EXPECT_GE(Accuracy(target, test), 0.97);
}

}  // namespace
}  // namespace rmx::learn
