#include "sim/hexapod.h"

#include <algorithm>
#include <cmath>
#include <random>

namespace rmx::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

// FNV-1a: mixes a track's name into the seed, the same on every platform.
uint64_t Mix(uint64_t seed, const std::string& s) {
  uint64_t h = 1469598103934665603ull ^ seed;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}

// A normal deviate from two uniforms (Box-Muller), so the data do not depend on the standard
// library's distribution code.
double Normal(std::mt19937_64& rng) {
  const double u1 = (double(rng() >> 11) + 0.5) * 0x1.0p-53, u2 = double(rng() >> 11) * 0x1.0p-53;
  return std::sqrt(-2 * std::log(u1)) * std::cos(2 * kPi * u2);
}

Track MakeTrack(const std::string& name, std::vector<Patch> patches) { return Track{name, std::move(patches)}; }

}  // namespace

const char* FabricName(Fabric f) {
  switch (f) {
    case Fabric::kRed: return "red";
    case Fabric::kWhite: return "white";
    case Fabric::kBlack: return "black";
  }
  return "?";
}

Eigen::Vector3d FabricColor(Fabric f) {
  switch (f) {
    case Fabric::kRed: return {.72, .16, .18};
    case Fabric::kWhite: return {.82, .80, .76};
    case Fabric::kBlack: return {.14, .13, .15};
  }
  return Eigen::Vector3d::Zero();
}

const std::vector<std::string>& ScenarioNames() {
  static const std::vector<std::string> names = {"ADD", "EXP", "INC", "SEP"};
  return names;
}

Result<Scenario> MakeScenario(const std::string& name) {
  const Fabric R = Fabric::kRed, W = Fabric::kWhite, K = Fabric::kBlack;
  const std::string e = kEasy, h = kHard;
  Scenario s;
  s.name = name;
  if (name == "ADD") {
    s.purpose = "add a new class (hard) without forgetting the known one";
    s.target = MakeTrack("ADD/target", {{R, e}, {R, e}, {R, e}, {R, e}});
    s.source = MakeTrack("ADD/source", {{K, h}, {K, h}, {K, h}, {K, h}});
    s.test = MakeTrack("ADD/test", {{R, e}, {K, h}, {R, e}, {K, h}});
  } else if (name == "EXP") {
    s.purpose = "expand a known class (easy) to a new fabric without forgetting";
    s.target = MakeTrack("EXP/target", {{W, e}, {K, h}, {W, e}, {K, h}});
    s.source = MakeTrack("EXP/source", {{R, e}, {R, e}, {R, e}, {R, e}});
    s.test = MakeTrack("EXP/test", {{W, e}, {R, e}, {K, h}, {W, e}, {R, e}, {K, h}});
  } else if (name == "INC") {
    s.purpose = "include a fabric of the other class (red: hard -> easy); concept drift";
    s.target = MakeTrack("INC/target", {{W, e}, {R, h}, {W, e}, {R, h}});
    s.source = MakeTrack("INC/source", {{R, e}, {K, h}, {R, e}, {K, h}});
    s.test = MakeTrack("INC/test", {{W, e}, {R, e}, {K, h}, {W, e}, {R, e}, {K, h}});
  } else if (name == "SEP") {
    s.purpose = "separate a fabric from its class (white: easy -> hard); unlearning";
    s.target = MakeTrack("SEP/target", {{R, e}, {W, e}, {K, h}, {R, e}, {W, e}, {K, h}});
    s.source = MakeTrack("SEP/source", {{W, h}, {W, h}, {W, h}, {W, h}});
    s.test = MakeTrack("SEP/test", {{R, e}, {W, h}, {K, h}, {R, e}, {W, h}, {K, h}});
  } else {
    return Status::NotFound("unknown hexapod scenario '" + name + "' (known: ADD, EXP, INC, SEP)");
  }
  return s;
}

namespace {

// What a walk at difficulty d > 0 adds (Traverse): drawn after the clean world's numbers of each
// frame, so that d = 0 draws exactly the clean world's.
struct WalkNuisance {
  Eigen::Vector3d cast_gain = Eigen::Vector3d::Ones(), cast_offset = Eigen::Vector3d::Zero();
  double drift = 0;
  std::vector<long> label_switch;  // per patch boundary: the frame where the next label starts
};

WalkNuisance DrawNuisance(const Track& track, long steps, double d, std::mt19937_64& rng) {
  WalkNuisance w;
  if (d <= 0) return w;
  for (int k = 0; k < 3; k++) w.cast_gain[k] = 1 + kCastGainSd * d * Normal(rng);
  for (int k = 0; k < 3; k++) w.cast_offset[k] = kCastOffsetSd * d * Normal(rng);
  w.drift = kDriftSd * d * Normal(rng);
  for (size_t p = 1; p < track.patches.size(); p++) {
    const double u = double(rng() >> 11) * 0x1.0p-53;
    w.label_switch.push_back(long(p) * steps + std::lround((2 * u - 1) * kLabelLagFrames * d));
  }
  return w;
}

}  // namespace

core::Dataset Traverse(const Track& track, uint64_t seed, const TraverseOptions& o) {
  std::mt19937_64 rng(Mix(seed, track.name));
  const long steps = std::max(o.steps_per_patch, 0);
  const double d = std::max(0.0, o.difficulty);
  core::Dataset data;
  data.features = {"r", "g", "b"};
  data.x.resize(long(track.patches.size()) * steps, 3);
  // Per patch gains, drawn when first needed: at d = 0 at the patch's start, as the clean world does.
  std::vector<double> gains;
  auto colour = [&](size_t p) {
    while (gains.size() <= p) gains.push_back(std::clamp(1 + o.gain_sd * Normal(rng), 0.8, 1.2));
    return Eigen::Vector3d(gains[p] * FabricColor(track.patches[p].fabric));
  };
  WalkNuisance w = DrawNuisance(track, steps, d, rng);
  const double border = kBorderFrames * d;
  const double innovation = std::sqrt(1 - kDriftCorrelation * kDriftCorrelation);
  long row = 0;
  for (size_t p = 0; p < track.patches.size(); p++) {
    const Eigen::Vector3d c = colour(p);
    for (long i = 0; i < steps; i++, row++) {
      // Within border/2 frames of a patch boundary the view straddles it: half and half at the edge.
      Eigen::Vector3d v = c;
      const double to_prev = double(i) + 0.5, to_next = double(steps - i) - 0.5;
      if (p > 0 && to_prev < border / 2) v = c + (0.5 - to_prev / border) * (colour(p - 1) - c);
      if (p + 1 < track.patches.size() && to_next < border / 2) v = c + (0.5 - to_next / border) * (colour(p + 1) - c);
      if (d > 0) {
        w.drift = kDriftCorrelation * w.drift + innovation * kDriftSd * d * Normal(rng);
        v = (v.array() * w.cast_gain.array()).matrix() * (1 + w.drift) + w.cast_offset;
      }
      for (int k = 0; k < 3; k++) data.x(row, k) = std::clamp(v[k] + o.noise_sd * (1 + d) * Normal(rng), 0.0, 1.0);
      data.context_ids.push_back(track.name + "/" + std::to_string(row));
    }
  }
  // The supervisor's labels: each patch's, switching at the drawn (lagging) frames.
  for (long r = 0; r < row; r++) {
    size_t p = size_t(r / std::max<long>(steps, 1));
    if (d > 0 && !w.label_switch.empty()) {
      p = 0;
      while (p < w.label_switch.size() && r >= w.label_switch[p]) p++;
    }
    data.labels.push_back(track.patches[std::min(p, track.patches.size() - 1)].label);
  }
  return data;
}

std::vector<std::string> TrueLabels(const Track& track, const TraverseOptions& o) {
  std::vector<std::string> out;
  for (const Patch& p : track.patches) out.insert(out.end(), size_t(std::max(o.steps_per_patch, 0)), p.label);
  return out;
}

std::vector<Fabric> TraverseFabrics(const Track& track, const TraverseOptions& o) {
  std::vector<Fabric> out;
  for (const Patch& p : track.patches) out.insert(out.end(), size_t(std::max(o.steps_per_patch, 0)), p.fabric);
  return out;
}

}  // namespace rmx::sim
