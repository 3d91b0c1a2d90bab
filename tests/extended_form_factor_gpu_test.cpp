// Extended form factors on the device (radiosity/form_factors/gpu/hemicube_specular_gpu.h): the GPU
// hemicube continues the cells that see mirrors and glass through a BVH in compute, as the CPU's
// HemicubeCpu does (specular_paths.h). Physics and agreement checked on lavapipe with validation on:
// the device's rows equal the CPU's extended rows (the plain rows differ from them by the mirror's
// whole share, 0.1-0.2 of a row); the mirror furnace (a closed cube with a lossless mirror wall:
// B = E / (1 - rho) = 2 on every diffuse wall) and the glass-slab furnace read 2 within 1 % with
// every full-matrix solver; a curved mirror's shading normals travel to the device.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/error.h"

#include "radiosity/form_factors/hemicube_cpu.h"
#include "radiosity/form_factors/gpu/hemicube_gpu.h"
#include "radiosity/form_factors/specular_paths.h"
#include "radiosity/mesh/mesher.h"
#include "radiosity/solve/physical_bounds.h"
#include "radiosity/solve/progressive_gpu.h"
#include "radiosity/solve/radiosity_cpu.h"
#include "radiosity/solve/radiosity_gpu.h"
#include "shared/hemicube_specular_gpu.h"
#include "scene/gltf_loader.h"
#include "support/gltf_writer.h"
#include "support/mirror_box.h"
#include "support/polished_plates.h"
#include "support/radiosity_system.h"
#include "support/test_support.h"
#include "vk/context.h"

namespace luz {
namespace {

vk::Context& context() {
    static vk::Context c(test::validatedContext());
    return c;
}

struct RowAgreement {
    double worstRow = 0.0;       // max over rows of sum_j |F_gpu - F_cpu|
    double worstEntry = 0.0;     // max |F_gpu - F_cpu| over all entries
    double worstExtended = 0.0;  // max over rows of sum_j |F_cpu - F_plain|: what the paths move
};

// The CPU's and the device's extended matrices over the same paths, and the plain CPU matrix.
RowAgreement compareRows(const Scene& scene, const PatchMesh& mesh, uint32_t resolution, SpecularPathOptions options) {
    const auto paths = makeSpecularPaths(scene, mesh, options);
    EXPECT_TRUE(paths != nullptr);
    HemicubeSettings settings;
    settings.resolution = resolution;
    const std::vector<float> cpu = HemicubeCpu(mesh, settings, paths).formFactorMatrix();
    const std::vector<float> plain = HemicubeCpu(mesh, settings).formFactorMatrix();
    HemicubeGpu hemicube(context(), mesh, settings, paths);
    const std::vector<float> gpu = hemicube.formFactorMatrix();
    EXPECT_GT(hemicube.specularRays(), 0u);
    const size_t n = mesh.size();
    RowAgreement a;
    for (size_t i = 0; i < n; ++i) {
        double diff = 0.0, added = 0.0;
        for (size_t j = 0; j < n; ++j) {
            diff += std::abs(double(gpu[i * n + j]) - double(cpu[i * n + j]));
            added += std::abs(double(cpu[i * n + j]) - double(plain[i * n + j]));
            a.worstEntry = std::max(a.worstEntry, std::abs(double(gpu[i * n + j]) - double(cpu[i * n + j])));
        }
        a.worstRow = std::max(a.worstRow, diff);
        a.worstExtended = std::max(a.worstExtended, added);
    }
    return a;
}

// Same cells, same rays, same BVH walk: the rows agree to the fixed-point and float sums (and the
// odd ray that meets an edge differently), 1e-4 of a row (L1; measured 1e-8 to 3e-7); the paths
// move 0.1 or more of a row (L1 against the plain rows), so a device pass that dropped or doubled
// 1 % of them would fail.
TEST(ExtendedRowsGpu, EqualTheCpusExtendedRows) {
    struct Case {
        const char* name;
        float kr;
        bool slab;
    };
    for (const Case& c : {Case{"lossless mirror", 1.0f, false}, Case{"half mirror", 0.5f, false},
                          Case{"glass slab", 1.0f, true}}) {
        test::MirrorBox box = test::mirrorBox(6, 0.5f, 1.0f, c.kr);
        if (c.slab) {
            box.scene.materials.push_back(mapMaterial(test::clearGlass()));
            test::addSlab(box, 2);
        }
        SpecularPathOptions options;
        if (c.slab) options.maxDepth = 12;
        const RowAgreement a = compareRows(box.scene, box.mesh, 64, options);
        std::printf("%s: rows differ by at most %.2e (L1), %.2e an entry; the paths move up to %.3f of a row\n", c.name,
                    a.worstRow, a.worstEntry, a.worstExtended);
        EXPECT_LT(a.worstRow, 1e-4) << c.name;
        EXPECT_LT(a.worstEntry, 1e-4) << c.name;
        EXPECT_GT(a.worstExtended, 0.1) << c.name;
    }
}

// A faceted mirror sphere with its NORMALs (shading normals interpolated on the device as on the
// CPU): the same agreement. Without the device's shading normals its rows would follow the flat
// facets, which move a wall patch's share by several per cent.
TEST(ExtendedRowsGpu, ACurvedMirrorsShadingNormalsReachTheDevice) {
    test::GltfMesh walls = test::box(glm::vec3(0.0f), glm::vec3(1.0f), true, glm::vec3(0.5f));
    walls.emissive = glm::vec3(float(1.0 / std::numbers::pi));
    test::GltfMesh sphere = test::uvSphere({0.5f, 0.5f, 0.5f}, 0.25f, 16, 32, true);
    sphere.baseColor = glm::vec3(1.0f);
    sphere.metallic = 1.0f;
    sphere.roughness = 0.0f;
    const auto path = test::scratchDir("extended_gpu_sphere") / "scene.gltf";
    test::writeFile(path, test::gltfScene({walls, sphere}, test::GltfCamera{{0.5f, 0.5f, 0.05f}, {0.5f, 0.5f, 0.5f}, 1.2f}));
    const Scene scene = loadScene(path);
    MeshingOptions meshing;
    meshing.patchSize = 0.25f;
    const PatchMesh mesh = meshScene(scene, meshing);
    const auto paths = makeSpecularPaths(scene, mesh, {});
    ASSERT_TRUE(paths && paths->hasShadingNormals());
    const RowAgreement a = compareRows(scene, mesh, 64, {});
    std::printf("mirror sphere: rows differ by at most %.2e (L1), %.2e an entry; the paths move up to %.3f of a row\n",
                a.worstRow, a.worstEntry, a.worstExtended);
    EXPECT_LT(a.worstRow, 1e-4);
    EXPECT_LT(a.worstEntry, 1e-4);
    EXPECT_GT(a.worstExtended, 0.05);
}

// The furnace on the device: every diffuse wall 2 within 1 %, Jacobi and progressive
// refinement on the device (its shots: the direct part by closed forms, the specular part by
// reciprocity) and Gauss-Seidel and direct on its rows, each the CPU's solution over the same
// paths; the glass slab's light-guide furnace likewise (measured 1.980 .. 2.009 progressive,
// within 1.1 % of 2, the CPU's own the same).
TEST(ExtendedRowsGpu, FurnacesReadEOverOneMinusRhoWithEverySolver) {
    for (bool slab : {false, true}) {
        test::MirrorBox box = test::mirrorBox(6, 0.5f, 1.0f, 1.0f, slab ? std::vector<uint32_t>{} : std::vector<uint32_t>{0});
        const size_t walls = box.mesh.size();
        if (slab) {
            box.scene.materials.push_back(mapMaterial(test::clearGlass()));
            test::addSlab(box, 2);
        }
        for (Solver solver : {Solver::jacobi, Solver::gaussSeidel, Solver::direct, Solver::progressive}) {
            RadiositySettings settings;
            settings.solver = solver;
            // A closed box's extended rows sum to 1 at any resolution; the shots' closed forms
            // take their pattern from the cells (1.974 .. 2.022 at 32).
            settings.hemicube = solver == Solver::progressive ? 64 : 32;
            settings.solve.tolerance = 1e-5;
            if (slab) settings.specular.maxDepth = kMaxSpecularDepth;
            std::string why;
            ASSERT_TRUE(radiosityOnDevice(box.scene, settings, &why)) << why;
            const GpuRadiositySolution s = solveRadiosityGpu(context(), box.scene, box.mesh, settings, false);
            ASSERT_TRUE(s.solution.result.converged) << s.solution.result.message;
            double lo = 1e9, hi = 0.0;
            for (uint32_t i = 0; i < walls; ++i) {
                if (box.mirror(i)) continue;
                lo = std::min(lo, s.solution.result.radiosity[i].x);
                hi = std::max(hi, s.solution.result.radiosity[i].x);
            }
            const RadiositySolution cpu = solveRadiosityCpu(box.scene, box.mesh, settings);
            double worst = 0.0;  // the device's B against the CPU's, relative
            for (uint32_t i = 0; i < walls; ++i)
                if (!box.mirror(i))
                    worst = std::max(worst, std::abs(s.solution.result.radiosity[i].x - cpu.result.radiosity[i].x) /
                                                cpu.result.radiosity[i].x);
            std::printf("%s, %s on the device's rows: diffuse walls read %.5f .. %.5f (CPU: within %.2e)\n",
                        slab ? "glass slab" : "mirror", solverName(solver), lo, hi, worst);
            // The device's solution is the CPU's over the same paths (the shots' closed forms in
            // float: measured 2.6e-6, bound 1e-4; a shooter's own image in a mirror, once dropped
            // by the device's shots, cost 2.7e-3), and 2 within 1 %. The slab is a light guide,
            // followed to --max-depth 64 (at the device's old limit of 16, 0.6 % of its light was
            // lost at the cut: 1.5 % with progressive refinement's closed forms on top).
            EXPECT_LT(worst, 1e-4) << solverName(solver);
            EXPECT_NEAR(lo, 2.0, 0.02) << solverName(solver);
            EXPECT_NEAR(hi, 2.0, 0.02) << solverName(solver);
        }
    }
}

// The half-mirror furnace (extended_form_factor_test.cpp: a wall both mirror and diffuse, its cells
// counted once) on the device, every solver: the diffuse walls read 2 and the half mirror 1.5,
// within 1 % (progressive refinement: its closed forms' pattern), each within 1e-4 of the CPU.
TEST(ExtendedRowsGpu, HalfMirrorFurnaceReadsItsUniformFieldWithEverySolver) {
    test::MirrorBox box = test::mirrorBox(6, 0.5f, 1.0f, 1.0f);
    test::makeHalfMirrors(box);
    for (Solver solver : {Solver::jacobi, Solver::gaussSeidel, Solver::direct, Solver::progressive}) {
        RadiositySettings settings;
        settings.solver = solver;
        settings.hemicube = solver == Solver::progressive ? 64 : 32;
        settings.solve.tolerance = 1e-5;
        std::string why;
        ASSERT_TRUE(radiosityOnDevice(box.scene, settings, &why)) << why;
        const GpuRadiositySolution g = solveRadiosityGpu(context(), box.scene, box.mesh, settings, false);
        const RadiositySolution c = solveRadiosityCpu(box.scene, box.mesh, settings);
        double worst = 0.0, diffuse = 0.0, mirror = 0.0;  // the largest departures from 2 and 1.5
        for (uint32_t i = 0; i < box.mesh.size(); ++i) {
            const double b = g.solution.result.radiosity[i].x;
            worst = std::max(worst, std::abs(b - c.result.radiosity[i].x) / c.result.radiosity[i].x);
            if (box.mirror(i)) mirror = std::max(mirror, std::abs(b - 1.5) / 1.5);
            else diffuse = std::max(diffuse, std::abs(b - 2.0) / 2.0);
        }
        std::printf("half mirror, %s on the device: diffuse walls within %.2e of 2, the half mirror %.2e of 1.5 "
                    "(CPU: within %.2e)\n",
                    solverName(solver), diffuse, mirror, worst);
        EXPECT_LT(diffuse, 0.01) << solverName(solver);
        EXPECT_LT(mirror, 0.01) << solverName(solver);
        EXPECT_LT(worst, 1e-4) << solverName(solver);
    }
    EXPECT_EQ(context().validationErrors(), 0u);
}

// The mirror furnace over patches and elements on the device: every element of every diffuse wall
// reads 2 within 2 % (the patches' tolerance above), with the device's element sweeps and shots.
TEST(ExtendedRowsGpu, FurnaceOverElementsReadsEOverOneMinusRho) {
    const test::MirrorBox box = test::mirrorBox(6, 0.5f, 1.0f, 1.0f, {0});
    for (Solver solver : {Solver::jacobi, Solver::progressive}) {
        RadiositySettings settings;
        settings.solver = solver;
        settings.hemicube = 64;  // the element rows' closed forms take their pattern from the cells
        settings.solve.tolerance = 1e-5;
        settings.elements.subdivision.threshold = 0.1;
        const GpuRadiositySolution s = solveRadiosityGpu(context(), box.scene, box.mesh, settings, false);
        ASSERT_TRUE(s.solution.elements) << solverName(solver);
        EXPECT_STREQ(s.solveDevice, "gpu") << solverName(solver);
        const ElementSolution& e = *s.solution.elements;
        double lo = 1e9, hi = 0.0;
        for (size_t i = 0; i < e.elementRadiosity.size(); ++i) {
            if (box.mirror(e.elements.parent[i])) continue;
            lo = std::min(lo, e.elementRadiosity[i].x);
            hi = std::max(hi, e.elementRadiosity[i].x);
        }
        std::printf("mirror furnace over %zu elements, %s on the device: %.5f .. %.5f\n", e.elementRadiosity.size(),
                    solverName(solver), lo, hi);
        EXPECT_NEAR(lo, 2.0, 0.02) << solverName(solver);
        EXPECT_NEAR(hi, 2.0, 0.02) << solverName(solver);
    }
    EXPECT_EQ(context().validationErrors(), 0u);
}

// The room lit only through a mirror (mirror_lit_room: a baffle hides the light from the floor,
// the mirror shows it): most of the floor's light is the shots' specular part, given by
// reciprocity (progressive) or the rows' (Jacobi). Each patch's B on the device is the CPU's over
// the same paths; a device that lost 1 % of the specular part would read the floor 1 % dark.
TEST(ExtendedRowsGpu, ARoomLitThroughAMirrorMatchesTheCpu) {
    const Scene scene = loadScene(test::scenePath("mirror_lit_room.gltf"));
    MeshingOptions meshing;
    meshing.maxPatches = 400;
    const PatchMesh mesh = meshScene(scene, meshing);
    for (Solver solver : {Solver::progressive, Solver::jacobi}) {
        RadiositySettings settings;
        settings.solver = solver;
        settings.hemicube = 64;
        settings.solve.tolerance = 1e-5;
        const RadiositySolution cpu = solveRadiosityCpu(scene, mesh, settings);
        const GpuRadiositySolution gpu = solveRadiosityGpu(context(), scene, mesh, settings, false);
        settings.specular.maxDepth = 0;
        const RadiositySolution absorbing = solveRadiosityCpu(scene, mesh, settings);
        double mean = 0.0, meanAbsorbing = 0.0, area = 0.0;
        for (uint32_t i = 0; i < mesh.size(); ++i) {
            mean += mesh.patches[i].area * cpu.result.radiosity[i].x;
            meanAbsorbing += mesh.patches[i].area * absorbing.result.radiosity[i].x;
            area += mesh.patches[i].area;
        }
        mean /= area;
        meanAbsorbing /= area;
        double worst = 0.0;
        for (uint32_t i = 0; i < mesh.size(); ++i) {
            const double b = cpu.result.radiosity[i].x;
            if (b > 0.05 * mean) worst = std::max(worst, std::abs(gpu.solution.result.radiosity[i].x - b) / b);
        }
        std::printf("%s: %zu patches, mean B %.4g (%.4g with mirrors absorbing); device within %.2e of the CPU\n",
                    solverName(solver), mesh.size(), mean, meanAbsorbing, worst);
        EXPECT_LT(worst, 1e-4) << solverName(solver);
        EXPECT_GT(mean, 1.3 * meanAbsorbing) << "the mirror carries little of this room's light";
    }
}

// An open box (its z = 1 face removed) with a half-mirror floor under a sky of radiance 1: each patch's
// sky share counts what its hemicube sees of the sky through the mirror, and of the sky's light
// what the rows carry (HemicubeGpu::specularView, specularSky against the CPU's surfaceView and
// skyThroughSpecular). The device's B is the CPU's within 1e-4 (float sums; the sky's share is a
// third or more of a wall's light, so a device that lost its mirror part would read 10 % off).
TEST(ExtendedRowsGpu, AnOpenMirrorBoxUnderASkyMatchesTheCpu) {
    test::MirrorBox box = test::mirrorBox(6, 0.5f, 0.0f, 0.5f);  // a half mirror: it absorbs what it does not pass on
    const uint32_t k2 = box.k * box.k;
    box.mesh.patches.erase(box.mesh.patches.begin() + k2, box.mesh.patches.begin() + 2 * k2);  // face 1: z = 1
    for (Solver solver : {Solver::jacobi, Solver::progressive}) {
        RadiositySettings settings;
        settings.solver = solver;
        settings.hemicube = 64;
        settings.solve.tolerance = 1e-5;
        settings.sky.radiance = 1.0;
        std::string why;
        ASSERT_TRUE(radiosityOnDevice(box.scene, settings, &why)) << why;
        const RadiositySolution cpu = solveRadiosityCpu(box.scene, box.mesh, settings);
        const GpuRadiositySolution gpu = solveRadiosityGpu(context(), box.scene, box.mesh, settings, false);
        ASSERT_TRUE(cpu.sky.added && gpu.solution.sky.added);
        settings.specular.maxDepth = 0;
        const RadiositySolution absorbing = solveRadiosityCpu(box.scene, box.mesh, settings);
        double worst = 0.0, moved = 0.0, mirrored = 0.0, worstMirrored = 0.0;
        ASSERT_EQ(gpu.solution.mirroredShot.size(), cpu.mirroredShot.size());
        for (uint32_t i = 0; i < box.mesh.size(); ++i) {
            if (box.mirror(i)) continue;
            const double b = cpu.result.radiosity[i].x;
            worst = std::max(worst, std::abs(gpu.solution.result.radiosity[i].x - b) / b);
            moved = std::max(moved, std::abs(absorbing.result.radiosity[i].x - b) / b);
            // The sky's first shot through the mirror, which --direct pixel leaves in the indirect part.
            mirrored = std::max(mirrored, cpu.mirroredShot[i].x);
            worstMirrored = std::max(worstMirrored, std::abs(gpu.solution.mirroredShot[i].x - cpu.mirroredShot[i].x));
        }
        std::printf("%s under a sky: device within %.2e of the CPU (its first shot through the mirror %.2e of %.3f); "
                    "mirrors absorbing moves a wall by %.3f\n",
                    solverName(solver), worst, worstMirrored, mirrored, moved);
        EXPECT_LT(worst, 1e-4) << solverName(solver);
        EXPECT_GT(moved, 0.1) << solverName(solver);
        EXPECT_GT(mirrored, 0.02) << solverName(solver);  // measured 0.049
        EXPECT_LT(worstMirrored, 1e-4 * mirrored) << solverName(solver);
    }
}

// Tinting mirrors and glass (a gold mirror k_r (0.95, 0.64, 0.27); a green glass slab, tint
// (0.3, 0.9, 0.5)): each channel of the device's matrix is the CPU's channel (1e-4 of a row, L1;
// measured 1.5e-7; the red and blue rows differ by 0.05 to 0.3 of a row), and the matrix solvers'
// B is the CPU's in every channel (Jacobi sweeping all three on the device), as progressive
// refinement's on the device is (its factors in three planes, the direct part shared).
TEST(ExtendedRowsGpu, TintingMirrorsAndGlassGiveEachChannelItsRows) {
    for (bool glass : {false, true}) {
        test::MirrorBox box = test::mirrorBox(6, 0.5f, 1.0f, glass ? glm::vec3(1.0f) : glm::vec3(0.95f, 0.64f, 0.27f),
                                              glass ? std::vector<uint32_t>{} : std::vector<uint32_t>{0});
        if (glass) {
            GltfMaterialFactors green = test::clearGlass();
            green.baseColorFactor = glm::vec4(0.3f, 0.9f, 0.5f, 1.0f);
            box.scene.materials.push_back(mapMaterial(green));
            test::addSlab(box, 2);
        }
        const char* name = glass ? "green glass" : "gold mirror";
        const auto paths = makeSpecularPaths(box.scene, box.mesh, {});
        ASSERT_TRUE(paths && paths->chromatic()) << name;
        HemicubeSettings h;
        h.resolution = 64;
        const HemicubeCpu cpuHemicube(box.mesh, h, paths);
        HemicubeGpu gpuHemicube(context(), box.mesh, h, paths);
        ASSERT_EQ(gpuHemicube.channels(), 3u);
        const std::vector<float> cpu = cpuHemicube.formFactorMatrix(nullptr, 3), gpu = gpuHemicube.formFactorMatrix(3);
        const size_t n = box.mesh.size();
        ASSERT_EQ(gpu.size(), 3 * n * n);
        double worst = 0.0, apart = 0.0;
        for (size_t i = 0; i < n; ++i) {
            double redBlue = 0.0;
            for (size_t c = 0; c < 3; ++c) {
                double l1 = 0.0;
                for (size_t j = 0; j < n; ++j) l1 += std::abs(double(gpu[(c * n + i) * n + j]) - cpu[(c * n + i) * n + j]);
                worst = std::max(worst, l1);
            }
            for (size_t j = 0; j < n; ++j) redBlue += std::abs(double(cpu[i * n + j]) - cpu[(2 * n + i) * n + j]);
            apart = std::max(apart, redBlue);
        }
        std::printf("%s: each channel's rows within %.2e of the CPU's (L1); red and blue rows up to %.3f apart\n", name,
                    worst, apart);
        EXPECT_LT(worst, 1e-4) << name;
        EXPECT_GT(apart, 0.02) << name;  // measured 0.296 (gold), 0.047 (green glass)
        for (Solver solver : {Solver::jacobi, Solver::gaussSeidel, Solver::direct, Solver::progressive}) {
            RadiositySettings settings;
            settings.solver = solver;
            settings.hemicube = 32;
            settings.solve.tolerance = 1e-6;
            std::string why;
            ASSERT_TRUE(radiosityOnDevice(box.scene, settings, &why)) << why;
            const RadiositySolution c = solveRadiosityCpu(box.scene, box.mesh, settings);
            const GpuRadiositySolution g = solveRadiosityGpu(context(), box.scene, box.mesh, settings, false);
            double err = 0.0;
            for (size_t i = 0; i < n; ++i)
                for (int k = 0; k < 3; ++k)
                    if (c.result.radiosity[i][k] > 0.0)
                        err = std::max(err, std::abs(g.solution.result.radiosity[i][k] - c.result.radiosity[i][k]) /
                                                c.result.radiosity[i][k]);
            std::printf("%s, %s: B within %.2e of the CPU in every channel\n", name, solverName(solver), err);
            EXPECT_LT(err, 1e-4) << name << ", " << solverName(solver);
            const bool onDevice = solver == Solver::jacobi || solver == Solver::progressive;
            EXPECT_STREQ(g.solveDevice, onDevice ? "gpu" : "cpu") << name << ", " << solverName(solver);
        }
    }
}

// Patches and elements through a mirror (mirror_lit_room, split where the light's image falls):
// the device's hemicubes over the elements continue their mirror cells as the CPU's do, and the
// gathering solvers' and progressive refinement's element radiosity is the CPU's (same splits,
// each element within 1e-4 of its own B); a gold mirror's three channels likewise. The shots take
// every shooter's whole factors from the cache, or (a cache of one byte) each its own from the
// hemicube it draws.
TEST(ExtendedRowsGpu, ElementsThroughAMirrorMatchTheCpu) {
    const Scene room = loadScene(test::scenePath("mirror_lit_room.gltf"));
    MeshingOptions meshing;
    meshing.maxPatches = 150;
    const PatchMesh roomMesh = meshScene(room, meshing);
    // A gold mirror box lit by the face opposite the mirror alone: the side walls' light varies.
    test::MirrorBox gold = test::mirrorBox(4, 0.6f, 0.0f, glm::vec3(0.95f, 0.64f, 0.27f));
    GltfMaterialFactors lamp;
    lamp.name = "lamp";
    lamp.baseColorFactor = glm::vec4(0.6f, 0.6f, 0.6f, 1.0f);
    lamp.emissiveFactor = glm::vec3(float(1.0 / std::numbers::pi));  // E = 1
    gold.scene.materials.push_back(mapMaterial(lamp));
    for (uint32_t p = gold.k * gold.k; p < 2 * gold.k * gold.k; ++p) gold.mesh.patches[p].material = 2;
    struct Case {
        const char* name;
        const Scene& scene;
        const PatchMesh& mesh;
        Solver solver;
        uint64_t cacheBytes = 0;  // 0: the default budget
    };
    for (const Case& c : {Case{"mirror-lit room, jacobi", room, roomMesh, Solver::jacobi},
                          Case{"mirror-lit room, gauss-seidel", room, roomMesh, Solver::gaussSeidel},
                          Case{"mirror-lit room, progressive", room, roomMesh, Solver::progressive},
                          Case{"gold mirror box, jacobi", gold.scene, gold.mesh, Solver::jacobi},
                          Case{"gold mirror box, progressive", gold.scene, gold.mesh, Solver::progressive},
                          Case{"gold mirror box, progressive, shots' own factors", gold.scene, gold.mesh,
                               Solver::progressive, 1}}) {
        RadiositySettings settings;
        settings.solver = c.solver;
        settings.hemicube = 32;
        // Shots to an unshot fraction of 1e-5 (both devices add the same ambient term for the rest).
        settings.solve.tolerance = c.solver == Solver::progressive ? 1e-5 : 1e-6;
        settings.elements.subdivision.threshold = 0.1;
        settings.matrixBudgetBytes = c.cacheBytes;
        std::string why;
        ASSERT_TRUE(radiosityOnDevice(c.scene, settings, &why)) << why;
        const RadiositySolution cpu = solveRadiosityCpu(c.scene, c.mesh, settings);
        const GpuRadiositySolution gpu = solveRadiosityGpu(context(), c.scene, c.mesh, settings, false);
        ASSERT_TRUE(cpu.elements && gpu.solution.elements) << c.name;
        const auto& a = cpu.elements->elementRadiosity;
        const auto& b = gpu.solution.elements->elementRadiosity;
        if (a.size() != b.size()) {  // the other cases still run
            ADD_FAILURE() << c.name << ": the splits differ (" << a.size() << " and " << b.size() << " elements)";
            continue;
        }
        double worst = 0.0, mean = 0.0;
        for (const auto& v : a) mean += v.x + v.y + v.z;
        mean /= 3.0 * double(a.size());
        for (size_t e = 0; e < a.size(); ++e)
            for (int k = 0; k < 3; ++k)
                if (a[e][k] > 0.01 * mean) worst = std::max(worst, std::abs(b[e][k] - a[e][k]) / a[e][k]);
        std::printf("%s: %zu elements on %zu patches, each within %.2e of the CPU\n", c.name, a.size(), c.mesh.size(),
                    worst);
        EXPECT_GT(a.size(), c.mesh.size()) << c.name << ": nothing was split";
        EXPECT_LT(worst, 1e-4) << c.name;
        EXPECT_STREQ(gpu.solveDevice, c.solver == Solver::gaussSeidel ? "cpu" : "gpu") << c.name;
    }
    EXPECT_EQ(context().validationErrors(), 0u);
}

// Two smooth, partly metallic plates 2 cm apart (a hostile CAD part: sheet metal, polished), each
// emitting 1: a surface that is a mirror and diffuse keeps its cells and passes light on, so the
// plates deposit the same cells again and again, and extended rows sum well above 1.
// extendedRowBound bounds them (the CPU's rows stay below it). In the device's 32-bit fixed point
// of 2^-31 such rows wrap (an entry of 3 reads 1); the device takes rowFixedBits of the bound (29
// here) and its rows, and every solver's B, are the CPU's.
TEST(ExtendedRowsGpu, RowsThatPassTwoTakeACoarserFixedPoint) {
    for (const float metallic : {0.85f, 0.45f}) {
        const test::MirrorBox plates = test::facingPlates(2, 0.02f, metallic);
        SpecularPathOptions options;
        options.maxDepth = 64;
        const double bound = extendedRowBound(plates.scene, options);
        const auto paths = makeSpecularPaths(plates.scene, plates.mesh, options);
        HemicubeSettings settings;
        settings.resolution = 32;
        const std::vector<float> cpu = HemicubeCpu(plates.mesh, settings, paths).formFactorMatrix();
        const size_t n = plates.mesh.size();
        double maxSum = 0.0, maxEntry = 0.0;
        for (size_t i = 0; i < n; ++i) {
            double sum = 0.0;
            for (size_t j = 0; j < n; ++j) sum += cpu[i * n + j], maxEntry = std::max(maxEntry, double(cpu[i * n + j]));
            maxSum = std::max(maxSum, sum);
        }
        const uint32_t bits = HemicubeGpu(context(), plates.mesh, settings, paths).fixedBits();
        const RowAgreement a = compareRows(plates.scene, plates.mesh, 32, options);
        std::printf("metallic %.2f: rows sum to %.3f on the CPU (entries up to %.3f), bound %.3f, %u fraction bits; "
                    "the device's rows within %.2e (L1) of the CPU's\n",
                    metallic, maxSum, maxEntry, bound, bits, a.worstRow);
        EXPECT_LE(maxSum, bound * (1.0 + 1e-5)) << metallic;
        EXPECT_EQ(bits, rowFixedBits(bound)) << metallic;
        if (metallic > 0.5f) {
            EXPECT_GT(maxEntry, 2.0) << "an entry must pass 2 for the unit to matter";
            EXPECT_LT(bits, 31u);
        } else {
            EXPECT_EQ(bits, 31u);
        }
        EXPECT_LT(a.worstRow, 1e-4 * maxSum) << metallic;
        for (Solver solver : {Solver::jacobi, Solver::gaussSeidel, Solver::progressive}) {
            RadiositySettings radiosity;
            radiosity.solver = solver;
            radiosity.hemicube = 32;
            radiosity.specular = options;
            radiosity.solve.tolerance = 1e-5;
            radiosity.solve.maxIterations = 20000;  // the plates pass light back and forth: many shots
            std::string why;
            ASSERT_TRUE(radiosityOnDevice(plates.scene, radiosity, &why)) << why;
            const GpuRadiositySolution g = solveRadiosityGpu(context(), plates.scene, plates.mesh, radiosity, false);
            const RadiositySolution c = solveRadiosityCpu(plates.scene, plates.mesh, radiosity);
            double worst = 0.0;
            for (size_t i = 0; i < n; ++i)
                worst = std::max(worst, std::abs(g.solution.result.radiosity[i].x - c.result.radiosity[i].x) /
                                            c.result.radiosity[i].x);
            std::printf("  %s on the device: B within %.2e of the CPU (B %.3f)\n", solverName(solver), worst,
                        c.result.radiosity[0].x);
            EXPECT_LT(worst, 1e-4) << metallic << ", " << solverName(solver);
        }
    }
    EXPECT_EQ(context().validationErrors(), 0u);
}

// The polished half-metal plates of extended_form_factor_test.cpp (B near 50 E, 22 times the plain
// bound) at luz's defaults on the device, patches and elements: within their bound, and
// progressive refinement, stopped at its shot limit with light unshot, within 1 % of the
// converged answer through its ambient term (the device's landing fractions capped at the rows'
// bound, progressive_factors.comp; at 1 they read 0.80 of it). Elements: each patch's mean.
TEST(ExtendedRowsGpu, PolishedPlatesAtTheDefaultsStayWithinTheirBound) {
    const test::MirrorBox plates = test::polishedPlates();
    test::forPolishedPlatesCases(plates, [&](RadiositySettings settings, const RadiositySolution& exact) {
        for (Solver solver : {Solver::jacobi, Solver::progressive}) {
            SCOPED_TRACE(solverName(solver));
            settings.solver = solver;
            const GpuRadiositySolution g = solveRadiosityGpu(context(), plates.scene, plates.mesh, settings, false);
            EXPECT_STREQ(g.solveDevice, "gpu");
            EXPECT_LT(test::polishedPlatesDeviation(plates, g.solution, exact), 0.01);
        }
    });
    EXPECT_EQ(context().validationErrors(), 0u);
}

// The polished plates (lossless but at their edges) closer and closer: at 1 mm they trap nearly
// all their light, and B reaches their bound E / (1 - rho_max S) (S the rows' bound) within 0.5 %
// (a row 1 % short would halve it: rho S 0.9917 -> 0.982), CPU and device alike; 1 um apart or
// coincident, nothing is seen between them (the hemicube's near plane, as for parts in contact)
// and B is E. Every solve within the bound, no validation message.
TEST(ExtendedRowsGpu, PolishedPlatesInNearContactReachTheirBoundOnBothDevices) {
    for (const float gap : {1e-3f, 1e-6f, 0.0f}) {
        SCOPED_TRACE(gap);
        const test::MirrorBox plates = test::facingPlates(2, gap, 0.45f);
        RadiositySettings settings = test::polishedPlatesSettings(0.0);
        for (Solver solver : {Solver::jacobi, Solver::progressive}) {
            SCOPED_TRACE(solverName(solver));
            settings.solver = solver;
            const RadiositySolution c = solveRadiosityCpu(plates.scene, plates.mesh, settings);
            const GpuRadiositySolution g = solveRadiosityGpu(context(), plates.scene, plates.mesh, settings, false);
            EXPECT_STREQ(g.solveDevice, "gpu");
            double maxC = 0.0, worst = 0.0;
            for (size_t i = 0; i < plates.mesh.size(); ++i) {
                maxC = std::max(maxC, c.result.radiosity[i].x);
                worst = std::max(worst, std::abs(g.solution.result.radiosity[i].x / c.result.radiosity[i].x - 1.0));
            }
            std::printf("plates %g m apart, %s: max B %.4f (bound %.4f), the device within %.2e\n", double(gap),
                        solverName(solver), maxC, c.bound.limit, worst);
            EXPECT_LT(worst, 1e-4);
            EXPECT_FALSE(findBoundViolation(c.result.radiosity, c.bound, c.result.errorBound).has_value());
            EXPECT_FALSE(findBoundViolation(g.solution.result.radiosity, g.solution.bound, g.solution.result.errorBound)
                             .has_value());
            if (gap > 1e-4f) EXPECT_GT(maxC, 0.995 * c.bound.limit);
            else EXPECT_NEAR(maxC, 1.0, 1e-6);
            // Jacobi's B (error bound 1e-3) keeps the bound itself, not only its tolerance, which
            // near rho S = 1 allows 2.5 times it: a rows' bound one level short reads 54 here.
            if (solver == Solver::jacobi) EXPECT_LT(maxC, c.bound.limit * (1.0 + 2e-3));
        }
    }
    EXPECT_EQ(context().validationErrors(), 0u);
}

// What the device does not do goes to the CPU, and says why: never the old rows. Every solver,
// grey or tinting, patches or elements, at every --max-depth, is on the device; the raster
// hemicube is not.
TEST(ExtendedRowsGpu, ScenesTheDeviceCannotSolveAreSentToTheCpu) {
    const test::MirrorBox grey = test::mirrorBox(2, 0.5f, 1.0f, 1.0f);
    const test::MirrorBox gold = test::mirrorBox(2, 0.5f, 1.0f, glm::vec3(0.95f, 0.64f, 0.27f));
    std::string why;
    for (Solver solver : {Solver::jacobi, Solver::gaussSeidel, Solver::direct, Solver::progressive})
        for (double threshold : {0.0, 0.1}) {
            RadiositySettings settings;
            settings.solver = solver;
            settings.elements.subdivision.threshold = threshold;
            EXPECT_TRUE(radiosityOnDevice(grey.scene, settings, &why)) << why;
            EXPECT_TRUE(radiosityOnDevice(gold.scene, settings, &why)) << why;
            settings.specular.maxDepth = kMaxSpecularDepth;
            EXPECT_TRUE(radiosityOnDevice(grey.scene, settings, &why)) << why;
            settings.hemicubeRaster = HemicubeRaster::raster;
            EXPECT_FALSE(radiosityOnDevice(gold.scene, settings, &why));
            EXPECT_NE(why.find("--hemicube-raster raster"), std::string::npos) << why;
            settings.specular.maxDepth = 0;  // mirrors absorb: the plain rows are the answer asked for
            EXPECT_TRUE(radiosityOnDevice(grey.scene, settings, &why));
        }
}

// Progressive refinement over patches whose rows do not fit the device cache (a cache of one
// byte): each shot draws its hemicube, makes its whole factors from that row (progressive_factors.comp,
// kFactorShotRow) and distributes them; B is the CPU's within 1e-4 in every channel, for the
// room lit through a mirror and a gold mirror box, as the cached path's.
TEST(ExtendedRowsGpu, ShotsBeyondTheCacheMakeTheirOwnFactors) {
    const Scene room = loadScene(test::scenePath("mirror_lit_room.gltf"));
    MeshingOptions meshing;
    meshing.maxPatches = 150;
    const PatchMesh roomMesh = meshScene(room, meshing);
    const test::MirrorBox gold = test::mirrorBox(4, 0.6f, 1.0f, glm::vec3(0.95f, 0.64f, 0.27f));
    struct Case {
        const char* name;
        const Scene& scene;
        const PatchMesh& mesh;
    };
    for (const Case& c : {Case{"mirror-lit room", room, roomMesh}, Case{"gold mirror box", gold.scene, gold.mesh}}) {
        RadiositySettings settings;
        settings.solver = Solver::progressive;
        settings.hemicube = 32;
        settings.solve.tolerance = 1e-5;
        const RadiositySolution cpu = solveRadiosityCpu(c.scene, c.mesh, settings);
        const RadiosityProblem problem = radiosityProblem(c.scene, c.mesh, directLightOptions(settings), nullptr);
        std::vector<uint32_t> all(c.mesh.size());
        for (uint32_t p = 0; p < all.size(); ++p) all[p] = p;
        double mean = 0.0;
        for (const auto& b : cpu.result.radiosity) mean += (b.x + b.y + b.z) / 3.0;
        mean /= double(cpu.result.radiosity.size());
        for (const bool cached : {true, false}) {
            HemicubeSettings hemicubeSettings;
            hemicubeSettings.resolution = settings.hemicube;
            HemicubeGpu hemicube(context(), c.mesh, hemicubeSettings, makeSpecularPaths(c.scene, c.mesh, settings.specular));
            const RowSource rows = hemicube.shooterRowSource(cached ? kShooterCacheBytes : 1);
            if (cached) ASSERT_TRUE(hemicube.fillShooterCache(all));
            else ASSERT_EQ(hemicube.cachedRows(), nullptr);
            bool batched = !cached;
            ProgressiveGpuOptions gpu;
            gpu.batched = &batched;
            const SolveResult g = solveProgressiveGpu(context(), c.mesh, problem, rows, settings.solve, gpu);
            EXPECT_EQ(batched, cached) << c.name;
            double err = 0.0;
            for (size_t i = 0; i < c.mesh.size(); ++i)
                for (int k = 0; k < 3; ++k)
                    if (cpu.result.radiosity[i][k] > 0.01 * mean)
                        err = std::max(err, std::abs(g.radiosity[i][k] - cpu.result.radiosity[i][k]) /
                                                cpu.result.radiosity[i][k]);
            std::printf("%s, %s: %u shots, B within %.2e of the CPU in every channel\n", c.name,
                        cached ? "cached factors" : "each shot's own factors", g.iterations, err);
            EXPECT_LT(err, 1e-4) << c.name << (cached ? ", cached" : ", per shot");
        }
    }
    EXPECT_EQ(context().validationErrors(), 0u);
}

}  // namespace
}  // namespace luz
