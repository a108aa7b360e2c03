#include "common/synthetic_model.h"

#include <Eigen/Core>
#include <random>

#include "core/cbor.h"

namespace rmx::tools {
namespace {

constexpr int kDims = 32;
constexpr int kComponents = 8;  // the property learner's maximum
// One property: 8 covariances of 32 x 32 doubles plus means and weights.
constexpr size_t kPropertyBytes = size_t(kComponents) * kDims * kDims * 8 + size_t(kComponents) * (kDims + 1) * 8;

}  // namespace

Result<core::Model> SyntheticPropertyModel(const SyntheticModelSpec& spec) {
  if (spec.target_bytes == 0) return Status::InvalidArgument("target size must be positive");
  const size_t n = std::max<size_t>(1, (spec.target_bytes + kPropertyBytes / 2) / kPropertyBytes);
  std::vector<std::string> inputs;
  for (int i = 0; i < kDims; i++) inputs.push_back("x" + std::to_string(i));
  std::mt19937_64 rng(spec.seed);
  std::uniform_real_distribution<double> u(0.5, 1.5);
  core::Json properties = core::Json::array();
  const Eigen::VectorXd weights = Eigen::VectorXd::Constant(kComponents, 1.0 / kComponents);
  for (size_t p = 0; p < n; p++) {
    Eigen::MatrixXd means(kDims, kComponents);
    for (long i = 0; i < means.size(); i++) means.data()[i] = u(rng);
    if (int(p) < spec.changed_properties) means(0, 0) += 0.25;
    core::Json covariances = core::Json::array();
    for (int c = 0; c < kComponents; c++) {
      // Diagonally dominant, symmetric: positive definite.
      Eigen::MatrixXd a(kDims, kDims);
      for (long i = 0; i < a.size(); i++) a.data()[i] = 0.01 * u(rng);
      Eigen::MatrixXd cov = (a + a.transpose()) * 0.5;
      cov.diagonal().array() += 1.0 + u(rng);
      covariances.push_back(core::BinaryMatrix(cov));
    }
    properties.push_back({{"name", "p" + std::to_string(p)},
                          {"count", 100},
                          {"weights", core::BinaryVector(weights)},
                          {"means", core::BinaryMatrix(means)},
                          {"covariances", std::move(covariances)}});
  }
  core::Model m;
  m.owner = spec.owner;
  m.learner = spec.learner;
  m.kind = "property";
  m.version = spec.version;
  m.schema = 1;
  m.feature_space = inputs;
  m.payload = core::ToCbor({{"inputs", inputs}, {"components", kComponents}, {"properties", std::move(properties)}});
  return m;
}

}  // namespace rmx::tools
