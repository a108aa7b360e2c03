// The parts of a "replay" model (learn/replay_learner.h) below the learner: the input scaler every
// net of a model shares, one class's networks with its generator, and the generation and training
// steps of Alg. 1 and 2 (Szadkowski et al. 2020). Internal to the replay learner's files; values,
// not thread-safe to mutate.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "learn/mlp.h"

namespace rmx::learn {

struct ReplayLearnerOptions;  // learn/replay_learner.h

// z = (x - mean) / scale, per feature: the units every net of a model works in ("net units").
// Empty vectors are the identity (models of schema 1).
struct ReplayScaler {
  Eigen::RowVectorXd mean, scale;

  // mean and standard deviation of the rows of x; a feature with (almost) no spread keeps scale 1.
  static ReplayScaler Fit(const Eigen::MatrixXd& x);
  bool identity() const { return mean.size() == 0; }
  Eigen::MatrixXd ToNet(const Eigen::MatrixXd& x) const;
  Eigen::MatrixXd FromNet(const Eigen::MatrixXd& z) const;
};

// One class l: autoencoder d_l ∘ e_l (one net, so that one backward pass trains both;
// `encoder_layers` says where the code is), discriminator f_l (softmax over {is l, is not l}), and
// what its generator needs besides: the spread of the reconstruction residual and, as an option, a
// small reservoir of real samples.
struct ReplayClass {
  std::string name;
  long count = 0;    // |C_l| of its last UPDATE
  long support = 0;  // real samples the class rests on: its own, or its source's when extracted
  Mlp autoencoder;
  size_t encoder_layers = 0;
  Mlp discriminator;
  Eigen::RowVectorXd residual;  // per feature sd of z - d(e(z)) over C_l, net units; empty = none
  // The distribution of the class's codes (ex-post density estimation, Ghosh et al. 2020): a
  // mixture of diagonal Gaussians; empty = the code prior of the options.
  Eigen::VectorXd mixture_weight;                // k
  Eigen::MatrixXd mixture_mean, mixture_sd;      // k x Z
  Eigen::MatrixXd reservoir;    // real samples kept as they came (raw units); 0 rows = none
  long reservoir_seen = 0;      // real samples offered to the reservoir so far (Algorithm R)

  Mlp Encoder() const;
  Mlp Decoder() const;
  long latent() const;

  // Re-parametrises the code exactly (the autoencoder computes the same function) so that the codes
  // of the rows of z (net units) have the mean and covariance of U[-1,1]^Z, the cube that replay and
  // extraction sample (see replay_class.cc).
  void WhitenCode(const Eigen::MatrixXd& z);
  // Re-expresses every net for the scaler `to` instead of `from`, exactly: the class's functions of
  // raw inputs are unchanged.
  void Rescale(const ReplayScaler& from, const ReplayScaler& to);
  // residual = per feature RMS of z - d(e(z)) over the rows of z (net units).
  void FitResidual(const Eigen::MatrixXd& z);
  // Fits the code mixture with at most k components (EM, OpenCV) to the codes of the rows of z (net
  // units), started from k codes picked with `rng`; clears it for k = 0 or when EM fails.
  void FitCodeMixture(const Eigen::MatrixXd& z, int k, Rng& rng);
  // Algorithm R (Vitter 1985): offers the raw rows `x` to a reservoir of at most `capacity` rows.
  void OfferToReservoir(const Eigen::MatrixXd& x, long capacity, Rng& rng);
};

// The sizes a new class's nets get.
struct ReplayShape {
  std::vector<int> encoder_hidden, discriminator_hidden;
  int latent = 2;
};

// A new class for `dims` inputs: encoder D-h1-..-hk-Z and decoder Z-hk-..-h1-D, ReLU inside (§V),
// linear code and reconstruction; discriminator D-..-2, softmax.
ReplayClass NewReplayClass(const std::string& name, long dims, const ReplayShape& shape, Rng& rng);

// How decoded samples are drawn and checked.
struct ReplayDraw {
  long n = 200;              // samples wanted
  double acceptance = 0.9;   // f_l(x) must exceed it
  bool gaussian_code = false;  // codes ~ N(0, I/3) (the whitened code's moments) instead of U[-1,1]^Z
  bool mixture_code = false;   // codes from the class's code mixture, when it has one
  bool residual_noise = false; // add N(0, residual²) per feature to every decoded sample
  bool consistent = false;   // keep x only when l is also argmax_k f_k(x) over every class
  int rounds = 1;            // draw up to this many times n codes until n samples are kept
};

// B_l = {d_l(s) (+ noise) | f_l(d_l(s)) > acceptance (and argmax), s ∈ S} for class `l` of
// `classes` (Alg. 1 and 2), in net units; at most draw.n rows.
Eigen::MatrixXd GenerateSamples(const std::vector<ReplayClass>& classes, size_t l, const ReplayDraw& draw, Rng& rng);

// f_l(z) for every row of z (net units): the discriminator's "is l" probability.
Eigen::VectorXd Belief(const ReplayClass& c, const Eigen::MatrixXd& z);

// Alg. 1, the inner loop for one class, in net units: x holds every class's rows, the class's own
// ones at [begin, begin + count); t is what f_l should say on each row (1 on its own, 0 on the others
// as the paper; a belief with distillation). At most M epochs while some own row is reconstructed
// worse than `delta` (raw units, through `scaler`), each an epoch of Adam on the autoencoder
// (reconstruction J, own rows) and on f_l (cross-entropy I against t). Returns the epochs run.
long TrainReplayClass(ReplayClass* c, const Eigen::MatrixXd& x, const Eigen::VectorXd& t, long begin, long count,
                      const ReplayScaler& scaler, const ReplayLearnerOptions& o, Rng& rng);

// Rows of `a` stacked over those of `b`, and so on (all with `cols` columns).
Eigen::MatrixXd StackRows(const std::vector<const Eigen::MatrixXd*>& parts, long cols);

}  // namespace rmx::learn
