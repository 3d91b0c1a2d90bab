// Direct light per shading point by shadow rays: emitters, punctual lights, the sky.
#include "raytrace/light/pixel_direct.h"

#include <algorithm>
#include <limits>
#include <map>
#include <utility>

namespace luz {

EmitterTable emitterTable(const TraceScene& scene) {
    // Group the emissive triangles by (surface, material), in order of first appearance.
    std::map<std::pair<uint32_t, uint32_t>, std::vector<uint32_t>> groups;
    std::vector<std::pair<uint32_t, uint32_t>> order;
    for (uint32_t t = 0; t < scene.size(); ++t) {
        const Material& m = scene.materials[scene.triangleMaterial[t]];
        if (!m.emits()) continue;
        const auto key = std::make_pair(scene.triangleObject.empty() ? 0u : scene.triangleObject[t], scene.triangleMaterial[t]);
        auto [it, added] = groups.try_emplace(key);
        if (added) order.push_back(key);
        it->second.push_back(t);
    }
    EmitterTable table;
    table.triangleEmitter.assign(scene.size(), shared::kNoEmitter);
    for (const auto& key : order) {
        const std::vector<uint32_t>& tris = groups[key];
        std::vector<double> areas;
        double total = 0.0;
        for (uint32_t t : tris) {
            const double a = 0.5 * double(glm::length(triangleNormal(scene.triangles.corner(t, 0), scene.triangles.corner(t, 1),
                                                                     scene.triangles.corner(t, 2))));
            areas.push_back(std::isfinite(a) ? a : 0.0);
            total += areas.back();
        }
        if (!(total > 0.0)) continue;
        const glm::vec3 radiance = scene.materials[key.second].emittedRadiance;
        glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
        for (uint32_t t : tris)
            for (uint32_t k = 0; k < 3; ++k) {
                lo = glm::min(lo, scene.triangles.corner(t, k));
                hi = glm::max(hi, scene.triangles.corner(t, k));
            }
        const glm::vec3 centre = 0.5f * (lo + hi);
        float radius = 0.0f;
        for (uint32_t t : tris)
            for (uint32_t k = 0; k < 3; ++k) radius = std::max(radius, glm::length(scene.triangles.corner(t, k) - centre));
        shared::EmitterRange range{uint32_t(table.entries.size()), 0u, float(total),
                                   std::max(radiance.x, std::max(radiance.y, radiance.z)), glm::vec4(centre, radius)};
        double running = 0.0;
        for (size_t k = 0; k < tris.size(); ++k) {
            if (!(areas[k] > 0.0)) continue;
            running += areas[k];
            table.entries.push_back({tris[k], float(running / total), 0.0f, 0.0f, glm::vec4(radiance, 0.0f)});
            table.triangleEmitter[tris[k]] = uint32_t(table.ranges.size());
            ++range.count;
        }
        table.entries.back().cdf = 1.0f;  // exactly: every u in [0, 1) finds an entry
        table.ranges.push_back(range);
    }
    return table;
}

Bvh emitterBvh(const TriangleSoup& triangles, const EmitterTable& table) {
    std::vector<uint32_t> emissive;
    for (uint32_t t = 0; t < triangles.size() && t < table.triangleEmitter.size(); ++t)
        if (table.triangleEmitter[t] != shared::kNoEmitter) emissive.push_back(t);
    if (emissive.empty() || 2 * emissive.size() > size_t(triangles.size())) return Bvh{};
    TriangleSoup soup;
    for (uint32_t t : emissive) {
        for (uint32_t k = 0; k < 3; ++k) soup.corners.push_back(triangles.corner(t, k));
        soup.flags.push_back(triangles.flag(t));
    }
    Bvh bvh = Bvh::build(soup);
    for (uint32_t& i : bvh.triangleIndices) i = emissive[i];  // ascending, so ties still go to the lower index
    return bvh;
}

uint32_t pickEmitterEntry(const EmitterTable& table, const shared::EmitterRange& range, float& u) {
    // Binary search for the first entry whose CDF exceeds u (the GPU's loop is the same).
    uint32_t lo = range.first, hi = range.first + range.count - 1;
    while (lo < hi) {
        const uint32_t mid = (lo + hi) / 2;
        if (table.entries[mid].cdf > u) hi = mid;
        else lo = mid + 1;
    }
    const float below = lo > range.first ? table.entries[lo - 1].cdf : 0.0f;
    const float width = table.entries[lo].cdf - below;
    u = width > 0.0f ? std::clamp((u - below) / width, 0.0f, 0.99999994f) : 0.0f;
    return lo;
}

bool PixelDirectLight::needsAnyHitBvh(const TraceScene& scene, const PixelDirectOptions& options) {
    if (options.sky != glm::vec3(0.0f)) return true;
    return std::any_of(scene.materials.begin(), scene.materials.end(), [](const Material& m) { return m.emits(); });
}

PixelDirectLight::PixelDirectLight(const TraceScene& scene, const ShadowTester& shadows, const PixelDirectOptions& options)
    : scene_(scene), shadows_(shadows), options_(options), emitters_(emitterTable(scene)),
      offsetScale_(offsetScale(scene.triangles)) {
    options_.lightSamples = std::max(options_.lightSamples, 1u);
    entryNormal_.reserve(emitters_.entries.size());
    emitterBvh_ = emitterBvh(scene.triangles, emitters_);
    for (const shared::EmitterEntry& e : emitters_.entries)
        entryNormal_.push_back(glm::normalize(triangleNormal(scene.triangles.corner(e.triangle, 0),
                                                             scene.triangles.corner(e.triangle, 1),
                                                             scene.triangles.corner(e.triangle, 2))));
}

glm::vec3 PixelDirectLight::cosineRayEmission(const glm::vec3& origin, const glm::vec3& dir, const glm::vec3& point,
                                               const glm::vec3& normal, uint32_t n, uint32_t m, float total,
                                               RayCounters& counters) const {
    const PreparedRay ray = prepareRay(Ray{origin, dir, 0.0f, kRayInfinity});
    // With few emitters, the nearest one through their own BVH, then the segment to it as an area
    // sample's shadow ray tests it (ending off the emitter's surface): the two strategies of the
    // MIS see one visibility. Where most triangles emit, the scene's closest hit is the cheaper test.
    const bool emitterFirst = !emitterBvh_.nodes.empty();
    const RayHit hit = emitterFirst ? emitterBvh_.closestHit(ray, scene_.triangles, counters)
                                    : shadows_.bvh().closestHit(ray, scene_.triangles, counters);
    if (!hit.hit() || emitters_.triangleEmitter[hit.triangle] == shared::kNoEmitter) return glm::vec3(0.0f);
    const uint32_t t = hit.triangle;
    const glm::vec3 p0 = scene_.triangles.corner(t, 0), p1 = scene_.triangles.corner(t, 1), p2 = scene_.triangles.corner(t, 2);
    const glm::vec3 y = (1.0f - hit.u - hit.v) * p0 + hit.u * p1 + hit.v * p2;
    const glm::vec3 ny = glm::normalize(triangleNormal(p0, p1, p2));
    const shared::EmitterRange& range = emitters_.ranges[emitters_.triangleEmitter[t]];
    const glm::vec3 radiance(emitters_.entries[range.first].radiance);  // one material per range
    const uint32_t samples = shared::directEmitterSamples(n, shared::directEmitterBound(point, range), total);
    const glm::vec3 term = shared::directEmitterTerm(point, normal, y, ny, radiance, range.area, samples, m);
    if (!emitterFirst || !(std::max(term.x, std::max(term.y, term.z)) > 0.0f)) return term;
    const glm::vec3 target = offsetRayOrigin(y, ny, offsetScale_);
    const bool blocked = shadows_.bvh().anyHit(prepareRay(Ray{origin, target - origin, 0.0f, kShadowRayEnd}), scene_.triangles, counters);
    return blocked ? glm::vec3(0.0f) : term;
}

glm::vec3 PixelDirectLight::irradiance(const glm::vec3& point, const glm::vec3& normal, uint32_t pixel,
                                       uint32_t shadingPoint, ShadowStats& stats, LightShare share) const {
    const glm::vec3 origin = offsetRayOrigin(point, normal, offsetScale_);
    const uint32_t n = options_.lightSamples;
    const uint32_t slots = std::max(share.slots, 1u), slot = share.slot % slots;
    glm::vec3 sum(0.0f);
    const uint32_t m = emitters_.empty() ? 0u : shared::directBsdfSamples(n);
    // Each set (an emitter's points, the cosine rays, the sky's) holds count x slots strata and
    // takes its numbers from sampleIndex + its stratum, so every slot reads the same set.
    // Every emitter's bound at this point first: how many samples each takes (direct_sampling.h).
    float total = 0.0f;
    for (const shared::EmitterRange& range : emitters_.ranges) total += shared::directEmitterBound(point, range);
    uint32_t sampleIndex = 0;  // across emitters, so each emitter has its own numbers
    for (const shared::EmitterRange& range : emitters_.ranges) {
        const uint32_t rotation = shared::directSlotRotation(pixel, shadingPoint, sampleIndex, slots);
        const uint32_t ne = shared::directEmitterSamples(n, shared::directEmitterBound(point, range), total);
        for (uint32_t j = 0; j < ne; ++j) {
            const uint32_t f = shared::directSharedIndex(j, slot, slots, rotation), s = sampleIndex + f;
            const glm::vec2 uv = shared::directEmitterStratum(f, ne * slots,
                                                              shared::directRandom(pixel, shadingPoint, s, 0u),
                                                              shared::directRandom(pixel, shadingPoint, s, 1u));
            float u = uv.x;
            const uint32_t entry = pickEmitterEntry(emitters_, range, u);
            const shared::EmitterEntry& e = emitters_.entries[entry];
            const glm::vec3 p0 = scene_.triangles.corner(e.triangle, 0), p1 = scene_.triangles.corner(e.triangle, 1),
                            p2 = scene_.triangles.corner(e.triangle, 2);
            const glm::vec3 ny = entryNormal_[entry];
            const glm::vec3 y = shared::directTrianglePoint(p0, p1, p2, u, uv.y);
            const glm::vec3 term = shared::directEmitterTerm(point, normal, y, ny, glm::vec3(e.radiance), range.area, ne, m);
            if (!(std::max(term.x, std::max(term.y, term.z)) > 0.0f)) continue;  // faces away: no ray
            if (shadows_.segmentClear(origin, offsetRayOrigin(y, ny, offsetScale_), stats)) sum += term;
        }
        sampleIndex += n * slots;
    }
    // The cosine rays: the emitter each one hits first (front side) adds its share.
    const uint32_t cosineRotation = shared::directSlotRotation(pixel, shadingPoint, sampleIndex, slots);
    for (uint32_t j = 0; j < m; ++j) {
        const uint32_t f = shared::directSharedIndex(j, slot, slots, cosineRotation), s = sampleIndex + f;
        const glm::vec2 uv = shared::directSharedStratum(f, m, slots, shared::directRandom(pixel, shadingPoint, s, 0u),
                                                         shared::directRandom(pixel, shadingPoint, s, 1u));
        const glm::vec3 dir = shared::directCosineDirection(normal, uv.x, uv.y);
        ++stats.shadowRays;
        RayCounters counters;
        const glm::vec3 radiance = cosineRayEmission(origin, dir, point, normal, n, m, total, counters);
        stats.triangleTests += counters.triangleTests;
        stats.boxTests += counters.boxTests;
        sum += radiance;
    }
    sampleIndex += m * slots;
    for (uint32_t l = 0; l < shadows_.lightCount(); ++l) {  // punctual lights: exact, one ray each
        const shared::LightSample ls = shared::punctualLightSample(shadows_.light(l), point);
        const float cosTheta = glm::dot(normal, ls.direction);
        if (!(cosTheta > 0.0f) || ls.irradiance == glm::vec3(0.0f)) continue;
        if (shadows_.visible(l, origin, ls, stats)) sum += cosTheta * ls.irradiance;
    }
    if (options_.sky != glm::vec3(0.0f)) {
        uint32_t open = 0;
        const uint32_t rotation = shared::directSlotRotation(pixel, shadingPoint, sampleIndex, slots);
        for (uint32_t j = 0; j < n; ++j) {
            const uint32_t f = shared::directSharedIndex(j, slot, slots, rotation), s = sampleIndex + f;
            const glm::vec2 uv = shared::directSharedStratum(f, n, slots,
                                                             shared::directRandom(pixel, shadingPoint, s, 0u),
                                                             shared::directRandom(pixel, shadingPoint, s, 1u));
            if (shadows_.visibleAlong(origin, shared::directCosineDirection(normal, uv.x, uv.y), stats)) ++open;
        }
        sum += options_.sky * (shared::kDirectPi * float(open) / float(n));
    }
    return sum;
}

}  // namespace luz
