// A simulated hexapod walking over tracks of red, white and black fabric (Szadkowski et al. 2020,
// §V): the camera sees each step as the mean RGB of the terrain under the robot, labelled "hard" or
// "easy" to traverse by a supervisor. The four minimal scenarios of the paper's Fig. 1 (ADD, EXP, INC,
// SEP; after Szadkowski 2019), three tracks each: the target robot trains on the first, the source
// robot on the second, and the merged target is tested on the third. Seeded; no global state.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "core/dataset.h"
#include "core/status.h"

namespace rmx::sim {

enum class Fabric { kRed = 0, kWhite = 1, kBlack = 2 };
inline constexpr Fabric kFabrics[] = {Fabric::kRed, Fabric::kWhite, Fabric::kBlack};
inline constexpr const char* kHard = "hard";
inline constexpr const char* kEasy = "easy";

// "red", "white", "black".
const char* FabricName(Fabric f);
// The fabric's mean RGB under the lab light, in [0,1]: red (.72,.16,.18), white (.82,.80,.76),
// black (.14,.13,.15).
Eigen::Vector3d FabricColor(Fabric f);

// A stretch of one fabric, and how the supervisor labels it on this track.
struct Patch {
  Fabric fabric;
  std::string label;  // kHard or kEasy
};

struct Track {
  std::string name;  // e.g. "ADD/target"
  std::vector<Patch> patches;
};

// One scenario: the target robot walks `target` (track 1), the source robot `source` (track 2); the
// test track holds every fabric of both, labelled as the source says where the two disagree (the
// source's experience is the newer truth, §VI).
struct Scenario {
  std::string name;     // "ADD", "EXP", "INC", "SEP"
  std::string purpose;  // one line
  Track target, source, test;
};

// "ADD", "EXP", "INC", "SEP", in that order.
const std::vector<std::string>& ScenarioNames();

// The four scenarios (R red, W white, K black; e easy, h hard). A training track has four patches
// (six for SEP's target: its three fabrics twice), cycling through its fabrics; a test track walks
// each of its fabrics twice:
//   ADD  add a class            target R:e                 source K:h        test R:e K:h
//   EXP  expand a class         target W:e K:h             source R:e        test W:e R:e K:h
//   INC  include into a class   target W:e R:h             source R:e K:h    test W:e R:e K:h
//        (red moves from hard to easy: concept drift, the source is right)
//   SEP  separate from a class  target R:e W:e K:h         source W:h        test R:e W:h K:h
//        (white leaves easy for hard: the merged model must unlearn "white is easy")
// kNotFound naming the scenarios for an unknown name.
Result<Scenario> MakeScenario(const std::string& name);

struct TraverseOptions {
  int steps_per_patch = 100;  // camera frames per patch
  double noise_sd = 0.03;     // per channel and frame: fabric texture and sensor noise
  double gain_sd = 0.05;      // per patch: illumination and exposure, a gain on all three channels
  // How hard the world is: 0 is the clean world above; d > 0 adds, scaled by d, what a real walk
  // has (see Traverse): a colour cast per track, light drifting along it, more frame noise, frames
  // straddling two patches and a supervisor whose labels lag at patch borders.
  double difficulty = 0;
};

// The per-unit-difficulty sizes of the nuisances Traverse adds.
inline constexpr double kCastGainSd = 0.08;      // per track and channel: white balance, exposure
inline constexpr double kCastOffsetSd = 0.03;    // per track and channel: ambient light
inline constexpr double kDriftSd = 0.06;         // along the track: a brightness factor, AR(1)
inline constexpr double kDriftCorrelation = 0.98;  // from one frame to the next (~50 frames)
inline constexpr double kBorderFrames = 15;      // frames over which the view crosses a patch boundary
inline constexpr double kLabelLagFrames = 10;    // at most this many frames of label lag, either way

// The robot walks `track` once: for each patch a gain g ~ N(1, gain_sd) (clamped to [.8, 1.2]), then
// per frame clamp(g·colour + N(0, noise_sd²), 0, 1). With difficulty d > 0, also: the track's colour
// cast (per channel gain 1 + N(0, (kCastGainSd·d)²) and offset N(0, (kCastOffsetSd·d)²)); a
// brightness factor 1 + b_t, b_t AR(1) with sd kDriftSd·d; noise sd noise_sd·(1 + d); within
// kBorderFrames·d/2 frames of a patch boundary the view mixes linearly towards half and half of the
// two patches; and the label of the
// next patch starts up to kLabelLagFrames·d frames early or late (uniform). Features {"r","g","b"},
// the supervisor's label, and context ids "<track>/<frame>". The same seed gives the same data;
// `track` names enter the seed, so the three tracks of a scenario differ under one seed; d = 0 gives
// exactly the clean world's frames.
core::Dataset Traverse(const Track& track, uint64_t seed, const TraverseOptions& options = {});

// The label the world itself gives each frame of Traverse(track, seed, options): the patch it
// mostly shows (the truth a test track is scored against; the supervisor's labels of Traverse lag).
std::vector<std::string> TrueLabels(const Track& track, const TraverseOptions& options = {});

// The fabric a frame was generated from, per row of Traverse(track, ...) with the same options.
std::vector<Fabric> TraverseFabrics(const Track& track, const TraverseOptions& options = {});

}  // namespace rmx::sim
