// rmx-sim: write labelled instances from the simulated world as a CSV that `rmxctl ingest` and
// `rmxctl eval` read (header: the domain's dimensions, then label, then context_id).
// Exit codes: 0 ok, 1 failure, 2 usage error.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>

#include "sim/hexapod.h"
#include "sim/terrain.h"
#include "sim/sensor.h"
#include "sim/world.h"

int main(int argc, char** argv) {
  using namespace rmx;
  CLI::App app{"rmx-sim: labelled CSV from the simulated world (for rmxctl ingest / eval)"};
  std::string profile = "rgb-camera", domain = "color.rgb", what = "properties";
  uint64_t world_seed = 1, sensor_seed = 99;
  int per = 30, objects = 34;
  app.add_option("--profile", profile, "sensor profile")->capture_default_str();
  app.add_option("--domain", domain, "sensor domain")->capture_default_str();
  app.add_option("--seed", world_seed, "world seed (same as the robots' source seed)")->capture_default_str();
  app.add_option("--sensor-seed", sensor_seed, "sensor noise seed (use another than the robot's for a held-out set)")->capture_default_str();
  app.add_option("--per", per, "instances per property (or per object)")->capture_default_str();
  app.add_option("--objects", objects, "objects in the world")->capture_default_str();
  app.add_option("--what", what, "properties (labels = property names), objects (labels = object names), hexapod (a track of a hexapod scenario, labels = hard/easy) or terrain (8x8 elevation segments of a cave area, labels = costs)")
      ->check(CLI::IsMember({"properties", "objects", "hexapod", "terrain"}))->capture_default_str();
  std::string area = "hall", policy = "tilt";
  int segments = 200;
  std::string part = "all";
  app.add_option("--part", part, "terrain: all of the area's path, its first 70 % (train) or the rest (test)")
      ->check(CLI::IsMember({"all", "train", "test"}))->capture_default_str();
  app.add_option("--area", area, "terrain: cave area hall, room or chiffon")
      ->check(CLI::IsMember({"hall", "room", "chiffon"}))->capture_default_str();
  app.add_option("--policy", policy, "terrain: cost policy of the labels, tilt (the student's) or slowdown (the teacher's)")
      ->check(CLI::IsMember({"tilt", "slowdown"}))->capture_default_str();
  app.add_option("--segments", segments, "terrain: segments per area (the same --seed and --segments give the same cave)")
      ->check(CLI::Range(1, 100000))->capture_default_str();
  std::string scenario = "ADD", track = "target";
  app.add_option("--scenario", scenario, "hexapod scenario: ADD, EXP, INC or SEP")->capture_default_str();
  app.add_option("--track", track, "hexapod track: target, source or test")
      ->check(CLI::IsMember({"target", "source", "test"}))->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  Result<core::Dataset> data = Status::Internal("unset");
  if (what == "terrain") {
    sim::CaveOptions o;
    o.segments_per_area = segments;
    auto cave = sim::CaveTerrain::Make(world_seed, o);
    if (!cave.ok()) return std::fprintf(stderr, "rmx-sim: %s\n", cave.status().message().c_str()), 2;
    const sim::CaveArea a = area == "hall" ? sim::CaveArea::kHall : area == "room" ? sim::CaveArea::kRoom : sim::CaveArea::kChiffon;
    std::vector<sim::TerrainSegment> segs = cave->Segments(a);
    const auto cut = segs.begin() + long(0.7 * double(segs.size()));
    if (part == "train") segs.erase(cut, segs.end());
    if (part == "test") segs.erase(segs.begin(), cut);
    data = cave->Labelled(segs, policy == "tilt" ? sim::CostPolicy::kTilt : sim::CostPolicy::kSlowdown, sensor_seed);
  } else if (what == "hexapod") {
    auto sc = sim::MakeScenario(scenario);
    if (!sc.ok()) return std::fprintf(stderr, "rmx-sim: %s\n", sc.status().message().c_str()), 2;
    const sim::Track& t = track == "target" ? sc->target : track == "source" ? sc->source : sc->test;
    data = sim::Traverse(t, sensor_seed);
  } else {
    auto p = sim::SensorProfile::ByName(profile);
    if (!p.ok()) return std::fprintf(stderr, "rmx-sim: %s\n", p.status().message().c_str()), 2;
    sim::Sensor sensor(sim::World::Make(world_seed, objects), *p, sensor_seed);
    data = what == "objects" ? sensor.ObjectInstances(domain, per) : sensor.PropertyTrainingSet(domain, per);
  }
  if (!data.ok()) return std::fprintf(stderr, "rmx-sim: %s\n", data.status().message().c_str()), 2;
  for (const auto& f : data->features) std::printf("%s,", f.c_str());
  std::printf("label,context_id\n");
  for (long i = 0; i < data->size(); i++) {
    for (long j = 0; j < data->x.cols(); j++) {
      const double v = data->x(i, j);
      if (std::isnan(v)) std::printf(",");
      else std::printf("%.6f,", v);
    }
    std::printf("%s,%s\n", data->labels[size_t(i)].c_str(), data->context_ids.empty() ? "" : data->context_ids[size_t(i)].c_str());
  }
  return 0;
}
