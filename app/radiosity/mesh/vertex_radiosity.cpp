// Vertex radiosity: area-weighted means, extrapolated at surface boundaries, Shepard interpolation
// around grouped patches.
#include "radiosity/mesh/vertex_radiosity.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace luz {
namespace {

// Compressed lists: items of key k are values[first[k] .. first[k + 1]).
struct Lists {
    std::vector<uint32_t> first, values;
    std::span<const uint32_t> of(size_t k) const { return {values.data() + first[k], first[k + 1] - first[k]}; }
};

// The patches whose polygons have each vertex as a corner (each patch once per vertex).
Lists vertexPatches(const PatchMesh& mesh) {
    std::vector<std::pair<uint32_t, uint32_t>> pairs;  // (vertex, patch)
    for (const PatchPolygon& p : mesh.polygons())
        for (uint32_t k = 0; k < p.cornerCount; ++k) pairs.push_back({p.corners[k], p.patch});
    std::sort(pairs.begin(), pairs.end());
    pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
    Lists out;
    out.first.assign(mesh.vertices.size() + 1, 0);
    for (const auto& [v, p] : pairs) ++out.first[v + 1];
    for (size_t v = 0; v < mesh.vertices.size(); ++v) out.first[v + 1] += out.first[v];
    out.values.reserve(pairs.size());
    for (const auto& pair : pairs) out.values.push_back(pair.second);
    return out;
}

// The corner angle of polygon `poly` at its corner k.
double cornerAngle(const PatchMesh& mesh, const PatchPolygon& poly, uint32_t k) {
    const glm::dvec3 p(mesh.vertices[poly.corners[k]]);
    const glm::dvec3 a = glm::dvec3(mesh.vertices[poly.corners[(k + poly.cornerCount - 1) % poly.cornerCount]]) - p;
    const glm::dvec3 b = glm::dvec3(mesh.vertices[poly.corners[(k + 1) % poly.cornerCount]]) - p;
    const double la = glm::length(a), lb = glm::length(b);
    if (!(la > 0.0) || !(lb > 0.0)) return 0.0;
    return std::acos(std::clamp(glm::dot(a, b) / (la * lb), -1.0, 1.0));
}

// Boundary vertices (corner angles summing to less than 2 pi: a surface's edge, a contact cut, a
// corner) get the value at the vertex of the weighted least-squares plane B = a + g . t through
// the B of the patches around them (those sharing the vertex and their neighbours), t in the
// surface's plane: the mean of the patches sharing it stands half a patch inside, so wherever B
// varies towards an edge (the darkening into a room's corner, the light falling off along a
// wall) the mean lags it by half a patch's change. As the boundary extrapolation of Cohen,
// Greenberg, Immel & Brock 1986 ("An efficient radiosity approach for realistic image
// synthesis": B_edge = 2 B_patch - B_inside), fitted so it works on any polygons. Clamped to the
// patches' range widened by half of it each way (and to >= 0), so one odd patch cannot throw an
// edge far off; a uniform B stays exact.
void extrapolateBoundaries(const PatchMesh& mesh, std::span<const glm::dvec3> B, std::vector<glm::dvec3>& out) {
    const std::vector<PatchPolygon> polys = mesh.polygons();
    std::vector<double> angle(mesh.vertices.size(), 0.0);
    for (const PatchPolygon& poly : polys) {
        if (mesh.patches[poly.patch].extraCount > 0) continue;
        for (uint32_t k = 0; k < poly.cornerCount; ++k) angle[poly.corners[k]] += cornerAngle(mesh, poly, k);
    }
    const Lists around = vertexPatches(mesh);
    std::vector<uint32_t> candidates;
    for (size_t v = 0; v < mesh.vertices.size(); ++v) {
        if (!(angle[v] > 0.0) || angle[v] > 2.0 * std::numbers::pi - 1e-3) continue;  // interior, or none
        const auto own = around.of(v);
        if (own.empty() || std::any_of(own.begin(), own.end(), [&](uint32_t p) { return mesh.patches[p].extraCount > 0; }))
            continue;
        candidates.assign(own.begin(), own.end());
        for (uint32_t p : own)
            for (uint32_t k = 0; k < mesh.patches[p].cornerCount; ++k) {
                const auto next = around.of(mesh.patches[p].corners[k]);
                candidates.insert(candidates.end(), next.begin(), next.end());
            }
        std::sort(candidates.begin(), candidates.end());
        candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
        if (candidates.size() < 3) continue;
        // Least squares B = a + g . t over the patch centres, t in the surface's tangent plane at v.
        const glm::dvec3 n(mesh.patches[own[0]].normal);
        const glm::dvec3 helper = std::fabs(n.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
        const glm::dvec3 t1 = glm::normalize(glm::cross(n, helper)), t2 = glm::cross(n, t1);
        double m[3][3] = {};
        glm::dvec3 lo(1e300), hi(-1e300);
        glm::dvec3 r[3] = {glm::dvec3(0.0), glm::dvec3(0.0), glm::dvec3(0.0)};
        for (uint32_t p : candidates) {
            const glm::dvec3 d = glm::dvec3(mesh.patches[p].centre) - glm::dvec3(mesh.vertices[v]);
            const double x[3] = {1.0, glm::dot(d, t1), glm::dot(d, t2)};
            const double w = double(mesh.patches[p].area);
            for (int i = 0; i < 3; ++i) {
                for (int j = 0; j < 3; ++j) m[i][j] += w * x[i] * x[j];
                r[i] += w * x[i] * B[p];
            }
            lo = glm::min(lo, B[p]), hi = glm::max(hi, B[p]);
        }
        // Cramer's rule for the intercept a (the fit at v).
        const auto det3 = [](double a[3][3]) {
            return a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
                   a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
        };
        const double det = det3(m);
        if (!(std::fabs(det) > 1e-12 * m[0][0] * m[1][1] * m[2][2])) continue;  // centres on a line: keep the mean
        glm::dvec3 a;
        for (int c = 0; c < 3; ++c) {
            double q[3][3];
            for (int i = 0; i < 3; ++i)
                for (int j = 0; j < 3; ++j) q[i][j] = j == 0 ? r[i][c] : m[i][j];
            a[c] = det3(q) / det;
        }
        if (!std::isfinite(a.x + a.y + a.z)) continue;
        const glm::dvec3 spread = hi - lo;
        out[v] = glm::clamp(a, glm::max(glm::dvec3(0.0), lo - 0.5 * spread), hi + 0.5 * spread);
    }
}

}  // namespace

std::vector<glm::dvec3> vertexRadiosity(const PatchMesh& mesh, std::span<const glm::dvec3> patchRadiosity) {
    std::vector<glm::dvec3> sum(mesh.vertices.size(), glm::dvec3(0.0));
    std::vector<double> weight(mesh.vertices.size(), 0.0);
    for (size_t i = 0; i < mesh.patches.size(); ++i) {
        const Patch& p = mesh.patches[i];
        if (p.extraCount > 0) continue;  // grouped: below
        for (uint32_t k = 0; k < p.cornerCount; ++k) {
            sum[p.corners[k]] += patchRadiosity[i] * double(p.area);
            weight[p.corners[k]] += double(p.area);
        }
    }
    for (size_t v = 0; v < sum.size(); ++v)
        if (weight[v] > 0.0) sum[v] /= weight[v];
    extrapolateBoundaries(mesh, patchRadiosity, sum);
    if (mesh.extraPolygons.empty()) return sum;

    // Vertices of grouped patches: Shepard over the patches sharing the vertex and their
    // neighbours (patches that share a vertex with one of those), weight 1 / (d^2 + A / 100) so a
    // vertex at a patch's centre is not a pole.
    const Lists around = vertexPatches(mesh);
    std::vector<uint32_t> candidates;
    for (size_t v = 0; v < mesh.vertices.size(); ++v) {
        const auto own = around.of(v);
        if (std::none_of(own.begin(), own.end(), [&](uint32_t p) { return mesh.patches[p].extraCount > 0; })) continue;
        candidates.assign(own.begin(), own.end());
        for (uint32_t p : own)
            for (uint32_t k = 0; k < mesh.patches[p].polygonCount(); ++k) {
                const PatchPolygon poly = mesh.polygon(p, k);
                for (uint32_t c = 0; c < poly.cornerCount; ++c) {
                    const auto next = around.of(poly.corners[c]);
                    candidates.insert(candidates.end(), next.begin(), next.end());
                }
            }
        std::sort(candidates.begin(), candidates.end());
        candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
        glm::dvec3 b(0.0);
        double w = 0.0;
        for (uint32_t p : candidates) {
            const glm::dvec3 d = glm::dvec3(mesh.vertices[v]) - glm::dvec3(mesh.patches[p].centre);
            const double wk = 1.0 / (glm::dot(d, d) + 0.01 * double(mesh.patches[p].area));
            b += wk * patchRadiosity[p];
            w += wk;
        }
        sum[v] = b / w;
    }
    return sum;
}

}  // namespace luz
