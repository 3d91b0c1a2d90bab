// Adaptive antialiasing: which pixels to sample again, and their new samples.
#include "render/adaptive_samples.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include <tbb/parallel_for.h>

namespace luz {
namespace {

// 1e-6 of the mean of `values` (the finite ones): float residue (a device's 1e-12 where the other
// twin has 0) is no contrast, while a pixel 1e-3 as bright as the mean keeps its own.
float contrastFloor(std::span<const float> values) {
    double sum = 0.0;
    for (float v : values) sum += std::isfinite(v) ? double(v) : 0.0;
    return float(1e-6 * sum / double(std::max<size_t>(values.size(), 1)));
}

// Mitchell's test: b - a > contrast (a + b), and above the floor. Written so that an infinite range
// (a NaN or infinite sample) differs.
bool differ(float a, float b, float contrast, float floor) {
    return !(std::fabs(b - a) <= std::max(contrast * (a + b), floor));
}

}  // namespace

void SampleRange::add(const ImageRGB& image) {
    if (lo.size() != image.rgb.size()) reset(image.rgb.size() / 3);
    for (size_t i = 0; i < image.rgb.size(); ++i) {
        const float v = image.rgb[i];
        if (!std::isfinite(v)) {  // a NaN or infinite sample: the widest range, so its pixel is refined
            lo[i] = -std::numeric_limits<float>::infinity(), hi[i] = std::numeric_limits<float>::infinity();
            continue;
        }
        lo[i] = count ? std::min(lo[i], v) : v;
        hi[i] = count ? std::max(hi[i], v) : v;
    }
    ++count;
}

std::vector<uint32_t> pixelsToRefine(const SampleRange& range, float contrast) {
    std::vector<uint32_t> out;
    if (range.count < 2) return out;  // one sample cannot disagree with itself
    const float floor = contrastFloor(range.hi);
    for (size_t p = 0; 3 * p < range.lo.size(); ++p)
        for (size_t c = 0; c < 3; ++c)
            if (differ(range.lo[3 * p + c], range.hi[3 * p + c], contrast, floor)) {
                out.push_back(uint32_t(p));
                break;
            }
    return out;
}

std::vector<uint32_t> withContrastingNeighbours(std::span<const uint32_t> pixels, const ImageRGB& mean, float contrast) {
    std::vector<uint8_t> mark(size_t(mean.width) * mean.height, 0);
    for (uint32_t p : pixels) mark[p] = 1;
    const float floor = contrastFloor(mean.rgb);
    const auto pairDiffers = [&](size_t a, size_t b) {
        for (size_t c = 0; c < 3; ++c)
            if (differ(mean.rgb[3 * a + c], mean.rgb[3 * b + c], contrast, floor)) return true;
        return false;
    };
    for (uint32_t y = 0; y < mean.height; ++y)
        for (uint32_t x = 0; x < mean.width; ++x) {
            const size_t p = size_t(y) * mean.width + x;
            if (x + 1 < mean.width && pairDiffers(p, p + 1)) mark[p] = mark[p + 1] = 1;
            if (y + 1 < mean.height && pairDiffers(p, p + mean.width)) mark[p] = mark[p + mean.width] = 1;
        }
    std::vector<uint32_t> out;
    for (size_t p = 0; p < mark.size(); ++p)
        if (mark[p]) out.push_back(uint32_t(p));
    return out;
}

std::vector<uint32_t> pixelsToSampleAgain(const SampleRange& range, const ImageRGB& mean, float contrast) {
    return withContrastingNeighbours(pixelsToRefine(range, contrast), mean, contrast);
}

std::vector<PixelSample> refinementSamples(uint32_t n) {
    std::vector<PixelSample> samples = subpixelSamples(n);
    for (PixelSample& s : samples) s.index += s.count;  // the second set: seeded apart from the first
    return samples;
}

RefineStats refinePixelsByRays(const WhittedTracer& tracer, const Camera& camera, std::span<const uint32_t> pixels,
                               std::span<const PixelSample> samples, ImageRGB& image) {
    const auto t0 = std::chrono::steady_clock::now();
    RefineStats out;
    out.pixels = pixels.size();
    if (pixels.empty() || samples.empty()) return out;
    if (image.emitterMask.size() != size_t(image.width) * image.height)
        image.emitterMask.assign(size_t(image.width) * image.height, 0);
    const uint32_t imagePixels = image.width * image.height;
    constexpr size_t kChunk = 64;  // pixels per task; each task's counts kept apart, summed in order
    const size_t chunks = (pixels.size() + kChunk - 1) / kChunk;
    std::vector<TraceStats> chunkStats(chunks);
    std::vector<uint64_t> chunkCasts(chunks, 0);
    tbb::parallel_for(size_t(0), chunks, [&](size_t c) {
        for (size_t k = c * kChunk; k < std::min(pixels.size(), (c + 1) * kChunk); ++k) {
            const uint32_t p = pixels[k], x = p % image.width, y = p / image.width;
            glm::vec3 sum(0.0f);
            bool emitter = false;
            for (const PixelSample& s : samples) {
                const Ray ray = primaryRay(camera, image.width, image.height, float(x) + s.offset.x, float(y) + s.offset.y);
                // The first hit as the raster pass draws it (back faces culled), then its tree as
                // the ray pass traces it from the visibility buffer.
                const RayHit first = tracer.firstFrontHit(ray, chunkCasts[c], &chunkStats[c]);
                bool sees = false;
                sum += tracer.traceFromHit(ray, first, &chunkStats[c], nullptr, directSeedBase(s, imagePixels) + p,
                                           LightShare{directSlot(s), directSlots(s)}, &sees);
                emitter = emitter || sees;
            }
            image.set(x, y, sum * (1.0f / float(samples.size())));
            if (emitter) image.emitterMask[p] = 1;
        }
    });
    for (size_t c = 0; c < chunks; ++c) out.trace += chunkStats[c], out.primaryRays += chunkCasts[c];
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    out.trace.traceSeconds = out.seconds;
    return out;
}

void takeRefinedPixels(const ImageRGB& refined, std::span<const uint32_t> pixels, ImageRGB& image) {
    if (image.emitterMask.size() != size_t(image.width) * image.height)
        image.emitterMask.assign(size_t(image.width) * image.height, 0);
    for (uint32_t p : pixels) {
        for (size_t c = 0; c < 3; ++c) image.rgb[3 * size_t(p) + c] = refined.rgb[3 * size_t(p) + c];
        if (!refined.emitterMask.empty() && refined.emitterMask[p]) image.emitterMask[p] = 1;
    }
}

}  // namespace luz
