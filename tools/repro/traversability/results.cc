// docs/results/traversability.json (every figure of the tables, per seed) and the plots.
#include <cmath>
#include <cstdlib>
#include <fstream>

#include "repro.h"

namespace rmx::repro {
namespace {

template <typename Get>
std::vector<double> Each(const Condition& c, Get get) {
  std::vector<double> v;
  for (const auto& r : c.runs) v.push_back(get(r));
  return v;
}

}  // namespace

UsageCount Sum(const Condition& c, int area, int rule) {
  UsageCount u;
  for (const auto& r : c.runs) {
    const AreaRun& x = area == 0 ? r.room : r.chiffon;
    u.rows += x.rows, u.teacher += x.teacher[rule], u.better += x.better[rule], u.worse += x.worse[rule];
  }
  return u;
}

tools::ResultsJson ResultsOf(const Settings& s, const std::vector<Condition>& conditions, double seconds) {
  tools::ResultsJson j("traversability", "Traversability Transfer Learning Between Robots with Different Cost Assessment Policies",
                       s.command_line, seconds);
  j.Set("divergence", s.divergence);
  for (const auto& c : conditions) {
    const std::string t = c.divergence == s.divergence ? "Table 1" : "divergence sweep";
    const nlohmann::json at = {{"divergence", c.divergence}, {"unit", "MSE deg^2"}};
    const std::string p = "lambda " + std::to_string(c.divergence).substr(0, 4) + ": ";
    j.Add(t, p + "kappa", Each(c, [](const SeedRun& r) { return r.kappa; }), kPaperKappa, {{"divergence", c.divergence}});
    j.Add(t, p + "Room, student alone", Each(c, [](const SeedRun& r) { return r.room.own_mse; }), kPaperRoomOwn, at);
    j.Add(t, p + "Room, transfer eq. 3", Each(c, [](const SeedRun& r) { return r.room.merged_mse[0]; }), kPaperRoomTransfer, at);
    j.Add(t, p + "Room, transfer strict", Each(c, [](const SeedRun& r) { return r.room.merged_mse[1]; }), NAN, at);
    j.Add(t, p + "Chiffon, student alone", Each(c, [](const SeedRun& r) { return r.chiffon.own_mse; }), kPaperChiffonOwn, at);
    j.Add(t, p + "Chiffon, transfer eq. 3", Each(c, [](const SeedRun& r) { return r.chiffon.merged_mse[0]; }), kPaperChiffonTransfer, at);
    j.Add(t, p + "Chiffon, transfer strict", Each(c, [](const SeedRun& r) { return r.chiffon.merged_mse[1]; }), NAN, at);
    j.Add(t, p + "Room, true offset (sim)", Each(c, [](const SeedRun& r) { return r.room.true_offset; }), NAN, {{"divergence", c.divergence}});
  }
  return j;
}

Status Plot(const Settings& s, const Condition& c) {
  const std::string dat = s.workdir + "/traversability.dat", usage = s.workdir + "/usage.dat";
  {
    std::ofstream d(dat);
    for (size_t i = 0; i < c.runs.size(); i++) {
      const auto& r = c.runs[i];
      d << i + 1 << " " << r.room.own_mse << " " << r.room.merged_mse[0] << " " << r.room.merged_mse[1] << " "
        << r.chiffon.own_mse << " " << r.chiffon.merged_mse[0] << " " << r.chiffon.merged_mse[1] << "\n";
    }
    std::ofstream u(usage);
    for (int a = 0; a < 2; a++)
      for (int k = 0; k < 2; k++) {
        const UsageCount n = Sum(c, a, k);
        u << '"' << (a == 0 ? "Room" : "Chiffon") << " " << kRules[k] << "\" " << n.rows - n.teacher << " " << n.teacher
          << " " << n.better << " " << n.worse << "\n";
      }
  }
  const std::string gp = s.workdir + "/traversability.gp";
  std::ofstream(gp) << "set terminal png size 900,420\nset output '" << s.out << "/traversability-mse.png'\n"
                    << "set multiplot layout 1,2\nset xlabel 'seed'\nset ylabel 'MSE (deg^2)'\nset key top left\n"
                    << "set title 'Room (teacher-only terrain)'\nplot '" << dat
                    << "' u 1:2 w lp t 'student alone', '' u 1:3 w lp t 'transfer eq. 3', '' u 1:4 w lp t 'transfer strict'\n"
                    << "set title 'Chiffon (student-only terrain)'\nplot '" << dat
                    << "' u 1:5 w lp t 'student alone', '' u 1:6 w lp t 'transfer eq. 3', '' u 1:7 w lp t 'transfer strict'\n"
                    << "unset multiplot\nset output '" << s.out << "/traversability-usage.png'\n"
                    << "set style data histograms\nset style histogram clustered\nset style fill solid 0.8 border -1\n"
                    << "set xlabel ''\nset ylabel 'segments (all seeds)'\nset key below\nset xtics rotate by -20\n"
                    << "set multiplot layout 1,2\nset title 'Which model answered'\nplot '" << usage
                    << "' u 2:xtic(1) t 'student', '' u 3 t 'teacher'\nset title 'Transfer vs student alone, per segment'\n"
                    << "plot '" << usage << "' u 4:xtic(1) t 'closer (positive)', '' u 5 t 'further (negative)'\nunset multiplot\n";
  if (std::system(("gnuplot '" + gp + "'").c_str()) != 0) return Status::Io("gnuplot failed on " + gp);
  return Status::Ok();
}

}  // namespace rmx::repro
