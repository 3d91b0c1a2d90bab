// Patches and elements on the Vulkan device (radiosity/elements/element_rows_gpu.h): a GPU hemicube from a
// patch over the elements equals the CPU's, and the whole adaptive solve agrees on both devices.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "radiosity/elements/element_rows.h"
#include "radiosity/elements/element_shooter_gpu.h"
#include "radiosity/elements/elements.h"
#include "radiosity/form_factors/gpu/hemicube_gpu.h"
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

using test::elementSettings;

struct Fixture {
    Scene scene = loadScene(test::scenePath("cornell_box.gltf"));
    PatchMesh mesh;
    Fixture() {
        MeshingOptions m;
        m.maxPatches = 100;
        mesh = meshScene(scene, m);
    }
};

// Every patch's hemicube over an element mesh (each patch split once, so the patch's own four
// elements are skipped): GPU rows and coverage equal the CPU's to 1e-6 per entry (32-bit fixed
// point against double sums, as GpuHemicube's own tests bound the patch rows), one hemicube per
// submission and batched.
TEST(ElementsGpu, HemicubeFromAPatchOverElementsMatchesTheCpu) {
    Fixture f;
    ElementMesh e = makeElements(f.mesh);
    splitElements(e, std::vector<uint8_t>(e.size(), 1));
    vk::Context context(test::validatedContext());
    HemicubeSettings settings;
    settings.resolution = 32;
    const HemicubeCpu cpu(e.mesh, settings);
    HemicubeGpu gpu(context, e.mesh, settings);
    const size_t n = e.size();
    std::vector<float> rowC(n), covC(n), rowG(n), covG(n);
    double worst = 0.0;
    for (uint32_t p = 0; p < f.mesh.size(); p += 7) {
        const Patch& patch = f.mesh.patches[p];
        const HemicubeView view{patch.centre, patch.normal, p, e.first[p], e.first[p + 1] - e.first[p]};
        cpu.formFactorRow(view, rowC, covC);
        gpu.formFactorRow(view, rowG, covG);
        for (size_t j = 0; j < n; ++j) {
            worst = std::max({worst, double(std::abs(rowC[j] - rowG[j])), double(std::abs(covC[j] - covG[j]))});
            if (j >= e.first[p] && j < e.first[p + 1]) ASSERT_EQ(rowG[j], 0.0f) << "own element " << j << " drawn";
        }
    }
    // The same hemicubes batched (several per submission, each with its own coverage).
    std::vector<HemicubeView> views;
    for (uint32_t p = 0; p < f.mesh.size(); p += 7) {
        const Patch& patch = f.mesh.patches[p];
        views.push_back({patch.centre, patch.normal, p, e.first[p], e.first[p + 1] - e.first[p]});
    }
    std::vector<float> rowsG(views.size() * n), covsG(views.size() * n);
    gpu.formFactorRows(views, rowsG, covsG);
    ASSERT_GT(std::min<size_t>(gpu.batchSize(), views.size()), 1u);
    double worstBatched = 0.0;
    for (size_t k = 0; k < views.size(); ++k) {
        cpu.formFactorRow(views[k], rowC, covC);
        for (size_t j = 0; j < n; ++j)
            worstBatched = std::max({worstBatched, double(std::abs(rowC[j] - rowsG[k * n + j])),
                                     double(std::abs(covC[j] - covsG[k * n + j]))});
    }
    EXPECT_LT(worst, 1e-6);
    EXPECT_LT(worstBatched, 1e-6);
    EXPECT_EQ(context.validationErrors(), 0u);
}

// Largest |a - b| over elements and channels, and the largest value of a.
std::pair<double, double> worstDifference(const std::vector<glm::dvec3>& a, const std::vector<glm::dvec3>& b) {
    double maxB = 0.0, worst = 0.0;
    for (size_t i = 0; i < a.size(); ++i)
        for (int c = 0; c < 3; ++c) {
            maxB = std::max(maxB, a[i][c]);
            worst = std::max(worst, std::abs(a[i][c] - b[i][c]));
        }
    return {worst, maxB};
}

// The adaptive solve on the device (shots in compute shaders, splits on the CPU between them) is
// the CPU's (solveElements with CPU hemicubes): the same elements (the splits see the same
// values) and element radiosities within 1e-4 of the largest (float; rows agree to ~1e-7), after
// one subdivision pass and after all of them, and within 1e-5 in double (where the device has
// shaderFloat64; its rows are the same 32-bit fixed point); patch B is its elements' area mean
// (1e-12 relative).
TEST(ElementsGpu, DeviceSolveAgreesWithTheCpuSolve) {
    Fixture f;
    vk::Context context(test::validatedContext());
    struct Case {
        uint32_t passes;
        bool float64;
        double tolerance;  // of the largest element B
    };
    std::vector<Case> cases = {{1, false, 1e-4}, {8, false, 1e-4}};
    if (context.report().float64) cases.push_back({1, true, 1e-5});
    for (const auto& [passes, float64, tolerance] : cases) {
        RadiositySettings s = elementSettings(0.05, 2, 32);
        s.elements.maxPasses = passes;
        const RadiositySolution cpu = solveRadiosityCpu(f.scene, f.mesh, s);
        const GpuRadiositySolution gpu = solveRadiosityGpu(context, f.scene, f.mesh, s, float64);
        ASSERT_TRUE(cpu.elements && gpu.solution.elements);
        const ElementSolution& e = *gpu.solution.elements;
        ASSERT_EQ(cpu.elements->elementRadiosity.size(), e.elementRadiosity.size()) << passes << " pass(es)";
        EXPECT_GT(e.elementRadiosity.size(), f.mesh.size());
        EXPECT_EQ(e.passes, cpu.elements->passes);
        EXPECT_TRUE(passes == 1 ? e.passes == 1 : e.passes >= 1) << e.passes << " pass(es) made";
        const auto [worst, maxB] = worstDifference(cpu.elements->elementRadiosity, e.elementRadiosity);
        EXPECT_LT(worst, tolerance * maxB) << passes << " pass(es), double " << float64 << ": " << worst / maxB;
        EXPECT_TRUE(gpu.solution.result.converged) << gpu.solution.result.message;
        EXPECT_EQ(std::string(gpu.formFactorDevice), "gpu");
        EXPECT_EQ(std::string(gpu.solveDevice), "gpu");
        for (uint32_t p = 0; p < f.mesh.size(); ++p) {
            glm::dvec3 mean(0.0);
            double area = 0.0;
            for (uint32_t i = e.elements.first[p]; i < e.elements.first[p + 1]; ++i) {
                mean += e.elementRadiosity[i] * double(e.elements.mesh.patches[i].area);
                area += double(e.elements.mesh.patches[i].area);
            }
            mean /= area;
            for (int c = 0; c < 3; ++c)
                ASSERT_NEAR(mean[c], gpu.solution.result.radiosity[p][c], 1e-12 * std::max(1.0, mean[c])) << "patch " << p;
        }
    }
    EXPECT_EQ(context.validationErrors(), 0u);
}

// Furnace (every face emits L_e = 1 and reflects rho = 0.9, closed) on the device (float): every
// patch and every element at pi / (1 - rho) within 0.5 %, the CPU furnace test's tolerance, every
// element split twice (threshold 1e-9), children re-gathering from every shooter, unshot fraction
// 1e-5 (3010 shots, 864 elements).
TEST(ElementsGpu, DeviceFurnaceGivesEOverOneMinusRhoOnPatchesAndElements) {
    const Scene scene = loadScene(test::scenePath("furnace_90.gltf"));
    MeshingOptions meshing;
    meshing.maxPatches = 60;
    const PatchMesh mesh = meshScene(scene, meshing);
    RadiositySettings s = elementSettings(1e-9, 2, 32);
    s.solve.tolerance = 1e-5;
    s.solve.maxIterations = 1000000;
    s.elements.regatherCover = 1.0;
    s.elements.maxRegatherShooters = 1000;
    vk::Context context(test::validatedContext());
    {
        const GpuRadiositySolution r = solveRadiosityGpu(context, scene, mesh, s, false);
        ASSERT_TRUE(r.solution.elements);
        const ElementSolution& e = *r.solution.elements;
        EXPECT_TRUE(r.solution.result.converged) << r.solution.result.message;
        EXPECT_GT(e.elements.size(), 4 * mesh.size()) << "the splits did not happen";
        const double expected = std::numbers::pi / (1.0 - 0.9);
        for (size_t p = 0; p < mesh.size(); ++p)
            for (int c = 0; c < 3; ++c)
                ASSERT_NEAR(r.solution.result.radiosity[p][c], expected, 0.005 * expected) << "patch " << p;
        for (size_t i = 0; i < e.elements.size(); ++i)
            for (int c = 0; c < 3; ++c)
                ASSERT_NEAR(e.elementRadiosity[i][c], expected, 0.005 * expected) << "element " << i;
    }
    EXPECT_EQ(context.validationErrors(), 0u);
}

// The device's shots over an element mesh (every patch split once) equal a plain CPU shooting
// over the same elements with CPU hemicubes (shooter by most unshot power, B_e += rho_e F_e,i dB_i,
// dB_p += dB_e A_e / A_p): received light within 1e-4 of the largest element B (float), and each
// patch's unshot radiosity and sent radiosity to the same, at an unshot fraction of 1e-5. Here
// every hemicube is drawn in its shooter's first shot (no prefilled cache).
TEST(ElementsGpu, DeviceShotsOverElementsEqualTheCpuShooting) {
    Fixture f;
    ElementMesh e = makeElements(f.mesh);
    splitElements(e, std::vector<uint8_t>(e.size(), 1));
    const RadiosityProblem element = radiosityProblem(f.scene, e.mesh, DirectLightOptions{}, nullptr);
    const uint32_t np = e.patchCount(), ne = uint32_t(e.size());
    RadiosityProblem patch;
    patch.emission.assign(np, glm::dvec3(0.0));
    patch.rho.assign(np, glm::dvec3(0.0));
    patch.area.assign(np, 0.0);
    for (uint32_t i = 0; i < ne; ++i) {
        const uint32_t p = e.parent[i];
        patch.emission[p] += element.emission[i] * element.area[i];
        patch.rho[p] += element.rho[i] * element.area[i];
        patch.area[p] += element.area[i];
    }
    for (uint32_t p = 0; p < np; ++p) patch.emission[p] /= patch.area[p], patch.rho[p] /= patch.area[p];
    const double tolerance = 1e-5;
    HemicubeSettings settings;
    settings.resolution = 32;

    // The CPU reference, shot by shot.
    const auto rows = cpuElementRows(f.mesh, settings);
    rows->reset(e);
    std::vector<glm::dvec3> received(ne, glm::dvec3(0.0)), unshot = patch.emission, sent(np, glm::dvec3(0.0));
    std::vector<float> row(ne);
    uint64_t shots = 0;
    while (unshotFraction(patch, unshot) >= tolerance && shots < 100000) {
        uint32_t s = 0;
        double best = -1.0;
        for (uint32_t p = 0; p < np; ++p)
            if (const double w = (unshot[p].x + unshot[p].y + unshot[p].z) * patch.area[p]; w > best) best = w, s = p;
        const uint32_t one[1] = {s};
        rows->rows(one, row);
        const glm::dvec3 shot = unshot[s];
        unshot[s] = glm::dvec3(0.0);
        sent[s] += shot;
        for (uint32_t i = 0; i < ne; ++i) {
            const glm::dvec3 dB = element.rho[i] * shot * double(row[i]);
            received[i] += dB;
            unshot[e.parent[i]] += dB * (element.area[i] / patch.area[e.parent[i]]);
        }
        ++shots;
    }

    vk::Context context(test::validatedContext());
    ElementShooterGpuOptions options;
    options.prefill = false;  // each shooter's hemicube inside its first shot (the solves test the prefilled cache)
    ElementShooterGpu gpu(context, f.mesh, settings, options);
    ElementShotState state;
    state.received.assign(ne, glm::dvec3(0.0));
    state.unshot = patch.emission;
    state.sent.assign(np, glm::dvec3(0.0));
    gpu.shoot(e, element, patch, state, tolerance, 100000);
    EXPECT_LT(state.fraction, tolerance);
    EXPECT_LT(gpu.submissions(), state.shots);  // many shots per submission

    double maxB = 0.0, worst = 0.0, worstPatch = 0.0;
    for (uint32_t i = 0; i < ne; ++i)
        for (int c = 0; c < 3; ++c) {
            maxB = std::max(maxB, element.emission[i][c] + received[i][c]);
            worst = std::max(worst, std::abs(received[i][c] - state.received[i][c]));
        }
    for (uint32_t p = 0; p < np; ++p)
        for (int c = 0; c < 3; ++c)
            worstPatch = std::max({worstPatch, std::abs(unshot[p][c] - state.unshot[p][c]),
                                   std::abs(sent[p][c] - state.sent[p][c])});
    EXPECT_LT(worst, 1e-4 * maxB) << shots << " CPU shots, " << state.shots << " GPU shots";
    EXPECT_LT(worstPatch, 1e-4 * maxB);
    EXPECT_EQ(context.validationErrors(), 0u);
}

}  // namespace
}  // namespace luz
