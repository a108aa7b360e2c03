// rmx-images: writes the labelled image sets of the chained-learning reproduction (Potnis 2018), with
// no network, from what Debian ships:
//   digits   handwritten digits cut from opencv-doc's digits.png (5000 cells of 20x20, 500 per class,
//            rows of the sheet grouped by digit); --first/--count choose which of each class's 500
//   colours  synthetic colour objects like the thesis's: 6 colours, objects of several kinds (shapes)
//            with masks, pasted on crops of opencv-doc's colour photos; --kinds train or test give
//            disjoint shapes, so a test set holds objects of the same colours but other kinds
// Each set is a folder with labels.csv (file,label,context_id[,mask]) that `rmxctl ingest` reads.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <vector>

namespace {
namespace fs = std::filesystem;

constexpr const char* kDataDir = "/usr/share/doc/opencv-doc/examples/data";

int WriteDigits(const std::string& out, const std::string& sheet_path, int first, int count, const std::string& prefix) {
  const cv::Mat sheet = cv::imread(sheet_path, cv::IMREAD_GRAYSCALE);
  if (sheet.empty()) {
    std::fprintf(stderr, "rmx-images: cannot read %s (Debian package opencv-doc)\n", sheet_path.c_str());
    return 1;
  }
  if (sheet.cols != 2000 || sheet.rows != 1000) {
    std::fprintf(stderr, "rmx-images: %s is %dx%d, expected 2000x1000\n", sheet_path.c_str(), sheet.cols, sheet.rows);
    return 1;
  }
  if (first < 0 || count < 1 || first + count > 500) {
    std::fprintf(stderr, "rmx-images: --first + --count must stay within the 500 digits of a class\n");
    return 2;
  }
  fs::create_directories(fs::path(out) / "img");
  std::ofstream csv(fs::path(out) / "labels.csv");
  csv << "file,label,context_id\n";
  long written = 0;
  // 50 rows of 100 cells; digit d occupies rows 5d .. 5d+4. Index i of a class = row-major within them.
  for (int d = 0; d < 10; d++)
    for (int i = first; i < first + count; i++) {
      const int row = 5 * d + i / 100, col = i % 100;
      const cv::Mat cell = sheet(cv::Rect(col * 20, row * 20, 20, 20));
      char id[64];
      std::snprintf(id, sizeof id, "%s%d_%03d", prefix.c_str(), d, i);
      const std::string file = std::string("img/") + id + ".png";
      cv::imwrite((fs::path(out) / file).string(), cell);
      csv << file << "," << d << "," << id << "\n";
      written++;
    }
  std::printf("wrote %ld digits (%d per class, from index %d) to %s\n", written, count, first, out.c_str());
  return 0;
}

struct Colour {
  const char* name;
  double hue;  // degrees
};
const Colour kColours[] = {{"red", 0}, {"orange", 30}, {"yellow", 58}, {"green", 120}, {"blue", 235}, {"purple", 285}};

// Kinds of object: the train set uses the first three, the test set the other three.
void DrawShape(cv::Mat& img, cv::Mat& mask, int kind, cv::Point c, int r, double angle, const cv::Scalar& colour) {
  auto both = [&](const std::function<void(cv::Mat&, const cv::Scalar&)>& f) {
    f(img, colour);
    f(mask, cv::Scalar(255));
  };
  switch (kind) {
    case 0:  // disc
      both([&](cv::Mat& m, const cv::Scalar& s) { cv::circle(m, c, r, s, cv::FILLED, cv::LINE_AA); });
      break;
    case 1:  // square, rotated
    case 3: {  // triangle
      const int n = kind == 1 ? 4 : 3;
      std::vector<cv::Point> pts;
      for (int k = 0; k < n; k++)
        pts.emplace_back(c.x + int(r * std::cos(angle + 2 * M_PI * k / n)), c.y + int(r * std::sin(angle + 2 * M_PI * k / n)));
      both([&](cv::Mat& m, const cv::Scalar& s) { cv::fillConvexPoly(m, pts, s, cv::LINE_AA); });
      break;
    }
    case 2:  // ellipse
      both([&](cv::Mat& m, const cv::Scalar& s) {
        cv::ellipse(m, c, cv::Size(r, std::max(2, r / 2)), angle * 180 / M_PI, 0, 360, s, cv::FILLED, cv::LINE_AA);
      });
      break;
    case 4:  // ring
      both([&](cv::Mat& m, const cv::Scalar& s) { cv::circle(m, c, r - 2, s, 4, cv::LINE_AA); });
      break;
    default: {  // star
      std::vector<cv::Point> pts;
      for (int k = 0; k < 10; k++) {
        const double rr = k % 2 ? r * 0.45 : r;
        pts.emplace_back(c.x + int(rr * std::cos(angle + M_PI * k / 5)), c.y + int(rr * std::sin(angle + M_PI * k / 5)));
      }
      both([&](cv::Mat& m, const cv::Scalar& s) { cv::fillPoly(m, std::vector<std::vector<cv::Point>>{pts}, s, cv::LINE_AA); });
    }
  }
}

std::vector<cv::Mat> LoadPhotos() {
  std::vector<cv::Mat> out;
  for (const char* f : {"fruits.jpg", "baboon.jpg", "building.jpg", "home.jpg", "orange.jpg", "apple.jpg",
                        "HappyFish.jpg", "messi5.jpg", "board.jpg", "aero1.jpg", "butterfly.jpg"}) {
    cv::Mat m = cv::imread((fs::path(kDataDir) / f).string(), cv::IMREAD_COLOR);
    if (!m.empty()) out.push_back(m);
  }
  return out;
}

int WriteColours(const std::string& out, int per_class, const std::string& kinds, int size, uint32_t seed,
                 const std::string& prefix) {
  const std::vector<cv::Mat> photos = LoadPhotos();
  if (photos.empty()) {
    std::fprintf(stderr, "rmx-images: no colour photo under %s (Debian package opencv-doc)\n", kDataDir);
    return 1;
  }
  const int kind0 = kinds == "train" ? 0 : 3;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  fs::create_directories(fs::path(out) / "img");
  std::ofstream csv(fs::path(out) / "labels.csv");
  csv << "file,label,context_id,mask\n";
  long written = 0;
  for (const Colour& col : kColours)
    for (int i = 0; i < per_class; i++) {
      // Background: a random crop of a random photo, scaled down to the image size.
      const cv::Mat& photo = photos[size_t(rng() % photos.size())];
      const int side = std::min(photo.cols, photo.rows) / 3 + int(rng() % uint32_t(std::min(photo.cols, photo.rows) / 3));
      const int x0 = int(rng() % uint32_t(photo.cols - side + 1)), y0 = int(rng() % uint32_t(photo.rows - side + 1));
      cv::Mat img, mask(size, size, CV_8UC1, cv::Scalar(0));
      cv::resize(photo(cv::Rect(x0, y0, side, side)), img, cv::Size(size, size), 0, 0, cv::INTER_AREA);
      // The object: the class's hue with jitter, saturation and brightness (lighting) varied.
      const double hue = std::fmod(col.hue + (u(rng) - 0.5) * 12 + 360, 360);
      const double sat = 0.7 + 0.3 * u(rng), val = 0.6 + 0.4 * u(rng);
      cv::Mat px(1, 1, CV_8UC3, cv::Scalar(hue * 255 / 360, sat * 255, val * 255)), bgr;
      cv::cvtColor(px, bgr, cv::COLOR_HSV2BGR_FULL);
      const cv::Vec3b c = bgr.at<cv::Vec3b>(0, 0);
      const int kind = kind0 + int(rng() % 3);
      const int r = int(size * (0.28 + 0.14 * u(rng)));
      const cv::Point centre(size / 2 + int((u(rng) - 0.5) * size * 0.2), size / 2 + int((u(rng) - 0.5) * size * 0.2));
      DrawShape(img, mask, kind, centre, r, u(rng) * M_PI, cv::Scalar(c[0], c[1], c[2]));
      mask = mask > 127;
      char id[64];
      std::snprintf(id, sizeof id, "%s%s_%03d", prefix.c_str(), col.name, i);
      const std::string file = std::string("img/") + id + ".png", mfile = std::string("img/") + id + "_mask.png";
      cv::imwrite((fs::path(out) / file).string(), img);
      cv::imwrite((fs::path(out) / mfile).string(), mask);
      csv << file << "," << col.name << "," << id << "," << mfile << "\n";
      written++;
    }
  std::printf("wrote %ld colour objects (%d per colour, %s kinds, %dx%d) to %s\n", written, per_class, kinds.c_str(), size,
              size, out.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"rmx-images: labelled image sets for the chained-learning reproduction (no network)"};
  app.require_subcommand(1);
  std::string out, sheet = std::string(kDataDir) + "/digits.png", kinds = "train", prefix;
  int first = 0, count = 50, per_class = 40, size = 24;
  uint32_t seed = 1;
  auto* digits = app.add_subcommand("digits", "digits cut from opencv-doc's digits.png");
  digits->add_option("--out", out, "output folder")->required();
  digits->add_option("--sheet", sheet, "the digits sheet")->capture_default_str();
  digits->add_option("--first", first, "first index within each class (0..499)")->capture_default_str();
  digits->add_option("--count", count, "digits per class")->capture_default_str();
  digits->add_option("--prefix", prefix, "context id prefix");
  auto* colours = app.add_subcommand("colours", "synthetic colour objects with masks on crops of opencv-doc's photos");
  colours->add_option("--out", out, "output folder")->required();
  colours->add_option("--per-class", per_class, "objects per colour")->capture_default_str();
  colours->add_option("--kinds", kinds, "train (disc, square, ellipse) or test (triangle, ring, star)")
      ->check(CLI::IsMember({"train", "test"}))->capture_default_str();
  colours->add_option("--size", size, "image side in pixels")->check(CLI::Range(8, 512))->capture_default_str();
  colours->add_option("--seed", seed, "random seed")->capture_default_str();
  colours->add_option("--prefix", prefix, "context id prefix");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (digits->parsed()) return WriteDigits(out, sheet, first, count, prefix);
  return WriteColours(out, per_class, kinds, size, seed, prefix);
}
