#include "learn/small_cnn.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <string>

namespace rmx::learn {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using Type = CnnLayerSpec::Type;

namespace {

// A uniform double in [0, 1) from the top 53 bits: std::uniform_real_distribution is
// implementation-defined, this is not.
double Uniform01(std::mt19937_64& rng) { return double(rng() >> 11) * 0x1.0p-53; }

// Patches of a k×k valid convolution over `s`-shaped samples (the columns of x):
//   P((dy*k + dx)*C + c, n*Ho*Wo + oy*Wo + ox) = x(((oy+dy)*W + ox+dx)*C + c, n)
// With channels fastest, the k cells of one patch row are one contiguous run of k·C values.
void Im2Col(const MatrixXd& x, const CnnShape& s, int k, MatrixXd* patches) {
  const long ho = s.height - k + 1, wo = s.width - k + 1, c = s.channels, w = s.width;
  const long n = x.cols(), rows = long(k) * k * c;
  patches->resize(rows, n * ho * wo);
  for (long i = 0; i < n; i++) {
    const double* in = x.data() + i * x.rows();
    for (long oy = 0; oy < ho; oy++)
      for (long ox = 0; ox < wo; ox++) {
        double* out = patches->data() + (i * ho * wo + oy * wo + ox) * rows;
        for (long dy = 0; dy < k; dy++, out += k * c) std::copy_n(in + ((oy + dy) * w + ox) * c, k * c, out);
      }
  }
}

// The adjoint of Im2Col: scatters (adds) patches back into `s`-shaped samples.
void Col2Im(const MatrixXd& patches, const CnnShape& s, int k, long n, MatrixXd* x) {
  const long ho = s.height - k + 1, wo = s.width - k + 1, c = s.channels, w = s.width;
  const long rows = long(k) * k * c;
  x->setZero(s.size(), n);
  for (long i = 0; i < n; i++) {
    double* out = x->data() + i * x->rows();
    for (long oy = 0; oy < ho; oy++)
      for (long ox = 0; ox < wo; ox++) {
        const double* in = patches.data() + (i * ho * wo + oy * wo + ox) * rows;
        for (long dy = 0; dy < k; dy++, in += k * c) {
          double* row = out + ((oy + dy) * w + ox) * c;  // the k cells of one image row are contiguous
          for (long j = 0; j < k * c; j++) row[j] += in[j];
        }
      }
  }
}

// Views samples of `channels` channels as one column per (position, sample): the same memory.
Eigen::Map<const MatrixXd> ByChannel(const MatrixXd& m, int channels) {
  return Eigen::Map<const MatrixXd>(m.data(), channels, m.size() / channels);
}
Eigen::Map<MatrixXd> ByChannel(MatrixXd& m, int channels) {
  return Eigen::Map<MatrixXd>(m.data(), channels, m.size() / channels);
}

}  // namespace

// Buffers of one forward and backward pass, kept across the minibatches of a training run so that
// a step allocates nothing once the first has sized them.
struct SmallCnn::Trace {
  std::vector<MatrixXd> outputs;  // of each layer, after its ReLU (the next layer's input)
  std::vector<MatrixXd> patches;  // Im2Col of a conv layer's input
  MatrixXd scratch, grad, grad_prev;
};

Result<SmallCnn> SmallCnn::Make(CnnShape input, const std::vector<CnnLayerSpec>& layers) {
  const auto bad = [](size_t i, const std::string& why) {
    return Status::InvalidArgument("network layer " + std::to_string(i) + ": " + why);
  };
  if (input.channels < 1 || input.height < 1 || input.width < 1)
    return Status::InvalidArgument("network input shape must be positive");
  SmallCnn net;
  net.input_ = input;
  CnnShape at = input;
  long offset = 0;
  for (size_t i = 0; i < layers.size(); i++) {
    const CnnLayerSpec& spec = layers[i];
    Layer l{spec.type, spec.relu, spec.kernel, at, at};
    switch (spec.type) {
      case Type::kConv:
      case Type::kDeconv: {
        if (spec.units < 1 || spec.kernel < 1) return bad(i, "needs positive channels and kernel");
        const int grow = spec.type == Type::kConv ? 1 - spec.kernel : spec.kernel - 1;
        l.out = {spec.units, at.height + grow, at.width + grow};
        if (l.out.height < 1 || l.out.width < 1) return bad(i, "kernel is larger than its input");
        // A deconvolution is the transpose of the convolution from its output shape to its input
        // shape, so its weights are that convolution's: in-channels × (k·k·out-channels).
        l.w_rows = spec.type == Type::kConv ? spec.units : at.channels;
        l.w_cols = long(spec.kernel) * spec.kernel * (spec.type == Type::kConv ? at.channels : spec.units);
        l.b_size = spec.units;
        break;
      }
      case Type::kDense:
        if (spec.units < 1) return bad(i, "needs positive units");
        l.out = {spec.units, 1, 1};
        l.w_rows = spec.units;
        l.w_cols = at.size();
        l.b_size = spec.units;
        break;
      case Type::kReshape:
        if (spec.shape.channels < 1 || spec.shape.height < 1 || spec.shape.width < 1 || spec.shape.size() != at.size())
          return bad(i, "reshape to a shape of another size");
        l.out = spec.shape;
        l.relu = false;
        break;
    }
    l.w_offset = offset;
    l.b_offset = offset + l.w_rows * l.w_cols;
    offset = l.b_offset + l.b_size;
    net.layers_.push_back(l);
    at = l.out;
  }
  net.output_ = at;
  net.params_ = VectorXd::Zero(offset);
  return net;
}

Status SmallCnn::SetParameters(const VectorXd& params) {
  if (params.size() != params_.size())
    return Status::InvalidArgument("network has " + std::to_string(params_.size()) + " parameters, got " +
                                   std::to_string(params.size()));
  if (!params.allFinite()) return Status::InvalidArgument("network parameters hold a non-finite value");
  params_ = params;
  return Status::Ok();
}

void SmallCnn::Initialize(uint64_t seed) {
  std::mt19937_64 rng(seed);
  params_.setZero();
  for (const Layer& l : layers_) {
    if (l.w_rows == 0) continue;
    // A deconvolution output sums over at most in-channels·k·k inputs.
    const double fan_in = l.type == Type::kDeconv ? double(l.in.channels) * l.kernel * l.kernel : double(l.w_cols);
    const double limit = std::sqrt((l.relu ? 6.0 : 3.0) / fan_in);
    for (long i = 0; i < l.w_rows * l.w_cols; i++) params_[l.w_offset + i] = limit * (2 * Uniform01(rng) - 1);
  }
}

const MatrixXd& SmallCnn::Run(const MatrixXd& x, Trace* t) const {
  assert(x.rows() == input_.size());
  const long n = x.cols();
  t->outputs.resize(layers_.size());
  t->patches.resize(layers_.size());
  for (size_t li = 0; li < layers_.size(); li++) {
    const Layer& l = layers_[li];
    const MatrixXd& a = li == 0 ? x : t->outputs[li - 1];
    MatrixXd& y = t->outputs[li];
    const Eigen::Map<const MatrixXd> w(params_.data() + l.w_offset, l.w_rows, l.w_cols);
    const Eigen::Map<const VectorXd> b(params_.data() + l.b_offset, l.b_size);
    switch (l.type) {
      case Type::kConv:
        Im2Col(a, l.in, l.kernel, &t->patches[li]);
        y.resize(l.out.size(), n);
        ByChannel(y, l.out.channels).noalias() = w * t->patches[li];
        ByChannel(y, l.out.channels).colwise() += b;
        break;
      case Type::kDeconv:
        t->scratch.noalias() = w.transpose() * ByChannel(a, l.in.channels);
        Col2Im(t->scratch, l.out, l.kernel, n, &y);
        ByChannel(y, l.out.channels).colwise() += b;
        break;
      case Type::kDense:
        y.noalias() = w * a;
        y.colwise() += b;
        break;
      case Type::kReshape:
        y = a;
        break;
    }
    if (l.relu) y.array() = y.array().max(0.0);
  }
  return layers_.empty() ? x : t->outputs.back();
}

MatrixXd SmallCnn::Forward(const MatrixXd& x) const {
  Trace t;
  if (x.cols() <= kForwardBlock) return Run(x, &t);
  // A wide batch goes through in blocks of columns: its layer outputs (18 MB for 2000 traversability
  // segments at C = 32) would leave the cache between one layer and the next. rmx-bench kernels:
  // blocks of 16 to 256 within 10 % of each other, 1.2-1.3x faster than the whole batch at once.
  MatrixXd out(output_.size(), x.cols()), block;
  for (long begin = 0; begin < x.cols(); begin += kForwardBlock) {
    const long size = std::min(kForwardBlock, x.cols() - begin);
    block = x.middleCols(begin, size);
    out.middleCols(begin, size) = Run(block, &t);
  }
  return out;
}

double SmallCnn::MseGradient(const MatrixXd& x, const MatrixXd& target, VectorXd* gradient) const {
  Trace t;
  return MseGradient(x, target, gradient, &t);
}

double SmallCnn::MseGradient(const MatrixXd& x, const MatrixXd& target, VectorXd* gradient, Trace* t) const {
  assert(target.rows() == output_.size() && target.cols() == x.cols() && x.cols() > 0);
  const MatrixXd& out = Run(x, t);
  const double count = double(target.size());
  MatrixXd& d = t->grad;  // dL/d(output of the current layer)
  d = out - target;
  const double mse = d.squaredNorm() / count;
  d *= 2.0 / count;
  gradient->setZero(params_.size());
  const long n = x.cols();
  for (size_t li = layers_.size(); li-- > 0;) {
    const Layer& l = layers_[li];
    if (l.relu) d.array() *= (t->outputs[li].array() > 0).cast<double>();
    const Eigen::Map<const MatrixXd> w(params_.data() + l.w_offset, l.w_rows, l.w_cols);
    Eigen::Map<MatrixXd> dw(gradient->data() + l.w_offset, l.w_rows, l.w_cols);
    Eigen::Map<VectorXd> db(gradient->data() + l.b_offset, l.b_size);
    const MatrixXd& in = li == 0 ? x : t->outputs[li - 1];
    MatrixXd& d_in = t->grad_prev;  // dL/d(input of the layer)
    switch (l.type) {
      case Type::kConv: {
        const auto dz = ByChannel(d, l.out.channels);
        dw.noalias() = dz * t->patches[li].transpose();
        db = dz.rowwise().sum();
        if (li == 0) break;
        t->scratch.noalias() = w.transpose() * dz;
        Col2Im(t->scratch, l.in, l.kernel, n, &d_in);
        break;
      }
      case Type::kDeconv:
        Im2Col(d, l.out, l.kernel, &t->scratch);
        dw.noalias() = ByChannel(in, l.in.channels) * t->scratch.transpose();
        db = ByChannel(d, l.out.channels).rowwise().sum();
        if (li == 0) break;
        d_in.resize(l.in.size(), n);
        ByChannel(d_in, l.in.channels).noalias() = w * t->scratch;
        break;
      case Type::kDense:
        dw.noalias() = d * in.transpose();
        db = d.rowwise().sum();
        if (li == 0) break;
        d_in.noalias() = w.transpose() * d;
        break;
      case Type::kReshape:
        d_in = d;  // same memory layout, same gradient
        break;
    }
    d.swap(d_in);
  }
  return mse;
}

double TrainCnnMse(SmallCnn* net, const MatrixXd& x, const MatrixXd& target, const CnnTrainOptions& options) {
  assert(options.epochs >= 0 && options.batch_size >= 1 && x.cols() > 0);
  constexpr double kBeta1 = 0.9, kBeta2 = 0.999, kEpsilon = 1e-8;
  const long n = x.cols();
  const long batch = std::min<long>(options.batch_size, n);
  std::mt19937_64 rng(options.seed);
  std::vector<long> order(static_cast<size_t>(n));
  std::iota(order.begin(), order.end(), 0L);
  VectorXd params = net->parameters();
  VectorXd m = VectorXd::Zero(params.size()), v = VectorXd::Zero(params.size()), g;
  MatrixXd xb(x.rows(), batch), tb(target.rows(), batch);
  SmallCnn::Trace trace;
  long step = 0;
  for (int epoch = 0; epoch < options.epochs; epoch++) {
    // Fisher–Yates with the raw generator: std::shuffle's use of it is implementation-defined.
    for (long i = n - 1; i > 0; i--) std::swap(order[size_t(i)], order[size_t(rng() % uint64_t(i + 1))]);
    for (long begin = 0; begin < n; begin += batch) {
      const long size = std::min(batch, n - begin);
      xb.resize(x.rows(), size);
      tb.resize(target.rows(), size);
      for (long j = 0; j < size; j++) {
        xb.col(j) = x.col(order[size_t(begin + j)]);
        tb.col(j) = target.col(order[size_t(begin + j)]);
      }
      net->MseGradient(xb, tb, &g, &trace);
      step++;
      m = kBeta1 * m + (1 - kBeta1) * g;
      v = kBeta2 * v + (1 - kBeta2) * g.cwiseAbs2();
      const double correction1 = 1 - std::pow(kBeta1, double(step)), correction2 = 1 - std::pow(kBeta2, double(step));
      params.array() -= options.learning_rate * (m.array() / correction1) /
                        ((v.array() / correction2).sqrt() + kEpsilon);
      // Refused only when the parameters overflowed: the net keeps the last finite ones.
      if (!net->SetParameters(params).ok()) return INFINITY;
    }
  }
  return (net->Forward(x) - target).squaredNorm() / double(target.size());
}

}  // namespace rmx::learn
