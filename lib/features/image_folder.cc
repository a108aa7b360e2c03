#include "features/image_folder.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

namespace rmx::features {
namespace fs = std::filesystem;

namespace {

struct Entry {
  std::string file, label, context_id, mask;
};

bool IsImageFile(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  static const char* kExts[] = {".png", ".jpg", ".jpeg", ".bmp", ".ppm", ".pgm", ".tif", ".tiff", ".webp"};
  return std::any_of(std::begin(kExts), std::end(kExts), [&](const char* e) { return ext == e; });
}

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::stringstream ss(line);
  while (std::getline(ss, cell, ',')) {
    while (!cell.empty() && (cell.back() == '\r' || cell.back() == ' ')) cell.pop_back();
    while (!cell.empty() && cell.front() == ' ') cell.erase(cell.begin());
    out.push_back(cell);
  }
  if (!line.empty() && line.back() == ',') out.push_back("");
  return out;
}

Result<std::vector<Entry>> CsvEntries(const fs::path& dir, std::vector<SkippedFile>* skipped) {
  std::ifstream in(dir / "labels.csv");
  if (!in) return Status::Io("cannot read " + (dir / "labels.csv").string());
  std::string line;
  if (!std::getline(in, line)) return Status::InvalidArgument((dir / "labels.csv").string() + ": empty file");
  const auto header = SplitCsv(line);
  auto col = [&](const std::string& n) {
    auto it = std::find(header.begin(), header.end(), n);
    return it == header.end() ? -1 : int(it - header.begin());
  };
  const int file = col("file"), label = col("label"), ctx = col("context_id"), mask = col("mask");
  if (file < 0 || label < 0)
    return Status::InvalidArgument((dir / "labels.csv").string() + ": the header needs `file` and `label` columns");
  std::vector<Entry> out;
  for (int n = 2; std::getline(in, line); n++) {
    if (line.empty() || line == "\r") continue;
    const auto cells = SplitCsv(line);
    if (cells.size() != header.size()) {
      skipped->push_back({(dir / "labels.csv").string() + ":" + std::to_string(n),
                          "expected " + std::to_string(header.size()) + " cells, got " + std::to_string(cells.size())});
      continue;
    }
    Entry e{cells[size_t(file)], cells[size_t(label)], ctx >= 0 ? cells[size_t(ctx)] : "", mask >= 0 ? cells[size_t(mask)] : ""};
    out.push_back(e);
  }
  return out;
}

std::vector<Entry> FolderEntries(const fs::path& dir) {
  std::vector<Entry> out;
  std::vector<fs::path> labels;
  for (const auto& d : fs::directory_iterator(dir))
    if (d.is_directory()) labels.push_back(d.path());
  std::sort(labels.begin(), labels.end());
  for (const auto& l : labels) {
    std::vector<fs::path> files;
    for (const auto& f : fs::directory_iterator(l))
      if (f.is_regular_file() && IsImageFile(f.path())) files.push_back(f.path());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
      const std::string stem = f.stem().string();
      if (stem.size() > 5 && stem.compare(stem.size() - 5, 5, "_mask") == 0) continue;  // a mask, not an image
      Entry e{fs::relative(f, dir).string(), l.filename().string(), "", ""};
      const fs::path m = f.parent_path() / (stem + "_mask" + f.extension().string());
      if (fs::exists(m)) e.mask = fs::relative(m, dir).string();
      out.push_back(e);
    }
  }
  return out;
}

}  // namespace

core::Dataset ImageFolder::ToDataset() const {
  core::Dataset d;
  const ImageGeometry g = geometry();
  d.features = PixelNames(g);
  d.x.resize(long(images.size()), g.size());
  for (size_t i = 0; i < images.size(); i++) {
    d.x.row(long(i)) = ImageToRow(images[i].image, g).transpose();
    d.labels.push_back(images[i].label);
    d.context_ids.push_back(images[i].context_id);
  }
  return d;
}

Result<ImageFolder> LoadImageFolder(const std::string& dir_name, int width, int height) {
  const fs::path dir(dir_name);
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return Status::NotFound("no such directory: " + dir_name);
  ImageFolder out;
  out.width = width;
  out.height = height;
  std::vector<Entry> entries;
  if (fs::exists(dir / "labels.csv")) {
    RMX_ASSIGN_OR_RETURN(entries, CsvEntries(dir, &out.skipped));
  } else {
    entries = FolderEntries(dir);
  }
  for (const Entry& e : entries) {
    const std::string path = (dir / e.file).string();
    auto skip = [&](const std::string& why) { out.skipped.push_back({path, why}); };
    cv::Mat img;
    try {
      img = cv::imread(path, cv::IMREAD_COLOR);
    } catch (const cv::Exception& ex) {
      skip(std::string("cannot decode: ") + ex.what());
      continue;
    }
    if (img.empty()) {
      skip(fs::exists(path) ? "unreadable or corrupt image" : "no such file");
      continue;
    }
    if (out.width == 0) out.width = img.cols, out.height = img.rows;
    if (img.cols != out.width || img.rows != out.height) {
      skip("size " + std::to_string(img.cols) + "x" + std::to_string(img.rows) + ", expected " +
           std::to_string(out.width) + "x" + std::to_string(out.height));
      continue;
    }
    LoadedImage li{path, e.label, e.context_id.empty() ? fs::path(e.file).stem().string() : e.context_id,
                   {img, cv::Mat(img.size(), CV_8UC1, cv::Scalar(255))}, false};
    if (!e.mask.empty()) {
      const std::string mpath = (dir / e.mask).string();
      cv::Mat m;
      try {
        m = cv::imread(mpath, cv::IMREAD_GRAYSCALE);
      } catch (const cv::Exception&) {
      }
      if (m.empty()) {
        skip("mask " + mpath + " is unreadable or corrupt");
        continue;
      }
      if (m.size() != img.size()) {
        skip("mask " + mpath + " has another size than its image");
        continue;
      }
      if (cv::countNonZero(m) == 0) {
        skip("mask " + mpath + " is empty");
        continue;
      }
      li.image.mask = m > 0;
      li.has_mask = true;
      out.masks = true;
    }
    out.images.push_back(std::move(li));
  }
  return out;
}

}  // namespace rmx::features
