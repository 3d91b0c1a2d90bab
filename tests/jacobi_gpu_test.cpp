// GPU Jacobi (compute shader) against the CPU solvers, on lavapipe with validation on: the same
// matrix gives the same B within 1e-5 of each patch's B; furnaces reach pi L_e / (1 - rho) within 0.5 %
// in float and in double; the float32 cost is reported.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "radiosity/form_factors/hemicube_cpu.h"
#include "radiosity/form_factors/gpu/hemicube_gpu.h"
#include "radiosity/solve/radiosity_cpu.h"
#include "radiosity/solve/jacobi_gpu.h"
#include "radiosity/mesh/mesher.h"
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

double maxAbsDiff(const std::vector<glm::dvec3>& a, const std::vector<glm::dvec3>& b, double* scale) {
    double d = 0.0, m = 0.0;
    for (size_t i = 0; i < a.size(); ++i)
        for (int c = 0; c < 3; ++c) {
            d = std::max(d, std::abs(a[i][c] - b[i][c]));
            m = std::max(m, b[i][c]);
        }
    *scale = m;
    return d;
}

TEST(JacobiGpu, MatchesTheCpuSolverOnTheCornellBox) {
    vk::Context context(validated());
    const System s = makeSystem("cornell_box.gltf", 400, 32);
    SolveOptions o;
    o.tolerance = 1e-7;
    const SolveResult cpu = solveJacobi(s.F, s.problem, o);
    const double floor = test::nearBlackFloor(cpu.radiosity, s.problem);
    for (bool f64 : {false, true}) {
        GpuSolveOptions g;
        g.float64 = f64;
        const SolveResult gpu = solveJacobiGpu(context, s.F, s.problem, o, g);
        ASSERT_TRUE(gpu.converged) << gpu.message;
        // Per patch and channel, relative to the patch's own B (support/agreement.h): both stop
        // with an error bound of 1e-7 of max B, after the same sweeps; float32 sums add ~1e-7
        // relative. Measured 2.2e-7 (float) and 2.8e-8 (double); tolerance 1e-5 and 1e-6. A 1 %
        // change of indirect light on any surface moves some patch by 2e-3 (solver_test's
        // mutation check).
        const test::Disagreement d = test::relativeDisagreement(gpu.radiosity, cpu.radiosity, floor);
        EXPECT_LT(d.worst, f64 ? 1e-6 : 1e-5) << (f64 ? "double" : "float") << " patch " << d.patch;
        std::printf("GPU jacobi (%s) vs CPU jacobi: %.3g of the patch's B (patch %zu), %u vs %u iterations\n",
                    f64 ? "double" : "float", d.worst, d.patch, gpu.iterations, cpu.iterations);
    }
    EXPECT_EQ(context.validationErrors(), 0u);
}

TEST(JacobiGpu, FurnacesInFloatAndDouble) {
    vk::Context context(validated());
    for (auto [name, rho] : {std::pair{"furnace_50.gltf", 0.5}, std::pair{"furnace_99.gltf", 0.99}}) {
        const System s = makeSystem(name, 150, 32);
        const double expected = std::numbers::pi / (1.0 - rho);
        std::vector<glm::dvec3> results[2];
        for (bool f64 : {false, true}) {
            SolveOptions o;
            // The error after stopping is below r / (1 - rho) of max B: 1e-6 / 0.01 = 1e-4.
            o.tolerance = 1e-6;
            o.maxIterations = 100000;
            GpuSolveOptions g;
            g.float64 = f64;
            g.checkEvery = 64;
            const SolveResult r = solveJacobiGpu(context, s.F, s.problem, o, g);
            EXPECT_TRUE(r.converged || !f64) << r.message;  // float32 may stall above 1e-6 relative
            for (const auto& b : r.radiosity)
                for (int c = 0; c < 3; ++c) ASSERT_NEAR(b[c], expected, 0.005 * expected) << name << " " << r.message;
            results[f64] = r.radiosity;
        }
        double scale = 0.0;
        const double d = maxAbsDiff(results[0], results[1], &scale);
        std::printf("%s: float32 vs float64 Jacobi differ by %.3g of max B\n", name, d / scale);
    }
    EXPECT_EQ(context.validationErrors(), 0u);
}

// The matrix the device's hemicubes made, left on the device (fixed point, read in place) against
// the same hemicubes' matrix brought to the host and uploaded again: the same entries (float of
// the fixed point either way) give the same sweeps, so the same B within float32 summation and the
// same iteration count; the device's exact fixed-point row sums against the host's double sums of
// the float entries within 1e-6 (N float roundings of 6e-8 relative each, in a row summing to 1).
// And the physics: furnace_90's B = pi L_e / (1 - rho) within 0.5 %.
TEST(JacobiGpu, MatrixLeftOnTheDeviceSolvesAsTheUploadedOne) {
    vk::Context context(validated());
    for (auto [name, rho] : {std::pair{"cornell_box.gltf", 0.0}, std::pair{"furnace_90.gltf", 0.9}}) {
        SCOPED_TRACE(name);
        const System s = makeSystem(name, 200, 32);
        HemicubeSettings h;
        h.resolution = 32;
        HemicubeGpu hemicube(context, s.mesh, h);
        std::vector<double> deviceSums;
        const vk::Buffer onDevice = hemicube.formFactorMatrixOnDevice(&deviceSums);
        FormFactorMatrix F;
        F.n = uint32_t(s.mesh.size());
        F.values = hemicube.formFactorMatrix();
        const std::vector<double> hostSums = rowSums(F.values, F.n);
        ASSERT_EQ(deviceSums.size(), hostSums.size());
        for (size_t i = 0; i < hostSums.size(); ++i) ASSERT_NEAR(deviceSums[i], hostSums[i], 1e-6) << "row " << i;
        SolveOptions o;
        o.tolerance = 1e-6;
        o.maxIterations = 100000;
        for (bool f64 : {false, true}) {
            GpuSolveOptions g;
            g.float64 = f64;
            const SolveResult uploaded = solveJacobiGpu(context, F, s.problem, o, g);
            const SolveResult kept = solveJacobiGpu(context, onDevice, deviceSums, s.problem, o, g);
            ASSERT_TRUE(kept.converged || !f64) << kept.message;
            EXPECT_EQ(kept.iterations, uploaded.iterations);
            const test::Disagreement d = test::relativeDisagreement(
                kept.radiosity, uploaded.radiosity, test::nearBlackFloor(uploaded.radiosity, s.problem));
            EXPECT_LT(d.worst, f64 ? 1e-9 : 1e-6) << "patch " << d.patch;
            if (rho > 0.0) {
                const double expected = std::numbers::pi / (1.0 - rho);
                for (const auto& b : kept.radiosity)
                    for (int c = 0; c < 3; ++c) ASSERT_NEAR(b[c], expected, 0.005 * expected);
            }
        }
    }
    EXPECT_EQ(context.validationErrors(), 0u);
}

TEST(JacobiGpu, SaysWhenItStopsWithoutConverging) {
    vk::Context context(validated());
    const System s = makeSystem("furnace_99.gltf", 60, 16);
    SolveOptions o;
    o.tolerance = 1e-9;
    o.maxIterations = 5;
    const SolveResult r = solveJacobiGpu(context, s.F, s.problem, o);
    EXPECT_FALSE(r.converged);
    EXPECT_EQ(r.iterations, 5u);
    EXPECT_NE(r.message.find("without converging"), std::string::npos) << r.message;
    EXPECT_EQ(context.validationErrors(), 0u);
}

}  // namespace
}  // namespace luz
