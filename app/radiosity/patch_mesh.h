// Patches: the constant-radiosity pieces surfaces are cut into (quads where a surface is made
// of quads, triangles elsewhere), with the shared vertices Gouraud shading interpolates over.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

namespace luz {

struct Patch {
    std::array<uint32_t, 4> corners{};  // indices into PatchMesh::vertices, counter-clockwise
    uint32_t cornerCount = 3;            // 3 or 4
    uint32_t surface = 0;                // patches of one surface share vertices
    uint32_t material = 0;               // index into Scene::materials
    glm::vec3 centre{0.0f};              // area centroid, metres
    glm::vec3 normal{0.0f, 0.0f, 1.0f};  // unit, the side that emits and receives
    float area = 0.0f;                   // m^2
};

struct PatchMesh {
    std::vector<glm::vec3> vertices;        // world space; never shared between surfaces
    std::vector<uint32_t> vertexSurface;    // surface of each vertex
    std::vector<Patch> patches;
    uint32_t surfaceCount = 0;
    size_t degenerateTrianglesDropped = 0;  // zero-area input triangles (never divided by)

    size_t size() const { return patches.size(); }
    // Triangle list (3 indices each) covering every patch, for rasterization.
    std::vector<uint32_t> triangleIndices() const;
    // Patch of each triangle in triangleIndices() order.
    std::vector<uint32_t> trianglePatches() const;
};

}  // namespace luz
