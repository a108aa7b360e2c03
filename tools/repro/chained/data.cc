// The two data sets, written by rmx-images into the work folder and read back with the same loader
// rmxctl ingest uses.
#include <cstdlib>
#include <filesystem>

#include "features/image_folder.h"
#include "repro.h"
#include "common/team.h"

namespace rmx::repro {
namespace {

Result<core::Dataset> Load(const std::string& dir) {
  RMX_ASSIGN_OR_RETURN(features::ImageFolder f, features::LoadImageFolder(dir));
  if (!f.skipped.empty()) return Status::Internal(dir + ": " + f.skipped[0].path + ": " + f.skipped[0].reason);
  return f.ToDataset();
}

Result<core::Dataset> Generate(const std::string& dir, const std::string& args) {
  std::filesystem::remove_all(dir);
  const std::string cmd = tools::BinDir() + "/rmx-images " + args + " --out '" + dir + "' > /dev/null";
  if (std::system(cmd.c_str()) != 0) return Status::Internal("failed: " + cmd);
  return Load(dir);
}

}  // namespace

std::vector<Arrangement> Arrangements() {
  return {{"same camera", "good", "good"}, {"good -> degraded", "good", "degraded"}, {"degraded -> good", "degraded", "good"}};
}

Result<DataSet> MakeColours(const Settings& s) {
  DataSet d;
  d.name = "colours";
  d.features = "mean-hsv";
  d.width = d.height = 24;
  d.channels = 4;
  const int per = s.quick ? 10 : 25;
  const std::string base = s.workdir + "/data/colours/";
  auto gen = [&](const std::string& part, const std::string& kinds, int n, int seed) {
    return Generate(base + part, "colours --kinds " + kinds + " --per-class " + std::to_string(n) + " --seed " +
                                     std::to_string(seed) + " --size 24 --prefix " + part + "-");
  };
  RMX_ASSIGN_OR_RETURN(d.train, gen("train", "train", per, 11));
  RMX_ASSIGN_OR_RETURN(d.shared, gen("shared", "train", 2 * per, 12));
  RMX_ASSIGN_OR_RETURN(d.holdout, gen("holdout", "train", 5, 13));
  RMX_ASSIGN_OR_RETURN(d.test, gen("test", "test", per, 14));
  d.describe = "6 colours, 24x24 objects with masks on crops of opencv-doc's photos; train, shared and hold-out objects "
               "are discs, squares and ellipses, test objects triangles, rings and stars (" +
               std::to_string(d.train.size()) + " taught / " + std::to_string(d.shared.size()) + " shared / " +
               std::to_string(d.holdout.size()) + " hold-out / " + std::to_string(d.test.size()) + " test)";
  return d;
}

Result<DataSet> MakeDigits(const Settings& s) {
  DataSet d;
  d.name = "digits";
  d.features = "sift-bow";
  d.width = d.height = 20;
  d.channels = 3;
  const int n = s.quick ? 20 : 60;
  const std::string base = s.workdir + "/data/digits/";
  auto gen = [&](const std::string& part, int first, int count) {
    return Generate(base + part, "digits --first " + std::to_string(first) + " --count " + std::to_string(count) +
                                     " --prefix " + part + "-");
  };
  RMX_ASSIGN_OR_RETURN(d.train, gen("train", 0, n));
  RMX_ASSIGN_OR_RETURN(d.shared, gen("shared", n, 2 * n));
  RMX_ASSIGN_OR_RETURN(d.holdout, gen("holdout", 3 * n, 10));
  RMX_ASSIGN_OR_RETURN(d.test, gen("test", 3 * n + 10, n));
  d.describe = "opencv-doc's digits.png, 20x20 handwritten digits, disjoint cuts of each class's 500 (" +
               std::to_string(d.train.size()) + " taught / " + std::to_string(d.shared.size()) + " shared / " +
               std::to_string(d.holdout.size()) + " hold-out / " + std::to_string(d.test.size()) + " test)";
  return d;
}

}  // namespace rmx::repro
