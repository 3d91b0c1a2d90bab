// Shadow rays towards punctual lights: through each point or spot light's light buffer (Haines &
// Greenberg 1986), and through a BVH for directional lights (rays to infinity), built only when the
// scene has one. Made only for scenes with punctual lights (a light-free scene builds nothing).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "raytrace/accel/bvh.h"
#include "raytrace/accel/light_buffer.h"
#include "raytrace/light/punctual_lights.h"
#include "raytrace/accel/ray.h"
#include "scene/scene.h"

namespace luz {

struct ShadowStats {
    uint64_t shadowRays = 0;
    uint64_t triangleTests = 0;  // ray-triangle tests of those rays (light-buffer lists, or BVH leaves)
    uint64_t boxTests = 0;       // BVH nodes (directional lights only)
    uint64_t occluded = 0;

    double testsPerShadowRay() const { return shadowRays ? double(triangleTests) / double(shadowRays) : 0.0; }
    ShadowStats& operator+=(const ShadowStats& o) {
        shadowRays += o.shadowRays, triangleTests += o.triangleTests, boxTests += o.boxTests, occluded += o.occluded;
        return *this;
    }
};

// Shadow rays end this short of a point light (relative to the distance), so a surface through the
// light's own position does not shadow it.
constexpr float kShadowRayEnd = 1.0f - 1.0f / 1048576.0f;

class ShadowTester {
public:
    // Keeps a reference to soup, which must outlive the tester. anyHitBvh: build the BVH even
    // without a directional light (the per-pixel direct light's rays to emitters and the sky).
    ShadowTester(const TriangleSoup& soup, std::span<const PunctualLight> lights, bool anyHitBvh = false);

    // Whether the segment from origin to target (both already moved off their surfaces) is clear,
    // through the BVH (built with anyHitBvh or for a directional light); target = kRayInfinity
    // along a direction: use visibleAlong.
    bool segmentClear(const glm::vec3& origin, const glm::vec3& target, ShadowStats& stats) const;
    bool visibleAlong(const glm::vec3& origin, const glm::vec3& direction, ShadowStats& stats) const;

    // Whether light `light` reaches `origin` (a point already moved off its surface, e.g. by
    // offsetRayOrigin) along sample.direction, sample being punctualLightSample() of that light there.
    bool visible(uint32_t light, const glm::vec3& origin, const shared::LightSample& sample, ShadowStats& stats) const;

    size_t lightCount() const { return data_.size(); }
    const shared::PunctualLightData& light(uint32_t i) const { return data_[i]; }
    const std::vector<LightBuffer>& lightBuffers() const { return buffers_; }  // empty entries: directional
    const Bvh& bvh() const { return bvh_; }  // directional lights' and any-hit rays (empty without either)
    double buildSeconds() const { return buildSeconds_; }

private:
    const TriangleSoup* soup_;
    std::vector<shared::PunctualLightData> data_;
    std::vector<LightBuffer> buffers_;  // one per light; empty for directional lights
    Bvh bvh_;                           // built only for directional lights
    double buildSeconds_ = 0.0;
};

}  // namespace luz
