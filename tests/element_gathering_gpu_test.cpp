// The element Jacobi sweep on the Vulkan device (radiosity/elements/element_jacobi_gpu.h) against the CPU's
// (element_gathering.h): the same matrix gives the same element radiosities, in float and double,
// and `--device gpu --solver jacobi --subdivide-threshold` gives the CPU's elements and values.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "radiosity/elements/element_gathering.h"
#include "radiosity/elements/element_jacobi_gpu.h"
#include "radiosity/mesh/mesher.h"
#include "radiosity/solve/radiosity_cpu.h"
#include "radiosity/solve/radiosity_gpu.h"
#include "scene/gltf_loader.h"
#include "support/element_support.h"
#include "support/radiosity_system.h"
#include "support/test_support.h"
#include "vk/context.h"

namespace luz {
namespace {

using test::maxComponent;

double worstDifference(const std::vector<glm::dvec3>& a, const std::vector<glm::dvec3>& b) {
    double w = 0.0;
    for (size_t i = 0; i < a.size(); ++i)
        for (int c = 0; c < 3; ++c) w = std::max(w, std::abs(a[i][c] - b[i][c]));
    return w;
}

// The Cornell box with every patch split once (4 elements each, CPU rows): the GPU sweeps stop at
// the same error bound as the CPU's (1e-5 in float, whose residual reaches ~1e-7; 1e-8 in double)
// and their B_e equal the exact CPU solve's within 1e-4 (float) and 1e-7 (double) of max B.
TEST(ElementGatheringGpu, SameMatrixSameRadiosityAsTheCpu) {
    const Scene scene = loadScene(test::scenePath("cornell_box.gltf"));
    MeshingOptions meshing;
    meshing.maxPatches = 100;
    const PatchMesh mesh = meshScene(scene, meshing);
    ElementMesh elements = makeElements(mesh);
    splitElements(elements, std::vector<uint8_t>(elements.size(), 1));
    HemicubeSettings hemicube;
    hemicube.resolution = 32;
    const auto rows = cpuElementRows(mesh, hemicube);
    rows->reset(elements);
    const ElementMatrix F = elementMatrix(elements, *rows);
    const RadiosityProblem problem = RadiosityProblem::fromScene(scene, elements.mesh);
    SolveOptions exact;
    exact.tolerance = 1e-10;
    const SolveResult cpu = solveElementJacobi(F, elements, problem, exact);
    ASSERT_TRUE(cpu.converged) << cpu.message;
    const double maxB = maxComponent(cpu.radiosity);
    vk::Context context(test::validatedContext());
    for (bool float64 : {false, true}) {
        SolveOptions options;
        options.tolerance = float64 ? 1e-8 : 1e-5;
        GpuSolveOptions gpu;
        gpu.float64 = float64;
        const SolveResult r = solveElementJacobiGpu(context, F, elements, problem, options, {}, gpu);
        EXPECT_TRUE(r.converged) << r.message;
        ASSERT_EQ(r.radiosity.size(), cpu.radiosity.size());
        EXPECT_LT(worstDifference(r.radiosity, cpu.radiosity), (float64 ? 1e-7 : 1e-4) * maxB) << r.message;
        // It resumes: started from the CPU's solution it stops at once in float, and in double
        // (whose fixed point E and rho, stored as float on the device, move by ~1e-8) after a
        // fraction of the sweeps from E (measured 8 against 40).
        const SolveResult resumed = solveElementJacobiGpu(context, F, elements, problem, options, cpu.radiosity, gpu);
        if (!float64) EXPECT_EQ(resumed.iterations, 0u) << resumed.message;
        EXPECT_LT(resumed.iterations, r.iterations / 4 + 1) << resumed.message << " / from E: " << r.message;
    }
    EXPECT_EQ(context.validationErrors(), 0u);
}

// End to end with adaptive subdivision: GPU hemicubes and GPU sweeps against CPU hemicubes and CPU
// sweeps: the same elements, B_e within 1e-4 of max B, the solve on the device.
TEST(ElementGatheringGpu, AdaptiveJacobiAgreesWithTheCpu) {
    const Scene scene = loadScene(test::scenePath("cornell_box.gltf"));
    MeshingOptions meshing;
    meshing.maxPatches = 100;
    const PatchMesh mesh = meshScene(scene, meshing);
    vk::Context context(test::validatedContext());
    RadiositySettings s;
    s.solver = Solver::jacobi;
    s.hemicube = 32;
    s.solve.tolerance = 1e-5;
    s.elements.subdivision.threshold = 0.05;
    s.elements.subdivision.autoLevels = 2;
    const RadiositySolution cpu = solveRadiosityCpu(scene, mesh, s);
    const GpuRadiositySolution gpu = solveRadiosityGpu(context, scene, mesh, s, false);
    ASSERT_TRUE(cpu.elements && gpu.solution.elements);
    EXPECT_TRUE(gpu.solution.result.converged) << gpu.solution.result.message;
    EXPECT_GT(gpu.solution.elements->passes, 0u);
    const auto& a = cpu.elements->elementRadiosity;
    const auto& b = gpu.solution.elements->elementRadiosity;
    ASSERT_EQ(a.size(), b.size());
    EXPECT_GT(a.size(), mesh.size());
    EXPECT_LT(worstDifference(a, b), 1e-4 * maxComponent(a));
    EXPECT_EQ(std::string(gpu.formFactorDevice), "gpu");
    EXPECT_EQ(std::string(gpu.solveDevice), "gpu");
    EXPECT_EQ(context.validationErrors(), 0u);
}

}  // namespace
}  // namespace luz
