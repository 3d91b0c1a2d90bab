// The two-pass image (issue 18): `--direct pixel` takes each visible point's direct light from
// shadow rays and only the rest from the radiosity solution (B - E - rho H_direct, interpolated),
// `--direct patch` shows B itself. Nothing may be counted twice or lost: furnaces read
// L_e / (1 - rho) as before; a scene lit by a distant emitter, meshed finely, gives the patch image;
// a point light's shadow edge lands on the pixel the geometry puts it; both devices give one image;
// the random numbers are the pixel's (the image does not depend on the thread count).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <tuple>

#include <nlohmann/json.hpp>
#include <tbb/global_control.h>

#include "radiosity/mesh/mesher.h"
#include "radiosity/mesh/vertex_radiosity.h"
#include "raytrace/trace_scene.h"
#include "raytrace/whitted_cpu.h"
#include "render/output/exr_io.h"
#include "scene/gltf_loader.h"
#include "support/cad_assembly.h"
#include "support/gltf_writer.h"
#include "support/render_run.h"
#include "support/test_support.h"

namespace luz {
namespace {

using test::Rendered;

Rendered render(const std::string& scene, const std::string& tag, const std::string& args) {
    return test::renderWithStats(scene, "direct_pixel_" + tag, args);
}

double mean(const ImageRGB& a) {
    double s = 0.0;
    for (float v : a.rgb) s += v;
    return a.rgb.empty() ? 0.0 : s / double(a.rgb.size());
}

// Mean over pixels of |a - b|, over the mean of b (all channels).
double relativeL1(const ImageRGB& a, const ImageRGB& b) {
    double diff = 0.0;
    for (size_t i = 0; i < a.rgb.size(); ++i) diff += std::fabs(double(a.rgb[i]) - double(b.rgb[i]));
    return diff / double(a.rgb.size()) / mean(b);
}

// Furnaces (scenes/furnace_*.gltf: a closed unit box, every wall emitting L_e = 1 with reflectance
// rho): B = E / (1 - rho) everywhere, so every pixel reads 1 / (1 - rho). With --direct pixel the
// direct part, rho H / pi with H = E (the walls close the hemisphere), comes from the shadow rays;
// the rest, B - E - rho H_direct, from the patches. A direct light counted twice reads
// (1 + rho) / (1 - rho) (+50 % at rho 0.5), one lost (1 - rho) / (1 - rho) (-50 %).
// - Image mean within 0.5 % of 1 / (1 - rho) (the bound); measured below.
// - Per pixel the direct part is a Monte Carlo estimate: mean |L / (1 / (1 - rho)) - 1| over the
//   pixels measured 2.3 % at rho 0.5 (the direct part is half of each pixel there), 0.87 % at 0.9
//   (a tenth), at the default 16 samples; bound 4 % and 2 %. Without the cosine rays' multiple
//   importance sampling the pixels next to a wall read up to 6x (area sampling's 1 / r^2).
TEST(DirectPixel, FurnacesAreUnchanged) {
    for (auto [name, rho, mreBound] : {std::tuple{"furnace_50", 0.5, 0.04}, std::tuple{"furnace_90", 0.9, 0.02}}) {
        const Rendered r = render(test::scenePath(std::string(name) + ".gltf").string(), name,
                                  "--width 48 --height 48 --device cpu --max-patches 300 --hemicube 64 --direct pixel");
        ASSERT_EQ(r.image.width, 48u) << name;
        const double expected = 1.0 / (1.0 - rho);
        double worst = 0.0, mre = 0.0;
        for (float v : r.image.rgb) {
            worst = std::max(worst, std::fabs(v / expected - 1.0));
            mre += std::fabs(v / expected - 1.0) / double(r.image.rgb.size());
        }
        std::printf("%s --direct pixel: image mean / (1 / (1 - rho)) = %.5f, per pixel mean |L / expected - 1| %.4f, "
                    "worst %.4f\n", name, mean(r.image) / expected, mre, worst);
        EXPECT_NEAR(mean(r.image) / expected, 1.0, 0.005) << name;
        EXPECT_LT(mre, mreBound) << name;
        EXPECT_EQ(r.stats["direct"], "pixel");
        EXPECT_GT(r.stats["direct_shadow_rays"].get<uint64_t>(), 0u);
        EXPECT_GE(r.stats["shadow_rays"].get<uint64_t>(), r.stats["direct_shadow_rays"].get<uint64_t>());
    }
}

// Many emitters: a CAD assembly as a furnace (every one of its 84 parts, room and light emits
// L_e = 1 and reflects 0.5: every pixel reads 1 / (1 - rho) = 2, up to the patches' own deficit,
// 0.7 % at 300 patches: CadAssembly.FurnaceOnAClusteredAssemblyReadsEOverOneMinusRho). Each
// emitter's irradiance at a point is bounded before any ray, and those far below the others take
// fewer area samples (direct_sampling.h, after Ward 1991). Measured at 48 x 48: 16 samples per
// emitter took 1 364 direct rays a pixel, image mean 0.9909 of 2, pixels 3.8 % from 2 on average;
// shared by their light, 117 rays, 0.9915, 4.2 %. Asserted: the pixel image's mean within 0.5 % of
// the patch image's (nothing counted twice or lost), its pixels within 5 % of 2 on average, and
// fewer than 150 rays a pixel.
TEST(DirectPixel, ManyEmittersShareTheSamplesByTheirLight) {
    test::CadAssembly assembly = test::smallCadAssembly();
    std::vector<test::GltfMesh> meshes = test::cadGltfMeshes(assembly);
    for (test::GltfMesh& m : meshes) {
        m.baseColor = glm::vec3(0.5f);
        m.emissive = glm::vec3(1.0f);
        m.metallic = 0.0f;
        m.roughness = 1.0f;
    }
    ASSERT_GT(meshes.size(), 80u);
    const std::filesystem::path path = test::scratchDir("direct_pixel_cad_furnace") / "cad_furnace.gltf";
    test::writeFile(path, test::gltfScene(meshes, assembly.camera));
    const std::string args = "--width 48 --height 48 --spp 1 --device cpu --max-patches 300 --hemicube 64 --direct ";
    const Rendered r = render(path.string(), "many_emitters", args + "pixel");
    const Rendered patch = render(path.string(), "many_emitters_patch", args + "patch");
    ASSERT_EQ(r.image.width, 48u);
    ASSERT_EQ(patch.image.width, 48u);
    const double expected = 2.0;
    double mre = 0.0;
    for (float v : r.image.rgb) mre += std::fabs(v / expected - 1.0) / double(r.image.rgb.size());
    const double rays = r.stats["direct_shadow_rays"].get<double>() / (48.0 * 48.0);
    std::printf("CAD furnace --direct pixel: image mean / 2 = %.5f (patch image %.5f), per pixel mean |L / 2 - 1| %.4f, "
                "%.1f direct rays a pixel\n", mean(r.image) / expected, mean(patch.image) / expected, mre, rays);
    EXPECT_NEAR(mean(r.image) / mean(patch.image), 1.0, 0.005);
    EXPECT_LT(mre, 0.05);
    EXPECT_LT(rays, 150.0);
    // The device's ray pass shares the samples the same way (the same points: the image within
    // 1e-3 of the mean, as DirectPixel.CpuAndGpuAgree asks).
    const Rendered gpu = render(path.string(), "many_emitters_gpu",
                                "--width 48 --height 48 --spp 1 --device gpu --max-patches 300 --hemicube 64 --direct pixel");
    ASSERT_EQ(gpu.image.width, 48u);
    std::printf("device: image mean / 2 = %.5f, %.2e of the mean from the CPU's (L1)\n", mean(gpu.image) / expected,
                relativeL1(gpu.image, r.image));
    EXPECT_LT(relativeL1(gpu.image, r.image), 1e-3);
}

// A floor and a wall lit by one small emitter far above (0.2 m square, 8 m up: its solid angle
// varies by under 1 % over the floor, so the patches' mean of its light is its light at each
// pixel, and the hemicube sees it as the rays do). Meshed at 5 cm, the two images must agree: the
// patch image's direct light is the patch mean, the pixel image's the point's; the wall's
// reflected light is indirect in both. Mean |difference| under 1 % of the image mean (the
// issue's bound); measured below. Forgetting to take rho H out of B makes the pixel image twice
// as bright where the emitter lights it (fails by far).
TEST(DirectPixel, DistantEmitterGivesThePatchImage) {
    test::GltfCamera camera;
    camera.eye = {0.0f, 2.0f, 2.5f};
    camera.target = {0.0f, 0.0f, 0.0f};
    camera.yfov = 0.7f;
    std::vector<test::GltfMesh> meshes;
    meshes.push_back(test::quadY(-1.0f, -1.0f, 1.0f, 1.0f, 0.0f, true, glm::vec3(0.6f)));
    test::GltfMesh light = test::quadY(-0.1f, -0.1f, 0.1f, 0.1f, 8.0f, false, glm::vec3(0.0f));
    light.emissive = glm::vec3(1.0f);
    meshes.push_back(light);
    // A wall at z = -1 facing +z, from the floor up to 1 m.
    test::GltfMesh wall;
    wall.positions = {{-1.0f, 0.0f, -1.0f}, {1.0f, 0.0f, -1.0f}, {1.0f, 1.0f, -1.0f}, {-1.0f, 1.0f, -1.0f}};
    wall.indices = {0, 1, 2, 0, 2, 3};
    wall.baseColor = glm::vec3(0.8f);
    meshes.push_back(wall);
    nlohmann::json doc = nlohmann::json::parse(test::gltfScene(meshes, camera));
    // L_e = 1000: the emitter's 0.04 m^2 at 8 m give E about pi 1000 0.04 / (pi 64) = 0.6.
    for (auto& m : doc["materials"])
        if (m.contains("emissiveFactor") && m["emissiveFactor"][0].get<double>() > 0.0) {
            m["emissiveFactor"] = {1.0, 1.0, 1.0};
            m["extensions"] = {{"KHR_materials_emissive_strength", {{"emissiveStrength", 1000.0}}}};
        }
    doc["extensionsUsed"] = {"KHR_materials_emissive_strength"};
    const auto dir = test::scratchDir("direct_pixel_distant_scene");
    const auto path = dir / "distant.gltf";
    std::ofstream(path) << doc.dump();
    const std::string common = "--width 64 --height 64 --device cpu --patch-size 0.05 --hemicube 128 --tolerance 1e-4";
    const Rendered patch = render(path.string(), "distant_patch", common + " --direct patch");
    const Rendered pixel = render(path.string(), "distant_pixel", common + " --direct pixel --light-samples 4");
    ASSERT_EQ(pixel.image.rgb.size(), patch.image.rgb.size());
    ASSERT_GT(mean(patch.image), 0.0);
    const double d = relativeL1(pixel.image, patch.image);
    std::printf("distant emitter, 5 cm patches: mean |pixel - patch| / mean = %.4f, mean ratio %.5f\n", d,
                mean(pixel.image) / mean(patch.image));
    EXPECT_LT(d, 0.01);
    EXPECT_NEAR(mean(pixel.image) / mean(patch.image), 1.0, 0.01);
}

// A point light 1 m above the floor and 1 m to the side of a 0.5 m wall (the plane x = 0, facing
// +x): the wall's top edge casts the floor's shadow edge on the line x = -1 (the light at (1, 1),
// the edge at (0, 0.5): the ray through them reaches y = 0 at x = -1). The camera stands above
// x = -1 looking down the line, so the edge is the image's middle: columns 0 .. 31 lit, 32 .. 63
// in shadow (x in [-1, 0]: nothing else lights it, the wall's back is black). The pixels either
// side of the edge must be lit and dark; the patch image smears the edge over a patch (0.25 m,
// about 6 pixels here), and fails.
TEST(DirectPixel, PointLightShadowEdgeLandsOnItsPixel) {
    test::GltfCamera camera;
    camera.eye = {-1.0f, 3.0f, 1.5f};
    camera.target = {-1.0f, 0.0f, 0.0f};
    camera.yfov = 0.6f;
    std::vector<test::GltfMesh> meshes;
    meshes.push_back(test::quadY(-3.0f, -3.0f, 3.0f, 3.0f, 0.0f, true, glm::vec3(0.5f)));
    test::GltfMesh wall;
    wall.positions = {{0.0f, 0.0f, 3.0f}, {0.0f, 0.0f, -3.0f}, {0.0f, 0.5f, -3.0f}, {0.0f, 0.5f, 3.0f}};
    wall.indices = {0, 1, 2, 0, 2, 3};
    wall.baseColor = glm::vec3(0.5f);
    meshes.push_back(wall);
    nlohmann::json doc = nlohmann::json::parse(test::gltfScene(meshes, camera));
    doc["nodes"].push_back({{"translation", {1.0, 1.0, 0.0}}, {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
    doc["scenes"][0]["nodes"].push_back(doc["nodes"].size() - 1);
    doc["extensionsUsed"] = {"KHR_lights_punctual"};
    doc["extensions"] = {{"KHR_lights_punctual", {{"lights", nlohmann::json::array({{{"type", "point"}, {"intensity", 1.0}}})}}}};
    const auto dir = test::scratchDir("direct_pixel_edge_scene");
    const auto path = dir / "edge.gltf";
    std::ofstream(path) << doc.dump();
    for (const char* device : {"cpu", "gpu"}) {
        const Rendered r = render(path.string(), std::string("edge_") + device,
                                  std::string("--width 64 --height 64 --patch-size 0.25 --hemicube 64 --device ") + device);
        ASSERT_EQ(r.image.width, 64u) << device;
        for (uint32_t y = 16; y < 48; ++y) {
            const float far = r.image.at(24, y).g, lit = r.image.at(31, y).g, dark = r.image.at(32, y).g;
            ASSERT_GT(far, 0.0f) << device << " row " << y;
            EXPECT_GT(lit, 0.9f * far) << device << " row " << y << ": the edge's lit pixel";
            EXPECT_LT(dark, 0.05f * far) << device << " row " << y << ": the edge's shadowed pixel";
        }
    }
}

// Both devices trace the same shadow rays to the same points (shared/direct_sampling.h): the
// images agree within 1e-3 of the mean (mean |difference|, the bound), on the Cornell box
// (an area light), the point-lit room (punctual lights, a mirror and chrome: direct light at the
// diffuse hits of their ray trees) and an unlit block on a floor under the sky (visibility rays).
TEST(DirectPixel, CpuAndGpuAgree) {
    test::GltfCamera camera;
    camera.eye = {2.0f, 2.5f, 3.0f};
    std::vector<test::GltfMesh> meshes;
    meshes.push_back(test::quadY(-2.0f, -2.0f, 2.0f, 2.0f, 0.0f, true, glm::vec3(0.7f)));
    meshes.push_back(test::box({-0.5f, 0.0f, -0.5f}, {0.5f, 1.0f, 0.5f}, false, glm::vec3(0.6f, 0.4f, 0.3f)));
    const auto skyPath = test::scratchDir("direct_pixel_sky_scene") / "sky.gltf";
    test::writeFile(skyPath, test::gltfScene(meshes, camera));
    for (const std::string scene : {test::scenePath("cornell_box.gltf").string(), test::scenePath("point_lights.gltf").string(),
                                    skyPath.string()}) {
        const std::string name = std::filesystem::path(scene).stem().string();
        const std::string common = " --width 48 --height 48 --max-patches 300 --hemicube 32 --direct pixel";
        const Rendered cpu = render(scene, name + "_cpu", "--device cpu" + common);
        const Rendered gpu = render(scene, name + "_gpu", "--device gpu" + common);
        ASSERT_EQ(cpu.image.rgb.size(), gpu.image.rgb.size()) << name;
        const double d = relativeL1(gpu.image, cpu.image);
        const uint64_t cpuRays = cpu.stats["direct_shadow_rays"], gpuRays = gpu.stats["direct_shadow_rays"];
        std::printf("%s: mean |GPU - CPU| / mean = %.2e; direct shadow rays CPU %llu, GPU %llu\n", name.c_str(), d,
                    (unsigned long long)cpuRays, (unsigned long long)gpuRays);
        EXPECT_LT(d, 1e-3) << name;
        EXPECT_GT(cpuRays, 0u) << name;
        EXPECT_NEAR(double(gpuRays), double(cpuRays), 1e-3 * double(cpuRays)) << name;
    }
}

// The random numbers are the pixel's: the same image, bit for bit, on one thread and on all.
TEST(DirectPixel, ImageDoesNotDependOnThreads) {
    const Scene scene = loadScene(test::scenePath("cornell_box.gltf"));
    MeshingOptions meshing;
    meshing.maxPatches = 200;
    const PatchMesh mesh = meshScene(scene, meshing);
    const std::vector<glm::dvec3> B(mesh.size(), glm::dvec3(0.1));
    const TraceScene ts = makeTraceScene(scene.materials, mesh, radianceFromRadiosity(vertexRadiosity(mesh, B)));
    TraceOptions options;
    options.directPixel = true;
    options.lightSamples = 4;
    const WhittedTracer tracer(ts, options);
    const Camera camera = scene.cameras.at(0);
    ImageRGB one, all;
    {
        tbb::global_control single(tbb::global_control::max_allowed_parallelism, 1);
        one = tracer.traceImage(camera, 40, 40);
    }
    all = tracer.traceImage(camera, 40, 40);
    EXPECT_EQ(one.rgb, all.rgb);
    EXPECT_EQ(tracer.traceImage(camera, 40, 40).rgb, all.rgb);  // and from run to run
    EXPECT_GT(mean(all), 0.1 / M_PI);  // the light's direct light is there
}

}  // namespace
}  // namespace luz
