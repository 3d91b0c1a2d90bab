// The gathering solvers over patches and elements (radiosity/elements/element_gathering.h: Jacobi,
// Gauss-Seidel and direct with a patches x elements matrix, adaptive subdivision resuming from the
// current solution) against physics: furnaces, area means, the element equation, agreement of the
// four element solvers, and the patch solvers as the case of one element per patch.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/error.h"
#include "radiosity/elements/element_gathering.h"
#include "radiosity/mesh/mesher.h"
#include "radiosity/solve/radiosity_cpu.h"
#include "scene/gltf_loader.h"
#include "support/element_support.h"
#include "support/shadow_scene.h"
#include "support/test_support.h"

namespace luz {
namespace {

using test::elementMean;
using test::elementSettings;
using test::maxComponent;

constexpr Solver kGathering[] = {Solver::jacobi, Solver::gaussSeidel, Solver::direct};

// Furnace (closed, every face emits L_e = 1 and reflects rho = 0.9): B = pi L_e / (1 - rho) on
// every patch and every element, for each gathering solver, with the elements split twice (a
// threshold of 1e-9 splits wherever the solution is not exactly flat). The error bound stops at
// 1e-6 of max B and the receiver factors' rows (closed forms from each element's centre) sum to 1
// in a closed box but for float rounding: 1e-5 (measured 1e-6).
TEST(ElementGathering, FurnaceGivesEOverOneMinusRhoForEverySolver) {
    const Scene scene = loadScene(test::scenePath("furnace_90.gltf"));
    MeshingOptions meshing;
    meshing.maxPatches = 60;
    const PatchMesh mesh = meshScene(scene, meshing);
    const double expected = std::numbers::pi / (1.0 - 0.9);
    for (Solver solver : kGathering) {
        RadiositySettings s = elementSettings(1e-9, 2, 32, solver);
        s.solve.tolerance = 1e-6;
        const RadiositySolution r = solveRadiosityCpu(scene, mesh, s);
        ASSERT_TRUE(r.elements) << solverName(solver);
        const ElementSolution& e = *r.elements;
        EXPECT_TRUE(r.result.converged) << r.result.message;
        EXPECT_GT(e.elements.size(), 4 * mesh.size()) << solverName(solver) << ": the splits did not happen";
        EXPECT_GT(e.passes, 0u);
        double worst = 0.0;
        for (size_t p = 0; p < mesh.size(); ++p)
            for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(r.result.radiosity[p][c] - expected));
        for (size_t i = 0; i < e.elements.size(); ++i)
            for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(e.elementRadiosity[i][c] - expected));
        // The rows are receiver factors, scaled so each shooter delivers exactly what its hemicube
        // sees (radiosity/solve/shooting/shooting.h): per-shot energy exact, per element a zero-mean pattern of
        // the factors' view (measured 1.55e-3 of E / (1 - rho); 1e-5 before the scaling, when the
        // closed forms' columns summed to 1 and their rows did not).
        EXPECT_LT(worst, 3e-3 * expected) << solverName(solver);
    }
}

struct CornellRun {
    Scene scene;
    PatchMesh mesh;
    RadiositySolution solution[4];  // one subdivision pass: jacobi, gauss-seidel, direct, progressive
    RadiositySolution coarse[3];    // no pass (one element per patch): direct (rows not capped), progressive, jacobi
};

// The Cornell box, every element solver at tight tolerances (error bound 1e-8, unshot 1e-7).
const CornellRun& cornellRun() {
    static const CornellRun run = [] {
        CornellRun r;
        r.scene = loadScene(test::scenePath("cornell_box.gltf"));
        MeshingOptions meshing;
        meshing.maxPatches = 100;
        r.mesh = meshScene(r.scene, meshing);
        auto solve = [&](Solver solver, uint32_t passes) {
            RadiositySettings s = elementSettings(0.05, 2, 32, solver);
            s.elements.maxPasses = passes;
            s.solve.tolerance = solver == Solver::progressive ? 1e-7 : 1e-8;
            s.solve.maxIterations = 1000000;
            // Progressive: children re-gather from every shooter.
            s.elements.regatherCover = 1.0;
            s.elements.maxRegatherShooters = 1000;
            return solveRadiosityCpu(r.scene, r.mesh, s);
        };
        const Solver solvers[4] = {Solver::jacobi, Solver::gaussSeidel, Solver::direct, Solver::progressive};
        for (int k = 0; k < 4; ++k) r.solution[k] = solve(solvers[k], 1);
        r.coarse[1] = solve(Solver::progressive, 0);
        r.coarse[2] = solve(Solver::jacobi, 0);
        // Direct on the rows as progressive uses them (elementMatrix caps rows above 1).
        HemicubeSettings hemicube;
        hemicube.resolution = 32;
        const auto rows = cpuElementRows(r.mesh, hemicube);
        const ElementProblemFn problemFor = [&](PatchMesh& e) { return RadiosityProblem::fromScene(r.scene, e); };
        ElementGatherOptions options;
        options.maxPasses = 0;
        options.capRows = false;
        r.coarse[0].elements = std::make_shared<ElementSolution>(solveElementsGathering(
            r.mesh, *rows, problemFor, cpuElementGather(Solver::direct), SolveOptions{}, options));
        return r;
    }();
    return run;
}

// A patch's radiosity is the area-weighted mean of its elements' (1e-12 relative), and the
// elements satisfy their equation: the residual over elements is below the tolerance.
TEST(ElementGathering, PatchRadiosityIsTheAreaMeanOfItsElements) {
    const CornellRun& r = cornellRun();
    for (int k = 0; k < 3; ++k) {
        const RadiositySolution& s = r.solution[k];
        ASSERT_TRUE(s.elements);
        EXPECT_TRUE(s.result.converged) << s.result.message;
        EXPECT_GT(s.elements->elements.size(), r.mesh.size()) << s.result.solver;
        EXPECT_EQ(s.elements->passes, 1u);
        EXPECT_LT(s.result.residual, 1e-8) << s.result.message;
        for (uint32_t p = 0; p < r.mesh.size(); ++p) {
            const glm::dvec3 mean = elementMean(*s.elements, p);
            for (int c = 0; c < 3; ++c)
                ASSERT_NEAR(mean[c], s.result.radiosity[p][c], 1e-12 * std::max(1.0, mean[c]))
                    << s.result.solver << " patch " << p;
        }
    }
}

// Element Jacobi, Gauss-Seidel, direct and element progressive solve the same element system.
// Before any split (one element per patch), on the same rows (not capped at 1, as progressive
// uses them), direct and progressive agree within 1e-6 of max B (progressive stops at an unshot
// fraction of 1e-7 and adds its ambient term; measured 1.3e-9). After one subdivision pass the
// four split the same elements (the same first solve), and Jacobi and Gauss-Seidel equal the
// direct solve within their error bound, 1e-8 of max B (measured 3.7e-9). Progressive differs by
// design there: its split keeps each patch's radiosity from before the split (the children
// re-gather the main shooters' light, element_solver.h), where the gathering solvers solve the
// system over the new elements, and its shots are scaled to each hemicube's view: its reflected
// power is held within 4 % of the direct solve's (measured 2.5 % above; 6 % before shots
// conserved energy); per element the two differ most on small elements against the blocks.
// Progressive after a split reflects this much more or less than the gathering solvers, at most:
// measured 2.5 % more (6 % before shots conserved energy).
constexpr double kProgressiveSplitReflected = 0.04;
TEST(ElementGathering, EveryElementSolverAgreesOnTheCornellBox) {
    const CornellRun& r = cornellRun();
    auto worst = [](const ElementSolution& a, const ElementSolution& b) {
        double w = 0.0;
        for (size_t i = 0; i < a.elements.size(); ++i)
            for (int c = 0; c < 3; ++c) w = std::max(w, std::abs(a.elementRadiosity[i][c] - b.elementRadiosity[i][c]));
        return w;
    };
    {
        const ElementSolution &direct = *r.coarse[0].elements, &progressive = *r.coarse[1].elements;
        ASSERT_EQ(direct.elements.size(), r.mesh.size());
        ASSERT_EQ(progressive.elements.size(), r.mesh.size());
        EXPECT_LT(worst(progressive, direct), 1e-6 * maxComponent(direct.elementRadiosity));
    }
    const ElementSolution& ref = *r.solution[2].elements;  // direct
    const double maxB = maxComponent(ref.elementRadiosity);
    for (int k : {0, 1}) {
        const ElementSolution& e = *r.solution[k].elements;
        ASSERT_EQ(e.elements.size(), ref.elements.size()) << r.solution[k].result.solver << ": other splits";
        ASSERT_EQ(e.elements.parent, ref.elements.parent);
        ASSERT_EQ(e.elements.level, ref.elements.level);
        EXPECT_LT(worst(e, ref), 1e-8 * maxB) << r.solution[k].result.solver;
    }
    // Progressive after the split against the direct solve: the reflected power, sum over the
    // non-emitting elements of A_e B_e (its elements may differ where an element's variation lies
    // at the threshold: 203 against 209 measured, so the totals are compared, not elements).
    const ElementSolution& prog = *r.solution[3].elements;
    auto reflected = [](const ElementSolution& e) {
        double sum = 0.0;
        for (size_t i = 0; i < e.elements.size(); ++i) {
            if (e.elementEmission[i] != glm::dvec3(0.0)) continue;
            const glm::dvec3 b = e.elementRadiosity[i] * double(e.elements.mesh.patches[i].area);
            sum += b.x + b.y + b.z;
        }
        return sum;
    };
    const double reflectedProg = reflected(prog), reflectedRef = reflected(ref);
    std::printf("progressive after a split vs direct: reflected power %.4f of it (%zu and %zu elements)\n",
                reflectedProg / reflectedRef, prog.elements.size(), ref.elements.size());
    EXPECT_NEAR(reflectedProg / reflectedRef, 1.0, kProgressiveSplitReflected);
}

// After a split the solve resumes from the current solution (elements not split keep B, children
// gather once from the patch radiosities): the pass takes fewer Jacobi sweeps than a solve from
// B = E over the same elements and matrix, to the same error bound (measured 21 against 26: the
// sweeps go as the log of the starting residual), and both land on the same B_e within their two
// error bounds (2e-8 of max B; measured 9e-9).
TEST(ElementGathering, ASplitResumesFromTheCurrentSolution) {
    const CornellRun& r = cornellRun();
    const ElementSolution& e = *r.solution[0].elements;
    ASSERT_EQ(e.passes, 1u);
    const uint32_t resumed = r.solution[0].result.iterations - r.coarse[2].result.iterations;
    HemicubeSettings hemicube;
    hemicube.resolution = 32;
    RadiositySettings jacobi;  // the rows the solve made: with the gathering solvers' segment test
    jacobi.solver = Solver::jacobi;
    const auto rows = cpuElementRows(r.mesh, hemicube, elementRowSegmentTest(r.scene, jacobi));
    rows->reset(e.elements);
    const ElementMatrix F = elementMatrix(e.elements, *rows);
    const RadiosityProblem problem = RadiosityProblem::fromScene(r.scene, e.elements.mesh);
    SolveOptions options;
    options.tolerance = 1e-8;
    const SolveResult cold = solveElementJacobi(F, e.elements, problem, options);
    EXPECT_TRUE(cold.converged) << cold.message;
    EXPECT_LT(resumed, cold.iterations) << "resumed " << resumed << " sweeps, from E " << cold.iterations;
    // The cold solve lands on the resumed one within the error bound.
    double worst = 0.0;
    for (size_t i = 0; i < e.elements.size(); ++i)
        for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(cold.radiosity[i][c] - e.elementRadiosity[i][c]));
    EXPECT_LT(worst, 2e-8 * maxComponent(e.elementRadiosity));
}

// One element per patch: the element forms are the patch solvers (solvers.h) on the patch matrix
// F_ij = F_i,j of the element rows (1e-9 of max B).
TEST(ElementGathering, OneElementPerPatchIsThePatchSolver) {
    const Scene scene = loadScene(test::scenePath("cornell_box.gltf"));
    MeshingOptions meshing;
    meshing.maxPatches = 60;
    const PatchMesh mesh = meshScene(scene, meshing);
    HemicubeSettings hemicube;
    hemicube.resolution = 32;
    const auto rows = cpuElementRows(mesh, hemicube);
    const ElementMesh elements = makeElements(mesh);
    rows->reset(elements);
    const ElementMatrix M = elementMatrix(elements, *rows);
    const RadiosityProblem problem = RadiosityProblem::fromScene(scene, mesh);
    FormFactorMatrix F;
    F.n = uint32_t(mesh.size());
    F.values = M.values;  // one element per patch: row e = row p
    SolveOptions options;
    options.tolerance = 1e-9;
    const SolveResult patch[3] = {solveJacobi(F, problem, options), solveGaussSeidel(F, problem, options),
                                  solveDirect(F, problem)};
    const SolveResult element[3] = {solveElementJacobi(M, elements, problem, options),
                                    solveElementGaussSeidel(M, elements, problem, options),
                                    solveElementDirect(M, elements, problem)};
    for (int k = 0; k < 3; ++k) {
        const double maxB = maxComponent(patch[k].radiosity);
        ASSERT_EQ(element[k].radiosity.size(), patch[k].radiosity.size());
        EXPECT_EQ(element[k].iterations, patch[k].iterations) << patch[k].solver;
        for (size_t i = 0; i < mesh.size(); ++i)
            for (int c = 0; c < 3; ++c)
                ASSERT_NEAR(element[k].radiosity[i][c], patch[k].radiosity[i][c], 1e-9 * maxB) << patch[k].solver;
        EXPECT_NEAR(element[k].residual, patch[k].residual, 1e-9) << patch[k].solver;
    }
}

// The matrix is patches x elements floats: above --memory-budget the first one is refused with a
// luz::Error naming the scene; a split whose matrix would not fit is not made (the solve stays on
// the elements it has and converges).
TEST(ElementGathering, MatrixAboveTheBudget) {
    const Scene scene = loadScene(test::scenePath("cornell_box.gltf"));
    MeshingOptions meshing;
    meshing.maxPatches = 60;
    const PatchMesh mesh = meshScene(scene, meshing);
    RadiositySettings s = elementSettings(0.05, 2, 16, Solver::jacobi);
    s.matrixBudgetBytes = ElementMatrix::bytesFor(mesh.size(), mesh.size()) - 1;
    try {
        solveRadiosityCpu(scene, mesh, s);
        ADD_FAILURE() << "no error above the budget";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("cornell_box.gltf"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("memory budget"), std::string::npos) << e.what();
    }
    s.matrixBudgetBytes = ElementMatrix::bytesFor(mesh.size(), mesh.size() + 2);  // no room for a split (+3)
    const RadiositySolution r = solveRadiosityCpu(scene, mesh, s);
    ASSERT_TRUE(r.elements);
    EXPECT_EQ(r.elements->elements.size(), mesh.size());
    EXPECT_EQ(r.elements->passes, 0u);
    EXPECT_TRUE(r.result.converged) << r.result.message;
}

// Nothing of the light reaches its umbra (test::shadowScene: a black plate between a light and a
// floor, nothing else to reflect): with adaptive elements every solver leaves the elements there
// dark. The gathering solvers' matrix is the patches' rows over the elements alone, and a
// centimetre element there that no cell of the light's hemicube falls on counted as lit
// (shooting.h's fallback) until the rows took the scene's segment test for it
// (elementRowSegmentTest): measured 0 now for every solver; before, the gathering solvers split
// the umbra into 1 540 elements (the false light made variation) lit at up to 0.5 % of the
// floor's brightest, and the Cornell box's floor under the short block read 2x the reference in
// 8 x 8 tiles (MRE 9.8 %, now 2.8 %).
TEST(ElementGathering, NoLightReachesTheUmbraWithAnySolver) {
    const Scene scene = test::shadowScene();
    MeshingOptions m;
    m.maxPatches = 100;
    const PatchMesh mesh = meshScene(scene, m);
    for (Solver solver : {Solver::jacobi, Solver::gaussSeidel, Solver::direct, Solver::progressive}) {
        RadiositySettings settings = test::elementSettings(0.05, 4, 32, solver);
        const RadiositySolution s = solveRadiosityCpu(scene, mesh, settings);
        ASSERT_TRUE(s.elements);
        const ElementSolution& e = *s.elements;
        const PatchMesh& elements = e.elements.mesh;
        double umbra = 0.0, top = 0.0;
        size_t inUmbra = 0;
        for (uint32_t i = 0; i < elements.size(); ++i) {
            top = std::max(top, e.elementRadiosity[i].x);
            bool inside = elements.patches[i].normal.y > 0.5f;  // the floor's
            for (uint32_t k = 0; k < elements.patches[i].polygonCount() && inside; ++k) {
                const PatchPolygon p = elements.polygon(i, k);
                for (uint32_t c = 0; c < p.cornerCount; ++c) {
                    const glm::vec3 v = elements.vertices[p.corners[c]];
                    inside = inside && v.y < 0.01f && v.x > 0.34f && v.x < 0.66f && v.z > 0.34f && v.z < 0.66f;
                }
            }
            if (!inside) continue;
            ++inUmbra;
            umbra = std::max(umbra, e.elementRadiosity[i].x);
        }
        std::printf("%s: %zu elements on %zu patches, %zu in the umbra, the brightest of them %.4g of the floor's\n",
                    solverName(solver), elements.size(), mesh.size(), inUmbra, umbra / top);
        ASSERT_GT(inUmbra, 0u);
        EXPECT_LT(umbra, 1e-3 * top) << solverName(solver);
    }
}

}  // namespace
}  // namespace luz
