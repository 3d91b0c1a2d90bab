// Shadow rays through light buffers (point, spot) or a BVH (directional).
#include "raytrace/light/shadow_rays.h"

#include <algorithm>
#include <chrono>

namespace luz {

ShadowTester::ShadowTester(const TriangleSoup& soup, std::span<const PunctualLight> lights, bool anyHitBvh)
    : soup_(&soup), data_(punctualLightData(lights)) {
    const auto start = std::chrono::steady_clock::now();
    buffers_.resize(lights.size());
    for (size_t i = 0; i < lights.size(); ++i)
        if (positional(lights[i])) buffers_[i] = LightBuffer::build(soup, lights[i].position);
    if (anyHitBvh || std::any_of(lights.begin(), lights.end(), [](const PunctualLight& l) { return !positional(l); }))
        bvh_ = Bvh::build(soup);
    buildSeconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

bool ShadowTester::visible(uint32_t light, const glm::vec3& origin, const shared::LightSample& sample,
                           ShadowStats& stats) const {
    ++stats.shadowRays;
    RayCounters counters;
    bool blocked;
    if (sample.distance < 0.0f) {  // directional: towards the light, to infinity
        blocked = bvh_.anyHit(prepareRay(Ray{origin, sample.direction, 0.0f, kRayInfinity}), *soup_, counters);
    } else {
        const glm::vec3 target(data_[light].positionType);
        blocked = buffers_[light].occluded(Ray{origin, target - origin, 0.0f, kShadowRayEnd}, *soup_, counters);
    }
    stats.triangleTests += counters.triangleTests;
    stats.boxTests += counters.boxTests;
    if (blocked) ++stats.occluded;
    return !blocked;
}

bool ShadowTester::segmentClear(const glm::vec3& origin, const glm::vec3& target, ShadowStats& stats) const {
    ++stats.shadowRays;
    RayCounters counters;
    const bool blocked = bvh_.anyHit(prepareRay(Ray{origin, target - origin, 0.0f, kShadowRayEnd}), *soup_, counters);
    stats.triangleTests += counters.triangleTests;
    stats.boxTests += counters.boxTests;
    if (blocked) ++stats.occluded;
    return !blocked;
}

bool ShadowTester::visibleAlong(const glm::vec3& origin, const glm::vec3& direction, ShadowStats& stats) const {
    ++stats.shadowRays;
    RayCounters counters;
    const bool blocked = bvh_.anyHit(prepareRay(Ray{origin, direction, 0.0f, kRayInfinity}), *soup_, counters);
    stats.triangleTests += counters.triangleTests;
    stats.boxTests += counters.boxTests;
    if (blocked) ++stats.occluded;
    return !blocked;
}

}  // namespace luz
