// Camera degradation models a robot's sensor profile names (Potnis 2018 §4.2: the robot-trained
// robot's low-quality camera has hue and saturation halved and half the resolution). Thread-safe.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/status.h"
#include "features/image.h"

namespace rmx::features {

struct CameraProfile {
  std::string name;
  double hue_scale = 1.0;         // H' = H × scale (degrees), as the thesis does: colours shift
  double saturation_scale = 1.0;  // S' = S × scale
  double resolution_scale = 1.0;  // down-sampled by this factor, then back to the geometry's size
  double blur_sigma = 0.0;        // Gaussian blur, pixels (0 = none)
  double noise_sigma = 0.0;       // additive Gaussian noise per channel, 0..255 units (0 = none)
  std::string description;
};

// The named profiles: good (identity), degraded (the thesis's: hue and saturation halved, half
// resolution), low-res, washed-out, blurry, noisy.
const std::vector<CameraProfile>& CameraProfiles();
// kNotFound naming the known profiles.
Result<CameraProfile> FindCameraProfile(const std::string& name);

// The image as a camera with `profile` senses it. Same geometry; the mask follows the resolution
// change (nearest neighbour). Noise is drawn from `seed`, so the same image and seed give the same
// result.
Image Degrade(const Image& image, const CameraProfile& profile, uint64_t seed);

}  // namespace rmx::features
