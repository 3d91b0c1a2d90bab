// --refine-spp and --refine-contrast (render/adaptive_samples.h): what the command line and the
// image passes share, without the passes' headers.
#pragma once

#include <cstdint>

namespace luz {

// Measured on the Cornell box and the point-lit room (docs/antialiasing.md, "Adaptive samples").
inline constexpr uint32_t kDefaultRefineSpp = 32;
inline constexpr float kDefaultRefineContrast = 0.25f;

struct RefineOptions {
    uint32_t samples = 0;                     // N new samples for a refined pixel (0: none refined)
    float contrast = kDefaultRefineContrast;  // refine where a channel's (max - min) / (max + min) exceeds it
};

}  // namespace luz
