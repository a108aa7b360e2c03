// Masked mean colour (Potnis 2018 §3: colour classifiers on the mean colour of the object's pixels).
// Thread-safe free functions.
#pragma once

#include <array>

#include "core/status.h"
#include "features/image.h"

namespace rmx::features {

// Mean R, G, B (0..255) over the pixels where the mask is set. kInvalidArgument for an empty mask.
Result<std::array<double, 3>> MeanRgb(const Image& image);
// Mean hue in degrees [0, 360) (circular mean, weighted by saturation so grey pixels do not pull it),
// mean saturation and mean value in [0, 1], over the masked pixels. kInvalidArgument for an empty mask.
Result<std::array<double, 3>> MeanHsv(const Image& image);
// MeanHsv as a feature vector without the 0/360 seam: (S cos H, S sin H, V).
Result<std::array<double, 3>> MeanHsvCartesian(const Image& image);

}  // namespace rmx::features
