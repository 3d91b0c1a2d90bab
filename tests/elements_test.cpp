// Patches and elements (Cohen, Greenberg, Immel & Brock 1986) and adaptive subdivision
// (radiosity/elements/elements.h, element_solver.h, subdivision.h, element_display.h) against physics:
// furnaces, area means, energy kept through a split, elements gathering at an analytic shadow
// boundary, and a Gouraud mesh without cracks at the T-junctions the splits leave.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "radiosity/form_factors/analytic_form_factor.h"
#include "radiosity/elements/element_display.h"
#include "radiosity/mesh/mesher.h"
#include "radiosity/mesh/patch_textures.h"
#include "radiosity/solve/radiosity_cpu.h"
#include "scene/gltf_loader.h"
#include "support/element_support.h"
#include "support/gltf_writer.h"
#include "support/test_support.h"

namespace luz {
namespace {

using test::elementMean;
using test::elementSettings;

// Furnace (every face emits L_e = 1 and reflects rho = 0.9, closed): B = pi / (1 - rho) on every
// patch and every element. A threshold of 1e-9 splits wherever the solution is not exactly flat,
// that is almost everywhere (hemicube noise), two levels deep. Tolerance 0.5 %, the solver
// tests' furnace tolerance (hemicube row sums; the unshot fraction 1e-5 is covered by the ambient).
// Children re-gather from every shooter here: with the default partial re-gather (the shooters of
// half the power) a furnace is the worst case, since the variation the other shooters would
// cancel is left in (measured: 0.75 % at one element of 216).
TEST(Elements, FurnaceGivesEOverOneMinusRhoOnPatchesAndElements) {
    const Scene scene = loadScene(test::scenePath("furnace_90.gltf"));
    MeshingOptions meshing;
    meshing.maxPatches = 60;
    const PatchMesh mesh = meshScene(scene, meshing);
    RadiositySettings s = elementSettings(1e-9, 2, 32);
    s.solve.tolerance = 1e-5;
    s.solve.maxIterations = 1000000;
    s.elements.regatherCover = 1.0;
    s.elements.maxRegatherShooters = 1000;
    const RadiositySolution r = solveRadiosityCpu(scene, mesh, s);
    ASSERT_TRUE(r.elements);
    const ElementSolution& e = *r.elements;
    EXPECT_TRUE(r.result.converged) << r.result.message;
    EXPECT_GT(e.elements.size(), 4 * mesh.size()) << "the splits did not happen";
    const double expected = std::numbers::pi / (1.0 - 0.9);
    for (size_t p = 0; p < mesh.size(); ++p)
        for (int c = 0; c < 3; ++c) ASSERT_NEAR(r.result.radiosity[p][c], expected, 0.005 * expected) << "patch " << p;
    for (size_t i = 0; i < e.elements.size(); ++i)
        for (int c = 0; c < 3; ++c) ASSERT_NEAR(e.elementRadiosity[i][c], expected, 0.005 * expected) << "element " << i;
}

// A patch's radiosity is the area-weighted mean of its elements' (to rounding: 1e-12 relative).
TEST(Elements, PatchRadiosityIsTheAreaMeanOfItsElements) {
    const Scene scene = loadScene(test::scenePath("cornell_box.gltf"));
    MeshingOptions meshing;
    meshing.maxPatches = 100;
    const PatchMesh mesh = meshScene(scene, meshing);
    const RadiositySolution r = solveRadiosityCpu(scene, mesh, elementSettings(0.05, 2, 32));
    ASSERT_TRUE(r.elements);
    EXPECT_GT(r.elements->elements.size(), mesh.size());
    for (uint32_t p = 0; p < mesh.size(); ++p) {
        const glm::dvec3 mean = elementMean(*r.elements, p);
        for (int c = 0; c < 3; ++c)
            ASSERT_NEAR(mean[c], r.result.radiosity[p][c], 1e-12 * std::max(1.0, mean[c])) << "patch " << p;
    }
}

// The open scene of the shadow tests: a 2 m floor (rho 0.5), a 0.4 m square occluder 0.5 m above
// it (one-sided, facing the light: its back absorbs), a 0.1 m square light 1 m up facing down.
// The penumbra on the floor is analytic: the ray from floor point x through the occluder's edge
// at 0.3 reaches the light's plane at x_l = 0.6 - x, so points with 0.05 < x < 0.15 see part of
// the light (and the same at 0.85 .. 0.95, and in z); inside 0.15 .. 0.85 none, outside all.
Scene shadowScene() {
    const auto dir = test::scratchDir("ElementsShadow");
    test::GltfMesh light = test::quadY(0.45f, 0.45f, 0.55f, 0.55f, 1.0f, false, glm::vec3(0.0f));
    light.emissive = glm::vec3(1.0f);
    const std::vector<test::GltfMesh> meshes = {test::quadY(-0.5f, -0.5f, 1.5f, 1.5f, 0.0f, true, glm::vec3(0.5f)),
                                                test::quadY(0.3f, 0.3f, 0.7f, 0.7f, 0.5f, true, glm::vec3(0.5f)), light};
    test::GltfCamera camera;
    camera.eye = {0.5f, 2.0f, 2.5f};
    camera.target = {0.5f, 0.0f, 0.5f};
    test::writeFile(dir / "shadow.gltf", test::gltfScene(meshes, camera));
    return loadScene(dir / "shadow.gltf");
}

// Distance from floor point (x, z) to the penumbra ring: the square annulus between the squares
// of half-size 0.35 and 0.45 about (0.5, 0.5) (Chebyshev distance, as the squares are).
double penumbraDistance(double x, double z) {
    const double r = std::max(std::abs(x - 0.5), std::abs(z - 0.5));
    return r < 0.35 ? 0.35 - r : r > 0.45 ? r - 0.45 : 0.0;
}

struct ShadowRun {
    Scene scene;
    PatchMesh mesh;
    RadiositySolution solution;
};

const ShadowRun& shadowRun() {
    static const ShadowRun run = [] {
        ShadowRun r;
        r.scene = shadowScene();
        MeshingOptions meshing;
        meshing.patchSize = 0.2f;
        r.mesh = meshScene(r.scene, meshing);
        RadiositySettings s = elementSettings(0.05, 3, 64);
        r.solution = solveRadiosityCpu(r.scene, r.mesh, s);
        return r;
    }();
    return run;
}

// Elements gather at the shadow boundary: per unit area, at least 4x as many floor elements
// within 0.05 m of the penumbra ring as farther from it. (Uniform elements would give 1x; the
// light is 100 x 100 mm, so the penumbra is 0.1 m wide and the ring covers a fifth of the floor.)
TEST(Elements, SubdivisionConcentratesElementsAtTheShadowEdge) {
    const ShadowRun& r = shadowRun();
    ASSERT_TRUE(r.solution.elements);
    const ElementMesh& e = r.solution.elements->elements;
    double nearArea = 0.0, farArea = 0.0;
    size_t nearCount = 0, farCount = 0;
    for (const Patch& p : e.mesh.patches) {
        if (!(p.normal.y > 0.99f && std::abs(p.centre.y) < 1e-4f)) continue;  // the floor
        const bool near = penumbraDistance(p.centre.x, p.centre.z) < 0.05;
        (near ? nearArea : farArea) += p.area;
        ++(near ? nearCount : farCount);
    }
    ASSERT_GT(nearArea, 0.0);
    ASSERT_GT(farArea, 0.0);
    const double nearDensity = double(nearCount) / nearArea, farDensity = double(farCount) / farArea;
    EXPECT_GT(nearDensity, 4.0 * farDensity) << nearCount << " elements near the ring, " << farCount << " far";
    EXPECT_GT(r.solution.elements->passes, 0u);
}

// No cracks: every hanging vertex's colour is the interpolation along the big edge (1e-12
// relative), and the mesh drawn has no T-junction at all: no vertex lies inside any drawn edge
// of its surface (within 1e-6 of the edge's length), and it covers the elements' area (1e-5).
TEST(Elements, GouraudMeshHasNoCracksAtTJunctions) {
    const ShadowRun& r = shadowRun();
    const ElementMesh& e = r.solution.elements->elements;
    const std::vector<ElementMesh::Midpoint> hanging = hangingVertices(e);
    ASSERT_GT(hanging.size(), 0u) << "the test needs T-junctions";
    const auto b = elementVertexRadiosity(e, r.solution.elements->elementRadiosity);
    for (const auto& m : hanging)
        for (int c = 0; c < 3; ++c) {
            const double along = 0.5 * (b[m.a][c] + b[m.b][c]);
            ASSERT_NEAR(b[m.m][c], along, 1e-12 * std::max(1.0, along));
        }

    const PatchMesh display = elementDisplay(e, r.solution.elements->elementRadiosity).mesh;
    const std::vector<uint32_t> tri = display.triangleIndices();
    double drawn = 0.0, elements = 0.0;
    for (const Patch& p : e.mesh.patches) elements += p.area;
    for (size_t t = 0; t < tri.size(); t += 3) {
        const glm::dvec3 a(display.vertices[tri[t]]), bb(display.vertices[tri[t + 1]]), c(display.vertices[tri[t + 2]]);
        drawn += 0.5 * glm::length(glm::cross(bb - a, c - a));
    }
    EXPECT_NEAR(drawn, elements, 1e-5 * elements);
    // Vertices used by the drawn triangles, per surface.
    std::vector<std::vector<uint32_t>> bySurface(display.surfaceCount);
    std::vector<uint8_t> used(display.vertices.size(), 0);
    for (uint32_t v : tri) used[v] = 1;
    for (uint32_t v = 0; v < display.vertices.size(); ++v)
        if (used[v]) bySurface[display.vertexSurface[v]].push_back(v);
    size_t tJunctions = 0;
    for (size_t t = 0; t < tri.size(); t += 3)
        for (int k = 0; k < 3; ++k) {
            const uint32_t u = tri[t + k], w = tri[t + (k + 1) % 3];
            const glm::dvec3 a(display.vertices[u]), d = glm::dvec3(display.vertices[w]) - a;
            const double len2 = glm::dot(d, d);
            for (uint32_t v : bySurface[display.vertexSurface[u]]) {
                if (v == u || v == w) continue;
                const glm::dvec3 q = glm::dvec3(display.vertices[v]) - a;
                const double s = glm::dot(q, d) / len2;
                if (s <= 1e-6 || s >= 1.0 - 1e-6) continue;
                if (glm::length(q - s * d) < 1e-6 * std::sqrt(len2)) {
                    if (tJunctions < 5) ADD_FAILURE() << "vertex " << v << " lies inside drawn edge " << u << "-" << w;
                    ++tJunctions;
                }
            }
        }
    EXPECT_EQ(tJunctions, 0u);
}

// Without re-gathering (regatherCover 0: no main shooters) a split only shares out: the children
// share what their element received (area-weighted mean unchanged), so patch radiosities, and the
// light they send on, are those of the solution before the split. With the shooting already
// converged (unshot fraction below the tolerance and no emission on the split elements), one
// more pass changes no patch by more than 1e-9 relative.
TEST(Elements, SplittingWithoutRegatherKeepsPatchRadiosity) {
    const Scene scene = loadScene(test::scenePath("cornell_box.gltf"));
    MeshingOptions meshing;
    meshing.maxPatches = 100;
    const PatchMesh mesh = meshScene(scene, meshing);
    RadiositySettings before = elementSettings(0.05, 1, 32);
    before.elements.maxPasses = 0;
    before.elements.regatherCover = 0.0;
    RadiositySettings after = before;
    after.elements.maxPasses = 1;
    const RadiositySolution a = solveRadiosityCpu(scene, mesh, before), b = solveRadiosityCpu(scene, mesh, after);
    ASSERT_GT(b.elements->elements.size(), a.elements->elements.size());
    EXPECT_EQ(a.result.iterations, b.result.iterations) << "no shot after the split";
    for (size_t p = 0; p < mesh.size(); ++p)
        for (int c = 0; c < 3; ++c)
            ASSERT_NEAR(a.result.radiosity[p][c], b.result.radiosity[p][c], 1e-9 * std::max(1.0, a.result.radiosity[p][c]));
}

// Closed-form direct light at floor point (x, z) of shadowScene(): B = rho pi L_e F, F the factor
// to the part of the light the occluder leaves visible. From the floor point, the occluder
// [0.3, 0.7]^2 at y = 0.5 projects onto the light's plane y = 1 as [0.6 - x, 1.4 - x] x
// [0.6 - z, 1.4 - z]; the visible part is the light minus that rectangle.
double shadowSceneFloorB(double x, double z) {
    const glm::dvec3 p(x, 0.0, z), up(0.0, 1.0, 0.0);
    auto rect = [&](double x0, double x1, double z0, double z1) {
        if (!(x1 > x0 && z1 > z0)) return 0.0;
        const std::array<glm::dvec3, 4> q = {glm::dvec3(x0, 1.0, z0), glm::dvec3(x1, 1.0, z0), glm::dvec3(x1, 1.0, z1),
                                             glm::dvec3(x0, 1.0, z1)};
        return pointToPolygonFormFactor(p, up, q);
    };
    const double light = rect(0.45, 0.55, 0.45, 0.55);
    const double hidden = rect(std::max(0.45, 0.6 - x), std::min(0.55, 1.4 - x), std::max(0.45, 0.6 - z), std::min(0.55, 1.4 - z));
    return 0.5 * std::numbers::pi * (light - hidden);
}

// RMS over floor elements within 0.05 m of the penumbra ring (where the splits went) of their B
// against the closed-form direct light at their centres, as a fraction of the floor's brightest.
double penumbraError(const ElementSolution& e, size_t* count) {
    double peak = 0.0, squared = 0.0;
    *count = 0;
    for (size_t i = 0; i < e.elements.size(); ++i) {
        const Patch& p = e.elements.mesh.patches[i];
        if (!(p.normal.y > 0.99f && std::abs(p.centre.y) < 1e-4f)) continue;  // the floor
        const double expected = shadowSceneFloorB(p.centre.x, p.centre.z);
        peak = std::max(peak, expected);
        if (penumbraDistance(p.centre.x, p.centre.z) >= 0.05) continue;
        const double d = e.elementRadiosity[i].g - expected;
        squared += d * d;
        ++*count;
    }
    return *count ? std::sqrt(squared / double(*count)) / peak : 1.0;
}

// The children re-gather the light by shadow rays to its area (ray_factors.h), so the penumbra
// comes out as the area light casts it, not as the hard shadow of the light's centre that its
// hemicube sees: penumbraError under 3 % with 64 rays per element and under 7 % with the
// default 16 (the floor sees only the light: the occluder's back absorbs; the element's mean
// against its centre's value, the ambient term and the rays' noise make up the rest; measured
// 1.7 % and 5.0 %).
TEST(Elements, PenumbraMatchesTheAreaLightsClosedForm) {
    const ShadowRun& r = shadowRun();
    ASSERT_TRUE(r.solution.elements);
    size_t count = 0;
    EXPECT_LT(penumbraError(*r.solution.elements, &count), 0.07);
    EXPECT_GT(count, 100u);
    RadiositySettings s = elementSettings(0.05, 3, 64);
    s.elements.regatherSamples = 64;
    const RadiositySolution fine = solveRadiosityCpu(r.scene, r.mesh, s);
    EXPECT_LT(penumbraError(*fine.elements, &count), 0.03);
    EXPECT_GT(count, 100u);
}

// Without subdivision the elements are the patches, and the element solver is the patch solver:
// the same shots give the same B (1e-9 relative) as solveProgressive with rows made as shots need
// them (a budget just below the matrix): the element rows take no column bound (shot_balance.h).
TEST(Elements, OneElementPerPatchIsTheUniformSolve) {
    const Scene scene = loadScene(test::scenePath("cornell_box.gltf"));
    MeshingOptions meshing;
    meshing.maxPatches = 100;
    const PatchMesh mesh = meshScene(scene, meshing);
    RadiositySettings uniform;
    uniform.hemicube = 32;
    uniform.matrixBudgetBytes = 4 * mesh.size() * mesh.size() - 4;
    RadiositySettings elements = elementSettings(0.05, 1, 32);
    elements.elements.maxPasses = 0;
    const RadiositySolution a = solveRadiosityCpu(scene, mesh, uniform), b = solveRadiosityCpu(scene, mesh, elements);
    EXPECT_EQ(a.result.iterations, b.result.iterations);
    for (size_t p = 0; p < mesh.size(); ++p)
        for (int c = 0; c < 3; ++c)
            ASSERT_NEAR(a.result.radiosity[p][c], b.result.radiosity[p][c], 1e-9 * std::max(1.0, a.result.radiosity[p][c]));
}

// Textured patches stay textured as elements (tests/data/wild/checker_floor.gltf: a 1 m floor
// with an 8 x 8 checker, light 1.0 and dark sRGB 64, factor 0.8). At a 0.25 m patch each floor
// patch covers 2 x 2 checks and reflects their mean; split once, each child covers one check and,
// with its own texture mean (texturePatches over the elements, as the solver does after a split),
// reflects that check's value (1e-5). The drawn mesh keeps texture coordinates per drawn polygon.
TEST(Elements, TexturedPatchesStayTexturedAsElements) {
    const Scene scene = loadScene(test::dataPath("wild/checker_floor.gltf"));
    MeshingOptions meshing;
    meshing.patchSize = 0.25f;
    const PatchMesh mesh = meshScene(scene, meshing);
    ASSERT_FALSE(mesh.texturing.empty());
    ElementMesh e = makeElements(mesh);
    splitElements(e, std::vector<uint8_t>(e.size(), 1));
    ASSERT_EQ(e.mesh.texturing.reflectance.size(), e.size());
    ASSERT_EQ(e.mesh.texturing.baseUv.size(), e.mesh.polygons().size());
    texturePatches(scene, e.mesh);
    const float light = 1.0f, dark = float(std::pow((64.0 / 255.0 + 0.055) / 1.055, 2.4));
    size_t floor = 0;
    for (size_t i = 0; i < e.size(); ++i) {
        const Patch& p = e.mesh.patches[i];
        if (std::abs(p.centre.y) > 1e-6f) continue;
        ++floor;
        ASSERT_TRUE(e.mesh.texturing.textured[i]);
        const int u = int(std::floor((p.centre.x + 0.5f) * 8.0f)), v = int(std::floor((p.centre.z + 0.5f) * 8.0f));
        EXPECT_NEAR(e.mesh.texturing.reflectance[i].r, 0.8f * ((u + v) % 2 == 0 ? light : dark), 1e-5f) << i;
    }
    EXPECT_EQ(floor, 64u);
    // Split some elements again (T-junctions): the drawn fans carry texture coordinates too.
    std::vector<uint8_t> some(e.size(), 0);
    for (size_t i = 0; i < e.size(); i += 3) some[i] = 1;
    splitElements(e, some);
    const ElementDisplay d = elementDisplay(e, std::vector<glm::dvec3>(e.size(), glm::dvec3(1.0)));
    EXPECT_GT(d.mesh.polygons().size(), e.mesh.polygons().size());
    EXPECT_EQ(d.mesh.texturing.baseUv.size(), d.mesh.polygons().size());
    EXPECT_EQ(d.mesh.texturing.reflectance.size(), d.mesh.size());
}

}  // namespace
}  // namespace luz
