// The Hammersley subpixel set and the projection shift that samples it.
#include "render/raster/subpixel.h"

#include <cmath>

namespace luz {

namespace {

// Van der Corput's radical inverse in base 2 (the bits of k mirrored about the binary point).
float radicalInverse2(uint32_t k) {
    uint32_t b = k;
    b = (b << 16u) | (b >> 16u);
    b = ((b & 0x00ff00ffu) << 8u) | ((b & 0xff00ff00u) >> 8u);
    b = ((b & 0x0f0f0f0fu) << 4u) | ((b & 0xf0f0f0f0u) >> 4u);
    b = ((b & 0x33333333u) << 2u) | ((b & 0xccccccccu) >> 2u);
    b = ((b & 0x55555555u) << 1u) | ((b & 0xaaaaaaaau) >> 1u);
    return float(double(b) * 0x1.0p-32);
}

}  // namespace

std::vector<PixelSample> subpixelSamples(uint32_t n) {
    n = n ? n : 1u;
    std::vector<PixelSample> samples(n);
    for (uint32_t k = 0; k < n; ++k) {
        const double y = double(radicalInverse2(k)) + 0.5 / double(n);  // centred, as x is
        samples[k].offset = glm::vec2(float((double(k) + 0.5) / double(n)), float(y - std::floor(y)));
        samples[k].index = k;
        samples[k].count = n;
    }
    return samples;
}

uint32_t directSlots(const PixelSample& sample) { return sample.count ? sample.count : 1u; }
uint32_t directSlot(const PixelSample& sample) { return sample.index % directSlots(sample); }
uint32_t directSeedBase(const PixelSample& sample, uint32_t pixels) {
    return sample.index / directSlots(sample) * pixels;
}

glm::mat4 jitteredClipFromWorld(const glm::mat4& clipFromWorld, glm::vec2 offset, uint32_t width, uint32_t height) {
    // A point at pixel position (x + offset) must land on the pixel centre x + 1/2: move the image
    // by (1/2 - offset) pixels, 2 / width (height) in NDC per pixel. Row 0 is the top in both
    // (camera_math flips y), so the same sign serves both axes.
    glm::mat4 shift(1.0f);
    shift[3][0] = 2.0f * (0.5f - offset.x) / float(width);
    shift[3][1] = 2.0f * (0.5f - offset.y) / float(height);
    return shift * clipFromWorld;
}

}  // namespace luz
