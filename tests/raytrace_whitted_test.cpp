// The Whitted pass: mirrors show k_r L_e, a glass slab displaces rays by t sin(theta - theta_t) /
// cos(theta_t) and traps them beyond the critical angle, bvh/grid/none images agree, no
// self-intersection 1e4 m from the origin, no NaN on mirror_glass, maxDepth and minWeight cut the tree.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include <tbb/task_arena.h>

#include "radiosity/mesh/mesher.h"
#include "radiosity/solve/problem.h"
#include "radiosity/mesh/vertex_radiosity.h"
#include "raytrace/whitted_cpu.h"
#include "scene/gltf_loader.h"
#include "scene/materials.h"
#include "support/test_support.h"

namespace luz {
namespace {

// A patch mesh made by hand: one quad patch per call, with a radiance I_local at its corners.
struct HandScene {
    std::vector<Material> materials;
    PatchMesh mesh;
    std::vector<glm::vec3> radiance;

    uint32_t material(const glm::vec3& c, float metallic, float roughness, float transmission = 0.0f,
                      const glm::vec3& emissive = glm::vec3(0.0f), float strength = 1.0f) {
        GltfMaterialFactors f;
        f.name = "m" + std::to_string(materials.size());
        f.baseColorFactor = glm::vec4(c, 1.0f);
        f.metallicFactor = metallic;
        f.roughnessFactor = roughness;
        f.transmission = transmission;
        f.emissiveFactor = emissive;
        f.emissiveStrength = strength;
        materials.push_back(mapMaterial(f));
        return uint32_t(materials.size() - 1);
    }
    // Corners counter-clockwise seen from the front.
    void quad(std::array<glm::vec3, 4> p, uint32_t mat, const glm::vec3& localRadiance) {
        Patch patch;
        patch.cornerCount = 4;
        patch.surface = mesh.surfaceCount++;
        patch.material = mat;
        for (uint32_t k = 0; k < 4; ++k) {
            patch.corners[k] = uint32_t(mesh.vertices.size());
            mesh.vertices.push_back(p[k]);
            mesh.vertexSurface.push_back(patch.surface);
            radiance.push_back(localRadiance);
        }
        const glm::vec3 n = glm::cross(p[1] - p[0], p[2] - p[0]);
        patch.normal = glm::normalize(n);
        patch.area = glm::length(n);
        patch.centre = 0.25f * (p[0] + p[1] + p[2] + p[3]);
        mesh.patches.push_back(patch);
    }
    // A square of half-size h centred at c, facing along n (front side).
    void square(const glm::vec3& c, const glm::vec3& n, float h, uint32_t mat, const glm::vec3& localRadiance) {
        const glm::vec3 helper = std::fabs(n.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
        const glm::vec3 t1 = glm::normalize(glm::cross(helper, n)), t2 = glm::cross(n, t1);  // t1 x t2 = n
        quad({c - h * t1 - h * t2, c + h * t1 - h * t2, c + h * t1 + h * t2, c - h * t1 + h * t2}, mat, localRadiance);
    }
    TraceScene trace() const { return makeTraceScene(materials, mesh, radiance); }
};

const glm::vec3 kLe(2.0f, 3.0f, 4.0f);  // emissive (0.5, 0.75, 1) x strength 4

// Radiance per vertex for a loaded scene: emission plus a made-up ambient B = E + 0.5 pi rho, so
// walls are lit and mirrors/glass have something to show.
TraceScene loadTraceScene(const std::string& name, uint32_t patches, Scene* sceneOut = nullptr) {
    const Scene scene = loadScene(test::scenePath(name));
    MeshingOptions m;
    m.maxPatches = patches;
    const PatchMesh mesh = meshScene(scene, m);
    const RadiosityProblem problem = RadiosityProblem::fromScene(scene, mesh);
    std::vector<glm::dvec3> B(mesh.size());
    for (size_t i = 0; i < B.size(); ++i) B[i] = problem.emission[i] + 0.5 * std::numbers::pi * problem.rho[i];
    TraceScene ts = makeTraceScene(scene.materials, mesh, radianceFromRadiosity(vertexRadiosity(mesh, B)));
    if (sceneOut) *sceneOut = scene;
    return ts;
}

TEST(Whitted, MirrorShowsKrTimesTheEmitterAtEveryAngle) {
    HandScene h;
    const glm::vec3 c(0.9f, 0.6f, 0.3f);
    h.square({0, 0, 0}, {0, 0, 1}, 20.0f, h.material(c, 1.0f, 0.0f), glm::vec3(0.0f));
    h.square({0, 0, 2}, {0, 0, -1}, 1000.0f, h.material(glm::vec3(0.0f), 0.0f, 1.0f, 0.0f, kLe / 4.0f, 4.0f), kLe);
    const TraceScene ts = h.trace();
    ASSERT_EQ(ts.materials[0].metalReflectance, c);
    const WhittedTracer tracer(ts, TraceOptions{});
    for (float degrees : {0.0f, 30.0f, 60.0f, 80.0f}) {
        const float a = glm::radians(degrees);
        TraceStats stats;
        const glm::vec3 I = tracer.traceRay(Ray{{0.1f, 0.2f, 1.0f}, {std::sin(a), 0.0f, -std::cos(a)}}, &stats);
        // Float rounding of c * L_e (values below 4) is ~1e-6; 1e-3 is the brief's bound.
        EXPECT_NEAR(I.r, c.r * kLe.r, 1e-3f) << degrees;
        EXPECT_NEAR(I.g, c.g * kLe.g, 1e-3f) << degrees;
        EXPECT_NEAR(I.b, c.b * kLe.b, 1e-3f) << degrees;
        EXPECT_EQ(stats.rays, 2u);  // the primary ray and its reflection; the emitter is diffuse
    }
}

// A slab of glass (ior 1.5) between z = 0 and z = 0.1, faces outward.
HandScene glassSlab(float thickness) {
    HandScene h;
    const uint32_t glass = h.material(glm::vec3(1.0f), 0.0f, 0.0f, 1.0f);
    h.square({0, 0, thickness}, {0, 0, 1}, 10.0f, glass, glm::vec3(0.0f));
    h.square({0, 0, 0}, {0, 0, -1}, 10.0f, glass, glm::vec3(0.0f));
    return h;
}

TEST(Whitted, GlassSlabDisplacesTheRayLaterally) {
    const float thickness = 0.1f;
    const HandScene h = glassSlab(thickness);
    const TraceScene ts = h.trace();
    const WhittedTracer tracer(ts, TraceOptions{});
    for (float degrees : {10.0f, 40.0f, 70.0f}) {
        const float theta = glm::radians(degrees);
        const float thetaT = std::asin(std::sin(theta) / 1.5f);
        const glm::vec3 d(std::sin(theta), 0.0f, -std::cos(theta));
        const glm::vec3 origin = glm::vec3(0.0f, 0.0f, thickness) - d;
        std::vector<TraceSegment> path;
        tracer.traceRay(Ray{origin, d}, nullptr, &path);
        // The straight-through ray is the one transmitted twice (depth 2); it is unique.
        const TraceSegment* exit = nullptr;
        for (const TraceSegment& s : path)
            if (s.kind == SegmentKind::transmission && s.depth == 2) {
                ASSERT_EQ(exit, nullptr);
                exit = &s;
            }
        ASSERT_NE(exit, nullptr) << degrees;
        // Exit point on the bottom face, below the entry point by t tan(theta_t). The origin offset
        // moves it by 1/65536 m along the normal near z = 0 (Wachter & Binder), so 5e-5 m.
        EXPECT_NEAR(exit->ray.origin.z, 0.0f, 5e-5f);
        EXPECT_NEAR(exit->ray.origin.x, thickness * std::tan(thetaT), 5e-5f);
        // Distance from the incident line: d = t sin(theta - theta_t) / cos(theta_t).
        const glm::vec3 rel = exit->ray.origin - origin;
        const float displacement = glm::length(rel - glm::dot(rel, d) * d);
        EXPECT_NEAR(displacement, thickness * std::sin(theta - thetaT) / std::cos(thetaT), 5e-5f) << degrees;
        // Leaves parallel to how it came in (float refraction rounding ~1e-7).
        EXPECT_LT(glm::length(glm::cross(exit->ray.dir, d)), 1e-5f);
        EXPECT_GT(glm::dot(exit->ray.dir, d), 0.0f);
        // Weight (1 - F)^2: F is the same on both faces (reciprocity).
        const float F = fresnelDielectric(std::cos(theta), 1.0f, 1.5f);
        EXPECT_NEAR(exit->weight.x, (1.0f - F) * (1.0f - F), 1e-5f);
    }
}

TEST(Whitted, TotalInternalReflectionBeyondTheCriticalAngle) {
    const HandScene h = glassSlab(0.1f);
    const TraceScene ts = h.trace();
    const WhittedTracer tracer(ts, TraceOptions{});
    const float critical = std::asin(1.0f / 1.5f);  // 41.8 degrees
    for (float offset : {-0.02f, 0.02f}) {
        const float theta = critical + offset;
        std::vector<TraceSegment> path;
        TraceStats stats;
        tracer.traceRay(Ray{{0.0f, 0.0f, 0.05f}, {std::sin(theta), 0.0f, std::cos(theta)}}, &stats, &path);
        bool transmitted = false;
        for (const TraceSegment& s : path) transmitted |= s.kind == SegmentKind::transmission;
        if (offset < 0.0f) {
            // Below the critical angle light leaves: Snell's law n sin(theta) = sin(theta_out).
            ASSERT_TRUE(transmitted);
            for (const TraceSegment& s : path)
                if (s.kind == SegmentKind::transmission && s.depth == 1)
                    EXPECT_NEAR(std::hypot(s.ray.dir.x, s.ray.dir.y), 1.5f * std::sin(theta), 1e-5f);
        } else {
            // Beyond it everything reflects with weight 1, bouncing between the faces to maxDepth.
            EXPECT_FALSE(transmitted);
            EXPECT_EQ(stats.totalInternalReflections, 5u);
            EXPECT_EQ(stats.rays, 6u);
            EXPECT_EQ(stats.cutByDepth, 1u);
            EXPECT_EQ(path.back().weight, glm::vec3(1.0f));
        }
    }
}

TEST(Whitted, AcceleratorsGiveTheSameImageIndependentOfThreads) {
    Scene scene;
    const TraceScene ts = loadTraceScene("mirror_glass.gltf", 400, &scene);
    const uint32_t size = 48;
    ImageRGB reference;
    for (Accel accel : {Accel::none, Accel::bvh, Accel::grid}) {
        TraceOptions o;
        o.accel = accel;
        TraceStats stats;
        const ImageRGB image = traceImage(ts, scene.cameras.at(0), size, size, o, &stats);
        EXPECT_GT(stats.rays, stats.primaryRays);  // the mirror and the glass sphere are in view
        if (accel == Accel::none) {
            reference = image;
            continue;
        }
        // Identical hits make identical arithmetic, so the images are in fact bitwise equal; the
        // tolerance (1e-5 relative) would only absorb a tie resolved to a coincident triangle.
        size_t exact = 0;
        for (size_t i = 0; i < image.rgb.size(); ++i) {
            ASSERT_NEAR(image.rgb[i], reference.rgb[i], 1e-5f * std::max(1.0f, std::fabs(reference.rgb[i])))
                << accelName(accel) << " at " << i;
            exact += image.rgb[i] == reference.rgb[i];
        }
        EXPECT_EQ(exact, image.rgb.size()) << accelName(accel);
        EXPECT_EQ(image.emitterMask, reference.emitterMask);
    }
    // The same on one thread: rows are independent and stats are summed in row order.
    ImageRGB single;
    tbb::task_arena arena(1);
    arena.execute([&] { single = traceImage(ts, scene.cameras.at(0), size, size, TraceOptions{}); });
    EXPECT_EQ(single.rgb, reference.rgb);
}

TEST(Whitted, MirrorFarFromTheOriginDoesNotSeeItself) {
    // 1e4 m from the origin a float's ulp is ~1 mm: an unoffset reflection would hit the mirror
    // it starts on. A tilted mirror (no coordinate exactly representable) facing an emitter 3 m off.
    HandScene h;
    const glm::vec3 centre(6000.0f, 6000.0f, 5291.503f);  // |centre| = 1e4
    const glm::vec3 n = glm::normalize(glm::vec3(-1.0f, 0.3f, 0.2f));
    const glm::vec3 c(0.95f, 0.9f, 0.8f);
    h.square(centre, n, 1.0f, h.material(c, 1.0f, 0.0f), glm::vec3(0.0f));
    h.square(centre + 3.0f * n, -n, 50.0f, h.material(glm::vec3(0.0f), 0.0f, 1.0f, 0.0f, kLe / 4.0f, 4.0f), kLe);
    const TraceScene ts = h.trace();
    const WhittedTracer tracer(ts, TraceOptions{});
    const glm::vec3 t1 = glm::normalize(glm::cross(glm::vec3(0, 1, 0), n)), t2 = glm::cross(n, t1);
    const glm::vec3 eye = centre + 1.5f * n + 0.3f * t1;
    size_t checked = 0;
    for (float a = -0.8f; a <= 0.8f; a += 0.2f)
        for (float b = -0.8f; b <= 0.8f; b += 0.2f) {
            std::vector<TraceSegment> path;
            const Ray ray{eye, glm::normalize(centre + a * t1 + b * t2 - eye)};
            const glm::vec3 I = tracer.traceRay(ray, nullptr, &path);
            ASSERT_GE(path.size(), 2u);
            EXPECT_EQ(ts.triangleMaterial[path[0].hit.triangle], 0u);  // the mirror
            EXPECT_EQ(ts.triangleMaterial[path[1].hit.triangle], 1u);  // then the emitter, not the mirror
            EXPECT_GT(path[1].hit.t, 1.0f);
            // Uniform emitter: only float rounding of c L_e, so 1e-3 relative.
            for (int k = 0; k < 3; ++k) EXPECT_NEAR(I[k], c[k] * kLe[k], 1e-3f * kLe[k]);
            ++checked;
        }
    EXPECT_EQ(checked, 81u);
}

TEST(Whitted, MirrorGlassRendersWithoutNaNAndLightPixelsReadLe) {
    Scene scene;
    const TraceScene ts = loadTraceScene("mirror_glass.gltf", 800, &scene);
    TraceStats stats;
    const ImageRGB image = traceImage(ts, scene.cameras.at(0), 96, 96, TraceOptions{}, &stats);
    size_t bad = 0, light = 0;
    for (float v : image.rgb) bad += !std::isfinite(v);
    EXPECT_EQ(bad, 0u);
    for (uint32_t y = 0; y < image.height; ++y)
        for (uint32_t x = 0; x < image.width; ++x)
            if (image.emitterMask[size_t(y) * image.width + x]) {
                ++light;
                // The light is black (rho 0): B / pi = L_e exactly up to float rounding of pi / pi.
                const glm::vec3 c = image.at(x, y);
                EXPECT_NEAR(c.r, 17.0f, 1e-3f);
                EXPECT_NEAR(c.g, 12.0f, 1e-3f);
                EXPECT_NEAR(c.b, 4.0f, 1e-3f);
            }
    EXPECT_GT(light, 10u);
    EXPECT_GT(stats.transmissionRays, 100u);  // the glass sphere is in view
    EXPECT_GT(stats.reflectionRays, 100u);
}

TEST(Whitted, MaxDepthZeroGivesJustTheLocalRadiance) {
    Scene scene;
    const TraceScene ts = loadTraceScene("mirror_glass.gltf", 400, &scene);
    TraceOptions o;
    o.maxDepth = 0;
    const uint32_t size = 40;
    TraceStats stats;
    const ImageRGB image = traceImage(ts, scene.cameras.at(0), size, size, o, &stats);
    EXPECT_EQ(stats.rays, size_t(size) * size);
    EXPECT_GT(stats.cutByDepth, 0u);  // specular surfaces were hit and not followed
    const RayCaster caster(ts.triangles, Accel::bvh);
    for (uint32_t y = 0; y < size; ++y)
        for (uint32_t x = 0; x < size; ++x) {
            const Ray ray = primaryRay(scene.cameras[0], size, size, x + 0.5f, y + 0.5f);
            RayCounters counters;
            const RayHit hit = caster.closestHit(ray, counters);
            glm::vec3 expected(0.0f);
            // I_local is seen on front sides only (the back of a one-sided surface has no patches).
            if (hit.hit() && glm::dot(ray.dir, triangleNormal(ts.triangles.corner(hit.triangle, 0),
                                                              ts.triangles.corner(hit.triangle, 1),
                                                              ts.triangles.corner(hit.triangle, 2))) < 0.0f)
                expected = ts.localRadiance(hit.triangle, hit.u, hit.v);
            ASSERT_EQ(image.at(x, y), expected) << x << ", " << y;  // same arithmetic: exact
        }
}

TEST(Whitted, MinWeightCutsBranches) {
    // Two facing mirrors of k_r = 0.5, each with I_local = 1: a ray bouncing k times collects
    // sum 0.5^i for i <= k.
    HandScene h;
    const uint32_t mirror = h.material(glm::vec3(0.5f), 1.0f, 0.0f);
    h.square({0, 0, 0}, {0, 0, 1}, 100.0f, mirror, glm::vec3(1.0f));
    h.square({0, 0, 1}, {0, 0, -1}, 100.0f, mirror, glm::vec3(1.0f));
    const TraceScene ts = h.trace();
    const Ray ray{{0.0f, 0.0f, 0.5f}, glm::normalize(glm::vec3(0.1f, 0.0f, -1.0f))};
    TraceOptions o;
    o.maxDepth = 20;
    o.minWeight = 0.1f;  // 1, 0.5, 0.25, 0.125 traced; 0.0625 cut
    TraceStats stats;
    glm::vec3 I = traceRay(ts, ray.origin, ray.dir, o, &stats);
    EXPECT_EQ(stats.rays, 4u);
    EXPECT_EQ(stats.cutByWeight, 1u);
    EXPECT_NEAR(I.x, 1.875f, 1e-5f);  // float sums of powers of two: exact; 1e-5 for safety
    o.minWeight = 0.0f;  // now only the depth limit stops it
    stats = {};
    I = traceRay(ts, ray.origin, ray.dir, o, &stats);
    EXPECT_EQ(stats.rays, 21u);
    EXPECT_EQ(stats.cutByWeight, 0u);
    EXPECT_EQ(stats.cutByDepth, 1u);
    EXPECT_NEAR(I.x, 2.0f - std::ldexp(1.0f, -20), 1e-5f);
}

// Timings for the notes (not a check): luz's scenes at 256 x 256 on every accelerator.
// Run with --gtest_also_run_disabled_tests --gtest_filter='*Benchmark*'.
TEST(Whitted, DISABLED_Benchmark) {
    for (const char* name : {"cornell_box.gltf", "mirror_glass.gltf"}) {
        Scene scene;
        const TraceScene ts = loadTraceScene(name, 2000, &scene);
        for (Accel accel : {Accel::bvh, Accel::grid, Accel::none}) {
            TraceOptions o;
            o.accel = accel;
            TraceStats s;
            traceImage(ts, scene.cameras.at(0), 256, 256, o, &s);
            std::printf("%-18s %5u triangles %-4s: build %7.2f ms, %8llu rays in %7.3f s = %9.0f rays/s, "
                        "%6.1f box + %7.1f triangle tests + %5.1f cells per ray\n",
                        name, ts.size(), accelName(accel), 1e3 * s.buildSeconds, (unsigned long long)s.rays,
                        s.traceSeconds, s.raysPerSecond(), s.boxTestsPerRay(), s.triangleTestsPerRay(),
                        s.cellVisitsPerRay());
        }
    }
}

}  // namespace
}  // namespace luz
