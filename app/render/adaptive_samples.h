// Adaptive antialiasing (--refine-spp N): after the --spp samples of every pixel, the pixels whose
// samples disagree are sampled again, at N points of a set of their own. Whitted (1980, "An
// Improved Illumination Model for Shaded Display") subdivided a pixel whose corners differed;
// Mitchell (1987, "Generating Antialiased Images at Low Sampling Densities") made the test a
// contrast, (max - min) / (max + min) per channel, which finds what --direct pixel leaves noisy or
// aliased alike: silhouettes and shading edges, where the samples see different surfaces, and
// penumbrae, where their shadow rays see different parts of an emitter.
//
// A refined pixel takes the mean of its N new samples alone, drawn from a light-sample set seeded
// apart from the first (the second set of render/raster/subpixel.h's seeding), so its value does
// not depend on the samples that chose it: it is what `--spp N` with N / spp times the light
// samples gives that pixel. What deciding from the first samples still biases is only the pixels
// it leaves alone: one whose first samples all missed a feature (Kirk & Arvo 1991, "Unbiased
// Sampling Techniques for Image Synthesis"), which the benchmark's error against the reference
// measures (docs/antialiasing.md).
//
// The pixels: those whose own samples differ, and both pixels of any pair of neighbours whose means
// differ as much (an edge between their samples).
//
// On the CPU the new samples are primary rays through the ray pass's BVH at the refined pixels only
// (with --direct pixel the ray pass shades every visible pixel; the raster pass gives only the first
// hit, which a primary ray finds the same, back faces passed through as the raster pass culls
// them). On the device the raster pass runs over the whole image at the N new points and the ray
// pass at the refined pixels: a GPU's raster pass costs little next to lavapipe's.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "raytrace/whitted_cpu.h"
#include "render/image.h"
#include "render/raster/subpixel.h"
#include "render/refine_options.h"

namespace luz {

// The per-pixel, per-channel least and greatest value over a pixel's samples so far.
struct SampleRange {
    std::vector<float> lo, hi;
    void reset(size_t pixels) { lo.assign(3 * pixels, 0.0f), hi.assign(3 * pixels, 0.0f), count = 0; }
    void add(const ImageRGB& image);
    uint32_t count = 0;
};

// The pixels (y * width + x, ascending) whose samples differ by more than `contrast` in a channel
// (max - min > contrast (max + min)), and by more than 1e-6 of the image's mean.
std::vector<uint32_t> pixelsToRefine(const SampleRange& range, float contrast);

// `pixels` and both pixels of every pair of 4-neighbours whose means (`mean`, the image of the
// samples so far) differ by the same contrast (ascending): a feature between two pixels' samples
// (an edge in the quarter-pixel gap between one pixel's last sample column and the next one's
// first, the dark tail of a penumbra whose few light samples all missed the emitter) is found from
// the neighbour that saw it.
std::vector<uint32_t> withContrastingNeighbours(std::span<const uint32_t> pixels, const ImageRGB& mean, float contrast);

// The rule luz render and luz view refine by: pixelsToRefine, withContrastingNeighbours.
std::vector<uint32_t> pixelsToSampleAgain(const SampleRange& range, const ImageRGB& mean, float contrast);

// The N samples of a refined pixel: the N-point Hammersley set, seeded as the second set of
// `--spp N` (directSeedBase: one image's pixels past the first set's).
std::vector<PixelSample> refinementSamples(uint32_t n);

struct RefineStats {
    size_t pixels = 0;
    // The trees' rays and shadow rays (TraceStats::rays without the first hits, which the device takes
    // from its raster pass as every sample's are: so "rays" counts the same on both).
    TraceStats trace;
    uint64_t primaryRays = 0;  // the CPU twin's first hits, cast through the BVH (and past back faces)
    double seconds = 0.0;
};

// The CPU twin: each pixel in `pixels` of `image` (width x height, the camera's) set to the mean of
// primary rays through the tracer at `samples`, its emitter mask ORed with theirs. Rows of pixels in
// parallel; the image does not depend on the thread count.
RefineStats refinePixelsByRays(const WhittedTracer& tracer, const Camera& camera, std::span<const uint32_t> pixels,
                               std::span<const PixelSample> samples, ImageRGB& image);

// The device's: `image`'s pixels in `pixels` taken from `refined` (the mean of the new samples over
// the whole image), emitter masks ORed.
void takeRefinedPixels(const ImageRGB& refined, std::span<const uint32_t> pixels, ImageRGB& image);

}  // namespace luz
