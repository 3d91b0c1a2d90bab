// The GPU radiosity solvers at the numerical extremes (issue 7 item 4), on lavapipe with
// validation on: furnaces at rho = 0.99 and 0.999 and emission scaled by 1e-6 and 1e6, for GPU
// Jacobi and GPU progressive refinement, each in float and in double.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>

#include <nlohmann/json.hpp>

#include "radiosity/form_factors/hemicube_cpu.h"
#include "render/output/exr_io.h"
#include "radiosity/form_factors/gpu/hemicube_gpu.h"
#include "radiosity/solve/jacobi_gpu.h"
#include "radiosity/solve/progressive_gpu.h"
#include "radiosity/solve/radiosity_gpu.h"
#include "radiosity/solve/solvers.h"
#include "support/extreme_scenes.h"
#include "support/patch_builder.h"
#include "support/radiosity_system.h"
#include "support/test_support.h"
#include "vk/context.h"

namespace luz {
namespace {

bool allFinite(const std::vector<glm::dvec3>& B) {
    return std::all_of(B.begin(), B.end(), [](const glm::dvec3& b) {
        return std::isfinite(b.x) && std::isfinite(b.y) && std::isfinite(b.z);
    });
}

double worstRelativeError(const std::vector<glm::dvec3>& B, double expected) {
    double worst = 0.0;
    for (const auto& b : B)
        for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(b[c] - expected) / expected);
    return worst;
}

// One validated context for the whole binary (creating one costs ~0.3 s on lavapipe).
vk::Context& context() {
    static vk::Context c(test::validatedContext());
    return c;
}

enum class GpuSolver { jacobi, progressive };

SolveResult solveOnGpu(GpuSolver solver, bool f64, const test::RadiositySystem& s, const RadiosityProblem& problem,
                       const SolveOptions& o) {
    if (solver == GpuSolver::jacobi) {
        GpuSolveOptions g;
        g.float64 = f64;
        g.checkEvery = 64;
        return solveJacobiGpu(context(), s.F, problem, o, g);
    }
    // Shots deliver the matrix's columns (F_ji): the very system the Jacobi solver solves.
    MatrixColumnSource columns(context(), s.F);
    ProgressiveGpuOptions g;
    g.float64 = f64;
    return solveProgressiveGpu(context(), s.mesh, problem, columns.source(), o, g);
}

// The furnace (closed cube, 54 patches, L_e = 1 everywhere) with every rho set near 1 (rows of F
// sum to 1 within 2e-7: 2e-4 relative at rho = 0.999). Default tolerance (1e-3) and limits, as a
// user gets them. Never a NaN.
class GpuNearOneFurnace : public ::testing::TestWithParam<std::tuple<double, GpuSolver, bool>> {};

// Held to an accuracy whether it converges or not: Jacobi converges within 1e-3; progressive
// (shots of the matrix's columns, the same system) stops at its limit of 50 shots a patch near
// rho = 1 (unshot fraction far above 1e-3: each round of shots takes only 1 - rho of the power
// away), says so, and its displayed answer (shot part plus the ambient term, uniform in a furnace)
// is within 1 % (measured 3.5e-3 and 4.6e-3 at rho 0.99 and 0.999, float and double alike) and
// within its own error bound (the ambient term).
TEST_P(GpuNearOneFurnace, EverySolverIsWithinItsBoundConvergedOrNot) {
    const auto [rho, solver, f64] = GetParam();
    test::RadiositySystem s = test::makeRadiositySystem("furnace_99.gltf", 60, 64);
    for (auto& r : s.problem.rho) r = glm::dvec3(rho);
    ASSERT_LT(test::worstRowSumError(s.F.values, s.F.n), 2e-7);
    const double expected = std::numbers::pi / (1.0 - rho);
    const SolveResult r = solveOnGpu(solver, f64, s, s.problem, SolveOptions{});
    ASSERT_TRUE(allFinite(r.radiosity)) << r.message;
    const double error = worstRelativeError(r.radiosity, expected);
    std::printf("rho %.3f %s: %s; worst relative error %.3g, error bound %.3g\n", rho, f64 ? "double" : "float",
                r.message.c_str(), error, r.errorBound);
    if (solver == GpuSolver::jacobi) {
        EXPECT_TRUE(r.converged) << r.message;
        EXPECT_LT(error, 1e-3) << r.message;
    } else {
        EXPECT_FALSE(r.converged) << r.message;
        EXPECT_NE(r.message.find("without converging"), std::string::npos) << r.message;
        EXPECT_EQ(r.iterations, kDefaultShotsPerPatch * s.F.n) << r.message;
        EXPECT_GT(r.unshotFraction, 0.1);
        EXPECT_LT(error, 0.01) << r.message;
        EXPECT_LE(error, r.errorBound) << r.message;
    }
    EXPECT_EQ(context().validationErrors(), 0u);
}

INSTANTIATE_TEST_SUITE_P(FloatAndDouble, GpuNearOneFurnace,
                         ::testing::Combine(::testing::Values(0.99, 0.999),
                                            ::testing::Values(GpuSolver::progressive), ::testing::Bool()));
// Jacobi at 0.999 needs ~7 000 sweeps (~1 ms of dispatch each on lavapipe): float only there, the
// precision at risk (double at 0.999 measured: 6 911 sweeps, error 9.8e-4, as the CPU's).
INSTANTIATE_TEST_SUITE_P(Jacobi, GpuNearOneFurnace,
                         ::testing::Values(std::tuple{0.99, GpuSolver::jacobi, false},
                                           std::tuple{0.99, GpuSolver::jacobi, true},
                                           std::tuple{0.999, GpuSolver::jacobi, false}));

// `--device gpu --solver gauss-seidel|direct`: the GPU's hemicube matrix (fixed point, rows sum to
// 1 within float storage) solved on the CPU, through solveRadiosityGpu as `luz render` calls it.
// The furnace at rho 0.99 and 0.999 with the defaults: both converge, within 1e-3 of pi / (1 -
// rho) (rows within 2e-7 of 1 move the exact answer 2e-4 at 0.999); never a NaN. (Jacobi and
// progressive on the device: GpuNearOneFurnace.)
TEST(GpuDeviceFurnace, GaussSeidelAndDirectOnTheGpusMatrix) {
    test::RadiositySystem s = test::makeRadiositySystem("furnace_99.gltf", 60, 8);  // its CPU matrix is unused
    for (double rho : {0.99, 0.999})
        for (Solver solver : {Solver::gaussSeidel, Solver::direct}) {
            for (auto& m : s.scene.materials) m.rho = glm::vec3(float(rho));
            RadiositySettings settings;
            settings.solver = solver;
            settings.hemicube = 64;
            const GpuRadiositySolution g = solveRadiosityGpu(context(), s.scene, s.mesh, settings, false);
            const SolveResult& r = g.solution.result;
            ASSERT_TRUE(allFinite(r.radiosity)) << r.message;
            const double error = worstRelativeError(r.radiosity, std::numbers::pi / (1.0 - double(float(rho))));
            std::printf("rho %.3f %s on the GPU's matrix: %s; worst relative error %.3g\n", rho, solverName(solver),
                        r.message.c_str(), error);
            // Both converge (Gauss-Seidel in 379 / 3 799 sweeps; direct is exact to rounding).
            EXPECT_TRUE(r.converged) << r.message;
            EXPECT_LT(error, 1e-3) << r.message;
        }
    EXPECT_EQ(context().validationErrors(), 0u);
}

// Emission x1e-6 and x1e6 on the Cornell box: float32 keeps its relative precision from 1e-38
// to 1e38 and every stop test is relative, so B / scale must match the unscaled solve within
// 1e-4 of max B (float: a few float32 ulps expected).
TEST(GpuEmissionScale, JacobiAndProgressiveGiveTheSameAnswerScaled) {
    const test::RadiositySystem s = test::makeRadiositySystem("cornell_box.gltf", 150, 32);
    for (GpuSolver solver : {GpuSolver::jacobi, GpuSolver::progressive})
        for (bool f64 : {false, true}) {
            SolveOptions o;  // progressive: a coarser stop keeps the test short; scaling is what is checked
            if (solver == GpuSolver::progressive) o.tolerance = 1e-2;
            const SolveResult reference = solveOnGpu(solver, f64, s, s.problem, o);
            double maxB = 0.0;
            for (const auto& b : reference.radiosity) maxB = std::max({maxB, b.x, b.y, b.z});
            for (double scale : {1e-6, 1e6}) {
                RadiosityProblem p = s.problem;
                for (auto& e : p.emission) e *= scale;
                const SolveResult r = solveOnGpu(solver, f64, s, p, o);
                EXPECT_EQ(r.converged, reference.converged) << r.message;
                double worst = 0.0;
                for (size_t i = 0; i < r.radiosity.size(); ++i)
                    for (int c = 0; c < 3; ++c)
                        worst = std::max(worst, std::abs(r.radiosity[i][c] / scale - reference.radiosity[i][c]) / maxB);
                EXPECT_LT(worst, 1e-4) << r.solver << (f64 ? " double" : " float") << " x" << scale;
                std::printf("%s GPU %s emission x%g: max |B/s - B| = %.3g of max B, %u vs %u steps\n", r.solver.c_str(),
                            f64 ? "double" : "float", scale, worst, r.iterations, reference.iterations);
            }
        }
    EXPECT_EQ(context().validationErrors(), 0u);
}


// GPU hemicubes with areas six orders apart and a 1e-4 m gap (test::platesInABox): no NaN/Inf,
// rows that sum to 1 (closed scene) within 1e-6, and the CPU reference's rows within 1e-6 per
// entry (the GPU reproduces the CPU's cells; only fixed-point vs double summation differs).
TEST(GpuAreaSpan, HemicubeRowsMatchTheCpuAcrossSixOrdersAndAGap) {
    const PatchMesh mesh = test::platesInABox(1e-4f);
    HemicubeSettings h;
    h.resolution = 128;
    HemicubeGpu gpu(context(), mesh, h);
    const std::vector<float> G = gpu.formFactorMatrix();
    const std::vector<float> C = HemicubeCpu(mesh, h).formFactorMatrix();
    const size_t n = mesh.size();
    for (size_t k = 0; k < G.size(); ++k) {
        ASSERT_TRUE(std::isfinite(G[k])) << k;
        EXPECT_NEAR(G[k], C[k], 1e-6) << "row " << k / n << " column " << k % n;
    }
    EXPECT_LT(test::worstRowSumError(G, n), 1e-6);
    EXPECT_GT(G[7 * n + 8], 0.999f);  // across the gap the plates see each other
    EXPECT_EQ(context().validationErrors(), 0u);
}

// GPU progressive refinement with GPU hemicubes on the 10 m box with one 1 cm plate: energy is
// conserved across six orders of area, so the furnace (rho 0.9) gives pi / (1 - 0.9) on every
// patch within 1e-3, in float and in double.
TEST(GpuAreaSpan, ProgressiveFurnaceAcrossSixOrdersOfArea) {
    const PatchMesh mesh = test::platesInABox(0.0f);
    const RadiosityProblem p = test::furnaceProblem(mesh, 0.9);
    HemicubeSettings h;
    h.resolution = 64;
    HemicubeGpu gpu(context(), mesh, h);
    for (bool f64 : {false, true}) {
        SolveOptions o;
        o.tolerance = 1e-4;  // the ambient term is exact for a furnace: the rest is the factors' error
        o.maxIterations = 100000;
        ProgressiveGpuOptions g;
        g.float64 = f64;
        const SolveResult r = solveProgressiveGpu(context(), mesh, p, gpu.shooterRowSource(), o, g);
        ASSERT_TRUE(allFinite(r.radiosity)) << r.message;
        EXPECT_TRUE(r.converged) << r.message;
        EXPECT_LT(worstRelativeError(r.radiosity, std::numbers::pi / 0.1), 1e-3) << (f64 ? "double " : "float ") << r.message;
    }
    EXPECT_EQ(context().validationErrors(), 0u);
}


// End to end through `luz render`: the Cornell box rewritten by `edit` (its JSON), rendered on
// `device` into dir, read back.
ImageRGB renderVariant(const std::filesystem::path& dir, const std::string& name, const std::string& device,
                       const std::function<void(nlohmann::json&)>& edit, const std::string& extra = "") {
    std::ifstream in(test::scenePath("cornell_box.gltf"));
    nlohmann::json scene = nlohmann::json::parse(in);
    edit(scene);
    const auto gltf = dir / (name + ".gltf"), exr = dir / (name + ".exr");
    test::writeFile(gltf, scene.dump());
    // GPU: hemicubes and Jacobi on the device unless asked (progressive is slow on lavapipe).
    const std::string solver = device == "gpu" && extra.find("--solver") == std::string::npos ? " --solver jacobi" : "";
    const auto run = test::runLuz("render " + gltf.string() + " -o " + exr.string() + " --device " + device + solver +
                                  " --width 64 --height 64 --hemicube 32 --max-patches 300 --quiet" + extra);
    EXPECT_EQ(run.exitCode, 0) << run.output;
    return readExr(exr);
}

struct ImageDifference {
    double maxRelative = 0.0;   // max |a - b| over pixels and channels, over max b
    double meanRelative = 0.0;  // mean over non-emitter pixels of |a - b| / b (b > 0)
};
ImageDifference compare(const ImageRGB& a, const ImageRGB& b, double scale) {
    ImageDifference d;
    double maxB = 0.0, sum = 0.0;
    size_t count = 0;
    for (float v : b.rgb) maxB = std::max(maxB, double(v));
    for (size_t k = 0; k < b.rgb.size(); ++k) {
        const double diff = std::abs(double(a.rgb[k]) / scale - double(b.rgb[k]));
        d.maxRelative = std::max(d.maxRelative, diff / maxB);
        const bool emitter = !b.emitterMask.empty() && b.emitterMask[k / 3];
        if (!emitter && b.rgb[k] > 0.0f) sum += diff / double(b.rgb[k]), ++count;
    }
    d.meanRelative = count ? sum / double(count) : 0.0;
    return d;
}

// Emission x1e-6 and x1e6 (KHR_materials_emissive_strength) renders the same image scaled: max
// pixel difference and mean relative error both under 1e-4 (CPU: progressive; GPU: hemicubes and
// Jacobi on the device, float32), so no absolute epsilon hides in the solvers, the raster pass or
// the ray pass.
TEST(EndToEnd, EmissionScaledByAMillionEitherWayGivesTheImageScaled) {
    const auto dir = test::scratchDir("emission_scale");
    // CPU: double (its only precision); GPU: float32 (the default) and --precision double.
    for (const auto& [device, extra] : {std::pair<std::string, std::string>{"cpu", ""}, {"gpu", ""},
                                         {"gpu", " --precision double"}}) {
        const ImageRGB base = renderVariant(dir, "base_" + device, device, [](nlohmann::json&) {}, extra);
        for (double scale : {1e-6, 1e6}) {
            const ImageRGB scaled = renderVariant(dir, "scaled_" + device, device, [scale](nlohmann::json& j) {
                for (auto& m : j["materials"])
                    if (m.contains("extensions") && m["extensions"].contains("KHR_materials_emissive_strength")) {
                        auto& strength = m["extensions"]["KHR_materials_emissive_strength"]["emissiveStrength"];
                        strength = strength.get<double>() * scale;
                    }
            }, extra);
            const ImageDifference d = compare(scaled, base, scale);
            std::printf("%s%s emission x%g: max |I/s - I| %.3g of max I, mean relative %.3g\n", device.c_str(),
                        extra.c_str(), scale, d.maxRelative, d.meanRelative);
            EXPECT_LT(d.maxRelative, 1e-4) << device << extra << " x" << scale;
            EXPECT_LT(d.meanRelative, 1e-4) << device << extra << " x" << scale;
        }
    }
}

// The Cornell box moved ~1e4 m from the origin along each axis (a new root node; the camera
// moves with it, and the offset is not a round number) renders the same image: float32 positions
// there have ~1 mm resolution against 3 cm patches (before the fix: mean relative error 48 % on
// the CPU path, 54 % on the GPU's), so luz works relative to a point near the scene's centre
// (scene/gltf_loader.cpp). What is left is rounding at ~1e-7 m. Metric as above, at solver
// tolerance 1e-6; bounds: the gathering paths (CPU and GPU Jacobi) 1e-4 max and mean (measured
// 2e-7 / 9e-7). Progressive refinement 1e-3 max, 5e-3 mean (measured 3e-4 / 2.2e-3, CPU and GPU
// alike): its shooting factors switch between measured and assumed visibility when a cell centre
// enters or leaves a small receiver (shooting.h), which a 1e-7 m move can do (docs/stability.md).
TEST(EndToEnd, TheSceneTenKilometresFromTheOriginRendersTheSameImage) {
    const auto dir = test::scratchDir("far_origin");
    struct Case {
        std::string device, options;
        double maxBound, meanBound;
    };
    for (const Case& c : {Case{"cpu", " --solver jacobi", 1e-4, 1e-4}, Case{"gpu", " --solver jacobi", 1e-4, 1e-4},
                          Case{"cpu", " --solver progressive", 1e-3, 5e-3}}) {
        const std::string options = c.options + " --tolerance 1e-6";
        const ImageRGB base = renderVariant(dir, "base_" + c.device, c.device, [](nlohmann::json&) {}, options);
        const ImageRGB far = renderVariant(dir, "far_" + c.device, c.device, [](nlohmann::json& j) {
            const nlohmann::json offset = {1e4 + 0.123, 1e4 - 0.321, 1e4 + 0.0457};
            nlohmann::json root = {{"name", "far"}, {"translation", offset}, {"children", j["scenes"][0]["nodes"]}};
            j["nodes"].push_back(root);
            j["scenes"][0]["nodes"] = nlohmann::json::array({j["nodes"].size() - 1});
        }, options);
        const ImageDifference d = compare(far, base, 1.0);
        std::printf("%s%s, 1e4 m from the origin: max |I' - I| %.3g of max I, mean relative %.3g\n", c.device.c_str(),
                    c.options.c_str(), d.maxRelative, d.meanRelative);
        EXPECT_LT(d.maxRelative, c.maxBound) << c.device << c.options;
        EXPECT_LT(d.meanRelative, c.meanBound) << c.device << c.options;
    }
}


// Does float32 accumulation matter? (Run by hand: --gtest_also_run_disabled_tests; it takes about
// a minute on lavapipe. docs/stability.md has its numbers.) GPU progressive refinement run to an
// unshot fraction of 1e-4 at rho 0.999 adds each patch's radiosity up from ~10^4 shots, and GPU
// Jacobi on 1 000 patches sums rows of 1 000 float products, 700 sweeps at rho 0.99; float and
// double against pi / (1 - rho).
TEST(FloatAccumulation, DISABLED_FloatAgainstDoubleInTheLongestSums) {
    {
        test::RadiositySystem s = test::makeRadiositySystem("furnace_99.gltf", 60, 64);
        for (auto& r : s.problem.rho) r = glm::dvec3(0.999);
        SolveOptions o;
        o.tolerance = 1e-4;
        o.maxIterations = 2000000;
        for (bool f64 : {false, true}) {
            const SolveResult r = solveOnGpu(GpuSolver::progressive, f64, s, s.problem, o);
            std::printf("progressive GPU %s, rho 0.999, %zu patches: %s; worst relative error %.3g\n", f64 ? "double" : "float",
                        s.mesh.size(), r.message.c_str(), worstRelativeError(r.radiosity, std::numbers::pi / 0.001));
        }
    }
    {
        test::RadiositySystem s = test::makeRadiositySystem("furnace_99.gltf", 1000, 32);
        SolveOptions o;
        o.tolerance = 1e-5;
        for (bool f64 : {false, true}) {
            const SolveResult r = solveOnGpu(GpuSolver::jacobi, f64, s, s.problem, o);
            std::printf("jacobi GPU %s, rho 0.99, %zu patches: %s; worst relative error %.3g (row sums within %.2g)\n",
                        f64 ? "double" : "float", s.mesh.size(), r.message.c_str(),
                        worstRelativeError(r.radiosity, std::numbers::pi / 0.01), test::worstRowSumError(s.F.values, s.F.n));
        }
    }
}

}  // namespace
}  // namespace luz
