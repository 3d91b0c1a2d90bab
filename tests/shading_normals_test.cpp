// Shading normals (glTF NORMAL interpolated over each triangle, Phong 1975) in the ray pass and the
// path-traced reference: a mirror sphere of many facets reflects as the analytic sphere does (to a
// tolerance set by the facet size) with NORMALs and as its flat facets without; the guard never
// sends a reflected ray below, nor a refracted one above, the geometric surface; mirroring nodes
// keep normals outward; bad normals (NaN, zero) load with a warning and leave their triangles flat;
// the reference reflects about the same normals as the Whitted pass.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "pathtrace/path_tracer.h"
#include "radiosity/mesh/mesher.h"
#include "radiosity/solve/problem.h"
#include "radiosity/mesh/vertex_radiosity.h"
#include "raytrace/whitted_cpu.h"
#include "scene/gltf_loader.h"
#include "shared/ray_math.h"
#include "core/error.h"
#include "core/log.h"
#include "support/gltf_writer.h"
#include "support/test_support.h"

namespace luz {
namespace {

constexpr float kPi = std::numbers::pi_v<float>;

test::GltfMesh mirrorSphere(int stacks, int slices, bool withNormals) {
    test::GltfMesh m = test::uvSphere(glm::vec3(0.0f), 1.0f, stacks, slices, withNormals);
    m.baseColor = glm::vec3(1.0f);
    m.metallic = 1.0f;
    m.roughness = 0.0f;
    return m;
}

Scene loadMeshes(const std::string& test, const std::vector<test::GltfMesh>& meshes) {
    const auto path = test::scratchDir(test) / "scene.gltf";
    test::writeFile(path, test::gltfScene(meshes, test::GltfCamera{{0.0f, 0.0f, 3.5f}, {0.0f, 0.0f, 0.0f}, 0.9f}));
    return loadScene(path);
}

// The scene's trace soup, radiance B / pi = E / pi (exact where nothing reflects diffusely).
struct Traced {
    Scene scene;
    PatchMesh mesh;
    TraceScene trace;
};
Traced traced(Scene scene) {
    Traced t;
    t.scene = std::move(scene);
    t.mesh = meshScene(t.scene, MeshingOptions{});
    const RadiosityProblem problem = RadiosityProblem::fromScene(t.scene, t.mesh);
    t.trace = makeTraceScene(t.scene, t.mesh, radianceFromRadiosity(vertexRadiosity(t.mesh, problem.emission)));
    return t;
}

float angle(const glm::vec3& a, const glm::vec3& b) {
    return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
}

// Rays along -z at the unit sphere, within 0.8 of its axis (incidence below 53 degrees: no guard).
// Returns the largest angle between the traced mirror ray and the analytic sphere's, and the
// largest between the traced one and the flat facet's mirror ray.
struct MirrorErrors {
    float toSphere = 0.0f, toFacet = 0.0f;
    size_t rays = 0;
};
MirrorErrors mirrorErrors(const TraceScene& ts) {
    TraceOptions options;
    options.maxDepth = 1;
    const WhittedTracer tracer(ts, options);
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> uniform(-0.8f, 0.8f);
    MirrorErrors e;
    for (int i = 0; i < 2000; ++i) {
        const float x = uniform(rng), y = uniform(rng);
        if (x * x + y * y > 0.64f) continue;
        const glm::vec3 d(0.0f, 0.0f, -1.0f);
        std::vector<TraceSegment> path;
        tracer.traceRay(Ray{glm::vec3(x, y, 5.0f), d, 0.0f, kRayInfinity}, nullptr, &path);
        if (path.size() < 2 || path[1].kind != SegmentKind::reflection) {
            ADD_FAILURE() << "no reflection at " << x << ", " << y;
            continue;
        }
        const glm::vec3 q(x, y, std::sqrt(1.0f - x * x - y * y));  // the sphere's hit, its normal
        const glm::vec3 exact = d - 2.0f * glm::dot(d, q) * q;
        const uint32_t t = path[0].hit.triangle;
        const glm::vec3 facet = glm::normalize(
            triangleNormal(ts.triangles.corner(t, 0), ts.triangles.corner(t, 1), ts.triangles.corner(t, 2)));
        e.toSphere = std::max(e.toSphere, angle(path[1].ray.dir, exact));
        e.toFacet = std::max(e.toFacet, angle(path[1].ray.dir, shared::rayMirrorDirection(d, facet)));
        ++e.rays;
    }
    return e;
}

TEST(ShadingNormals, MirrorSphereReflectsAsTheAnalyticSphereWithNormalsAndAsItsFacetsWithout) {
    const int stacks = 16, slices = 32;
    // The facets' angular size: pi / 16 = 0.196 rad between neighbouring vertex normals.
    const float facet = kPi / float(stacks);
    const Traced smooth = traced(loadMeshes("ShadingNormalsSmooth", {mirrorSphere(stacks, slices, true)}));
    const Traced flat = traced(loadMeshes("ShadingNormalsFlat", {mirrorSphere(stacks, slices, false)}));
    EXPECT_FALSE(smooth.trace.shading.empty());
    EXPECT_TRUE(flat.trace.shading.empty());
    const MirrorErrors s = mirrorErrors(smooth.trace), f = mirrorErrors(flat.trace);
    EXPECT_GT(s.rays, 1000u);
    EXPECT_EQ(s.rays, f.rays);
    // Linear interpolation of the unit normal over a facet of angular size a is off the sphere's
    // normal at the same point by O(a^2) (the chord's sagitta, a^2 / 8 for an edge), and the hit on
    // the facet lies up to a^2 / 8 inside the sphere, so the mirror ray (twice the normal's error)
    // is within a small multiple of a^2 / 4; bound a^2 (0.039 rad; measured 0.024 rad).
    EXPECT_LT(s.toSphere, facet * facet) << "with NORMAL";
    // The flat facet's normal is up to about a / 2 from the sphere's inside the facet: the mirror
    // ray up to about a (0.2 rad) off. Measured 0.26 rad; required at least a / 4 (0.049 rad).
    EXPECT_GT(f.toSphere, 0.25f * facet) << "without NORMAL";
    // Without NORMAL the mirror ray is the flat facet's (the same arithmetic: to rounding).
    EXPECT_LT(f.toFacet, 1e-5f);
    EXPECT_GT(s.toFacet, 0.25f * facet);
}

TEST(ShadingNormals, GuardNeverSendsRaysThroughTheGeometricSurface) {
    std::mt19937 rng(11);
    std::normal_distribution<float> gauss;
    auto unit = [&] { return glm::normalize(glm::vec3(gauss(rng), gauss(rng), gauss(rng))); };
    size_t usedShading = 0, fellBack = 0;
    for (int i = 0; i < 200000; ++i) {
        const glm::vec3 facing = unit();
        glm::vec3 v = unit();
        if (glm::dot(v, facing) > 0.0f) v = -v;
        if (glm::dot(v, facing) > -1e-3f) continue;  // grazing to rounding: no side to keep
        // Shading normals up to 20 degrees from the facet's (a coarse mesh's vertex normals), one
        // in ten up to 90 and beyond (bad data).
        const glm::vec3 shading = glm::normalize(facing + (i % 10 == 0 ? 3.0f : 0.35f) * unit());
        const float eta = (i % 3 == 0) ? 0.0f : (i % 3 == 1 ? 1.0f / 1.5f : 1.5f);
        const glm::vec3 n = shared::raySpecularNormal(v, facing, shading, eta);
        ASSERT_TRUE(n == shading || n == facing);
        (n == shading ? usedShading : fellBack) += 1;
        const glm::vec3 r = shared::rayMirrorDirection(v, n);
        ASSERT_GT(glm::dot(r, facing), 0.0f) << "mirror ray below the surface, case " << i;
        if (eta > 0.0f) {
            const float cosI = std::min(-glm::dot(v, n), 1.0f);
            const float k = 1.0f - eta * eta * (1.0f - cosI * cosI);
            if (k > 0.0f) {
                const glm::vec3 t = glm::normalize(eta * v + (eta * cosI - std::sqrt(k)) * n);
                ASSERT_LT(glm::dot(t, facing), 0.0f) << "refracted ray above the surface, case " << i;
            }
        }
    }
    // The guard is a fallback, not the rule: most cases keep the shading normal (measured 153544
    // kept, 46267 fallen back: the grazing directions and the far-off normals).
    EXPECT_GT(usedShading, 2 * fellBack);
    EXPECT_GT(fellBack, 1000u);
}

TEST(ShadingNormals, CoarseSphereRaysStayOnTheirSideOfTheFacets) {
    // 4 x 8 facets: normals 45 degrees apart, so grazing rays trip the guard often. Every mirror
    // ray leaves above the facet it left, every refracted ray below it (metal and glass).
    for (bool glass : {false, true}) {
        test::GltfMesh sphere = mirrorSphere(4, 8, true);
        if (glass) sphere.metallic = 0.0f;
        const Scene scene = loadMeshes(glass ? "ShadingGuardGlass" : "ShadingGuardMetal", {sphere});
        Scene s = scene;
        if (glass) {  // as KHR_materials_transmission 1 maps (CONVENTIONS.md): k_t by Fresnel, index 1.5
            Material& m = s.materials[0];
            m.transmission = 1.0f;
            m.metalReflectance = glm::vec3(0.0f);
            m.dielectricWeight = 1.0f;
            m.transmissionTint = glm::vec3(1.0f);
            m.rho = glm::vec3(0.0f);
        }
        const Traced t = traced(s);
        ASSERT_FALSE(t.trace.shading.empty());
        TraceOptions options;
        options.maxDepth = 1;
        const WhittedTracer tracer(t.trace, options);
        std::mt19937 rng(3);
        std::normal_distribution<float> gauss;
        size_t reflections = 0, transmissions = 0;
        for (int i = 0; i < 20000; ++i) {
            const glm::vec3 origin = 3.0f * glm::normalize(glm::vec3(gauss(rng), gauss(rng), gauss(rng)));
            const glm::vec3 target = 1.2f * glm::vec3(gauss(rng), gauss(rng), gauss(rng)) * 0.6f;
            std::vector<TraceSegment> path;
            tracer.traceRay(Ray{origin, glm::normalize(target - origin), 0.0f, kRayInfinity}, nullptr, &path);
            if (path.empty() || !path[0].hit.hit()) continue;
            const uint32_t tri = path[0].hit.triangle;
            glm::vec3 facing = glm::normalize(triangleNormal(t.trace.triangles.corner(tri, 0), t.trace.triangles.corner(tri, 1),
                                                             t.trace.triangles.corner(tri, 2)));
            if (glm::dot(facing, path[0].ray.dir) > 0.0f) facing = -facing;
            for (size_t k = 1; k < path.size(); ++k) {
                if (path[k].kind == SegmentKind::reflection) {
                    ++reflections;
                    ASSERT_GT(glm::dot(path[k].ray.dir, facing), 0.0f) << "ray " << i;
                } else if (path[k].kind == SegmentKind::transmission) {
                    ++transmissions;
                    ASSERT_LT(glm::dot(path[k].ray.dir, facing), 0.0f) << "ray " << i;
                }
            }
        }
        EXPECT_GT(reflections, 5000u);
        if (glass) EXPECT_GT(transmissions, 5000u);
    }
}

TEST(ShadingNormals, MirroringNodeKeepsNormalsOutward) {
    test::GltfMesh sphere = mirrorSphere(8, 16, true);
    sphere.scale = glm::vec3(-1.0f, 2.0f, 1.0f);  // mirrored and stretched: normals need the inverse transpose
    const Scene scene = loadMeshes("ShadingNormalsMirrored", {sphere});
    ASSERT_EQ(scene.meshes.size(), 1u);
    const TriangleMesh& m = scene.meshes[0];
    ASSERT_EQ(m.normals.size(), m.positions.size());
    float worst = 0.0f;
    for (size_t i = 0; i < m.positions.size(); ++i) {
        // The ellipsoid x^2 + y^2 / 4 + z^2 = 1: its outward normal is the gradient (x, y / 4, z).
        const glm::vec3 p = m.positions[i];
        const glm::vec3 exact = glm::normalize(glm::vec3(p.x, p.y / 4.0f, p.z));
        EXPECT_NEAR(glm::length(m.normals[i]), 1.0f, 1e-5f);
        worst = std::max(worst, angle(m.normals[i], exact));
    }
    EXPECT_LT(worst, 1e-5f);  // float rounding of the file's unit normals
    // The trace scene's shading normals face the triangles' fronts (the loader's winding flip).
    const Traced t = traced(scene);
    ASSERT_FALSE(t.trace.shading.empty());
    for (uint32_t tri = 0; tri < t.trace.size(); ++tri) {
        if (!t.trace.shading.smooth(tri)) continue;
        const glm::vec3 ng = triangleNormal(t.trace.triangles.corner(tri, 0), t.trace.triangles.corner(tri, 1),
                                            t.trace.triangles.corner(tri, 2));
        ASSERT_GT(glm::dot(t.trace.shading.at(tri, 1.0f / 3.0f, 1.0f / 3.0f), ng), 0.0f);
    }
}

TEST(ShadingNormals, BadNormalsLoadWithAWarningAndLeaveTheirTrianglesFlat) {
    test::GltfMesh sphere = mirrorSphere(8, 16, true);
    const std::vector<size_t> bad = {20, 40, 41};
    sphere.normals[20] = glm::vec3(std::nanf(""), 0.0f, 1.0f);
    sphere.normals[40] = glm::vec3(0.0f);
    sphere.normals[41] = glm::vec3(INFINITY, 0.0f, 0.0f);
    const int warningsBefore = log::warningCount();
    const Scene scene = loadMeshes("ShadingNormalsBad", {sphere});
    EXPECT_GT(log::warningCount(), warningsBefore);
    const TriangleMesh& m = scene.meshes.at(0);
    for (size_t i = 0; i < m.normals.size(); ++i) {
        const bool isBad = std::find(bad.begin(), bad.end(), i) != bad.end();
        EXPECT_EQ(m.normals[i] == glm::vec3(0.0f), isBad) << "vertex " << i;
    }
    const Traced t = traced(scene);
    size_t smooth = 0, touching = 0;
    for (uint32_t tri = 0; tri < t.trace.size(); ++tri) {
        bool touches = false;
        for (uint32_t k = 0; k < 3; ++k)
            for (size_t b : bad) touches = touches || glm::length(t.trace.triangles.corner(tri, k) - m.positions[b]) < 1e-6f;
        touching += touches;
        if (!t.trace.shading.smooth(tri)) continue;
        ++smooth;
        EXPECT_FALSE(touches) << "triangle " << tri << " uses a bad normal";
        const glm::vec3 n = t.trace.shading.at(tri, 1.0f / 3.0f, 1.0f / 3.0f);
        ASSERT_TRUE(std::isfinite(n.x) && std::isfinite(n.y) && std::isfinite(n.z));
    }
    EXPECT_GE(touching, 6u);
    EXPECT_GT(smooth, t.trace.size() * 3 / 4);  // the rest stays smooth
    // Tracing through the flat and smooth triangles alike gives finite radiance.
    const ImageRGB image = traceImage(t.trace, scene.cameras.at(0), 32, 32, TraceOptions{});
    for (float v : image.rgb) ASSERT_TRUE(std::isfinite(v));
}

TEST(ShadingNormals, NormalCountUnlikePositionsIsAClearLoadError) {
    test::GltfMesh sphere = mirrorSphere(4, 8, true);
    sphere.normals.pop_back();  // one NORMAL short of POSITION
    const auto path = test::scratchDir("ShadingNormalsShort") / "scene.gltf";
    test::writeFile(path, test::gltfScene({sphere}, test::GltfCamera{}));
    try {
        loadScene(path);
        ADD_FAILURE() << "loaded a NORMAL accessor shorter than POSITION";
    } catch (const Error& e) {
        const std::string message = e.what();
        EXPECT_NE(message.find("NORMAL"), std::string::npos) << message;
        EXPECT_NE(message.find("POSITION"), std::string::npos) << message;
    }
}

TEST(ShadingNormals, ReferenceReflectsAboutTheSameNormalsAsTheRayPass) {
    // A mirror sphere (rho 0) before a large emitter behind the camera (rho 0, L_e 2): every pixel
    // that sees the sphere reads L_e where its mirror ray meets the emitter, 0 where it leaves, in
    // both renderers (the path tracer's only lobe is the mirror: one sample is exact). With flat
    // normals in the reference only, the facets' reflection would differ on many sphere pixels.
    test::GltfMesh emitter;  // the plane z = 4, facing -z (towards the sphere)
    emitter.positions = {{-3.0f, -3.0f, 4.0f}, {3.0f, -3.0f, 4.0f}, {3.0f, 3.0f, 4.0f}, {-3.0f, 3.0f, 4.0f}};
    emitter.indices = {0, 2, 1, 0, 3, 2};
    emitter.baseColor = glm::vec3(0.0f);
    emitter.emissive = glm::vec3(1.0f);
    const Traced t = traced(loadMeshes("ShadingNormalsReference", {mirrorSphere(16, 32, true), emitter}));
    ASSERT_FALSE(t.trace.shading.empty());
    const Camera camera = t.scene.cameras.at(0);
    const uint32_t size = 64;
    const ImageRGB whitted = traceImage(t.trace, camera, size, size, TraceOptions{});
    PathTraceOptions po;
    po.samplesPerPixel = 1;
    const PathTraceImage reference = PathTracer(t.scene, po).render(camera, size, size);
    size_t lit = 0, different = 0;
    for (size_t i = 0; i < size_t(size) * size; ++i) {
        const float w = whitted.rgb[3 * i], r = reference.radiance.rgb[3 * i];
        lit += w > 0.5f;
        different += std::fabs(w - r) > 1e-3f;
    }
    EXPECT_GT(lit, 200u);  // the emitter's image in the sphere
    // Mirror rays that graze the emitter's edge may land on either side in the two soups (the
    // patch mesh's and the scene's triangles). Measured 0 of 4096 (220 see the emitter); allowed
    // 0.5 % (20 pixels). With flat normals in the reference only: red.
    EXPECT_LE(different, size_t(size) * size / 200) << different << " pixels differ";
}

}  // namespace
}  // namespace luz
