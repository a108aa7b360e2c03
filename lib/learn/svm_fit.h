// One-vs-rest C-SVMs of the object-svm learner, trained by OpenCV's cv::ml::SVM (C_SVC) on kernel
// inputs (svm_kernel.h). OpenCV never sees the inputs: its samples are row indices and a custom
// kernel computes K between the rows they name, so inputs with imputed or absent features train as
// they are and each support vector is known by its row.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/status.h"
#include "learn/svm_kernel.h"

namespace rmx::learn {

// f(x) = Σ_i alpha_i K(x_{rows_i}, x) − rho; f > 0 means "the class". alpha_i > 0 for rows of the class.
struct BinarySvm {
  std::vector<long> rows;  // support vectors: columns of the training inputs
  Eigen::VectorXd alpha;
  double rho = 0;
};

// For each class 0..classes-1, the SVM that separates the columns of x labelled with it (label[i])
// from the rest. A class with every column gets the constant f ≡ 0, one with no column f ≡ −∞
// (rho = +∞: never the answer). kInternal when
// OpenCV fails. Precondition: label.size() == x.size(), labels in [0, classes).
// Up to max_precomputed rows the Gram matrix is computed once (as floats) and shared by the
// one-vs-rest problems; above it each value is computed when OpenCV asks for it.
inline constexpr long kMaxPrecomputedRows = 4000;  // 64 MB of floats
Result<std::vector<BinarySvm>> FitOneVsRest(const KernelInputs& x, const std::vector<int>& label, int classes,
                                            const KernelSpec& kernel, double c,
                                            long max_precomputed = kMaxPrecomputedRows);

// f for column j of y under an SVM fitted on x.
double DecisionValue(const BinarySvm& svm, const KernelSpec& kernel, const KernelInputs& x, const KernelInputs& y,
                     long j);

// γ₀ = 1 / the median squared distance between the means of up to 2000 pairs of columns (absent
// features left out), the usual scale of an RBF; 1 / d when every pair is at distance 0.
double MedianHeuristicGamma(const KernelInputs& x, uint64_t seed);

// The γ of `grid` whose one-vs-rest classifiers predict `folds`-fold stratified cross-validation
// held-out columns best (argmax of f, accuracy; ties to the earlier γ). kFailedPrecondition when
// fewer than `folds` columns per class on average (too little to cross-validate); kInternal when
// OpenCV fails.
Result<double> SelectGammaByCrossValidation(const KernelInputs& x, const std::vector<int>& label, int classes,
                                            SvmKernel type, double c, const std::vector<double>& grid, int folds,
                                            uint64_t seed);

}  // namespace rmx::learn
