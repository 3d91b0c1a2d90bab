// Gouraud shading over elements: T-junctions mended in colour and geometry (see element_display.h).
#include "radiosity/elements/element_display.h"

#include <unordered_set>

#include "radiosity/mesh/vertex_radiosity.h"

namespace luz {
namespace {

uint64_t edgeKey(uint32_t a, uint32_t b) {
    if (a > b) std::swap(a, b);
    return (uint64_t(a) << 32) | b;
}

// Every edge of every element's polygons.
std::unordered_set<uint64_t> elementEdges(const PatchMesh& mesh) {
    std::unordered_set<uint64_t> edges;
    for (const PatchPolygon& p : mesh.polygons())
        for (uint32_t k = 0; k < p.cornerCount; ++k) edges.insert(edgeKey(p.corners[k], p.corners[(k + 1) % p.cornerCount]));
    return edges;
}

// Appends the vertices strictly inside edge a-b (split points, recursively) in order from a to b,
// with their parameter along the edge (a at t0, b at t1) when `at` is given.
void insideEdge(const ElementMesh& e, uint32_t a, uint32_t b, std::vector<uint32_t>& out,
                std::vector<float>* at = nullptr, float t0 = 0.0f, float t1 = 1.0f) {
    const uint32_t m = e.midpointOf(a, b);
    if (m == ElementMesh::kNoVertex) return;
    const float tm = 0.5f * (t0 + t1);
    insideEdge(e, a, m, out, at, t0, tm);
    out.push_back(m);
    if (at) at->push_back(tm);
    insideEdge(e, m, b, out, at, tm, t1);
}

}  // namespace

std::vector<ElementMesh::Midpoint> hangingVertices(const ElementMesh& elements) {
    // Every split point inside a whole element edge, at any depth: the edge's midpoint, the
    // midpoints of its halves where a finer neighbour split again, and so on. (Only the first level
    // was taken before: a point two or more splits down a big element's edge kept the mean of the
    // fine elements around it, off the big edge's line, so the big element's fan dipped or peaked
    // towards it: the creases between element levels.)
    std::vector<uint8_t> inside(elements.midpoints.size(), 0);
    auto mark = [&](auto&& self, uint32_t a, uint32_t b) -> void {
        const auto it = elements.midpointIndex.find(edgeKey(a, b));
        if (it == elements.midpointIndex.end() || inside[it->second]) return;
        inside[it->second] = 1;
        const uint32_t m = elements.midpoints[it->second].m;
        self(self, a, m);
        self(self, m, b);
    };
    for (const uint64_t edge : elementEdges(elements.mesh)) mark(mark, uint32_t(edge >> 32), uint32_t(edge));
    std::vector<ElementMesh::Midpoint> out;
    for (size_t k = 0; k < elements.midpoints.size(); ++k)
        if (inside[k]) out.push_back(elements.midpoints[k]);
    return out;
}

std::vector<glm::dvec3> elementVertexRadiosity(const ElementMesh& elements, std::span<const glm::dvec3> elementB) {
    std::vector<glm::dvec3> b = vertexRadiosity(elements.mesh, elementB);
    // Creation order: a split point's ends were made (and, if hanging, set) before it.
    for (const ElementMesh::Midpoint& m : hangingVertices(elements)) b[m.m] = 0.5 * (b[m.a] + b[m.b]);
    return b;
}

ElementDisplay elementDisplay(const ElementMesh& elements, std::span<const glm::dvec3> elementB) {
    const PatchMesh& mesh = elements.mesh;
    ElementDisplay out{mesh, elementVertexRadiosity(elements, elementB)};
    if (elements.midpoints.empty()) return out;
    PatchMesh& d = out.mesh;
    d.extraPolygons.clear();
    // Textured elements: corner texture coordinates per drawn polygon, interpolated on the fans.
    const bool textured = !mesh.texturing.empty();
    PatchTexturing& tex = d.texturing;
    tex.baseUv.clear();
    tex.emissiveUv.clear();
    size_t polygonIndex = 0;  // into mesh.texturing's per-polygon arrays
    std::vector<uint32_t> loop;
    std::vector<glm::vec4> weight;  // each loop vertex as weights of the element's corners
    std::vector<float> at;
    for (uint32_t i = 0; i < mesh.size(); ++i) {
        Patch& p = d.patches[i];
        const size_t ownPolygon = polygonIndex;
        polygonIndex += p.polygonCount();
        auto keepUvs = [&] {
            if (!textured) return;
            for (size_t k = ownPolygon; k < polygonIndex; ++k) {
                tex.baseUv.push_back(mesh.texturing.baseUv[k]);
                tex.emissiveUv.push_back(mesh.texturing.emissiveUv[k]);
            }
        };
        if (p.extraCount > 0) {  // a grouped element: its polygons as they are (never split)
            const uint32_t firstExtra = uint32_t(d.extraPolygons.size());
            for (uint32_t k = 1; k < p.polygonCount(); ++k) d.extraPolygons.push_back(mesh.polygon(i, k));
            p.firstExtra = firstExtra;
            keepUvs();
            continue;
        }
        loop.clear();
        weight.clear();
        for (uint32_t k = 0; k < p.cornerCount; ++k) {
            const uint32_t next = (k + 1) % p.cornerCount;
            glm::vec4 wk(0.0f), wn(0.0f);
            wk[int(k)] = 1.0f;
            wn[int(next)] = 1.0f;
            loop.push_back(p.corners[k]);
            weight.push_back(wk);
            at.clear();
            insideEdge(elements, p.corners[k], p.corners[next], loop, &at);
            for (float t : at) weight.push_back(wk * (1.0f - t) + wn * t);
        }
        if (loop.size() == p.cornerCount) {
            keepUvs();
            continue;
        }
        glm::vec3 centre(0.0f);
        glm::dvec3 value(0.0);
        for (uint32_t k = 0; k < p.cornerCount; ++k) {
            centre += mesh.vertices[p.corners[k]];
            value += out.vertexRadiosity[p.corners[k]];
        }
        const uint32_t o = uint32_t(d.vertices.size());
        d.vertices.push_back(centre / float(p.cornerCount));
        d.vertexSurface.push_back(p.surface);
        out.vertexRadiosity.push_back(value / double(p.cornerCount));
        const glm::vec4 centreWeight(p.cornerCount == 4 ? 0.25f : 1.0f / 3.0f);
        const glm::vec4 wo = p.cornerCount == 4 ? centreWeight : glm::vec4(glm::vec3(centreWeight), 0.0f);
        const uint32_t n = uint32_t(loop.size());
        p.cornerCount = 3;
        p.corners = {o, loop[0], loop[1], 0};
        p.firstExtra = uint32_t(d.extraPolygons.size());
        p.extraCount = n - 1;
        for (uint32_t k = 1; k < n; ++k) d.extraPolygons.push_back(PatchPolygon{{o, loop[k], loop[(k + 1) % n], 0}, 3, i});
        if (!textured) continue;
        const auto& base = mesh.texturing.baseUv[ownPolygon];
        const auto& emissive = mesh.texturing.emissiveUv[ownPolygon];
        auto uv = [](const std::array<glm::vec2, 4>& c, const glm::vec4& w) {
            return c[0] * w[0] + c[1] * w[1] + c[2] * w[2] + c[3] * w[3];
        };
        for (uint32_t k = 0; k < n; ++k) {
            const glm::vec4 w1 = weight[k], w2 = weight[(k + 1) % n];
            tex.baseUv.push_back({uv(base, wo), uv(base, w1), uv(base, w2), glm::vec2(0.0f)});
            tex.emissiveUv.push_back({uv(emissive, wo), uv(emissive, w1), uv(emissive, w2), glm::vec2(0.0f)});
        }
    }
    return out;
}

}  // namespace luz
