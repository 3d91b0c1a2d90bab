// Punctual-light highlights in the GPU ray pass (shaders/whitted.comp), with validation on: on
// scenes/point_lights.gltf (a point and a spot light, a chrome sphere, a mirror) the GPU image agrees
// with the CPU twin's by the same metric as RayPass.GpuTracerAgreesWithTheCpuTwin, with every
// accelerator and each light alone (and a directional light added, whose shadow rays go through a
// BVH); the highlights are there (their added radiance summed over the image matches the CPU's, and
// is far from zero); zero NaN/Inf; `luz render --device gpu` traces the lit scene on the device.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>

#include <nlohmann/json.hpp>

#include "radiosity/mesh/mesher.h"
#include "radiosity/solve/problem.h"
#include "radiosity/mesh/vertex_radiosity.h"
#include "raytrace/whitted_cpu.h"
#include "render/composite.h"
#include "render/composite_gpu.h"
#include "render/output/exr_io.h"
#include "render/raster/gouraud_raster.h"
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

// point_lights.gltf through the raster pass, shaded with a made-up ambient B = 0.5 pi rho (the
// highlights, not the radiosity, are under test; the scene has no emitter).
struct LitScene {
    Scene scene;
    PatchMesh mesh;
    TraceScene trace;
    ImageRGB gouraud;
    std::vector<VisibilitySample> visibility;
};

LitScene rasterLitScene(vk::Context& context, GouraudRaster& raster) {
    LitScene r;
    r.scene = loadScene(test::scenePath("point_lights.gltf"));
    MeshingOptions m;
    m.maxPatches = 400;
    r.mesh = meshScene(r.scene, m);
    const RadiosityProblem problem = RadiosityProblem::fromScene(r.scene, r.mesh);
    std::vector<glm::dvec3> B(r.mesh.size());
    for (size_t i = 0; i < B.size(); ++i) B[i] = problem.emission[i] + 0.5 * std::numbers::pi * problem.rho[i];
    const auto vertexB = vertexRadiosity(r.mesh, B);
    r.trace = makeTraceScene(r.scene, r.mesh, radianceFromRadiosity(vertexB));
    r.gouraud = raster.render(makeRasterMesh(r.scene, r.mesh, vertexB), r.scene.cameras.at(0), r.scene.bounds.diagonal());
    r.visibility = raster.visibility();
    (void)context;
    return r;
}

// RayPass's agreement metric: a pixel agrees when every channel has
// |gpu - cpu| <= 1e-4 max(|cpu|, 1e-2 max(cpu)).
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

// Sum over the image of what the highlights add (image minus the same pass without lights).
double addedRadiance(const ImageRGB& lit, const ImageRGB& unlit) {
    double sum = 0.0;
    for (size_t i = 0; i < lit.rgb.size(); ++i) sum += double(lit.rgb[i]) - double(unlit.rgb[i]);
    return sum;
}

struct Comparison {
    ReflectionPassStats cpu, gpu;
    size_t disagreeing = 0, nonFinite = 0;
    double cpuAdded = 0.0, gpuAdded = 0.0;
};

Comparison compareDevices(vk::Context& context, const GouraudRaster& raster, const LitScene& r, TraceScene& trace,
                          Accel accel) {
    const Camera& camera = r.scene.cameras.at(0);
    TraceOptions options;
    options.accel = accel;
    Comparison out;
    ImageRGB cpu = r.gouraud, gpu = r.gouraud, unlit = r.gouraud;
    out.cpu = compositeReflectionsFromVisibility(cpu, r.visibility, trace, camera, options);
    out.gpu = compositeReflectionsGpu(context, gpu, raster, trace, camera, options);
    std::vector<PunctualLight> lights;
    std::swap(lights, trace.lights);
    compositeReflectionsFromVisibility(unlit, r.visibility, trace, camera, options);
    std::swap(lights, trace.lights);
    for (float v : gpu.rgb) out.nonFinite += !std::isfinite(v);
    out.disagreeing = disagreeingPixels(gpu, cpu);
    out.cpuAdded = addedRadiance(cpu, unlit);
    out.gpuAdded = addedRadiance(gpu, unlit);
    return out;
}

// The checks every configuration shares. Tolerances: pixels as RayPass (measured: see the printout;
// allowed 0.3 % of the image); counts within 1 % of the CPU's (the disagreeing pixels' share); the
// highlights' added radiance, summed, within 1e-3 of the CPU's: the lobe (n = 4998) is evaluated
// well conditioned (shared/punctual.h) and agrees to ~1e-5 per pixel, so 1e-3 leaves room for a
// shadow-boundary pixel, while a missing GPU highlight would be off by 100 %.
void expectAgreement(const Comparison& c, size_t pixels, const std::string& what) {
    std::printf("%s: %zu disagreeing pixels, highlights CPU %llu GPU %llu, added radiance CPU %.6g GPU %.6g "
                "(rel %.2e), shadow tests/ray CPU %.2f GPU %.2f\n",
                what.c_str(), c.disagreeing, (unsigned long long)c.cpu.trace.highlights,
                (unsigned long long)c.gpu.trace.highlights, c.cpuAdded, c.gpuAdded,
                std::fabs(c.gpuAdded - c.cpuAdded) / std::max(c.cpuAdded, 1e-30), c.cpu.trace.testsPerShadowRay(),
                c.gpu.trace.testsPerShadowRay());
    EXPECT_EQ(c.gpu.specularPixels, c.cpu.specularPixels) << what;
    EXPECT_EQ(c.nonFinite, 0u) << what;
    EXPECT_LE(c.disagreeing, pixels * 3 / 1000) << what;
    EXPECT_GT(c.cpu.trace.highlights, 20u) << what;  // the lights do show in the chrome and the mirror
    const double n = double(c.cpu.trace.highlights), shadowRays = double(c.cpu.trace.shadowRays);
    EXPECT_NEAR(double(c.gpu.trace.highlights), n, 0.01 * n) << what;
    EXPECT_NEAR(double(c.gpu.trace.shadowRays), shadowRays, 0.01 * shadowRays) << what;
    EXPECT_NEAR(c.gpu.trace.testsPerShadowRay(), c.cpu.trace.testsPerShadowRay(), 0.01 * c.cpu.trace.testsPerShadowRay())
        << what;
    EXPECT_GT(c.cpuAdded, 0.0) << what;
    EXPECT_NEAR(c.gpuAdded, c.cpuAdded, 1e-3 * c.cpuAdded) << what;
}

TEST(HighlightGpu, PointLightsSceneAgreesWithTheCpuTwin) {
    vk::Context context(validated());
    const uint32_t size = 128;
    GouraudRaster raster(context, size, size);
    LitScene r = rasterLitScene(context, raster);
    ASSERT_EQ(r.scene.lights.size(), 2u);
    r.trace.lights = r.scene.lights;
    for (Accel accel : {Accel::bvh, Accel::grid, Accel::none})
        expectAgreement(compareDevices(context, raster, r, r.trace, accel), size_t(size) * size,
                        std::string("both lights, ") + accelName(accel));
    EXPECT_EQ(context.validationErrors(), 0u);
}

TEST(HighlightGpu, EachLightAloneAndADirectionalLight) {
    vk::Context context(validated());
    const uint32_t size = 128;
    GouraudRaster raster(context, size, size);
    LitScene r = rasterLitScene(context, raster);
    ASSERT_EQ(r.scene.lights.size(), 2u);
    const PunctualLight& bulb = r.scene.lights[0];
    ASSERT_EQ(bulb.type, LightType::point);
    r.trace.lights = {bulb};
    expectAgreement(compareDevices(context, raster, r, r.trace, Accel::bvh), size_t(size) * size, "point light alone");
    // The scene's spot lights the floor, out of the mirror's and the sphere's view; this one, between
    // the camera and the back-wall mirror, shows in the mirror at a point about 0.16 rad off its
    // axis, inside the cone's falloff band (0.1 to 0.25 rad), so the falloff shapes the highlight.
    PunctualLight spot;
    spot.name = "spot at the mirror";
    spot.type = LightType::spot;
    spot.position = glm::vec3(0.2f, 0.35f, 0.05f);
    spot.direction = glm::normalize(glm::vec3(0.28f, 0.385f, 0.559f) - spot.position);
    spot.intensity = glm::vec3(0.3f, 0.35f, 0.4f);
    spot.innerConeAngle = 0.1f;
    spot.outerConeAngle = 0.25f;
    r.trace.lights = {spot};
    expectAgreement(compareDevices(context, raster, r, r.trace, Accel::bvh), size_t(size) * size, "spot light alone");
    // A directional light through the room's open front from behind the camera, so the back-wall
    // mirror shows it (its shadow rays go to infinity through the BVH, not a light buffer).
    PunctualLight sun;
    sun.name = "sun";
    sun.type = LightType::directional;
    sun.direction = glm::normalize(glm::vec3(0.03f, -0.05f, 1.0f));
    sun.intensity = glm::vec3(2.0f);
    r.trace.lights = {sun};
    expectAgreement(compareDevices(context, raster, r, r.trace, Accel::bvh), size_t(size) * size, "directional");
    EXPECT_EQ(context.validationErrors(), 0u);
}

// The README's point_lights row, pixel by pixel: the chrome sphere shows the bulb's highlight, a
// small spot in the upper left of the sphere's image far brighter than the rest of the sphere, and
// no highlight of the spot light (the point that would mirror it lies outside its cone). Only the
// pixels whose visible triangle is the chrome material count (the mirror shows the bulb too).
// CPU ray pass over the device's visibility buffer, 256 x 256 (the spot is about 3 pixels across at
// 512 x 512).
TEST(HighlightGpu, TheChromeSphereShowsTheBulbAndNotTheSpot) {
    vk::Context context(validated());
    const uint32_t size = 256;
    GouraudRaster raster(context, size, size);
    LitScene r = rasterLitScene(context, raster);
    ASSERT_EQ(r.scene.lights.size(), 2u);
    ASSERT_EQ(r.scene.lights[0].type, LightType::point);
    ASSERT_EQ(r.scene.lights[1].type, LightType::spot);
    const Camera& camera = r.scene.cameras.at(0);
    const TraceOptions options;
    // Per pixel, what a light set adds to the pixels that see chrome.
    auto addedOnChrome = [&](std::vector<PunctualLight> lights) {
        ImageRGB lit = r.gouraud, unlit = r.gouraud;
        r.trace.lights = std::move(lights);
        compositeReflectionsFromVisibility(lit, r.visibility, r.trace, camera, options);
        r.trace.lights.clear();
        compositeReflectionsFromVisibility(unlit, r.visibility, r.trace, camera, options);
        std::vector<double> added(size_t(size) * size, -1.0);  // -1: not chrome
        for (size_t i = 0; i < added.size(); ++i) {
            const VisibilitySample& v = r.visibility[i];
            if (!v.hit() || r.trace.materials[r.trace.triangleMaterial[v.triangle]].name != "chrome") continue;
            added[i] = 0.0;
            for (int k = 0; k < 3; ++k) added[i] += double(lit.rgb[3 * i + k]) - double(unlit.rgb[3 * i + k]);
        }
        return std::pair{added, lit};
    };
    const auto [bulb, lit] = addedOnChrome({r.scene.lights[0]});
    const auto [spot, unused] = addedOnChrome({r.scene.lights[1]});
    (void)unused;
    size_t chrome = 0, peak = 0;
    uint32_t x0 = size, x1 = 0, y0 = size, y1 = 0;
    std::vector<double> sphere;
    double spotPeak = 0.0;
    for (size_t i = 0; i < bulb.size(); ++i) {
        if (bulb[i] < 0.0) continue;
        ++chrome;
        const uint32_t x = uint32_t(i % size), y = uint32_t(i / size);
        x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
        if (bulb[i] > bulb[peak] || bulb[peak] < 0.0) peak = i;
        sphere.push_back(double(lit.rgb[3 * i]) + lit.rgb[3 * i + 1] + lit.rgb[3 * i + 2]);
        spotPeak = std::max(spotPeak, spot[i]);
    }
    ASSERT_GT(chrome, 100u) << "the sphere is in view";
    std::nth_element(sphere.begin(), sphere.begin() + long(sphere.size() / 2), sphere.end());
    const double median = sphere[sphere.size() / 2];
    size_t bright = 0;  // the spot's size: pixels above half its peak
    for (double a : bulb) bright += a > 0.5 * bulb[peak];
    const uint32_t px = uint32_t(peak % size), py = uint32_t(peak / size);
    std::printf("chrome sphere: %zu pixels in [%u, %u] x [%u, %u], bulb highlight peak %.4g at (%u, %u) "
                "(%zu pixels above half of it), sphere median %.4g; the spot light adds at most %.3g there\n",
                chrome, x0, x1, y0, y1, bulb[peak], px, py, bright, median, spotPeak);
    EXPECT_GT(bulb[peak], 100.0 * median) << "a highlight of the bulb on the sphere";
    EXPECT_LE(bright, 16u) << "a spot, not a broad glow";
    EXPECT_LT(px, (x0 + x1) / 2) << "left of the sphere's centre";
    EXPECT_LT(py, (y0 + y1) / 2) << "above it (rows go down)";
    EXPECT_LT(spotPeak, 1e-6 * bulb[peak]) << "the spot light makes no highlight on the sphere";
    EXPECT_EQ(context.validationErrors(), 0u);
}

TEST(HighlightGpu, RenderDeviceGpuTracesTheLitSceneOnTheDevice) {
    const auto dir = test::scratchDir("HighlightGpu_Render");
    const std::string scene = test::scenePath("point_lights.gltf").string();
    // --refine-spp 0: the shadow-ray counts below are compared exactly, and the refinement's first
    // hits (primary rays on the CPU, the raster pass on the device) part on a few edge samples.
    const std::string args =
        " --width 64 --height 64 --max-patches 300 --hemicube 32 --solver jacobi --tolerance 1e-5 --refine-spp 0";
    nlohmann::json stats[2];
    ImageRGB images[2];
    const char* devices[2] = {"cpu", "gpu"};
    for (int d = 0; d < 2; ++d) {
        const auto exr = dir / (std::string(devices[d]) + ".exr"), json = dir / (std::string(devices[d]) + ".json");
        const auto r = test::runLuz("render " + scene + args + " --device " + devices[d] + " -o " + exr.string() +
                                    " --stats " + json.string());
        ASSERT_EQ(r.exitCode, 0) << r.output;
        EXPECT_EQ(r.output.find("runs on the CPU"), std::string::npos) << r.output;  // no fallback any more
        std::ifstream in(json);
        stats[d] = nlohmann::json::parse(in);
        images[d] = readExr(exr);
    }
    EXPECT_NE(stats[1]["ray_pass"]["device"].get<std::string>(), "cpu");  // the ray pass ran on the device
    EXPECT_EQ(stats[1]["validation_errors"], 0);
    EXPECT_EQ(stats[0]["shadow_rays"], stats[1]["shadow_rays"]);  // first shot + highlight shadow rays
    size_t nonFinite = 0;
    for (float v : images[1].rgb) nonFinite += !std::isfinite(v);
    EXPECT_EQ(nonFinite, 0u);
    // The GPU image against the CPU's, pixel by pixel (support/image_agreement.h), as
    // RayPass.RenderDeviceGpuTracesOnTheDeviceWithValidation: the solve at tolerance 1e-5 so the
    // float32 GPU Jacobi and the float64 CPU one stop within 1e-5 of each other (at 1e-3 they
    // differed by up to 8e-3 per pixel, the solve's, not the ray pass's). Measured: mean 5.6e-6,
    // worst pixel 8.1e-5. Allowed: mean 1e-4, 0.3 % of the pixels above 1e-3. A GPU pass without
    // the highlights or the reflections would be off by far more in the mean.
    const test::ImageAgreement d = test::imageAgreement(images[1], images[0]);
    std::printf("GPU vs CPU image: mean relative difference %.3g, worst pixel %.3g (pixel %zu), above 1e-3: %zu of %zu\n",
                d.meanRelative, d.maxRelative, d.worstPixel, d.countAbove(1e-3), d.pixels);
    EXPECT_LT(d.meanRelative, 1e-4);
    EXPECT_LE(d.countAbove(1e-3), d.pixels * 3 / 1000);
}

}  // namespace
}  // namespace luz
