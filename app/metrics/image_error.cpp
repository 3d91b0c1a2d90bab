// Image error measures against a reference, emitter pixels left out.
#include "metrics/image_error.h"

#include <cmath>
#include <numbers>

#include "core/error.h"
#include "core/strings.h"

namespace luz {
namespace {

bool masked(const ImageRGB& image, size_t i) { return !image.emitterMask.empty() && image.emitterMask[i]; }

}  // namespace

ImageError compareImages(const ImageRGB& image, const ImageRGB& reference, const ImageRGB* standardError,
                         double floorFraction) {
    if (image.width != reference.width || image.height != reference.height)
        throw Error(strf("image comparison: %u x %u against a %u x %u reference", image.width, image.height,
                         reference.width, reference.height));
    if (standardError && (standardError->width != reference.width || standardError->height != reference.height))
        throw Error("image comparison: the standard-error image is not the reference's size");
    const size_t n = size_t(image.width) * image.height;
    ImageError e;
    double refSum = 0.0, imageSum = 0.0;
    for (size_t i = 0; i < n; ++i) {
        if (masked(image, i) || masked(reference, i)) {
            ++e.emitterPixels;
            continue;
        }
        for (int c = 0; c < 3; ++c) {
            const double x = image.rgb[3 * i + c], r = reference.rgb[3 * i + c];
            if (!std::isfinite(x) || !std::isfinite(r))
                throw Error(strf("image comparison: pixel (%zu, %zu) is not finite", i % image.width, i / image.width));
            refSum += r;
            imageSum += x;
        }
        ++e.pixels;
    }
    if (e.pixels == 0) return e;
    const double floor = floorFraction * refSum / double(e.pixels);
    double mre = 0.0, squared = 0.0, noiseSquared = 0.0, noiseMre = 0.0;
    for (size_t i = 0; i < n; ++i) {
        if (masked(image, i) || masked(reference, i)) continue;
        double absSum = 0.0, refPixel = 0.0, seSum = 0.0;
        for (int c = 0; c < 3; ++c) {
            const double d = double(image.rgb[3 * i + c]) - double(reference.rgb[3 * i + c]);
            absSum += std::abs(d);
            squared += d * d;
            refPixel += reference.rgb[3 * i + c];
            if (standardError) {
                const double se = standardError->rgb[3 * i + c];
                noiseSquared += se * se;
                seSum += se;
            }
        }
        mre += absSum / (refPixel + floor);
        noiseMre += std::sqrt(2.0 / std::numbers::pi) * seSum / (refPixel + floor);
    }
    const double count = double(e.pixels), samples = 3.0 * count;
    e.referenceMean = refSum / samples;
    e.meanRatio = refSum > 0.0 ? imageSum / refSum : 0.0;
    e.meanRelativeError = mre / count;
    e.rmse = std::sqrt(squared / samples);
    e.relativeRmse = e.referenceMean > 0.0 ? e.rmse / e.referenceMean : 0.0;
    if (standardError) {
        e.referenceNoiseRmse = std::sqrt(noiseSquared / samples);
        e.noiseCorrectedRmse = std::sqrt(std::max(0.0, (squared - noiseSquared) / samples));
        e.relativeNoiseCorrectedRmse = e.referenceMean > 0.0 ? e.noiseCorrectedRmse / e.referenceMean : 0.0;
        e.referenceNoiseMre = noiseMre / count;
    }
    return e;
}

}  // namespace luz
