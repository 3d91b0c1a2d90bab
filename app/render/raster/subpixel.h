// Subpixel sample positions for antialiased pixels (a box filter over the pixel's area): the
// Hammersley point set (Hammersley 1960; Keller 1997 for its use in image synthesis), x_k =
// (k + 1/2) / N, y_k = the base-2 radical inverse of k shifted by 1 / (2N). Every one of the N
// columns of width 1/N holds one sample, and for N a power of two every row too (a (0, m, 2)-net:
// each of the N equal elementary rectangles holds one), so an edge crossing the pixel is resolved
// to about 1/N of its area. The same set in every pixel, so one draw of the raster pass with its
// projection shifted by an offset (as TAA jitter does) takes that sample in every pixel at once.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

namespace luz {

// Sample k of n: where a view-dependent pass samples the pixel (offset in pixels from the pixel's
// top-left corner, in [0, 1)^2; (0.5, 0.5) is the centre, the only sample when n = 1) and which
// part of the pixel's direct-light samples it draws. The `count` samples index 0..count-1 of a
// pixel share one stratified set of light samples, each taking its slot index % count of it
// (shared/direct_sampling.h); a caller that goes on past count (luz view adding samples while the
// camera rests) starts a new set every count samples, seeded apart. count 1: each sample draws a
// set of its own, seeded pixel + index x pixels (sample 0 keeps the centre-sampled image's numbers).
struct PixelSample {
    glm::vec2 offset{0.5f, 0.5f};
    uint32_t index = 0;
    uint32_t count = 1;
};

// The n Hammersley positions, sample 0 first (n >= 1), each with count n.
std::vector<PixelSample> subpixelSamples(uint32_t n);

// What the ray pass hands the direct light for a sample (the same on both devices): the seed base
// added to the pixel's index y * width + x (the set's number x pixels: 0 for the first set), and
// the sample's slot in its set.
uint32_t directSeedBase(const PixelSample& sample, uint32_t pixels);
uint32_t directSlot(const PixelSample& sample);
uint32_t directSlots(const PixelSample& sample);

// clipFromWorld shifted so that the rasterizer's pixel centres sample the point `offset` of
// each pixel of a width x height image instead (a translation in normalised device coordinates).
glm::mat4 jitteredClipFromWorld(const glm::mat4& clipFromWorld, glm::vec2 offset, uint32_t width, uint32_t height);

}  // namespace luz
