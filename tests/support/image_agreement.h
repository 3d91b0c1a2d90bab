// Per-pixel agreement of two renders of the same view (GPU against CPU): the relative difference
// of pixel i is sum_c |a - b| / (sum_c b + floor), the trade study's MRE measure
// (metrics/image_error.h) with its floor, 1 % of the mean of sum_c b, so black pixels do not
// divide by zero. Every pixel counts (emitter pixels too: both passes read the same L_e there).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "render/image.h"

namespace luz::test {

struct ImageAgreement {
    size_t pixels = 0;
    double meanRelative = 0.0;  // mean over pixels
    double maxRelative = 0.0;   // worst pixel
    size_t worstPixel = 0;
    std::vector<double> relative;  // per pixel
    // Pixels whose relative difference is above `bound`.
    size_t countAbove(double bound) const {
        return size_t(std::count_if(relative.begin(), relative.end(), [bound](double r) { return r > bound; }));
    }
};

inline ImageAgreement imageAgreement(const ImageRGB& a, const ImageRGB& b) {
    ImageAgreement out;
    out.pixels = size_t(b.width) * b.height;
    if (a.width != b.width || a.height != b.height || out.pixels == 0) return out;
    double mean = 0.0;
    for (size_t i = 0; i < out.pixels; ++i) mean += double(b.rgb[3 * i]) + b.rgb[3 * i + 1] + b.rgb[3 * i + 2];
    const double floor = 0.01 * mean / double(out.pixels);
    out.relative.resize(out.pixels);
    for (size_t i = 0; i < out.pixels; ++i) {
        double diff = 0.0, ref = 0.0;
        for (int c = 0; c < 3; ++c) {
            const double x = a.rgb[3 * i + c], r = b.rgb[3 * i + c];
            // A non-finite pixel is as far off as a pixel can be.
            diff += std::isfinite(x) ? std::abs(x - r) : INFINITY;
            ref += r;
        }
        const double d = diff / (ref + floor);
        out.relative[i] = d;
        out.meanRelative += d;
        if (d > out.maxRelative) out.maxRelative = d, out.worstPixel = i;
    }
    out.meanRelative /= double(out.pixels);
    return out;
}

}  // namespace luz::test
