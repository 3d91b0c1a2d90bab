// An open scene with a hard shadow and no interreflection, for the tests of what shadows hold
// (indirect_light_test.cpp, element_gathering_test.cpp): a 1 m floor (rho 0.5, facing up) under a
// 20 cm square light 1 m above (facing down, E = 1, rho 0) with a black 30 cm plate at 0.3 m
// between them. The floor sees only the light and the black plate, so its B is rho H exactly
// (no indirect light); the plate's umbra on the floor is x and z in [0.33, 0.67] (a floor point's
// view of the light through the plate's plane is 0.7 x + 0.3 x_light).
#pragma once

#include <numbers>
#include <vector>

#include "scene/gltf_loader.h"
#include "support/gltf_writer.h"
#include "support/test_support.h"

namespace luz::test {

inline GltfMesh shadowSceneQuad(glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d, glm::vec3 colour,
                                glm::vec3 emissive = {}) {
    GltfMesh m;
    m.positions = {a, b, c, d};
    m.indices = {0, 1, 2, 0, 2, 3};
    m.baseColor = colour;
    m.emissive = emissive;
    return m;
}

// Writes the scene to a fresh scratch file and returns its path (for tests that run `luz render`).
inline std::filesystem::path shadowScenePath() {
    const glm::vec3 grey(0.5f), black(0.0f);
    std::vector<GltfMesh> meshes;
    meshes.push_back(shadowSceneQuad({0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0}, grey));  // floor, +y
    meshes.push_back(shadowSceneQuad({0.4f, 1, 0.4f}, {0.6f, 1, 0.4f}, {0.6f, 1, 0.6f}, {0.4f, 1, 0.6f}, black,
                                     glm::vec3(float(1.0 / std::numbers::pi))));  // light (E = 1), -y
    meshes.push_back(shadowSceneQuad({0.35f, 0.3f, 0.35f}, {0.35f, 0.3f, 0.65f}, {0.65f, 0.3f, 0.65f},
                                     {0.65f, 0.3f, 0.35f}, black));  // the plate's top, +y
    meshes.push_back(shadowSceneQuad({0.35f, 0.3f, 0.35f}, {0.65f, 0.3f, 0.35f}, {0.65f, 0.3f, 0.65f},
                                     {0.35f, 0.3f, 0.65f}, black));  // its underside, -y
    const auto path = scratchDir("shadow_scene") / "shadow.gltf";
    writeFile(path, gltfScene(meshes, GltfCamera{{0.5f, 1.5f, 2.0f}, {0.5f, 0.0f, 0.5f}, 0.8f}));
    return path;
}

inline Scene shadowScene() { return loadScene(shadowScenePath()); }

}  // namespace luz::test
