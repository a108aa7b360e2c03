#include "learn/replay_class.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <opencv2/core/eigen.hpp>
#include <opencv2/ml.hpp>

#include "learn/replay_learner.h"

namespace rmx::learn {

using Eigen::MatrixXd;
using Eigen::RowVectorXd;
using Eigen::VectorXd;

namespace {

constexpr double kMinCodeSd = 1e-4;          // code units; the code starts O(1)
constexpr double kMinRelativeCodeSd = 1e-3;  // a flat direction is stretched at most 1000x
constexpr double kMinFeatureSd = 1e-9;       // raw units: a constant feature keeps scale 1
constexpr long kMinRowsPerComponent = 10;    // a code mixture has at most n/10 components

// A standard normal deviate from two uniforms (Box-Muller) of the platform-independent Uniform01.
double Normal(Rng& rng) {
  const double u1 = 1.0 - Uniform01(rng), u2 = Uniform01(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

RowVectorXd MeanOr(const ReplayScaler& s, long dims) { return s.identity() ? RowVectorXd::Zero(dims) : s.mean; }
RowVectorXd ScaleOr(const ReplayScaler& s, long dims) { return s.identity() ? RowVectorXd::Ones(dims) : s.scale; }

// The first layer of a net reading z_from, rewritten to read z_to (see Rescale).
void RescaleInput(DenseLayer* l, const RowVectorXd& ratio, const RowVectorXd& shift) {
  l->b = l->b + shift * l->w;
  l->w = ratio.transpose().asDiagonal() * l->w;
}

// n codes: from the class's mixture (mixture_code), N(0, I/3) (gaussian_code) or U[-1,1]^Z (Alg. 1).
MatrixXd Codes(const ReplayClass& c, const ReplayDraw& draw, Rng& rng) {
  MatrixXd s(draw.n, c.latent());
  if (draw.mixture_code && c.mixture_weight.size() > 0 && c.mixture_mean.cols() == s.cols()) {
    for (long i = 0; i < draw.n; i++) {
      double u = Uniform01(rng);
      long k = 0;
      while (k + 1 < c.mixture_weight.size() && u >= c.mixture_weight[k]) u -= c.mixture_weight[k++];
      for (long j = 0; j < s.cols(); j++) s(i, j) = c.mixture_mean(k, j) + c.mixture_sd(k, j) * Normal(rng);
    }
    return s;
  }
  for (long j = 0; j < s.cols(); j++)
    for (long i = 0; i < draw.n; i++) s(i, j) = draw.gaussian_code ? Normal(rng) / std::sqrt(3.0) : 2 * Uniform01(rng) - 1;
  return s;
}

}  // namespace

ReplayScaler ReplayScaler::Fit(const MatrixXd& x) {
  ReplayScaler s;
  s.mean = x.colwise().mean();
  s.scale = ((x.rowwise() - s.mean).array().square().colwise().mean()).sqrt();
  for (long j = 0; j < s.scale.size(); j++)
    if (!(s.scale[j] > kMinFeatureSd)) s.scale[j] = 1.0;
  return s;
}

MatrixXd ReplayScaler::ToNet(const MatrixXd& x) const {
  if (identity()) return x;
  return (x.rowwise() - mean).array().rowwise() / scale.array();
}

MatrixXd ReplayScaler::FromNet(const MatrixXd& z) const {
  if (identity()) return z;
  return (z.array().rowwise() * scale.array()).matrix().rowwise() + mean;
}

Mlp ReplayClass::Encoder() const {
  std::vector<DenseLayer> l(autoencoder.layers().begin(), autoencoder.layers().begin() + long(encoder_layers));
  return *Mlp::FromLayers(std::move(l));
}

Mlp ReplayClass::Decoder() const {
  std::vector<DenseLayer> l(autoencoder.layers().begin() + long(encoder_layers), autoencoder.layers().end());
  return *Mlp::FromLayers(std::move(l));
}

long ReplayClass::latent() const { return autoencoder.layers()[encoder_layers - 1].w.cols(); }

// Alg. 1 and 2 decode uniform samples of [-1,1]^Z, but nothing in training makes the codes of a
// class fill that cube: a tight cluster may code to a small patch of it, and the decoder's
// extrapolation elsewhere would be replayed as the class. So after training, the code is
// re-parametrised (exactly: the autoencoder computes the same function) so that the codes of the
// class's samples are whitened to the covariance of U[-1,1]^Z, I/3:
//   z' = (z - mu) T,  T = V diag(1/(sqrt(3) sigma_i)),  with cov(z) = V diag(sigma_i^2) V^T,
// folded into the encoder's last layer (W T, (b - mu) T) and the decoder's first (T^-1 W, b + mu W).
void ReplayClass::WhitenCode(const MatrixXd& x) {
  const MatrixXd z = Encoder().Forward(x);
  const RowVectorXd mu = z.colwise().mean();
  const MatrixXd centred = z.rowwise() - mu;
  const Eigen::SelfAdjointEigenSolver<MatrixXd> eig(centred.transpose() * centred / double(z.rows()));
  VectorXd sigma = eig.eigenvalues().cwiseMax(0).cwiseSqrt();
  sigma = sigma.cwiseMax(std::max(kMinCodeSd, kMinRelativeCodeSd * sigma.maxCoeff()));
  const MatrixXd t = eig.eigenvectors() * (std::sqrt(3.0) * sigma).cwiseInverse().asDiagonal();
  const MatrixXd t_inv = (std::sqrt(3.0) * sigma).asDiagonal() * eig.eigenvectors().transpose();
  std::vector<DenseLayer> l = autoencoder.layers();
  DenseLayer &enc = l[encoder_layers - 1], &dec = l[encoder_layers];
  enc.w = enc.w * t;
  enc.b = (enc.b - mu) * t;
  dec.b = dec.b + mu * dec.w;
  dec.w = t_inv * dec.w;
  if (auto net = Mlp::FromLayers(std::move(l)); net.ok()) autoencoder = std::move(*net);
}

// With z_f = (x - m_f) / s_f and z_t = (x - m_t) / s_t: z_f = z_t ∘ (s_t / s_f) + (m_t - m_f) / s_f,
// so a first layer z_f W + b reads z_t as z_t (diag(s_t/s_f) W) + (b + (m_t - m_f)/s_f W); and the
// reconstruction ẑ_f = h W + b becomes ẑ_t = h (W diag(s_f/s_t)) + (b ∘ s_f/s_t + (m_f - m_t)/s_t).
void ReplayClass::Rescale(const ReplayScaler& from, const ReplayScaler& to) {
  const long dims = autoencoder.inputs();
  const RowVectorXd mf = MeanOr(from, dims), sf = ScaleOr(from, dims), mt = MeanOr(to, dims), st = ScaleOr(to, dims);
  const RowVectorXd in_ratio = st.array() / sf.array(), in_shift = (mt - mf).array() / sf.array();
  const RowVectorXd out_ratio = sf.array() / st.array(), out_shift = (mf - mt).array() / st.array();
  std::vector<DenseLayer> ae = autoencoder.layers();
  RescaleInput(&ae.front(), in_ratio, in_shift);
  DenseLayer& out = ae.back();
  out.w = out.w * out_ratio.transpose().asDiagonal();
  out.b = (out.b.array() * out_ratio.array()).matrix() + out_shift;
  std::vector<DenseLayer> dis = discriminator.layers();
  RescaleInput(&dis.front(), in_ratio, in_shift);
  if (auto net = Mlp::FromLayers(std::move(ae)); net.ok()) autoencoder = std::move(*net);
  if (auto net = Mlp::FromLayers(std::move(dis)); net.ok()) discriminator = std::move(*net);
  if (residual.size() == dims) residual = residual.array() * out_ratio.array();
}

void ReplayClass::FitResidual(const MatrixXd& z) {
  residual = (z - autoencoder.Forward(z)).array().square().colwise().mean().sqrt();
}

void ReplayClass::FitCodeMixture(const MatrixXd& z, int k, Rng& rng) {
  mixture_weight.resize(0), mixture_mean.resize(0, 0), mixture_sd.resize(0, 0);
  const MatrixXd codes = Encoder().Forward(z);
  const long n = codes.rows();
  k = int(std::min<long>(k, n / kMinRowsPerComponent));
  if (k < 1) return;
  const std::vector<long> order = Permutation(n, rng);
  MatrixXd start(k, codes.cols());
  for (int i = 0; i < k; i++) start.row(i) = codes.row(order[size_t(i)]);
  try {
    cv::Mat samples, means0;
    cv::eigen2cv(codes, samples);
    cv::eigen2cv(start, means0);
    auto em = cv::ml::EM::create();
    em->setClustersNumber(k);
    em->setCovarianceMatrixType(cv::ml::EM::COV_MAT_DIAGONAL);
    if (!em->trainE(samples, means0)) return;
    std::vector<cv::Mat> covs;
    em->getCovs(covs);
    MatrixXd means, weights;
    cv::cv2eigen(em->getMeans(), means);
    cv::cv2eigen(em->getWeights(), weights);
    MatrixXd sd(k, codes.cols());
    for (int i = 0; i < k; i++)
      for (long j = 0; j < codes.cols(); j++) sd(i, j) = std::sqrt(std::max(0.0, covs[size_t(i)].at<double>(int(j), int(j))));
    if (!means.allFinite() || !sd.allFinite() || !weights.allFinite()) return;
    mixture_weight = Eigen::Map<const VectorXd>(weights.data(), k) / weights.sum();
    mixture_mean = means;
    mixture_sd = sd;
  } catch (const cv::Exception&) {
    // EM refused the codes (too few or degenerate): the class samples the options' prior.
  }
}

void ReplayClass::OfferToReservoir(const MatrixXd& x, long capacity, Rng& rng) {
  if (capacity <= 0) return;
  if (reservoir.cols() != x.cols()) reservoir.resize(0, x.cols());
  for (long i = 0; i < x.rows(); i++) {
    reservoir_seen++;
    if (reservoir.rows() < capacity) {
      reservoir.conservativeResize(reservoir.rows() + 1, Eigen::NoChange);
      reservoir.row(reservoir.rows() - 1) = x.row(i);
      continue;
    }
    const long j = long(Uniform01(rng) * double(reservoir_seen));
    if (j < capacity) reservoir.row(j) = x.row(i);
  }
}

ReplayClass NewReplayClass(const std::string& name, long dims, const ReplayShape& shape, Rng& rng) {
  ReplayClass c;
  c.name = name;
  // A ReLU code would cut off half of the code cube, a ReLU output clip the reconstruction at 0.
  std::vector<int> enc = {int(dims)};
  enc.insert(enc.end(), shape.encoder_hidden.begin(), shape.encoder_hidden.end());
  enc.push_back(shape.latent);
  std::vector<int> dec(enc.rbegin(), enc.rend());
  const Mlp e(enc, Activation::kRelu, Activation::kLinear, rng);
  const Mlp d(dec, Activation::kRelu, Activation::kLinear, rng);
  std::vector<DenseLayer> ae = e.layers();
  ae.insert(ae.end(), d.layers().begin(), d.layers().end());
  c.autoencoder = *Mlp::FromLayers(std::move(ae));
  c.encoder_layers = e.layers().size();
  std::vector<int> dis = {int(dims)};
  dis.insert(dis.end(), shape.discriminator_hidden.begin(), shape.discriminator_hidden.end());
  dis.push_back(2);
  c.discriminator = Mlp(dis, Activation::kRelu, Activation::kSoftmax, rng);
  return c;
}

VectorXd Belief(const ReplayClass& c, const MatrixXd& z) { return c.discriminator.Forward(z).col(0); }

MatrixXd GenerateSamples(const std::vector<ReplayClass>& classes, size_t l, const ReplayDraw& draw, Rng& rng) {
  const ReplayClass& c = classes[l];
  const Mlp decoder = c.Decoder();
  const long dims = c.autoencoder.outputs();
  const bool noise = draw.residual_noise && c.residual.size() == dims;
  MatrixXd out(draw.n, dims);
  long kept = 0;
  for (int round = 0; round < std::max(1, draw.rounds) && kept < draw.n; round++) {
    const MatrixXd s = Codes(c, draw, rng);
    MatrixXd x = decoder.Forward(s);
    if (noise)
      for (long i = 0; i < x.rows(); i++)
        for (long j = 0; j < dims; j++) x(i, j) += c.residual[j] * Normal(rng);
    const VectorXd f = Belief(c, x);
    Eigen::Array<bool, Eigen::Dynamic, 1> ok = (f.array() > draw.acceptance);
    if (draw.consistent)
      for (size_t k = 0; k < classes.size(); k++)
        if (k != l) ok = ok && (f.array() >= Belief(classes[k], x).array());
    for (long i = 0; i < draw.n && kept < draw.n; i++)
      if (ok[i] && x.row(i).allFinite()) out.row(kept++) = x.row(i);
  }
  out.conservativeResize(kept, Eigen::NoChange);
  return out;
}

MatrixXd StackRows(const std::vector<const MatrixXd*>& parts, long cols) {
  long n = 0;
  for (const auto* p : parts) n += p->rows();
  MatrixXd out(n, cols);
  long at = 0;
  for (const auto* p : parts) {
    out.middleRows(at, p->rows()) = *p;
    at += p->rows();
  }
  return out;
}

long TrainReplayClass(ReplayClass* c, const MatrixXd& x, const VectorXd& t, long begin, long count,
                      const ReplayScaler& scaler, const ReplayLearnerOptions& o, Rng& rng) {
  const MatrixXd positives = x.middleRows(begin, count);
  MatrixXd target(x.rows(), 2);
  target.col(0) = t;
  target.col(1) = VectorXd::Ones(x.rows()) - t;
  VectorXd w;
  const long negatives = x.rows() - count;
  if (o.balance && negatives > 0) {
    w = VectorXd::Constant(x.rows(), double(x.rows()) / (2.0 * double(negatives)));
    w.segment(begin, count).setConstant(double(x.rows()) / (2.0 * double(count)));
  }
  const RowVectorXd scale = ScaleOr(scaler, positives.cols());
  auto max_error = [&] {
    return ((c->autoencoder.Forward(positives) - positives).array().rowwise() * scale.array()).matrix().rowwise().norm().maxCoeff();
  };
  Adam ae(c->autoencoder, AdamOptions{o.learning_rate}), dis(c->discriminator, AdamOptions{o.learning_rate});
  // Alg. 1 trains both nets for the same epochs; generator_epochs may give the autoencoder (which
  // sees only its own class, so costs far less) more.
  const long ae_epochs = std::max(o.epochs, o.generator_epochs);
  long epochs = 0;  // of both nets: the count Alg. 1 bounds by M
  for (long e = 0; e < ae_epochs; e++) {
    if (max_error() <= o.delta) break;  // every sample reconstructed within δ: both stop
    TrainEpoch(&c->autoencoder, &ae, positives, positives, Loss::kMeanSquaredError, o.batch_size, rng);
    if (e >= o.epochs) continue;
    TrainEpoch(&c->discriminator, &dis, x, target, Loss::kCrossEntropy, o.batch_size, rng, w);
    epochs = e + 1;
  }
  return epochs;
}

}  // namespace rmx::learn
