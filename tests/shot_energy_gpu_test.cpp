// Every shot conserves energy on the device too (issue 16 item 1): progressive refinement on the
// GPU (progressive_factor.comp's factors, scaled in the distribution, shared/shot_scale.h) over the
// hostile meshes of support/hostile_meshes.h, one shot per submission so the unshot fraction is
// read after every shot; with the shots recorded one by one, and with every row in the device
// cache first (the factors made once per shooter, the shots looping in one dispatch, as luz render
// runs it). Validation on.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <tuple>
#include <cmath>
#include <numbers>

#include "radiosity/form_factors/hemicube_cpu.h"
#include "radiosity/form_factors/gpu/hemicube_gpu.h"
#include "radiosity/solve/physical_bounds.h"
#include "radiosity/solve/progressive_gpu.h"
#include "radiosity/mesh/mesher.h"
#include "radiosity/solve/radiosity_cpu.h"
#include "radiosity/solve/radiosity_gpu.h"
#include "radiosity/solve/solvers.h"
#include "support/cad_assembly.h"
#include "support/extreme_scenes.h"
#include "support/hostile_meshes.h"
#include "support/radiosity_system.h"
#include "vk/context.h"

namespace luz {
namespace {

class ShotEnergyGpu : public ::testing::TestWithParam<std::tuple<size_t, bool>> {};

// The hemicube's shooter rows; batched: every patch's row made into the device cache first.
RowSource shooterRows(HemicubeGpu& hemicube, size_t patches, bool batched) {
    RowSource rows = hemicube.shooterRowSource();
    if (batched) {
        std::vector<uint32_t> all(patches);
        std::iota(all.begin(), all.end(), 0u);
        EXPECT_TRUE(hemicube.fillShooterCache(all));
    }
    return rows;
}

// 150 shots of the furnace problem (E = pi, rho = 0.9) one per submission: the unshot fraction
// after each is at most the one before (1e-5 relative: the device sums in float32, the host reads
// them in double) and the result is within the physical bound. Then, solved to an unshot
// fraction of 1e-3 as luz render does, the device agrees with the CPU's shots within 1e-3 of each
// patch's own B (the same hemicube resolution and rules; float32 rows and sums; the shot order
// may differ where float and double powers tie differently, which moves B by about the unshot
// fraction).
TEST_P(ShotEnergyGpu, UnshotPowerNeverGrowsAndMatchesTheCpu) {
    const auto [mesh, batched] = GetParam();
    const test::HostileMesh h = test::hostileMeshes()[mesh];
    SCOPED_TRACE(h.name + (batched ? ", batched" : ", shot by shot"));
    vk::Context context(test::validatedContext());
    HemicubeSettings settings;
    settings.resolution = 32;  // enough cells for these patches; the test is about the shots
    HemicubeGpu hemicube(context, h.mesh, settings);
    const RadiosityProblem problem = test::furnaceProblem(h.mesh, 0.9);
    SolveOptions options;
    options.tolerance = 1e-6;
    options.maxIterations = 150;
    ProgressiveGpuOptions gpu;
    gpu.shotsPerSubmit = 1;
    gpu.maxShotsPerSubmit = 1;
    bool looped = false;
    gpu.batched = &looped;
    const SolveResult r =
        solveProgressiveGpu(context, h.mesh, problem, shooterRows(hemicube, h.mesh.size(), batched), options, gpu);
    EXPECT_EQ(looped, batched);
    ASSERT_EQ(r.history.size(), r.iterations + 1u);  // one entry per shot
    ASSERT_TRUE(r.iterations == 150u || r.converged) << r.message;
    for (size_t k = 1; k < r.history.size(); ++k)
        ASSERT_LE(r.history[k], r.history[k - 1] * (1.0 + 1e-5)) << "shot " << k;
    EXPECT_FALSE(findBoundViolation(r.radiosity, radiosityBound(problem), r.errorBound).has_value());

    // To convergence with the usual batching, against the CPU's shots.
    options.tolerance = 1e-3;
    options.maxIterations = 0;
    ProgressiveGpuOptions usual;
    usual.batched = &looped;
    const SolveResult all =
        solveProgressiveGpu(context, h.mesh, problem, shooterRows(hemicube, h.mesh.size(), batched), options, usual);
    EXPECT_EQ(looped, batched);
    ASSERT_TRUE(all.converged) << all.message;
    const HemicubeCpu cpuHemicube(h.mesh, settings);
    // Batched factors take the column bound (shot_balance.h), as the CPU's rows made all at once.
    std::vector<double> view;
    const std::vector<float> allRows = batched ? shootingRows(h.mesh, cpuHemicube, {}, view) : std::vector<float>{};
    const size_t n = h.mesh.size();
    const SolveResult cpu =
        batched ? solveProgressive([&](uint32_t i, std::span<float> row) {
                      std::copy_n(allRows.begin() + ptrdiff_t(i * n), n, row.begin());
                  },
                                   problem, options)
                : solveProgressive(shootingRowFn(h.mesh, cpuHemicube), problem, options);
    double worst = 0.0;
    for (size_t i = 0; i < problem.size(); ++i)
        for (int c = 0; c < 3; ++c)
            worst = std::max(worst, std::abs(all.radiosity[i][c] - cpu.radiosity[i][c]) / cpu.radiosity[i][c]);
    // Coincident quads z-fight: which of them a cell shows is the rasterizer's choice, and the
    // device's and the CPU's differ (measured 4.7e-3 of the patch's B there). The tiny patch on
    // the floor's centre blinds the floor's hemicube, whose row is then scaled up ~2000 times
    // before its cap, in float32 on the device (2.1e-3). Elsewhere under 1e-4.
    const bool degenerate = h.name == "stacked coincident quads" || h.name == "tiny patch on a huge one";
    EXPECT_LT(worst, degenerate ? 1e-2 : 1e-3);
    std::printf("%s (%s): %zu patches, device vs CPU: %.3g of the patch's B\n", h.name.c_str(),
                batched ? "batched" : "shot by shot", problem.size(), worst);
    EXPECT_EQ(context.validationErrors(), 0u);
}

INSTANTIATE_TEST_SUITE_P(Hostile, ShotEnergyGpu, ::testing::Combine(::testing::Range<size_t>(0, 5), ::testing::Bool()));

// A CAD assembly as a furnace (every part, the room and the light emit pi L_e = pi and reflect
// 0.5: B = 2 pi wherever a patch's hemisphere sees surfaces). Progressive refinement's receiver
// factors come from closed forms that sum every polygon of a clustered shooter, though they overlap
// in the receiver's view: before the column bound (shot_balance.h) 157 of these 300 receivers
// collected more than their hemisphere, up to 2.9 of it, and patches read up to 1.87 times
// E / (1 - rho), past the physical bound (docs/cad_assemblies.md). Asserted on both devices, at
// the defaults' solver (progressive, rows all made first): no patch above the bound (1e-3 for the
// float rows and the stop test), the area-weighted mean within 1 % of 2 pi, the device within
// 1e-3 of the CPU per patch, and the bound had work to do (receivers above 1 before).
TEST(ShotEnergyGpu, CadFurnaceStaysWithinItsBoundOnBothDevices) {
    const double rho = 0.5;
    const Scene scene = test::cadFurnace(test::smallCadAssembly(), float(rho), 1.0f);
    MeshingOptions m;
    m.maxPatches = 300;
    const PatchMesh mesh = meshScene(scene, m);
    RadiositySettings settings;
    settings.hemicube = 64;
    settings.solve.tolerance = 1e-5;
    settings.specular.maxDepth = 0;
    vk::Context context(test::validatedContext());
    const RadiositySolution cpu = solveRadiosityCpu(scene, mesh, settings);
    const GpuRadiositySolution gpu = solveRadiosityGpu(context, scene, mesh, settings, false);
    ASSERT_TRUE(cpu.result.converged) << cpu.result.message;
    ASSERT_TRUE(gpu.solution.result.converged) << gpu.solution.result.message;
    const double expected = std::numbers::pi / (1.0 - rho);
    for (const RadiositySolution* s : {&cpu, &gpu.solution}) {
        const char* device = s == &cpu ? "CPU" : "device";
        double highest = 0.0, weighted = 0.0, area = 0.0;
        for (size_t i = 0; i < mesh.size(); ++i) {
            highest = std::max(highest, s->result.radiosity[i].x);
            weighted += s->result.radiosity[i].x * mesh.patches[i].area;
            area += mesh.patches[i].area;
        }
        std::printf("%s: %u receivers above 1 (at most %.3f) before the bound; highest B %.5f, mean %.5f of E/(1-rho)\n",
                    device, s->shotBalance.receiversAbove, s->shotBalance.largestColumn, highest / expected,
                    weighted / area / expected);
        EXPECT_GT(s->shotBalance.receiversAbove, 10u) << device;
        EXPECT_LE(highest, expected * (1.0 + 1e-3)) << device;
        EXPECT_NEAR(weighted / area, expected, 0.01 * expected) << device;
    }
    // The device's factors are the CPU's (measured 4.1e-5 of each patch's B). On lavapipe they are
    // made on the host from the device's rows: its loop limit cut the shader's factors for these
    // 700-polygon clusters short (121 receivers above 1 against 157, patches 33 % apart;
    // shooter_factors_gpu.cpp).
    double worst = 0.0;
    for (size_t i = 0; i < mesh.size(); ++i)
        worst = std::max(worst, std::abs(gpu.solution.result.radiosity[i].x / cpu.result.radiosity[i].x - 1.0));
    std::printf("device against CPU: within %.2e of each patch's B\n", worst);
    EXPECT_LT(worst, 1e-3);
    EXPECT_EQ(context.validationErrors(), 0u);
}

}  // namespace
}  // namespace luz
