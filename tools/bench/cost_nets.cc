#include "bench/cost_nets.h"

#include <cmath>
#include <functional>
#include <string>
#include <tuple>
#include <vector>

#include "core/cbor.h"
#include "learn/small_cnn.h"
#include "learn/traversability_learner.h"

namespace rmx::bench {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using learn::CnnLayerSpec;
using learn::CnnShape;

constexpr int kSide = 8, kKernel = 3, kInner = kSide - 2 * (kKernel - 1);  // 8×8 in, 4×4 after two convolutions

struct Arch {
  int channels = 0, hidden = 0, bottleneck = 0;
};

struct Decoded {
  Arch arch;
  CostNetScales s;
  VectorXd regressor, autoencoder;  // SmallCnn parameter vectors
};

Result<Decoded> Decode(const core::Bytes& payload) {
  RMX_ASSIGN_OR_RETURN(core::Json j, core::FromCbor(payload));
  RMX_ASSIGN_OR_RETURN(const core::Json* own, core::Field(j, "own"));
  if (own->is_null()) return Status::Corrupt("the snapshot has no own cost model");
  Decoded d;
  RMX_ASSIGN_OR_RETURN(int64_t c, core::IntField(*own, "channels"));
  RMX_ASSIGN_OR_RETURN(int64_t h, core::IntField(*own, "hidden"));
  RMX_ASSIGN_OR_RETURN(int64_t b, core::IntField(*own, "bottleneck"));
  d.arch = {int(c), int(h), int(b)};
  RMX_ASSIGN_OR_RETURN(d.s.scale, core::NumberField(*own, "scale"));
  RMX_ASSIGN_OR_RETURN(d.s.cost_mean, core::NumberField(*own, "cost_mean"));
  RMX_ASSIGN_OR_RETURN(d.s.cost_std, core::NumberField(*own, "cost_std"));
  RMX_ASSIGN_OR_RETURN(const core::Json* r, core::Field(*own, "regressor"));
  RMX_ASSIGN_OR_RETURN(d.regressor, core::ReadVector(*r, "regressor"));
  RMX_ASSIGN_OR_RETURN(const core::Json* a, core::Field(*own, "autoencoder"));
  RMX_ASSIGN_OR_RETURN(d.autoencoder, core::ReadVector(*a, "autoencoder"));
  return d;
}

// SmallCnn's parameters, layer by layer: a w_rows × w_cols weight matrix (column-major) and a bias.
class Params {
 public:
  explicit Params(const VectorXd& p) : p_(p) {}
  // Takes the next layer's weights and its `biases` biases.
  void Next(long rows, long cols, long biases) {
    w_ = offset_;
    rows_ = rows;
    b_ = offset_ + rows * cols;
    offset_ = b_ + biases;
  }
  float W(long r, long c) const { return float(p_[w_ + r + c * rows_]); }
  float B(long i) const { return float(p_[b_ + i]); }
  long used() const { return offset_; }

 private:
  const VectorXd& p_;
  long offset_ = 0, w_ = 0, b_ = 0, rows_ = 0;
};

cv::Mat Blob4(int a, int b, int c, int d) {
  const int sz[] = {a, b, c, d};
  return cv::Mat(4, sz, CV_32F);
}

void Add(cv::dnn::Net& net, const std::string& name, const std::string& type, cv::dnn::LayerParams lp, bool relu) {
  lp.name = name;
  lp.type = type;
  net.addLayerToPrev(name, type, lp);
  if (relu) {
    cv::dnn::LayerParams r;
    r.name = name + "_relu";
    r.type = "ReLU";
    net.addLayerToPrev(r.name, r.type, r);
  }
}

cv::Mat Bias(const Params& p, int n, const std::function<long(long)>& from = nullptr) {
  cv::Mat b(1, n, CV_32F);
  for (int i = 0; i < n; i++) b.at<float>(0, i) = p.B(from ? from(i) : i);
  return b;
}

// A k×k valid convolution or its transpose, in → out channels. SmallCnn keeps W(r, (dy·k + dx)·S + s)
// with samples channel-fastest, OpenCV (Caffe) [R, S, k, k] on NCHW blobs, where R × S is out × in
// for a convolution and in × out for a deconvolution (scattered by col2im in both).
void AddConvolution(cv::dnn::Net& net, const std::string& name, Params& p, int in, int out, bool relu, bool deconv) {
  const int rows = deconv ? in : out, second = deconv ? out : in;
  p.Next(rows, long(kKernel) * kKernel * second, out);
  cv::Mat w = Blob4(rows, second, kKernel, kKernel);
  float* wp = w.ptr<float>();
  for (int r = 0; r < rows; r++)
    for (int c = 0; c < second; c++)
      for (int dy = 0; dy < kKernel; dy++)
        for (int dx = 0; dx < kKernel; dx++)
          wp[((r * second + c) * kKernel + dy) * kKernel + dx] = p.W(r, (dy * kKernel + dx) * second + c);
  cv::dnn::LayerParams lp;
  lp.set("kernel_size", kKernel);
  lp.set("num_output", out);
  lp.set("bias_term", true);
  lp.blobs = {w, Bias(p, out)};
  Add(net, name, deconv ? "Deconvolution" : "Convolution", lp, relu);
}

// A dense layer on a (c, side, side) sample. SmallCnn flattens channel-fastest, (y·side + x)·c + ch;
// OpenCV channel-major, ch·side² + y·side + x. `out_shape` > 0: the output is reshaped to
// (out_channels, side_out, side_out) next, so its rows are re-ordered the same way.
void AddDense(cv::dnn::Net& net, const std::string& name, Params& p, CnnShape in, int out, bool relu,
              CnnShape out_shape = {0, 1, 1}) {
  const long n_in = in.size();
  p.Next(out, n_in, out);
  const auto ours_of = [](const CnnShape& s, long cv_index) {  // OpenCV's flat index -> SmallCnn's
    const long hw = long(s.height) * s.width, ch = cv_index / hw, y = (cv_index % hw) / s.width, x = cv_index % s.width;
    return (y * s.width + x) * s.channels + ch;
  };
  const auto row_of = [&](long i) { return out_shape.channels > 0 ? ours_of(out_shape, i) : i; };
  cv::Mat w(out, int(n_in), CV_32F);
  for (int o = 0; o < out; o++)
    for (long i = 0; i < n_in; i++) w.at<float>(o, int(i)) = p.W(row_of(o), ours_of(in, i));
  cv::dnn::LayerParams lp;
  lp.set("num_output", out);
  lp.set("bias_term", true);
  lp.set("axis", 1);
  lp.blobs = {w, Bias(p, out, row_of)};
  Add(net, name, "InnerProduct", lp, relu);
}

MatrixXd Normalise(const CostNetScales& s, const MatrixXd& t) {
  MatrixXd x = t.rowwise() - t.colwise().mean();
  return x / s.scale;
}

void Finish(const CostNetScales& s, const MatrixXd& x, const MatrixXd& r, const MatrixXd& g, VectorXd* cost,
            VectorXd* a) {
  *cost = (s.cost_mean + s.cost_std * r.row(0).array()).matrix().transpose();
  *a = (s.scale * (x - g).colwise().norm().array())
           .max(learn::TraversabilityLearner::kMinError)
           .log()
           .matrix()
           .transpose();
}

}  // namespace

Result<OpenCvCostNets> OpenCvCostNetsFromPayload(const core::Bytes& payload) {
  RMX_ASSIGN_OR_RETURN(Decoded d, Decode(payload));
  // Params reads without bounds checks: the vectors must be as long as the learner's nets take.
  for (const auto& [layers, params, what] :
       {std::tuple{learn::TraversabilityRegressorLayers(d.arch.channels, d.arch.hidden), &d.regressor, "regressor"},
        std::tuple{learn::TraversabilityAutoencoderLayers(d.arch.channels, d.arch.bottleneck), &d.autoencoder,
                   "autoencoder"}}) {
    RMX_ASSIGN_OR_RETURN(learn::SmallCnn net, learn::SmallCnn::Make({1, kSide, kSide}, layers));
    if (net.parameter_count() != params->size())
      return Status::Corrupt(std::string(what) + " holds " + std::to_string(params->size()) + " parameters, not " +
                             std::to_string(net.parameter_count()));
  }
  const int c = d.arch.channels;
  const CnnShape code{2 * c, kInner, kInner};
  OpenCvCostNets n;
  n.s = d.s;
  {
    Params p(d.regressor);
    AddConvolution(n.regressor, "conv1", p, 1, c, true, false);
    AddConvolution(n.regressor, "conv2", p, c, 2 * c, true, false);
    AddDense(n.regressor, "dense1", p, code, d.arch.hidden, true);
    AddDense(n.regressor, "dense2", p, {d.arch.hidden, 1, 1}, 1, false);
    if (p.used() != d.regressor.size()) return Status::Internal("regressor: parameters left over");
  }
  {
    Params p(d.autoencoder);
    AddConvolution(n.autoencoder, "conv1", p, 1, c, true, false);
    AddConvolution(n.autoencoder, "conv2", p, c, 2 * c, true, false);
    AddDense(n.autoencoder, "dense1", p, code, d.arch.bottleneck, true);
    AddDense(n.autoencoder, "dense2", p, {d.arch.bottleneck, 1, 1}, int(code.size()), true, code);
    cv::dnn::LayerParams reshape;
    const int dims[] = {-1, code.channels, code.height, code.width};
    reshape.set("dim", cv::dnn::DictValue::arrayInt(dims, 4));
    Add(n.autoencoder, "reshape", "Reshape", reshape, false);
    AddConvolution(n.autoencoder, "deconv1", p, 2 * c, c, true, true);
    AddConvolution(n.autoencoder, "deconv2", p, c, 1, false, true);
    if (p.used() != d.autoencoder.size()) return Status::Internal("autoencoder: parameters left over");
  }
  for (cv::dnn::Net* net : {&n.regressor, &n.autoencoder}) {
    net->setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
    net->setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  }
  return n;
}

void Assess(OpenCvCostNets& nets, const MatrixXd& t, VectorXd* cost, VectorXd* a) {
  const MatrixXd x = Normalise(nets.s, t);
  const int n = int(x.cols());
  cv::Mat in = Blob4(n, 1, kSide, kSide);
  float* ip = in.ptr<float>();
  for (long i = 0; i < x.size(); i++) ip[i] = float(x.data()[i]);  // column i: its 64 cells, row-major
  nets.regressor.setInput(in);
  const cv::Mat r = nets.regressor.forward();
  nets.autoencoder.setInput(in);
  const cv::Mat g = nets.autoencoder.forward();
  MatrixXd rm(1, n), gm(x.rows(), n);
  for (int i = 0; i < n; i++) rm(0, i) = r.ptr<float>()[i];
  const float* gp = g.ptr<float>();
  for (long i = 0; i < gm.size(); i++) gm.data()[i] = gp[i];
  Finish(nets.s, x, rm, gm, cost, a);
}

}  // namespace rmx::bench
