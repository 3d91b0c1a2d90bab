// Direct light at a visible point by shadow rays (`--direct pixel`), the CPU side of the
// view-dependent pass of the multi-pass methods (Shirley 1990; Chen, Rushmeier, Miller & Turner
// 1991): area emitters by stratified points on their triangles, punctual lights exactly (one
// shadow ray each, shaders/shared/punctual.h), the sky of unlit scenes by cosine-distributed
// visibility rays. The sampling itself is shaders/shared/direct_sampling.h, shared with the GPU
// tracer, so both devices draw the same points for the same pixel.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "raytrace/light/shadow_rays.h"
#include "raytrace/trace_scene.h"
#include "shared/direct_sampling.h"

namespace luz {

// The scene's emitters for sampling: one range per surface and emissive material (the triangles
// of TraceScene in its order), each with its triangles' area CDF.
struct EmitterTable {
    std::vector<shared::EmitterRange> ranges;
    std::vector<shared::EmitterEntry> entries;
    std::vector<uint32_t> triangleEmitter;  // per trace-scene triangle: its range, or kNoEmitter
    bool empty() const { return ranges.empty(); }
};
EmitterTable emitterTable(const TraceScene& scene);

// The cosine rays' BVH of the emissive triangles alone (its triangleIndices are `triangles`'
// own): a cosine ray finds the nearest emitter in it, then one shadow ray tests the way there. Most
// cosine rays miss a small light and traverse nothing else. Empty where more than half the
// triangles emit: the scene's closest hit is then the cheaper test.
Bvh emitterBvh(const TriangleSoup& triangles, const EmitterTable& table);

// The entry of an emitter whose CDF interval holds u in [0, 1), and u rescaled to [0, 1) within it.
uint32_t pickEmitterEntry(const EmitterTable& table, const shared::EmitterRange& range, float& u);

// --spp: which part of its pixel's one stratified set of light samples a subpixel sample draws
// (shared/direct_sampling.h's interleaving): the sample in `slot` of the pixel's `slots` takes
// lightSamples of the set's lightSamples x slots points per emitter (and per cosine and sky set).
// The default, slot 0 of 1, is a whole set of its own (the single-sample image, and luz view's).
struct LightShare {
    uint32_t slot = 0;
    uint32_t slots = 1;
};

struct PixelDirectOptions {
    uint32_t lightSamples = 4;  // per pixel (shading point) and emitter; sky directions likewise
    glm::vec3 sky{0.0f};        // the unlit scene's sky radiance L (0: none)
};

class PixelDirectLight {
public:
    // shadows: the tracer's tester over scene.triangles, built with its any-hit BVH when
    // needsAnyHitBvh(); both must outlive this object.
    PixelDirectLight(const TraceScene& scene, const ShadowTester& shadows, const PixelDirectOptions& options);

    // Whether the emitters' or the sky's rays need the tester's BVH.
    static bool needsAnyHitBvh(const TraceScene& scene, const PixelDirectOptions& options);

    // Direct irradiance H at `point` on a surface facing unit `normal` (the side the viewer is on),
    // for shading point `shadingPoint` (0, 1, ... in the order the ray tree meets diffuse hits) of
    // pixel `pixel`: what fixes its random numbers (every slot of `share` must pass the same pixel,
    // so they draw from one set).
    glm::vec3 irradiance(const glm::vec3& point, const glm::vec3& normal, uint32_t pixel, uint32_t shadingPoint,
                         ShadowStats& stats, LightShare share = {}) const;

    const EmitterTable& emitters() const { return emitters_; }
    const PixelDirectOptions& options() const { return options_; }

private:
    // A cosine ray's share: the emitter it reaches first, unoccluded, weighted by the MIS (with
    // that emitter's area samples at this point, from total: every emitter's bound summed).
    glm::vec3 cosineRayEmission(const glm::vec3& origin, const glm::vec3& dir, const glm::vec3& point, const glm::vec3& normal,
                                uint32_t n, uint32_t m, float total, RayCounters& counters) const;

    const TraceScene& scene_;
    const ShadowTester& shadows_;
    PixelDirectOptions options_;
    EmitterTable emitters_;
    // Per emitter entry, its triangle's unit normal: made once, not for each of the millions of
    // samples that pick the entry (the same arithmetic, so the same bits).
    std::vector<glm::vec3> entryNormal_;
    float offsetScale_ = 1.0f;
    Bvh emitterBvh_;  // emitterBvh(): empty where the cosine rays take the scene's closest hit
};

}  // namespace luz
