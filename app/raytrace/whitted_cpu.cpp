// Whitted's ray tree (Whitted 1980) walked with an explicit stack: I = I_local + k_r I_r + k_t I_t.
// Fresnel dielectrics and constant-k_r metals per CONVENTIONS.md; rows in parallel with TBB.
#include "raytrace/whitted_cpu.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "scene/materials.h"
#include "shared/ray_math.h"

namespace luz {
namespace {

float maxChannel(const glm::vec3& v) { return std::max(v.x, std::max(v.y, v.z)); }

}  // namespace

TraceStats& TraceStats::operator+=(const TraceStats& o) {
    primaryRays += o.primaryRays;
    rays += o.rays;
    reflectionRays += o.reflectionRays;
    transmissionRays += o.transmissionRays;
    totalInternalReflections += o.totalInternalReflections;
    cutByWeight += o.cutByWeight;
    cutByDepth += o.cutByDepth;
    boxTests += o.boxTests;
    triangleTests += o.triangleTests;
    cellVisits += o.cellVisits;
    shadowRays += o.shadowRays;
    shadowTriangleTests += o.shadowTriangleTests;
    highlights += o.highlights;
    directPoints += o.directPoints;
    directShadowRays += o.directShadowRays;
    directShadowTests += o.directShadowTests;
    buildSeconds += o.buildSeconds;
    traceSeconds += o.traceSeconds;
    return *this;
}

WhittedTracer::WhittedTracer(const TraceScene& scene, const TraceOptions& options)
    : scene_(scene),
      options_(options),
      caster_(scene.triangles, options.accel, scene.triangleObject),
      offsetScale_(offsetScale(scene.triangles)) {
    const PixelDirectOptions direct{options.lightSamples, options.sky};
    const bool anyHit = options.directPixel && PixelDirectLight::needsAnyHitBvh(scene, direct);
    if (!scene.lights.empty() || options.directPixel) shadows_.emplace(scene_.triangles, scene_.lights, anyHit);
    if (options.directPixel) direct_.emplace(scene_, *shadows_, direct);
    directOn_ = direct_.has_value();
}

bool WhittedTracer::traces(uint32_t triangle) const {
    return triangle < scene_.size() && (directOn_ || scene_.materials[scene_.triangleMaterial[triangle]].specular());
}

glm::vec3 WhittedTracer::trace(const Ray& primary, std::vector<Pending>& stack, TraceStats& stats,
                               std::vector<TraceSegment>* path, bool* seesEmitter, const RayHit* firstHit,
                               uint32_t pixel, LightShare share) const {
    // The tree is linear in its leaves: the result is the sum over every hit of (product of the k's
    // on the way down) x I_local there, so a stack of pending rays with their weights is enough.
    glm::vec3 sum(0.0f);
    stack.clear();
    stack.push_back({primary, glm::vec3(1.0f), 0u, SegmentKind::primary});
    if (seesEmitter) *seesEmitter = false;
    RayCounters counters;
    uint32_t shadingPoint = 0;  // diffuse hits so far: the direct light's random numbers
    while (!stack.empty()) {
        const Pending job = stack.back();
        stack.pop_back();
        RayHit hit;
        if (firstHit && job.kind == SegmentKind::primary) {
            hit = *firstHit;  // from the visibility buffer: not cast
        } else {
            ++stats.rays;
            hit = caster_.closestHit(job.ray, counters);
        }
        if (path) path->push_back({job.ray, job.weight, job.depth, job.kind, hit});
        if (!hit.hit()) {  // the ray leaves the scene: the sky's radiance (0 without one)
            sum += job.weight * options_.sky;
            continue;
        }

        const uint32_t tri = hit.triangle;
        const Material& m = scene_.materials[scene_.triangleMaterial[tri]];
        const glm::vec3 p0 = scene_.triangles.corner(tri, 0);
        const glm::vec3 p1 = scene_.triangles.corner(tri, 1);
        const glm::vec3 p2 = scene_.triangles.corner(tri, 2);
        const glm::vec3 ng = triangleNormal(p0, p1, p2);
        const float ngLength = glm::length(ng);
        if (!(ngLength > 0.0f) || !std::isfinite(ngLength)) continue;  // degenerate: no direction to shade
        const glm::vec3 normal = ng / ngLength;
        const glm::vec3 v = glm::normalize(job.ray.dir);
        const float cosDir = glm::dot(v, normal);
        const bool front = cosDir < 0.0f;
        const bool dielectric = m.dielectricWeight > 0.0f;
        // The back of a one-sided opaque surface has no patches: it neither emits nor reflects.
        if (!front && !dielectric) continue;
        if (front) {
            glm::vec3 direct(0.0f);
            if (directOn_ && scene_.diffuse(tri)) {
                // The point nudged 1e-4 of the way to the triangle's centroid: a visible point on an
                // edge where two surfaces meet (a room's corner) would let shadow and sky rays slip
                // along the neighbour's plane and out through the seam.
                const float u = hit.u + 1e-4f * (1.0f / 3.0f - hit.u), v = hit.v + 1e-4f * (1.0f / 3.0f - hit.v);
                const glm::vec3 at = (1.0f - u - v) * p0 + u * p1 + v * p2;
                ShadowStats shadow;
                direct = direct_->irradiance(at, normal, pixel, shadingPoint++, shadow, share) *
                         float(1.0 / 3.14159265358979323846);
                ++stats.directPoints;
                stats.directShadowRays += shadow.shadowRays;
                stats.directShadowTests += shadow.triangleTests;
            }
            sum += job.weight * scene_.localRadiance(tri, hit.u, hit.v, direct);
            if (seesEmitter && job.kind == SegmentKind::primary && m.emits()) *seesEmitter = true;
        }
        if (!m.specular()) continue;
        if (job.depth >= options_.maxDepth) {
            ++stats.cutByDepth;
            continue;
        }

        // Shading frame facing the incoming ray; the hit point from barycentrics (more accurate
        // than origin + t dir, as Wachter & Binder recommend). Reflection, refraction, Fresnel and
        // highlights use the interpolated shading normal n where the triangle has one and the
        // guard of shared/ray_math.h keeps it; ray origins are offset along the geometric normal.
        const glm::vec3 facing = front ? normal : -normal;
        const glm::vec3 point = (1.0f - hit.u - hit.v) * p0 + hit.u * p1 + hit.v * p2;
        // Entering when the ray meets the front (outward) side: relative index 1/n, else n.
        const float etaI = front ? 1.0f : m.ior;
        const float etaT = front ? m.ior : 1.0f;
        const float eta = etaI / etaT;
        const glm::vec3 shading = scene_.shading.at(tri, hit.u, hit.v);
        const glm::vec3 n = shared::raySpecularNormal(v, facing, front ? shading : -shading, dielectric ? eta : 0.0f);
        // k_r, k_t and Snell's direction (Fresnel for dielectrics), the device's and the extended
        // form factors' own split (shared/ray_math.h).
        const shared::RaySpecularSplit split =
            shared::raySpecularSplit(v, n, etaI, etaT, m.metalReflectance, m.dielectricWeight, m.transmissionTint);
        if (split.totalInternal) ++stats.totalInternalReflections;  // all of it goes to reflection
        const glm::vec3 kr = split.kr, kt = split.kt, transmitted = split.transmitted;
        if (shadows_ && maxChannel(job.weight * kr) >= options_.minWeight)
            sum += job.weight * highlights(point, facing, n, -v, kr, m.roughness, stats);
        // Children: transmission pushed first so reflection is walked first (order only affects
        // the summation order, which is fixed, so results stay deterministic).
        const uint32_t depth = job.depth + 1;
        const glm::vec3 wt = job.weight * kt;
        if (maxChannel(kt) > 0.0f) {
            if (maxChannel(wt) < options_.minWeight) {
                ++stats.cutByWeight;
            } else {
                ++stats.transmissionRays;
                stack.push_back({Ray{offsetRayOrigin(point, -facing, offsetScale_), transmitted, 0.0f, kRayInfinity}, wt, depth,
                                 SegmentKind::transmission});
            }
        }
        const glm::vec3 wr = job.weight * kr;
        if (maxChannel(kr) > 0.0f) {
            if (maxChannel(wr) < options_.minWeight) {
                ++stats.cutByWeight;
            } else {
                ++stats.reflectionRays;
                const glm::vec3 reflected = shared::rayMirrorDirection(v, n);
                stack.push_back({Ray{offsetRayOrigin(point, facing, offsetScale_), reflected, 0.0f, kRayInfinity}, wr, depth,
                                 SegmentKind::reflection});
            }
        }
    }
    stats.boxTests += counters.boxTests;
    stats.triangleTests += counters.triangleTests;
    stats.cellVisits += counters.cellVisits;
    return sum;
}

glm::vec3 WhittedTracer::highlights(const glm::vec3& point, const glm::vec3& facing, const glm::vec3& shading,
                                     const glm::vec3& toViewer, const glm::vec3& specular, float roughness,
                                     TraceStats& stats) const {
    const float exponent = shared::highlightExponent(roughness);
    const glm::vec3 origin = offsetRayOrigin(point, facing, offsetScale_);
    glm::vec3 sum(0.0f);
    ShadowStats shadow;
    for (uint32_t l = 0; l < shadows_->lightCount(); ++l) {
        const shared::LightSample ls = shared::punctualLightSample(shadows_->light(l), point);
        const glm::vec3 h = shared::highlightRadiance(specular, shading, toViewer, ls, exponent);
        if (!(maxChannel(h) > 0.0f)) continue;  // below the surface, outside the cone, or negligible: no ray
        if (!shadows_->visible(l, origin, ls, shadow)) continue;
        sum += h;
        ++stats.highlights;
    }
    stats.shadowRays += shadow.shadowRays;
    stats.shadowTriangleTests += shadow.triangleTests;
    return sum;
}

glm::vec3 WhittedTracer::traceRay(const Ray& ray, TraceStats* stats, std::vector<TraceSegment>* path,
                                  uint32_t pixel) const {
    std::vector<Pending> stack;
    stack.reserve(std::min(options_.maxDepth, 64u) + 2);
    TraceStats local;
    ++local.primaryRays;
    const glm::vec3 radiance = trace(ray, stack, local, path, nullptr, nullptr, pixel);
    if (stats) *stats += local;
    return radiance;
}

glm::vec3 WhittedTracer::traceFromHit(const Ray& primary, const RayHit& firstHit, TraceStats* stats,
                                      std::vector<TraceSegment>* path, uint32_t pixel, LightShare share,
                                      bool* seesEmitter) const {
    std::vector<Pending> stack;
    stack.reserve(std::min(options_.maxDepth, 64u) + 2);
    TraceStats local;
    ++local.primaryRays;
    const glm::vec3 radiance = trace(primary, stack, local, path, seesEmitter, &firstHit, pixel, share);
    if (stats) *stats += local;
    return radiance;
}

RayHit WhittedTracer::firstFrontHit(const Ray& primary, uint64_t& casts, TraceStats* stats) const {
    Ray ray = primary;
    RayCounters counters;
    RayHit hit;
    for (int layer = 0; layer < 64; ++layer) {  // bounded: a stack of coincident back faces ends it
        ++casts;
        hit = caster_.closestHit(ray, counters);
        if (!hit.hit()) break;
        const glm::vec3 ng = triangleNormal(scene_.triangles.corner(hit.triangle, 0), scene_.triangles.corner(hit.triangle, 1),
                                            scene_.triangles.corner(hit.triangle, 2));
        if (glm::dot(ng, primary.dir) < 0.0f) break;  // faces the ray: what the raster pass draws
        ray.tMin = std::max(hit.t * (1.0f + 1e-6f), std::nextafter(hit.t, kRayInfinity));
        hit = RayHit{};
    }
    if (stats) stats->boxTests += counters.boxTests, stats->triangleTests += counters.triangleTests;
    return hit;
}

ImageRGB WhittedTracer::traceImage(const Camera& camera, uint32_t width, uint32_t height, TraceStats* stats) const {
    ImageRGB image(width, height);
    image.emitterMask.assign(size_t(width) * height, 0);
    std::vector<TraceStats> rowStats(height);
    const auto start = std::chrono::steady_clock::now();
    tbb::parallel_for(tbb::blocked_range<uint32_t>(0, height), [&](const tbb::blocked_range<uint32_t>& rows) {
        std::vector<Pending> stack;
        stack.reserve(std::min(options_.maxDepth, 64u) + 2);
        for (uint32_t y = rows.begin(); y != rows.end(); ++y) {
            TraceStats& rs = rowStats[y];
            for (uint32_t x = 0; x < width; ++x) {
                const Ray ray = primaryRay(camera, width, height, float(x) + 0.5f, float(y) + 0.5f);
                bool emitter = false;
                ++rs.primaryRays;
                image.set(x, y, trace(ray, stack, rs, nullptr, &emitter, nullptr, y * width + x));
                image.emitterMask[size_t(y) * width + x] = emitter ? 1 : 0;
            }
        }
    });
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (stats) {
        TraceStats total;
        for (const TraceStats& rs : rowStats) total += rs;  // in row order: deterministic
        total.buildSeconds = caster_.buildSeconds();
        total.traceSeconds = seconds;
        *stats += total;
    }
    return image;
}

Ray primaryRay(const Camera& camera, uint32_t width, uint32_t height, float px, float py) {
    const glm::vec3 f = glm::normalize(camera.forward);
    const glm::vec3 r = glm::normalize(glm::cross(f, camera.up));
    const glm::vec3 u = glm::cross(r, f);
    const float aspect = float(width) / float(std::max(height, 1u));
    const float tanHalf = std::tan(0.5f * camera.yfov);
    const float sx = (2.0f * px / float(width) - 1.0f) * tanHalf * aspect;
    const float sy = (1.0f - 2.0f * py / float(height)) * tanHalf;
    Ray ray;
    ray.origin = camera.position;
    ray.dir = glm::normalize(f + sx * r + sy * u);
    // The raster pass clips at the near (and a finite far) plane, which are depths along f.
    const float cosF = glm::dot(ray.dir, f);
    const float znear = camera.znear > 0.0f ? camera.znear : 0.01f;
    ray.tMin = znear / cosF;
    ray.tMax = camera.zfar > znear ? camera.zfar / cosF : kRayInfinity;
    return ray;
}

ImageRGB traceImage(const TraceScene& scene, const Camera& camera, uint32_t width, uint32_t height,
                    const TraceOptions& options, TraceStats* stats) {
    return WhittedTracer(scene, options).traceImage(camera, width, height, stats);
}

glm::vec3 traceRay(const TraceScene& scene, const glm::vec3& origin, const glm::vec3& dir, const TraceOptions& options,
                   TraceStats* stats, std::vector<TraceSegment>* path) {
    return WhittedTracer(scene, options).traceRay(Ray{origin, dir, 0.0f, kRayInfinity}, stats, path);
}

}  // namespace luz
