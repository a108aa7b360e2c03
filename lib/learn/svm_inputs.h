// Turning the object-svm learner's instances (input space, NaN = missing) into kernel inputs
// (svm_kernel.h): memberships read through the temperature transform, and every missing value of a
// training row imputed, so that each feature is present in all training rows or absent in all and
// the training Gram matrix is positive semi-definite.
//
// Imputation (in kernel space), for row i of class c missing feature k:
//   - N(μ_ck, σ²_k) when some training row of class c has feature k: the class's mean, with the
//     pooled within-class variance of k (a transferred instance that lacks the receiver's laser
//     features takes them from the receiver's own instances of the same object);
//   - N(μ_k, τ²_k) otherwise: the mean and variance of k over all rows that have it.
//   A feature no training row has is absent everywhere.
// An input to predict takes N(μ_k, τ²_k) for a missing feature (its class is unknown).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "learn/svm_kernel.h"

namespace rmx::learn {

// Per feature, the population of the training rows in kernel space: mean NaN = absent everywhere.
struct FeatureFill {
  Eigen::VectorXd mean;
  Eigen::VectorXd var;
};

struct TrainingInputs {
  KernelInputs x;    // one column per row of `rows`
  FeatureFill fill;  // for inputs to predict
};

// rows: n × d, NaN = missing; labels: n class names; temperature as in MembershipTransform.
TrainingInputs BuildTrainingInputs(const Eigen::MatrixXd& rows, const std::vector<std::string>& labels,
                                   double temperature);

// One input to predict (d values, NaN = missing), as a single-column KernelInputs.
KernelInputs PredictionInput(const Eigen::VectorXd& x, const FeatureFill& fill, double temperature);

}  // namespace rmx::learn
