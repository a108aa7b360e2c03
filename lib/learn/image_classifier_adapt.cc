// Correcting an adopted model for this robot's camera, from its own unlabelled images: moment
// matching per feature, or CORAL (Sun, Feng & Saenko 2016, "Return of frustratingly easy domain
// adaptation"): the robot's features are whitened with their own covariance and recoloured with the
// trainer's, so that the trainer's classifiers see the distribution they were trained on.
#include <Eigen/Eigenvalues>
#include <cmath>

#include "learn/image_classifier_state.h"

namespace rmx::learn::image_classifier {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using State = ImageClassifierState;

constexpr double kRidge = 0.01;        // covariances get 1 % of their mean variance on the diagonal
constexpr double kMinScale = 1e-9;     // a feature that does not vary keeps scale 1

// C^p for a symmetric positive semi-definite C (with the ridge), p = ±1/2.
MatrixXd Power(const MatrixXd& c, double p) {
  const double ridge = kRidge * c.diagonal().mean() + 1e-12;
  const Eigen::SelfAdjointEigenSolver<MatrixXd> eig(c + ridge * MatrixXd::Identity(c.rows(), c.cols()));
  const VectorXd values = eig.eigenvalues().cwiseMax(ridge).array().pow(p);
  return eig.eigenvectors() * values.asDiagonal() * eig.eigenvectors().transpose();
}

}  // namespace

void DeriveCoral(State* s) {
  s->coral.resize(0, 0);
  const long d = s->mean.size();
  if (s->cov.rows() == d && s->own_cov.rows() == d && d > 0) s->coral = Power(s->cov, 0.5) * Power(s->own_cov, -0.5);
}

Status Calibrate(State* s, const MatrixXd& own, const std::string& camera) {
  if (own.rows() < 2) return Status::InvalidArgument("the correction needs at least two of this robot's images");
  if (own.cols() != s->mean.size())
    return Status::InvalidArgument("the images give " + std::to_string(own.cols()) + " features, the model " +
                                   std::to_string(s->mean.size()));
  s->own_mean = own.colwise().mean().transpose();
  const MatrixXd centred = own.rowwise() - s->own_mean.transpose();
  s->own_scale = centred.array().square().colwise().mean().sqrt().transpose();
  for (long j = 0; j < s->own_scale.size(); j++)
    if (!(s->own_scale[j] > kMinScale)) s->own_scale[j] = 1.0;
  s->own_cov = own.cols() <= kMaxCoralDims ? MatrixXd(centred.transpose() * centred / double(own.rows())) : MatrixXd();
  s->calibration_images = own.rows();
  s->calibrated_camera = camera;
  DeriveCoral(s);
  return Status::Ok();
}

Result<VectorXd> Standardise(const State& s, const std::vector<double>& f, Adapt adapt) {
  if (long(f.size()) != s.mean.size()) return Status::Internal("feature size changed");
  const VectorXd x = Eigen::Map<const VectorXd>(f.data(), long(f.size()));
  const bool calibrated = adapt != Adapt::kOff && s.own_mean.size() == x.size();
  if (!calibrated) return VectorXd((x - s.mean).array() / s.scale.array());
  if (adapt == Adapt::kCoral && s.coral.rows() == x.size()) {
    const VectorXd recoloured = s.mean + s.coral * (x - s.own_mean);
    return VectorXd((recoloured - s.mean).array() / s.scale.array());
  }
  return VectorXd((x - s.own_mean).array() / s.own_scale.array());
}

}  // namespace rmx::learn::image_classifier
