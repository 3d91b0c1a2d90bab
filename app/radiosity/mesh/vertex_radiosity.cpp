// Vertex radiosity: area-weighted means, Shepard interpolation around grouped patches.
#include "radiosity/mesh/vertex_radiosity.h"

#include <algorithm>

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
