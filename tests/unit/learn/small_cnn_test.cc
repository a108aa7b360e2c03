#include "learn/small_cnn.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace rmx::learn {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using L = CnnLayerSpec;

MatrixXd Random(long rows, long cols, uint64_t seed) {
  std::mt19937_64 rng(seed);
  MatrixXd m(rows, cols);
  for (long i = 0; i < m.size(); i++) m.data()[i] = double(rng() >> 11) * 0x1.0p-53 * 2 - 1;
  return m;
}

// Every layer type, ReLU and linear: the autoencoder layout of the traversability learner, small.
SmallCnn EveryLayer() {
  auto net = SmallCnn::Make({1, 6, 6}, {L::Conv(2, 3), L::Conv(3, 2), L::Dense(4), L::Dense(27), L::Reshape({3, 3, 3}),
                                        L::Deconv(2, 2), L::Deconv(1, 3, false)});
  EXPECT_TRUE(net.ok()) << net.status().ToString();
  return std::move(net).value();
}

TEST(SmallCnn, ShapesAndParameterCounts) {
  SmallCnn net = EveryLayer();
  EXPECT_EQ(net.input_shape(), (CnnShape{1, 6, 6}));
  EXPECT_EQ(net.output_shape(), (CnnShape{1, 6, 6}));
  // conv 1->2 k3: 2·9 + 2; conv 2->3 k2: 3·8 + 3; dense 27->4: 108 + 4; dense 4->27: 108 + 27;
  // deconv 3->2 k2: 3·(2·4) + 2; deconv 2->1 k3: 2·9 + 1.
  EXPECT_EQ(net.parameter_count(), 20 + 27 + 112 + 135 + 26 + 19);
  EXPECT_EQ(net.Forward(MatrixXd::Zero(36, 5)).cols(), 5);
}

TEST(SmallCnn, AWideBatchAnswersAsEachColumnAlone) {
  SmallCnn net = EveryLayer();
  net.Initialize(3);
  // Two full blocks of Forward's columns and a partial one.
  const long n = 2 * SmallCnn::kForwardBlock + 5;
  const MatrixXd x = Random(36, n, 4);
  const MatrixXd y = net.Forward(x);
  ASSERT_EQ(y.cols(), n);
  for (long i = 0; i < n; i++) EXPECT_LT((y.col(i) - net.Forward(x.col(i))).cwiseAbs().maxCoeff(), 1e-12) << i;
}

TEST(SmallCnn, RefusesLayersThatDoNotFit) {
  EXPECT_EQ(SmallCnn::Make({1, 2, 2}, {L::Conv(1, 3)}).status().code(), Code::kInvalidArgument);
  EXPECT_EQ(SmallCnn::Make({1, 4, 4}, {L::Dense(5), L::Reshape({1, 2, 2})}).status().code(), Code::kInvalidArgument);
  EXPECT_EQ(SmallCnn::Make({1, 4, 4}, {L::Dense(0)}).status().code(), Code::kInvalidArgument);
  EXPECT_EQ(SmallCnn::Make({0, 4, 4}, {}).status().code(), Code::kInvalidArgument);
}

TEST(SmallCnn, ConvolutionKnownAnswer) {
  // A 3×3 image 1..9 (row-major), a 2×2 kernel [[1, 2], [3, 4]], bias 0.5: the top-left output is
  // 1·1 + 2·2 + 4·3 + 5·4 + 0.5 = 37.5; the others follow by shifting the window.
  auto net = SmallCnn::Make({1, 3, 3}, {L::Conv(1, 2, false)});
  ASSERT_TRUE(net.ok());
  VectorXd p(5);
  p << 1, 2, 3, 4, 0.5;  // weights in (dy·k + dx) order, then the bias
  ASSERT_TRUE(net->SetParameters(p).ok());
  VectorXd x(9);
  x << 1, 2, 3, 4, 5, 6, 7, 8, 9;
  const VectorXd y = net->Forward(x);
  ASSERT_EQ(y.size(), 4);
  EXPECT_DOUBLE_EQ(y[0], 37.5);
  EXPECT_DOUBLE_EQ(y[1], 2 + 6 + 15 + 24 + 0.5);
  EXPECT_DOUBLE_EQ(y[2], 4 + 10 + 21 + 32 + 0.5);
  EXPECT_DOUBLE_EQ(y[3], 5 + 12 + 24 + 36 + 0.5);
}

TEST(SmallCnn, DeconvolutionIsTheAdjointOfConvolution) {
  // <conv(x), y> = <x, deconv(y)> for the same weights and no bias: deconv is conv's transpose.
  auto conv = SmallCnn::Make({2, 5, 4}, {L::Conv(3, 3, false)});
  auto deconv = SmallCnn::Make({3, 3, 2}, {L::Deconv(2, 3, false)});
  ASSERT_TRUE(conv.ok() && deconv.ok());
  ASSERT_EQ(conv->parameter_count(), 3 * 18 + 3);
  ASSERT_EQ(deconv->parameter_count(), 3 * 18 + 2);
  VectorXd w = Random(3 * 18, 1, 1).col(0);
  VectorXd pc(conv->parameter_count()), pd(deconv->parameter_count());
  pc << w, VectorXd::Zero(3);
  pd << w, VectorXd::Zero(2);
  ASSERT_TRUE(conv->SetParameters(pc).ok());
  ASSERT_TRUE(deconv->SetParameters(pd).ok());
  const MatrixXd x = Random(40, 3, 2), y = Random(18, 3, 3);
  for (long i = 0; i < 3; i++)
    EXPECT_NEAR(conv->Forward(x).col(i).dot(y.col(i)), x.col(i).dot(deconv->Forward(y).col(i)), 1e-12);
}

// Central differences: the truncation error is O(h²·f''') ≈ 1e-10 here, rounding ≈ 1e-16/h ≈ 1e-10,
// so analytic and numeric gradients agree to ~1e-7 relative; a wrong index shows as O(1).
void ExpectGradientMatches(SmallCnn net, const MatrixXd& x, const MatrixXd& target) {
  VectorXd grad;
  net.MseGradient(x, target, &grad);
  const VectorXd p0 = net.parameters();
  const double h = 1e-5;
  VectorXd numeric(p0.size()), tmp;
  for (long i = 0; i < p0.size(); i++) {
    VectorXd p = p0;
    p[i] = p0[i] + h;
    ASSERT_TRUE(net.SetParameters(p).ok());
    const double up = net.MseGradient(x, target, &tmp);
    p[i] = p0[i] - h;
    ASSERT_TRUE(net.SetParameters(p).ok());
    const double down = net.MseGradient(x, target, &tmp);
    numeric[i] = (up - down) / (2 * h);
  }
  ASSERT_TRUE(net.SetParameters(p0).ok());
  EXPECT_LT((grad - numeric).norm(), 1e-6 * std::max(1.0, numeric.norm()))
      << "analytic " << grad.head(8).transpose() << "\nnumeric  " << numeric.head(8).transpose();
  EXPECT_GT(numeric.norm(), 1e-3);  // a gradient that is not trivially zero
}

TEST(SmallCnn, GradientMatchesFiniteDifferencesThroughEveryLayerType) {
  SmallCnn net = EveryLayer();
  net.Initialize(7);
  // Small positive biases keep most ReLUs active, so every layer's gradient is exercised.
  VectorXd p = net.parameters();
  p.array() += 0.05;
  ASSERT_TRUE(net.SetParameters(p).ok());
  ExpectGradientMatches(net, Random(36, 4, 11), Random(36, 4, 12));
}

TEST(SmallCnn, GradientOfTheTraversabilityRegressorLayout) {
  auto net = SmallCnn::Make({1, 8, 8}, {L::Conv(2, 3), L::Conv(4, 3), L::Dense(5), L::Dense(1, false)});
  ASSERT_TRUE(net.ok());
  net->Initialize(3);
  ExpectGradientMatches(*net, Random(64, 6, 21), Random(1, 6, 22));
}

TEST(SmallCnn, TrainingFitsAndIsDeterministic) {
  // y = mean of the 4 cells of a 2×2 image: a ReLU net with a linear output learns it.
  auto make = [] {
    auto net = SmallCnn::Make({1, 2, 2}, {L::Dense(8), L::Dense(1, false)});
    EXPECT_TRUE(net.ok());
    return std::move(net).value();
  };
  const MatrixXd x = Random(4, 64, 5);
  const MatrixXd y = x.colwise().mean();
  SmallCnn a = make(), b = make(), c = make();
  a.Initialize(1);
  b.Initialize(1);
  c.Initialize(2);
  const double before = (a.Forward(x) - y).squaredNorm() / double(y.size());
  const CnnTrainOptions o{200, 16, 1e-2, 9};
  const double after = TrainCnnMse(&a, x, y, o);
  TrainCnnMse(&b, x, y, o);
  TrainCnnMse(&c, x, y, o);
  EXPECT_LT(after, 0.05 * before);
  EXPECT_LT(after, 1e-3);
  EXPECT_EQ(a.parameters(), b.parameters());  // same seeds, same bits
  EXPECT_NE(a.parameters(), c.parameters());
}

TEST(SmallCnn, SetParametersRefusesWrongSizeAndNaN) {
  SmallCnn net = EveryLayer();
  const VectorXd before = net.parameters();
  EXPECT_EQ(net.SetParameters(VectorXd::Zero(3)).code(), Code::kInvalidArgument);
  VectorXd bad = VectorXd::Zero(net.parameter_count());
  bad[5] = NAN;
  EXPECT_EQ(net.SetParameters(bad).code(), Code::kInvalidArgument);
  EXPECT_EQ(net.parameters(), before);
}

TEST(SmallCnn, DivergedTrainingReportsInfinityAndKeepsFiniteParameters) {
  auto net = SmallCnn::Make({1, 2, 2}, {L::Dense(4), L::Dense(1, false)});
  ASSERT_TRUE(net.ok());
  net->Initialize(1);
  const MatrixXd x = 1e200 * Random(4, 8, 1), y = 1e200 * Random(1, 8, 2);
  const double mse = TrainCnnMse(&*net, x, y, {5, 8, 1e-3, 1});
  EXPECT_FALSE(std::isfinite(mse));
  EXPECT_TRUE(net->parameters().allFinite());
}

}  // namespace
}  // namespace rmx::learn
