// GPU progressive refinement (shooter by GPU reduction, distribution in a compute shader) against
// the CPU solvers, on lavapipe with validation on.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "radiosity/form_factors/hemicube_cpu.h"
#include "radiosity/form_factors/gpu/hemicube_gpu.h"
#include "radiosity/solve/radiosity_cpu.h"
#include "radiosity/solve/shooting/shooting.h"
#include "radiosity/mesh/mesher.h"
#include "radiosity/solve/progressive_gpu.h"
#include "radiosity/solve/solvers.h"
#include "scene/gltf_loader.h"
#include "support/agreement.h"
#include "support/radiosity_system.h"
#include "support/test_support.h"
#include "vk/context.h"

namespace luz {
namespace {

using System = test::RadiositySystem;
System makeSystem(const std::string& name, uint32_t patches, uint32_t hemicube) {
    return test::makeRadiositySystem(name, patches, hemicube);
}
vk::ContextOptions validated() { return test::validatedContext(); }

// Fed the gathering matrix's columns, GPU shooting solves the matrix solvers' system: it must
// agree with Gaussian elimination per patch (it stops at unshot fraction 1e-5; float32
// accumulation over ~10^4 shots adds ~1e-6 relative).
TEST(ProgressiveGpu, MatchesTheDirectSolverOnTheSameMatrix) {
    vk::Context context(validated());
    const System s = makeSystem("cornell_box.gltf", 400, 32);
    const SolveResult direct = solveDirect(s.F, s.problem);
    MatrixColumnSource columns(context, s.F);
    SolveOptions o;
    o.tolerance = 1e-5;
    SolveResult gpu;
    for (bool f64 : {true, false}) {
        ProgressiveGpuOptions g;
        g.float64 = f64;
        gpu = solveProgressiveGpu(context, s.mesh, s.problem, columns.source(), o, g);
        ASSERT_TRUE(gpu.converged) << gpu.message;
        // Per patch and channel, relative to the patch's own B (support/agreement.h): measured
        // 1.7e-4 (the unshot 1e-5 and its ambient estimate); tolerance 5e-4, under the 2e-3 a 1 %
        // change of indirect light on a surface makes (solver_test's mutation check).
        const test::Disagreement d =
            test::relativeDisagreement(gpu.radiosity, direct.radiosity, test::nearBlackFloor(direct.radiosity, s.problem));
        EXPECT_LT(d.worst, 5e-4) << "patch " << d.patch;
        std::printf("GPU progressive (%s) vs direct: %.3g of the patch's B (patch %zu) after %u shots\n",
                    f64 ? "double" : "float", d.worst, d.patch, gpu.iterations);
    }
    // Unshot power never increases.
    for (size_t k = 1; k < gpu.history.size(); ++k) EXPECT_LE(gpu.history[k], gpu.history[k - 1] * (1 + 1e-6));
    EXPECT_EQ(context.validationErrors(), 0u);
}

TEST(ProgressiveGpu, FurnaceFromMatrixColumns) {
    vk::Context context(validated());
    const System s = makeSystem("furnace_90.gltf", 150, 32);
    MatrixColumnSource columns(context, s.F);
    SolveOptions o;
    o.tolerance = 1e-4;  // the ambient term covers the rest, uniformly in a furnace
    o.maxIterations = 200000;
    const SolveResult r = solveProgressiveGpu(context, s.mesh, s.problem, columns.source(), o);
    ASSERT_TRUE(r.converged) << r.message;
    const double expected = std::numbers::pi / (1.0 - 0.9);
    for (const auto& b : r.radiosity) ASSERT_NEAR(b.x, expected, 0.005 * expected);
    EXPECT_EQ(context.validationErrors(), 0u);
}

}  // namespace
}  // namespace luz

namespace luz {
namespace {

// As luz runs it with --device gpu: the shooter's hemicube rasterized on the GPU, its visibility
// and the analytic receiver factors in the distribution shader. Against the CPU twin of the same
// algorithm (HemicubeCpu rows + shootingFactors): the same discretisation, so within 5e-4 of each
// patch's B (float32 on the GPU, the frame's sin/cos may differ in the last bits).
TEST(ProgressiveGpu, GpuHemicubeShotsMatchTheCpuTwin) {
    vk::Context context(validated());
    const System s = makeSystem("cornell_box.gltf", 300, 32);
    HemicubeSettings h;
    h.resolution = 32;
    HemicubeGpu gpuHemicube(context, s.mesh, h);
    SolveOptions o;
    o.tolerance = 1e-4;
    SolveResult gpu, batched;
    for (const bool cached : {false, true}) {
        // cached: every row made into the device cache first (as luz render does), so the factors
        // are made once per shooter and the shots loop inside one dispatch.
        const RowSource rows = gpuHemicube.shooterRowSource();
        if (cached) {
            std::vector<uint32_t> all(s.mesh.size());
            for (uint32_t i = 0; i < all.size(); ++i) all[i] = i;
            ASSERT_TRUE(gpuHemicube.fillShooterCache(all));
        }
        bool looped = false;
        ProgressiveGpuOptions g;
        g.batched = &looped;
        (cached ? batched : gpu) = solveProgressiveGpu(context, s.mesh, s.problem, rows, o, g);
        ASSERT_EQ(looped, cached);
    }
    ASSERT_TRUE(gpu.converged) << gpu.message;
    ASSERT_TRUE(batched.converged) << batched.message;
    const HemicubeCpu cpuHemicube(s.mesh, h);
    const SolveResult cpu = solveProgressive(
        [&](uint32_t i, std::span<float> row) {
            std::vector<float> f(s.mesh.size()), c(s.mesh.size());
            cpuHemicube.formFactorRow(i, f, c);
            shootingFactors(s.mesh, i, f, c, row);
        },
        s.problem, o);
    // The batched shots take the column bound on their factors (shot_balance.h), as the CPU's
    // rows made all at once do: the twin for them is those rows.
    std::vector<double> view;
    ShotBalance balance;
    const std::vector<float> allRows = shootingRows(s.mesh, cpuHemicube, {}, view, nullptr, &balance);
    const size_t n = s.mesh.size();
    const SolveResult cpuBalanced = solveProgressive(
        [&](uint32_t i, std::span<float> row) { std::copy_n(allRows.begin() + ptrdiff_t(i * n), n, row.begin()); },
        s.problem, o);
    std::printf("column bound: %u receivers above 1 (at most %.4f)\n", balance.receiversAbove, balance.largestColumn);
    // The device's bound (shot_balance.comp) has work here: measured 31 receivers, up to 1.34.
    EXPECT_GT(balance.receiversAbove, 10u);
    // Per patch and channel, relative to the patch's own B (support/agreement.h): measured 1.2e-4
    // (float32 factors and sums; the same shots); tolerance 5e-4.
    const test::Disagreement d =
        test::relativeDisagreement(gpu.radiosity, cpu.radiosity, test::nearBlackFloor(cpu.radiosity, s.problem));
    std::printf("GPU hemicube shooting vs CPU twin: %.3g of the patch's B (patch %zu; %u vs %u shots)\n", d.worst,
                d.patch, gpu.iterations, cpu.iterations);
    EXPECT_LT(d.worst, 5e-4) << "patch " << d.patch;
    // The batched shots are the same shots (the same rules, made once per shooter): the same
    // tolerance against the CPU twin, the same shot count within the few shots a float tie can
    // move, and the same unshot fraction to within the stop test's step.
    const test::Disagreement b = test::relativeDisagreement(batched.radiosity, cpuBalanced.radiosity,
                                                           test::nearBlackFloor(cpuBalanced.radiosity, s.problem));
    std::printf("GPU batched shots vs CPU twin: %.3g of the patch's B (patch %zu; %u vs %u shots)\n", b.worst, b.patch,
                batched.iterations, cpuBalanced.iterations);
    EXPECT_LT(b.worst, 5e-4) << "patch " << b.patch;
    EXPECT_NEAR(double(batched.iterations), double(cpuBalanced.iterations), 0.01 * cpuBalanced.iterations);
    EXPECT_NEAR(batched.unshotFraction, cpuBalanced.unshotFraction, 0.1 * o.tolerance);
    EXPECT_EQ(context.validationErrors(), 0u);
}

// Furnace with GPU hemicubes: B = pi L_e / (1 - rho) within 1 %. Each shot delivers exactly what
// the shooter's hemicube sees (radiosity/solve/shooting/shooting.h), so the total is exact; per patch the receiver
// factors' view leaves a zero-mean pattern (measured 0.50 %).
TEST(ProgressiveGpu, FurnaceWithGpuHemicubes) {
    vk::Context context(validated());
    const System s = makeSystem("furnace_90.gltf", 150, 32);
    HemicubeSettings h;
    h.resolution = 32;
    HemicubeGpu gpuHemicube(context, s.mesh, h);
    SolveOptions o;
    o.tolerance = 1e-3;  // the ambient term accounts for the rest, uniformly in a furnace
    o.maxIterations = 200000;
    ProgressiveGpuOptions g;
    g.shotsPerSubmit = 64;
    const SolveResult r = solveProgressiveGpu(context, s.mesh, s.problem, gpuHemicube.shooterRowSource(), o, g);
    ASSERT_TRUE(r.converged) << r.message;
    const double expected = std::numbers::pi / (1.0 - 0.9);
    for (const auto& b : r.radiosity) ASSERT_NEAR(b.x, expected, 0.01 * expected);
    EXPECT_EQ(context.validationErrors(), 0u);
}

}  // namespace
}  // namespace luz
