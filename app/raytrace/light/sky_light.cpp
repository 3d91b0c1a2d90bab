// Sky fractions of patches by cosine-weighted visibility rays (see sky_light.h).
#include "raytrace/light/sky_light.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

#include <tbb/blocked_range.h>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>

#include "core/error.h"
#include "core/strings.h"
#include "radiosity/form_factors/specular_paths.h"
#include "raytrace/accel/accel.h"
#include "raytrace/light/direct_light.h"

namespace luz {
namespace {

// An orthonormal basis around a unit normal (Duff et al., "Building an Orthonormal Basis,
// Revisited", JCGT 2017).
void basis(const glm::vec3& n, glm::vec3& t, glm::vec3& b) {
    const float s = n.z >= 0.0f ? 1.0f : -1.0f;
    const float a = -1.0f / (s + n.z);
    const float c = n.x * n.y * a;
    t = glm::vec3(1.0f + s * n.x * n.x * a, s * c, -s * n.x);
    b = glm::vec3(c, s + n.y * n.y * a, -n.y);
}

// A deterministic offset in [0, 1) per (patch, point, axis): the strata's rotation.
float hash01(uint32_t a, uint32_t b, uint32_t c) {
    uint32_t h = a * 0x9E3779B1u ^ (b + 0x7F4A7C15u) * 0x85EBCA77u ^ (c + 1u) * 0xC2B2AE3Du;
    h ^= h >> 16;
    h *= 0x7FEB352Du;
    h ^= h >> 15;
    h *= 0x846CA68Bu;
    h ^= h >> 16;
    return float(h >> 8) * (1.0f / 16777216.0f);
}

}  // namespace

double skyRadianceFor(const Scene& scene, double requested) {
    const bool emitters =
        std::any_of(scene.materials.begin(), scene.materials.end(), [](const Material& m) { return m.emits(); });
    return emitters || !scene.lights.empty() ? 0.0 : requested;
}

namespace {

double areaMean(const PatchMesh& mesh, const std::vector<double>& v) {
    double area = 0.0, sum = 0.0;
    for (size_t i = 0; i < mesh.size(); ++i) {
        area += double(mesh.patches[i].area);
        sum += double(mesh.patches[i].area) * v[i];
    }
    return area > 0.0 ? sum / area : 0.0;
}

}  // namespace

SkyLight computeSkyLight(const Scene& scene, const PatchMesh& mesh, const SkyOptions& options,
                         const SpecularPaths* specular) {
    SkyLight out;
    if (!(options.radiance > 0.0)) return out;
    const auto start = std::chrono::steady_clock::now();
    out.stats.added = true;
    out.stats.radiance = options.radiance;
    const RayCaster caster(shadowSoup(scene, mesh), Accel::bvh);
    const float scale = offsetScale(caster.soup());
    const uint32_t d = std::max(options.directionsPerSide, 1u);
    out.fraction.assign(mesh.size(), 0.0);
    if (specular) out.throughSpecular.assign(mesh.size(), 0.0);
    tbb::combinable<uint64_t> rays([] { return uint64_t(0); });
    tbb::parallel_for(tbb::blocked_range<size_t>(0, mesh.size(), 8), [&](const tbb::blocked_range<size_t>& r) {
        RayCounters counters;
        uint64_t& cast = rays.local();
        for (size_t i = r.begin(); i != r.end(); ++i) {
            const Patch& patch = mesh.patches[i];
            const glm::vec3 n = patch.normal;
            glm::vec3 t, b;
            basis(n, t, b);
            const std::vector<PatchSample> points = patchSamples(mesh, patch, options.pointsPerSide);
            double visible = 0.0, mirrored = 0.0;
            for (uint32_t p = 0; p < points.size(); ++p) {
                const glm::vec3 origin = offsetRayOrigin(points[p].point, n, scale);
                const float ox = hash01(uint32_t(i), p, 0), oy = hash01(uint32_t(i), p, 1);
                double open = 0.0;  // rays (their weights, through specular surfaces) that leave the scene
                double openThroughSpecular = 0.0;  // of those, after a specular bounce or more
                for (uint32_t y = 0; y < d; ++y)
                    for (uint32_t x = 0; x < d; ++x) {
                        // Malley: a uniform point on the unit disc lifted to the hemisphere is
                        // cosine-distributed; (u1, u2) -> radius sqrt(u1), angle 2 pi u2.
                        const float u1 = (float(x) + ox) / float(d), u2 = (float(y) + oy) / float(d);
                        const float radius = std::sqrt(u1), phi = 2.0f * std::numbers::pi_v<float> * u2;
                        const float z = std::sqrt(std::max(0.0f, 1.0f - u1));
                        const glm::vec3 dir = radius * std::cos(phi) * t + radius * std::sin(phi) * b + z * n;
                        if (specular) {
                            open += specular->followCell(origin, dir, 1.0, {}, cast, &openThroughSpecular);
                        } else {
                            ++cast;
                            if (!caster.anyHit(Ray{origin, dir, 0.0f, kRayInfinity}, counters)) open += 1.0;
                        }
                    }
                visible += double(points[p].weight) * open / double(d * d);
                mirrored += double(points[p].weight) * openThroughSpecular / double(d * d);
            }
            out.fraction[i] = std::clamp(visible, 0.0, 1.0);
            if (specular) out.throughSpecular[i] = std::clamp(mirrored, 0.0, out.fraction[i]);
        }
    });
    out.stats.rays = rays.combine(std::plus<uint64_t>());
    out.stats.visibleFraction = areaMean(mesh, out.fraction);
    out.stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return out;
}

SkyLight skyLightFromView(const PatchMesh& mesh, const SkyOptions& options, std::span<const double> surfaceView,
                          std::span<const double> specularSky) {
    SkyLight out;
    if (!(options.radiance > 0.0)) return out;
    if (surfaceView.size() != mesh.size() || (!specularSky.empty() && specularSky.size() != mesh.size()))
        throw Error(strf("sky: %zu hemicube views and %zu through mirrors for %zu patches", surfaceView.size(),
                         specularSky.size(), mesh.size()));
    out.stats.added = true;
    out.stats.fromHemicubes = true;
    out.stats.radiance = options.radiance;
    out.fraction.resize(mesh.size());
    // A closed room's rows sum to 1 within float rounding (2e-7 measured): below 1e-6, no sky.
    for (size_t i = 0; i < mesh.size(); ++i) {
        const double open = std::clamp(1.0 - surfaceView[i], 0.0, 1.0);
        out.fraction[i] = open < 1e-6 ? 0.0 : open;
    }
    if (!specularSky.empty()) {
        out.throughSpecular.resize(mesh.size());
        for (size_t i = 0; i < mesh.size(); ++i) out.throughSpecular[i] = std::clamp(specularSky[i], 0.0, out.fraction[i]);
    }
    out.stats.visibleFraction = areaMean(mesh, out.fraction);
    return out;
}

}  // namespace luz
