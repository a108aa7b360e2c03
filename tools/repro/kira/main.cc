// repro-kira: Kira 2010 (inter-robot transfer of object classifiers through property mappings),
// reproduced between two real rmxd processes over DDS. Writes a markdown report and PNG plots.
//
//   (a) correctly mapped properties vs number of shared instances (mean and spread over seeds);
//   (b) recall / precision of the receiver vs its own training instances per object, for own
//       learning, transfer and transfer+learning, with property memberships and with raw features,
//       both robots in RGB and one in HSV.
//
// Every figure comes from `eval` replies of the receiving daemon: nothing is computed in-process.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <iomanip>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <numeric>
#include <sstream>

#include "common/progress.h"
#include "common/team.h"
#include "sim/sensor.h"
#include "sim/world.h"

namespace rmx::repro {
namespace {

using tools::Json;
using Clock = std::chrono::steady_clock;

constexpr int kObjects = 34, kInstances = 100, kTrain = 70;
// Raw features share names on both robots so that a raw classifier is applied position by position,
// as the paper did (an HSV triple read as if it were RGB when the colour spaces differ).
const std::vector<std::string> kRawCamera = {"color1", "color2", "color3", "tex_mean", "tex_std"};
const std::vector<std::string> kRawLaser = {"curvature", "width", "height"};

struct RobotSpec {
  std::string id, profile, color_domain;
  bool laser;
};

// Rows of one robot's sensing: raw readings of every domain it has, per object instance.
struct Sensing {
  core::Dataset rows;  // columns: every domain dim, then the raw aliases
};

Result<Sensing> Sense(const RobotSpec& r, uint64_t world_seed, uint64_t sensor_seed) {
  RMX_ASSIGN_OR_RETURN(sim::SensorProfile profile, sim::SensorProfile::ByName(r.profile));
  sim::Sensor sensor(sim::World::Make(world_seed, kObjects), profile, sensor_seed);
  std::vector<std::string> domains = {r.color_domain, "texture.gabor"};
  if (r.laser) domains.insert(domains.end(), {"shape.curvature", "size.extent"});
  Sensing s;
  for (const auto& d : domains) {
    RMX_ASSIGN_OR_RETURN(core::Dataset part, sensor.ObjectInstances(d, kInstances));
    if (s.rows.features.empty()) {
      s.rows = part;
    } else {
      const long c0 = s.rows.x.cols();
      s.rows.x.conservativeResize(Eigen::NoChange, c0 + part.x.cols());
      s.rows.x.rightCols(part.x.cols()) = part.x;
      s.rows.features.insert(s.rows.features.end(), part.features.begin(), part.features.end());
    }
  }
  // Raw aliases: the same columns again under position names.
  std::vector<std::string> aliases = kRawCamera;
  if (r.laser) aliases.insert(aliases.end(), kRawLaser.begin(), kRawLaser.end());
  const long c0 = s.rows.x.cols();
  s.rows.x.conservativeResize(Eigen::NoChange, c0 + long(aliases.size()));
  s.rows.x.rightCols(long(aliases.size())) = s.rows.x.leftCols(long(aliases.size())).eval();
  s.rows.features.insert(s.rows.features.end(), aliases.begin(), aliases.end());
  return s;
}

// Rows whose instance number (context id "objN#k") is in [begin, end).
core::Dataset Instances(const core::Dataset& all, int begin, int end) {
  std::vector<long> keep;
  for (long i = 0; i < all.size(); i++) {
    const std::string& c = all.context_ids[size_t(i)];
    const int k = std::stoi(c.substr(c.find('#') + 1));
    if (k >= begin && k < end) keep.push_back(i);
  }
  core::Dataset d;
  d.features = all.features;
  d.x.resize(long(keep.size()), all.x.cols());
  for (size_t i = 0; i < keep.size(); i++) {
    d.x.row(long(i)) = all.x.row(keep[i]);
    d.labels.push_back(all.labels[size_t(keep[i])]);
    d.context_ids.push_back(all.context_ids[size_t(keep[i])]);
  }
  return d;
}

Json PropertyLearner(const std::string& name, const std::string& domain, int components = 1) {
  return {{"name", name}, {"kind", "property"}, {"domain", domain}, {"options", {{"components", components}}}};
}

Json Source(const std::string& learner, const std::string& profile, uint64_t seed, uint64_t sensor_seed) {
  return {{"type", "sim"}, {"learner", learner}, {"profile", profile}, {"seed", seed}, {"sensor_seed", sensor_seed},
          {"instances_per_property", 40}, {"world_objects", kObjects}};
}

Json Classifier(const std::string& name, const Json& inputs, const std::string& mode, const Json& merge_from,
                const std::string& mapping) {
  Json l = {{"name", name}, {"kind", "object-svm"}, {"merge_from", merge_from}, {"mapping", mapping},
            {"options", {{"merge_mode", mode}}}};
  if (inputs.is_array()) l["inputs_from"] = inputs;
  else l["domain"] = inputs;
  return l;
}

Json RobotConfig(const RobotSpec& r, uint64_t seed, uint64_t sensor_seed, bool receiver, const std::string& sender) {
  const bool hsv = r.color_domain == "color.hsv";
  Json domains = {{r.color_domain, hsv ? Json{"h", "s", "v"} : Json{"r", "g", "b"}}, {"texture.gabor", {"mean", "std"}}};
  Json learners = {PropertyLearner("color", r.color_domain, hsv ? 2 : 1), PropertyLearner("texture", "texture.gabor")};
  Json sources = {Source("color", r.profile, seed, sensor_seed), Source("texture", r.profile, seed, sensor_seed)};
  Json props = {"color", "texture"};
  std::vector<std::string> raw = kRawCamera;
  if (r.laser) {
    domains["shape.curvature"] = {"curvature"};
    domains["size.extent"] = {"width", "height"};
    learners.push_back(PropertyLearner("shape", "shape.curvature"));
    learners.push_back(PropertyLearner("size", "size.extent"));
    sources.push_back(Source("shape", r.profile, seed, sensor_seed));
    sources.push_back(Source("size", r.profile, seed, sensor_seed));
    props = {"color", "texture", "shape", "size"};
    raw.insert(raw.end(), kRawLaser.begin(), kRawLaser.end());
  }
  domains["raw"] = raw;
  const Json none = Json::array({"nobody"});
  if (!receiver) {
    learners.push_back(Classifier("objects", props, "transfer", none, "agreed"));
    learners.push_back(Classifier("raw", "raw", "transfer", none, "by_name"));
  } else {
    const Json from = Json::array({sender + "/objects"}), from_raw = Json::array({sender + "/raw"});
    learners.push_back(Classifier("objects-own", props, "transfer", none, "agreed"));
    learners.push_back(Classifier("objects-transfer", props, "transfer", from, "agreed"));
    learners.push_back(Classifier("objects-transfer-learn", props, "transfer+learn", from, "agreed"));
    learners.push_back(Classifier("raw-own", "raw", "transfer", none, "by_name"));
    learners.push_back(Classifier("raw-transfer", "raw", "transfer", from_raw, "by_name"));
    learners.push_back(Classifier("raw-transfer-learn", "raw", "transfer+learn", from_raw, "by_name"));
  }
  return {{"robot_id", r.id}, {"domains", domains}, {"learners", learners}, {"sources", sources},
          {"merge", {{"policy", receiver ? "auto" : "off"}}}, {"log_level", "info"}};
}

struct Figures {
  double recall = 0, precision = 0;
};

Figures Eval(tools::Team& team, const std::string& robot, const std::string& learner, const core::Dataset& test) {
  auto r = team.Eval(robot, learner, test);
  if (!r.ok()) return {};  // an untrained learner recalls nothing
  return {(*r)["macro_recall"].get<double>(), (*r)["macro_precision"].get<double>()};
}

Status WaitTrained(tools::Team& team, const std::string& robot, const std::vector<std::string>& learners) {
  return team.WaitUntil([&] {
    for (const auto& l : learners)
      if (team.Model(robot, robot, l).is_null()) return false;
    return true;
  }, std::chrono::seconds(120), robot + " to train " + std::to_string(learners.size()) + " learners");
}

// Correct pairs: a robot's property corresponds to the peer's property of the same name (both
// robots' properties are trained from the same world labels).
int CorrectPairs(const Json& mapping) {
  int n = 0;
  for (const auto& [theirs, ours] : mapping["pairs"].items()) n += theirs == ours.get<std::string>();
  return n;
}

struct Condition {
  std::string name;
  RobotSpec sender, receiver;
};

double Mean(const std::vector<double>& v) { return v.empty() ? 0 : std::accumulate(v.begin(), v.end(), 0.0) / double(v.size()); }
double Std(const std::vector<double>& v) {
  if (v.size() < 2) return 0;
  const double m = Mean(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / double(v.size() - 1));
}

int Run(int argc, char** argv) {
  CLI::App app{"repro-kira: Kira 2010 property-mapping transfer between two rmxd processes"};
  std::string out = "docs/results";
  int seeds = 10, seeds_b = 5, domain = 160;
  std::vector<int> shared_counts = {5, 10, 20, 40, 80, 160, 340};
  std::vector<int> ks = {0, 1, 2, 5, 10};
  app.add_option("--out", out, "output folder")->capture_default_str();
  app.add_option("--seeds", seeds, "seeds for (a)")->capture_default_str();
  app.add_option("--seeds-b", seeds_b, "seeds for (b)")->capture_default_str();
  app.add_option("--domain", domain, "DDS domain id")->capture_default_str();
  app.add_option("--shared", shared_counts, "shared-instance counts for (a)");
  app.add_option("--own", ks, "own training instances per object for (b)");
  bool keep = false;
  app.add_flag("--keep", keep, "keep the daemons' configs, stores and logs (in /tmp/repro-kira-PID)");
  CLI11_PARSE(app, argc, argv);
  std::filesystem::create_directories(out);
  const std::string work = "/tmp/repro-kira-" + std::to_string(getpid());
  const auto t_start = Clock::now();

  const std::vector<Condition> conditions = {
      {"same colour space (RGB / RGB)", {"amigobot", "rgb-camera", "color.rgb", false}, {"pioneer", "warm-camera+laser", "color.rgb", true}},
      {"different colour spaces (HSV / RGB)", {"amigobot", "hsv-camera", "color.hsv", false}, {"pioneer", "warm-camera+laser", "color.rgb", true}},
  };

  // (a) mapped properties vs shared instances: the sender and receiver observe n shared instances
  // (n/34 per object, rounded up), then the receiver negotiates with the sender.
  std::map<int, std::vector<double>> correct, mapped;
  const auto& c0 = conditions[0];
  tools::Progress progress_a("(a) run", seeds * int(shared_counts.size()));
  for (int seed = 1; seed <= seeds; seed++) {
    for (int n : shared_counts) {
      progress_a.Next("seed " + std::to_string(seed) + "/" + std::to_string(seeds) + ", " + std::to_string(n) + " shared instances");
      auto team = tools::Team::Create(domain, work + "/a-" + std::to_string(seed) + "-" + std::to_string(n));
      if (!team.ok()) return std::fprintf(stderr, "%s\n", team.status().ToString().c_str()), 1;
      tools::Team& t = **team;
      Json sc = RobotConfig(c0.sender, seed, 1000 + seed, false, "");
      Json rc = RobotConfig(c0.receiver, seed, 2000 + seed, true, c0.sender.id);
      // Only the property learners matter here.
      sc["learners"] = Json::array({sc["learners"][0], sc["learners"][1]});
      rc["learners"] = Json::array({rc["learners"][0], rc["learners"][1], rc["learners"][2], rc["learners"][3]});
      rc["shared_context"] = {{"min_pairs", 1}};
      sc["shared_context"] = {{"min_pairs", 1}};
      if (Status s = t.Start(sc); !s.ok()) return std::fprintf(stderr, "%s\n", s.ToString().c_str()), 1;
      if (Status s = t.Start(rc); !s.ok()) return std::fprintf(stderr, "%s\n", s.ToString().c_str()), 1;
      if (Status s = WaitTrained(t, c0.sender.id, {"color", "texture"}); !s.ok()) return std::fprintf(stderr, "%s\n", s.ToString().c_str()), 1;
      if (Status s = WaitTrained(t, c0.receiver.id, {"color", "texture", "shape", "size"}); !s.ok()) return 1;
      auto ss = Sense(c0.sender, seed, 3000 + seed);
      auto rs = Sense(c0.receiver, seed, 4000 + seed);
      const int per_object = (n + kObjects - 1) / kObjects;
      core::Dataset shared_s = Instances(ss->rows, 0, per_object), shared_r = Instances(rs->rows, 0, per_object);
      // Exactly n instances: the first n in object order.
      shared_s = shared_s.Slice(0, n), shared_r = shared_r.Slice(0, n);
      (void)t.Call(c0.sender.id, "observe", tools::DatasetArgs(shared_s));
      (void)t.Call(c0.receiver.id, "observe", tools::DatasetArgs(shared_r));
      // Memberships are volatile samples: wait until the receiver holds the sender's.
      (void)t.WaitUntil([&] {
        auto m = t.Call(c0.receiver.id, "mappings");
        if (!m.ok()) return false;
        for (const auto& p : (*m)["peer_observations"]) if (p["peer"] == c0.sender.id && p["observations"] >= n) return true;
        return false;
      }, std::chrono::seconds(10), "memberships");
      auto neg = t.Call(c0.receiver.id, "negotiate", {{"peer", c0.sender.id}, {"kind", "object-svm"}}, std::chrono::seconds(30));
      correct[n].push_back(neg.ok() ? CorrectPairs((*neg)["mapping"]) : 0);
      mapped[n].push_back(neg.ok() ? double((*neg)["mapping"]["pairs"].size()) : 0);
    }
  }

  // (b) learning curves of the receiver.
  struct Curve { std::map<int, std::vector<double>> recall, precision; };
  std::map<std::string, std::map<std::string, Curve>> curves;  // condition -> learner -> curve
  std::map<std::string, std::vector<double>> mapping_correct;
  const std::vector<std::string> kLearners = {"objects-own", "objects-transfer", "objects-transfer-learn",
                                              "raw-own", "raw-transfer", "raw-transfer-learn"};
  progress_a.Finish();
  tools::Progress progress_b("(b) run", int(conditions.size()) * seeds_b);
  for (const auto& c : conditions) {
    for (int seed = 1; seed <= seeds_b; seed++) {
      progress_b.Next(c.name + ", seed " + std::to_string(seed) + "/" + std::to_string(seeds_b));
      auto team = tools::Team::Create(domain + 1, work + "/b-" + std::to_string(seed) + "-" + c.sender.profile);
      if (!team.ok()) return 1;
      tools::Team& t = **team;
      if (Status s = t.Start(RobotConfig(c.sender, seed, 1000 + seed, false, "")); !s.ok()) return std::fprintf(stderr, "%s\n", s.ToString().c_str()), 1;
      if (Status s = t.Start(RobotConfig(c.receiver, seed, 2000 + seed, true, c.sender.id)); !s.ok()) return std::fprintf(stderr, "%s\n", s.ToString().c_str()), 1;
      if (!WaitTrained(t, c.sender.id, {"color", "texture"}).ok() ||
          !WaitTrained(t, c.receiver.id, {"color", "texture", "shape", "size"}).ok()) return 1;
      auto ss = Sense(c.sender, seed, 3000 + seed);
      auto rs = Sense(c.receiver, seed, 4000 + seed);
      // Shared context: 10 instances of every object.
      (void)t.Call(c.sender.id, "observe", tools::DatasetArgs(Instances(ss->rows, 0, 10)));
      (void)t.Call(c.receiver.id, "observe", tools::DatasetArgs(Instances(rs->rows, 0, 10)));
      (void)t.WaitUntil([&] {
        auto m = t.Call(c.receiver.id, "mappings");
        if (!m.ok()) return false;
        for (const auto& p : (*m)["peer_observations"]) if (p["peer"] == c.sender.id && p["observations"] >= 340) return true;
        return false;
      }, std::chrono::seconds(10), "memberships");
      auto neg = t.Call(c.receiver.id, "negotiate", {{"peer", c.sender.id}}, std::chrono::seconds(30));
      mapping_correct[c.name].push_back(neg.ok() ? CorrectPairs((*neg)["mapping"]) : 0);
      // The sender learns its object classifiers from 70 instances per object and publishes them.
      core::Dataset s_train = Instances(ss->rows, 0, kTrain);
      for (const char* l : {"objects", "raw"}) {
        (void)t.Ingest(c.sender.id, l, s_train);
        auto tr = t.Call(c.sender.id, "train", {{"learner", l}}, std::chrono::seconds(600));
        if (!tr.ok()) std::fprintf(stderr, "train %s: %s\n", l, tr.status().ToString().c_str());
      }
      // The receiver merges them (auto policy, guarded; no own instances yet: adopted unverified).
      (void)t.WaitUntil([&] {
        for (const char* l : {"objects-transfer", "objects-transfer-learn", "raw-transfer", "raw-transfer-learn"})
          if (t.Model(c.receiver.id, c.receiver.id, l).is_null()) return false;
        return true;
      }, std::chrono::seconds(120), "the receiver to merge");
      core::Dataset r_test = Instances(rs->rows, kTrain, kInstances);
      int have = 0;
      for (int k : ks) {
        if (k > have) {
          core::Dataset more = Instances(rs->rows, kTrain - k, kTrain - have);  // fresh instances each step
          for (const char* l : {"objects-own", "objects-transfer-learn", "raw-own", "raw-transfer-learn"}) {
            (void)t.Ingest(c.receiver.id, l, more);
            (void)t.Call(c.receiver.id, "train", {{"learner", l}}, std::chrono::seconds(600));
          }
          have = k;
        }
        for (const auto& l : kLearners) {
          if (k > 0 && (l == "objects-transfer" || l == "raw-transfer")) {
            // Transfer alone does not learn from own instances: its figures stay those of k = 0.
            curves[c.name][l].recall[k].push_back(curves[c.name][l].recall[0].back());
            curves[c.name][l].precision[k].push_back(curves[c.name][l].precision[0].back());
            continue;
          }
          Figures f = Eval(t, c.receiver.id, l, r_test);
          curves[c.name][l].recall[k].push_back(f.recall);
          curves[c.name][l].precision[k].push_back(f.precision);
        }
      }
    }
  }
  progress_b.Finish();

  // ---- report -----------------------------------------------------------------------------------
  std::ofstream md(out + "/kira.md");
  const double minutes = std::chrono::duration<double>(Clock::now() - t_start).count() / 60;
  md << "# Kira 2010 reproduced over DDS\n\n"
     << "Generated by `build/bin/repro-kira --out " << out << " --seeds " << seeds << " --seeds-b " << seeds_b
     << "` in " << std::fixed << std::setprecision(1) << minutes << " min. Two real rmxd processes per run "
     << "(amigobot: camera only, 6 colour + 4 texture properties; pioneer: another camera response plus a laser, "
     << "+ 2 shape + 2 size properties; 34 objects, 100 instances each, 70 train / 30 test) on loopback DDS. "
     << "Every number is as measured; the paper's are beside them.\n\n";
  md << "## (a) Correctly mapped properties vs shared instances\n\n"
     << "The receiver (pioneer) negotiates the mapping with the sender (amigobot) from n shared instances "
     << "(RGB / RGB). 10 of pioneer's 14 properties exist on amigobot. Mean ± std over " << seeds << " seeds. "
     << "Paper: 8 of 10 mapped correctly with all instances.\n\n| shared instances | correct pairs | pairs mapped |\n|---|---|---|\n";
  std::ofstream da(out + "/kira-a.dat");
  for (int n : shared_counts) {
    md << "| " << n << " | " << std::setprecision(2) << Mean(correct[n]) << " ± " << Std(correct[n]) << " | "
       << Mean(mapped[n]) << " ± " << Std(mapped[n]) << " |\n";
    da << n << " " << Mean(correct[n]) << " " << Std(correct[n]) << " " << Mean(mapped[n]) << "\n";
  }
  da.close();
  md << "\n## (b) Receiver recall / precision vs its own training instances per object\n\n"
     << "Macro-averaged over the 34 object classes on pioneer's 30 test instances per object; mean over "
     << seeds_b << " seeds. `transfer`: amigobot's classifier translated through the agreed mapping, used as it "
     << "is; `transfer-learn`: its translated support vectors become instances beside pioneer's own. "
     << "Paper (properties, same colour space): transfer 74.0 recall / 73.7 precision with no own instances, "
     << "own learning 53.8 / 37.2 after 5 own; raw-feature transfer fails when the colour spaces differ.\n\n";
  for (const auto& c : conditions) {
    md << "### " << c.name << "\n\nMapping: " << std::setprecision(1) << Mean(mapping_correct[c.name])
       << " of 10 shared properties mapped correctly (mean).\n\n| learner |";
    for (int k : ks) md << " k=" << k << " recall / precision |";
    md << "\n|---|";
    for (size_t i = 0; i < ks.size(); i++) md << "---|";
    md << "\n";
    const std::string slug = c.sender.color_domain == "color.hsv" ? "hsv" : "rgb";
    std::ofstream db(out + "/kira-b-" + slug + ".dat");
    for (int k : ks) {
      db << k;
      for (const auto& l : kLearners) db << " " << 100 * Mean(curves[c.name][l].recall[k]) << " " << 100 * Mean(curves[c.name][l].precision[k]);
      db << "\n";
    }
    for (const auto& l : kLearners) {
      md << "| " << l << " |";
      for (int k : ks)
        md << " " << std::setprecision(1) << 100 * Mean(curves[c.name][l].recall[k]) << " / "
           << 100 * Mean(curves[c.name][l].precision[k]) << " |";
      md << "\n";
    }
    db.close();  // gnuplot reads it below
    md << "\n![recall " << slug << "](kira-b-" << slug << ".png)\n\n";
    std::ofstream gp(out + "/kira-b-" + slug + ".gp");
    gp << "set terminal pngcairo size 900,420\nset output '" << out << "/kira-b-" << slug << ".png'\n"
       << "set multiplot layout 1,2 title '" << c.name << "'\nset xlabel 'own instances per object'\nset key bottom right\n"
       << "set yrange [0:100]\nset ylabel 'recall %'\nplot for [i=0:5] '" << out << "/kira-b-" << slug
       << ".dat' using 1:(column(2+2*i)) with linespoints title word('own transfer transfer+learn raw-own raw-transfer raw-transfer+learn', i+1)\n"
       << "set ylabel 'precision %'\nplot for [i=0:5] '" << out << "/kira-b-" << slug
       << ".dat' using 1:(column(3+2*i)) with linespoints title word('own transfer transfer+learn raw-own raw-transfer raw-transfer+learn', i+1)\nunset multiplot\n";
    gp.close();
    std::system(("gnuplot " + out + "/kira-b-" + slug + ".gp").c_str());
  }
  std::ofstream ga(out + "/kira-a.gp");
  ga << "set terminal pngcairo size 600,400\nset output '" << out << "/kira-a.png'\nset xlabel 'shared instances'\n"
     << "set ylabel 'properties'\nset logscale x\nset yrange [0:11]\nset key bottom right\n"
     << "plot '" << out << "/kira-a.dat' using 1:2:3 with yerrorlines title 'correct pairs (mean ± std)', '' using 1:4 with linespoints title 'pairs mapped', 8 title 'paper: 8 of 10' dt 2\n";
  ga.close();
  std::system(("gnuplot " + out + "/kira-a.gp").c_str());
  md << "![mapped properties](kira-a.png)\n";
  std::error_code ec;
  if (!keep) std::filesystem::remove_all(work, ec);
  std::fprintf(stderr, "report: %s/kira.md\n", out.c_str());
  return 0;
}

}  // namespace
}  // namespace rmx::repro

int main(int argc, char** argv) { return rmx::repro::Run(argc, argv); }
