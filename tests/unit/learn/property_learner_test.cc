#include "learn/property_learner.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

#include "core/cbor.h"
#include "learn/registry.h"

namespace rmx::learn {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// Every hand-computed value below ignores the variance floor (1e-6 added to each variance). It
// shifts exp(-½ d²) by a relative d²/2·1e-6 at most, so 1e-6 is a safe tolerance for d² <= 2.
constexpr double kTol = 1e-6;

core::Dataset Labelled(std::vector<std::string> features,
                       const std::vector<std::pair<std::string, std::vector<double>>>& rows) {
  core::Dataset d;
  d.features = std::move(features);
  d.x.resize(long(rows.size()), long(d.features.size()));
  for (size_t i = 0; i < rows.size(); i++) {
    d.labels.push_back(rows[i].first);
    for (size_t j = 0; j < rows[i].second.size(); j++) d.x(long(i), long(j)) = rows[i].second[j];
  }
  return d;
}

PropertyLearner Make(std::vector<std::string> inputs, PropertyLearnerOptions options = {}) {
  LearnerContext ctx;
  ctx.name = "colour";
  ctx.inputs = std::move(inputs);
  return PropertyLearner(ctx, options);
}

PropertyLearnerOptions NoRidge() { return {1, 0.0, {}}; }

double S(const PropertyLearner& l, std::vector<double> x, size_t property = 0) {
  auto s = l.Memberships(Eigen::Map<VectorXd>(x.data(), long(x.size())));
  EXPECT_TRUE(s.ok()) << s.status().ToString();
  return s.ok() ? (*s)[property] : NAN;
}

core::Observation Obs(std::vector<double> x) {
  core::Observation o;
  o.x = Eigen::Map<VectorXd>(x.data(), long(x.size()));
  return o;
}

// red around (.8,.1,.1), blue around (.1,.1,.8): the eight corners of a small cube around each.
core::Dataset RedAndBlue() {
  std::vector<std::pair<std::string, std::vector<double>>> rows;
  for (int i = 0; i < 8; i++) {
    const double dr = (i & 1 ? .05 : -.05), dg = (i & 2 ? .05 : -.05), db = (i & 4 ? .05 : -.05);
    rows.push_back({"red", {.8 + dr, .1 + dg, .1 + db}});
    rows.push_back({"blue", {.1 + dr, .1 + dg, .8 + db}});
  }
  return Labelled({"r", "g", "b"}, rows);
}

// Decodes a snapshot's payload, applies `edit`, re-encodes.
core::Model Edited(core::Model m, const std::function<void(core::Json&)>& edit) {
  core::Json j = *core::FromCbor(m.payload);
  edit(j);
  m.payload = core::ToCbor(j);
  return m;
}

TEST(PropertyLearner, OneDimensionalMembershipIsOneAtTheMeanAndExpMinusHalfAtOneSigma) {
  PropertyLearner l = Make({"x"}, NoRidge());
  // mean 0, maximum-likelihood variance ((-1)² + 1²)/2 = 1
  ASSERT_TRUE(l.Train(Labelled({"x"}, {{"p", {-1}}, {"p", {1}}})).ok());
  EXPECT_DOUBLE_EQ(S(l, {0}), 1.0);
  EXPECT_NEAR(S(l, {1}), std::exp(-0.5), kTol);
  EXPECT_NEAR(S(l, {-1}), std::exp(-0.5), kTol);
  EXPECT_NEAR(S(l, {2}), std::exp(-2.0), kTol);
}

TEST(PropertyLearner, DiagonalTwoDimensionalMembershipMatchesHandComputation) {
  PropertyLearner l = Make({"a", "b"}, NoRidge());
  // (1±2, 2±1): mean (1,2), Σ = diag(4, 1)
  ASSERT_TRUE(l.Train(Labelled({"a", "b"}, {{"p", {3, 3}}, {"p", {3, 1}}, {"p", {-1, 3}}, {"p", {-1, 1}}})).ok());
  EXPECT_DOUBLE_EQ(S(l, {1, 2}), 1.0);
  EXPECT_NEAR(S(l, {3, 2}), std::exp(-0.5), kTol);    // d² = 2²/4
  EXPECT_NEAR(S(l, {1, 3}), std::exp(-0.5), kTol);    // d² = 1²/1
  EXPECT_NEAR(S(l, {2, 3}), std::exp(-0.625), kTol);  // d² = 1/4 + 1
}

TEST(PropertyLearner, CorrelatedMembershipUsesTheFullCovariance) {
  PropertyLearner l = Make({"a", "b"}, NoRidge());
  // ±(√3,√3) and ±(1,-1): mean 0, Σ = [2 1; 1 2], Σ⁻¹ = [2 -1; -1 2]/3
  const double a = std::sqrt(3.0);
  ASSERT_TRUE(l.Train(Labelled({"a", "b"}, {{"p", {a, a}}, {"p", {-a, -a}}, {"p", {1, -1}}, {"p", {-1, 1}}})).ok());
  EXPECT_NEAR(S(l, {1, 1}), std::exp(-1.0 / 3), kTol);  // d² = (2-1-1+2)/3 = 2/3
  EXPECT_NEAR(S(l, {1, -1}), std::exp(-1.0), kTol);     // d² = (2+1+1+2)/3 = 2
}

TEST(PropertyLearner, SnapshotStoresTheRegularisedCovariance) {
  PropertyLearner l = Make({"a", "b"}, {1, 0.1, {}});
  ASSERT_TRUE(l.Train(Labelled({"a", "b"}, {{"p", {3, 3}}, {"p", {3, 1}}, {"p", {-1, 3}}, {"p", {-1, 1}}})).ok());
  const core::Json j = *core::FromCbor(l.Snapshot()->payload);
  const MatrixXd cov = *core::ReadMatrix(j["properties"][0]["covariances"][0], "cov", 2, 2);
  // Σ = diag(4,1); ridge = λ·tr(Σ)/d + floor = 0.1·2.5 + 1e-6
  const double ridge = 0.25 + PropertyLearner::kVarianceFloor;
  EXPECT_DOUBLE_EQ(cov(0, 0), 4 + ridge);
  EXPECT_DOUBLE_EQ(cov(1, 1), 1 + ridge);
  EXPECT_DOUBLE_EQ(cov(0, 1), 0);
}

TEST(PropertyLearner, DegenerateTrainingSetsStillGiveValidMemberships) {
  const auto repeated = [](int n, const std::function<std::vector<double>(int)>& row) {
    std::vector<std::pair<std::string, std::vector<double>>> rows;
    for (int i = 0; i < n; i++) rows.push_back({"p", row(i)});
    return Labelled({"r", "g", "b"}, rows);
  };
  const std::vector<std::pair<std::string, core::Dataset>> cases = {
      {"single instance", repeated(1, [](int) { return std::vector<double>{.5, .5, .5}; })},
      {"zero variance", repeated(3, [](int) { return std::vector<double>{.2, .3, .4}; })},
      {"collinear", repeated(3, [](int i) { return std::vector<double>{.1 * i, .2 * i, .3 * i}; })},
      // enough rows for EM to run with several components
      {"zero variance, many", repeated(40, [](int) { return std::vector<double>{.2, .3, .4}; })},
      {"collinear, many", repeated(40, [](int i) { return std::vector<double>{.01 * i, .02 * i, .03 * i}; })},
  };
  for (int components : {1, 4}) {
    for (const auto& [what, data] : cases) {
      SCOPED_TRACE(what + ", components " + std::to_string(components));
      PropertyLearner l = Make({"r", "g", "b"}, {components, 1e-3, {}});
      ASSERT_TRUE(l.Train(data).ok());
      for (const std::vector<double>& x : {std::vector<double>{.5, .5, .5}, {.2, .3, .4}, {.1, .2, .3}, {1, 0, 1}}) {
        const double s = S(l, x);
        EXPECT_TRUE(std::isfinite(s));
        EXPECT_GT(s, 0.0);
        EXPECT_LE(s, 1.0);
      }
      if (components == 1) {
        const VectorXd mean = data.x.colwise().mean().transpose();
        EXPECT_DOUBLE_EQ(S(l, {mean[0], mean[1], mean[2]}), 1.0);
      }
      // The snapshot passes Restore's positive-definiteness check.
      PropertyLearner copy = Make({});
      EXPECT_TRUE(copy.Restore(*l.Snapshot()).ok());
    }
  }
}

TEST(PropertyLearner, PredictPicksTheNearestPropertyAndScoresEveryProperty) {
  PropertyLearner l = Make({"r", "g", "b"});
  ASSERT_TRUE(l.Train(RedAndBlue()).ok());
  EXPECT_EQ(l.Properties(), (std::vector<std::string>{"red", "blue"}));
  auto p = l.Predict(Obs({.75, .12, .1}));
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(p->label, "red");
  ASSERT_EQ(p->scores.size(), 2u);
  EXPECT_EQ(p->scores[0].first, "red");
  EXPECT_EQ(p->scores[1].first, "blue");
  EXPECT_EQ(p->value, p->scores[0].second);
  EXPECT_EQ(p->certainty, p->value);
  EXPECT_GT(p->scores[0].second, p->scores[1].second);
  EXPECT_EQ(l.Predict(Obs({.1, .1, .85}))->label, "blue");
  // Far from both, memberships bottom out at kMinMembership, yet the nearer property still wins.
  auto far = l.Predict(Obs({-5, 0, 50}));
  ASSERT_TRUE(far.ok());
  EXPECT_EQ(far->label, "blue");
  EXPECT_EQ(far->certainty, PropertyLearner::kMinMembership);
}

TEST(PropertyLearner, PredictRefusesBadObservations) {
  PropertyLearner l = Make({"r", "g", "b"});
  EXPECT_EQ(l.Predict(Obs({.5, .5, .5})).status().code(), Code::kFailedPrecondition);
  EXPECT_EQ(l.Memberships(VectorXd::Zero(3)).status().code(), Code::kFailedPrecondition);
  ASSERT_TRUE(l.Train(RedAndBlue()).ok());
  EXPECT_EQ(l.Predict(Obs({.5, .5})).status().code(), Code::kInvalidArgument);
  EXPECT_EQ(l.Predict(Obs({.5, NAN, .5})).status().code(), Code::kInvalidArgument);
  core::Observation hsv = Obs({.5, .5, .5});
  hsv.features = {"h", "s", "v"};
  EXPECT_EQ(l.Predict(hsv).status().code(), Code::kInvalidArgument);
  hsv.features = {"r", "g", "b"};
  EXPECT_TRUE(l.Predict(hsv).ok());
}

TEST(PropertyLearner, TrainSkipsNanAndUnlabelledRowsAndCountsThem) {
  PropertyLearner l = Make({"x"});
  ASSERT_TRUE(l.Train(Labelled({"x"}, {{"p", {-1}}, {"p", {NAN}}, {"", {7}}, {"p", {1}}})).ok());
  EXPECT_DOUBLE_EQ(S(l, {0}), 1.0);  // the NaN and the unlabelled 7 did not move the mean
  const LearnerStats st = l.Stats();
  EXPECT_EQ(st.trained_instances, 2);
  EXPECT_EQ(st.train_calls, 1);
  EXPECT_EQ(st.figures, (std::vector<std::pair<std::string, double>>{{"properties", 1}, {"skipped_rows", 2}}));
}

TEST(PropertyLearner, TrainRefusesUnusableBatchesAndStaysUnchanged) {
  PropertyLearner l = Make({"r", "g", "b"});
  EXPECT_EQ(l.Train(Labelled({"r", "g", "b"}, {{"p", {NAN, 0, 0}}, {"", {1, 1, 1}}})).code(), Code::kInvalidArgument);
  EXPECT_EQ(l.Train(Labelled({"h", "s", "v"}, {{"p", {0, 0, 0}}})).code(), Code::kInvalidArgument);
  core::Dataset ragged = RedAndBlue();
  ragged.labels.pop_back();
  EXPECT_EQ(l.Train(ragged).code(), Code::kInvalidArgument);
  EXPECT_FALSE(l.Trained());
  EXPECT_EQ(l.Stats().train_calls, 0);
  EXPECT_EQ(l.Stats().figures[1].second, 0);
}

TEST(PropertyLearner, WithoutConfiguredInputsTheFirstBatchSetsTheFeatureSpace) {
  PropertyLearner l = Make({});
  EXPECT_EQ(l.Snapshot().status().code(), Code::kFailedPrecondition);
  ASSERT_TRUE(l.Train(RedAndBlue()).ok());
  EXPECT_EQ(l.FeatureSpace(), (std::vector<std::string>{"r", "g", "b"}));
  EXPECT_EQ(l.Train(Labelled({"h", "s", "v"}, {{"p", {0, 0, 0}}})).code(), Code::kInvalidArgument);
}

TEST(PropertyLearner, TrainReplacesThePropertiesInTheBatchAndKeepsTheOthers) {
  PropertyLearner l = Make({"r", "g", "b"});
  ASSERT_TRUE(l.Train(RedAndBlue()).ok());
  const double blue_before = S(l, {.1, .1, .8}, 1);
  ASSERT_TRUE(
      l.Train(Labelled({"r", "g", "b"}, {{"red", {.6, .2, .2}}, {"red", {.7, .2, .2}}, {"green", {.1, .8, .1}}})).ok());
  EXPECT_EQ(l.Properties(), (std::vector<std::string>{"red", "blue", "green"}));
  EXPECT_EQ(S(l, {.1, .1, .8}, 1), blue_before);
  EXPECT_DOUBLE_EQ(S(l, {.65, .2, .2}, 0), 1.0);  // red now rests on the new instances only
  EXPECT_EQ(l.Stats().trained_instances, 2 + 8 + 1);
}

TEST(PropertyLearner, SnapshotRestoreRoundTripGivesIdenticalMemberships) {
  for (int components : {1, 2}) {
    SCOPED_TRACE(components);
    PropertyLearner l = Make({"r", "g", "b"}, {components, 1e-3, {}});
    ASSERT_TRUE(l.Train(RedAndBlue()).ok());
    auto snap = l.Snapshot();
    ASSERT_TRUE(snap.ok());
    EXPECT_EQ(snap->kind, "property");
    EXPECT_EQ(snap->schema, kPropertySchema);
    EXPECT_EQ(snap->feature_space, (std::vector<std::string>{"r", "g", "b"}));

    PropertyLearner copy = Make({});  // as the registry's scratch learner: no inputs
    ASSERT_TRUE(copy.Restore(*snap).ok());
    EXPECT_EQ(copy.Properties(), l.Properties());
    EXPECT_EQ(copy.FeatureSpace(), l.FeatureSpace());
    EXPECT_EQ(copy.Stats().trained_instances, 16);
    for (const std::vector<double>& x : {std::vector<double>{.8, .1, .1}, {.3, .3, .3}, {.1, .2, .9}, {1, 1, 1}})
      EXPECT_EQ(*copy.Memberships(Eigen::Map<const VectorXd>(x.data(), 3)),
                *l.Memberships(Eigen::Map<const VectorXd>(x.data(), 3)));
    EXPECT_EQ(copy.Snapshot()->payload, snap->payload);
  }
}

TEST(PropertyLearner, RestoreRefusesBadModelsAndLeavesTheLearnerUnchanged) {
  PropertyLearner source = Make({"r", "g", "b"});
  ASSERT_TRUE(source.Train(RedAndBlue()).ok());
  const core::Model good = *source.Snapshot();

  PropertyLearner l = Make({"r", "g", "b"});
  ASSERT_TRUE(l.Train(Labelled({"r", "g", "b"}, {{"green", {.1, .8, .1}}, {"green", {.2, .7, .1}}})).ok());
  const std::vector<double> before = *l.Memberships(Eigen::Vector3d(.15, .75, .1));

  const auto cov = [](const MatrixXd& m) { return core::BinaryMatrix(m); };
  const std::vector<std::tuple<std::string, core::Model, Code>> cases = {
      {"truncated CBOR",
       [&] {
         core::Model m = good;
         m.payload.resize(m.payload.size() / 2);
         return m;
       }(),
       Code::kCorrupt},
      {"empty payload",
       [&] {
         core::Model m = good;
         m.payload.clear();
         return m;
       }(),
       Code::kCorrupt},
      {"newer schema",
       [&] {
         core::Model m = good;
         m.schema = kPropertySchema + 1;
         return m;
       }(),
       Code::kUnsupported},
      {"other kind",
       [&] {
         core::Model m = good;
         m.kind = "object-svm";
         return m;
       }(),
       Code::kUnsupported},
      {"feature space differs from payload",
       [&] {
         core::Model m = good;
         m.feature_space = {"h", "s", "v"};
         return m;
       }(),
       Code::kCorrupt},
      {"means of the wrong size",
       Edited(good, [](core::Json& j) { j["properties"][0]["means"] = core::BinaryMatrix(MatrixXd::Zero(2, 1)); }),
       Code::kCorrupt},
      {"covariance of the wrong size",
       Edited(good, [&](core::Json& j) { j["properties"][0]["covariances"][0] = cov(MatrixXd::Identity(2, 2)); }),
       Code::kCorrupt},
      {"two weights for one component",
       Edited(good, [](core::Json& j) { j["properties"][0]["weights"] = core::BinaryVector(Eigen::Vector2d(.5, .5)); }),
       Code::kCorrupt},
      {"non-positive-definite covariance",
       Edited(good,
              [&](core::Json& j) {
                MatrixXd m(3, 3);
                m << 1, 2, 0, 2, 1, 0, 0, 0, 1;  // eigenvalues 3, 1, -1
                j["properties"][1]["covariances"][0] = cov(m);
              }),
       Code::kCorrupt},
      {"asymmetric covariance",
       Edited(good,
              [&](core::Json& j) {
                MatrixXd m = MatrixXd::Identity(3, 3);
                m(0, 1) = 0.5;
                j["properties"][0]["covariances"][0] = cov(m);
              }),
       Code::kCorrupt},
      {"NaN mean",
       Edited(good,
              [](core::Json& j) { j["properties"][0]["means"] = core::BinaryMatrix(Eigen::Vector3d(NAN, 0, 0)); }),
       Code::kCorrupt},
      {"weights not summing to 1",
       Edited(
           good,
           [](core::Json& j) { j["properties"][0]["weights"] = core::BinaryVector(Eigen::VectorXd::Constant(1, .5)); }),
       Code::kCorrupt},
      {"duplicate property", Edited(good, [](core::Json& j) { j["properties"][1]["name"] = "red"; }), Code::kCorrupt},
      {"zero count", Edited(good, [](core::Json& j) { j["properties"][0]["count"] = 0; }), Code::kCorrupt},
      {"missing field", Edited(good, [](core::Json& j) { j.erase("components"); }), Code::kCorrupt},
      {"means as text", Edited(good, [](core::Json& j) { j["properties"][0]["means"] = "0.8,0.1,0.1"; }),
       Code::kCorrupt},
      {"other inputs than configured",
       [&] {
         PropertyLearner hsv = Make({"h", "s", "v"});
         EXPECT_TRUE(hsv.Train(Labelled({"h", "s", "v"}, {{"red", {0, 1, 1}}})).ok());
         return *hsv.Snapshot();
       }(),
       Code::kInvalidArgument},
  };
  Registry registry;
  RegisterBuiltinKinds(registry);
  for (const auto& [what, model, code] : cases) {
    SCOPED_TRACE(what);
    const Status s = l.Restore(model);
    EXPECT_EQ(s.code(), code) << s.ToString();
    EXPECT_FALSE(s.message().empty());
    EXPECT_EQ(l.Properties(), (std::vector<std::string>{"green"}));
    EXPECT_EQ(*l.Memberships(Eigen::Vector3d(.15, .75, .1)), before);
    // A peer's property model is validated without building a learner: the same verdict, word for
    // word, as a scratch learner's Restore (which has no configured inputs to compare with). The
    // registry itself answers for another kind or a newer schema.
    if (model.kind != "property" || model.schema > kPropertySchema) continue;
    PropertyLearner scratch = Make({});
    const Status restored = scratch.Restore(model), validated = registry.Validate(model);
    EXPECT_EQ(validated.code(), restored.code()) << validated.ToString();
    EXPECT_EQ(validated.message(), restored.message());
  }
  EXPECT_TRUE(registry.Validate(good).ok());
  EXPECT_TRUE(l.Restore(good).ok());  // and the untouched model restores fine
  EXPECT_EQ(l.Properties(), (std::vector<std::string>{"red", "blue"}));
}

TEST(PropertyLearner, MergeIsUnsupported) {
  PropertyLearner l = Make({"r", "g", "b"});
  ASSERT_TRUE(l.Train(RedAndBlue()).ok());
  auto r = l.Merge(*l.Snapshot(), core::Mapping::Identity());
  EXPECT_EQ(r.status().code(), Code::kUnsupported);
  EXPECT_NE(r.status().message().find("not merged"), std::string::npos);
}

core::Dataset Bimodal() {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0, 0.5);
  std::vector<std::pair<std::string, std::vector<double>>> rows;
  for (int i = 0; i < 200; i++) rows.push_back({"p", {(i % 2 ? 3.0 : -3.0) + noise(rng)}});
  return Labelled({"x"}, rows);
}

size_t ComponentsOf(const PropertyLearner& l, size_t property) {
  return core::FromCbor(l.Snapshot()->payload)->at("properties")[property]["weights"].get_binary().size() / 8;
}

TEST(PropertyLearner, MixtureFitsBothModesOfABimodalProperty) {
  PropertyLearner single = Make({"x"}, {1, 1e-3, {}});
  PropertyLearner mixture = Make({"x"}, {2, 1e-3, {}});
  ASSERT_TRUE(single.Train(Bimodal()).ok());
  ASSERT_TRUE(mixture.Train(Bimodal()).ok());
  EXPECT_EQ(ComponentsOf(mixture, 0), 2u);
  // One Gaussian spans both modes (σ ≈ 3), so a mode lies about 1σ from its mean: s ≈ exp(-½) ≈ 0.6.
  EXPECT_LT(single.Memberships(VectorXd::Constant(1, 3.0))->at(0), 0.7);
  EXPECT_GT(mixture.Memberships(VectorXd::Constant(1, 3.0))->at(0), 0.9);
  EXPECT_GT(mixture.Memberships(VectorXd::Constant(1, -3.0))->at(0), 0.9);
  // ...and the gap between the modes is no longer part of the property.
  EXPECT_LT(mixture.Memberships(VectorXd::Constant(1, 0.0))->at(0),
            single.Memberships(VectorXd::Constant(1, 0.0))->at(0));

  PropertyLearner again = Make({"x"}, {2, 1e-3, {}});
  ASSERT_TRUE(again.Train(Bimodal()).ok());
  EXPECT_EQ(again.Snapshot()->payload, mixture.Snapshot()->payload);  // EM is deterministic
}

TEST(PropertyLearner, MixtureFallsBackToFewerComponentsForFewInstances) {
  PropertyLearner l = Make({"r", "g", "b"}, {8, 1e-3, {}});
  ASSERT_TRUE(l.Train(RedAndBlue()).ok());  // 8 instances each: enough for one 3-D component only
  EXPECT_EQ(ComponentsOf(l, 0), 1u);
  EXPECT_EQ(l.Predict(Obs({.75, .12, .1}))->label, "red");
}

TEST(PropertyLearnerKind, RegistryCreatesItAndChecksItsOptions) {
  Registry registry;
  RegisterBuiltinKinds(registry);
  const KindInfo* info = registry.Find("property");
  ASSERT_NE(info, nullptr);
  EXPECT_EQ(info->schema, kPropertySchema);
  ASSERT_EQ(info->options.size(), 3u);
  EXPECT_EQ(info->options[0].name, "components");
  EXPECT_EQ(info->options[1].name, "regularization");
  EXPECT_EQ(info->options[2].name, "circular");

  LearnerContext ctx;
  ctx.name = "colour";
  ctx.inputs = {"r", "g", "b"};
  auto made = registry.Create("property", ctx, {{"components", int64_t{2}}, {"regularization", 0.01}});
  ASSERT_TRUE(made.ok()) << made.status().ToString();
  EXPECT_EQ((*made)->Kind(), "property");
  EXPECT_EQ((*made)->FeatureSpace(), ctx.inputs);
  ASSERT_TRUE((*made)->Train(RedAndBlue()).ok());
  EXPECT_TRUE(registry.Validate(*(*made)->Snapshot()).ok());
  core::Model broken = *(*made)->Snapshot();
  broken.payload.pop_back();
  EXPECT_EQ(registry.Validate(broken).code(), Code::kCorrupt);

  const std::vector<std::pair<std::map<std::string, core::OptionValue>, std::string>> bad = {
      {{{"component", int64_t{2}}}, "component"},
      {{{"components", 1.5}}, "components"},
      {{{"components", int64_t{9}}}, "components"},
      {{{"components", int64_t{0}}}, "components"},
      {{{"regularization", std::string("high")}}, "regularization"},
      {{{"regularization", -1.0}}, "regularization"},
  };
  for (const auto& [options, name] : bad) {
    auto r = registry.Create("property", ctx, options);
    ASSERT_FALSE(r.ok()) << name;
    EXPECT_EQ(r.status().code(), Code::kInvalidArgument);
    EXPECT_NE(r.status().message().find("'" + name + "'"), std::string::npos) << r.status().message();
  }
}

// Hue is an angle: a red whose instances sit at both ends of [0, 1) is one Gaussian around 0.
TEST(PropertyLearner, ACircularDimensionIsFittedAndMeasuredTheShortWayRound) {
  core::Dataset d;
  d.features = {"h", "s"};
  std::mt19937_64 rng(4);
  std::normal_distribution<double> n(0, 0.02);
  for (int i = 0; i < 60; i++) {
    double h = n(rng);
    if (h < 0) h += 1;  // 0.98 and 0.02 are both red
    d.x.conservativeResize(d.x.rows() + 1, 2);
    d.x.row(d.x.rows() - 1) << h, 0.8 + n(rng);
    d.labels.push_back("red");
  }
  PropertyLearnerOptions o{1, 1e-3, {"h"}};
  PropertyLearner circular = Make({"h", "s"}, o);
  ASSERT_TRUE(circular.Train(d).ok());
  PropertyLearner flat = Make({"h", "s"}, {1, 1e-3, {}});
  ASSERT_TRUE(flat.Train(d).ok());
  const auto m = [](const PropertyLearner& l, double h) { return (*l.Memberships((Eigen::VectorXd(2) << h, 0.8).finished()))[0]; };
  // Wrapped: near 0 from either side is red; 0.5 (cyan) is not.
  EXPECT_GT(m(circular, 0.99), 0.5);
  EXPECT_GT(m(circular, 0.01), 0.5);
  EXPECT_NEAR(m(circular, 0.99), m(circular, 0.01), 0.2);  // the sample mean is a little off 0
  EXPECT_LT(m(circular, 0.5), 1e-6);
  // Unwrapped, the same data is one wide cloud over the whole circle that calls 0.5 red too.
  EXPECT_GT(m(flat, 0.5), m(circular, 0.5) * 1e6);
  // The snapshot keeps it.
  PropertyLearner copy = Make({});
  ASSERT_TRUE(copy.Restore(*circular.Snapshot()).ok());
  EXPECT_DOUBLE_EQ(m(copy, 0.99), m(circular, 0.99));
  // A circular dimension the inputs lack is refused.
  PropertyLearner bad = Make({"h", "s"}, {1, 1e-3, {"hue"}});
  EXPECT_EQ(bad.Train(d).code(), Code::kInvalidArgument);
}

TEST(PropertyLearner, TheCircularOptionNamesDimensions) {
  Registry registry;
  RegisterBuiltinKinds(registry);
  LearnerContext ctx;
  ctx.inputs = {"h", "s", "v"};
  auto l = registry.Create("property", ctx, {{"circular", std::string(" h ")}});
  ASSERT_TRUE(l.ok()) << l.status().ToString();
  core::Dataset d;
  d.features = {"h", "s", "v"};
  d.x.resize(4, 3);
  d.x << 0.99, .5, .5, 0.01, .5, .5, 0.98, .6, .5, 0.02, .4, .5;
  d.labels = {"red", "red", "red", "red"};
  ASSERT_TRUE((*l)->Train(d).ok());
  auto snap = (*l)->Snapshot();
  ASSERT_TRUE(snap.ok());
  EXPECT_EQ((*core::FromCbor(snap->payload))["circular"], core::Json::array({"h"}));
}

}  // namespace
}  // namespace rmx::learn
