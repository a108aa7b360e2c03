// The state of an object-svm learner (object_svm_learner.h), shared by the learner and its payload
// codec (object_svm_codec.h).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "core/model.h"
#include "learn/svm_inputs.h"
#include "learn/svm_kernel.h"

namespace rmx::learn {

struct ObjectSvmState {
  // One binary SVM: f(x) = Σ α_i K(sv_i, x) − ρ, f > 0 for the class (svm_kernel.h for K).
  struct Classifier {
    KernelSpec kernel;
    double temperature = 0;  // the inputs' membership transform (svm_kernel.h); 0 = raw
    double rho = 0;
    Eigen::MatrixXd sv;           // d × k support vectors in input space, NaN = missing
    Eigen::MatrixXd imputed;      // d × k kernel-space mean of a missing value it was trained with; NaN = none
    Eigen::MatrixXd imputed_var;  // d × k its variance (> 0 where imputed, else 0)
    Eigen::VectorXd alpha;        // k; > 0 for support vectors of the class
    std::vector<std::string> sv_labels;  // k: the object class each support vector is an instance of
    FeatureFill fill;                    // d: what a missing feature of an input to predict takes
    std::optional<core::ModelSource> source;  // set: received in "transfer" mode and used as it is
    KernelInputs support;  // SupportInputs(), kept up to date by the learner (not in the payload)

    // The support vectors as kernel inputs: observed values transformed, imputed ones as imputed,
    // NaN = absent.
    KernelInputs SupportInputs() const;
  };
  // One peer learner's translated support vectors, kept as training instances ("transfer+learn").
  struct Transferred {
    core::ModelSource source;
    Eigen::MatrixXd x;  // n × d, rows = instances (as in a Dataset), NaN = missing
    std::vector<std::string> labels;
  };
  std::vector<std::string> classes;
  std::vector<Classifier> classifiers;  // parallel to classes
  std::vector<Transferred> transferred;
  long trained_instances = 0;  // instances the last fit rested on
  // What the classifiers of the last fit rest on, as the training guard chose it: "own",
  // "transferred", "own+transferred", or "" before any fit (object_svm_learner.h, Train()).
  std::string basis;
};

}  // namespace rmx::learn
