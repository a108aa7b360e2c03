#include "sim/sensor.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <random>

namespace rmx::sim {
namespace {

constexpr uint64_t kInstanceStream = 0;  // Instance(), Observe(), ObjectInstances()
constexpr uint64_t kTrainingStream = 1;  // PropertyTrainingSet()
constexpr long kMaxDrawsPerRow = 1000;   // bounds the redraws of missed laser readings

std::string JoinNames(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

// SplitMix64's finaliser: decorrelates the per-instance seeds derived from (seed, stream, object, k).
uint64_t Mix(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// h as a fraction of a turn in [0,1]: 0 and 1 are the same red. Written out because lib/sim depends
// on rmx_core only (OpenCV's cvtColor lives in lib/features).
Eigen::Vector3d RgbToHsv(const Eigen::Vector3d& c) {
  const double mx = c.maxCoeff(), delta = mx - c.minCoeff();
  double h = 0;
  if (delta > 0) {
    if (mx == c[0])
      h = (c[1] - c[2]) / delta;
    else if (mx == c[1])
      h = 2 + (c[2] - c[0]) / delta;
    else
      h = 4 + (c[0] - c[1]) / delta;
    h /= 6;
    if (h < 0) h += 1;
  }
  return {h, mx > 0 ? delta / mx : 0, mx};
}

SensorProfile Camera(std::string name, std::string space) {
  SensorProfile p;
  p.name = std::move(name);
  p.color_space = std::move(space);
  return p;
}

// The built-in profiles documented in sensor.h.
const std::vector<SensorProfile>& Builtins() {
  static const std::vector<SensorProfile> profiles = [] {
    SensorProfile warm = Camera("warm-camera", "rgb");
    warm.color_response << 1.08, .06, 0, .02, .95, .02, 0, .04, .78;
    warm.color_offset << .04, .02, -.02;
    warm.color_noise = .11;
    warm.texture_noise = .07;
    std::vector<SensorProfile> out = {Camera("rgb-camera", "rgb"), Camera("hsv-camera", "hsv"), warm};
    for (size_t i = 0, n = out.size(); i < n; i++) {
      SensorProfile laser = out[i];
      laser.name += "+laser";
      laser.has_laser = true;
      out.push_back(laser);
    }
    return out;
  }();
  return profiles;
}

}  // namespace

const std::vector<DomainInfo>& Domains() {
  static const std::vector<DomainInfo> domains = {
      {"color.rgb", Aspect::kColor, {"r", "g", "b"}, false},
      {"color.hsv", Aspect::kColor, {"h", "s", "v"}, false},
      {"texture.gabor", Aspect::kTexture, {"mean", "std"}, false},
      {"shape.curvature", Aspect::kShape, {"curvature"}, true},
      {"size.extent", Aspect::kSize, {"width", "height"}, true},
  };
  return domains;
}

const DomainInfo* FindDomain(const std::string& domain) {
  for (const auto& d : Domains())
    if (d.name == domain) return &d;
  return nullptr;
}

const std::vector<std::string>* DomainDims(const std::string& domain) {
  const DomainInfo* d = FindDomain(domain);
  return d ? &d->dims : nullptr;
}

Status SensorProfile::Validate() const {
  const auto bad = [&](const std::string& why) {
    return Status::InvalidArgument("sensor profile '" + name + "': " + why);
  };
  if (color_space != "rgb" && color_space != "hsv") return bad("colour space must be rgb or hsv");
  if (!color_response.allFinite() || !color_offset.allFinite()) return bad("colour response is not finite");
  for (double sd : {color_noise, texture_noise, laser_noise})
    if (!std::isfinite(sd) || sd < 0) return bad("noise must be finite and >= 0");
  if (!(laser_missing_rate >= 0 && laser_missing_rate < 1)) return bad("laser missing rate must be in [0, 1)");

  return Status::Ok();
}

std::vector<std::string> SensorProfile::SensedDomains() const {
  std::vector<std::string> out;
  for (const auto& d : Domains())
    if (d.laser ? has_laser : (d.aspect != Aspect::kColor || d.name == "color." + color_space)) out.push_back(d.name);
  return out;
}

Result<SensorProfile> SensorProfile::ByName(const std::string& name) {
  for (const auto& p : Builtins())
    if (p.name == name) return p;
  return Status::NotFound("unknown sensor profile '" + name + "' (known: " + JoinNames(BuiltinNames()) + ")");
}

const std::vector<std::string>& SensorProfile::BuiltinNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const auto& p : Builtins()) out.push_back(p.name);
    return out;
  }();
  return names;
}

Sensor::Sensor(World world, SensorProfile profile, uint64_t seed)
    : world_(std::move(world)), profile_(std::move(profile)), seed_(seed), next_instance_(size_t(world_.size()), 0) {
  assert(profile_.Validate().ok());
}

Reading Sensor::Observe(int object_index) {
  assert(object_index >= 0 && object_index < world_.size());
  return Instance(object_index, next_instance_[size_t(object_index)]++);
}

Reading Sensor::Instance(int object_index, long instance) const {
  return Sample(object_index, instance, kInstanceStream);
}

Reading Sensor::Sample(int object_index, long instance, uint64_t stream, int view) const {
  assert(object_index >= 0 && object_index < world_.size() && instance >= 0);
  const Object& o = world_.object(object_index);
  std::mt19937_64 rng(Mix(Mix(Mix(seed_ ^ Mix(stream)) ^ uint64_t(object_index)) ^ uint64_t(instance)));
  std::normal_distribution<double> unit(0.0, 1.0);
  // Every draw is made in a fixed order whatever the profile, so a value depends only on its inputs.
  const auto noisy = [&](const Eigen::VectorXd& v, double sd) {
    Eigen::VectorXd out = v;
    for (long i = 0; i < out.size(); i++) out[i] = std::max(0.0, out[i] + sd * unit(rng));
    return out;
  };

  Reading r;
  r.object = object_index;
  r.instance = instance;
  r.context_id = o.name + "#" + std::to_string(instance);
  // Only a world with views draws one, so a one-view world's readings are what they always were.
  r.view = view >= 0 ? view : world_.ViewOf(object_index, instance);

  r.values["color." + profile_.color_space] = ColorReading(noisy(CameraMean(o, r.view), profile_.color_noise));
  r.values["texture.gabor"] = noisy(o.Seen(Aspect::kTexture, r.view), profile_.texture_noise);

  const bool missed = std::uniform_real_distribution<double>(0.0, 1.0)(rng) < profile_.laser_missing_rate;
  Eigen::VectorXd curvature = noisy(o.Seen(Aspect::kShape, r.view), profile_.laser_noise);
  Eigen::VectorXd extent = noisy(o.Seen(Aspect::kSize, r.view), profile_.laser_noise);
  if (profile_.has_laser) {
    if (missed) {
      curvature.setConstant(NAN);
      extent.setConstant(NAN);
    }
    r.values["shape.curvature"] = curvature;
    r.values["size.extent"] = extent;
  }
  return r;
}

Eigen::Vector3d Sensor::CameraMean(const Object& o, int view) const {
  return profile_.color_response * o.Seen(Aspect::kColor, view) + profile_.color_offset;
}

Eigen::VectorXd Sensor::ColorReading(const Eigen::VectorXd& rgb_after_noise) const {
  const Eigen::Vector3d rgb = rgb_after_noise.cwiseMin(1.0);
  return profile_.color_space == "hsv" ? Eigen::Vector3d(RgbToHsv(rgb)) : rgb;
}

Result<const DomainInfo*> Sensor::Sensed(const std::string& domain, int count) const {
  const DomainInfo* d = FindDomain(domain);
  if (!d) return Status::InvalidArgument("unknown domain '" + domain + "'");
  if (count < 1) return Status::InvalidArgument("instance count must be at least 1");
  const std::vector<std::string> sensed = profile_.SensedDomains();
  if (std::find(sensed.begin(), sensed.end(), domain) == sensed.end())
    return Status::NotFound("sensor '" + profile_.name + "' does not sense '" + domain +
                            "' (it senses: " + JoinNames(sensed) + ")");
  return d;
}

Result<core::Dataset> Sensor::PropertyTrainingSet(const std::string& domain, int instances_per_property) const {
  RMX_ASSIGN_OR_RETURN(const DomainInfo* d, Sensed(domain, instances_per_property));
  core::Dataset out;
  out.features = d->dims;
  std::vector<Eigen::VectorXd> rows;
  for (const auto& property : PropertyNames(d->aspect)) {
    // The sides that show the property, so that a side of another colour trains that colour.
    const std::vector<std::pair<int, int>> objects = world_.ViewsWith(d->aspect, property);
    if (objects.empty()) continue;
    long draw = 0;  // round-robin over the objects; a missed reading is replaced by the next draw
    for (int k = 0; k < instances_per_property; k++) {
      for (;;) {
        if (draw > kMaxDrawsPerRow * instances_per_property)
          return Status::FailedPrecondition("sensor '" + profile_.name + "' misses nearly every laser reading");
        const long n = long(objects.size());
        const auto [object, view] = objects[size_t(draw % n)];
        Reading r = Sample(object, draw / n, kTrainingStream, view);
        draw++;
        const Eigen::VectorXd& v = r.values.at(domain);
        if (!v.allFinite()) continue;
        rows.push_back(v);
        out.labels.push_back(property);
        break;
      }
    }
  }
  out.x.resize(long(rows.size()), long(d->dims.size()));
  for (size_t i = 0; i < rows.size(); i++) out.x.row(long(i)) = rows[i].transpose();
  return out;
}

Result<core::Dataset> Sensor::ObjectInstances(const std::string& domain, int per_object) const {
  RMX_ASSIGN_OR_RETURN(const DomainInfo* d, Sensed(domain, per_object));
  core::Dataset out;
  out.features = d->dims;
  out.x.resize(long(world_.size()) * per_object, long(d->dims.size()));
  for (int i = 0; i < world_.size(); i++) {
    for (int k = 0; k < per_object; k++) {
      Reading r = Instance(i, k);
      out.x.row(long(i) * per_object + k) = r.values.at(domain).transpose();
      out.labels.push_back(world_.object(i).name);
      out.context_ids.push_back(std::move(r.context_id));
    }
  }
  return out;
}

}  // namespace rmx::sim
