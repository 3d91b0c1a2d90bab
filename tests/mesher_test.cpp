// Meshing: patch size bounds, area kept, conforming (crack-free) grids, patch budgets, degenerate
// triangles dropped and counted.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "radiosity/mesh/mesher.h"
#include "scene/gltf_loader.h"
#include "support/scene_area.h"
#include "support/test_support.h"

namespace luz {
namespace {

TEST(Mesher, PatchesAreNoLargerThanThePatchSize) {
    const Scene scene = loadScene(test::scenePath("cornell_box.gltf"));
    for (bool contacts : {false, true}) {
        MeshingOptions o;
        o.patchSize = 0.05f;
        o.resolveContacts = contacts;
        const PatchMesh mesh = meshScene(scene, o);
        ASSERT_GT(mesh.size(), 100u);
        // Grid cells' edges are at most the size; a piece cut from a cell at a contact
        // (radiosity/mesh/contacts.h) lies inside it, so its edges are at most the cell's diagonal.
        const float bound = 0.05f * (contacts ? std::sqrt(2.0f) : 1.0f) * (1.0f + 1e-5f);  // float rounding only
        for (const auto& p : mesh.patches)
            for (uint32_t k = 0; k < p.cornerCount; ++k) {
                const float edge = glm::length(mesh.vertices[p.corners[k]] - mesh.vertices[p.corners[(k + 1) % p.cornerCount]]);
                ASSERT_LE(edge, bound);
            }
    }
}

TEST(Mesher, KeepsTheAreaAndOrientation) {
    const Scene scene = loadScene(test::scenePath("cornell_box.gltf"));
    MeshingOptions o;
    o.maxPatches = 2000;
    const PatchMesh mesh = meshScene(scene, o);
    double area = 0.0;
    for (const auto& p : mesh.patches) {
        area += p.area;
        EXPECT_NEAR(glm::length(p.normal), 1.0f, 1e-5f);
    }
    // The Cornell quads are slightly non-planar, so bilinear patches differ from the input
    // triangles' area by well under 0.1 %. The floor under the blocks is culled as hidden
    // (radiosity/mesh/contacts.h): it is counted apart.
    EXPECT_GT(mesh.contacts.hiddenArea, 0.0);
    EXPECT_NEAR(area + mesh.contacts.hiddenArea, test::sceneTriangleArea(scene), 1e-3 * area);
    // Floor patches face up, the light faces down.
    size_t up = 0, down = 0;
    for (const auto& p : mesh.patches) {
        if (scene.materials[p.material].emits()) down += p.normal.y < -0.999f;
        if (p.centre.y < 1e-3f) up += p.normal.y > 0.999f;
    }
    EXPECT_GT(up, 10u);
    EXPECT_GT(down, 0u);
}

// Crack-free: inside a surface every patch edge is shared by exactly two patches, and boundary
// edges (used once) lie on the surface's outline. A T-junction would leave an interior edge used
// once, so the count of once-used edges equals that of a mesh with no T-junctions: the outline.
// (The grids alone: contacts.h's cuts add holes where hidden parts are culled, and
// contacts_test checks the cut mesh for T-junctions.)
TEST(Mesher, GridsConformAcrossElements) {
    const Scene scene = loadScene(test::scenePath("cornell_box.gltf"));
    for (uint32_t budget : {100u, 700u, 3000u}) {
        MeshingOptions o;
        o.resolveContacts = false;
        o.maxPatches = budget;
        const PatchMesh mesh = meshScene(scene, o);
        std::map<std::pair<uint32_t, uint32_t>, int> uses;
        for (const auto& p : mesh.patches)
            for (uint32_t k = 0; k < p.cornerCount; ++k) {
                uint32_t a = p.corners[k], b = p.corners[(k + 1) % p.cornerCount];
                uses[{std::min(a, b), std::max(a, b)}]++;
            }
        // Every vertex used by some patch; each edge used once (outline) or twice (interior).
        double outline = 0.0;
        for (const auto& [e, n] : uses) {
            ASSERT_LE(n, 2);
            if (n == 1) outline += glm::length(mesh.vertices[e.first] - mesh.vertices[e.second]);
        }
        // The Cornell box's surfaces are quads: outline = sum of their perimeters (32 triangles
        // -> 16 quads). Computed from the input: every input edge used once in its surface.
        double perimeter = 0.0;
        for (const auto& m : scene.meshes) {
            std::map<std::pair<uint32_t, uint32_t>, int> inputUses;
            for (size_t t = 0; t + 2 < m.indices.size(); t += 3)
                for (int k = 0; k < 3; ++k) {
                    uint32_t a = m.indices[t + k], b = m.indices[t + (k + 1) % 3];
                    inputUses[{std::min(a, b), std::max(a, b)}]++;
                }
            for (const auto& [e, n] : inputUses)
                if (n == 1) perimeter += glm::length(m.positions[e.first] - m.positions[e.second]);
        }
        EXPECT_NEAR(outline, perimeter, 1e-4 * perimeter) << "budget " << budget;
    }
}

TEST(Mesher, MaxPatchesIsABudget) {
    const Scene scene = loadScene(test::scenePath("cornell_box.gltf"));
    for (uint32_t budget : {500u, 2000u, 8000u}) {
        MeshingOptions o;
        o.maxPatches = budget;
        const PatchMesh mesh = meshScene(scene, o);
        EXPECT_LE(mesh.size(), budget);
        EXPECT_GE(mesh.size(), budget * 8 / 10) << "budget " << budget;  // 'about' N
    }
}

TEST(Mesher, DropsAndCountsDegenerateTriangles) {
    Scene scene;
    scene.source = "inline";
    scene.materials.push_back(Material{});
    TriangleMesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {2, 0, 0}};
    m.indices = {0, 1, 2, 0, 1, 3, 1, 1, 2};  // one good, one collinear, one with a repeated vertex
    scene.meshes.push_back(m);
    for (auto& p : m.positions) scene.bounds.extend(p);
    MeshingOptions o;
    o.patchSize = 0.5f;
    const PatchMesh mesh = meshScene(scene, o);
    EXPECT_EQ(mesh.degenerateTrianglesDropped, 2u);
    double area = 0.0;
    for (const auto& p : mesh.patches) area += p.area;
    EXPECT_NEAR(area, 0.5, 1e-6);
    // All three edges of a triangle split alike, by the longest: ceil(1.414 / 0.5) = 3 -> 3^2 patches.
    EXPECT_EQ(mesh.size(), 9u);
}

TEST(Mesher, DoubleSidedSurfacesGetPatchesOnBothSides) {
    Scene scene;
    scene.source = "inline";
    Material twoSided;
    twoSided.doubleSided = true;
    scene.materials.push_back(twoSided);
    TriangleMesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    m.indices = {0, 1, 2, 0, 2, 3};
    scene.meshes.push_back(m);
    for (auto& p : m.positions) scene.bounds.extend(p);
    MeshingOptions o;
    o.patchSize = 0.25f;
    const PatchMesh mesh = meshScene(scene, o);
    ASSERT_EQ(mesh.size(), 32u);  // 4 x 4 quads per side
    int front = 0, back = 0;
    for (const auto& p : mesh.patches) (p.normal.z > 0 ? front : back)++;
    EXPECT_EQ(front, 16);
    EXPECT_EQ(back, 16);
    EXPECT_EQ(mesh.surfaceCount, 2u);
}

}  // namespace
}  // namespace luz
