// Shading normals carried from the glTF NORMALs to the ray pass's triangles (Phong 1975), found by
// a short ray through a BVH of the scene's smooth specular triangles (raytrace/accel/bvh.h).
#include "raytrace/shading_normals.h"

#include <algorithm>
#include <cmath>

#include "raytrace/accel/bvh.h"
#include "shared/ray_math.h"

namespace luz {

void ShadingNormalTable::set(uint32_t triangle, uint32_t triangleCount, const glm::vec3 n[3], const glm::vec3& ng) {
    for (int k = 0; k < 3; ++k)
        if (n[k] == glm::vec3(0.0f)) return;  // an unusable file normal: the flat facet
    // Turned to the front of this triangle (a doubleSided material's twin faces the other way).
    const float side = glm::dot(n[0] + n[1] + n[2], ng) < 0.0f ? -1.0f : 1.0f;
    bool flat = true;
    for (int k = 0; k < 3; ++k) flat = flat && side * glm::dot(n[k], ng) >= 1.0f - 1e-7f;
    if (flat) return;
    if (triangleFirst.empty()) triangleFirst.assign(triangleCount, kFlat);
    triangleFirst[triangle] = uint32_t(normals.size());
    for (int k = 0; k < 3; ++k) normals.push_back(side * n[k]);
}

glm::vec3 ShadingNormalTable::at(uint32_t triangle, float u, float v) const {
    if (!smooth(triangle)) return glm::vec3(0.0f);
    const glm::vec3* n = &normals[triangleFirst[triangle]];
    return shared::rayInterpolatedNormal(n[0], n[1], n[2], u, v);
}

namespace {

// Barycentrics of p (projected onto the triangle's plane) clamped into the triangle, in double.
glm::dvec3 barycentrics(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c, const glm::dvec3& p) {
    const glm::dvec3 e1 = b - a, e2 = c - a, d = p - a;
    const double d11 = glm::dot(e1, e1), d12 = glm::dot(e1, e2), d22 = glm::dot(e2, e2);
    const double d1 = glm::dot(d, e1), d2 = glm::dot(d, e2);
    const double det = d11 * d22 - d12 * d12;
    if (!(det > 0.0)) return glm::dvec3(1.0 / 3.0);
    glm::dvec3 w(0.0, (d22 * d1 - d12 * d2) / det, (d11 * d2 - d12 * d1) / det);
    w.x = 1.0 - w.y - w.z;
    w = glm::max(w, glm::dvec3(0.0));  // a corner a rounding outside its triangle
    return w / (w.x + w.y + w.z);
}

}  // namespace

ShadingNormalTable shadingNormalsFor(const Scene& scene, const TriangleSoup& soup,
                                     std::span<const uint32_t> triangleMaterial) {
    ShadingNormalTable table;
    // The scene's specular triangles with NORMALs, their materials and corner normals.
    TriangleSoup smooth;
    std::vector<uint32_t> material;
    std::vector<glm::vec3> normals;
    for (const TriangleMesh& mesh : scene.meshes) {
        if (mesh.normals.empty() || mesh.material >= scene.materials.size() || !scene.materials[mesh.material].specular())
            continue;
        for (size_t k = 0; k + 2 < mesh.indices.size(); k += 3) {
            for (int c = 0; c < 3; ++c) {
                const uint32_t i = mesh.indices[k + c];
                smooth.corners.push_back(i < mesh.positions.size() ? mesh.positions[i] : glm::vec3(0.0f));
                normals.push_back(i < mesh.normals.size() ? mesh.normals[i] : glm::vec3(0.0f));
            }
            material.push_back(mesh.material);
        }
    }
    if (smooth.size() == 0) return table;
    smooth.flags.assign(smooth.size(), 0u);
    const Bvh bvh = Bvh::build(smooth);
    // Each corner takes the NORMALs interpolated at the nearest point of the scene triangle under
    // it: a short probe along the piece's normal, long enough to reach the scene's surface from a
    // patch that spans a non-planar pair of scene triangles (a sphere's quad), far shorter than the
    // distance to any other surface of the same material.
    const float minProbe = 1e-5f * std::max(scene.bounds.diagonal(), 1e-6f);
    RayCounters counters;
    for (uint32_t t = 0; t < soup.size(); ++t) {
        const uint32_t m = triangleMaterial[t];
        if (m >= scene.materials.size() || !scene.materials[m].specular()) continue;
        const glm::vec3 p[3] = {soup.corner(t, 0), soup.corner(t, 1), soup.corner(t, 2)};
        const glm::vec3 ng = triangleNormal(p[0], p[1], p[2]);
        const float length = glm::length(ng);
        if (!(length > 0.0f) || !std::isfinite(length)) continue;
        const glm::vec3 n = ng / length;
        const float h = std::max({minProbe, 0.5f * glm::length(p[1] - p[0]), 0.5f * glm::length(p[2] - p[1]),
                                  0.5f * glm::length(p[0] - p[2])});
        glm::vec3 corner[3];
        bool found = true;
        for (int k = 0; k < 3 && found; ++k) {
            const RayHit hit = bvh.closestHit(prepareRay(Ray{p[k] + h * n, -n, 0.0f, 2.0f * h}), smooth, counters);
            if (!hit.hit() || material[hit.triangle] != m) {
                found = false;
                break;
            }
            const glm::vec3* source = &normals[3 * size_t(hit.triangle)];
            const glm::dvec3 w = barycentrics(glm::dvec3(smooth.corner(hit.triangle, 0)), glm::dvec3(smooth.corner(hit.triangle, 1)),
                                              glm::dvec3(smooth.corner(hit.triangle, 2)), glm::dvec3(p[k]));
            const glm::dvec3 s = w.x * glm::dvec3(source[0]) + w.y * glm::dvec3(source[1]) + w.z * glm::dvec3(source[2]);
            const double sLength = glm::length(s);
            const bool usable = source[0] != glm::vec3(0.0f) && source[1] != glm::vec3(0.0f) &&
                                source[2] != glm::vec3(0.0f) && sLength > 1e-12;
            corner[k] = usable ? glm::vec3(s / sLength) : glm::vec3(0.0f);
        }
        if (found) table.set(t, soup.size(), corner, n);
    }
    return table;
}

}  // namespace luz
