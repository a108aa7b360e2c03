#include <algorithm>
#include <cmath>
#include <numeric>

#include "repro.h"

namespace rmx::repro::kira {

sim::WorldOptions KiraWorldOptions() {
  sim::WorldOptions o;
  o.layout = sim::WorldOptions::Layout::kDistinctPairs;
  o.spread_scale = 2;    // objects stray .10 (colour) / .06 (texture) from their property's prototype
  o.views = 3;           // three sides per object
  o.view_scale = 0.5;    // a side strays half an object spread from the object
  o.view_change = 0.3;   // and shows another colour (or texture) property with probability .3
  return o;
}

std::vector<std::string> Robot::Domains() const {
  std::vector<std::string> d = {color_domain, "texture.gabor"};
  if (laser) d.insert(d.end(), {"shape.curvature", "size.extent"});
  return d;
}

Robot Amigobot(bool hsv) {
  Robot r;
  r.id = "amigobot";
  r.profile = *sim::SensorProfile::ByName(hsv ? "hsv-camera" : "rgb-camera");
  r.profile.color_noise = 0.08;
  r.profile.texture_noise = 0.05;
  r.color_domain = hsv ? "color.hsv" : "color.rgb";
  return r;
}

Robot Pioneer() {
  Robot r;
  r.id = "pioneer";
  r.profile = *sim::SensorProfile::ByName("warm-camera+laser");  // another colour response (sensor.h)
  r.profile.color_noise = 0.088;
  r.profile.texture_noise = 0.0575;
  r.color_domain = "color.rgb";
  r.laser = true;
  return r;
}

const std::vector<std::string>& RawCameraNames() {
  static const std::vector<std::string> names = {"color1", "color2", "color3", "tex_mean", "tex_std"};
  return names;
}

const std::vector<std::string>& RawLaserNames() {
  static const std::vector<std::string> names = {"curvature", "width", "height"};
  return names;
}

core::Dataset Sense(const Robot& r, const sim::World& w, uint64_t sensor_seed) {
  const sim::Sensor sensor(w, r.profile, sensor_seed);
  core::Dataset s;
  for (const auto& d : r.Domains()) {
    core::Dataset part = *sensor.ObjectInstances(d, kInstances);
    if (s.features.empty()) {
      s = std::move(part);
      continue;
    }
    const long c0 = s.x.cols();
    s.x.conservativeResize(Eigen::NoChange, c0 + part.x.cols());
    s.x.rightCols(part.x.cols()) = part.x;
    s.features.insert(s.features.end(), part.features.begin(), part.features.end());
  }
  std::vector<std::string> aliases = RawCameraNames();
  if (r.laser) aliases.insert(aliases.end(), RawLaserNames().begin(), RawLaserNames().end());
  const long c0 = s.x.cols(), a = long(aliases.size());
  s.x.conservativeResize(Eigen::NoChange, c0 + a);
  s.x.rightCols(a) = s.x.leftCols(a).eval();
  s.features.insert(s.features.end(), aliases.begin(), aliases.end());
  return s;
}

core::Dataset Instances(const core::Dataset& all, int begin, int end, const std::vector<std::string>& columns) {
  std::vector<long> keep, cols;
  for (long i = 0; i < all.size(); i++) {
    const std::string& c = all.context_ids[size_t(i)];
    const int k = std::stoi(c.substr(c.find('#') + 1));
    if (k >= begin && k < end) keep.push_back(i);
  }
  const std::vector<std::string>& names = columns.empty() ? all.features : columns;
  for (const auto& n : names)
    cols.push_back(long(std::find(all.features.begin(), all.features.end(), n) - all.features.begin()));
  core::Dataset d;
  d.features = names;
  d.x.resize(long(keep.size()), long(cols.size()));
  for (size_t i = 0; i < keep.size(); i++) {
    for (size_t j = 0; j < cols.size(); j++) d.x(long(i), long(j)) = all.x(keep[i], cols[j]);
    d.labels.push_back(all.labels[size_t(keep[i])]);
    d.context_ids.push_back(all.context_ids[size_t(keep[i])]);
  }
  return d;
}

Result<std::map<std::string, core::Dataset>> PropertyTraining(const Robot& r, const sim::World& w, uint64_t seed) {
  const sim::Sensor sensor(w, r.profile, seed);
  std::map<std::string, core::Dataset> out;
  for (const auto& d : r.Domains()) {
    RMX_ASSIGN_OR_RETURN(core::Dataset set, sensor.PropertyTrainingSet(d, kPropertyInstances));
    out[Robot::LearnerOf(d)] = std::move(set);
  }
  return out;
}

namespace {

sim::Ceiling Macro(const sim::World& w, const std::vector<sim::Reading>& readings, const std::vector<int>& best) {
  std::vector<double> hit(size_t(w.size()), 0), named(size_t(w.size()), 0), support(size_t(w.size()), 0);
  for (size_t i = 0; i < readings.size(); i++) {
    support[size_t(readings[i].object)]++;
    named[size_t(best[i])]++;
    if (best[i] == readings[i].object) hit[size_t(best[i])]++;
  }
  sim::Ceiling c;
  for (int o = 0; o < w.size(); o++) {
    c.recall += hit[size_t(o)] / support[size_t(o)] / w.size();
    c.precision += (named[size_t(o)] > 0 ? hit[size_t(o)] / named[size_t(o)] : 0) / w.size();
  }
  return c;
}

}  // namespace

Result<Ceilings> WorldCeilings(const Robot& receiver, const sim::World& w, uint64_t sensor_seed) {
  const sim::Sensor sensor(w, receiver.profile, sensor_seed);
  std::vector<sim::Reading> test;
  for (int o = 0; o < w.size(); o++)
    for (int k = kTrain; k < kInstances; k++) test.push_back(sensor.Instance(o, k));
  Ceilings c;
  RMX_ASSIGN_OR_RETURN(std::vector<int> shared, sim::MostLikelyObjects(sensor, test, {receiver.color_domain, "texture.gabor"}));
  RMX_ASSIGN_OR_RETURN(std::vector<int> all, sim::MostLikelyObjects(sensor, test, receiver.Domains()));
  c.bayes_shared = Macro(w, test, shared);
  c.bayes_all = Macro(w, test, all);
  c.properties_shared = sim::PropertyCombinationCeiling(w, {sim::Aspect::kColor, sim::Aspect::kTexture});
  return c;
}

int CorrectPairs(const Json& mapping) {
  int n = 0;
  for (const auto& [theirs, ours] : mapping["pairs"].items()) n += theirs == ours.get<std::string>();
  return n;
}

double Mean(const std::vector<double>& v) {
  return v.empty() ? 0 : std::accumulate(v.begin(), v.end(), 0.0) / double(v.size());
}

double Sd(const std::vector<double>& v) {
  if (v.size() < 2) return 0;
  const double m = Mean(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / double(v.size() - 1));
}

}  // namespace rmx::repro::kira
