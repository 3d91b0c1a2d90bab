// luz view's ray pass on the CPU twin (see host_ray_pass.h).
#include "view/rays/host_ray_pass.h"

#include <algorithm>
#include <chrono>
#include <numeric>

#include <tbb/parallel_for.h>

#include "core/error.h"
#include "core/strings.h"

namespace luz::view {
namespace {

using Clock = std::chrono::steady_clock;

}  // namespace

uint32_t bayerRank(uint32_t x, uint32_t y, uint32_t bits) {
    // Bit k of x ^ y and of y, interleaved and reversed (the recursive definition unrolled).
    uint32_t rank = 0;
    for (uint32_t k = 0; k < bits; ++k) {
        const uint32_t xy = ((x ^ y) >> k) & 1u, yk = (y >> k) & 1u;
        rank |= ((xy << 1) | yk) << (2 * (bits - 1 - k));
    }
    return rank;
}

void HostRayPass::resize(uint32_t width, uint32_t height) {
    width_ = width, height_ = height;
    const size_t pixels = size_t(width) * height;
    order_.resize(pixels);
    std::iota(order_.begin(), order_.end(), 0u);
    std::vector<uint32_t> rank(pixels);
    for (uint32_t y = 0; y < height; ++y)
        for (uint32_t x = 0; x < width; ++x) rank[size_t(y) * width + x] = bayerRank(x % kOrderBlock, y % kOrderBlock, 4);
    std::stable_sort(order_.begin(), order_.end(), [&](uint32_t a, uint32_t b) { return rank[a] < rank[b]; });
    cache_.assign(pixels, glm::vec3(0.0f));
    stamp_.assign(pixels, 0u);
    tracedIn_.assign(pixels, 0u);
    epoch_ = 1, cursor_ = 0;
}

ReflectionPassStats HostRayPass::trace(const WhittedTracer& tracer, std::span<const VisibilitySample> visibility,
                                       uint32_t w, uint32_t h, const Camera& camera, bool viewChanged, bool allPixels,
                                       bool complete, PixelSample sample) {
    if (visibility.size() != size_t(w) * h)
        throw Error(strf("view ray pass: visibility buffer of %zu samples for a %u x %u image", visibility.size(), w, h));
    if (w != width_ || h != height_) resize(w, h);
    else if (viewChanged && ++epoch_ == 0) resize(w, h);  // 2^32 views: the stamps start again
    else if (viewChanged) cursor_ = 0;
    ++call_;
    const auto t0 = Clock::now();
    const TraceScene& scene = tracer.scene();
    const uint32_t seedBase = directSeedBase(sample, w * h);
    const LightShare share{directSlot(sample), directSlots(sample)};
    auto traceAt = [&](uint32_t p, TraceStats& stats) {
        const uint32_t x = p % w, y = p / w;
        const Ray ray = primaryRay(camera, w, h, float(x) + sample.offset.x, float(y) + sample.offset.y);
        tracedIn_[p] = call_;
        stamp_[p] = epoch_;
        // Seeded, and given its share of the pixel's light samples, as luz render's composite.
        return tracer.traceFromHit(ray, firstHitFromVisibility(scene, ray, visibility[p]), &stats, nullptr,
                                   seedBase + p, share);
    };
    ReflectionPassStats out;
    kind_.assign(size_t(w) * h, Kind::none);
    for (size_t p = 0; p < kind_.size(); ++p) {
        const VisibilitySample& s = visibility[p];
        if (!s.hit() || s.triangle >= scene.size()) continue;
        if (scene.materials[scene.triangleMaterial[s.triangle]].specular()) kind_[p] = Kind::specular;
        else if (allPixels && tracer.traces(s.triangle)) kind_[p] = Kind::diffuse;
    }

    // Every specular pixel (as luz render's composite): traced once a view, kept while it rests.
    std::vector<TraceStats> rowStats(h);
    std::vector<size_t> rowSpecular(h, 0);
    tbb::parallel_for(uint32_t(0), h, [&](uint32_t y) {
        for (uint32_t p = y * w; p < (y + 1) * w; ++p)
            if (kind_[p] == Kind::specular && stamp_[p] != epoch_) cache_[p] = traceAt(p, rowStats[y]), ++rowSpecular[y];
    });
    for (uint32_t y = 0; y < h; ++y) out.trace += rowStats[y], out.specularPixels += rowSpecular[y];
    out.tracedPixels = out.specularPixels;

    // The diffuse pixels this view still lacks, in dither order, until the budget is spent.
    if (allPixels) {
        const auto start = Clock::now();
        std::vector<uint32_t> batch;
        std::vector<TraceStats> batchStats;
        while (cursor_ < order_.size()) {
            batch.clear();
            for (; cursor_ < order_.size() && batch.size() < kBatch; ++cursor_)
                if (kind_[order_[cursor_]] == Kind::diffuse && stamp_[order_[cursor_]] != epoch_) batch.push_back(order_[cursor_]);
            batchStats.assign(batch.size(), TraceStats{});
            tbb::parallel_for(size_t(0), batch.size(), [&](size_t k) { cache_[batch[k]] = traceAt(batch[k], batchStats[k]); });
            for (const TraceStats& s : batchStats) out.trace += s;
            out.tracedPixels += batch.size();
            if (!complete && std::chrono::duration<double, std::milli>(Clock::now() - start).count() >= budgetMs_)
                break;
        }
    }
    shownPixels_ = tracedShown_ = 0;
    for (size_t p = 0; p < kind_.size(); ++p)
        if (kind_[p] != Kind::none) ++shownPixels_, tracedShown_ += stamp_[p] == epoch_;
    out.trace.traceSeconds = std::chrono::duration<double>(Clock::now() - t0).count();
    out.seconds = out.trace.traceSeconds;
    return out;
}

ReflectionPassStats HostRayPass::run(const WhittedTracer& tracer, ImageRGB& image,
                                     std::span<const VisibilitySample> visibility, const Camera& camera,
                                     bool viewChanged, bool allPixels, bool complete, PixelSample sample) {
    const ReflectionPassStats out =
        trace(tracer, visibility, image.width, image.height, camera, viewChanged, allPixels, complete, sample);
    for (size_t p = 0; p < kind_.size(); ++p)
        if (kind_[p] != Kind::none && stamp_[p] == epoch_) image.set(uint32_t(p % width_), uint32_t(p / width_), cache_[p]);
    return out;
}

ReflectionPassStats HostRayPass::runList(const WhittedTracer& tracer, std::span<const VisibilitySample> visibility,
                                         uint32_t width, uint32_t height, const Camera& camera, bool viewChanged,
                                         bool allPixels, bool targetCurrent, std::vector<uint32_t>& pixels,
                                         std::vector<glm::vec4>& radiance, PixelSample sample) {
    const ReflectionPassStats out = trace(tracer, visibility, width, height, camera, viewChanged, allPixels, false, sample);
    pixels.clear(), radiance.clear();
    for (size_t p = 0; p < kind_.size(); ++p)
        if (kind_[p] != Kind::none && stamp_[p] == epoch_ && (!targetCurrent || tracedIn_[p] == call_))
            pixels.push_back(uint32_t(p)), radiance.push_back(glm::vec4(cache_[p], 1.0f));
    return out;
}

}  // namespace luz::view
