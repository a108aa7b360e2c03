// Classification figures: accuracy, per-class precision / recall / F1 and the confusion matrix;
// regression figures: MSE, MAE.
// Used by `rmxctl eval`, the merge guard and the reproduction reports.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace rmx::learn {

struct ClassFigures {
  std::string label;
  long support = 0;      // true instances of the class
  long predicted = 0;    // instances predicted as the class
  long true_positive = 0;
  double precision = 0;  // tp / predicted (0 when nothing was predicted as it)
  double recall = 0;     // tp / support (0 when the class has no instance)
  double f1 = 0;
};

struct ClassificationReport {
  long total = 0;
  long correct = 0;
  double accuracy = 0;
  double macro_precision = 0, macro_recall = 0, macro_f1 = 0;  // over classes with support > 0
  std::vector<ClassFigures> classes;   // true labels first (first-seen order), then predicted-only
  Eigen::MatrixXi confusion;           // rows = true class, cols = predicted class, in `classes` order
};

// `truth` and `predicted` have the same length; an empty prediction counts as wrong.
ClassificationReport Evaluate(const std::vector<std::string>& truth, const std::vector<std::string>& predicted);

struct RegressionReport {
  long total = 0;      // rows given
  long evaluated = 0;  // rows with a finite truth and a finite prediction
  long unlabelled = 0; // rows whose truth is NaN (no label): not counted
  long failed = 0;     // labelled rows the learner could not predict (NaN prediction): not counted
  double mse = 0;      // mean squared error over the evaluated rows (0 when none)
  double mae = 0;      // mean absolute error over the evaluated rows
};

// `truth` and `predicted` have the same length; NaN marks a missing truth or a failed prediction.
RegressionReport EvaluateRegression(const std::vector<double>& truth, const std::vector<double>& predicted);

}  // namespace rmx::learn
