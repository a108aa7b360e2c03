// Writes the seed inputs of the fuzz corpus (tests/fuzz/corpus/<target>/seed-*): real sealed models of
// every learner kind (trained here on small synthetic data), mapping messages as the negotiator sends
// them, and CSV files. Config seeds are the repo's own robot configs (copied by tests/fuzz/seed.sh).
// Usage: fuzz-make-seeds <corpus dir>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

#include "core/cbor.h"
#include "core/model.h"
#include "features/image.h"
#include <opencv2/imgproc.hpp>
#include "fuzz/fuzz_input.h"
#include "learn/registry.h"

namespace {

using namespace rmx;
namespace fs = std::filesystem;

void Write(const fs::path& dir, const std::string& name, const std::vector<uint8_t>& bytes) {
  fs::create_directories(dir);
  std::ofstream(dir / name, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

void WriteText(const fs::path& dir, const std::string& name, const std::string& text) {
  Write(dir, name, std::vector<uint8_t>(text.begin(), text.end()));
}

core::Dataset Clusters(const std::vector<std::string>& features, const std::vector<std::string>& labels, int per, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0, 0.03);
  core::Dataset d;
  d.features = features;
  d.x.resize(long(labels.size()) * per, long(features.size()));
  long row = 0;
  for (size_t c = 0; c < labels.size(); c++)
    for (int i = 0; i < per; i++, row++) {
      for (size_t j = 0; j < features.size(); j++)
        d.x(row, long(j)) = ((j % labels.size()) == c ? 0.85 : 0.15) + noise(rng);
      d.labels.push_back(labels[c]);
    }
  return d;
}

core::Dataset Terrain(int n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  core::Dataset d;
  for (int i = 0; i < 64; i++) d.features.push_back("e" + std::to_string(i));
  d.x.resize(n, 64);
  for (int s = 0; s < n; s++) {
    const double pitch = 0.1 * u(rng);
    for (int c = 0; c < 64; c++) d.x(s, c) = pitch * (c % 8) * 0.05 + 0.001 * u(rng);
    d.labels.push_back(std::to_string(std::abs(pitch) * 57.3));
  }
  return d;
}

// 32x32 RGB images (the kind's default geometry, which a scratch learner validating a peer's model has):
// a disc of one colour on grey.
core::Dataset Images(int per, uint64_t seed) {
  const features::ImageGeometry g{32, 32, 3};
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> grey(60, 200), radius(4, 7);
  const std::vector<std::pair<std::string, cv::Scalar>> colours = {{"red", {0, 0, 255}}, {"green", {0, 255, 0}}, {"blue", {255, 0, 0}}};
  core::Dataset d;
  d.features = features::PixelNames(g);
  d.x.resize(long(colours.size()) * per, g.size());
  long row = 0;
  for (const auto& [name, bgr] : colours)
    for (int i = 0; i < per; i++, row++) {
      features::Image img{cv::Mat(32, 32, CV_8UC3, cv::Scalar::all(grey(rng))), cv::Mat(32, 32, CV_8UC1, cv::Scalar(255))};
      cv::circle(img.bgr, {16, 16}, 2 * radius(rng), bgr, cv::FILLED);
      d.x.row(row) = features::ImageToRow(img, g).transpose();
      d.labels.push_back(name);
    }
  return d;
}

struct KindSeed {
  std::string kind;
  std::vector<std::string> inputs;
  std::map<std::string, core::OptionValue> options;
  core::Dataset data;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) return std::fprintf(stderr, "usage: fuzz-make-seeds <corpus dir>\n"), 2;
  const fs::path root = argv[1];
  learn::Registry reg;
  learn::RegisterBuiltinKinds(reg);
  const std::vector<std::string> rgb = {"r", "g", "b"};
  const std::vector<std::string> props = {"color:red", "color:green", "color:blue"};
  std::vector<KindSeed> kinds = {
      {"property", rgb, {}, Clusters(rgb, {"red", "green", "blue"}, 10, 1)},
      {"object-svm", props, {}, Clusters(props, {"ball", "cube", "cone"}, 10, 2)},
      {"replay", rgb, {{"labels", std::string("easy,hard")}, {"epochs", int64_t{3}}, {"samples", int64_t{20}}},
       Clusters(rgb, {"easy", "hard"}, 15, 3)},
      {"traversability", Terrain(1, 1).features,
       {{"regressor_epochs", int64_t{3}}, {"autoencoder_epochs", int64_t{3}}, {"channels", int64_t{2}},
        {"hidden", int64_t{4}}, {"bottleneck", int64_t{2}}},
       Terrain(20, 4)},
      {"q-reuse", {}, {{"episodes_per_train", int64_t{3}}}, {}},
      {"image-classifier", Images(1, 1).features, {{"features", std::string("mean-hsv+gabor")}}, Images(6, 5)},
  };
  for (auto& k : kinds) {
    learn::LearnerContext ctx{"robot-a", k.kind, "", k.inputs, 1};
    auto l = reg.Create(k.kind, ctx, k.options);
    if (!l.ok()) return std::fprintf(stderr, "%s: %s\n", k.kind.c_str(), l.status().ToString().c_str()), 1;
    if (Status s = (*l)->Train(k.data); !s.ok())
      return std::fprintf(stderr, "%s: train: %s\n", k.kind.c_str(), s.ToString().c_str()), 1;
    auto m = (*l)->Snapshot();
    if (!m.ok()) return std::fprintf(stderr, "%s: %s\n", k.kind.c_str(), m.status().ToString().c_str()), 1;
    m->owner = "robot-a";
    m->learner = k.kind;
    m->version = 3;
    m->provenance.sources.push_back({"robot-b", k.kind, 2, "robot-b:" + k.kind + "@1"});
    m->provenance.chain_depth = 1;
    m->provenance.notes["labelled_by"] = "robot-b";
    const core::WireModel w = core::Seal(*m);
    for (int recompute = 0; recompute < 2; recompute++) {
      fuzz::Writer e;
      e.String(w.owner), e.String(w.learner), e.String(w.kind), e.U64(w.version), e.U32(w.schema);
      e.Bytes(w.meta), e.Bytes(w.payload), e.U8(uint8_t(recompute)), e.String(w.checksum);
      Write(root / "envelope", "seed-" + k.kind + "-" + std::to_string(recompute), e.out());
    }
    fuzz::Writer p;
    p.U32(w.schema), p.Bytes(w.meta), p.Rest(w.payload);
    Write(root / ("payload-" + k.kind), "seed-trained", p.out());
    std::printf("%s: %zu payload bytes\n", k.kind.c_str(), w.payload.size());
  }
  // Mapping messages: a proposal, an accept, a counter-proposal and a rejection, in both directions.
  const core::Json pairs = {{"color:warm", "color:red"}, {"color:cold", "color:blue"}};
  Eigen::MatrixXd matrix(2, 2);
  matrix << 0.8, 0.1, 0.1, 0.7;
  const std::vector<std::pair<uint32_t, core::Json>> bodies = {
      {1, {{"pairs", pairs}, {"reason", ""}, {"matrix", core::BinaryMatrix(matrix)}, {"samples", 12}}},
      {2, {{"pairs", pairs}, {"reason", ""}}},
      {3, {{"pairs", {{"color:red", "color:warm"}}}, {"reason", "our evidence supports 1 of the 2 pairs"}}},
      {4, {{"pairs", core::Json::object()}, {"reason", "stale version 1 (agreed 2)"}}},
  };
  int n = 0;
  for (const auto& [state, body] : bodies)
    for (uint8_t ours = 0; ours < 2; ours++) {
      fuzz::Writer w;
      w.U32(state), w.U8(1), w.U8(ours), w.U8(1), w.Rest(core::ToCbor(body));
      Write(root / "mapping", "seed-" + std::to_string(n++), w.out());
    }
  WriteText(root / "csv", "seed-rgb", "r,g,b,label\n0.9,0.1,0.1,red\n0.1,0.9,0.1,green\n0.1,0.1,0.9,blue\n");
  WriteText(root / "csv", "seed-context", "r,g,b,label,context_id\n0.9,0.1,nan,red,c1\n,0.9,0.1,,c2\n");
  WriteText(root / "csv", "seed-bad-rows", "r,g,b,label\n0.5,0.5,red\n0.5,abc,0.5,red\n0.5,0.5,0.5,\n\"0.1\",1e308,-0,x\n");
  return 0;
}
