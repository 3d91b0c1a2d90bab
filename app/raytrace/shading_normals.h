// Shading normals of the ray pass and the path tracer: the glTF NORMALs interpolated over each
// triangle (Phong 1975, "Illumination for Computer Generated Pictures"), so curved mirrors and glass
// reflect and refract as the surface they approximate rather than as flat facets. Only specular
// triangles carry them (diffuse shading uses the patches' flat normals), and only where they differ
// from the facet's own normal, so a scene without curved specular surfaces stores one index per
// triangle at most (none when nothing is curved).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "raytrace/accel/ray.h"
#include "scene/scene.h"

namespace luz {

// Per triangle: the first of its three corner normals in `normals`, or kFlat. Memory on the host:
// 4 bytes per triangle once any triangle has normals (0 otherwise), plus 36 bytes per smooth
// triangle; on the device 4 bytes per triangle always (the shader reads the index unconditionally)
// plus 48 per smooth triangle (vec4).
struct ShadingNormalTable {
    static constexpr uint32_t kFlat = 0xffffffffu;
    std::vector<uint32_t> triangleFirst;  // empty: every triangle flat
    std::vector<glm::vec3> normals;       // unit, 3 per smooth triangle, on the triangle's front side

    bool empty() const { return normals.empty(); }
    bool smooth(uint32_t triangle) const { return !triangleFirst.empty() && triangleFirst[triangle] != kFlat; }
    // Gives `triangle` (of `triangleCount`) corner normals n, turned to the side of its unit
    // geometric normal ng; stores nothing (flat) when any is zero, or when all three equal ng to
    // float precision (a flat surface written with NORMALs: the flat answer, bit for bit).
    void set(uint32_t triangle, uint32_t triangleCount, const glm::vec3 n[3], const glm::vec3& ng);
    // The interpolated unit shading normal at barycentrics (u, v) of corners 1 and 2 (front side),
    // or (0, 0, 0) for a flat triangle (shared/ray_math.h's rayInterpolatedNormal, as on the device).
    glm::vec3 at(uint32_t triangle, float u, float v) const;
};

// The shading normals of a patch-mesh trace soup, whose triangles lie on the scene's (the mesher
// cuts, groups and clusters them, and may join two scene triangles into one patch): each corner of
// a specular triangle of `soup` (its material in triangleMaterial) takes the NORMALs of the scene
// triangle of the same material under it, interpolated at its barycentrics there (found by a
// short ray along the piece's normal through a BVH of the scene's smooth specular triangles). A
// piece inside one scene triangle so reproduces that triangle's interpolation exactly; one across
// several interpolates between the right values at its corners. A piece with a corner over no such
// triangle, or over an unusable NORMAL, stays flat.
ShadingNormalTable shadingNormalsFor(const Scene& scene, const TriangleSoup& soup,
                                     std::span<const uint32_t> triangleMaterial);

}  // namespace luz
