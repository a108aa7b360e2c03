// docs/results/chained.md and its plots (gnuplot), every figure as measured in this run.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "repro.h"

namespace rmx::repro {
namespace {

std::string F(double v, int d = 3) {
  if (v < 0) return "–";
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", d, v);
  return b;
}

std::string Pct(double v) { return v < 0 ? "–" : F(100 * v, 1) + " %"; }

void Confusion(std::ostream& md, const Hop& h) {
  md << "\n| true \\ predicted |";
  for (const auto& c : h.classes) md << " " << c << " |";
  md << "\n|---|";
  for (size_t i = 0; i < h.classes.size(); i++) md << "---:|";
  md << "\n";
  for (long i = 0; i < h.confusion.rows(); i++) {
    md << "| " << h.classes[size_t(i)] << " |";
    for (long j = 0; j < h.confusion.cols(); j++) md << " " << h.confusion(i, j) << " |";
    md << "\n";
  }
}

void Plot(const Settings& s, const std::string& data_set, const std::vector<RunResult>& runs) {
  const std::string stem = s.out + "/chained-" + data_set;
  {
    std::ofstream dat(stem + ".dat");
    dat << "# hop";
    for (const auto& r : runs) dat << " \"" << r.arrangement << "\"";
    dat << "\n";
    for (int hop = 0; hop < 4; hop++) {
      dat << hop;
      for (const auto& r : runs) dat << " " << (r.status.ok() && hop < int(r.chain.size()) ? F(r.chain[size_t(hop)].accuracy, 4) : "NaN");
      dat << "\n";
    }
  }
  std::ofstream gp(stem + ".gp");
  gp << "set terminal pngcairo size 720,420\nset output '" << stem << ".png'\n"
     << "set title 'Chained learning over DDS: " << data_set << " (test accuracy per hop)'\n"
     << "set xlabel 'hops from the robot taught by people'\nset ylabel 'accuracy'\nset yrange [0:1]\nset xtics 0,1,3\n"
     << "set key bottom left\nset grid\n"
     << "$thesis << EOD\n0 0.8827\n2 0.7905\nEOD\n"
     << "plot ";
  for (size_t i = 0; i < runs.size(); i++)
    gp << "'" << stem << ".dat' using 1:" << i + 2 << " with linespoints lw 2 title '" << runs[i].arrangement << "', ";
  gp << "$thesis using 1:2 with points pt 7 ps 1.5 title 'Potnis 2018 (colours, 88.27 -> 79.05 %)', "
     << 1.0 / (data_set == "digits" ? 10 : 6) << " dt 2 title 'chance'\n";
  gp.close();
  if (std::system(("gnuplot '" + stem + ".gp' 2> /dev/null").c_str()) != 0)
    std::fprintf(stderr, "repro-chained: gnuplot failed for %s (the .dat and .gp are kept)\n", stem.c_str());
}

}  // namespace

Status WriteReport(const Settings& s, const std::vector<DataSet>& sets, const std::vector<RunResult>& runs, double seconds) {
  std::error_code ec;
  std::filesystem::create_directories(s.out, ec);
  const std::string path = s.out + "/chained.md";
  std::ofstream md(path);
  if (!md) return Status::Io("cannot write " + path);
  md << "# Chained learning (Potnis 2018) over DDS\n\n"
     << "Produced by `" << s.command_line << "` in " << F(seconds, 0) << " s"
     << (s.quick ? " (**--quick: a smoke run, not the report**)" : "") << ". Every number below was measured in that run.\n\n"
     << "Each run starts five `rmxd` processes on one DDS domain (loopback). `robot-a` is taught from labelled images "
     << "(depth 0). `robot-b`, `robot-c` and `robot-d` see the same shared scenes through their own cameras; each trains "
     << "on its own view with the `rmx/Label` labels of the robot before it (`teacher` in its config; `rmxctl teach` / "
     << "`rmxctl train`) — hops 1, 2, 3. `robot-n` is not co-located: it adopts `robot-a`'s published model as it is "
     << "(`merge: adopt`) and applies it to its own camera's images. Cameras: `good` = the image as it is; `degraded` = the "
     << "thesis's low-quality camera, hue and saturation halved and half resolution (lib/features/camera.cc). Every "
     << "robot is scored on the same test images, seen through its own camera. Precision, recall and F1 are macro "
     << "averages over the classes; *label accuracy* is how many of the labels a hop trained on were right (its "
     << "teacher's accuracy on the shared scenes); *hold-out* is the accuracy the hop measured itself on its own small "
     << "labelled hold-out and wrote into its model's provenance.\n\n"
     << "Thesis (colour classifiers, masked mean RGB): 88.27 % for the robot taught by people, 79.05 % after two hops; "
     << "non-co-located transfer from the low-quality camera to the original images: accuracy 67.22 %, precision 0.329, "
     << "recall 0.833, F1 0.471 (per-colour binary classifiers; here one multi-class decision per image, so the figures "
     << "are not the same measure).\n\n";
  for (const auto& d : sets) {
    md << "## " << d.name << "\n\n" << d.describe << ". Features: `" << d.features << "`"
       << (d.features == "sift-bow" ? " (dense SIFT, k-means vocabulary of 500 words per robot, linear SVMs)" : " (linear SVMs)")
       << ".\n\n![accuracy per hop](chained-" << d.name << ".png)\n\n"
       << "| cameras | robot | camera | depth | labels used | label accuracy | test accuracy | precision | recall | F1 | hold-out |\n"
       << "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    std::vector<RunResult> mine;
    for (const auto& r : runs) {
      if (r.data_set != d.name) continue;
      mine.push_back(r);
      if (!r.status.ok()) {
        md << "| " << r.arrangement << " | failed: " << r.status.ToString() << " |||||||||\n";
        continue;
      }
      auto row = [&](const Hop& h, const std::string& note) {
        md << "| " << r.arrangement << " | " << h.robot << note << " | " << h.camera << " | " << h.depth << " | "
           << (h.labels_used ? std::to_string(h.labels_used) : "–") << " | " << Pct(h.label_accuracy) << " | "
           << Pct(h.accuracy) << " | " << F(h.precision) << " | " << F(h.recall) << " | " << F(h.f1) << " | "
           << Pct(h.holdout_accuracy) << " |\n";
      };
      for (const auto& h : r.chain) row(h, "");
      row(r.direct, " (non-co-located)");
    }
    Plot(s, d.name, mine);
    md << "\n### Confusion matrices (" << d.name << ", test set; rows true, columns predicted)\n";
    for (const auto& r : mine) {
      if (!r.status.ok() || r.chain.size() < 3) continue;
      md << "\n**" << r.arrangement << ", robot-a (depth 0)**\n";
      Confusion(md, r.chain[0]);
      md << "\n**" << r.arrangement << ", robot-c (depth 2)**\n";
      Confusion(md, r.chain[2]);
      md << "\n**" << r.arrangement << ", robot-n (non-co-located, " << r.direct.camera << " camera)**\n";
      Confusion(md, r.direct);
    }
    md << "\n";
  }
  return Status::Ok();
}

}  // namespace rmx::repro
