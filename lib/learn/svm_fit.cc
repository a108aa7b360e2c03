#include "learn/svm_fit.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <opencv2/core.hpp>
#include <opencv2/ml.hpp>
#include <random>
#include <string>

namespace rmx::learn {
namespace {

// SMO stops when the KKT violation is below kSolverEpsilon (libsvm's default is 1e-3; tighter, so that
// the decision values of a model are stable to ~1e-4) or after kSolverMaxIterations.
constexpr double kSolverEpsilon = 1e-5;
constexpr int kSolverMaxIterations = 1000000;

// OpenCV's samples are 1-column rows holding a row index; K is looked up or computed between the
// rows they name.
class IndexKernel final : public cv::ml::SVM::Kernel {
 public:
  IndexKernel(const KernelInputs& x, const KernelSpec& spec, const Eigen::MatrixXf* gram)
      : x_(x), spec_(spec), gram_(gram) {}
  int getType() const override { return cv::ml::SVM::CUSTOM; }
  void calc(int vcount, int n, const float* vecs, const float* another, float* results) override {
    const long j = long(another[0]);
    for (int i = 0; i < vcount; i++) {
      const long r = long(vecs[size_t(i) * size_t(n)]);
      results[i] = gram_ ? (*gram_)(r, j) : float(KernelValue(spec_, x_, r, x_, j));
    }
  }

 private:
  const KernelInputs& x_;
  KernelSpec spec_;
  const Eigen::MatrixXf* gram_;  // null: compute
};

}  // namespace

Result<std::vector<BinarySvm>> FitOneVsRest(const KernelInputs& x, const std::vector<int>& label, int classes,
                                            const KernelSpec& kernel, double c, long max_precomputed) {
  const long n = x.size();
  std::vector<BinarySvm> out(static_cast<size_t>(classes));
  cv::Mat samples(int(n), 1, CV_32F);
  for (long i = 0; i < n; i++) samples.at<float>(int(i)) = float(i);  // exact below 2^24 rows
  Eigen::MatrixXf gram;
  if (n <= max_precomputed) gram = GramMatrix(kernel, x).cast<float>();
  const Eigen::MatrixXf* shared = n <= max_precomputed ? &gram : nullptr;
  try {
    for (int cls = 0; cls < classes; cls++) {
      const long pos = std::count(label.begin(), label.end(), cls);
      if (pos == n) continue;  // nothing to separate: f ≡ 0
      if (pos == 0) {          // no instance: never the answer
        out[size_t(cls)].rho = INFINITY;
        continue;
      }
      cv::Mat y(int(n), 1, CV_32S);
      for (long i = 0; i < n; i++) y.at<int>(int(i)) = label[size_t(i)] == cls ? 1 : -1;
      cv::Ptr<cv::ml::SVM> svm = cv::ml::SVM::create();
      svm->setType(cv::ml::SVM::C_SVC);
      svm->setC(c);
      svm->setCustomKernel(cv::makePtr<IndexKernel>(x, kernel, shared));
      svm->setTermCriteria(cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, kSolverMaxIterations,
                                            kSolverEpsilon));
      if (!svm->train(samples, cv::ml::ROW_SAMPLE, y))
        return Status::Internal("SVM for class " + std::to_string(cls) + " did not train");
      const cv::Mat sv = svm->getSupportVectors();
      cv::Mat alpha, index;
      const double rho = svm->getDecisionFunction(0, alpha, index);
      // OpenCV sorts the labels: its f is positive for the smaller one, −1 = "rest"; ours is the
      // opposite, so α = −α', ρ = −ρ'.
      BinarySvm& b = out[size_t(cls)];
      b.rho = -rho;
      const int k = int(index.total());
      b.alpha.resize(k);
      for (int i = 0; i < k; i++) {
        b.rows.push_back(long(sv.at<float>(index.at<int>(i), 0)));
        b.alpha[i] = -alpha.at<double>(i);
      }
    }
  } catch (const cv::Exception& e) {
    return Status::Internal(std::string("OpenCV SVM: ") + e.what());
  }
  return out;
}

double DecisionValue(const BinarySvm& svm, const KernelSpec& kernel, const KernelInputs& x, const KernelInputs& y,
                     long j) {
  double f = -svm.rho;
  for (size_t i = 0; i < svm.rows.size(); i++) f += svm.alpha[long(i)] * KernelValue(kernel, x, svm.rows[i], y, j);
  return f;
}

double MedianHeuristicGamma(const KernelInputs& x, uint64_t seed) {
  const long n = x.size(), d = x.dims();
  std::vector<double> dist;
  if (n >= 2) {
    std::mt19937_64 rng(seed);
    std::uniform_int_distribution<long> pick(0, n - 1);
    const long pairs = std::min<long>(2000, n * (n - 1) / 2);
    for (long p = 0; p < pairs; p++) {
      long i = pick(rng), j = pick(rng);
      if (i == j) j = (j + 1) % n;
      double s = 0;
      for (long k = 0; k < d; k++) {
        const double t = x.mean(k, i) - x.mean(k, j);
        if (!std::isnan(t)) s += t * t;
      }
      dist.push_back(s);
    }
  }
  if (dist.empty()) return 1.0 / double(std::max<long>(d, 1));
  std::nth_element(dist.begin(), dist.begin() + long(dist.size() / 2), dist.end());
  const double m = dist[dist.size() / 2];
  return m > 0 ? 1.0 / m : 1.0 / double(std::max<long>(d, 1));
}

Result<double> SelectGammaByCrossValidation(const KernelInputs& x, const std::vector<int>& label, int classes,
                                            SvmKernel type, double c, const std::vector<double>& grid, int folds,
                                            uint64_t seed) {
  const long n = x.size();
  if (grid.empty() || folds < 2 || n < long(folds) * classes)
    return Status::FailedPrecondition("too few instances to cross-validate");
  // Stratified folds: each class's columns dealt round-robin after a seeded shuffle.
  std::vector<int> fold(static_cast<size_t>(n));
  std::vector<long> order(static_cast<size_t>(n));
  std::iota(order.begin(), order.end(), 0L);
  std::mt19937_64 rng(seed);
  std::shuffle(order.begin(), order.end(), rng);
  std::vector<int> next(size_t(classes), 0);
  for (long i : order) fold[size_t(i)] = next[size_t(label[size_t(i)])]++ % folds;
  double best_gamma = grid[0];
  long best_correct = -1;
  for (double gamma : grid) {
    const KernelSpec spec{type, gamma};
    long correct = 0;
    for (int f = 0; f < folds; f++) {
      std::vector<long> train, test;
      for (long i = 0; i < n; i++) (fold[size_t(i)] == f ? test : train).push_back(i);
      if (train.empty() || test.empty()) continue;
      const KernelInputs xt = x.Columns(train), xs = x.Columns(test);
      std::vector<int> lt;
      for (long i : train) lt.push_back(label[size_t(i)]);
      RMX_ASSIGN_OR_RETURN(std::vector<BinarySvm> svms, FitOneVsRest(xt, lt, classes, spec, c));
      for (long j = 0; j < xs.size(); j++) {
        int arg = 0;
        double top = -INFINITY;
        for (int cls = 0; cls < classes; cls++) {
          const double v = DecisionValue(svms[size_t(cls)], spec, xt, xs, j);
          if (v > top) top = v, arg = cls;
        }
        correct += arg == label[size_t(test[size_t(j)])];
      }
    }
    if (correct > best_correct) best_correct = correct, best_gamma = gamma;
  }
  return best_gamma;
}

}  // namespace rmx::learn
