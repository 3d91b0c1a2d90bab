// The total area of a scene's triangles, as loaded (before meshing): what the meshing tests check
// the patches keep.
#pragma once

#include <glm/glm.hpp>

#include "scene/scene.h"

namespace luz::test {

inline double sceneTriangleArea(const Scene& scene) {
    double a = 0.0;
    for (const auto& m : scene.meshes)
        for (size_t t = 0; t + 2 < m.indices.size(); t += 3) {
            const auto &p0 = m.positions[m.indices[t]], &p1 = m.positions[m.indices[t + 1]], &p2 = m.positions[m.indices[t + 2]];
            a += 0.5 * glm::length(glm::cross(p1 - p0, p2 - p0));
        }
    return a;
}

}  // namespace luz::test
