// luz view's ray pass on the CPU twin (see host_ray_pass.h).
#include "view/host_ray_pass.h"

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
    epoch_ = 1, cursor_ = 0;
}

ReflectionPassStats HostRayPass::run(const WhittedTracer& tracer, ImageRGB& image,
                                     std::span<const VisibilitySample> visibility, const Camera& camera,
                                     bool viewChanged, bool allPixels, bool complete) {
    const uint32_t w = image.width, h = image.height;
    if (visibility.size() != size_t(w) * h)
        throw Error(strf("view ray pass: visibility buffer of %zu samples for a %u x %u image", visibility.size(), w, h));
    if (w != width_ || h != height_) resize(w, h);
    else if (viewChanged && ++epoch_ == 0) resize(w, h);  // 2^32 views: the stamps start again
    else if (viewChanged) cursor_ = 0;
    const auto t0 = Clock::now();
    const TraceScene& scene = tracer.scene();
    auto specular = [&](uint32_t triangle) { return scene.materials[scene.triangleMaterial[triangle]].specular(); };
    auto traceAt = [&](uint32_t p, TraceStats& stats) {
        const uint32_t x = p % w, y = p / w;
        const Ray ray = primaryRay(camera, w, h, float(x) + 0.5f, float(y) + 0.5f);
        return tracer.traceFromHit(ray, firstHitFromVisibility(scene, ray, visibility[p]), &stats, nullptr, p);
    };
    ReflectionPassStats out;

    // Every specular pixel (as luz render's composite): traced once a view, kept while it rests.
    std::vector<TraceStats> rowStats(h);
    std::vector<size_t> rowSpecular(h, 0);
    tbb::parallel_for(uint32_t(0), h, [&](uint32_t y) {
        for (uint32_t x = 0; x < w; ++x) {
            const uint32_t p = y * w + x;
            const VisibilitySample& s = visibility[p];
            if (!s.hit() || s.triangle >= scene.size() || !specular(s.triangle)) continue;
            if (stamp_[p] != epoch_) {
                cache_[p] = traceAt(p, rowStats[y]);
                stamp_[p] = epoch_;
                ++rowSpecular[y];
            }
            image.set(x, y, cache_[p]);
        }
    });
    for (uint32_t y = 0; y < h; ++y) out.trace += rowStats[y], out.specularPixels += rowSpecular[y];
    out.tracedPixels = out.specularPixels;

    // The diffuse pixels this view still lacks, in dither order, until the budget is spent.
    auto diffuse = [&](uint32_t p) {
        const VisibilitySample& s = visibility[p];
        return s.hit() && s.triangle < scene.size() && !specular(s.triangle) && tracer.traces(s.triangle);
    };
    if (allPixels) {
        const auto start = Clock::now();
        std::vector<uint32_t> batch;
        std::vector<TraceStats> batchStats;
        while (cursor_ < order_.size()) {
            batch.clear();
            for (; cursor_ < order_.size() && batch.size() < kBatch; ++cursor_)
                if (diffuse(order_[cursor_]) && stamp_[order_[cursor_]] != epoch_) batch.push_back(order_[cursor_]);
            batchStats.assign(batch.size(), TraceStats{});
            tbb::parallel_for(size_t(0), batch.size(), [&](size_t k) {
                cache_[batch[k]] = traceAt(batch[k], batchStats[k]);
                stamp_[batch[k]] = epoch_;
            });
            for (const TraceStats& s : batchStats) out.trace += s;
            out.tracedPixels += batch.size();
            if (!complete && std::chrono::duration<double, std::milli>(Clock::now() - start).count() >= budgetMs_)
                break;
        }
    }
    diffusePixels_ = tracedDiffuse_ = 0;
    if (allPixels)
        for (uint32_t p = 0; p < w * h; ++p) {
            if (!diffuse(p)) continue;
            ++diffusePixels_;
            if (stamp_[p] != epoch_) continue;
            ++tracedDiffuse_;
            image.set(p % w, p / w, cache_[p]);
        }
    out.trace.traceSeconds = std::chrono::duration<double>(Clock::now() - t0).count();
    out.seconds = out.trace.traceSeconds;
    return out;
}

}  // namespace luz::view
