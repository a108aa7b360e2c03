#include "learn/object_svm_learner.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <opencv2/ml.hpp>
#include <random>
#include <regex>

#include "core/cbor.h"
#include "learn/registry.h"
#include "unit/core/test_util.h"

namespace rmx::learn {
namespace {

const char* ModeName(SvmMergeMode m) { return m == SvmMergeMode::kTransfer ? "transfer" : "transfer+learn"; }

using Eigen::MatrixXd;
using Eigen::VectorXd;
using test::IsError;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using Rows = std::vector<std::pair<std::string, std::vector<double>>>;

core::Dataset Labelled(std::vector<std::string> features, const Rows& rows) {
  core::Dataset d;
  d.features = std::move(features);
  d.x.resize(long(rows.size()), long(d.features.size()));
  for (size_t i = 0; i < rows.size(); i++) {
    d.labels.push_back(rows[i].first);
    for (size_t j = 0; j < rows[i].second.size(); j++) d.x(long(i), long(j)) = rows[i].second[j];
  }
  return d;
}

// `per_class` instances around each prototype, Gaussian noise of `sigma`, clipped to [0.01, 1] like
// memberships.
core::Dataset Clusters(std::vector<std::string> features, const Rows& prototypes, int per_class, double sigma,
                       uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0, sigma);
  Rows rows;
  for (int i = 0; i < per_class; i++)
    for (const auto& [label, centre] : prototypes) {
      std::vector<double> x = centre;
      for (double& v : x) v = std::clamp(v + noise(rng), 0.01, 1.0);
      rows.push_back({label, x});
    }
  return Labelled(std::move(features), rows);
}

const std::vector<std::string> kF = {"f0", "f1", "f2", "f3"};
const Rows kAbc = {{"A", {.9, .1, .1, .5}}, {"B", {.1, .9, .1, .5}}, {"C", {.1, .1, .9, .5}}};

ObjectSvmLearner Make(std::vector<std::string> inputs, ObjectSvmOptions o = {}, uint64_t seed = 1) {
  LearnerContext ctx;
  ctx.robot_id = "me";
  ctx.name = "objects";
  ctx.inputs = std::move(inputs);
  ctx.seed = seed;
  return ObjectSvmLearner(ctx, o);
}

ObjectSvmOptions Mode(SvmMergeMode m) {
  ObjectSvmOptions o;
  o.merge_mode = m;
  return o;
}

VectorXd V(std::vector<double> x) { return Eigen::Map<VectorXd>(x.data(), long(x.size())); }

std::vector<double> F(const ObjectSvmLearner& l, std::vector<double> x) {
  auto f = l.DecisionValues(V(std::move(x)));
  EXPECT_TRUE(f.ok()) << f.status().ToString();
  return f.ok() ? *f : std::vector<double>();
}

core::Observation Obs(std::vector<double> x) {
  core::Observation o;
  o.x = V(std::move(x));
  return o;
}

double Figure(const LearnerStats& s, const std::string& name) {
  for (const auto& [n, v] : s.figures)
    if (n == name) return v;
  ADD_FAILURE() << "no figure " << name;
  return NAN;
}

// A peer's snapshot as the daemon hands it to Merge: owner, learner and version set.
core::Model PeerModel(const ObjectSvmLearner& l, uint64_t version = 3, std::string owner = "peer") {
  core::Model m = *l.Snapshot();
  m.owner = std::move(owner);
  m.learner = "objects";
  m.version = version;
  return m;
}

core::Mapping Pairs(std::map<std::string, std::string> pairs, std::string peer = "peer") {
  core::Mapping m;
  m.peer = std::move(peer);
  m.kind = "object-svm";
  m.version = 1;
  m.pairs = std::move(pairs);
  return m;
}

// ---- hand-made models in the documented payload format ----

struct HandSvm {
  std::string kernel;
  double gamma;
  double rho;
  std::vector<int> sv;
  std::vector<double> alpha;
};

core::Model HandModel(std::vector<std::string> inputs, std::vector<std::string> classes, const MatrixXd& sv,
                      std::vector<int> sv_labels, const std::vector<HandSvm>& svms) {
  core::Json classifiers = core::Json::array();
  for (const auto& c : svms)
    classifiers.push_back({{"kernel", c.kernel},
                           {"gamma", c.gamma},
                           {"rho", c.rho},
                           {"sv", c.sv},
                           {"alpha", core::BinaryDoubles(c.alpha.data(), c.alpha.size())}});
  const core::Json payload = {{"inputs", inputs},          {"classes", classes},
                              {"support_vectors", core::BinaryMatrix(sv)}, {"sv_labels", sv_labels},
                              {"classifiers", classifiers}, {"transferred", core::Json::array()},
                              {"trained_instances", 0}};
  core::Model m;
  m.owner = "peer";
  m.learner = "objects";
  m.version = 1;
  m.kind = "object-svm";
  m.feature_space = std::move(inputs);
  m.payload = core::ToCbor(payload);
  return m;
}

// f_A = exp(-½|x-(0,0)|²) - exp(-½|x-(1,1)|²) - 0.1  (rbf, γ = ½; sv 0 is an A, sv 1 a B)
// f_B = 0.5·(x+y) - 0.2                              (linear; sv 1 only)
core::Model TwoClassHandModel() {
  MatrixXd sv(2, 2);
  sv << 0, 1,  //
      0, 1;
  return HandModel({"x", "y"}, {"A", "B"}, sv, {0, 1},
                   {{"rbf", 0.5, 0.1, {0, 1}, {1.0, -1.0}}, {"linear", 0.0, 0.2, {1}, {0.5}}});
}

core::Model Edited(core::Model m, const std::function<void(core::Json&)>& edit) {
  core::Json j = *core::FromCbor(m.payload);
  edit(j);
  m.payload = core::ToCbor(j);
  return m;
}

std::unique_ptr<Learner> Scratch() {
  Registry registry;
  RegisterBuiltinKinds(registry);
  LearnerContext ctx;
  ctx.name = "scratch";
  auto l = registry.Create("object-svm", ctx, {});
  EXPECT_TRUE(l.ok()) << l.status().ToString();
  return std::move(l).value();
}

// ---- decision function ----

TEST(ObjectSvmLearner, DecisionValuesOfAHandMadeModelAreComputedFromItsSupportVectors) {
  ObjectSvmLearner l = Make({});
  ASSERT_TRUE(l.Restore(TwoClassHandModel()).ok());
  ASSERT_EQ(l.Classes(), (std::vector<std::string>{"A", "B"}));
  // At (0,0): f_A = 1 - e^-1 - 0.1, f_B = -0.2. At (1,1): f_A = e^-1 - 1 - 0.1, f_B = 0.8.
  std::vector<double> f = F(l, {0, 0});
  EXPECT_NEAR(f[0], 1 - std::exp(-1.0) - 0.1, 1e-12);
  EXPECT_NEAR(f[1], -0.2, 1e-12);
  f = F(l, {1, 1});
  EXPECT_NEAR(f[0], std::exp(-1.0) - 1 - 0.1, 1e-12);
  EXPECT_NEAR(f[1], 0.8, 1e-12);

  auto p = l.Predict(Obs({0, 0}));
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(p->label, "A");
  EXPECT_NEAR(p->value, 1 - std::exp(-1.0) - 0.1, 1e-12);  // value = the winning f
  // certainty = tanh((f_best - f_second)/2)
  EXPECT_NEAR(p->certainty, std::tanh((1 - std::exp(-1.0) - 0.1 + 0.2) / 2), 1e-12);
  ASSERT_EQ(p->scores.size(), 2u);
  EXPECT_EQ(p->scores[1].first, "B");
  EXPECT_NEAR(p->scores[1].second, -0.2, 1e-12);
  EXPECT_EQ(l.Predict(Obs({1, 1}))->label, "B");
}

TEST(ObjectSvmLearner, AMissingFeatureIsLeftOutOfTheKernel) {
  ObjectSvmLearner l = Make({});
  ASSERT_TRUE(l.Restore(TwoClassHandModel()).ok());
  // x = (0, NaN): f_A = exp(-½·0) - exp(-½·1) - 0.1 over x alone; f_B = 0.5·0 - 0.2.
  std::vector<double> f = F(l, {0, kNaN});
  EXPECT_NEAR(f[0], 1 - std::exp(-0.5) - 0.1, 1e-12);
  EXPECT_NEAR(f[1], -0.2, 1e-12);
  // (NaN, 3): f_A = exp(-4.5) - exp(-2) - 0.1, f_B = 1.5 - 0.2.
  f = F(l, {kNaN, 3});
  EXPECT_NEAR(f[0], std::exp(-4.5) - std::exp(-2.0) - 0.1, 1e-12);
  EXPECT_NEAR(f[1], 1.3, 1e-12);
  // Nothing present, or an infinite value: refused.
  EXPECT_TRUE(IsError(l.Predict(Obs({kNaN, kNaN})), Code::kInvalidArgument, "no present"));
  EXPECT_TRUE(IsError(l.Predict(Obs({INFINITY, 0})), Code::kInvalidArgument, "infinite"));
  EXPECT_TRUE(IsError(l.Predict(Obs({0, 0, 0})), Code::kInvalidArgument, "3 values"));
}

// Two interleaved 2-D classes (not linearly separable by much), +1 = "A" for OpenCV.
core::Dataset TwoMoons() {
  Rows rows;
  for (int i = 0; i < 20; i++) {
    const double t = M_PI * i / 19.0;
    rows.push_back({"A", {std::cos(t) * .5 + .5, std::sin(t) * .5 + .3 + .03 * std::sin(7.0 * i)}});
    rows.push_back({"B", {.75 - std::cos(t) * .5, .55 - std::sin(t) * .5 + .03 * std::cos(5.0 * i)}});
  }
  return Labelled({"x", "y"}, rows);
}

cv::Ptr<cv::ml::SVM> OpenCvSvm(const core::Dataset& d, const std::string& positive, int kernel, double c, double gamma) {
  cv::Mat samples(int(d.size()), int(d.x.cols()), CV_32F), y(int(d.size()), 1, CV_32S);
  for (long i = 0; i < d.size(); i++) {
    for (long j = 0; j < d.x.cols(); j++) samples.at<float>(int(i), int(j)) = float(d.x(i, j));
    y.at<int>(int(i)) = d.labels[size_t(i)] == positive ? 1 : -1;
  }
  cv::Ptr<cv::ml::SVM> svm = cv::ml::SVM::create();
  svm->setType(cv::ml::SVM::C_SVC);
  svm->setKernel(kernel);
  svm->setC(c);
  svm->setGamma(gamma);
  svm->setTermCriteria(cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 1000000, 1e-5));
  EXPECT_TRUE(svm->train(samples, cv::ml::ROW_SAMPLE, y));
  return svm;
}

float RawOutput(const cv::ml::SVM& svm, double x, double y) {
  cv::Mat s = (cv::Mat_<float>(1, 2) << float(x), float(y));
  return svm.predict(s, cv::noArray(), cv::ml::StatModel::RAW_OUTPUT);
}

float Label(const cv::ml::SVM& svm, double x, double y) {
  cv::Mat s = (cv::Mat_<float>(1, 2) << float(x), float(y));
  return svm.predict(s);
}

// OpenCV's own model, rewritten in our payload format with α = −α', ρ = −ρ', must give f = −RAW_OUTPUT,
// and f > 0 exactly where OpenCV predicts the label +1.
void CheckAgainstOpenCvsOwnModel(int kernel) {
  const core::Dataset d = TwoMoons();
  cv::Ptr<cv::ml::SVM> svm = OpenCvSvm(d, "A", kernel, 10, 2);
  const cv::Mat sv = svm->getSupportVectors();
  cv::Mat alpha, index;
  const double rho = svm->getDecisionFunction(0, alpha, index);
  MatrixXd svs(2, sv.rows);
  for (int i = 0; i < sv.rows; i++) svs.col(i) << sv.at<float>(i, 0), sv.at<float>(i, 1);
  HandSvm a{kernel == cv::ml::SVM::RBF ? "rbf" : "linear", 2, -rho, {}, {}};
  for (int i = 0; i < int(index.total()); i++) {
    a.sv.push_back(index.at<int>(i));
    a.alpha.push_back(-alpha.at<double>(i));
  }
  // The class of each support vector: α' > 0 is OpenCV's first (smaller) label, −1 = "B".
  std::vector<int> labels(size_t(sv.rows), 0);
  for (int i = 0; i < int(index.total()); i++) labels[size_t(index.at<int>(i))] = alpha.at<double>(i) > 0 ? 1 : 0;
  // "B" is a constant classifier far below A, so that A's f is read off the scores.
  const core::Model m = HandModel({"x", "y"}, {"A", "B"}, svs, labels, {a, {"rbf", 1, 100, {}, {}}});
  ObjectSvmLearner l = Make({});
  ASSERT_TRUE(l.Restore(m).ok());
  int agree = 0, positives = 0;
  for (double x = -0.25; x <= 1.3; x += 0.1)
    for (double y = -0.3; y <= 1.0; y += 0.1) {
      // OpenCV's formula, from its public accessors: RAW = Σ α'_i K(sv_i, x) − ρ'.
      double raw = -rho;
      for (int i = 0; i < int(index.total()); i++) {
        const int s = index.at<int>(i);
        const double dx = sv.at<float>(s, 0) - float(x), dy = sv.at<float>(s, 1) - float(y);
        const double k = kernel == cv::ml::SVM::RBF ? std::exp(-2 * (dx * dx + dy * dy))
                                                    : sv.at<float>(s, 0) * float(x) + sv.at<float>(s, 1) * float(y);
        raw += alpha.at<double>(i) * k;
      }
      const double opencv = RawOutput(*svm, x, y);
      EXPECT_NEAR(raw, opencv, 1e-4 * std::max(1.0, std::abs(raw)));
      const double f = F(l, {double(float(x)), double(float(y))})[0];
      EXPECT_NEAR(f, -opencv, 1e-4 * std::max(1.0, std::abs(f))) << x << "," << y;
      agree += (f > 0) == (Label(*svm, x, y) == 1);
      positives += f > 0;
    }
  EXPECT_EQ(agree, 16 * 14);
  EXPECT_GT(positives, 20);  // both signs occur
  EXPECT_LT(positives, 16 * 14 - 20);
}

TEST(ObjectSvmLearner, RbfDecisionValueIsMinusOpenCvsRawOutput) { CheckAgainstOpenCvsOwnModel(cv::ml::SVM::RBF); }

TEST(ObjectSvmLearner, LinearDecisionValueIsMinusOpenCvsRawOutput) {
  CheckAgainstOpenCvsOwnModel(cv::ml::SVM::LINEAR);  // OpenCV compresses it to one vector w, α = 1
}

// The learner's own training (OpenCV with our kernel, one-vs-rest) against OpenCV's built-in kernels.
// They are not bit-identical: the built-in kernels compute K in float (and exp in float for rbf)
// while ours computes in double, and SMO stops at a KKT violation of 1e-5, so the two solvers can
// stop at slightly different α. Measured: at most 1.05e-4 over this grid; the tolerance is 5e-4.
constexpr double kTrainingTolerance = 5e-4;

void CheckTrainingAgainstOpenCv(SvmKernel kernel) {
  core::Dataset d = TwoMoons();
  for (long i = 1; i < d.size(); i += 3) d.labels[size_t(i)] = "C";  // a third class, scattered
  ObjectSvmOptions o;
  o.kernel = kernel;
  o.c = 10;
  o.gamma = 2;
  ObjectSvmLearner l = Make({"x", "y"}, o);
  ASSERT_TRUE(l.Train(d).ok());
  ASSERT_EQ(l.Classes(), (std::vector<std::string>{"A", "C", "B"}));  // first-seen order
  const int cv_kernel = kernel == SvmKernel::kRbf ? cv::ml::SVM::RBF : cv::ml::SVM::LINEAR;
  for (size_t c = 0; c < 3; c++) {
    cv::Ptr<cv::ml::SVM> svm = OpenCvSvm(d, l.Classes()[c], cv_kernel, 10, 2);
    for (double x = -0.2; x <= 1.3; x += 0.15)
      for (double y = -0.3; y <= 1.0; y += 0.15) {
        const double f = F(l, {x, y})[c];
        EXPECT_NEAR(f, -RawOutput(*svm, x, y), kTrainingTolerance)
            << "class " << l.Classes()[c] << " at " << x << "," << y;
      }
  }
}

TEST(ObjectSvmLearner, TrainedRbfClassifiersMatchOpenCvsBuiltInKernel) { CheckTrainingAgainstOpenCv(SvmKernel::kRbf); }

TEST(ObjectSvmLearner, TrainedLinearClassifiersMatchOpenCvsBuiltInKernel) {
  CheckTrainingAgainstOpenCv(SvmKernel::kLinear);
}

// ---- training and prediction ----

TEST(ObjectSvmLearner, PredictsTheClassOfTheLargestDecisionValue) {
  ObjectSvmLearner l = Make(kF);
  ASSERT_TRUE(l.Train(Clusters(kF, kAbc, 15, 0.08, 1)).ok());
  for (const auto& [label, centre] : kAbc) {
    auto p = l.Predict(Obs(centre));
    ASSERT_TRUE(p.ok());
    EXPECT_EQ(p->label, label);
    std::vector<double> f;
    for (const auto& s : p->scores) f.push_back(s.second);
    std::sort(f.rbegin(), f.rend());
    EXPECT_DOUBLE_EQ(p->value, f[0]);
    EXPECT_NEAR(p->certainty, std::tanh((f[0] - f[1]) / 2), 1e-12);
    EXPECT_GT(p->certainty, 0.5);
    EXPECT_LT(p->certainty, 1.0);
  }
  // Half-way between A and B: a near tie, so little certainty.
  auto p = l.Predict(Obs({.5, .5, .1, .5}));
  ASSERT_TRUE(p.ok());
  EXPECT_LT(p->certainty, 0.3);
  const LearnerStats s = l.Stats();
  EXPECT_EQ(s.trained_instances, 45);
  EXPECT_EQ(Figure(s, "classes"), 3);
  EXPECT_EQ(Figure(s, "own_instances"), 45);
  EXPECT_GT(Figure(s, "support_vectors"), 0);
  EXPECT_LE(Figure(s, "support_vectors"), 45);
}

TEST(ObjectSvmLearner, OneClassIsAlwaysPredictedWithCertaintyZero) {
  ObjectSvmLearner l = Make({"x", "y"});
  ASSERT_TRUE(l.Train(Labelled({"x", "y"}, {{"mug", {.1, .2}}, {"mug", {.3, .1}}})).ok());
  auto p = l.Predict(Obs({5, 5}));
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(p->label, "mug");
  EXPECT_EQ(p->value, 0);
  EXPECT_EQ(p->certainty, 0);
  EXPECT_EQ(Figure(l.Stats(), "support_vectors"), 0);
}

TEST(ObjectSvmLearner, TrainsOnRowsWithMissingValuesAndSkipsRowsWithNone) {
  // f0 separates the classes; f1 is noise and missing in every other row (a laser reading absent).
  core::Dataset d = Clusters({"f0", "f1"}, {{"A", {.9, .5}}, {"B", {.1, .5}}}, 12, 0.15, 3);
  for (long i = 0; i < d.size(); i += 2) d.x(i, 1) = kNaN;
  core::Dataset junk = Labelled({"f0", "f1"}, {{"A", {kNaN, kNaN}}, {"B", {INFINITY, .5}}, {"", {.5, .5}}});
  ASSERT_TRUE(d.Append(junk).ok());
  ObjectSvmLearner l = Make({"f0", "f1"});
  ASSERT_TRUE(l.Train(d).ok());
  EXPECT_EQ(Figure(l.Stats(), "skipped_rows"), 3);
  EXPECT_EQ(Figure(l.Stats(), "own_instances"), 24);
  EXPECT_EQ(l.Predict(Obs({.85, kNaN}))->label, "A");
  EXPECT_EQ(l.Predict(Obs({.15, kNaN}))->label, "B");
  EXPECT_EQ(l.Predict(Obs({.85, .5}))->label, "A");
  EXPECT_EQ(l.Predict(Obs({.15, .9}))->label, "B");
}

TEST(ObjectSvmLearner, TrainReplacesTheBatchsClassesAndKeepsTheOthers) {
  ObjectSvmLearner l = Make(kF);
  ASSERT_TRUE(l.Train(Clusters(kF, {kAbc[0], kAbc[1]}, 6, 0.05, 1)).ok());
  ASSERT_TRUE(l.Train(Clusters(kF, {kAbc[2]}, 4, 0.05, 2)).ok());
  EXPECT_EQ(l.Classes(), (std::vector<std::string>{"A", "B", "C"}));
  EXPECT_EQ(Figure(l.Stats(), "own_instances"), 16);
  for (const auto& [label, centre] : kAbc) EXPECT_EQ(l.Predict(Obs(centre))->label, label);
  EXPECT_EQ(l.Stats().train_calls, 2);
}

TEST(ObjectSvmLearner, TrainRefusesABadBatchAndStaysAsItWas) {
  ObjectSvmLearner l = Make(kF);
  EXPECT_TRUE(IsError(l.Predict(Obs({.1, .1, .1, .1})), Code::kFailedPrecondition, "not trained"));
  ASSERT_TRUE(l.Train(Clusters(kF, kAbc, 4, 0.05, 1)).ok());
  const core::Bytes before = l.Snapshot()->payload;
  EXPECT_TRUE(IsError(l.Train(Clusters({"f0", "f1", "f2", "x"}, kAbc, 4, 0.05, 1)), Code::kInvalidArgument,
                      "do not match"));
  EXPECT_TRUE(IsError(l.Train(Labelled(kF, {{"", {.1, .1, .1, .1}}, {"A", {kNaN, kNaN, kNaN, kNaN}}})),
                      Code::kInvalidArgument, "no usable training row"));
  EXPECT_EQ(l.Snapshot()->payload, before);
}

// ---- translation ----

// An asymmetric 2-feature problem, so that swapping the features matters.
core::Dataset Asymmetric(const std::vector<std::string>& features) {
  return Clusters(features, {{"A", {.9, .2}}, {"B", {.2, .6}}, {"C", {.5, .95}}}, 10, 0.1, 7);
}

TEST(ObjectSvmLearner, AMappingThatSwapsFeatureNamesGivesIdenticalPredictionsOnSwappedInputs) {
  ObjectSvmLearner peer = Make({"p", "q"});
  ASSERT_TRUE(peer.Train(Asymmetric({"p", "q"})).ok());
  for (SvmMergeMode mode : {SvmMergeMode::kTransfer, SvmMergeMode::kTransferAndLearn}) {
    ObjectSvmLearner me = Make({"x", "y"}, Mode(mode));
    auto r = me.Merge(PeerModel(peer), Pairs({{"p", "y"}, {"q", "x"}}));
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    EXPECT_TRUE(r->changed);
    EXPECT_EQ(me.Classes(), peer.Classes());
    if (mode == SvmMergeMode::kTransfer) {
      // The classifiers are used as they are: the very same decision values.
      for (double a = 0; a <= 1; a += 0.125)
        for (double b = 0; b <= 1; b += 0.125) {
          const std::vector<double> theirs = F(peer, {a, b}), mine = F(me, {b, a});
          for (size_t c = 0; c < 3; c++) EXPECT_NEAR(mine[c], theirs[c], 1e-12);
        }
    } else {
      // Retrained on the translated support vectors (with γ chosen afresh from them): the same
      // predictions at the class centres, and nearly everywhere else (measured: 258 of 289).
      EXPECT_EQ(me.Predict(Obs({.2, .9}))->label, "A");
      EXPECT_EQ(me.Predict(Obs({.6, .2}))->label, "B");
      EXPECT_EQ(me.Predict(Obs({.95, .5}))->label, "C");
      int agree = 0, total = 0;
      for (double a = 0; a <= 1; a += 0.0625)
        for (double b = 0; b <= 1; b += 0.0625, total++)
          agree += me.Predict(Obs({b, a}))->label == peer.Predict(Obs({a, b}))->label;
      EXPECT_GE(agree, 0.85 * total) << agree << " of " << total;
    }
    ASSERT_EQ(r->provenance.sources.size(), 1u);
    EXPECT_EQ(r->provenance.sources[0], (core::ModelSource{"peer", "objects", 3, "peer:object-svm@1"}));
    EXPECT_EQ(r->provenance.chain_depth, 1u);
    EXPECT_EQ(r->provenance.notes.at("mapped_features"), "2/2");
  }
}

TEST(ObjectSvmLearner, AnUnmappedPeerFeatureBehavesAsMissing) {
  ObjectSvmLearner peer = Make({"p", "q"});
  ASSERT_TRUE(peer.Train(Asymmetric({"p", "q"})).ok());
  ObjectSvmLearner me = Make({"x", "y"}, Mode(SvmMergeMode::kTransfer));
  ASSERT_TRUE(me.Merge(PeerModel(peer), Pairs({{"p", "x"}})).ok());  // q has no counterpart; y none either
  for (double a = 0; a <= 1; a += 0.125) {
    const std::vector<double> theirs = F(peer, {a, kNaN});
    for (double b : {0.0, 0.5, 1.0, kNaN}) {
      const std::vector<double> mine = F(me, {a, b});
      for (size_t c = 0; c < 3; c++) EXPECT_NEAR(mine[c], theirs[c], 1e-12) << a << "," << b;
    }
  }
}

TEST(ObjectSvmLearner, AnOwnFeatureThePeerLacksIsMissingInTranslatedSupportVectors) {
  ObjectSvmLearner peer = Make({"p", "q"});
  ASSERT_TRUE(peer.Train(Asymmetric({"p", "q"})).ok());
  ObjectSvmLearner me = Make({"x", "laser", "y"}, Mode(SvmMergeMode::kTransfer));
  ASSERT_TRUE(me.Merge(PeerModel(peer), Pairs({{"p", "x"}, {"q", "y"}})).ok());
  for (double a = 0; a <= 1; a += 0.25)
    for (double b = 0; b <= 1; b += 0.25) {
      const std::vector<double> theirs = F(peer, {a, b});
      for (double laser : {0.0, 0.7, kNaN}) {
        const std::vector<double> mine = F(me, {a, laser, b});
        for (size_t c = 0; c < 3; c++) EXPECT_NEAR(mine[c], theirs[c], 1e-12);
      }
    }
}

TEST(ObjectSvmLearner, TheIdentityMappingPairsEqualNames) {
  ObjectSvmLearner peer = Make({"p", "q"});
  ASSERT_TRUE(peer.Train(Asymmetric({"p", "q"})).ok());
  ObjectSvmLearner me = Make({"q", "p"}, Mode(SvmMergeMode::kTransfer));
  auto r = me.Merge(PeerModel(peer), core::Mapping::Identity());
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->provenance.sources[0].mapping, "identity");
  EXPECT_NEAR(F(me, {.3, .8})[1], F(peer, {.8, .3})[1], 1e-12);
}

TEST(ObjectSvmLearner, MergeRefusesAModelWithNoMappedFeature) {
  ObjectSvmLearner peer = Make({"u", "v"});
  ASSERT_TRUE(peer.Train(Asymmetric({"u", "v"})).ok());
  ObjectSvmLearner me = Make({"x", "y"});
  EXPECT_TRUE(IsError(me.Merge(PeerModel(peer), core::Mapping::Identity()), Code::kInvalidArgument,
                      "no mapped feature"));
  core::Mapping none = Pairs({});  // an agreed mapping that pairs nothing
  EXPECT_TRUE(IsError(me.Merge(PeerModel(peer), none), Code::kInvalidArgument, "no mapped feature"));
  EXPECT_FALSE(me.Trained());
}

TEST(ObjectSvmLearner, MergeRefusesAMappingThatNamesUnknownFeatures) {
  ObjectSvmLearner peer = Make({"p", "q"});
  ASSERT_TRUE(peer.Train(Asymmetric({"p", "q"})).ok());
  ObjectSvmLearner me = Make({"x", "y"});
  auto r = me.Merge(PeerModel(peer), Pairs({{"p", "x"}, {"w", "y"}, {"q", "k"}}));
  EXPECT_TRUE(IsError(r, Code::kInvalidArgument, "neither space"));
  EXPECT_TRUE(IsError(r, Code::kInvalidArgument, "'w'"));
  EXPECT_TRUE(IsError(r, Code::kInvalidArgument, "'k'"));
  EXPECT_TRUE(IsError(me.Merge(PeerModel(peer), Pairs({{"p", "x"}, {"q", "x"}})), Code::kInvalidArgument,
                      "two peer features"));
  EXPECT_TRUE(IsError(me.Merge(PeerModel(peer), Pairs({{"p", "x"}}, "someone-else")), Code::kInvalidArgument,
                      "someone-else"));
  EXPECT_FALSE(me.Trained());
}

TEST(ObjectSvmLearner, MergingAnEmptyOrTheSameModelChangesNothing) {
  ObjectSvmLearner empty_peer = Make(kF);
  ObjectSvmLearner peer = Make(kF);
  ASSERT_TRUE(peer.Train(Clusters(kF, kAbc, 8, 0.05, 1)).ok());
  for (SvmMergeMode mode : {SvmMergeMode::kTransfer, SvmMergeMode::kTransferAndLearn}) {
    ObjectSvmLearner me = Make(kF, Mode(mode));
    ASSERT_TRUE(me.Train(Clusters(kF, kAbc, 8, 0.05, 2)).ok());
    const core::Bytes before = me.Snapshot()->payload;
    auto r = me.Merge(PeerModel(empty_peer), core::Mapping::Identity());
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    EXPECT_FALSE(r->changed);
    EXPECT_EQ(me.Snapshot()->payload, before);
    ASSERT_TRUE(me.Merge(PeerModel(peer), core::Mapping::Identity())->changed);
    const core::Bytes merged = me.Snapshot()->payload;
    r = me.Merge(PeerModel(peer), core::Mapping::Identity());
    ASSERT_TRUE(r.ok());
    EXPECT_FALSE(r->changed);
    EXPECT_TRUE(test::Contains(r->summary, "already merged"));
    EXPECT_EQ(me.Snapshot()->payload, merged);
  }
}

// ---- transfer and transfer+learn ----

TEST(ObjectSvmLearner, TransferUsesThePeersClassifiersAsTheyAreAndKeepsOwnClassesThePeerLacks) {
  ObjectSvmOptions o = Mode(SvmMergeMode::kTransfer);
  o.guard_min_instances = 1000;  // no guard here
  ObjectSvmLearner me = Make(kF, o);
  const core::Dataset own = Clusters(kF, {kAbc[0], kAbc[1]}, 8, 0.05, 1);
  ASSERT_TRUE(me.Train(own).ok());
  ObjectSvmLearner peer = Make(kF);
  ASSERT_TRUE(peer.Train(Clusters(kF, {kAbc[1], kAbc[2]}, 8, 0.05, 2)).ok());
  const std::vector<double> probe = {.4, .5, .3, .5};
  const double own_a = F(me, probe)[0];

  auto r = me.Merge(PeerModel(peer), core::Mapping::Identity());
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(me.Classes(), (std::vector<std::string>{"A", "B", "C"}));
  EXPECT_EQ(r->provenance.notes.at("merge_mode"), "transfer");
  EXPECT_EQ(r->provenance.notes.at("verified"), "false");
  EXPECT_TRUE(test::Contains(r->summary, "unverified"));
  EXPECT_EQ(F(me, probe)[0], own_a);                    // own A kept
  EXPECT_EQ(F(me, probe)[1], F(peer, probe)[0]);        // B replaced by the peer's
  EXPECT_EQ(F(me, probe)[2], F(peer, probe)[1]);        // C added
  EXPECT_EQ(Figure(me.Stats(), "transferred_instances"), 0);

  // Own training does not touch a received classifier.
  ASSERT_TRUE(me.Train(own).ok());
  EXPECT_EQ(F(me, probe)[1], F(peer, probe)[0]);
  EXPECT_EQ(F(me, probe)[2], F(peer, probe)[1]);
  ASSERT_TRUE(me.Snapshot().ok());
  EXPECT_EQ(me.Snapshot()->provenance.sources.size(), 1u);  // still rests on the peer's model
}

TEST(ObjectSvmLearner, TransferAndLearnTrainsOnTheTranslatedSupportVectorsAndKeepsThem) {
  ObjectSvmOptions o;
  o.guard_min_instances = 1000;
  ObjectSvmLearner me = Make(kF, o);
  ObjectSvmLearner peer = Make(kF);
  ASSERT_TRUE(peer.Train(Clusters(kF, kAbc, 10, 0.08, 2)).ok());
  const double peer_svs = Figure(peer.Stats(), "support_vectors");

  auto r = me.Merge(PeerModel(peer), core::Mapping::Identity());
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->provenance.notes.at("merge_mode"), "transfer+learn");
  EXPECT_EQ(r->provenance.notes.at("verified"), "false");
  EXPECT_EQ(Figure(me.Stats(), "transferred_instances"), peer_svs);
  EXPECT_EQ(me.Stats().trained_instances, long(peer_svs));
  for (const auto& [label, centre] : kAbc) EXPECT_EQ(me.Predict(Obs(centre))->label, label);

  // Own instances of A and B only: C is still known, from the transferred instances.
  ASSERT_TRUE(me.Train(Clusters(kF, {kAbc[0], kAbc[1]}, 6, 0.05, 3)).ok());
  EXPECT_EQ(Figure(me.Stats(), "transferred_instances"), peer_svs);
  EXPECT_EQ(me.Stats().trained_instances, long(peer_svs) + 12);
  for (const auto& [label, centre] : kAbc) EXPECT_EQ(me.Predict(Obs(centre))->label, label);
  EXPECT_EQ(me.Snapshot()->provenance.sources.size(), 1u);

  // A newer version of the same peer learner replaces its transferred instances, not adds to them.
  r = me.Merge(PeerModel(peer, 4), core::Mapping::Identity());
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(Figure(me.Stats(), "transferred_instances"), peer_svs);
  ASSERT_EQ(r->provenance.sources.size(), 1u);
  EXPECT_EQ(r->provenance.sources[0].version, 4u);
}

TEST(ObjectSvmLearner, ProvenanceOfAChainedMergeCountsTheHop) {
  ObjectSvmLearner peer = Make(kF);
  ASSERT_TRUE(peer.Train(Clusters(kF, kAbc, 6, 0.05, 2)).ok());
  core::Model m = PeerModel(peer);
  m.provenance.chain_depth = 2;
  ObjectSvmLearner me = Make(kF);
  auto r = me.Merge(m, core::Mapping::Identity());
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->provenance.chain_depth, 3u);
  EXPECT_EQ(me.Snapshot()->provenance, r->provenance);
}

// ---- merge guard ----

core::Dataset Scrambled(core::Dataset d, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::shuffle(d.labels.begin(), d.labels.end(), rng);
  return d;
}

core::Dataset Permuted(core::Dataset d) {  // every instance named after the next class
  for (auto& l : d.labels) l = l == "A" ? "B" : l == "B" ? "C" : "A";
  return d;
}

const std::regex kRefusal(R"(refused: accuracy \d\.\d\d -> \d\.\d\d on \d+ held-out instances \(margin 0\.02\))");

TEST(ObjectSvmLearner, GuardRefusesAPeerTrainedOnScrambledLabelsAndLeavesTheLearnerAsItWas) {
  const core::Dataset theirs = Clusters(kF, kAbc, 30, 0.08, 2);
  struct Case {
    SvmMergeMode mode;
    core::Dataset peer_data;
    int own_per_class;
    std::string held_out;  // round(0.3 · own_per_class) per class
  };
  // transfer+learn adds the peer's support vectors to the own instances: a few wrong ones at the
  // class borders (Permuted) do not outweigh 12 own per class, but a peer fitted to noise gives
  // many, which outweigh 3 (4 minus the one held out).
  for (const Case& c : {Case{SvmMergeMode::kTransfer, Scrambled(theirs, 5), 12, "on 12 held-out"},
                        Case{SvmMergeMode::kTransfer, Permuted(theirs), 12, "on 12 held-out"},
                        Case{SvmMergeMode::kTransferAndLearn, Scrambled(theirs, 5), 4, "on 3 held-out"}}) {
    ObjectSvmLearner peer = Make(kF);
    ASSERT_TRUE(peer.Train(c.peer_data).ok());
    ObjectSvmLearner me = Make(kF, Mode(c.mode));
    ASSERT_TRUE(me.Train(Clusters(kF, kAbc, c.own_per_class, 0.08, 1)).ok());
    const core::Model before = *me.Snapshot();
    const LearnerStats stats = me.Stats();
    auto r = me.Merge(PeerModel(peer), core::Mapping::Identity());
    ASSERT_TRUE(IsError(r, Code::kFailedPrecondition, "refused: accuracy")) << (r.ok() ? r->summary : "");
    EXPECT_TRUE(std::regex_match(r.status().message(), kRefusal)) << r.status().message();
    EXPECT_TRUE(test::Contains(r.status().message(), c.held_out));
    EXPECT_EQ(me.Snapshot()->payload, before.payload);
    EXPECT_EQ(me.Snapshot()->provenance, before.provenance);
    EXPECT_EQ(me.Stats().figures, stats.figures);
  }
}

TEST(ObjectSvmLearner, GuardAcceptsATransferAndLearnMergeThatDoesNotHurt) {
  // A peer that names every class after the next one, merged beside 12 correct own instances per
  // class: the few border support vectors of its hard margin (C = 10) do not change the held-out
  // accuracy, so it is accepted.
  ObjectSvmOptions hard;
  hard.c = 10;
  ObjectSvmLearner peer = Make(kF, hard);
  ASSERT_TRUE(peer.Train(Permuted(Clusters(kF, kAbc, 30, 0.08, 2))).ok());
  ObjectSvmLearner me = Make(kF);
  ASSERT_TRUE(me.Train(Clusters(kF, kAbc, 12, 0.08, 1)).ok());
  auto r = me.Merge(PeerModel(peer), core::Mapping::Identity());
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->provenance.notes.at("verified"), "true");
  for (const auto& [label, centre] : kAbc) EXPECT_EQ(me.Predict(Obs(centre))->label, label);
}

TEST(ObjectSvmLearner, GuardAcceptsAGoodPeerAndRecordsTheFigures) {
  const core::Dataset own = Clusters(kF, kAbc, 12, 0.08, 1);
  ObjectSvmLearner peer = Make(kF);
  ASSERT_TRUE(peer.Train(Clusters(kF, kAbc, 30, 0.08, 2)).ok());
  for (SvmMergeMode mode : {SvmMergeMode::kTransfer, SvmMergeMode::kTransferAndLearn}) {
    ObjectSvmLearner me = Make(kF, Mode(mode));
    ASSERT_TRUE(me.Train(own).ok());
    auto r = me.Merge(PeerModel(peer), core::Mapping::Identity());
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    EXPECT_TRUE(r->changed);
    EXPECT_EQ(r->provenance.notes.at("verified"), "true");
    EXPECT_EQ(r->provenance.notes.at("guard_holdout_instances"), "12");
    EXPECT_GE(std::stod(r->provenance.notes.at("guard_accuracy_after")),
              std::stod(r->provenance.notes.at("guard_accuracy_before")) - 0.02);
    EXPECT_TRUE(test::Contains(r->summary, "verified: accuracy")) << r->summary;
    for (const auto& [label, centre] : kAbc) EXPECT_EQ(me.Predict(Obs(centre))->label, label);
  }
}

TEST(ObjectSvmLearner, GuardNeedsEnoughOwnInstancesElseTheMergeIsUnverified) {
  ObjectSvmLearner peer = Make(kF);
  ASSERT_TRUE(peer.Train(Permuted(Clusters(kF, kAbc, 10, 0.08, 2))).ok());
  ObjectSvmLearner me = Make(kF, Mode(SvmMergeMode::kTransfer));
  ASSERT_TRUE(me.Train(Clusters(kF, {kAbc[0], kAbc[1]}, 2, 0.05, 1)).ok());  // 4 < 5
  auto r = me.Merge(PeerModel(peer), core::Mapping::Identity());
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->provenance.notes.at("verified"), "false");
  EXPECT_TRUE(test::Contains(r->summary, "unverified: only 4 own instances (the guard needs 5)")) << r->summary;
}

TEST(ObjectSvmLearner, GuardMarginIsConfigurable) {
  const core::Dataset own = Clusters(kF, kAbc, 12, 0.08, 1);
  ObjectSvmLearner peer = Make(kF);
  ASSERT_TRUE(peer.Train(Permuted(Clusters(kF, kAbc, 30, 0.08, 2))).ok());
  ObjectSvmOptions o = Mode(SvmMergeMode::kTransfer);
  o.guard_margin = 1.0;  // anything goes
  ObjectSvmLearner me = Make(kF, o);
  ASSERT_TRUE(me.Train(own).ok());
  auto r = me.Merge(PeerModel(peer), core::Mapping::Identity());
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->provenance.notes.at("verified"), "true");
  EXPECT_EQ(me.Predict(Obs(kAbc[0].second))->label, "B");  // what the peer calls it
}

// ---- snapshots ----

void ExpectSameDecisions(const ObjectSvmLearner& a, const ObjectSvmLearner& b) {
  for (double v0 : {.1, .5, .9})
    for (double v1 : {.1, .9, kNaN})
      for (double v2 : {.2, .8}) {
        const std::vector<double> x = {v0, v1, v2, .5};
        EXPECT_EQ(F(a, x), F(b, x));
      }
}

TEST(ObjectSvmLearner, SnapshotRoundTripsThroughAScratchLearner) {
  for (SvmMergeMode mode : {SvmMergeMode::kTransfer, SvmMergeMode::kTransferAndLearn}) {
    ObjectSvmOptions o = Mode(mode);
    o.guard_min_instances = 1000;
    ObjectSvmLearner me = Make(kF, o);
    core::Dataset own = Clusters(kF, {kAbc[0], kAbc[1]}, 8, 0.08, 1);
    own.x(0, 3) = kNaN;
    ASSERT_TRUE(me.Train(own).ok());
    ObjectSvmLearner peer = Make(kF);
    ASSERT_TRUE(peer.Train(Clusters(kF, {kAbc[1], kAbc[2]}, 8, 0.08, 2)).ok());
    ASSERT_TRUE(me.Merge(PeerModel(peer), Pairs({{"f0", "f0"}, {"f1", "f1"}, {"f2", "f2"}})).ok());
    const core::Model m = *me.Snapshot();
    EXPECT_EQ(m.kind, "object-svm");
    EXPECT_EQ(m.schema, kObjectSvmSchema);
    EXPECT_EQ(m.feature_space, kF);

    Registry registry;
    RegisterBuiltinKinds(registry);
    EXPECT_TRUE(registry.Validate(m).ok());
    std::unique_ptr<Learner> scratch = Scratch();
    ASSERT_TRUE(scratch->Restore(m).ok());
    const auto& restored = static_cast<const ObjectSvmLearner&>(*scratch);
    EXPECT_EQ(restored.Classes(), me.Classes());
    EXPECT_EQ(restored.FeatureSpace(), kF);
    ExpectSameDecisions(restored, me);
    const core::Model again = *scratch->Snapshot();
    EXPECT_EQ(again.payload, m.payload);
    EXPECT_EQ(again.provenance, m.provenance);
    for (const char* f : {"classes", "support_vectors", "transferred_instances"})
      EXPECT_EQ(Figure(scratch->Stats(), f), Figure(me.Stats(), f)) << f;
    EXPECT_EQ(Figure(scratch->Stats(), "own_instances"), 0);  // own instances stay with the robot
    if (mode == SvmMergeMode::kTransferAndLearn) {
      EXPECT_GT(Figure(scratch->Stats(), "transferred_instances"), 0);
    }
  }
}

TEST(ObjectSvmLearner, AnUntrainedLearnerSnapshotsAnEmptyModel) {
  ObjectSvmLearner me = Make(kF);
  auto m = me.Snapshot();
  ASSERT_TRUE(m.ok());
  std::unique_ptr<Learner> scratch = Scratch();
  ASSERT_TRUE(scratch->Restore(*m).ok());
  EXPECT_FALSE(scratch->Trained());
  EXPECT_TRUE(IsError(Make({}).Snapshot(), Code::kFailedPrecondition, "no feature space"));
}

TEST(ObjectSvmLearner, CorruptPayloadsAreRefusedAndTheLearnerStaysAsItWas) {
  ObjectSvmLearner me = Make({"x", "y"});
  ASSERT_TRUE(me.Train(TwoMoons()).ok());
  const core::Bytes before = me.Snapshot()->payload;
  const core::Model good = TwoClassHandModel();
  const auto nan_alpha = [](core::Json& j) {
    const double a[] = {NAN, 1};
    j["classifiers"][0]["alpha"] = core::BinaryDoubles(a, 2);
  };
  const auto inf_sv = [](core::Json& j) {
    MatrixXd sv(2, 2);
    sv << 0, INFINITY, 0, 1;
    j["support_vectors"] = core::BinaryMatrix(sv);
  };
  const std::vector<std::pair<std::string, std::function<void(core::Json&)>>> edits = {
      {"alpha", nan_alpha},
      {"alphas for", [](core::Json& j) { j["classifiers"][0]["sv"] = {0}; }},
      {"out of range", [](core::Json& j) { j["classifiers"][1]["sv"] = {2}; }},
      {"appears twice", [](core::Json& j) { j["classifiers"][0]["sv"] = {1, 1}; }},
      {"sv_labels", [](core::Json& j) { j["sv_labels"] = {0, 1, 0}; }},
      {"out of range", [](core::Json& j) { j["sv_labels"] = {0, 2}; }},
      {"infinite", inf_sv},
      {"expected 2 classifiers", [](core::Json& j) { j["classifiers"].erase(1); }},
      {"unknown kernel", [](core::Json& j) { j["classifiers"][0]["kernel"] = "poly"; }},
      {"gamma", [](core::Json& j) { j["classifiers"][0]["gamma"] = -1.0; }},
      {"rho", [](core::Json& j) { j["classifiers"][0]["rho"] = NAN; }},
      {"unexpected shape", [](core::Json& j) { j["support_vectors"] = core::BinaryMatrix(MatrixXd::Zero(3, 2)); }},
      {"missing field 'classes'", [](core::Json& j) { j.erase("classes"); }},
      {"classes must be distinct", [](core::Json& j) { j["classes"] = {"A", "A"}; }},
      {"labels for", [](core::Json& j) {
         j["transferred"] = {{{"source", {{"owner", "p"}, {"learner", "l"}, {"version", 1}, {"mapping", ""}}},
                              {"x", core::BinaryMatrix(MatrixXd::Constant(2, 2, .5))},
                              {"labels", {"A"}}}};
       }},
      {"no present value", [](core::Json& j) {
         j["transferred"] = {{{"source", {{"owner", "p"}, {"learner", "l"}, {"version", 1}, {"mapping", ""}}},
                              {"x", core::BinaryMatrix(MatrixXd::Constant(2, 1, NAN))},
                              {"labels", {"A"}}}};
       }},
  };
  ASSERT_TRUE(Make({}).Restore(good).ok());
  for (const auto& [needle, edit] : edits) {
    EXPECT_TRUE(IsError(me.Restore(Edited(good, edit)), Code::kCorrupt, needle)) << needle;
    EXPECT_EQ(me.Snapshot()->payload, before);
  }
  core::Model garbage = good;
  garbage.payload = {0xff, 0x00, 0x13};
  EXPECT_TRUE(IsError(me.Restore(garbage), Code::kCorrupt));
  core::Model other_space = good;
  other_space.feature_space = {"x", "z"};
  EXPECT_TRUE(IsError(me.Restore(other_space), Code::kCorrupt, "feature space"));
  core::Model newer = good;
  newer.schema = kObjectSvmSchema + 1;
  EXPECT_TRUE(IsError(me.Restore(newer), Code::kUnsupported, "newer"));
  core::Model other_kind = good;
  other_kind.kind = "property";
  EXPECT_TRUE(IsError(me.Restore(other_kind), Code::kUnsupported));
  EXPECT_EQ(me.Snapshot()->payload, before);

  // The same checks guard Merge.
  ObjectSvmLearner other = Make({"x", "y"});
  EXPECT_TRUE(IsError(other.Merge(Edited(good, nan_alpha), core::Mapping::Identity()), Code::kCorrupt, "alpha"));
  EXPECT_TRUE(IsError(other.Merge(newer, core::Mapping::Identity()), Code::kUnsupported));
  EXPECT_TRUE(IsError(other.Merge(other_kind, core::Mapping::Identity()), Code::kInvalidArgument));
  EXPECT_FALSE(other.Trained());
}

TEST(ObjectSvmLearner, RestoreRefusesAModelForOtherInputs) {
  ObjectSvmLearner me = Make({"x", "z"});
  EXPECT_TRUE(IsError(me.Restore(TwoClassHandModel()), Code::kInvalidArgument, "does not match"));
  EXPECT_FALSE(me.Trained());
}

// ---- registry ----

// ---- what a merge stores must restore ----

// The defect of issue 20: A over [x, y], B over [y, z], mapped by name. A's support vectors that
// differ only in x are the same vector on B, so a translated classifier held one column twice and
// its snapshot did not decode ("a support vector appears twice"). Repeats are now written once with
// their alphas summed, which leaves f as it was.
TEST(ObjectSvmLearner, AMergeWhoseTranslatedSupportVectorsCoincideSnapshotsAModelThatRestores) {
  const Rows rows = {{"A", {0, 0}}, {"A", {1, 0}}, {"A", {0, 1}}, {"A", {1, 1}},
                     {"B", {0, 3}}, {"B", {1, 3}}, {"B", {0, 4}}, {"B", {1, 4}}};
  ObjectSvmLearner a = Make({"x", "y"});
  ASSERT_TRUE(a.Train(Labelled({"x", "y"}, rows)).ok());
  for (SvmMergeMode mode : {SvmMergeMode::kTransfer, SvmMergeMode::kTransferAndLearn}) {
    ObjectSvmLearner b = Make({"y", "z"}, Mode(mode));
    ASSERT_TRUE(b.Merge(PeerModel(a, 1, "robot-a"), core::Mapping::Identity()).ok());
    const core::Model m = *b.Snapshot();
    std::unique_ptr<Learner> scratch = Scratch();
    ASSERT_TRUE(scratch->Restore(m).ok()) << ModeName(mode);
    for (double y : {0.0, 0.5, 3.0, 4.0}) {
      const std::vector<double> before = F(b, {y, 0.2});
      auto after = static_cast<ObjectSvmLearner&>(*scratch).DecisionValues(V({y, 0.2}));
      ASSERT_TRUE(after.ok());
      for (size_t c = 0; c < before.size(); c++) EXPECT_NEAR((*after)[c], before[c], 1e-12);
    }
    // And A can take B's model back.
    ObjectSvmLearner again = Make({"x", "y"}, Mode(mode));
    EXPECT_TRUE(again.Merge(PeerModel(b, 1, "robot-b"), core::Mapping::Identity()).ok());
  }
}

// Many merges over random feature subsets on both sides, in both modes, chained: everything any
// learner snapshots restores into a scratch learner and predicts as the learner did.
TEST(ObjectSvmLearner, EverythingALearnerSnapshotsAfterRandomMergesRestores) {
  std::mt19937_64 rng(20);
  const std::vector<std::string> all = {"a", "b", "c", "d", "e", "f"};
  const auto subset = [&] {
    std::vector<std::string> s;
    while (s.size() < 2) {
      s.clear();
      for (const auto& f : all)
        if (rng() % 2) s.push_back(f);
    }
    return s;
  };
  for (int trial = 0; trial < 12; trial++) {
    std::vector<std::unique_ptr<ObjectSvmLearner>> team;
    std::vector<std::vector<std::string>> spaces;
    for (int r = 0; r < 3; r++) {
      spaces.push_back(subset());
      const SvmMergeMode mode = (trial + r) % 2 ? SvmMergeMode::kTransfer : SvmMergeMode::kTransferAndLearn;
      LearnerContext ctx;
      ctx.robot_id = "r" + std::to_string(r);
      ctx.name = "objects";
      ctx.inputs = spaces.back();
      ctx.seed = uint64_t(trial * 10 + r);
      team.push_back(std::make_unique<ObjectSvmLearner>(ctx, Mode(mode)));
      Rows protos;
      for (const char* cls : {"A", "B", "C"}) {
        std::vector<double> centre;
        for (size_t k = 0; k < spaces.back().size(); k++) centre.push_back(0.1 + 0.8 * double((rng() >> 8) % 1000) / 1000);
        protos.push_back({cls, centre});
      }
      core::Dataset d = Clusters(spaces.back(), protos, 4 + int(rng() % 4), 0.03, rng());
      for (long i = 0; i < d.size(); i++)  // some values missing, as a laser's
        if (rng() % 5 == 0) d.x(i, long(rng() % d.x.cols())) = kNaN;
      ASSERT_TRUE(team.back()->Train(d).ok());
    }
    for (int step = 0; step < 4; step++) {
      const size_t from = rng() % 3, to = (from + 1 + rng() % 2) % 3;
      auto r = team[to]->Merge(PeerModel(*team[from], uint64_t(step + 1), "r" + std::to_string(from)),
                              core::Mapping::Identity());
      if (!r.ok()) {
        EXPECT_TRUE(r.status().code() == Code::kFailedPrecondition || r.status().code() == Code::kInvalidArgument)
            << r.status().ToString();
        continue;
      }
      const core::Model m = *team[to]->Snapshot();
      std::unique_ptr<Learner> scratch = Scratch();
      ASSERT_TRUE(scratch->Restore(m).ok()) << "trial " << trial << " step " << step;
      VectorXd x = VectorXd::Constant(long(spaces[to].size()), 0.5);
      const auto mine = team[to]->DecisionValues(x);
      const auto theirs = static_cast<ObjectSvmLearner&>(*scratch).DecisionValues(x);
      ASSERT_TRUE(mine.ok() && theirs.ok());
      for (size_t c = 0; c < mine->size(); c++) EXPECT_NEAR((*theirs)[c], (*mine)[c], 1e-9);
    }
  }
}

// ---- the training guard ----

TEST(ObjectSvmLearner, TrainingLeavesOutTransferredInstancesThatHurtAndKeepsThoseThatHelp) {
  const core::Dataset theirs = Clusters(kF, kAbc, 30, 0.08, 2);
  for (bool harmful : {true, false}) {
    ObjectSvmLearner peer = Make(kF);
    // A peer fitted to noise sends nearly every instance as a support vector: they outnumber the
    // own ones and pull the combined fit off; a good peer's few border ones do not.
    ASSERT_TRUE(peer.Train(harmful ? Scrambled(theirs, 5) : theirs).ok());
    ObjectSvmLearner me = Make(kF, Mode(SvmMergeMode::kTransferAndLearn));
    // No own instance yet: adopted unverified.
    auto r = me.Merge(PeerModel(peer), core::Mapping::Identity());
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    EXPECT_EQ(r->provenance.notes.at("verified"), "false");
    ASSERT_TRUE(me.Train(Clusters(kF, kAbc, 10, 0.08, 1)).ok());
    const core::Model m = *me.Snapshot();
    EXPECT_EQ(m.provenance.notes.at("train_basis"), harmful ? "own" : "own+transferred")
        << m.provenance.notes.at("train_guard");
    EXPECT_TRUE(test::Contains(m.provenance.notes.at("train_guard"), "held-out"));
    EXPECT_EQ(Figure(me.Stats(), "basis_transferred"), harmful ? 0 : 1);
    EXPECT_EQ(me.Predict(Obs({.9, .1, .1, .5}))->label, "A");
    // A basis without the peer's instances does not rest on the peer's model.
    EXPECT_EQ(m.provenance.sources.empty(), harmful);
  }
}

// ---- value maps (core::ValueMap, fitted by lib/transfer/value_map.h) ----

TEST(ObjectSvmLearner, AValueMapCarriesThePeersSupportVectorsIntoTheOwnValues) {
  // The receiver sees every class's memberships turned round: u_own = 1.2 - 0.4 u_peer in u = s^(1/8).
  const Rows protos = {{"A", {.9, .2}}, {"B", {.2, .6}}, {"C", {.5, .95}}};
  const auto shift = [](double s) { return std::pow(1.2 - 0.4 * std::pow(s, 1.0 / 8), 8); };
  Rows own_protos;
  for (const auto& [l, c] : protos) own_protos.push_back({l, {shift(c[0]), shift(c[1])}});
  ObjectSvmOptions o = Mode(SvmMergeMode::kTransferAndLearn);
  o.temperature = 8;
  ObjectSvmLearner peer = Make({"p", "q"}, o);
  ASSERT_TRUE(peer.Train(Clusters({"p", "q"}, protos, 20, 0.03, 3)).ok());
  core::Mapping m = Pairs({{"p", "x"}, {"q", "y"}});
  const core::Dataset test = Clusters({"x", "y"}, own_protos, 10, 0.02, 4);
  const auto accuracy = [&](const ObjectSvmLearner& l) {
    long right = 0;
    for (long i = 0; i < test.size(); i++) right += l.Predict(Obs({test.x(i, 0), test.x(i, 1)}))->label == test.labels[size_t(i)];
    return double(right) / double(test.size());
  };
  ObjectSvmLearner plain = Make({"x", "y"}, o);
  ASSERT_TRUE(plain.Merge(PeerModel(peer), m).ok());
  m.values.space = "membership^(1/T)";
  m.values.temperature = 8;
  m.values.peer = {"p", "q"};
  m.values.own = {"x", "y"};
  m.values.weights.resize(2, 3);
  m.values.weights << -0.4, 0, 1.2,  //
      0, -0.4, 1.2;
  ObjectSvmLearner carried = Make({"x", "y"}, o);
  ASSERT_TRUE(carried.Merge(PeerModel(peer), m).ok());
  ObjectSvmOptions ignoring = o;
  ignoring.use_value_map = false;  // option "value_map": false copies values as they are
  ObjectSvmLearner copied = Make({"x", "y"}, ignoring);
  ASSERT_TRUE(copied.Merge(PeerModel(peer), m).ok());
  EXPECT_EQ(accuracy(copied), accuracy(plain));
  EXPECT_GE(accuracy(carried), 0.95);
  EXPECT_LT(accuracy(plain), accuracy(carried));
  // A value map naming an own feature the learner lacks is refused.
  m.values.own = {"x", "w"};
  ObjectSvmLearner bad = Make({"x", "y"}, o);
  EXPECT_TRUE(IsError(bad.Merge(PeerModel(peer), m), Code::kInvalidArgument, "value map names 'w'"));
}

TEST(ObjectSvmLearner, IsRegisteredWithItsOptions) {
  Registry registry;
  RegisterBuiltinKinds(registry);
  const KindInfo* k = registry.Find("object-svm");
  ASSERT_NE(k, nullptr);
  EXPECT_EQ(k->schema, kObjectSvmSchema);
  std::vector<std::string> names;
  for (const auto& o : k->options) names.push_back(o.name);
  EXPECT_EQ(names, (std::vector<std::string>{"kernel", "c", "gamma", "membership_temperature", "merge_mode",
                                             "value_map", "guard_margin", "guard_holdout", "guard_min_instances"}));
  LearnerContext ctx;
  ctx.inputs = kF;
  EXPECT_TRUE(IsError(registry.Create("object-svm", ctx, {{"kernel", std::string("poly")}}), Code::kInvalidArgument,
                      "kernel"));
  EXPECT_TRUE(IsError(registry.Create("object-svm", ctx, {{"merge_mode", std::string("copy")}}),
                      Code::kInvalidArgument, "merge_mode"));
  auto l = registry.Create("object-svm", ctx, {{"kernel", std::string("linear")}, {"merge_mode", std::string("transfer")}});
  ASSERT_TRUE(l.ok()) << l.status().ToString();
  EXPECT_EQ((*l)->Kind(), "object-svm");
  EXPECT_EQ((*l)->FeatureSpace(), kF);
}

}  // namespace
}  // namespace rmx::learn
