// Open scenes under the default sky (issue 16 item 2): the ambient term of progressive refinement
// accounts for the part of each patch's hemisphere that sees no surface, so the displayed answer
// of the default solver at its default tolerance never exceeds what physics allows. A lone
// one-sided plane sees only sky: B = rho pi L exactly (radiance rho L). Inside an open box no
// radiance can exceed L. Both devices (luz render's default is the device), default settings
// (hemicube 128, tolerance 1e-3; 2000 patches on the plane, 300 on the box, where rho 0.999 takes
// ~15 shots a patch). Validation on.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "radiosity/mesh/mesher.h"
#include "radiosity/solve/radiosity_cpu.h"
#include "radiosity/solve/radiosity_gpu.h"
#include "render/output/exr_io.h"
#include "scene/gltf_loader.h"
#include "support/gltf_writer.h"
#include "support/radiosity_system.h"
#include "support/test_support.h"
#include "vk/context.h"

namespace luz {
namespace {

constexpr double kPi = std::numbers::pi;

std::filesystem::path writeScene(const std::string& name, const std::vector<test::GltfMesh>& meshes) {
    const auto dir = test::scratchDir(name);
    const auto path = dir / (name + ".gltf");
    test::GltfCamera camera;
    camera.eye = glm::vec3(0.3f, 2.5f, 1.2f);
    camera.target = glm::vec3(0.0f, 0.0f, 0.0f);
    test::writeFile(path, test::gltfScene(meshes, camera));
    return path;
}

// A 2 m x 2 m plane at y = 0 facing up (one-sided). tag: the scratch directory's, so tests that
// ctest runs at once never share one (scratchDir empties it).
std::filesystem::path plane(double rho, const std::string& tag = "plane") {
    return writeScene(tag + "_" + std::to_string(int(rho * 1000)), {test::quadY(-1, -1, 1, 1, 0, true, glm::vec3(float(rho)))});
}

// The unit box [-0.5, 0.5]^3 facing inward with its top (y = 0.5) missing.
std::filesystem::path openBox(double rho, const std::string& tag) {
    test::GltfMesh m = test::box(glm::vec3(-0.5f), glm::vec3(0.5f), true, glm::vec3(float(rho)));
    m.indices.erase(m.indices.begin() + 18, m.indices.begin() + 24);  // face 3 of box(): y = hi
    return writeScene(tag + "_" + std::to_string(int(rho * 1000)), {m});
}

struct Solved {
    RadiositySolution solution;
    size_t patches = 0;
};

// maxPatches 0: the default budget (2000).
Solved solve(const std::filesystem::path& scenePath, bool gpu, uint32_t maxPatches = 0,
             Solver solver = Solver::progressive, double tolerance = 1e-3, uint32_t maxIterations = 0) {
    const Scene scene = loadScene(scenePath);
    MeshingOptions meshing;
    if (maxPatches) meshing.maxPatches = maxPatches;
    const PatchMesh mesh = meshScene(scene, meshing);
    RadiositySettings settings;
    settings.solver = solver;
    settings.hemicube = 128;
    settings.solve.tolerance = tolerance;
    settings.solve.maxIterations = maxIterations;
    settings.sky.radiance = skyRadianceFor(scene, 1.0);
    EXPECT_EQ(settings.sky.radiance, 1.0);
    Solved out;
    out.patches = mesh.size();
    if (gpu) {
        vk::Context context(test::validatedContext());
        out.solution = solveRadiosityGpu(context, scene, mesh, settings, false).solution;
        EXPECT_EQ(context.validationErrors(), 0u);
    } else {
        out.solution = solveRadiosityCpu(scene, mesh, settings);
    }
    return out;
}

double maxRadiance(const SolveResult& r) {
    double m = 0.0;
    for (const auto& b : r.radiosity) m = std::max({m, b.x, b.y, b.z});
    return m / kPi;
}

class OpenScene : public ::testing::TestWithParam<std::tuple<double, bool>> {};

// Radiance rho L within 1 % of L on every patch (rho = 0: black within 1 % of L).
TEST_P(OpenScene, ALonePlaneUnderTheSkyReadsRhoL) {
    const auto [rho, gpu] = GetParam();
    const Solved s = solve(plane(rho, gpu ? "plane_device" : "plane_cpu"), gpu);
    const SolveResult& r = s.solution.result;
    EXPECT_TRUE(r.converged) << r.message;
    double worst = 0.0;
    for (const auto& b : r.radiosity)
        for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(b[c] / kPi - rho));
    EXPECT_LT(worst, 0.01) << s.patches << " patches: " << r.message;
    std::printf("plane rho %.3f (%s): worst |L - rho L| = %.3g L\n", rho, gpu ? "device" : "CPU", worst);
}

// No radiance above L (1 % for the estimate), and the default solve within 1 % (of L) of the same
// solver converged to an unshot fraction of 1e-6, per patch: the ambient term neither overshoots
// nor drops the light still to come. (Against Jacobi the discrete answers themselves differ at rho
// 0.999 by up to 5 % of L: progressive's receiver factors and the gathering rows discretise the
// view differently, and 1 / (1 - rho) = 1000 amplifies it.)
TEST_P(OpenScene, AnOpenBoxUnderTheSkyStaysBelowL) {
    const auto [rho, gpu] = GetParam();
    const Solved s = solve(openBox(rho, gpu ? "box_device" : "box_cpu"), gpu, 300);
    const SolveResult& r = s.solution.result;
    EXPECT_TRUE(r.converged) << r.message;
    EXPECT_LE(maxRadiance(r), 1.01) << r.message;
    const Solved exact = solve(openBox(rho, gpu ? "box_device_exact" : "box_cpu_exact"), false, 300,
                               Solver::progressive, 1e-6, 1000 * 300);
    ASSERT_TRUE(exact.solution.result.converged) << exact.solution.result.message;
    ASSERT_EQ(exact.solution.result.radiosity.size(), r.radiosity.size());
    double worst = 0.0, above = 0.0;
    for (size_t i = 0; i < r.radiosity.size(); ++i)
        for (int c = 0; c < 3; ++c) {
            const double d = (r.radiosity[i][c] - exact.solution.result.radiosity[i][c]) / kPi;
            worst = std::max(worst, std::abs(d));
            above = std::max(above, d);
        }
    EXPECT_LT(worst, 0.01);
    EXPECT_LE(maxRadiance(exact.solution.result), 1.01);  // measured 1.0072 at rho 0.999
    std::printf("open box rho %.3f (%s), %zu patches: max radiance %.4f L (converged %.4f L), worst |default - "
                "converged| = %.3g L (most above: %.3g L)\n",
                rho, gpu ? "device" : "CPU", s.patches, maxRadiance(r), maxRadiance(exact.solution.result), worst,
                above);
}

INSTANTIATE_TEST_SUITE_P(Sky, OpenScene,
                         ::testing::Combine(::testing::Values(0.999, 0.5, 0.0), ::testing::Values(false, true)));

// luz render with its defaults on the lone plane at rho 0.999 (the case that read 1.51 L): every
// pixel that sees the plane reads 0.999 L within 1 %, and the sky around it L.
TEST(OpenSceneRender, TheLonePlaneRendersRhoL) {
    const auto scene = plane(0.999, "render_plane");
    const auto out = scene.parent_path() / "plane.exr";
    const auto run = test::runLuz("render " + scene.string() + " -o " + out.string() + " --width 64 --quiet");
    ASSERT_EQ(run.exitCode, 0) << run.output;
    const ImageRGB image = readExr(out);
    size_t onPlane = 0;
    for (uint32_t y = 0; y < image.height; ++y)
        for (uint32_t x = 0; x < image.width; ++x) {
            const glm::vec3 v = image.at(x, y);
            for (int c = 0; c < 3; ++c) EXPECT_LE(v[c], 1.0f + 1e-4f);
            if (std::abs(v.x - 1.0f) > 1e-4f) {  // not sky: the plane
                ++onPlane;
                EXPECT_NEAR(v.x, 0.999, 0.01) << x << "," << y;
            }
        }
    EXPECT_GT(onPlane, image.width * image.height / 4);
}

}  // namespace
}  // namespace luz
