// Unidirectional path tracing with next-event estimation and MIS (Veach & Guibas 1995) over luz's
// diffuse + ideal specular model; the specular decisions copy raytrace/whitted_cpu.cpp line by line.
#include "pathtrace/path_tracer.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <numbers>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/error.h"
#include "core/strings.h"
#include "raytrace/light/punctual_lights.h"
#include "raytrace/whitted_cpu.h"
#include "scene/materials.h"
#include "shared/ray_math.h"

namespace luz {
namespace {

constexpr float kPi = std::numbers::pi_v<float>;

float mean3(const glm::vec3& v) { return (v.x + v.y + v.z) / 3.0f; }

// Duff et al. 2017, "Building an Orthonormal Basis, Revisited".
void orthonormalBasis(const glm::vec3& n, glm::vec3& t, glm::vec3& b) {
    const float sign = std::copysign(1.0f, n.z);
    const float a = -1.0f / (sign + n.z);
    const float c = n.x * n.y * a;
    t = glm::vec3(1.0f + sign * n.x * n.x * a, sign * c, -sign * n.x);
    b = glm::vec3(c, sign + n.y * n.y * a, -n.y);
}

// Cosine-weighted direction about n (Malley's method): pdf cos / pi.
glm::vec3 cosineSample(const glm::vec3& n, float u1, float u2) {
    glm::vec3 t, b;
    orthonormalBasis(n, t, b);
    const float r = std::sqrt(u1), phi = 2.0f * kPi * u2;
    const float z = std::sqrt(std::max(0.0f, 1.0f - u1));
    return glm::normalize(r * std::cos(phi) * t + r * std::sin(phi) * b + z * n);
}

// Uniform point on a triangle (Turk 1990 / PBRT's square-root warp).
glm::vec3 uniformTrianglePoint(const glm::vec3& p0, const glm::vec3& p1, const glm::vec3& p2, float u1, float u2) {
    const float su = std::sqrt(u1);
    const float b0 = 1.0f - su, b1 = u2 * su;
    return b0 * p0 + b1 * p1 + (1.0f - b0 - b1) * p2;
}

float powerHeuristic(float a, float b) {
    const float a2 = a * a, b2 = b * b;
    return a2 + b2 > 0.0f ? a2 / (a2 + b2) : 0.0f;
}

TriangleSoup soupOf(const Scene& scene, std::vector<uint32_t>& triangleMaterial, ShadingNormalTable& shading) {
    TriangleSoup soup;
    std::vector<std::array<glm::vec3, 3>> corners;  // the NORMALs of each soup triangle ((0, 0, 0): none)
    for (const TriangleMesh& mesh : scene.meshes) {
        if (mesh.material >= scene.materials.size())
            throw Error(strf("%s: mesh '%s' has material %u of %zu", scene.source.string().c_str(), mesh.name.c_str(),
                             mesh.material, scene.materials.size()));
        for (size_t k = 0; k + 2 < mesh.indices.size(); k += 3) {
            glm::vec3 p[3];
            for (int c = 0; c < 3; ++c) {
                const uint32_t i = mesh.indices[k + c];
                if (i >= mesh.positions.size())
                    throw Error(strf("%s: mesh '%s' index %u out of range", scene.source.string().c_str(),
                                     mesh.name.c_str(), i));
                p[c] = mesh.positions[i];
            }
            const float area = 0.5f * glm::length(triangleNormal(p[0], p[1], p[2]));
            if (!(area > 0.0f) || !std::isfinite(area)) continue;  // the patch mesh drops these too
            soup.corners.insert(soup.corners.end(), p, p + 3);
            triangleMaterial.push_back(mesh.material);
            // The Whitted pass's shading normals: specular triangles with NORMALs only.
            std::array<glm::vec3, 3> n{glm::vec3(0.0f), glm::vec3(0.0f), glm::vec3(0.0f)};
            if (!mesh.normals.empty() && scene.materials[mesh.material].specular())
                for (int c = 0; c < 3; ++c) n[c] = mesh.normals[mesh.indices[k + c]];
            corners.push_back(n);
        }
    }
    soup.flags.assign(soup.size(), 0u);  // both sides can be hit: sidedness is decided per material
    for (uint32_t t = 0; t < soup.size(); ++t)
        if (corners[t][0] != glm::vec3(0.0f))
            shading.set(t, soup.size(), corners[t].data(),
                        glm::normalize(triangleNormal(soup.corner(t, 0), soup.corner(t, 1), soup.corner(t, 2))));
    return soup;
}

}  // namespace

PathTracer::PathTracer(const Scene& scene, const PathTraceOptions& options)
    : scene_(scene),
      options_(options),
      triangleMaterial_(),
      caster_(soupOf(scene, triangleMaterial_, shading_), options.accel),
      lights_(punctualLightData(scene.lights)),
      offsetScale_(offsetScale(caster_.soup())) {
    const TriangleSoup& soup = caster_.soup();
    emitterAreaPdf_.assign(soup.size(), 0.0f);
    std::vector<double> weight;
    for (uint32_t t = 0; t < soup.size(); ++t) {
        const Material& m = scene_.materials[triangleMaterial_[t]];
        if (!m.emits()) continue;
        const float area = 0.5f * glm::length(triangleNormal(soup.corner(t, 0), soup.corner(t, 1), soup.corner(t, 2)));
        emitters_.push_back({t, area});
        const glm::vec3& le = m.emittedRadiance;
        weight.push_back(double(area) * double(le.x + le.y + le.z) * (m.doubleSided ? 2.0 : 1.0));
    }
    double total = 0.0;
    for (double w : weight) total += w;
    double running = 0.0;
    for (size_t e = 0; e < emitters_.size(); ++e) {
        const double p = weight[e] / total;
        running += weight[e];
        emitterCdf_.push_back(e + 1 == emitters_.size() ? 1.0f : float(running / total));
        emitterAreaPdf_[emitters_[e].triangle] = float(p / double(emitters_[e].area));
    }
}

uint32_t PathTracer::pickEmitter(float u) const {
    const auto it = std::upper_bound(emitterCdf_.begin(), emitterCdf_.end(), u);
    return uint32_t(std::min<size_t>(size_t(it - emitterCdf_.begin()), emitters_.size() - 1));
}

glm::dvec3 PathTracer::sample(const Ray& primary, Pcg32& rng, uint64_t& rays, bool* seesEmitter) const {
    const TriangleSoup& soup = caster_.soup();
    const bool lightStrategy = options_.lightSampling != LightSampling::bsdfOnly && !emitters_.empty();
    glm::dvec3 sum(0.0);
    glm::vec3 throughput(1.0f);
    Ray ray = primary;
    bool afterDiffuse = false;   // `ray` was sampled from a diffuse lobe (else primary or specular)
    float diffusePdf = 0.0f;     // its solid-angle density under the BSDF strategy
    RayCounters counters;
    if (seesEmitter) *seesEmitter = false;
    for (uint32_t hitIndex = 0; hitIndex < options_.maxHits; ++hitIndex) {
        ++rays;
        const RayHit hit = caster_.closestHit(ray, counters);
        if (!hit.hit()) {  // leaves the scene: the sky's radiance arrives from there, if it has one
            if (options_.sky > 0.0f) {
                sum += glm::dvec3(throughput * options_.sky);
                if (hitIndex == 0 && seesEmitter) *seesEmitter = true;
            }
            break;
        }
        const uint32_t tri = hit.triangle;
        const Material& m = scene_.materials[triangleMaterial_[tri]];
        const glm::vec3 p0 = soup.corner(tri, 0), p1 = soup.corner(tri, 1), p2 = soup.corner(tri, 2);
        const glm::vec3 normal = glm::normalize(triangleNormal(p0, p1, p2));
        const glm::vec3 v = glm::normalize(ray.dir);
        const float cosDir = glm::dot(v, normal);
        const bool dielectric = m.dielectricWeight > 0.0f;
        // A doubleSided material has a surface (a patch, in the radiosity mesh) on each side; the
        // Whitted pass meets its front-facing twin, so it is always "front" (and always entered).
        const bool front = cosDir < 0.0f || m.doubleSided;
        if (!front && !dielectric) break;  // the back of a one-sided opaque surface is black
        const glm::vec3 facing = cosDir < 0.0f ? normal : -normal;
        const glm::vec3 point = (1.0f - hit.u - hit.v) * p0 + hit.u * p1 + hit.v * p2;

        if (front && m.emits()) {
            if (hitIndex == 0 && seesEmitter) *seesEmitter = true;
            float w = 1.0f;  // primary and specular rays: the only strategy that finds this light
            if (afterDiffuse && lightStrategy) {
                if (options_.lightSampling == LightSampling::lightOnly) {
                    w = 0.0f;
                } else {
                    const glm::vec3 d = point - ray.origin;
                    const float cosLight = std::max(-glm::dot(v, facing), 1e-12f);
                    w = powerHeuristic(diffusePdf, emitterAreaPdf_[tri] * glm::dot(d, d) / cosLight);
                }
            }
            sum += glm::dvec3(w * throughput * m.emittedRadiance);
        }

        // The lobes of CONVENTIONS.md: diffuse rho on the front side, and the Whitted pass's k_r, k_t.
        const glm::vec3 rho = front ? m.rho : glm::vec3(0.0f);
        glm::vec3 kr = m.metalReflectance;
        glm::vec3 kt(0.0f);
        glm::vec3 transmitted(0.0f);
        // The specular lobes about the Whitted pass's shading normal n (shared/ray_math.h's guard).
        const float etaI = front ? 1.0f : m.ior;
        const float etaT = front ? m.ior : 1.0f;
        const float eta = etaI / etaT;
        const glm::vec3 shading = shading_.at(tri, hit.u, hit.v);
        const glm::vec3 n = shared::raySpecularNormal(v, facing, cosDir < 0.0f ? shading : -shading, dielectric ? eta : 0.0f);
        const float cosI = std::min(-glm::dot(v, n), 1.0f);
        if (dielectric) {
            const float k = 1.0f - eta * eta * (1.0f - cosI * cosI);
            float fresnel = 1.0f;
            if (k > 0.0f) fresnel = fresnelDielectric(cosI, etaI, etaT);
            if (fresnel >= 1.0f) {
                fresnel = 1.0f;
            } else {
                transmitted = glm::normalize(eta * v + (eta * cosI - std::sqrt(k)) * n);
                kt = m.dielectricWeight * (1.0f - fresnel) * m.transmissionTint;
            }
            kr += glm::vec3(m.dielectricWeight * fresnel);
        }
        const float pd = mean3(rho), pr = mean3(kr), pt = mean3(kt);
        const glm::vec3 origin = offsetRayOrigin(point, facing, offsetScale_);

        // The Whitted pass's highlight of each punctual light at a specular hit (shared/punctual.h's
        // normalised Blinn-Phong lobe, weighted by k_r): delta lights, so next-event estimation only.
        if (pr > 0.0f && !lights_.empty()) {
            const float exponent = shared::highlightExponent(m.roughness);
            for (const shared::PunctualLightData& light : lights_) {
                const shared::LightSample ls = shared::punctualLightSample(light, point);
                const glm::vec3 h = shared::highlightRadiance(kr, n, -v, ls, exponent);
                if (!(h.x + h.y + h.z > 0.0f)) continue;
                const Ray shadow = ls.distance < 0.0f
                                       ? Ray{origin, ls.direction, 0.0f, kRayInfinity}
                                       : Ray{origin, glm::vec3(light.positionType) - origin, 0.0f, 1.0f};
                ++rays;
                if (!caster_.anyHit(shadow, counters)) sum += glm::dvec3(throughput * h);
            }
        }

        // Next-event estimation: one point on one emitter, shadow ray, weighted against the chance
        // that the diffuse lobe would have found the same direction.
        if (pd > 0.0f && lightStrategy) {
            const Emitter& e = emitters_[pickEmitter(rng.uniform())];
            const float u1 = rng.uniform(), u2 = rng.uniform();
            const glm::vec3 q0 = soup.corner(e.triangle, 0), q1 = soup.corner(e.triangle, 1),
                            q2 = soup.corner(e.triangle, 2);
            const glm::vec3 y = uniformTrianglePoint(q0, q1, q2, u1, u2);
            const glm::vec3 ny = glm::normalize(triangleNormal(q0, q1, q2));
            const Material& light = scene_.materials[triangleMaterial_[e.triangle]];
            const glm::vec3 toLight = y - origin;
            const float d2 = glm::dot(toLight, toLight);
            const glm::vec3 wi = toLight / std::sqrt(d2);
            const float cosX = glm::dot(wi, facing);
            float cosY = -glm::dot(wi, ny);
            if (light.doubleSided) cosY = std::abs(cosY);
            if (cosX > 0.0f && cosY > 0.0f && d2 > 0.0f) {
                const glm::vec3 target = offsetRayOrigin(y, glm::dot(ny, wi) < 0.0f ? ny : -ny, offsetScale_);
                ++rays;
                if (!caster_.anyHit(Ray{origin, target - origin, 0.0f, 1.0f}, counters)) {
                    const float lightPdf = emitterAreaPdf_[e.triangle] * d2 / cosY;
                    const float w = options_.lightSampling == LightSampling::mis
                                        ? powerHeuristic(lightPdf, pd * cosX / kPi)
                                        : 1.0f;
                    sum += glm::dvec3(w * throughput * (rho / kPi) * light.emittedRadiance * (cosX / lightPdf));
                }
            }
        }

        // Punctual lights: a delta in direction, so next-event estimation is the only strategy.
        if (pd > 0.0f) {
            for (const shared::PunctualLightData& light : lights_) {
                const shared::LightSample ls = shared::punctualLightSample(light, point);
                const float cosX = glm::dot(ls.direction, facing);
                if (!(cosX > 0.0f) || ls.irradiance == glm::vec3(0.0f)) continue;
                const Ray shadow = ls.distance < 0.0f
                                       ? Ray{origin, ls.direction, 0.0f, kRayInfinity}
                                       : Ray{origin, glm::vec3(light.positionType) - origin, 0.0f, 1.0f};
                ++rays;
                if (!caster_.anyHit(shadow, counters))
                    sum += glm::dvec3(throughput * (rho / kPi) * ls.irradiance * cosX);
            }
        }

        // One lobe, chosen with probability its mean weight; the rest of the unit interval is
        // absorption (Russian roulette by albedo: unbiased, the weight is divided by the choice's
        // probability).
        const float u = rng.uniform();
        if (u < pd) {
            const glm::vec3 dir = cosineSample(facing, rng.uniform(), rng.uniform());
            const float cosOut = glm::dot(dir, facing);
            if (!(cosOut > 0.0f)) break;
            throughput *= rho / pd;
            diffusePdf = pd * cosOut / kPi;
            afterDiffuse = true;
            ray = Ray{origin, dir, 0.0f, kRayInfinity};
        } else if (u < pd + pr) {
            throughput *= kr / pr;
            afterDiffuse = false;
            ray = Ray{origin, shared::rayMirrorDirection(v, n), 0.0f, kRayInfinity};
        } else if (u < pd + pr + pt) {
            throughput *= kt / pt;
            afterDiffuse = false;
            ray = Ray{offsetRayOrigin(point, -facing, offsetScale_), transmitted, 0.0f, kRayInfinity};
        } else {
            break;
        }
    }
    return sum;
}

PixelEstimate PathTracer::estimate(const Ray& ray, uint64_t stream, uint64_t* rays) const {
    return estimate(ray, stream, rays, nullptr);
}

PixelEstimate PathTracer::estimate(const Ray& ray, uint64_t stream, uint64_t* rays, bool* seesEmitter) const {
    Pcg32 rng(options_.seed, stream);
    const uint32_t n = std::max(options_.samplesPerPixel, 1u);
    // Welford's running mean and sum of squared deviations (no cancellation in bright pixels).
    glm::dvec3 mean(0.0), m2(0.0);
    uint64_t count = 0;
    for (uint32_t s = 0; s < n; ++s) {
        const glm::dvec3 x = sample(ray, rng, count, s == 0 ? seesEmitter : nullptr);
        const glm::dvec3 delta = x - mean;
        mean += delta / double(s + 1);
        m2 += delta * (x - mean);
    }
    if (rays) *rays += count;
    PixelEstimate e;
    e.mean = mean;
    if (n > 1) e.standardError = glm::sqrt(m2 / (double(n) * double(n - 1)));
    return e;
}

glm::vec2 PathTracer::pixelPoint(uint32_t s, uint32_t n, Pcg32& rng) {
    const float u0 = rng.uniform(), u1 = rng.uniform();
    const uint32_t side = uint32_t(std::sqrt(double(n)) + 0.5);
    if (side * side == n) return {(float(s % side) + u0) / float(side), (float(s / side) + u1) / float(side)};
    return {(float(s) + u0) / float(n), u1};
}

PixelEstimate PathTracer::estimatePixel(const Camera& camera, uint32_t width, uint32_t height, uint32_t x, uint32_t y,
                                        uint64_t* rays, bool* seesEmitter) const {
    Pcg32 rng(options_.seed, uint64_t(y) * width + x);
    const uint32_t n = std::max(options_.samplesPerPixel, 1u);
    glm::dvec3 mean(0.0), m2(0.0);
    uint64_t count = 0;
    bool anyEmitter = false;
    for (uint32_t s = 0; s < n; ++s) {
        const glm::vec2 at = pixelPoint(s, n, rng);
        const Ray ray = primaryRay(camera, width, height, float(x) + at.x, float(y) + at.y);
        bool emitter = false;
        const glm::dvec3 v = sample(ray, rng, count, &emitter);
        anyEmitter = anyEmitter || emitter;
        const glm::dvec3 delta = v - mean;
        mean += delta / double(s + 1);
        m2 += delta * (v - mean);
    }
    if (rays) *rays += count;
    if (seesEmitter) *seesEmitter = anyEmitter;
    PixelEstimate e;
    e.mean = mean;
    // The spread of all samples about the pixel mean: with strata it overstates the standard error
    // of the stratified mean (the strata's own differences are counted as noise), a safe bound.
    if (n > 1) e.standardError = glm::sqrt(m2 / (double(n) * double(n - 1)));
    return e;
}

PathTraceImage PathTracer::render(const Camera& camera, uint32_t width, uint32_t height) const {
    PathTraceImage out;
    out.radiance = ImageRGB(width, height);
    out.radiance.emitterMask.assign(size_t(width) * height, 0);
    out.standardError = ImageRGB(width, height);
    out.samplesPerPixel = std::max(options_.samplesPerPixel, 1u);
    std::vector<uint64_t> rowRays(height, 0);
    const auto start = std::chrono::steady_clock::now();
    tbb::parallel_for(tbb::blocked_range<uint32_t>(0, height), [&](const tbb::blocked_range<uint32_t>& rows) {
        for (uint32_t y = rows.begin(); y != rows.end(); ++y) {
            for (uint32_t x = 0; x < width; ++x) {
                bool emitter = false;
                const PixelEstimate e = estimatePixel(camera, width, height, x, y, &rowRays[y], &emitter);
                out.radiance.set(x, y, glm::vec3(e.mean));
                out.standardError.set(x, y, glm::vec3(e.standardError));
                out.radiance.emitterMask[size_t(y) * width + x] = emitter ? 1 : 0;
            }
        }
    });
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    for (uint64_t r : rowRays) out.rays += r;
    double seSum = 0.0, relSum = 0.0;
    size_t count = 0, relCount = 0;
    for (uint32_t y = 0; y < height; ++y)
        for (uint32_t x = 0; x < width; ++x) {
            if (out.radiance.emitterMask[size_t(y) * width + x]) continue;
            const glm::vec3 se = out.standardError.at(x, y), l = out.radiance.at(x, y);
            seSum += mean3(se);
            ++count;
            if (l.x + l.y + l.z > 0.0f) relSum += double(se.x + se.y + se.z) / double(l.x + l.y + l.z), ++relCount;
        }
    out.meanStandardError = count ? seSum / double(count) : 0.0;
    out.meanRelativeStandardError = relCount ? relSum / double(relCount) : 0.0;
    return out;
}

}  // namespace luz

namespace luz {

std::vector<uint8_t> emitterPixels(const Scene& scene, const Camera& camera, uint32_t width, uint32_t height,
                                   float sky) {
    PathTraceOptions firstHits;
    firstHits.samplesPerPixel = kEmitterMaskSamples;
    firstHits.maxHits = 1;  // only the camera rays: whether they see an emitter (or the sky)
    firstHits.sky = sky;
    const std::vector<uint8_t> seen = PathTracer(scene, firstHits).render(camera, width, height).radiance.emitterMask;
    // Grown by one pixel: a pixel that an emitter covers by a sliver its points miss lies next to
    // one they do not (an emitter's image is more than a pixel across), and at L_e, hundreds of
    // times a wall's radiance, the sliver alone would dominate the error measures.
    std::vector<uint8_t> mask(seen.size(), 0);
    for (uint32_t y = 0; y < height; ++y)
        for (uint32_t x = 0; x < width; ++x) {
            if (!seen[size_t(y) * width + x]) continue;
            for (uint32_t v = y ? y - 1 : 0; v <= std::min(y + 1, height - 1); ++v)
                for (uint32_t u = x ? x - 1 : 0; u <= std::min(x + 1, width - 1); ++u) mask[size_t(v) * width + u] = 1;
        }
    return mask;
}

}  // namespace luz
