// Punctual lights end to end through `luz render` with validation on: scenes/point_lights.gltf
// (no emissive material, a point and a spot light, a chrome sphere) renders on --device cpu and
// gpu for every solver, with no NaN/Inf, no "black image" warning, shadow rays counted in the
// stats, and the GPU's radiosity in the same image as the CPU's. A point and a spot light over a
// bare floor: `luz render` (both devices) and `luz reference` against the closed form per pixel.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>

#include <nlohmann/json.hpp>

#include "cli/scene_camera.h"
#include "radiosity/mesh/mesher.h"
#include "radiosity/solve/radiosity_cpu.h"
#include "radiosity/solve/radiosity_gpu.h"
#include "raytrace/whitted_cpu.h"
#include "render/adaptive_samples.h"
#include "render/output/exr_io.h"
#include "render/raster/subpixel.h"
#include "scene/gltf_loader.h"
#include "support/gltf_writer.h"
#include "support/radiosity_system.h"
#include "support/test_support.h"
#include "vk/context.h"

namespace luz {
namespace {

const std::string kSmall = " --width 48 --height 48 --hemicube 32 --max-patches 300 --tolerance 1e-4";

struct Rendered {
    ImageRGB image;
    nlohmann::json stats;
};

Rendered render(const std::string& name, const std::string& args) {
    const auto dir = test::scratchDir("lights_render_" + name);
    const auto r = test::runLuz("render " + test::scenePath("point_lights.gltf").string() + " -o " +
                                (dir / "l.exr").string() + " --stats " + (dir / "s.json").string() + kSmall + args);
    EXPECT_EQ(r.exitCode, 0) << r.output;
    EXPECT_EQ(r.output.find("black"), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("ignored"), std::string::npos) << r.output;
    // (Solvers report an "error bound"; what must not appear is a failure.)
    EXPECT_EQ(r.output.find("validation error"), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("internal error"), std::string::npos) << r.output;
    Rendered out;
    if (r.exitCode != 0) return out;
    out.image = readExr(dir / "l.exr");
    std::ifstream in(dir / "s.json");
    out.stats = nlohmann::json::parse(in);
    return out;
}

void expectFiniteAndLit(const Rendered& r, const std::string& what) {
    ASSERT_EQ(r.image.width, 48u) << what;
    double sum = 0.0;
    size_t bad = 0;
    for (float v : r.image.rgb) {
        if (!std::isfinite(v) || v < 0.0f) ++bad;
        sum += v;
    }
    EXPECT_EQ(bad, 0u) << what;
    EXPECT_GT(sum, 0.0) << what << ": the point lights lit nothing";
    EXPECT_EQ(r.stats["lights"], 2) << what;
    EXPECT_GT(r.stats["shadow_rays"].get<uint64_t>(), 0u) << what;
    EXPECT_GT(r.stats["reflection_pixels"].get<uint64_t>(), 0u) << what;  // the chrome sphere
    EXPECT_TRUE(r.stats["validation"].get<bool>()) << what;
    EXPECT_EQ(r.stats["validation_errors"], 0) << what;
}

// Mean over pixels of |a - b| over the mean pixel value (all channels).
double relativeL1(const ImageRGB& a, const ImageRGB& b) {
    double diff = 0.0, mean = 0.0;
    for (size_t i = 0; i < a.rgb.size(); ++i) {
        diff += std::fabs(double(a.rgb[i]) - double(b.rgb[i]));
        mean += a.rgb[i];
    }
    return mean > 0.0 ? diff / mean : diff;
}

TEST(LightsRender, PointLightSceneOnCpuAndGpu) {
    // --refine-spp 0: the refinement's first hits come from primary rays on the CPU and from the
    // raster pass on the device, which part on a few edge samples, and the ray counts with them.
    const Rendered cpu = render("cpu", " --device cpu --solver jacobi --refine-spp 0");
    const Rendered gpu = render("gpu", " --device gpu --solver jacobi --refine-spp 0");
    expectFiniteAndLit(cpu, "cpu");
    expectFiniteAndLit(gpu, "gpu");
    if (cpu.image.rgb.empty() || gpu.image.rgb.empty()) return;
    EXPECT_EQ(cpu.stats["shadow_rays"], gpu.stats["shadow_rays"]);  // the same first shot on both
    // The same problem solved to a residual of 1e-4 on two devices (float form factors, lavapipe's
    // rasterizer): measured 2e-4 of the mean pixel (mean |difference|); tolerance 2e-3.
    const double l1 = relativeL1(cpu.image, gpu.image);
    std::printf("CPU vs GPU image: mean |difference| / mean pixel = %.2e\n", l1);
    EXPECT_LT(l1, 2e-3);
}

TEST(LightsRender, EveryGpuSolverTakesTheFirstShot) {
    // The first shot changes the problem, not the solver: each GPU solver (Gauss-Seidel: the CPU
    // solver on GPU form factors) reaches what its CPU twin reaches on the same problem. Metric:
    // total exitance sum B_i A_i within 1e-4, and max_i |B_gpu - B_cpu| / max_i B_cpu within 1e-3
    // (both solved to 1e-5; the GPU's form factors match the CPU's to ~1e-7 per row). Since small
    // triangles are grouped (the sphere's), this mesh has 193 patches, not ~600: measured 1.9e-5
    // in exitance for Jacobi (the CPU twin stops 1.4e-5 from the solution, the GPU 2.6e-7) and
    // 6.8e-4 of max B for progressive (different shooting orders of float and double unshot
    // power; the same bound as progressive_gpu_test's GpuHemicubeShotsMatchTheCpuTwin).
    const Scene scene = loadScene(test::scenePath("point_lights.gltf"));
    MeshingOptions m;
    m.maxPatches = 200;
    const PatchMesh mesh = meshScene(scene, m);
    vk::Context context(test::validatedContext());
    for (Solver solver : {Solver::jacobi, Solver::progressive, Solver::gaussSeidel}) {
        RadiositySettings settings;
        settings.solver = solver;
        settings.hemicube = 32;
        settings.solve.tolerance = 1e-5;
        // The same problem on both: the device has no extended form factors (its metals absorb),
        // so neither does the CPU here (docs/extended_form_factors.md).
        settings.specular.maxDepth = 0;
        const GpuRadiositySolution gpu = solveRadiosityGpu(context, scene, mesh, settings, false);
        const RadiositySolution cpu = solveRadiosityCpu(scene, mesh, settings);
        EXPECT_EQ(gpu.solution.directLight.shadow.shadowRays, cpu.directLight.shadow.shadowRays);
        double exitanceGpu = 0.0, exitanceCpu = 0.0, maxB = 0.0, maxDiff = 0.0;
        for (size_t i = 0; i < mesh.size(); ++i) {
            const glm::dvec3 bg = gpu.solution.result.radiosity[i], bc = cpu.result.radiosity[i];
            exitanceGpu += (bg.x + bg.y + bg.z) * mesh.patches[i].area;
            exitanceCpu += (bc.x + bc.y + bc.z) * mesh.patches[i].area;
            maxB = std::max({maxB, bc.x, bc.y, bc.z});
            const glm::dvec3 d = glm::abs(bg - bc);
            maxDiff = std::max({maxDiff, d.x, d.y, d.z});
        }
        std::printf("%s: GPU/CPU total exitance - 1 = %.2e, max |dB| / max B = %.2e\n", solverName(solver),
                    exitanceGpu / exitanceCpu - 1.0, maxDiff / maxB);
        EXPECT_GT(exitanceCpu, 0.0) << solverName(solver);
        EXPECT_NEAR(exitanceGpu / exitanceCpu, 1.0, 1e-4) << solverName(solver);
        EXPECT_LT(maxDiff / maxB, 1e-3) << solverName(solver);
    }
    EXPECT_EQ(context.validationErrors(), 0u);
}

// The closed form (issue 20 item 5, the point-lit room's gap): a light of intensity I at height h
// over a one-sided floor of reflectance rho and nothing else. The floor point p receives
// E = I cos / d^2 (times the spot's cone factor), nothing else reaches it, and its radiance is
// rho E / pi: at the foot of the light rho I / (pi h^2). The scene: a 2 x 2 m floor, rho 0.5, the
// light 1 m above its centre (I = 1; the spot points straight down, cones 20 / 30 degrees, so its
// falloff crosses the floor at 0.36-0.58 m from the foot), the camera looking at the foot at 33 x 33
// (the centre pixel's ray is the view direction).
// - `luz reference` (next-event estimation to the light, exact) per pixel: measured within 1e-6 of
//   the closed form, relative to the foot's value; tolerance 1e-4 (float rays and points).
// - `luz render` on --device cpu and gpu: the floor's patches (400, 0.1 m, a vertex at the foot)
//   hold the patch mean of E and the image interpolates the vertex values; at the foot
//   E(r) = I / h^2 (1 - 1.5 r^2 / h^2 + ...), whose mean over the four patches at the vertex is
//   1 - a^2 / h^2 = 0.99 of the closed form for patch side a (0.9919 measured with 1 936 patches of
//   0.09 m over 4 x 4 m); measured 0.9903 for both lights, tolerance 0.5 % about 0.99. The image
//   mean (every pixel sees the floor, within 0.82 m of the foot): the patch means and the Gouraud
//   shading smooth the peak, lowering it by at most a^2 / h^2 = 1 % (at the foot) and less away
//   from it, so within 1 % of the closed form's mean; measured 0.9938 (point) and 1.0016 (spot),
//   on both devices. A factor pi, or a missing cos (0.9 here on average), fails it by far.
struct FloorLight {
    const char* name;
    bool spot;
};

class FloorUnderLight : public ::testing::TestWithParam<FloorLight> {};

TEST_P(FloorUnderLight, RenderAndReferenceMatchTheClosedForm) {
    const FloorLight param = GetParam();
    constexpr float kRho = 0.5f, kHeight = 1.0f, kIntensity = 1.0f, kHalf = 1.0f;
    constexpr float kDegree = std::numbers::pi_v<float> / 180.0f;
    constexpr float kInner = 20.0f * kDegree, kOuter = 30.0f * kDegree;
    constexpr uint32_t kSize = 33;
    test::GltfCamera camera;
    camera.eye = {0.0f, 2.5f, -1.0f};
    camera.target = {0.0f, 0.0f, 0.0f};
    camera.yfov = 0.5f;
    nlohmann::json doc = nlohmann::json::parse(
        test::gltfScene({test::quadY(-kHalf, -kHalf, kHalf, kHalf, 0.0f, true, glm::vec3(kRho))}, camera));
    nlohmann::json light = {{"type", param.spot ? "spot" : "point"}, {"intensity", kIntensity}};
    if (param.spot) light["spot"] = {{"innerConeAngle", kInner}, {"outerConeAngle", kOuter}};
    const double s = std::sqrt(0.5);  // the light's -z turned onto -y
    doc["nodes"].push_back({{"translation", {0.0, kHeight, 0.0}},
                            {"rotation", {-s, 0.0, 0.0, s}},
                            {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
    doc["scenes"][0]["nodes"].push_back(doc["nodes"].size() - 1);
    doc["extensionsUsed"] = {"KHR_lights_punctual"};
    doc["extensions"] = {{"KHR_lights_punctual", {{"lights", nlohmann::json::array({light})}}}};
    const auto dir = test::scratchDir(std::string("FloorUnderLight_") + param.name);
    const auto path = dir / "floor.gltf";
    std::ofstream(path) << doc.dump();

    // The closed form at the floor point seen through image point (px, py), and at every pixel centre.
    const Scene scene = loadScene(path);
    ASSERT_EQ(scene.lights.size(), 1u);
    const Camera cam = chooseCamera(scene, "");
    bool seesFloor = true;
    const auto closedForm = [&](float px, float py) {
        const Ray ray = primaryRay(cam, kSize, kSize, px, py);
        const glm::dvec3 p = glm::dvec3(ray.origin) - double(ray.origin.y / ray.dir.y) * glm::dvec3(ray.dir);
        seesFloor = seesFloor && ray.dir.y < 0.0f && std::max(std::fabs(p.x), std::fabs(p.z)) < kHalf;
        const glm::dvec3 toLight = glm::dvec3(0.0, kHeight, 0.0) - p;
        const double d = glm::length(toLight), cosTheta = toLight.y / d;
        double cone = 1.0;
        if (param.spot) {  // the extension's smooth falloff, in the angle to the axis (-y)
            const double t = std::clamp((cosTheta - std::cos(double(kOuter))) /
                                            (std::cos(double(kInner)) - std::cos(double(kOuter))), 0.0, 1.0);
            cone = t * t;
        }
        return kRho * kIntensity * cosTheta / (d * d) * cone / std::numbers::pi;
    };
    std::vector<double> exact(size_t(kSize) * kSize, 0.0);
    double exactMean = 0.0;
    for (uint32_t y = 0; y < kSize; ++y)
        for (uint32_t x = 0; x < kSize; ++x) {
            exact[size_t(y) * kSize + x] = closedForm(float(x) + 0.5f, float(y) + 0.5f);
            exactMean += exact[size_t(y) * kSize + x] / double(kSize * kSize);
        }
    ASSERT_TRUE(seesFloor) << "every pixel sees the floor";
    const size_t centre = size_t(kSize / 2) * kSize + kSize / 2;
    const double foot = kRho * kIntensity / (std::numbers::pi * kHeight * kHeight);
    EXPECT_NEAR(exact[centre] / foot, 1.0, 1e-5);

    const std::string frame = " --width " + std::to_string(kSize) + " --height " + std::to_string(kSize) + " --quiet";
    const auto ref =
        test::runLuz("reference " + path.string() + frame + " --samples 4 -o " + (dir / "ref.exr").string());
    ASSERT_EQ(ref.exitCode, 0) << ref.output;
    const ImageRGB reference = readExr(dir / "ref.exr");
    // The reference's 4 paths go through one uniform point in each quarter of the pixel (a 2 x 2
    // jittered grid), so its pixel lies between the mean of the closed form's minima over the
    // quarters and the mean of their maxima (taken on a 9 x 9 grid in each: the closed form is
    // smooth), plus the float tolerance.
    double worst = 0.0;
    for (uint32_t y = 0; y < kSize; ++y)
        for (uint32_t x = 0; x < kSize; ++x) {
            double lo = 0.0, hi = 0.0;
            for (int q = 0; q < 4; ++q) {
                double qlo = 1e30, qhi = -1e30;
                for (int j = 0; j <= 8; ++j)
                    for (int i = 0; i <= 8; ++i) {
                        const double f = closedForm(float(x) + 0.5f * float(q % 2) + float(i) / 16.0f,
                                                    float(y) + 0.5f * float(q / 2) + float(j) / 16.0f);
                        qlo = std::min(qlo, f), qhi = std::max(qhi, f);
                    }
                lo += qlo / 4.0, hi += qhi / 4.0;
            }
            for (int c = 0; c < 3; ++c) {
                const double v = reference.rgb[3 * (size_t(y) * kSize + x) + c];
                worst = std::max(worst, std::max(lo - v, v - hi) / foot);
            }
        }
    std::printf("%s: luz reference, worst distance outside [mean of quarter minima, maxima] / L(foot) = %.2e\n",
                param.name, worst);
    EXPECT_LT(worst, 1e-4);

    for (const char* device : {"cpu", "gpu"}) {
        const auto r = test::runLuz("render " + path.string() + frame + " --device " + device +
                                    " --direct patch --max-patches 400 --hemicube 32 -o " + (dir / "render.exr").string());
        ASSERT_EQ(r.exitCode, 0) << r.output;
        const ImageRGB image = readExr(dir / "render.exr");
        double mean = 0.0;
        for (size_t i = 0; i < exact.size(); ++i) mean += image.rgb[3 * i] / double(kSize * kSize);
        const double atFoot = image.rgb[3 * centre] / foot, meanRatio = mean / exactMean;
        std::printf("%s, --device %s: luz render at the foot %.4f of the closed form (patch mean 0.99), "
                    "image mean %.4f\n",
                    param.name, device, atFoot, meanRatio);
        EXPECT_NEAR(atFoot, 0.99, 0.005) << device;
        EXPECT_NEAR(meanRatio, 1.0, 0.01) << device;
    }
    // --direct pixel (issue 18): the light's one shadow ray per subpixel sample gives rho I cos /
    // (pi d^2) at that sample's floor point, and nothing else reaches the floor, so its indirect
    // part is 0: every pixel is the mean of the closed form at its --spp 4 Hammersley points
    // (render/raster/subpixel.h) within float rounding (tolerance 1e-4 of the foot's value, as the
    // reference's). The patch image above misses it by 1 % at the foot. With --refine-spp 32 (the
    // default) the pixels whose four values differ by more than the contrast, and the neighbours
    // whose means differ by as much, are instead the mean at the 32 refinement points: the decision recomputed here from the closed
    // form must pick the pixels luz picked (their count) and give every pixel's value.
    const auto meanAt = [&](const std::vector<PixelSample>& at, std::vector<double>& out, SampleRange* range) {
        out.assign(exact.size(), 0.0);
        for (const PixelSample& ps : at) {
            ImageRGB one(kSize, kSize);
            for (uint32_t y = 0; y < kSize; ++y)
                for (uint32_t x = 0; x < kSize; ++x) {
                    const double v = closedForm(float(x) + ps.offset.x, float(y) + ps.offset.y);
                    out[size_t(y) * kSize + x] += v / double(at.size());
                    one.set(x, y, glm::vec3(float(v)));
                }
            if (range) range->add(one);
        }
    };
    SampleRange range;
    std::vector<double> sampled, again;
    meanAt(subpixelSamples(4), sampled, &range);
    meanAt(refinementSamples(32), again, nullptr);
    ImageRGB meanImage(kSize, kSize);
    for (size_t i = 0; i < sampled.size(); ++i) meanImage.set(uint32_t(i % kSize), uint32_t(i / kSize), glm::vec3(float(sampled[i])));
    const std::vector<uint32_t> chosen = pixelsToSampleAgain(range, meanImage, kDefaultRefineContrast);
    std::vector<double> refined = sampled;
    for (uint32_t p : chosen) refined[p] = again[p];
    for (const std::string refine : {"0", "32"})
        for (const char* device : {"cpu", "gpu"}) {
            const auto json = dir / "pixel.json";
            const auto r = test::runLuz("render " + path.string() + frame + " --device " + device +
                                        " --direct pixel --spp 4 --max-patches 400 --hemicube 32 --refine-spp " + refine +
                                        " -o " + (dir / "pixel.exr").string() + " --stats " + json.string());
            ASSERT_EQ(r.exitCode, 0) << r.output;
            const ImageRGB image = readExr(dir / "pixel.exr");
            const std::vector<double>& expected = refine == "0" ? sampled : refined;
            double worstPixel = 0.0;
            for (size_t i = 0; i < exact.size(); ++i)
                for (int c = 0; c < 3; ++c)
                    worstPixel = std::max(worstPixel, std::fabs(image.rgb[3 * i + c] - expected[i]) / foot);
            std::ifstream in(json);
            const size_t luzRefined = nlohmann::json::parse(in)["refined_pixels"].get<size_t>();
            std::printf("%s, --device %s --direct pixel --refine-spp %s: max |L - closed form| / L(foot) = %.2e; %zu "
                        "pixels refined (%zu by the closed form)\n",
                        param.name, device, refine.c_str(), worstPixel, luzRefined, chosen.size());
            EXPECT_LT(worstPixel, 1e-4) << device << " refine " << refine;
            EXPECT_EQ(luzRefined, refine == "0" ? 0 : chosen.size()) << device;
        }
}

INSTANTIATE_TEST_SUITE_P(PointAndSpot, FloorUnderLight,
                         ::testing::Values(FloorLight{"point", false}, FloorLight{"spot", true}),
                         [](const ::testing::TestParamInfo<FloorLight>& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace luz
