// Finely tessellated models made in the test (no files): a geodesic sphere and a closed box whose
// faces are fine triangle grids, for the grouping of small triangles into patches.
#pragma once

#include <cstdint>

#include "scene/scene.h"

namespace luz::test {

// Icosahedron subdivided `levels` times (20 * 4^levels triangles), radius r, outward faces.
TriangleMesh geodesicSphere(uint32_t levels, float radius, uint32_t material = 0);

// Axis-aligned box [0, size]^3, each face a k x k grid of quads cut into two triangles along
// alternating diagonals, interior grid points jittered in the face's plane (so the triangles do
// not pair back into a regular quad grid). inward: faces point into the box (a furnace).
TriangleMesh fineBox(uint32_t k, float size, bool inward, uint32_t material = 0);

// A scene of these meshes with one material each (rho, emitted radiance), bounds set.
Scene sceneOf(std::initializer_list<TriangleMesh> meshes, glm::vec3 rho, glm::vec3 emittedRadiance = glm::vec3(0.0f));

}  // namespace luz::test
