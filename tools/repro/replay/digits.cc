// More than the paper's toy: the 5000 handwritten digits of opencv-doc's digits.png (20x20 pixels,
// 500 per class, five rows of 100 per class), as PCA feature vectors; the target robot has seen the
// digits 0-4, the source robot 5-9, and both are tested on held-out digits of all ten classes.
#include <Eigen/Eigenvalues>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "learn/mlp.h"
#include "repro.h"

namespace rmx::repro {
namespace {

constexpr int kWidth = 2000, kHeight = 1000, kCell = 20, kPerClass = 500, kTrainPerClass = 400;
constexpr int kComponents = 16;
constexpr uint64_t kSplitSeed = 2024;  // the train/test split is the same for every seed

// The image's grey levels, row 0 at the top. The build links no image codec (OpenCV's core and
// ml only), so gnuplot, which the tool needs for its plots anyway, decodes the PNG (libgd) into a
// text table "x y value" with y = 0 at the bottom.
Result<Eigen::MatrixXd> LoadPng(const std::string& png, const std::string& workdir) {
  if (!std::filesystem::exists(png))
    return Status::NotFound(png + " is missing (apt-get install opencv-doc; scripts/install-deps.sh lists it)");
  const std::string table = workdir + "/digits.txt";
  RMX_RETURN_IF_ERROR(Shell("gnuplot -e \"set table '" + table + "'; plot '" + png +
                            "' binary filetype=png using 3 with image\" 2>/dev/null"));
  std::ifstream in(table);
  Eigen::MatrixXd img = Eigen::MatrixXd::Constant(kHeight, kWidth, -1);
  std::string line;
  long n = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream is(line);
    long x, y;
    double v;
    if (!(is >> x >> y >> v)) continue;
    if (x < 0 || x >= kWidth || y < 0 || y >= kHeight) return Status::Corrupt(png + ": pixel outside 2000x1000");
    img(kHeight - 1 - y, x) = v / 255.0;
    n++;
  }
  if (n != long(kWidth) * kHeight || (img.array() < 0).any())
    return Status::Corrupt(png + ": expected a 2000x1000 grey image, gnuplot gave " + std::to_string(n) + " pixels");
  return img;
}

struct Split {
  Eigen::MatrixXd train, test;  // 400 pixels per row
  std::vector<std::string> train_labels, test_labels;
};

Split Digits(const Eigen::MatrixXd& img) {
  Split s;
  s.train.resize(10 * kTrainPerClass, kCell * kCell);
  s.test.resize(10 * (kPerClass - kTrainPerClass), kCell * kCell);
  learn::Rng rng(kSplitSeed);
  long tr = 0, te = 0;
  for (int digit = 0; digit < 10; digit++) {
    const std::vector<long> order = learn::Permutation(kPerClass, rng);
    for (int k = 0; k < kPerClass; k++) {
      const long i = order[size_t(k)];  // the i-th digit of this class: row 5*digit + i/100, column i%100
      const long row = (5 * digit + i / 100) * kCell, col = (i % 100) * kCell;
      Eigen::MatrixXd cell = img.block(row, col, kCell, kCell).transpose();  // row-major pixels
      const Eigen::Map<Eigen::RowVectorXd> pixels(cell.data(), kCell * kCell);
      if (k < kTrainPerClass) {
        s.train.row(tr++) = pixels;
        s.train_labels.push_back(std::to_string(digit));
      } else {
        s.test.row(te++) = pixels;
        s.test_labels.push_back(std::to_string(digit));
      }
    }
  }
  return s;
}

core::Dataset Rows(const Eigen::MatrixXd& x, const std::vector<std::string>& labels, const std::vector<std::string>& f,
                   const std::vector<std::string>& only) {
  core::Dataset d;
  d.features = f;
  std::vector<long> keep;
  for (long i = 0; i < x.rows(); i++)
    if (only.empty() || std::find(only.begin(), only.end(), labels[size_t(i)]) != only.end()) keep.push_back(i);
  d.x.resize(long(keep.size()), x.cols());
  for (size_t i = 0; i < keep.size(); i++) {
    d.x.row(long(i)) = x.row(keep[i]);
    d.labels.push_back(labels[size_t(keep[i])]);
  }
  return d;
}

}  // namespace

DigitsOutcome RunDigits(const Settings& settings) {
  DigitsOutcome o;
  std::error_code ec;
  std::filesystem::create_directories(settings.workdir, ec);
  auto img = LoadPng(settings.digits_png, settings.workdir);
  if (!img.ok()) {
    o.status = img.status();
    return o;
  }
  const Split s = Digits(*img);

  // PCA on the training digits of both robots: the robots are homogeneous, so they run the same
  // feature extractor, calibrated once. The projections are divided by the first component's
  // standard deviation, so the features are O(1) like the paper's RGB and its ε, δ apply.
  const Eigen::RowVectorXd mean = s.train.colwise().mean();
  const Eigen::MatrixXd c = s.train.rowwise() - mean;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(c.transpose() * c / double(c.rows()));
  const Eigen::MatrixXd axes = eig.eigenvectors().rightCols(kComponents).rowwise().reverse();
  const double scale = 1.0 / std::sqrt(eig.eigenvalues()[eig.eigenvalues().size() - 1]);
  const Eigen::MatrixXd train = (c * axes) * scale, test = ((s.test.rowwise() - mean) * axes) * scale;
  std::vector<std::string> features;
  for (int k = 1; k <= kComponents; k++) features.push_back("pc" + std::to_string(k));
  double explained = 0;
  for (int k = 0; k < kComponents; k++) explained += eig.eigenvalues()[eig.eigenvalues().size() - 1 - k];
  explained /= eig.eigenvalues().sum();

  o.target_classes = {"0", "1", "2", "3", "4"};
  o.source_classes = {"5", "6", "7", "8", "9"};
  o.features = "20x20 grey levels / 255, projected on the " + std::to_string(kComponents) +
               " leading principal components of the 4000 training digits (" + Fixed(100 * explained, 0) +
               "% of the variance), divided by the first component's sd";
  o.train_per_robot = 5 * kTrainPerClass;
  o.test_rows = test.rows();
  // The same learner as on the terrain: the paper's sizes (inputs 16 instead of 3) and settings.
  const Json options = {{"epochs", settings.epochs}};
  o.options = options.dump();

  for (int seed = 1; seed <= settings.digit_seeds; seed++) {
    PairSpec spec;
    spec.label = "digits seed " + std::to_string(seed);
    spec.learner = "digits";
    spec.domain = "digits.pca";
    spec.dims = features;
    spec.options = options;
    spec.target_seed = uint64_t(seed) * 1000 + 1;
    spec.source_seed = uint64_t(seed) * 1000 + 2;
    spec.target_data = Rows(train, s.train_labels, features, o.target_classes);
    spec.source_data = Rows(train, s.train_labels, features, o.source_classes);
    spec.test = Rows(test, s.test_labels, features, {});
    auto r = RunPair(settings, spec, settings.workdir + "/digits-" + std::to_string(seed));
    if (!r.ok()) {
      o.status = r.status();
      return o;
    }
    std::vector<double> recall(10, 0.0), support(10, 0.0);
    for (long i = 0; i < spec.test.size(); i++) {
      const int d = std::stoi(spec.test.labels[size_t(i)]);
      support[size_t(d)]++;
      recall[size_t(d)] += r->merged_predictions[size_t(i)] == spec.test.labels[size_t(i)];
    }
    for (int d = 0; d < 10; d++) recall[size_t(d)] /= support[size_t(d)];
    o.per_class_after.push_back(recall);
    auto joint = JointAccuracy(spec);
    if (!joint.ok()) {
      o.status = joint.status();
      return o;
    }
    o.joint.push_back(*joint);
    char line[512];
    std::snprintf(line, sizeof line, "%s: before %.3f after %.3f (replica %.3f -> %.3f), naive %.3f, joint %.3f",
                  spec.label.c_str(), r->before, r->after, r->replica_before, r->replica_after, r->naive, *joint);
    if (settings.progress) settings.progress->Print(line);
    else std::fprintf(stderr, "%s\n", line);
    o.runs.push_back(std::move(r).value());
  }
  return o;
}

}  // namespace rmx::repro
