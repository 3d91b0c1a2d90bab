// A furnace image (every wall E and rho) against its closed form B = E / (1 - rho), radiance
// 1 / (1 - rho) for E = pi: the image mean over it and the mean per-pixel relative error, over
// every channel of every pixel (a furnace has no emitter pixels apart: every wall emits).
#pragma once

#include <cmath>

#include "render/image.h"

namespace luz::test {

struct FurnaceReading {
    double meanRatio = 0.0;  // image mean / (1 / (1 - rho))
    double mre = 0.0;        // mean |v (1 - rho) - 1|
};

inline FurnaceReading readFurnace(const ImageRGB& image, double rho) {
    const double expected = 1.0 / (1.0 - rho);
    FurnaceReading out;
    const double n = double(image.rgb.size());
    for (float v : image.rgb) {
        out.meanRatio += v / expected / n;
        out.mre += std::fabs(v / expected - 1.0) / n;
    }
    return out;
}

}  // namespace luz::test
