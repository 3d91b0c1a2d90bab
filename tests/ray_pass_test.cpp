// The ray pass as luz render runs it, on the Vulkan device (lavapipe in CI) with validation on: the
// raster pass's visibility buffer gives the same first hits as CPU primary rays (except a stated
// fraction of pixels on edges), and the composite from it matches the eye-ray composite.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "radiosity/mesher.h"
#include "radiosity/problem.h"
#include "radiosity/vertex_radiosity.h"
#include "raytrace/whitted_cpu.h"
#include "render/composite.h"
#include "render/gouraud_raster.h"
#include "render/raster_mesh.h"
#include "scene/gltf_loader.h"
#include "support/test_support.h"
#include "vk/context.h"

namespace luz {
namespace {

vk::ContextOptions validated() {
    vk::ContextOptions o = vk::ContextOptions::fromEnvironment();
    o.validation = true;
    return o;
}

// A scene through the raster pass: radiance per vertex is emission plus a made-up ambient
// B = E + 0.5 pi rho (no solve: these tests are about geometry and the ray tree, not radiosity).
struct RasteredScene {
    Scene scene;
    PatchMesh mesh;
    TraceScene trace;
    ImageRGB gouraud;
    std::vector<VisibilitySample> visibility;
};

RasteredScene rasterScene(vk::Context& context, const std::string& name, uint32_t size, uint32_t patches,
                          GouraudRaster* rasterOut = nullptr) {
    RasteredScene r;
    r.scene = loadScene(test::scenePath(name));
    MeshingOptions m;
    m.maxPatches = patches;
    r.mesh = meshScene(r.scene, m);
    const RadiosityProblem problem = RadiosityProblem::fromScene(r.scene, r.mesh);
    std::vector<glm::dvec3> B(r.mesh.size());
    for (size_t i = 0; i < B.size(); ++i) B[i] = problem.emission[i] + 0.5 * std::numbers::pi * problem.rho[i];
    const auto vertexB = vertexRadiosity(r.mesh, B);
    r.trace = makeTraceScene(r.scene.materials, r.mesh, radianceFromRadiosity(vertexB));
    GouraudRaster local(context, size, size);
    GouraudRaster& raster = rasterOut ? *rasterOut : local;
    r.gouraud = raster.render(makeRasterMesh(r.scene, r.mesh, vertexB), r.scene.cameras.at(0), r.scene.bounds.diagonal());
    r.visibility = raster.visibility();
    return r;
}

TEST(RayPass, VisibilityBufferGivesThePrimaryRaysFirstHits) {
    vk::Context context(validated());
    for (const char* name : {"mirror_glass.gltf", "cornell_box.gltf"}) {
        const uint32_t size = 96;
        const RasteredScene r = rasterScene(context, name, size, 400);
        const RayCaster caster(r.trace.triangles, Accel::bvh, r.trace.triangleObject);
        const Camera& camera = r.scene.cameras.at(0);
        const float diagonal = r.scene.bounds.diagonal();
        size_t sameTriangle = 0, samePoint = 0, differentSurface = 0;
        double worstBarycentric = 0.0;
        for (uint32_t y = 0; y < size; ++y)
            for (uint32_t x = 0; x < size; ++x) {
                const Ray ray = primaryRay(camera, size, size, x + 0.5f, y + 0.5f);
                RayCounters counters;
                const RayHit hit = caster.closestHit(ray, counters);
                const VisibilitySample& s = r.visibility[size_t(y) * size + x];
                if (hit.triangle == s.triangle) {
                    ++sameTriangle;
                    if (hit.hit())
                        worstBarycentric = std::max({worstBarycentric, double(std::fabs(hit.u - s.u)),
                                                     double(std::fabs(hit.v - s.v))});
                    continue;
                }
                // A different triangle: fine when it is the neighbour across a shared edge (the
                // rasterizer's tie rule differs from the watertight test's), i.e. the same point.
                if (hit.hit() && s.hit()) {
                    const RayHit fromBuffer = firstHitFromVisibility(r.trace, ray, s);
                    const glm::vec3 a = ray.origin + hit.t * ray.dir, b = ray.origin + fromBuffer.t * ray.dir;
                    if (glm::length(a - b) < 1e-4f * diagonal) {
                        ++samePoint;
                        continue;
                    }
                }
                ++differentSurface;
            }
        const size_t pixels = size_t(size) * size;
        // Interpolated barycentrics (perspective-correct, float) against the watertight test's:
        // two float computations of the same point, apart by rounding and by lavapipe's 1/256-pixel
        // snapping of vertex positions, which moves u, v by about 1/256 of a pixel's share of the
        // triangle. Measured: 1.0e-4 (mirror_glass), 1.2e-5 (Cornell box); bound 1e-3.
        EXPECT_LT(worstBarycentric, 1e-3) << name;
        // Where the two pick different surfaces the pixel centre lies within the snapping distance
        // of a silhouette or of a tie the two tie rules break differently. Measured: 0 pixels on
        // both scenes; allowed 0.2 % (18 of 9216 pixels), far fewer than the silhouette pixels.
        EXPECT_GE(sameTriangle + samePoint, pixels - pixels / 500) << name;
        EXPECT_LE(differentSurface, pixels / 500) << name << ": " << differentSurface << " pixels";
    }
    EXPECT_EQ(context.validationErrors(), 0u);
}

TEST(RayPass, CompositeFromTheVisibilityBufferMatchesEyeRays) {
    vk::Context context(validated());
    const uint32_t size = 64;
    const RasteredScene r = rasterScene(context, "mirror_glass.gltf", size, 400);
    ImageRGB fromBuffer = r.gouraud, fromEye = r.gouraud;
    const TraceOptions options;
    const ReflectionPassStats a =
        compositeReflectionsFromVisibility(fromBuffer, r.visibility, r.trace, r.scene.cameras.at(0), options);
    const ReflectionPassStats b = compositeReflections(fromEye, r.trace, r.scene.cameras.at(0), options);
    EXPECT_GT(a.specularPixels, 200u);  // the mirror and the sphere fill a good part of the view
    // Same pixels replaced, same trees, except where the first hits differ (edges, see above):
    // 1e-3 relative per channel; measured 0 differing pixels, allowed 0.5 %.
    const size_t pixels = size_t(size) * size;
    size_t different = 0;
    for (size_t i = 0; i < pixels; ++i) {
        bool same = true;
        for (int k = 0; k < 3; ++k) {
            const float p = fromBuffer.rgb[3 * i + k], q = fromEye.rgb[3 * i + k];
            same = same && std::fabs(p - q) <= 1e-3f * std::max(1.0f, std::fabs(q));
        }
        different += !same;
    }
    EXPECT_LE(different, pixels / 200) << different << " of " << pixels;
    // The buffer's primary rays are not cast: every counted ray is a reflection or transmission.
    EXPECT_EQ(a.trace.rays, a.trace.reflectionRays + a.trace.transmissionRays);
    EXPECT_EQ(a.trace.primaryRays, a.specularPixels);
    EXPECT_GT(b.trace.rays, a.trace.rays);
    EXPECT_EQ(context.validationErrors(), 0u);
}

}  // namespace
}  // namespace luz
