// Small feed-forward networks on Eigen for the traversability learner (Fig. 2 of the traversability
// paper): stride-1 "valid" convolutions, their transposes ("deconvolutions"), fully connected layers
// and ReLU, trained on a mean squared error with minibatch Adam. Every parameter lives in one flat
// vector, which is what snapshots store and what the gradient checks perturb.
// A SmallCnn is a copyable value; const methods may be called from several threads at once.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/status.h"

namespace rmx::learn {

// The shape of one sample between layers. A sample is one column of `channels * height * width`
// values with the channel index fastest: value (c, y, x) sits at row (y * width + x) * channels + c.
// A single-channel 8×8 segment is therefore its 64 cells in row-major order.
struct CnnShape {
  int channels = 1;
  int height = 1;
  int width = 1;
  long size() const { return long(channels) * height * width; }
  bool operator==(const CnnShape& o) const {
    return channels == o.channels && height == o.height && width == o.width;
  }
};

struct CnnLayerSpec {
  enum class Type {
    kConv,     // k×k valid convolution, stride 1: (C, H, W) -> (units, H-k+1, W-k+1)
    kDeconv,   // its transpose: (C, H, W) -> (units, H+k-1, W+k-1)
    kDense,    // fully connected on the flattened sample: -> (units, 1, 1)
    kReshape,  // views the sample as `shape` (same size; no parameters), e.g. after a dense layer
  };
  Type type = Type::kDense;
  int units = 1;       // output channels (conv, deconv) or output units (dense)
  int kernel = 3;      // conv, deconv
  bool relu = true;    // ReLU after the layer; false = linear
  CnnShape shape;      // kReshape only

  static CnnLayerSpec Conv(int channels, int kernel, bool relu = true) {
    return {Type::kConv, channels, kernel, relu, {}};
  }
  static CnnLayerSpec Deconv(int channels, int kernel, bool relu = true) {
    return {Type::kDeconv, channels, kernel, relu, {}};
  }
  static CnnLayerSpec Dense(int units, bool relu = true) { return {Type::kDense, units, 0, relu, {}}; }
  static CnnLayerSpec Reshape(CnnShape shape) { return {Type::kReshape, 0, 0, false, shape}; }
};

struct CnnTrainOptions;

class SmallCnn {
 public:
  // kInvalidArgument when a layer does not fit the shape it receives (a kernel larger than the
  // image, a reshape of another size, a non-positive size). The parameters start at zero; call
  // Initialize() before training.
  static Result<SmallCnn> Make(CnnShape input, const std::vector<CnnLayerSpec>& layers);

  const CnnShape& input_shape() const { return input_; }
  const CnnShape& output_shape() const { return output_; }
  long parameter_count() const { return long(params_.size()); }
  const Eigen::VectorXd& parameters() const { return params_; }
  // kInvalidArgument for a vector of another size or holding a non-finite value; unchanged then.
  Status SetParameters(const Eigen::VectorXd& params);

  // He-uniform weights (±sqrt(6/fan_in) before a ReLU, ±sqrt(3/fan_in) before a linear output) and
  // zero biases, drawn from a 64-bit Mersenne twister without std distributions, so that the same
  // seed gives the same bits on every standard library.
  void Initialize(uint64_t seed);

  // One output column per input column, computed kForwardBlock columns at a time. Precondition:
  // x.rows() == input_shape().size().
  Eigen::MatrixXd Forward(const Eigen::MatrixXd& x) const;
  static constexpr long kForwardBlock = 64;

  // The mean squared error over every output value of every sample, mean((f(x) - target)^2), and
  // its gradient with respect to parameters() in *gradient (resized). Preconditions: x as for
  // Forward, target.rows() == output_shape().size(), target.cols() == x.cols() > 0.
  double MseGradient(const Eigen::MatrixXd& x, const Eigen::MatrixXd& target, Eigen::VectorXd* gradient) const;

 private:
  struct Layer {
    CnnLayerSpec::Type type;
    bool relu;
    int kernel;
    CnnShape in, out;
    long w_offset = 0, w_rows = 0, w_cols = 0, b_offset = 0, b_size = 0;
  };
  struct Trace;  // buffers of a forward and backward pass
  friend double TrainCnnMse(SmallCnn*, const Eigen::MatrixXd&, const Eigen::MatrixXd&, const CnnTrainOptions&);

  SmallCnn() = default;
  // Returns the network's output, which lives in *trace (or is x for a network without layers).
  const Eigen::MatrixXd& Run(const Eigen::MatrixXd& x, Trace* trace) const;
  double MseGradient(const Eigen::MatrixXd& x, const Eigen::MatrixXd& target, Eigen::VectorXd* gradient,
                     Trace* trace) const;

  CnnShape input_, output_;
  std::vector<Layer> layers_;
  Eigen::VectorXd params_;
};

struct CnnTrainOptions {
  int epochs = 100;
  int batch_size = 32;
  double learning_rate = 1e-3;  // Adam step size; β1 = 0.9, β2 = 0.999, ε = 1e-8
  uint64_t seed = 1;            // for the order of the samples in each epoch
};

// Trains `net` from its current parameters on the MSE between net(x) and target, one column per
// sample, by minibatch Adam, reshuffling the samples every epoch. Deterministic in the options'
// seed. Returns the MSE over all of x after training, or infinity when the parameters overflowed
// (a learning rate far too large); the net then keeps its last finite parameters. Preconditions as
// for MseGradient; epochs >= 0, batch_size >= 1.
double TrainCnnMse(SmallCnn* net, const Eigen::MatrixXd& x, const Eigen::MatrixXd& target,
                   const CnnTrainOptions& options);

}  // namespace rmx::learn
