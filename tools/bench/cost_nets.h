// The traversability learner's two nets — the cost regressor r and the autoencoder g of its own
// cost model — rebuilt from a snapshot's payload in OpenCV's dnn module with the same weights: the
// library beside the learner in `rmx-bench kernels`. The layers are the learner's
// (TraversabilityRegressorLayers, TraversabilityAutoencoderLayers); their weights are re-laid out here
// by hand, and the bench checks the copy against TraversabilityLearner::AssessOwn, so a drift shows
// as a failed run, not a figure.
#pragma once

#include <Eigen/Core>
#include <opencv2/dnn.hpp>

#include "core/model.h"
#include "core/status.h"

namespace rmx::bench {

struct CostNetScales {
  double scale = 1, cost_mean = 0, cost_std = 1;  // net inputs (t - mean t) / scale; r standardised
};

struct OpenCvCostNets {
  CostNetScales s;
  cv::dnn::Net regressor, autoencoder;  // float32, NCHW input of N × 1 × 8 × 8
};

// From a traversability learner's snapshot payload with an own model; kCorrupt otherwise.
Result<OpenCvCostNets> OpenCvCostNetsFromPayload(const core::Bytes& payload);

// r(t) (cost) and a(t) for every column of raw 64-cell segments, as the learner computes them.
void Assess(OpenCvCostNets& nets, const Eigen::MatrixXd& t, Eigen::VectorXd* cost, Eigen::VectorXd* a);

}  // namespace rmx::bench
