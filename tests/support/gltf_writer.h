// Small glTF files written by the tests themselves (one buffer as a data URI): triangle meshes
// with one material each and a camera, for end-to-end runs of luz on scenes made on the fly.
#pragma once

#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace luz::test {

struct GltfMesh {
    std::vector<glm::vec3> positions;
    std::vector<uint32_t> indices;  // counter-clockwise front faces
    glm::vec3 baseColor{0.5f};
    glm::vec3 emissive{0.0f};
    float metallic = 0.0f;
    float roughness = 1.0f;
    std::vector<glm::vec3> normals;  // NORMAL per position (written as given, bad values too); empty: none
    glm::vec3 scale{1.0f};           // the node's scale (a negative component mirrors the mesh)
};

// A camera at `eye` looking at `target` (up +y), vertical field of view in radians.
struct GltfCamera {
    glm::vec3 eye{0.0f, 0.0f, 5.0f};
    glm::vec3 target{0.0f};
    float yfov = 0.8f;
};

std::string gltfScene(const std::vector<GltfMesh>& meshes, const GltfCamera& camera);

// Geometry helpers: an axis-aligned quad and box (two triangles a face).
GltfMesh quadY(float x0, float z0, float x1, float z1, float y, bool up, glm::vec3 color);  // normal +y (up) or -y
GltfMesh box(glm::vec3 lo, glm::vec3 hi, bool inward, glm::vec3 color);
// A UV sphere (stacks x slices, as tools/make_scenes.py writes it), counter-clockwise seen from
// outside, with its exact normals (the unit radius vector) as NORMAL when withNormals.
GltfMesh uvSphere(glm::vec3 centre, float radius, int stacks, int slices, bool withNormals);

}  // namespace luz::test
