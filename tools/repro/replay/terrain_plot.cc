// Fig. 4: per track, the RGB features projected on the scenario's two principal axes.
#include <Eigen/Eigenvalues>
#include <cstdio>
#include <fstream>

#include "repro.h"
#include "sim/hexapod.h"

namespace rmx::repro {
namespace {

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
}  // namespace

Status PlotScenario(const std::string& name, const std::string& purpose, const std::vector<core::Dataset>& tracks,
                    const std::vector<std::string>& merged, const std::string& dir, const std::string& png) {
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
                       "set multiplot layout 1,3 title '" + name + ": " + purpose + "'\n" +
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
      const std::string file = dir + "/" + name + "-" + std::to_string(panel) + "-" + label + ".dat";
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
  const std::string gp = dir + "/" + name + ".gp";
  std::ofstream(gp) << script;
  return Shell("gnuplot '" + gp + "'");
}

}  // namespace rmx::repro
