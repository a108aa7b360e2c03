// The four hexapod scenarios (Table I) and their PCA scatter plots (Fig. 4).
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "repro.h"
#include "sim/hexapod.h"

namespace rmx::repro {
namespace {

std::string Layout(const sim::Track& t) {
  std::string out;
  for (const auto& p : t.patches)
    out += std::string(out.empty() ? "" : " ") + sim::FabricName(p.fabric) + ":" + p.label;
  return out;
}

// The two leading principal axes of the rows of x (3 x 2), and their mean.
void Pca(const Eigen::MatrixXd& x, Eigen::RowVectorXd* mean, Eigen::MatrixXd* axes) {
  *mean = x.colwise().mean();
  const Eigen::MatrixXd c = x.rowwise() - *mean;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(c.transpose() * c / double(x.rows()));
  *axes = eig.eigenvectors().rightCols(2).rowwise().reverse();  // eigenvalues ascend
}

// Fig. 4: per track, the RGB features projected on the scenario's two principal axes, coloured by
// label (the supervisor's on tracks 1 and 2, the merged model's on the test track); triangles at
// the fabrics' mean colours. Writes data files and a gnuplot script in `dir`, the PNG in `png`.
Status Plot(const sim::Scenario& sc, const std::vector<core::Dataset>& tracks, const std::vector<std::string>& merged,
            const std::string& dir, const std::string& png) {
  Eigen::MatrixXd all(0, 3);
  for (const auto& t : tracks) {
    all.conservativeResize(all.rows() + t.size(), 3);
    all.bottomRows(t.size()) = t.x;
  }
  Eigen::RowVectorXd mean;
  Eigen::MatrixXd axes;
  Pca(all, &mean, &axes);
  // One scale for the three panels, with room for the key.
  Eigen::MatrixXd projected = (all.rowwise() - mean) * axes;
  const Eigen::RowVectorXd lo = projected.colwise().minCoeff(), hi = projected.colwise().maxCoeff();
  const Eigen::RowVectorXd pad = 0.08 * (hi - lo);
  char ranges[160];
  std::snprintf(ranges, sizeof ranges, "set xrange [%g:%g]\nset yrange [%g:%g]\n", lo[0] - pad[0], hi[0] + pad[0],
                lo[1] - pad[1], hi[1] + 3 * pad[1]);
  const std::string titles[3] = {"track 1 (target robot): labels by the supervisor", "track 2 (source robot): labels by the supervisor",
                                 "test track: labels by the merged model"};
  std::string script = "set terminal pngcairo size 1500,520 font ',10'\nset output '" + png + "'\n" +
                       "set multiplot layout 1,3 title '" + sc.name + ": " + sc.purpose + "'\n" +
                       "set xlabel 'PC1'\nset ylabel 'PC2'\nset key top right horizontal\nset tmargin 3\n" + ranges;
  {
    std::ofstream means(dir + "/means.dat");
    for (sim::Fabric f : sim::kFabrics) {
      const Eigen::RowVectorXd p = (sim::FabricColor(f).transpose() - mean) * axes;
      means << p[0] << " " << p[1] << " " << sim::FabricName(f) << "\n";
    }
  }
  for (int panel = 0; panel < 3; panel++) {
    const core::Dataset& t = tracks[size_t(panel)];
    const Eigen::MatrixXd p = (t.x.rowwise() - mean) * axes;
    std::string plot = "set title '" + titles[panel] + "'\nplot ";
    for (const char* label : {sim::kEasy, sim::kHard}) {
      const std::string file = dir + "/" + sc.name + "-" + std::to_string(panel) + "-" + label + ".dat";
      std::ofstream out(file);
      long n = 0;
      for (long i = 0; i < t.size(); i++) {
        const std::string& l = panel == 2 ? merged[size_t(i)] : t.labels[size_t(i)];
        if (l == label) out << p(i, 0) << " " << p(i, 1) << "\n", n++;
      }
      if (n == 0) continue;
      plot += "'" + file + "' using 1:2 with points pt 7 ps 0.4 lc rgb '" +
              (std::string(label) == sim::kEasy ? "#1f77b4" : "#ff7f0e") + "' title '" + label + "', ";
    }
    plot += "'" + dir + "/means.dat' using 1:2 with points pt 9 ps 1.5 lc rgb 'black' title 'fabric', "
            "'' using 1:2:3 with labels left offset 1,0.6 notitle\n";
    script += plot;
  }
  script += "unset multiplot\n";
  const std::string gp = dir + "/" + sc.name + ".gp";
  std::ofstream(gp) << script;
  return Shell("gnuplot '" + gp + "'");
}

}  // namespace

Result<std::vector<ScenarioOutcome>> RunTerrain(const Settings& settings) {
  std::vector<ScenarioOutcome> out;
  sim::TraverseOptions traverse;
  traverse.steps_per_patch = settings.steps_per_patch;
  for (const auto& name : settings.scenarios) {
    RMX_ASSIGN_OR_RETURN(sim::Scenario sc, sim::MakeScenario(name));
    ScenarioOutcome o;
    o.name = sc.name;
    o.purpose = sc.purpose;
    o.layout = "track 1: " + Layout(sc.target) + "; track 2: " + Layout(sc.source) + "; test: " + Layout(sc.test);
    for (int seed = 1; seed <= settings.seeds; seed++) {
      PairSpec spec;
      spec.label = name + " seed " + std::to_string(seed);
      spec.options = {{"labels", "easy,hard"}, {"epochs", settings.epochs}};
      spec.target_seed = uint64_t(seed) * 1000 + 1;
      spec.source_seed = uint64_t(seed) * 1000 + 2;
      spec.target_data = sim::Traverse(sc.target, uint64_t(seed), traverse);
      spec.source_data = sim::Traverse(sc.source, uint64_t(seed), traverse);
      spec.test = sim::Traverse(sc.test, uint64_t(seed), traverse);
      const std::string dir = settings.workdir + "/" + name + "-" + std::to_string(seed);
      RMX_ASSIGN_OR_RETURN(PairResult r, RunPair(settings, spec, dir));
      char line[512];
      std::snprintf(line, sizeof line, "%s: before %.3f after %.3f (replica %.3f -> %.3f, checksum %s), naive %.3f, eps=0 %.3f",
                    spec.label.c_str(), r.before, r.after, r.replica_before, r.replica_after,
                    !settings.dds ? "not compared" : r.checksum == r.replica_checksum ? "equal" : "DIFFERS", r.naive,
                    r.no_delete);
      if (settings.progress) settings.progress->Print(line);
      else std::fprintf(stderr, "%s\n", line);
      if (seed == 1) {
        std::error_code ec;
        std::filesystem::create_directories(settings.workdir + "/plots", ec);
        std::filesystem::create_directories(settings.out, ec);
        std::string lower = name;
        std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char ch) { return char(std::tolower(ch)); });
        o.plot = "replay-" + lower + ".png";
        RMX_RETURN_IF_ERROR(Plot(sc, {spec.target_data, spec.source_data, spec.test}, r.merged_predictions,
                                 settings.workdir + "/plots", settings.out + "/" + o.plot));
      }
      o.runs.push_back(std::move(r));
    }
    out.push_back(std::move(o));
  }
  return out;
}

}  // namespace rmx::repro
