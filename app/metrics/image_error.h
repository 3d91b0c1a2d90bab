// Image error against a reference (the path-traced ground truth): mean relative error and RMSE,
// emitter pixels left out (either image's emitterMask), and the share of the error that the
// reference's own Monte Carlo noise accounts for, from its standard-error image.
#pragma once

#include <cstddef>

#include "render/image.h"

namespace luz {

struct ImageError {
    size_t pixels = 0;         // compared: neither image marks the pixel as seeing an emitter
    size_t emitterPixels = 0;  // left out
    double referenceMean = 0.0;  // mean reference radiance over compared pixels and channels
    double meanRatio = 0.0;      // image mean / referenceMean: 1 when the image has the right energy
    // mean over pixels of sum_c |x - r| / (sum_c r + floor), floor = floorFraction x the mean of
    // sum_c r (so black pixels of the reference do not divide by zero).
    double meanRelativeError = 0.0;
    double rmse = 0.0;          // sqrt(mean over pixels and channels of (x - r)^2), radiance units
    double relativeRmse = 0.0;  // rmse / referenceMean
    // Only with a standard-error image (else -1). referenceNoiseRmse = sqrt(mean se^2): the RMSE a
    // perfect image would score. noiseCorrectedRmse = sqrt(max(0, rmse^2 - mean se^2)): an unbiased
    // estimate of the squared error against the noise-free reference. referenceNoiseMre: the mean
    // relative error a perfect image would score, sqrt(2/pi) sum_c se / (sum_c r + floor) averaged
    // (the mean |N(0, se)|), so a measured MRE well above it is the image's own error.
    double referenceNoiseRmse = -1.0;
    double noiseCorrectedRmse = -1.0;
    double relativeNoiseCorrectedRmse = -1.0;
    double referenceNoiseMre = -1.0;
};

// Throws luz::Error when the sizes differ or a compared pixel is not finite.
ImageError compareImages(const ImageRGB& image, const ImageRGB& reference, const ImageRGB* referenceStandardError = nullptr,
                         double floorFraction = 0.01);

}  // namespace luz
