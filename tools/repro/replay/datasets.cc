// Real multi-class data for the replay merges: opencv-doc's handwritten digits (PCA features), and
// any table of numbers with a label column — opencv-doc's letter-recognition.data (26 letters, 16
// integer features, UCI's layout: label first), or a CSV in rmxctl's layout (a header naming the
// features and `label`). Each robot holds half of the classes.
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <sstream>

#include "core/csv_dataset.h"
#include "learn/mlp.h"
#include "repro.h"

namespace rmx::repro {
namespace {

constexpr int kDigitCell = 20, kDigitsPerClass = 500, kDigitComponents = 16;

// The 5000 digits of digits.png (2000x1000 grey, five rows of 100 per class), one row of 400 grey
// levels / 255 each.
Result<core::Dataset> DigitPixels(const std::string& png) {
  if (!std::filesystem::exists(png))
    return Status::NotFound(png + " is missing (apt-get install opencv-doc; scripts/install-deps.sh lists it)");
  const cv::Mat img = cv::imread(png, cv::IMREAD_GRAYSCALE);
  if (img.cols != 100 * kDigitCell || img.rows != 50 * kDigitCell)
    return Status::Corrupt(png + ": expected a 2000x1000 image of digits");
  core::Dataset d;
  for (int p = 0; p < kDigitCell * kDigitCell; p++) d.features.push_back("p" + std::to_string(p));
  d.x.resize(10 * kDigitsPerClass, kDigitCell * kDigitCell);
  long n = 0;
  for (int digit = 0; digit < 10; digit++)
    for (int i = 0; i < kDigitsPerClass; i++, n++) {
      const int row = (5 * digit + i / 100) * kDigitCell, col = (i % 100) * kDigitCell;
      for (int a = 0; a < kDigitCell; a++)
        for (int b = 0; b < kDigitCell; b++) d.x(n, a * kDigitCell + b) = img.at<uint8_t>(row + a, col + b) / 255.0;
      d.labels.push_back(std::to_string(digit));
    }
  return d;
}

// A headerless table: one row per line, cells split at commas (or white space), the label in column
// `label_column` (0-based; -1 = the last), every other cell a number.
Result<core::Dataset> PlainTable(const std::string& text, int label_column, const std::string& what) {
  core::Dataset d;
  std::istringstream in(text);
  std::string line;
  long line_no = 0;
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    line_no++;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream cells(line);
    std::vector<std::string> c;
    for (std::string cell; cells >> cell;) c.push_back(cell);
    const long at = label_column < 0 ? long(c.size()) - 1 : label_column;
    if (at < 0 || at >= long(c.size())) return Status::Corrupt(what + ":" + std::to_string(line_no) + ": no label column");
    std::vector<double> v;
    for (long k = 0; k < long(c.size()); k++) {
      if (k == at) continue;
      char* end = nullptr;
      v.push_back(std::strtod(c[size_t(k)].c_str(), &end));
      if (end == c[size_t(k)].c_str() || *end != '\0')
        return Status::Corrupt(what + ":" + std::to_string(line_no) + ": '" + c[size_t(k)] + "' is not a number");
    }
    if (!rows.empty() && v.size() != rows.front().size())
      return Status::Corrupt(what + ":" + std::to_string(line_no) + ": " + std::to_string(v.size()) + " features, not " +
                             std::to_string(rows.front().size()));
    rows.push_back(std::move(v));
    d.labels.push_back(c[size_t(at)]);
  }
  if (rows.empty()) return Status::Corrupt(what + ": no rows");
  d.x.resize(long(rows.size()), long(rows.front().size()));
  for (size_t i = 0; i < rows.size(); i++)
    for (size_t j = 0; j < rows[i].size(); j++) d.x(long(i), long(j)) = rows[i][j];
  for (size_t j = 0; j < rows.front().size(); j++) d.features.push_back("f" + std::to_string(j + 1));
  return d;
}

}  // namespace

Result<RealSet> LoadDigits(const std::string& png) {
  RMX_ASSIGN_OR_RETURN(core::Dataset pixels, DigitPixels(png));
  RealSet s;
  s.name = "digits";
  s.source = png;
  s.rows = pixels;
  s.pca_components = kDigitComponents;
  s.features = "20x20 grey levels / 255, projected on the " + std::to_string(kDigitComponents) +
               " leading principal components of each seed's training digits (both robots' feature extractor, "
               "calibrated once), divided by the first component's sd";
  return s;
}

Result<RealSet> LoadTable(const std::string& path, int label_column) {
  std::ifstream in(path);
  if (!in) return Status::NotFound(path + " cannot be read");
  std::stringstream buf;
  buf << in.rdbuf();
  const std::string text = buf.str();
  const std::string first = text.substr(0, text.find('\n'));
  RealSet s;
  s.source = path;
  s.name = std::filesystem::path(path).stem().string();
  if (first.find("label") != std::string::npos) {  // rmxctl's CSV: a header naming the columns
    RMX_ASSIGN_OR_RETURN(core::CsvDataset csv, core::ParseCsvDataset(text));
    if (!csv.errors.empty())
      return Status::Corrupt(path + ":" + std::to_string(csv.errors.front().line) + ": " + csv.errors.front().reason);
    s.rows = std::move(csv.data);
    s.rows.context_ids.clear();
  } else {
    RMX_ASSIGN_OR_RETURN(s.rows, PlainTable(text, label_column, path));
  }
  s.features = std::to_string(s.rows.features.size()) + " features as the file gives them (no scaling)";
  return s;
}

Result<SplitSet> SplitByClass(const RealSet& set, uint64_t seed, long max_per_class, double test_share) {
  std::map<std::string, std::vector<long>> by;
  for (long i = 0; i < set.rows.size(); i++)
    if (!set.rows.labels[size_t(i)].empty() && set.rows.x.row(i).allFinite()) by[set.rows.labels[size_t(i)]].push_back(i);
  if (by.size() < 2) return Status::InvalidArgument(set.name + ": fewer than two classes");
  SplitSet out;
  for (const auto& [label, rows] : by) out.classes.push_back(label);
  // Half of the classes each (sorted names; the target has the first half).
  const size_t half = out.classes.size() / 2;
  out.target_classes.assign(out.classes.begin(), out.classes.begin() + long(half));
  out.source_classes.assign(out.classes.begin() + long(half), out.classes.end());
  learn::Rng rng(seed * 7919 + 17);
  std::vector<long> target, source, test;
  for (const auto& [label, rows] : by) {
    const std::vector<long> order = learn::Permutation(long(rows.size()), rng);
    const long n_test = std::max<long>(1, long(test_share * double(rows.size())));
    const bool own = std::find(out.target_classes.begin(), out.target_classes.end(), label) != out.target_classes.end();
    for (long k = 0; k < long(rows.size()); k++) {
      const long i = rows[size_t(order[size_t(k)])];
      if (k < n_test) test.push_back(i);
      else if (max_per_class <= 0 || k - n_test < max_per_class) (own ? target : source).push_back(i);
    }
  }
  auto take = [&](const std::vector<long>& rows) {
    core::Dataset d;
    d.features = set.rows.features;
    d.x.resize(long(rows.size()), set.rows.x.cols());
    for (size_t i = 0; i < rows.size(); i++) {
      d.x.row(long(i)) = set.rows.x.row(rows[i]);
      d.labels.push_back(set.rows.labels[size_t(rows[i])]);
    }
    return d;
  };
  out.target = take(target), out.source = take(source), out.test = take(test);
  if (set.pca_components > 0) ProjectOnPca(set.pca_components, &out);
  return out;
}

// PCA on both robots' training rows: the robots are homogeneous, so they run the same feature
// extractor, calibrated once. The projections are divided by the first component's sd.
void ProjectOnPca(int components, SplitSet* s) {
  core::Dataset both = s->target;
  (void)both.Append(s->source);
  const Eigen::RowVectorXd mean = both.x.colwise().mean();
  const Eigen::MatrixXd c = both.x.rowwise() - mean;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(c.transpose() * c / double(c.rows()));
  const long k = std::min<long>(components, c.cols());
  const Eigen::MatrixXd axes = eig.eigenvectors().rightCols(k).rowwise().reverse();
  const double scale = 1.0 / std::sqrt(std::max(1e-12, eig.eigenvalues()[eig.eigenvalues().size() - 1]));
  std::vector<std::string> names;
  for (long j = 1; j <= k; j++) names.push_back("pc" + std::to_string(j));
  for (core::Dataset* d : {&s->target, &s->source, &s->test}) {
    d->x = ((d->x.rowwise() - mean) * axes) * scale;
    d->features = names;
  }
  double explained = 0;
  for (long j = 0; j < k; j++) explained += eig.eigenvalues()[eig.eigenvalues().size() - 1 - j];
  s->explained = explained / eig.eigenvalues().sum();
}

}  // namespace rmx::repro
