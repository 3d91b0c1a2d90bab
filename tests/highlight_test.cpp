// Highlights of punctual lights at specular hits of the CPU Whitted tracer: the lobe of
// shaders/shared/punctual.h never reflects more than k_s (albedo by quadrature), the highlight
// peaks where the mirror direction points at the light with the closed-form radiance
// k_s (n + 1) / (8 pi cos theta) I / d^2 (metal: k_s = metalReflectance; glass: dielectricWeight
// x Fresnel), it vanishes when an occluder shadows the light, and a scene without lights casts no
// shadow rays.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "raytrace/whitted_cpu.h"
#include "scene/materials.h"
#include "shared/punctual.h"

namespace luz {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(Highlight, LobeReflectsAtMostKsAndTendsToAMirror) {
    // Directional albedo, the integral of f(l, v) cos(theta_l) over l, by midpoint quadrature in
    // polar coordinates about the mirror direction (polar steps cubed, so the n = 4998 lobe,
    // 0.04 rad wide in l, gets ~500 steps), for exponents from rough to the mirror clamp and view
    // angles to 80 degrees. punctual.h bounds it by 1 exactly; quadrature error is below 1e-3.
    for (float exponent : {10.0f, 100.0f, 1000.0f, shared::highlightExponent(0.0f)}) {
        for (double viewDeg : {0.0, 30.0, 60.0, 80.0}) {
            const double tv = viewDeg * kPi / 180.0;
            const glm::vec3 v(float(std::sin(tv)), 0.0f, float(std::cos(tv)));
            const glm::vec3 r(-v.x, 0.0f, v.z);
            const glm::vec3 t1 = glm::normalize(glm::cross(r, glm::vec3(0, 1, 0))), t2 = glm::cross(r, t1);
            const int na = 2000, nphi = 128;
            double albedo = 0.0;
            for (int i = 0; i < na; ++i) {
                // a in [0, pi], denser near 0: a = pi s^3.
                const double s0 = double(i) / na, s1 = double(i + 1) / na, sm = 0.5 * (s0 + s1);
                const double a = kPi * sm * sm * sm, da = kPi * (s1 * s1 * s1 - s0 * s0 * s0);
                for (int j = 0; j < nphi; ++j) {
                    const double phi = 2.0 * kPi * (j + 0.5) / nphi;
                    const glm::vec3 l = glm::normalize(float(std::cos(a)) * r + float(std::sin(a) * std::cos(phi)) * t1 +
                                                       float(std::sin(a) * std::sin(phi)) * t2);
                    if (l.z <= 0.0f) continue;
                    const float f = shared::highlightBrdf(glm::vec3(0, 0, 1), v, l, exponent);
                    albedo += double(f) * l.z * std::sin(a) * da * (2.0 * kPi / nphi);
                }
            }
            std::printf("n %7.1f view %2.0f: albedo %.5f\n", exponent, viewDeg, albedo);
            EXPECT_LE(albedo, 1.0 + 1e-3) << "n " << exponent << " view " << viewDeg;
            if (exponent >= 1000.0f && viewDeg <= 60.0) EXPECT_GT(albedo, 0.9) << "n " << exponent << " view " << viewDeg;
        }
    }
    EXPECT_NEAR(shared::highlightExponent(0.0f), 2.0f / (0.02f * 0.02f) - 2.0f, 1e-3f);  // the mirror clamp
    EXPECT_NEAR(shared::highlightExponent(0.5f), 2.0f / (0.25f * 0.25f) - 2.0f, 1e-4f);  // alpha = r^2
}

// A mirror square on z = 0 facing +z, black (I_local 0), an optional occluder, and a point light.
struct MirrorScene {
    std::vector<Material> materials;
    PatchMesh mesh;

    uint32_t material(const GltfMaterialFactors& f) {
        materials.push_back(mapMaterial(f));
        return uint32_t(materials.size() - 1);
    }
    void quad(std::array<glm::vec3, 4> p, uint32_t mat) {
        Patch patch;
        patch.cornerCount = 4;
        patch.surface = mesh.surfaceCount++;
        patch.material = mat;
        for (uint32_t k = 0; k < 4; ++k) {
            patch.corners[k] = uint32_t(mesh.vertices.size());
            mesh.vertices.push_back(p[k]);
            mesh.vertexSurface.push_back(patch.surface);
        }
        const glm::vec3 n = glm::cross(p[1] - p[0], p[2] - p[0]);
        patch.normal = glm::normalize(n);
        patch.area = glm::length(n);
        patch.centre = 0.25f * (p[0] + p[1] + p[2] + p[3]);
        mesh.patches.push_back(patch);
    }
    TraceScene trace(std::vector<PunctualLight> lights) const {
        TraceScene s = makeTraceScene(materials, mesh, std::vector<glm::vec3>(mesh.vertices.size(), glm::vec3(0.0f)));
        s.lights = std::move(lights);
        return s;
    }
};

GltfMaterialFactors metal(float reflectance, float roughness) {
    GltfMaterialFactors f;
    f.name = "metal";
    f.baseColorFactor = glm::vec4(reflectance, reflectance, reflectance, 1.0f);
    f.metallicFactor = 1.0f;
    f.roughnessFactor = roughness;
    return f;
}

GltfMaterialFactors glass() {
    GltfMaterialFactors f;
    f.name = "glass";
    f.metallicFactor = 0.0f;
    f.roughnessFactor = 0.0f;
    f.transmission = 1.0f;
    f.ior = 1.5f;
    return f;
}

PunctualLight point(glm::vec3 p, float intensity) {
    PunctualLight l;
    l.position = p;
    l.intensity = glm::vec3(intensity);
    return l;
}

// The eye at (-0.3, 0, 0.5) looks at points (x, 0, 0) of the mirror; a light at (0.9, 0, 1.0)
// has its mirror image at (0.9, 0, -1), so the reflected ray points at the light for x = 0.1.
const glm::vec3 kEye(-0.3f, 0.0f, 0.5f);
const glm::vec3 kLight(0.9f, 0.0f, 1.0f);
constexpr float kPeakX = 0.1f;

struct Scan {
    float bestX = 0.0f;
    float best = 0.0f;    // the largest radiance over the scan
    float atPeak = 0.0f;  // radiance at x = kPeakX
    TraceStats stats;
};

// Rays from the eye to x = kPeakX + 0.5 mm i, i in [-200, 200].
Scan scanAlongX(const TraceScene& scene) {
    const WhittedTracer tracer(scene, TraceOptions{});
    Scan s;
    for (int i = -200; i <= 200; ++i) {
        const float x = kPeakX + 0.0005f * float(i);
        const glm::vec3 dir = glm::normalize(glm::vec3(x, 0.0f, 0.0f) - kEye);
        const float radiance = tracer.traceRay(Ray{kEye, dir, 0.0f, kRayInfinity}, &s.stats).x;
        if (radiance > s.best) s.best = radiance, s.bestX = x;
        if (i == 0) s.atPeak = radiance;
    }
    return s;
}

// Closed form at the mirror configuration: k_s (n + 1) / (8 pi cos theta) I / d^2.
double peakRadiance(double ks, float roughness, float intensity) {
    const glm::dvec3 p(kPeakX, 0.0, 0.0);
    const glm::dvec3 toLight = glm::dvec3(kLight) - p;
    const double d2 = glm::dot(toLight, toLight);
    const double cosTheta = toLight.z / std::sqrt(d2);
    const double n = shared::highlightExponent(roughness);
    return ks * (n + 1.0) / (8.0 * kPi * cosTheta) * intensity / d2;
}

TEST(Highlight, SitsWhereTheMirrorDirectionPointsAtTheLight) {
    MirrorScene m;
    const uint32_t mirror = m.material(metal(0.8f, 0.0f));
    m.quad({glm::vec3(-1, -1, 0), glm::vec3(1, -1, 0), glm::vec3(1, 1, 0), glm::vec3(-1, 1, 0)}, mirror);
    const TraceScene scene = m.trace({point(kLight, 3.0f)});
    const Scan s = scanAlongX(scene);
    // The lobe (N.H)^n peaks at H = N; the slowly varying rest (cosines, 1 / d^2) moves the maximum
    // of the radiance by about 1 / (n (d theta_h / dx)^2) = 0.2 mm here: 1 mm, 2 scan steps.
    EXPECT_NEAR(s.bestX, kPeakX, 0.001f);
    EXPECT_GT(s.atPeak, 0.99f * s.best);
    // At x = 0.1, against the closed form at H = N: float N.H near 1 has a spacing of 6e-8, and
    // (N.H)^n with n = 4998 turns each ulp into 3e-4, so 3e-3 relative (measured 1e-7).
    std::printf("metal: peak at x = %.4f, radiance at x = 0.1 / closed form - 1 = %.2e\n", s.bestX,
                s.atPeak / peakRadiance(0.8, 0.0f, 3.0f) - 1.0);
    EXPECT_NEAR(s.atPeak / peakRadiance(0.8, 0.0f, 3.0f), 1.0, 3e-3);
    EXPECT_GT(s.stats.shadowRays, 0u);
    EXPECT_EQ(s.stats.highlights, s.stats.shadowRays);  // nothing in the way
    // Away from the peak the lobe falls as (N.H)^n: 20 cm off (theta_h ~ 0.18 rad), nothing.
    const WhittedTracer tracer(scene, TraceOptions{});
    const glm::vec3 off = glm::normalize(glm::vec3(kPeakX + 0.2f, 0.0f, 0.0f) - kEye);
    EXPECT_LT(tracer.traceRay(Ray{kEye, off, 0.0f, kRayInfinity}).x, 1e-6f * s.best);
}

TEST(Highlight, DielectricsWeightByFresnel) {
    MirrorScene m;
    const uint32_t g = m.material(glass());
    m.quad({glm::vec3(-1, -1, 0), glm::vec3(1, -1, 0), glm::vec3(1, 1, 0), glm::vec3(-1, 1, 0)}, g);
    const Scan s = scanAlongX(m.trace({point(kLight, 3.0f)}));
    EXPECT_NEAR(s.bestX, kPeakX, 0.001f);
    // k_s = dielectricWeight (1) x F(cos theta_view), theta_view the angle of the eye ray at x = 0.1.
    const glm::vec3 toEye = glm::normalize(kEye - glm::vec3(kPeakX, 0.0f, 0.0f));
    const double fresnel = fresnelDielectric(toEye.z, 1.0f, 1.5f);
    EXPECT_NEAR(s.atPeak / peakRadiance(fresnel, 0.0f, 3.0f), 1.0, 3e-3);
}

TEST(Highlight, AbsentWhenTheLightIsShadowed) {
    MirrorScene m;
    const uint32_t mirror = m.material(metal(0.8f, 0.0f));
    GltfMaterialFactors wall;
    wall.name = "wall";
    wall.metallicFactor = 0.0f;
    wall.baseColorFactor = glm::vec4(0.5f, 0.5f, 0.5f, 1.0f);
    const uint32_t diffuse = m.material(wall);
    m.quad({glm::vec3(-1, -1, 0), glm::vec3(1, -1, 0), glm::vec3(1, 1, 0), glm::vec3(-1, 1, 0)}, mirror);
    // A small card halfway between the peak point and the light, facing the mirror; the eye's rays
    // (on the other side, x < 0.1) pass beside it.
    const glm::vec3 c = 0.5f * (glm::vec3(kPeakX, 0, 0) + kLight);
    m.quad({c + glm::vec3(-0.1f, 0.1f, 0), c + glm::vec3(0.1f, 0.1f, 0), c + glm::vec3(0.1f, -0.1f, 0),
            c + glm::vec3(-0.1f, -0.1f, 0)},
           diffuse);
    const Scan s = scanAlongX(m.trace({point(kLight, 3.0f)}));
    EXPECT_EQ(s.best, 0.0f);  // every highlight in the scan is behind the card
    EXPECT_GT(s.stats.shadowRays, 0u);
    EXPECT_EQ(s.stats.highlights, 0u);
}

TEST(Highlight, NoLightsNoShadowRays) {
    MirrorScene m;
    const uint32_t mirror = m.material(metal(0.8f, 0.0f));
    m.quad({glm::vec3(-1, -1, 0), glm::vec3(1, -1, 0), glm::vec3(1, 1, 0), glm::vec3(-1, 1, 0)}, mirror);
    const Scan s = scanAlongX(m.trace({}));
    EXPECT_EQ(s.best, 0.0f);
    EXPECT_EQ(s.stats.shadowRays, 0u);
    EXPECT_GT(s.stats.rays, 0u);
}

}  // namespace
}  // namespace luz
