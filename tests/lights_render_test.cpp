// Punctual lights end to end through `luz render` with validation on: scenes/point_lights.gltf
// (no emissive material, a point and a spot light, a chrome sphere) renders on --device cpu and
// gpu for every solver, with no NaN/Inf, no "black image" warning, shadow rays counted in the
// stats, and the GPU's radiosity in the same image as the CPU's.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

#include <nlohmann/json.hpp>

#include "radiosity/mesher.h"
#include "radiosity/radiosity_cpu.h"
#include "radiosity/radiosity_gpu.h"
#include "render/exr_io.h"
#include "scene/gltf_loader.h"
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
    const Rendered cpu = render("cpu", " --device cpu --solver jacobi");
    const Rendered gpu = render("gpu", " --device gpu --solver jacobi");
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

}  // namespace
}  // namespace luz
