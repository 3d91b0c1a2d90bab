// The ray pass as luz render runs it, on the Vulkan device (lavapipe in CI) with validation on: the
// raster pass's visibility buffer gives the same first hits as CPU primary rays (except a stated
// fraction of pixels on edges), the composite from it matches the eye-ray composite, the GPU tracer
// agrees with its CPU twin, bvh/grid/none give the same GPU image, a GPU mirror shows k_r L_e (also
// 1e4 m from the origin), no NaN/Inf, and `luz render --device gpu` runs the pass on the device.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include <nlohmann/json.hpp>
#include <numbers>

#include "radiosity/mesh/mesher.h"
#include "radiosity/solve/problem.h"
#include "radiosity/mesh/vertex_radiosity.h"
#include "raytrace/whitted_cpu.h"
#include "render/composite.h"
#include "render/composite_gpu.h"
#include "raytrace/whitted_gpu.h"
#include "scene/materials.h"
#include "render/raster/gouraud_raster.h"
#include "render/output/exr_io.h"
#include "render/raster/raster_mesh.h"
#include "scene/gltf_loader.h"
#include "support/image_agreement.h"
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
    r.trace = makeTraceScene(r.scene, r.mesh, radianceFromRadiosity(vertexB));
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

// Every channel of every pixel: |gpu - cpu| <= 1e-4 max(|cpu|, 1e-2 max(cpu)) counts as agreeing.
// The two run the same arithmetic (shared/ray_math.h) on the same hits, but the GPU's normalize,
// division and sqrt may round differently by an ulp, so a secondary ray grazing an edge can pick
// the neighbour surface: such pixels are counted and bounded, not forbidden.
size_t disagreeingPixels(const ImageRGB& gpu, const ImageRGB& cpu) {
    float peak = 0.0f;
    for (float v : cpu.rgb) peak = std::max(peak, std::fabs(v));
    size_t bad = 0;
    for (size_t i = 0; i < size_t(cpu.width) * cpu.height; ++i) {
        bool same = true;
        for (int k = 0; k < 3; ++k) {
            const float g = gpu.rgb[3 * i + k], c = cpu.rgb[3 * i + k];
            same = same && std::fabs(g - c) <= 1e-4f * std::max(std::fabs(c), 1e-2f * peak);
        }
        bad += !same;
    }
    return bad;
}

TEST(RayPass, GpuTracerAgreesWithTheCpuTwin) {
    vk::Context context(validated());
    const uint32_t size = 96;
    GouraudRaster raster(context, size, size);
    const RasteredScene r = rasterScene(context, "mirror_glass.gltf", size, 400, &raster);
    const Camera& camera = r.scene.cameras.at(0);
    // The glass sphere's NORMALs: both tracers refract about the interpolated shading normals.
    EXPECT_FALSE(r.trace.shading.empty());
    for (Accel accel : {Accel::bvh, Accel::grid}) {
        TraceOptions options;
        options.accel = accel;
        ImageRGB cpu = r.gouraud, gpu = r.gouraud;
        const ReflectionPassStats c = compositeReflectionsFromVisibility(cpu, r.visibility, r.trace, camera, options);
        const ReflectionPassStats g = compositeReflectionsGpu(context, gpu, raster, r.trace, camera, options);
        EXPECT_EQ(g.specularPixels, c.specularPixels);  // the same pixels are traced
        EXPECT_GT(g.specularPixels, 500u);  // the mirror and the glass sphere: ~9 % of the view
        size_t nonFinite = 0;
        for (float v : gpu.rgb) nonFinite += !std::isfinite(v);
        EXPECT_EQ(nonFinite, 0u);
        // Measured: 0 disagreeing pixels with bvh and grid; allowed 0.3 % of the image (28 pixels).
        const size_t bad = disagreeingPixels(gpu, cpu);
        EXPECT_LE(bad, size_t(size) * size * 3 / 1000) << accelName(accel) << ": " << bad;
        // Same trees, so the same counts within the disagreeing pixels' share.
        const double rays = double(c.trace.rays);
        EXPECT_NEAR(double(g.trace.rays), rays, 0.01 * rays) << accelName(accel);
        EXPECT_NEAR(double(g.trace.reflectionRays), double(c.trace.reflectionRays), 0.01 * rays);
        EXPECT_NEAR(double(g.trace.transmissionRays), double(c.trace.transmissionRays), 0.01 * rays);
        EXPECT_NEAR(g.trace.triangleTestsPerRay(), c.trace.triangleTestsPerRay(), 0.01 * c.trace.triangleTestsPerRay());
        EXPECT_NEAR(g.trace.boxTestsPerRay(), c.trace.boxTestsPerRay(), 0.01 * c.trace.boxTestsPerRay());
        EXPECT_GT(g.trace.totalInternalReflections, 0u);  // the glass sphere traps rays
    }
    EXPECT_EQ(context.validationErrors(), 0u);
}

TEST(RayPass, GpuAcceleratorsGiveTheSameImage) {
    vk::Context context(validated());
    const uint32_t size = 64;
    GouraudRaster raster(context, size, size);
    const RasteredScene r = rasterScene(context, "mirror_glass.gltf", size, 300, &raster);
    ImageRGB reference;
    for (Accel accel : {Accel::none, Accel::bvh, Accel::grid}) {
        TraceOptions options;
        options.accel = accel;
        ImageRGB image = r.gouraud;
        const ReflectionPassStats pass = compositeReflectionsGpu(context, image, raster, r.trace, r.scene.cameras.at(0), options);
        EXPECT_GT(pass.trace.rays, 500u);
        if (accel == Accel::none) {
            EXPECT_GT(pass.trace.triangleTestsPerRay(), 100.0);  // every triangle behind a hit box
            reference = image;
            continue;
        }
        // The same closest hits (ties to the lower index) give the same arithmetic: bitwise equal
        // in practice; 1e-5 relative would only absorb a tie resolved to a coincident triangle.
        size_t different = 0;
        for (size_t i = 0; i < image.rgb.size(); ++i)
            different += std::fabs(image.rgb[i] - reference.rgb[i]) > 1e-5f * std::max(1.0f, std::fabs(reference.rgb[i]));
        EXPECT_EQ(different, 0u) << accelName(accel);
    }
    EXPECT_EQ(context.validationErrors(), 0u);
}

// luz view keeps one GPU tracer across frames: more calls than its descriptor pool has sets (each call
// returns the last one; lavapipe would not complain if it did not, real drivers would), and a
// new solution's radiance uploaded in place, must give exactly what a freshly built tracer gives.
TEST(RayPass, GpuTracerKeptAcrossFramesMatchesAFreshOne) {
    vk::Context context(validated());
    const uint32_t size = 48;
    GouraudRaster raster(context, size, size);
    RasteredScene r = rasterScene(context, "mirror_glass.gltf", size, 300, &raster);
    const Camera& camera = r.scene.cameras.at(0);
    const TraceOptions options;
    GpuWhittedTracer kept(context, r.trace, options);
    for (int frame = 0; frame < 6; ++frame) {  // the kernel's pool holds 4 sets
        ImageRGB image = r.gouraud;
        compositeReflectionsGpu(kept, image, raster, camera);
    }
    for (glm::vec3& c : r.trace.cornerRadiance) c = 2.0f * c + glm::vec3(0.01f, 0.0f, 0.02f);  // a new solution
    kept.updateRadiance();
    ImageRGB a = r.gouraud, b = r.gouraud;
    const ReflectionPassStats pa = compositeReflectionsGpu(kept, a, raster, camera);
    const ReflectionPassStats pb = compositeReflectionsGpu(context, b, raster, r.trace, camera, options);
    EXPECT_GT(pa.specularPixels, 100u);
    EXPECT_EQ(pa.trace.rays, pb.trace.rays);
    EXPECT_EQ(a.rgb, b.rgb);  // the same arithmetic on the same data: bitwise equal
    EXPECT_EQ(context.validationErrors(), 0u);
}

// A scene made by hand: squares of one material each, radiance I_local per corner, and the raster
// mesh drawn straight from the TraceScene (its corners are already per triangle, in order).
struct HandScene {
    std::vector<Material> materials;
    PatchMesh mesh;
    std::vector<glm::vec3> radiance;

    uint32_t material(const glm::vec3& c, float metallic, float roughness, const glm::vec3& emissive = glm::vec3(0.0f)) {
        GltfMaterialFactors f;
        f.name = "m" + std::to_string(materials.size());
        f.baseColorFactor = glm::vec4(c, 1.0f);
        f.metallicFactor = metallic;
        f.roughnessFactor = roughness;
        f.emissiveFactor = emissive;
        materials.push_back(mapMaterial(f));
        return uint32_t(materials.size() - 1);
    }
    // A square of half-size h centred at c, its front facing along n.
    void square(const glm::vec3& c, const glm::vec3& n, float h, uint32_t mat, const glm::vec3& localRadiance) {
        const glm::vec3 helper = std::fabs(n.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
        const glm::vec3 t1 = glm::normalize(glm::cross(helper, n)), t2 = glm::cross(n, t1);
        const std::array<glm::vec3, 4> p = {c - h * t1 - h * t2, c + h * t1 - h * t2, c + h * t1 + h * t2,
                                            c - h * t1 + h * t2};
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
        patch.normal = n;
        patch.area = 4.0f * h * h;
        patch.centre = c;
        mesh.patches.push_back(patch);
    }
    TraceScene trace() const { return makeTraceScene(materials, mesh, radiance); }
    static RasterMesh raster(const TraceScene& ts) {
        RasterMesh m;
        for (size_t i = 0; i < ts.triangles.corners.size(); ++i) {
            const bool emits = ts.materials[ts.triangleMaterial[i / 3]].emits();
            m.vertices.push_back({ts.triangles.corners[i], ts.cornerRadiance[i], emits ? 1.0f : 0.0f});
            m.indices.push_back(uint32_t(i));
        }
        return m;
    }
};

const glm::vec3 kLe(2.0f, 3.0f, 4.0f);

// Renders a hand scene on the GPU path from `eye` looking at `target`; returns the image and the
// visibility buffer.
ImageRGB gpuRender(vk::Context& context, const TraceScene& ts, const glm::vec3& eye, const glm::vec3& target,
                   const glm::vec3& up, uint32_t size, std::vector<VisibilitySample>& visibility,
                   ReflectionPassStats& stats) {
    Camera camera;
    camera.position = eye;
    camera.forward = glm::normalize(target - eye);
    camera.up = up;
    camera.yfov = 0.5f;
    camera.znear = 0.01f;
    GouraudRaster raster(context, size, size);
    ImageRGB image = raster.render(HandScene::raster(ts), camera, 200.0f);
    visibility = raster.visibility();
    stats = compositeReflectionsGpu(context, image, raster, ts, camera, TraceOptions{});
    return image;
}

TEST(RayPass, GpuMirrorShowsKrTimesTheEmitter) {
    vk::Context context(validated());
    HandScene h;
    const glm::vec3 c(0.9f, 0.6f, 0.3f);
    h.square({0, 0, 0}, {0, 0, 1}, 1.0f, h.material(c, 1.0f, 0.0f), glm::vec3(0.0f));
    // A big emitter facing the mirror from 2 m, so every reflected ray meets it.
    h.square({0, 0, 2}, {0, 0, -1}, 1000.0f, h.material(glm::vec3(0.0f), 0.0f, 1.0f, kLe / 4.0f), kLe);
    const TraceScene ts = h.trace();
    for (float degrees : {0.0f, 45.0f, 70.0f}) {
        const float a = glm::radians(degrees);
        const glm::vec3 eye(std::sin(a) * 1.5f, 0.0f, 0.2f + std::cos(a) * 1.5f);
        std::vector<VisibilitySample> visibility;
        ReflectionPassStats stats;
        const ImageRGB image = gpuRender(context, ts, eye, {0, 0, 0}, {0, 1, 0}, 32, visibility, stats);
        size_t mirrorPixels = 0;
        for (uint32_t i = 0; i < 32 * 32; ++i) {
            if (!visibility[i].hit() || ts.triangleMaterial[visibility[i].triangle] != 0) continue;
            ++mirrorPixels;
            const glm::vec3 I = image.at(i % 32, i / 32);
            // The brief's bound: float rounding of c L_e (values below 4) is ~1e-6.
            for (int k = 0; k < 3; ++k) ASSERT_NEAR(I[k], c[k] * kLe[k], 1e-3f) << degrees << " pixel " << i;
        }
        EXPECT_GT(mirrorPixels, 50u) << degrees;
        EXPECT_EQ(stats.specularPixels, mirrorPixels);
        EXPECT_EQ(stats.trace.rays, mirrorPixels);  // one reflection each; the emitter is diffuse
    }
    EXPECT_EQ(context.validationErrors(), 0u);
}

TEST(RayPass, GpuMirrorFarFromTheOriginDoesNotSeeItself) {
    // 1e4 m from the origin a float's ulp is ~1 mm: an unoffset reflection would hit the mirror it
    // starts on and read its (zero) radiance. A tilted mirror facing an emitter 3 m off.
    vk::Context context(validated());
    HandScene h;
    const glm::vec3 centre(6000.0f, 6000.0f, 5291.503f);  // |centre| = 1e4
    const glm::vec3 n = glm::normalize(glm::vec3(-1.0f, 0.3f, 0.2f));
    const glm::vec3 c(0.95f, 0.9f, 0.8f);
    h.square(centre, n, 1.0f, h.material(c, 1.0f, 0.0f), glm::vec3(0.0f));
    h.square(centre + 3.0f * n, -n, 50.0f, h.material(glm::vec3(0.0f), 0.0f, 1.0f, kLe / 4.0f), kLe);
    const TraceScene ts = h.trace();
    const glm::vec3 t1 = glm::normalize(glm::cross(glm::vec3(0, 1, 0), n));
    std::vector<VisibilitySample> visibility;
    ReflectionPassStats stats;
    const ImageRGB image = gpuRender(context, ts, centre + 1.5f * n + 0.3f * t1, centre, {0, 1, 0}, 32, visibility, stats);
    size_t mirrorPixels = 0;
    for (uint32_t i = 0; i < 32 * 32; ++i) {
        if (!visibility[i].hit() || ts.triangleMaterial[visibility[i].triangle] != 0) continue;
        ++mirrorPixels;
        const glm::vec3 I = image.at(i % 32, i / 32);
        // Uniform emitter: only float rounding of c L_e, so 1e-3 relative.
        for (int k = 0; k < 3; ++k) ASSERT_NEAR(I[k], c[k] * kLe[k], 1e-3f * kLe[k]) << "pixel " << i;
    }
    EXPECT_GT(mirrorPixels, 100u);
    EXPECT_EQ(stats.trace.rays, mirrorPixels);  // each reflection met the emitter, not the mirror
    EXPECT_EQ(context.validationErrors(), 0u);
}

nlohmann::json readJson(const std::filesystem::path& path) {
    std::ifstream in(path);
    return nlohmann::json::parse(in);
}

TEST(RayPass, RenderDeviceGpuTracesOnTheDeviceWithValidation) {
    // test_main.cpp sets LUZ_VALIDATION=1, which the luz child process inherits: any validation
    // error makes it fail with exit 1.
    const auto dir = test::scratchDir("ray_pass_render_gpu");
    // --refine-spp 0 on both devices: the refinement's first hits come from primary rays on the CPU and
    // from the raster pass on the device, which part on edge samples, and a pixel refined on one device
    // only differs by its sampling (adaptive_samples_test compares the refined images). Here the two
    // ray passes start from the same first hits.
    const auto scene = test::scenePath("mirror_glass.gltf").string() + " --refine-spp 0";
    const auto run = test::runLuz("render " + scene + " --device gpu --width 64 --max-patches 150 --tolerance 0.02 --quiet -o " +
                                  (dir / "g.exr").string() + " --stats " + (dir / "g.json").string());
    ASSERT_EQ(run.exitCode, 0) << run.output;
    const auto g = readJson(dir / "g.json");
    EXPECT_TRUE(g["validation"].get<bool>());
    EXPECT_EQ(g["validation_errors"].get<int>(), 0);
    EXPECT_NE(g["ray_pass"]["device"].get<std::string>(), "cpu");
    EXPECT_EQ(g["ray_pass"]["device"], g["device"]);
    EXPECT_EQ(g["stage_devices"]["reflections"], g["device"]);
    EXPECT_GT(g["ray_pass"]["rays"].get<double>(), 100.0);
    EXPECT_GT(g["ray_pass"]["box_tests_per_ray"].get<double>(), 1.0);
    EXPECT_GT(g["ray_pass"]["triangle_tests_per_ray"].get<double>(), 0.5);
    const ImageRGB image = readExr(dir / "g.exr");
    size_t nonFinite = 0;
    for (float v : image.rgb) nonFinite += !std::isfinite(v);
    EXPECT_EQ(nonFinite, 0u);

    const auto cpuRun = test::runLuz("render " + scene + " --device cpu --width 64 --max-patches 150 --tolerance 0.02 --quiet -o " +
                                     (dir / "c.exr").string() + " --stats " + (dir / "c.json").string());
    ASSERT_EQ(cpuRun.exitCode, 0) << cpuRun.output;
    EXPECT_EQ(readJson(dir / "c.json")["ray_pass"]["device"], "cpu");
    // The GPU image against the CPU's, pixel by pixel (support/image_agreement.h: sum_c |g - c| over
    // sum_c c plus 1 % of the mean). The two differ by float rounding: the ray pass runs the same
    // arithmetic (shared/ray_math.h) and the GPU solve (float32 shots, compensated sums) agrees with
    // the CPU's (float64) far below the tolerance's effect on the image. Measured: mean 2.7e-6,
    // worst pixel 1.1e-5. Allowed: mean 1e-4, and 0.3 % of the pixels above 1e-3 (a secondary ray
    // grazing an edge may pick the neighbour surface, as in GpuTracerAgreesWithTheCpuTwin). A GPU
    // ray pass that lost the reflections (the mirror and the sphere, ~9 % of the view) would be
    // off by ~1e-2 in the mean.
    const test::ImageAgreement d = test::imageAgreement(image, readExr(dir / "c.exr"));
    std::printf("GPU vs CPU image: mean relative difference %.3g, worst pixel %.3g (pixel %zu), above 1e-3: %zu of %zu\n",
                d.meanRelative, d.maxRelative, d.worstPixel, d.countAbove(1e-3), d.pixels);
    EXPECT_LT(d.meanRelative, 1e-4);
    EXPECT_LE(d.countAbove(1e-3), d.pixels * 3 / 1000);

    // Deeper than the shader's fixed stack: refused up front (exit 2), nothing written.
    const auto deep = test::runLuz("render " + scene + " --device gpu --width 16 --max-depth 17 --quiet -o " +
                                   (dir / "d.exr").string());
    EXPECT_EQ(deep.exitCode, 2) << deep.output;
    EXPECT_FALSE(std::filesystem::exists(dir / "d.exr"));
}

// (With --direct patch: the default --direct pixel traces every visible pixel's direct light.)
TEST(RayPass, DiffuseSceneCostsNothingWithReflectionsAuto) {
    const auto dir = test::scratchDir("ray_pass_diffuse");
    const auto run = test::runLuz("render " + test::scenePath("cornell_box.gltf").string() +
                                  " --direct patch --device cpu --width 32 --max-patches 200 --quiet -o " + (dir / "a.exr").string() +
                                  " --stats " + (dir / "a.json").string());
    ASSERT_EQ(run.exitCode, 0) << run.output;
    const auto s = readJson(dir / "a.json");
    EXPECT_EQ(s["ray_pass"]["device"], "none");
    EXPECT_EQ(s["rays"].get<int>(), 0);
    EXPECT_EQ(s["reflections"].get<double>(), 0.0);
}

}  // namespace
}  // namespace luz
