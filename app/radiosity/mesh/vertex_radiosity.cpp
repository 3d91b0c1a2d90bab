// Vertex radiosity: area-weighted means, extrapolated at surface boundaries, Shepard interpolation
// around grouped patches; each vertex a fixed linear combination of patch values, made once a mesh.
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
Lists vertexPatches(const PatchMesh& mesh, std::span<const PatchPolygon> polygons) {
    std::vector<std::pair<uint32_t, uint32_t>> pairs;  // (vertex, patch)
    for (const PatchPolygon& p : polygons)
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

// The patches sharing vertex v and their neighbours (patches that share a vertex with one of those).
void neighbourhood(const PatchMesh& mesh, const Lists& around, size_t v, std::vector<uint32_t>& out) {
    const auto own = around.of(v);
    out.assign(own.begin(), own.end());
    for (uint32_t p : own)
        for (uint32_t k = 0; k < mesh.patches[p].polygonCount(); ++k) {
            const PatchPolygon poly = mesh.polygon(p, k);
            for (uint32_t c = 0; c < poly.cornerCount; ++c) {
                const auto next = around.of(poly.corners[c]);
                out.insert(out.end(), next.begin(), next.end());
            }
        }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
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

// The weights of the intercept of the weighted least-squares plane B = a + g . t through the
// patch centres of `patches` (t in the tangent plane of normal n at vertex x): a = sum_k c_k B_k.
// Empty where the centres lie on a line (no plane to fit).
std::vector<double> interceptWeights(const PatchMesh& mesh, std::span<const uint32_t> patches, const glm::dvec3& x,
                                     const glm::dvec3& n) {
    const glm::dvec3 helper = std::fabs(n.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
    const glm::dvec3 t1 = glm::normalize(glm::cross(n, helper)), t2 = glm::cross(n, t1);
    std::vector<glm::dvec3> row(patches.size());  // (1, t1, t2) of each centre
    glm::dmat3 m(0.0);                            // sum w x x^T (symmetric)
    for (size_t k = 0; k < patches.size(); ++k) {
        const glm::dvec3 d = glm::dvec3(mesh.patches[patches[k]].centre) - x;
        row[k] = {1.0, glm::dot(d, t1), glm::dot(d, t2)};
        m += double(mesh.patches[patches[k]].area) * glm::outerProduct(row[k], row[k]);
    }
    const double det = glm::determinant(m);
    if (!(std::fabs(det) > 1e-12 * m[0][0] * m[1][1] * m[2][2])) return {};
    const glm::dvec3 first = glm::inverse(m)[0];  // (M^-1)'s first row (M symmetric): a = first . sum w x B
    std::vector<double> c(patches.size());
    for (size_t k = 0; k < patches.size(); ++k) c[k] = double(mesh.patches[patches[k]].area) * glm::dot(first, row[k]);
    return c;
}

}  // namespace

VertexInterpolation::VertexInterpolation(const PatchMesh& mesh) : patches_(mesh.size()) {
    const std::vector<PatchPolygon> polygons = mesh.polygons();
    const Lists around = vertexPatches(mesh, polygons);
    std::vector<double> angle(mesh.vertices.size(), 0.0);
    for (const PatchPolygon& poly : polygons) {
        if (mesh.patches[poly.patch].extraCount > 0) continue;
        for (uint32_t k = 0; k < poly.cornerCount; ++k) angle[poly.corners[k]] += cornerAngle(mesh, poly, k);
    }
    first_.reserve(mesh.vertices.size() + 1);
    first_.push_back(0);
    std::vector<uint32_t> candidates;
    for (size_t v = 0; v < mesh.vertices.size(); ++v) {
        const auto own = around.of(v);
        const bool grouped =
            std::any_of(own.begin(), own.end(), [&](uint32_t p) { return mesh.patches[p].extraCount > 0; });
        const glm::dvec3 x(mesh.vertices[v]);
        bool done = false;
        if (grouped) {
            // Shepard over the neighbourhood (a grouped patch's interior vertices would all read its
            // one B otherwise), weight 1 / (d^2 + A / 100) so a vertex at a patch's centre is not a pole.
            neighbourhood(mesh, around, v, candidates);
            double total = 0.0;
            for (uint32_t p : candidates) {
                const glm::dvec3 d = x - glm::dvec3(mesh.patches[p].centre);
                const double w = 1.0 / (glm::dot(d, d) + 0.01 * double(mesh.patches[p].area));
                terms_.push_back({p, w});
                total += w;
            }
            divisor_.push_back(total);
            done = true;
        } else if (angle[v] > 0.0 && angle[v] < 2.0 * std::numbers::pi - 1e-3) {
            // A boundary vertex: the fit's value there (vertex_radiosity.h), clamped when applied.
            neighbourhood(mesh, around, v, candidates);
            const std::vector<double> c = candidates.size() >= 3
                                              ? interceptWeights(mesh, candidates, x, glm::dvec3(mesh.patches[own[0]].normal))
                                              : std::vector<double>{};
            if (!c.empty()) {
                for (size_t k = 0; k < candidates.size(); ++k) terms_.push_back({candidates[k], c[k]});
                divisor_.push_back(1.0);
                clamped_.push_back(uint32_t(v));
                done = true;
            }
        }
        if (!done) {  // the area-weighted mean of the patches sharing it (none: 0)
            double area = 0.0;
            for (uint32_t p : own) {
                terms_.push_back({p, double(mesh.patches[p].area)});
                area += double(mesh.patches[p].area);
            }
            divisor_.push_back(area > 0.0 ? area : 1.0);
        }
        first_.push_back(uint32_t(terms_.size()));
    }
}

std::vector<glm::dvec3> VertexInterpolation::operator()(std::span<const glm::dvec3> patchValue) const {
    std::vector<glm::dvec3> out(first_.size() - 1, glm::dvec3(0.0));
    if (patchValue.size() < patches_) return out;
    for (size_t v = 0; v + 1 < first_.size(); ++v) {
        for (uint32_t k = first_[v]; k < first_[v + 1]; ++k) out[v] += patchValue[terms_[k].patch] * terms_[k].weight;
        out[v] /= divisor_[v];  // a division, not weights scaled beforehand: a uniform value stays exact
    }
    // Extrapolated vertices: within the patches' range widened by half of it each way, and >= 0,
    // so one odd patch cannot throw an edge far off (a uniform B stays exact).
    for (uint32_t v : clamped_) {
        glm::dvec3 lo(1e300), hi(-1e300);
        for (uint32_t k = first_[v]; k < first_[v + 1]; ++k)
            lo = glm::min(lo, patchValue[terms_[k].patch]), hi = glm::max(hi, patchValue[terms_[k].patch]);
        const glm::dvec3 spread = hi - lo;
        out[v] = glm::clamp(out[v], glm::max(glm::dvec3(0.0), lo - 0.5 * spread), hi + 0.5 * spread);
    }
    return out;
}

std::vector<glm::dvec3> vertexRadiosity(const PatchMesh& mesh, std::span<const glm::dvec3> patchRadiosity) {
    return VertexInterpolation(mesh)(patchRadiosity);
}

}  // namespace luz
