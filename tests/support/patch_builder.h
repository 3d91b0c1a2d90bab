// PatchMeshes built by hand for the form-factor tests: patches, parallelogram grids, discs, boxes.
#pragma once

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <vector>

#include <glm/glm.hpp>

#include "radiosity/mesh/patch_mesh.h"

namespace luz::test {

// Builds PatchMeshes by hand: every call to a shape adds one surface.
struct MeshBuilder {
    static constexpr double kPiD = 3.14159265358979323846;

    PatchMesh mesh;

    uint32_t vertex(glm::vec3 p) {
        mesh.vertices.push_back(p);
        mesh.vertexSurface.push_back(mesh.surfaceCount);
        return uint32_t(mesh.vertices.size() - 1);
    }

    // A planar convex patch, corners counter-clockwise about its normal.
    void patch(std::initializer_list<uint32_t> corners) {
        Patch p;
        p.cornerCount = uint32_t(corners.size());
        std::copy(corners.begin(), corners.end(), p.corners.begin());
        p.surface = mesh.surfaceCount;
        const glm::vec3 a = mesh.vertices[p.corners[0]];
        glm::vec3 weighted(0.0f), normal(0.0f);
        for (uint32_t k = 1; k + 1 < p.cornerCount; ++k) {
            const glm::vec3 b = mesh.vertices[p.corners[k]], c = mesh.vertices[p.corners[k + 1]];
            const glm::vec3 cr = glm::cross(b - a, c - a);
            const float area = 0.5f * glm::length(cr);
            weighted += area * (a + b + c) / 3.0f;
            normal += cr;
            p.area += area;
        }
        p.centre = weighted / p.area;
        p.normal = glm::normalize(normal);
        mesh.patches.push_back(p);
    }

    // The parallelogram origin + s u + t v, s, t in [0, 1], cut into k x k quads; normal u x v.
    void grid(glm::vec3 origin, glm::vec3 u, glm::vec3 v, uint32_t k) {
        const uint32_t base = uint32_t(mesh.vertices.size());
        for (uint32_t t = 0; t <= k; ++t)
            for (uint32_t s = 0; s <= k; ++s)
                vertex(origin + u * (float(s) / float(k)) + v * (float(t) / float(k)));
        auto at = [&](uint32_t s, uint32_t t) { return base + t * (k + 1) + s; };
        for (uint32_t t = 0; t < k; ++t)
            for (uint32_t s = 0; s < k; ++s) patch({at(s, t), at(s + 1, t), at(s + 1, t + 1), at(s, t + 1)});
        ++mesh.surfaceCount;
    }

    // A disc of the given radius as a regular polygon of `sectors` sides, cut into `rings`
    // equal-area rings (a triangle fan inside, trapezoids outside); normal u x v.
    void disc(glm::vec3 centre, glm::vec3 u, glm::vec3 v, float radius, uint32_t sectors, uint32_t rings) {
        const uint32_t middle = vertex(centre);
        const uint32_t base = uint32_t(mesh.vertices.size());
        for (uint32_t r = 1; r <= rings; ++r) {
            const double rr = radius * std::sqrt(double(r) / double(rings));
            for (uint32_t s = 0; s < sectors; ++s) {
                const double angle = 2.0 * kPiD * double(s) / double(sectors);
                vertex(centre + u * float(rr * std::cos(angle)) + v * float(rr * std::sin(angle)));
            }
        }
        auto at = [&](uint32_t r, uint32_t s) { return base + (r - 1) * sectors + s % sectors; };
        for (uint32_t s = 0; s < sectors; ++s) patch({middle, at(1, s), at(1, s + 1)});
        for (uint32_t r = 1; r < rings; ++r)
            for (uint32_t s = 0; s < sectors; ++s) patch({at(r, s), at(r + 1, s), at(r + 1, s + 1), at(r, s + 1)});
        ++mesh.surfaceCount;
    }

    // The box lo + [0, size]^3, each face k x k patches; normals inward (or outward: a block).
    void box(glm::vec3 lo, float size, uint32_t k, bool inward) {
        const glm::vec3 x(size, 0, 0), y(0, size, 0), z(0, 0, size);
        auto face = [&](glm::vec3 o, glm::vec3 u, glm::vec3 v) {
            if (inward) grid(o, u, v, k);
            else grid(o, v, u, k);
        };
        face(lo, x, y);          // z = lo, +z inward
        face(lo + z, y, x);      // z = hi, -z
        face(lo, y, z);          // x = lo, +x
        face(lo + x, z, y);      // x = hi, -x
        face(lo, z, x);          // y = lo, +y
        face(lo + y, x, z);      // y = hi, -y
    }

    // The unit cube [0, 1]^3, each face cut into k x k patches, normals inward.
    void box(uint32_t k) { box(glm::vec3(0.0f), 1.0f, k, true); }
};

// Largest |row sum - 1| of an N x N row-major form-factor matrix (closed scenes: every row sums
// to 1); diagonalZero is set false if a patch sees itself.
inline double worstRowSumError(const std::vector<float>& F, size_t n, bool* diagonalZero = nullptr) {
    double worst = 0.0;
    for (size_t i = 0; i < n; ++i) {
        double sum = 0.0;
        for (size_t j = 0; j < n; ++j) sum += F[i * n + j];
        worst = std::max(worst, std::abs(sum - 1.0));
        if (diagonalZero && F[i * n + i] != 0.0f) *diagonalZero = false;
    }
    return worst;
}

}  // namespace luz::test
