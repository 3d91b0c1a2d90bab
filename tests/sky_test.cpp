// The uniform sky (raytrace/light/sky_light.h, issue 10 item 5): with no emitter and no punctual light,
// patch i receives pi L F_i,sky and reflects rho_i of it. Physics: a lone plane has B = rho pi L
// for every solver on both devices; a box on a plane darkens the plane near it while its top,
// which sees only sky, reads the lone plane's value; a closed box stays black; rays that leave
// the scene return L. End to end: `luz render` with validation on (test_main).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "radiosity/form_factors/hemicube_cpu.h"
#include "radiosity/form_factors/gpu/hemicube_gpu.h"
#include "radiosity/form_factors/specular_paths.h"
#include "radiosity/mesh/mesher.h"
#include "radiosity/solve/radiosity_cpu.h"
#include "radiosity/solve/problem.h"
#include "radiosity/solve/radiosity_gpu.h"
#include "raytrace/light/sky_light.h"
#include "raytrace/trace_scene.h"
#include "raytrace/whitted_cpu.h"
#include "render/output/exr_io.h"
#include "scene/gltf_loader.h"
#include "support/fine_meshes.h"
#include "support/gltf_writer.h"
#include "support/radiosity_system.h"
#include "support/test_support.h"
#include "vk/context.h"

namespace luz {
namespace {

constexpr double kRho = 0.6;
constexpr double kSky = 1.5;

Scene sceneFrom(const std::string& name, const std::vector<test::GltfMesh>& meshes, const test::GltfCamera& camera) {
    const auto dir = test::scratchDir(name);
    test::writeFile(dir / "scene.gltf", test::gltfScene(meshes, camera));
    return loadScene(dir / "scene.gltf");
}

// Both devices, every solver: B_i (per patch, channel x).
std::vector<std::pair<std::string, std::vector<glm::dvec3>>> solveEverywhere(
    const Scene& scene, const PatchMesh& mesh, uint32_t hemicube,
    std::initializer_list<Solver> solvers = {Solver::progressive, Solver::jacobi, Solver::gaussSeidel, Solver::direct}) {
    std::vector<std::pair<std::string, std::vector<glm::dvec3>>> out;
    vk::Context context(test::validatedContext());
    for (Solver solver : solvers) {
        RadiositySettings settings;
        settings.solver = solver;
        settings.hemicube = hemicube;
        settings.solve.tolerance = 1e-6;
        settings.sky.radiance = kSky;
        const RadiositySolution cpu = solveRadiosityCpu(scene, mesh, settings);
        EXPECT_TRUE(cpu.sky.added);
        out.push_back({std::string("cpu ") + solverName(solver), cpu.result.radiosity});
        const GpuRadiositySolution gpu = solveRadiosityGpu(context, scene, mesh, settings, false);
        out.push_back({std::string("gpu ") + solverName(solver), gpu.solution.result.radiosity});
    }
    EXPECT_EQ(context.validationErrors(), 0u);
    return out;
}

// Nothing above the plane: every visibility ray escapes, F_sky = 1, nothing to interreflect.
TEST(Sky, LonePlaneReachesRhoPiL) {
    const Scene scene = sceneFrom("sky_lone_plane", {test::quadY(-1, -1, 1, 1, 0, true, glm::vec3(float(kRho)))}, {});
    MeshingOptions m;
    m.maxPatches = 16;
    const PatchMesh mesh = meshScene(scene, m);
    const SkyLight sky = computeSkyLight(scene, mesh, SkyOptions{kSky});
    for (double f : sky.fraction) EXPECT_EQ(f, 1.0);
    const double expected = kRho * std::numbers::pi * kSky;
    for (const auto& [name, B] : solveEverywhere(scene, mesh, 32))
        for (const auto& b : B) ASSERT_NEAR(b.x, expected, 1e-5 * expected) << name;  // float on the GPU
}

// A 1 m box on a 4 m plane. The box's top sees only sky (B = rho pi L, as the lone plane), the
// plane next to the box sees the box instead of half its sky and is darker than far from it.
// Tolerances: the top is exact up to the solver (1e-4); "darker": the plane within 0.2 m of the
// box at least 10 % below the plane beyond 1.2 m (the analytic sky fraction beside a tall wall is
// ~0.5-0.8 there, the reflected box light cannot make up for it with rho 0.6).
TEST(Sky, BoxOnAPlaneShadowsThePlaneAndItsTopSeesTheSky) {
    const glm::vec3 c{float(kRho)};
    const Scene scene = sceneFrom("sky_box_on_plane",
                                  {test::quadY(-2, -2, 2, 2, 0, true, c), test::box({-0.5f, 0, -0.5f}, {0.5f, 1, 0.5f}, false, c)}, {});
    MeshingOptions m;
    m.patchSize = 0.25f;
    const PatchMesh mesh = meshScene(scene, m);
    const double lone = kRho * std::numbers::pi * kSky;
    for (const auto& [name, B] : solveEverywhere(scene, mesh, 32, {Solver::progressive, Solver::jacobi})) {
        double near = 0.0, far = 0.0;
        size_t nearCount = 0, farCount = 0;
        for (size_t i = 0; i < mesh.size(); ++i) {
            const Patch& p = mesh.patches[i];
            if (p.normal.y > 0.99f && p.centre.y > 0.99f) EXPECT_NEAR(B[i].x, lone, 1e-4 * lone) << name << " top";
            if (p.normal.y > 0.99f && p.centre.y < 0.01f) {
                const float d = std::max(std::abs(p.centre.x), std::abs(p.centre.z)) - 0.5f;  // to the box
                if (d > 0.0f && d < 0.2f) near += B[i].x, ++nearCount;
                if (d > 1.2f) far += B[i].x, ++farCount;
            }
        }
        ASSERT_GT(nearCount, 8u);
        ASSERT_GT(farCount, 8u);
        near /= double(nearCount), far /= double(farCount);
        EXPECT_LT(near, 0.9 * far) << name;
        EXPECT_LT(far, lone * 1.001) << name;  // never brighter than the open sky makes it
        EXPECT_GT(far, 0.9 * lone) << name;
    }
}

// The vertical 2 x 2 m quad x = 0 facing +x, smooth, of this base colour and metallic factor: a
// mirror beside the plates of the tests below.
test::GltfMesh verticalMirror(float base, float metallic) {
    test::GltfMesh m;
    m.positions = {{0, 0, 1}, {0, 0, -1}, {0, 2, -1}, {0, 2, 1}};
    m.indices = {0, 1, 2, 0, 2, 3};
    m.baseColor = glm::vec3(base);
    m.metallic = metallic;
    m.roughness = 0.0f;
    return m;
}

// The sky seen in a mirror, where F_i,sky comes from rays (elements, rows beyond the memory budget:
// no hemicube rows to take it from). A horizontal plate beside a vertical mirror whose lower edge
// lies in the plate's plane: the plate's mirror image is coplanar with it and unseen, so every ray
// the mirror turns back leaves the scene. A lossless mirror (metallic 1, base colour 1) therefore
// leaves the plate the whole sky, F_sky = 1, where rays that stop at the mirror give it less; a
// mirror of k_r = 0.5 gives it f + 0.5 (1 - f), f the fraction the plain rays see (the same rays).
// The problem's first shot carries it (rho pi L F_sky).
TEST(Sky, RaysFollowMirrorsToTheSky) {
    const glm::vec3 c{float(kRho)};
    auto mirror = [](float kr) { return verticalMirror(kr, 1.0f); };
    for (const float kr : {1.0f, 0.5f}) {
        const Scene scene = sceneFrom(kr == 1.0f ? "sky_mirror_rays_1" : "sky_mirror_rays_05",
                                      {test::quadY(0.2f, -0.4f, 1.0f, 0.4f, 0.0f, true, c), mirror(kr)}, {});
        MeshingOptions m;
        m.patchSize = 0.2f;
        const PatchMesh mesh = meshScene(scene, m);
        const auto paths = makeSpecularPaths(scene, mesh, SpecularPathOptions{});
        ASSERT_TRUE(paths);
        const SkyLight plain = computeSkyLight(scene, mesh, SkyOptions{kSky});
        const SkyLight followed = computeSkyLight(scene, mesh, SkyOptions{kSky}, paths.get());
        const RadiosityProblem problem = radiosityProblem(scene, mesh, DirectLightOptions{}, nullptr, SkyOptions{kSky});
        size_t plates = 0;
        for (size_t i = 0; i < mesh.size(); ++i) {
            if (mesh.patches[i].normal.y < 0.99f) continue;  // the plate's patches
            ++plates;
            const double f = plain.fraction[i];
            EXPECT_LT(f, 0.97) << "patch " << i << ": the mirror hides part of its sky from plain rays";
            const double expected = kr == 1.0f ? 1.0 : f + 0.5 * (1.0 - f);
            EXPECT_NEAR(followed.fraction[i], expected, 2e-3) << "k_r " << kr << ", patch " << i;
            EXPECT_NEAR(problem.emission[i].x, kRho * std::numbers::pi * kSky * followed.fraction[i], 1e-6)  // rho in float
                << "k_r " << kr << ", patch " << i;
        }
        EXPECT_GE(plates, 8u);
    }
}

// The same plate beside a half mirror that is also diffuse (metallic 0.5, base colour 1: k_r 0.5,
// rho 0.5): it keeps its cells, and hides the sky behind it, but the sky it reflects still reaches
// the plate, f + 0.5 (1 - f) as for the pure k_r 0.5 mirror. The hemicube rows (CPU, and the
// device's, both through skyLightFromView) give the plate's area-weighted F_sky within 1 % of the
// rays'; before 2026-12-25 the rows dropped what the surface's reflection carried to the sky
// (the plate's F_sky read f).
TEST(Sky, RowsSeeTheSkyInASurfaceBothMirrorAndDiffuse) {
    const test::GltfMesh half = verticalMirror(1.0f, 0.5f);
    const Scene scene = sceneFrom("sky_half_mirror", {test::quadY(0.2f, -0.4f, 1.0f, 0.4f, 0.0f, true,
                                                                   glm::vec3(float(kRho))), half}, {});
    MeshingOptions m;
    m.patchSize = 0.2f;
    const PatchMesh mesh = meshScene(scene, m);
    const auto paths = makeSpecularPaths(scene, mesh, SpecularPathOptions{});
    ASSERT_TRUE(paths);
    SkyOptions many{kSky};
    many.directionsPerSide = 16;
    const SkyLight plain = computeSkyLight(scene, mesh, many);
    const SkyLight rays = computeSkyLight(scene, mesh, many, paths.get());
    HemicubeSettings h;
    h.resolution = 64;
    std::vector<double> view, specularSky;
    (void)HemicubeCpu(mesh, h, paths).formFactorMatrix(&view, 1, &specularSky);
    const SkyLight rows = skyLightFromView(mesh, SkyOptions{kSky}, view, specularSky);
    vk::Context context(test::validatedContext());
    HemicubeGpu gpu(context, mesh, h, paths);
    const std::vector<float> F = gpu.formFactorMatrix();
    std::vector<double> gpuView(mesh.size(), 0.0);
    for (size_t i = 0; i < mesh.size(); ++i) {
        for (size_t j = 0; j < mesh.size(); ++j) gpuView[i] += F[i * mesh.size() + j];
        gpuView[i] += gpu.backFaceView()[i] + gpu.specularView()[i];
    }
    const std::span<const double> sky = gpu.specularSky();
    const SkyLight device = skyLightFromView(mesh, SkyOptions{kSky}, gpuView, std::vector<double>(sky.begin(), sky.end()));
    double f = 0.0, a = 0.0, b = 0.0, d = 0.0, area = 0.0;
    for (size_t i = 0; i < mesh.size(); ++i) {
        if (mesh.patches[i].normal.y < 0.99f) continue;  // the plate's
        const double w = double(mesh.patches[i].area);
        f += w * plain.fraction[i], a += w * rows.fraction[i], b += w * rays.fraction[i], d += w * device.fraction[i];
        area += w;
    }
    f /= area, a /= area, b /= area, d /= area;
    std::printf("the plate's F_sky: plain rays %.4f, rays through the half mirror %.4f (f + 0.5 (1 - f) = %.4f), "
                "rows %.4f, device rows %.4f\n", f, b, f + 0.5 * (1.0 - f), a, d);
    EXPECT_LT(f, 0.9) << "the half mirror must hide part of the plate's sky";
    EXPECT_NEAR(b, f + 0.5 * (1.0 - f), 0.01);
    EXPECT_NEAR(a / b, 1.0, 0.01);
    EXPECT_NEAR(d / a, 1.0, 1e-4);
    EXPECT_EQ(context.validationErrors(), 0u);
}

TEST(Sky, RaysThatLeaveTheSceneReturnTheSkyRadiance) {
    // A mirror (k_r = 1 at every angle: metal, base colour 1) facing up: the reflected ray escapes.
    Scene scene = sceneFrom("sky_mirror", {test::quadY(-1, -1, 1, 1, 0, true, glm::vec3(1.0f))}, {});
    scene.materials[0].metalReflectance = glm::vec3(1.0f);
    MeshingOptions m;
    m.maxPatches = 4;
    const PatchMesh mesh = meshScene(scene, m);
    const std::vector<glm::vec3> black(mesh.vertices.size(), glm::vec3(0.0f));
    const TraceScene trace = makeTraceScene(scene.materials, mesh, black);
    TraceOptions o;
    o.sky = glm::vec3(0.5f, 1.0f, 2.0f);
    const glm::vec3 hit = traceRay(trace, {0.2f, 1.0f, 0.1f}, glm::normalize(glm::vec3(0.3f, -1.0f, 0.2f)), o);
    EXPECT_NEAR(hit.x, 0.5f, 1e-6f);
    EXPECT_NEAR(hit.z, 2.0f, 1e-6f);
    const glm::vec3 miss = traceRay(trace, {0.0f, 1.0f, 0.0f}, {0.0f, 1.0f, 0.0f}, o);
    EXPECT_EQ(miss, o.sky);
    o.sky = glm::vec3(0.0f);
    EXPECT_EQ(traceRay(trace, {0.0f, 1.0f, 0.0f}, {0.0f, 1.0f, 0.0f}, o), glm::vec3(0.0f));
}

// End to end: a plane under the sky renders rho L (B / pi) where it is seen and L where the
// camera sees nothing; the sky is announced once; --sky 0 renders black and warns.
TEST(Sky, RenderEndToEnd) {
    const auto dir = test::scratchDir("sky_render");
    test::GltfCamera camera;
    camera.eye = {0.0f, 3.0f, 3.0f};
    camera.target = {0.0f, 0.0f, 0.0f};
    test::writeFile(dir / "plane.gltf",
                    test::gltfScene({test::quadY(-1, -1, 1, 1, 0, true, glm::vec3(float(kRho)))}, camera));
    const std::string common = "render " + (dir / "plane.gltf").string() + " --width 64 --height 64 --max-patches 16 ";
    for (const char* device : {"cpu", "gpu"}) {
        const auto r = test::runLuz(common + "--device " + device + " --sky 1.5 -o " + (dir / "lit.exr").string());
        ASSERT_EQ(r.exitCode, 0) << r.output;
        size_t announced = 0;
        for (size_t at = r.output.find("uniform sky"); at != std::string::npos; at = r.output.find("uniform sky", at + 1)) ++announced;
        EXPECT_EQ(announced, 1u) << r.output;
        const ImageRGB image = readExr(dir / "lit.exr");
        const glm::vec3 centre = image.at(32, 32), corner = image.at(0, 0);
        EXPECT_NEAR(centre.x, kRho * kSky, 1e-4) << device;  // B / pi = rho L
        EXPECT_NEAR(corner.y, kSky, 1e-6) << device;         // the sky itself
    }
    const auto off = test::runLuz(common + "--device cpu --sky 0 -o " + (dir / "off.exr").string());
    ASSERT_EQ(off.exitCode, 0) << off.output;
    EXPECT_NE(off.output.find("--sky 0: the image will be black"), std::string::npos) << off.output;
    const ImageRGB black = readExr(dir / "off.exr");
    for (float v : black.rgb) ASSERT_EQ(v, 0.0f);
    for (const char* bad : {"-1", "abc", "nan", "inf"})
        EXPECT_EQ(test::runLuz(common + "--sky " + bad + " -o " + (dir / "bad.exr").string()).exitCode, 2) << bad;
}

// A mirror under the sky, traced on each device: every reflected ray leaves the scene and
// returns L (metal, base colour 1: k_r = 1, rho = 0, so the pixel is exactly L).
// The back of a one-sided surface absorbs (CONVENTIONS.md; the path tracer stops there), so it
// hides the sky: F_i,sky from the hemicube rows (skyLightFromView, what the solvers use where they
// have every row) must count its cells as a surface, as the visibility rays do (computeSkyLight).
// A plate beside a wall that faces away from it: the plate's area-weighted F_sky by rows within
// 1 % of the rays' (measured 0.6770 both); before, the rows counted the wall's back as sky
// (1.0000) and the solve lit the plate as if the wall were not there.
Scene plateBesideTheBackOfAWall() {
    test::GltfMesh wall;
    wall.positions = {{0, 0, -1}, {0, 0, 1}, {0, 2, 1}, {0, 2, -1}};  // x = 0, facing -x (away from the plate)
    wall.indices = {0, 1, 2, 0, 2, 3};
    wall.baseColor = glm::vec3(float(kRho));
    return sceneFrom("sky_back_face", {test::quadY(0.0f, -0.4f, 1.0f, 0.4f, 0.0f, true, glm::vec3(float(kRho))), wall}, {});
}

// Its 0.1 m patches, and each one's view of the surfaces by the CPU hemicube at 64.
struct BackFaceCase {
    Scene scene = plateBesideTheBackOfAWall();
    PatchMesh mesh;
    HemicubeSettings hemicube;
    std::vector<double> view;
    BackFaceCase() {
        MeshingOptions m;
        m.patchSize = 0.1f;
        mesh = meshScene(scene, m);
        hemicube.resolution = 64;
        (void)HemicubeCpu(mesh, hemicube).formFactorMatrix(&view);
    }
};

TEST(Sky, TheBackOfAOneSidedWallHidesTheSkyInTheRowsAsInTheRays) {
    const BackFaceCase c;
    const Scene& scene = c.scene;
    const PatchMesh& mesh = c.mesh;
    const SkyLight rows = skyLightFromView(mesh, SkyOptions{kSky}, c.view);
    SkyOptions many{kSky};
    many.directionsPerSide = 16;
    const SkyLight rays = computeSkyLight(scene, mesh, many);
    double a = 0.0, b = 0.0, area = 0.0;
    for (size_t i = 0; i < mesh.size(); ++i) {
        if (mesh.patches[i].normal.y < 0.99f) continue;  // the plate's
        const double w = double(mesh.patches[i].area);
        a += w * rows.fraction[i], b += w * rays.fraction[i], area += w;
    }
    std::printf("the plate's F_sky: rows %.4f, rays %.4f\n", a / area, b / area);
    EXPECT_LT(a / area, 0.9) << "the wall's back counted as sky";
    EXPECT_NEAR(a / b, 1.0, 0.01);
}

// The device's hemicubes, both rasterizers: a back face's cells are kept apart from the sky
// (shared::kHemicubeBackFace) and summed per hemicube (HemicubeGpu::backFaceView), so each patch's
// view of the surfaces, row sum plus that, is the CPU hemicube's (the same cells: within 1e-6, the
// fixed point's rounding); and every device solver lights the plate as the CPU's does (within
// 1e-4 of its B; the plate's F_sky is 0.677, and with the back counted as sky it reads 1, so its
// first shot was 48 % too bright before).
TEST(Sky, TheDeviceRowsCountTheBackOfAOneSidedWallAsASurface) {
    const BackFaceCase c;
    const Scene& scene = c.scene;
    const PatchMesh& mesh = c.mesh;
    const std::vector<double>& cpuView = c.view;
    HemicubeSettings h = c.hemicube;
    vk::Context context(test::validatedContext());
    for (const HemicubeRaster raster : {HemicubeRaster::compute, HemicubeRaster::raster}) {
        h.raster = raster;
        HemicubeGpu gpu(context, mesh, h);
        const std::vector<float> F = gpu.formFactorMatrix();
        double worst = 0.0, back = 0.0;
        for (size_t i = 0; i < mesh.size(); ++i) {
            double sum = 0.0;
            for (size_t j = 0; j < mesh.size(); ++j) sum += F[i * mesh.size() + j];
            worst = std::max(worst, std::fabs(sum + gpu.backFaceView()[i] - cpuView[i]));
            back = std::max(back, gpu.backFaceView()[i]);
        }
        std::printf("%s: largest back-face view %.4f, worst |device view - CPU view| %.2e\n",
                    raster == HemicubeRaster::compute ? "compute" : "raster", back, worst);
        EXPECT_GT(back, 0.1);
        EXPECT_LT(worst, 1e-6);
    }
    EXPECT_EQ(context.validationErrors(), 0u);
    const auto solved = solveEverywhere(scene, mesh, 64, {Solver::progressive, Solver::jacobi, Solver::gaussSeidel});
    for (size_t k = 0; k + 1 < solved.size(); k += 2) {
        const auto& [cpuName, cpu] = solved[k];
        const auto& [gpuName, gpuB] = solved[k + 1];
        double worst = 0.0, plate = 0.0;
        for (size_t i = 0; i < mesh.size(); ++i)
            if (mesh.patches[i].normal.y > 0.99f) {
                worst = std::max(worst, std::fabs(gpuB[i].x - cpu[i].x) / cpu[i].x);
                plate = std::max(plate, cpu[i].x);
            }
        std::printf("%s against %s: the plate's B within %.2e (brightest %.4f)\n", gpuName.c_str(), cpuName.c_str(), worst,
                    plate);
        EXPECT_LT(worst, 1e-4) << gpuName;
    }
}

// --direct pixel's sky rays stop at the mirror, so the sky the plate sees in it must stay in the
// radiosity's indirect part (SkyLight::throughSpecular into RadiosityProblem::mirroredShot), as the
// punctual lights' light through mirrors does: with a lossless mirror the plate sees the sky
// everywhere, directly or in the mirror. The --direct pixel image equals the --direct patch one
// (the radiosity's B, uniform rho pi L on the plate) in every 8 x 8 tile within 3 % (the sky
// rays' noise and the Gouraud vertices: measured 0.9745-1.0222), on both devices; before, the
// tiles by the mirror read down to 0.5645.
TEST(Sky, DirectPixelKeepsTheSkySeenInAMirror) {
    const auto dir = test::scratchDir("sky_mirror_pixel");
    const test::GltfMesh mirror = verticalMirror(1.0f, 1.0f);
    test::GltfCamera camera;
    camera.eye = {0.6f, 1.2f, 1.2f};
    camera.target = {0.6f, 0.0f, 0.0f};
    camera.yfov = 0.5f;
    test::writeFile(dir / "scene.gltf",
                    test::gltfScene({test::quadY(0.0f, -0.4f, 1.2f, 0.4f, 0.0f, true, glm::vec3(float(kRho))), mirror},
                                    camera));
    for (const char* device : {"cpu", "gpu"}) {
        ImageRGB images[2];
        for (int k = 0; k < 2; ++k) {
            const auto out = dir / (std::string(device) + (k ? "_patch.exr" : "_pixel.exr"));
            // --refine-spp 0: both images sample each pixel at the same four points (--direct patch
            // refines nothing), so a tile differs by the sky's light only, not by its edges' sampling.
            const auto r = test::runLuz("render " + (dir / "scene.gltf").string() + " --width 64 --height 64 --max-patches 200 "
                                        "--sky 1.5 --refine-spp 0 --device " + device +
                                        (k ? " --direct patch" : " --direct pixel") + " -o " + out.string());
            ASSERT_EQ(r.exitCode, 0) << r.output;
            images[k] = readExr(out);
        }
        double lo = 1e9, hi = 0.0;
        for (uint32_t ty = 0; ty < 8; ++ty)
            for (uint32_t tx = 0; tx < 8; ++tx) {
                double a = 0.0, b = 0.0;
                for (uint32_t y = 8 * ty; y < 8 * ty + 8; ++y)
                    for (uint32_t x = 8 * tx; x < 8 * tx + 8; ++x) a += images[0].at(x, y).x, b += images[1].at(x, y).x;
                lo = std::min(lo, a / b), hi = std::max(hi, a / b);
            }
        std::printf("%s: --direct pixel / --direct patch in 8 x 8 tiles: %.4f .. %.4f\n", device, lo, hi);
        EXPECT_GT(lo, 0.97) << device;
        EXPECT_LT(hi, 1.03) << device;
    }
}

TEST(Sky, MirrorReflectsTheSkyOnBothDevices) {
    const auto dir = test::scratchDir("sky_mirror_render");
    test::GltfCamera camera;
    camera.eye = {0.0f, 2.0f, 2.0f};
    camera.target = {0.0f, 0.0f, 0.0f};
    test::GltfMesh mirror = test::quadY(-1, -1, 1, 1, 0, true, glm::vec3(1.0f));
    mirror.metallic = 1.0f;
    mirror.roughness = 0.0f;
    test::writeFile(dir / "mirror.gltf", test::gltfScene({mirror}, camera));
    for (const char* device : {"cpu", "gpu"}) {
        const auto r = test::runLuz("render " + (dir / "mirror.gltf").string() + " --width 32 --height 32 --max-patches 8 "
                                    "--reflections on --sky 0.75 --device " + device + " -o " + (dir / "m.exr").string());
        ASSERT_EQ(r.exitCode, 0) << r.output;
        const ImageRGB image = readExr(dir / "m.exr");
        EXPECT_NEAR(image.at(16, 16).x, 0.75f, 1e-5f) << device << ": the mirror shows the sky";
        EXPECT_NEAR(image.at(0, 0).x, 0.75f, 1e-6f) << device << ": the background is the sky";
    }
}

// A closed box (inward faces, camera inside) with no light: no surface sees the sky; black, warned.
TEST(Sky, ClosedBoxStaysBlackAndWarns) {
    const auto dir = test::scratchDir("sky_closed");
    test::GltfCamera camera;
    camera.eye = {0.0f, 0.0f, 0.8f};
    camera.target = {0.0f, 0.0f, 0.0f};
    test::writeFile(dir / "box.gltf", test::gltfScene({test::box({-1, -1, -1}, {1, 1, 1}, true, glm::vec3(0.7f))}, camera));
    const auto r = test::runLuz("render " + (dir / "box.gltf").string() +
                                " --width 32 --height 32 --max-patches 60 --device cpu -o " + (dir / "box.exr").string());
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_NE(r.output.find("closed scene"), std::string::npos) << r.output;
    const ImageRGB image = readExr(dir / "box.exr");
    for (float v : image.rgb) ASSERT_EQ(v, 0.0f);
}

}  // namespace
}  // namespace luz
