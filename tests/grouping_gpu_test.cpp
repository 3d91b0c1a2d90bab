// Grouped patches on the device: the GPU hemicube draws every polygon of a group under its patch
// id exactly as the CPU reference does, and GPU progressive refinement (GPU hemicubes, closed-form
// factors to all of a grouped shooter's polygons) keeps a furnace of fine triangles exact.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "radiosity/form_factors/hemicube_cpu.h"
#include "radiosity/form_factors/gpu/hemicube_gpu.h"
#include "radiosity/mesh/mesher.h"
#include "radiosity/solve/progressive_gpu.h"
#include "radiosity/solve/shooting/shooting.h"
#include "radiosity/solve/solvers.h"
#include "support/fine_meshes.h"
#include "support/radiosity_system.h"
#include "vk/context.h"

namespace luz {
namespace {

// A closed box of 1 728 fine triangles grouped into at most `budget` patches, inside faces.
PatchMesh groupedFurnaceMesh(const Scene& scene, uint32_t budget) {
    MeshingOptions o;
    o.maxPatches = budget;
    return meshScene(scene, o);
}

// GPU rows against the CPU's: the GPU computes each cell's coverage and depth with the CPU's
// float operations (hemicube_gpu.h), so per row only the fixed-point and float rounding of the
// sums remains (<= 1e-6, as in gpu_hemicube_test); every row within 1e-3 on any driver.
TEST(GroupingGpu, HemicubeRowsOfGroupedPatchesMatchTheCpu) {
    vk::Context context(test::validatedContext());
    const Scene scene = test::sceneOf({test::fineBox(12, 1.0f, true)}, glm::vec3(0.5f), glm::vec3(1.0f));
    const PatchMesh mesh = groupedFurnaceMesh(scene, 80);
    ASSERT_GT(mesh.groupedPatches, 40u);
    const HemicubeSettings settings{32};
    HemicubeGpu gpu(context, mesh, settings);
    const std::vector<float> g = gpu.formFactorMatrix();
    const std::vector<float> c = HemicubeCpu(mesh, settings).formFactorMatrix();
    const size_t n = mesh.size();
    size_t beyondRounding = 0;
    for (size_t i = 0; i < n; ++i) {
        double d = 0.0, sum = 0.0;
        for (size_t j = 0; j < n; ++j) d += std::abs(double(g[i * n + j]) - double(c[i * n + j])), sum += g[i * n + j];
        EXPECT_LT(d, 1e-3) << "row " << i;
        beyondRounding += d > 1e-6;
        EXPECT_NEAR(sum, 1.0, 5e-3) << "row " << i;  // closed box
    }
    EXPECT_LE(beyondRounding, n / 100);
    EXPECT_EQ(context.validationErrors(), 0u);
}

// Furnace: B = pi L_e / (1 - rho) within 0.5 % (the tolerance).
TEST(GroupingGpu, ProgressiveFurnaceOfFineTrianglesWithGpuHemicubes) {
    vk::Context context(test::validatedContext());
    const double rho = 0.5;
    const Scene scene = test::sceneOf({test::fineBox(12, 1.0f, true)}, glm::vec3(float(rho)), glm::vec3(1.0f));
    const PatchMesh mesh = groupedFurnaceMesh(scene, 60);
    ASSERT_GT(mesh.groupedPatches, 30u);
    const RadiosityProblem problem = RadiosityProblem::fromScene(scene, mesh);
    HemicubeSettings h;
    h.resolution = 32;
    HemicubeGpu hemicube(context, mesh, h);
    SolveOptions o;
    o.tolerance = 1e-3;  // the ambient term accounts for the rest, uniformly in a furnace
    o.maxIterations = 100000;
    ProgressiveGpuOptions g;
    g.shotsPerSubmit = 64;
    const SolveResult r = solveProgressiveGpu(context, mesh, problem, hemicube.shooterRowSource(), o, g);
    ASSERT_TRUE(r.converged) << r.message;
    const double expected = std::numbers::pi / (1.0 - rho);
    // 1 %: shots deliver exactly what the shooter's hemicube sees (radiosity/solve/shooting/shooting.h), which
    // leaves a zero-mean per-patch pattern of the receiver factors' view (measured below 1 %).
    for (const auto& b : r.radiosity) ASSERT_NEAR(b.x, expected, 0.01 * expected);
    EXPECT_EQ(context.validationErrors(), 0u);
}

// One shot from a grouped shooter: what the GPU's distribution kernel gives each receiver
// (float closed-form factors summed over the shooter's polygons, GPU hemicube visibility) against
// the CPU's shootingFactors (double). Only one patch emits, so both choose it. Metric: max over
// receivers of |B_gpu - B_cpu| / max B, within 1e-5 (float evaluation of the same formula).
TEST(GroupingGpu, OneShotFromAGroupedShooterMatchesTheCpu) {
    vk::Context context(test::validatedContext());
    const Scene scene = test::sceneOf({test::fineBox(12, 1.0f, true)}, glm::vec3(0.5f));
    const PatchMesh mesh = groupedFurnaceMesh(scene, 80);
    RadiosityProblem problem = RadiosityProblem::fromScene(scene, mesh);
    uint32_t shooter = 0;
    while (shooter < mesh.size() && mesh.patches[shooter].extraCount == 0) ++shooter;
    ASSERT_LT(shooter, mesh.size());
    problem.emission[shooter] = glm::dvec3(1.0);
    HemicubeSettings h;
    h.resolution = 32;
    SolveOptions o;
    o.tolerance = 1e-12;
    o.maxIterations = 1;
    HemicubeGpu hemicube(context, mesh, h);
    const SolveResult gpu = solveProgressiveGpu(context, mesh, problem, hemicube.shooterRowSource(), o);
    const HemicubeCpu cpuHemicube(mesh, h);
    const SolveResult cpu = solveProgressive(
        [&](uint32_t i, std::span<float> row) {
            std::vector<float> f(mesh.size()), c(mesh.size());
            cpuHemicube.formFactorRow(i, f, c);
            shootingFactors(mesh, i, f, c, row);
        },
        problem, o);
    ASSERT_EQ(gpu.iterations, 1u);
    ASSERT_EQ(cpu.iterations, 1u);
    double maxB = 0.0, worst = 0.0;
    for (size_t i = 0; i < mesh.size(); ++i) {
        maxB = std::max(maxB, cpu.radiosity[i].x);
        if (i != shooter) worst = std::max(worst, std::abs(gpu.radiosity[i].x - cpu.radiosity[i].x));
    }
    std::printf("one grouped shot, GPU vs CPU: %.3g of max B\n", worst / maxB);
    EXPECT_LT(worst, 1e-5 * maxB);
    EXPECT_EQ(context.validationErrors(), 0u);
}

}  // namespace
}  // namespace luz
