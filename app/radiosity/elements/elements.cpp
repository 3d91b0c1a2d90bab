// Patches and elements: the element mesh and its four-way splits (see elements.h).
#include "radiosity/elements/elements.h"

#include <algorithm>

#include "core/error.h"
#include "core/strings.h"

namespace luz {
namespace {

uint64_t edgeKey(uint32_t a, uint32_t b) {
    if (a > b) std::swap(a, b);
    return (uint64_t(a) << 32) | b;
}

// Area, area centroid of a planar convex polygon (fan from its first corner), in double.
void measure(const PatchMesh& mesh, Patch& p) {
    const glm::dvec3 a(mesh.vertices[p.corners[0]]);
    glm::dvec3 weighted(0.0);
    double area = 0.0;
    for (uint32_t k = 1; k + 1 < p.cornerCount; ++k) {
        const glm::dvec3 b(mesh.vertices[p.corners[k]]), c(mesh.vertices[p.corners[k + 1]]);
        const double t = 0.5 * glm::length(glm::cross(b - a, c - a));
        weighted += t * (a + b + c) / 3.0;
        area += t;
    }
    p.area = float(area);
    if (area > 0.0) p.centre = glm::vec3(weighted / area);
}

class Splitter {
public:
    Splitter(ElementMesh& e, std::vector<SplitVertex>* made) : e_(e), made_(made) {}

    uint32_t midpoint(uint32_t a, uint32_t b) {
        if (const uint32_t m = e_.midpointOf(a, b); m != ElementMesh::kNoVertex) return m;
        const uint32_t m = addVertex((e_.mesh.vertices[a] + e_.mesh.vertices[b]) * 0.5f, e_.mesh.vertexSurface[a]);
        if (made_) made_->push_back({m, {a, b, 0, 0}, 2});
        e_.midpointIndex.emplace(edgeKey(a, b), uint32_t(e_.midpoints.size()));
        e_.midpoints.push_back({a, b, m});
        return m;
    }
    uint32_t addVertex(glm::vec3 p, uint32_t surface) {
        e_.mesh.vertices.push_back(p);
        e_.mesh.vertexSurface.push_back(surface);
        return uint32_t(e_.mesh.vertices.size() - 1);
    }

    // The four children of element `p` (a copy of its Patch with new corners); weights[k][c]: child
    // k's corner c as weights of p's corners (for texture coordinates).
    std::vector<Patch> children(const Patch& p, std::vector<std::array<glm::vec4, 4>>& weights) {
        const auto& c = p.corners;
        std::vector<std::array<uint32_t, 4>> corners;
        const glm::vec4 w0(1, 0, 0, 0), w1(0, 1, 0, 0), w2(0, 0, 1, 0), w3(0, 0, 0, 1);
        if (p.cornerCount == 4) {
            const uint32_t ab = midpoint(c[0], c[1]), bc = midpoint(c[1], c[2]), cd = midpoint(c[2], c[3]),
                           da = midpoint(c[3], c[0]);
            glm::vec3 sum(0.0f);
            for (uint32_t k = 0; k < 4; ++k) sum += e_.mesh.vertices[c[k]];
            const uint32_t o = addVertex(sum * 0.25f, e_.mesh.vertexSurface[c[0]]);
            if (made_) made_->push_back({o, c, 4});
            corners = {{c[0], ab, o, da}, {ab, c[1], bc, o}, {o, bc, c[2], cd}, {da, o, cd, c[3]}};
            const glm::vec4 wab = (w0 + w1) * 0.5f, wbc = (w1 + w2) * 0.5f, wcd = (w2 + w3) * 0.5f,
                            wda = (w3 + w0) * 0.5f, wo(0.25f);
            weights = {{{w0, wab, wo, wda}}, {{wab, w1, wbc, wo}}, {{wo, wbc, w2, wcd}}, {{wda, wo, wcd, w3}}};
        } else {
            const uint32_t ab = midpoint(c[0], c[1]), bc = midpoint(c[1], c[2]), ca = midpoint(c[2], c[0]);
            corners = {{c[0], ab, ca, 0}, {ab, c[1], bc, 0}, {ca, bc, c[2], 0}, {ab, bc, ca, 0}};
            const glm::vec4 wab = (w0 + w1) * 0.5f, wbc = (w1 + w2) * 0.5f, wca = (w2 + w0) * 0.5f;
            weights = {{{w0, wab, wca, w0}}, {{wab, w1, wbc, w0}}, {{wca, wbc, w2, w0}}, {{wab, wbc, wca, w0}}};
        }
        std::vector<Patch> out;
        for (const auto& k : corners) {
            Patch child = p;
            child.corners = k;
            measure(e_.mesh, child);
            out.push_back(child);
        }
        return out;
    }

private:
    ElementMesh& e_;
    std::vector<SplitVertex>* made_;
};

}  // namespace

uint32_t ElementMesh::midpointOf(uint32_t a, uint32_t b) const {
    const auto it = midpointIndex.find(edgeKey(a, b));
    return it == midpointIndex.end() ? kNoVertex : midpoints[it->second].m;
}

ElementMesh makeElements(const PatchMesh& patches) {
    ElementMesh e;
    e.mesh = patches;
    const uint32_t n = uint32_t(patches.size());
    e.parent.resize(n);
    e.first.resize(n + 1);
    for (uint32_t i = 0; i <= n; ++i) e.first[i] = i;
    for (uint32_t i = 0; i < n; ++i) e.parent[i] = i;
    e.level.assign(n, 0);
    return e;
}

float longestEdge(const PatchMesh& mesh, uint32_t i) {
    float longest = 0.0f;
    const Patch& p = mesh.patches[i];
    for (uint32_t k = 0; k < p.polygonCount(); ++k) {
        const PatchPolygon poly = mesh.polygon(i, k);
        for (uint32_t c = 0; c < poly.cornerCount; ++c)
            longest = std::max(longest, glm::distance(mesh.vertices[poly.corners[c]],
                                                      mesh.vertices[poly.corners[(c + 1) % poly.cornerCount]]));
    }
    return longest;
}

std::vector<uint32_t> splitElements(ElementMesh& e, std::span<const uint8_t> split, std::vector<SplitVertex>* made) {
    if (split.size() != e.size())
        throw Error(strf("elements: %zu split flags for %zu elements", split.size(), e.size()));
    Splitter splitter(e, made);
    const PatchMesh& old = e.mesh;
    // Textured elements (radiosity/mesh/patch_textures.h): per element values carried to the children
    // (callers may recompute the means with texturePatches), corner texture coordinates interpolated.
    const bool textured = !old.texturing.empty();
    PatchTexturing texturing;
    std::vector<size_t> firstPolygon(old.size() + 1, 0);
    for (uint32_t i = 0; i < old.size(); ++i) firstPolygon[i + 1] = firstPolygon[i] + old.patches[i].polygonCount();
    std::vector<Patch> patches;
    std::vector<PatchPolygon> extras;
    std::vector<uint32_t> parent, first{0}, origin;
    std::vector<uint8_t> level;
    auto carry = [&](uint32_t from) {
        if (!textured) return;
        texturing.reflectance.push_back(old.texturing.reflectance[from]);
        texturing.emittedRadiance.push_back(old.texturing.emittedRadiance[from]);
        texturing.textured.push_back(old.texturing.textured[from]);
    };
    auto add = [&](Patch p, uint32_t from, uint32_t patch, uint8_t lv) {
        const uint32_t index = uint32_t(patches.size());
        if (p.extraCount > 0) {
            const uint32_t firstExtra = uint32_t(extras.size());
            for (uint32_t k = 0; k < p.extraCount; ++k) {
                PatchPolygon poly = old.extraPolygons[p.firstExtra + k];
                poly.patch = index;
                extras.push_back(poly);
            }
            p.firstExtra = firstExtra;
        }
        patches.push_back(p);
        parent.push_back(patch);
        level.push_back(lv);
        origin.push_back(from);
        carry(from);
    };
    std::vector<std::array<glm::vec4, 4>> weights;
    for (uint32_t patch = 0; patch < e.patchCount(); ++patch) {
        for (uint32_t i = e.first[patch]; i < e.first[patch + 1]; ++i) {
            const Patch& p = old.patches[i];
            if (!split[i] || p.extraCount > 0) {
                add(p, i, patch, e.level[i]);
                if (textured)
                    for (size_t k = firstPolygon[i]; k < firstPolygon[i + 1]; ++k) {
                        texturing.baseUv.push_back(old.texturing.baseUv[k]);
                        texturing.emissiveUv.push_back(old.texturing.emissiveUv[k]);
                    }
                continue;
            }
            const std::vector<Patch> children = splitter.children(p, weights);
            for (size_t k = 0; k < children.size(); ++k) {
                add(children[k], i, patch, uint8_t(e.level[i] + 1));
                if (!textured) continue;
                const auto& base = old.texturing.baseUv[firstPolygon[i]];
                const auto& emissive = old.texturing.emissiveUv[firstPolygon[i]];
                std::array<glm::vec2, 4> b{}, m{};
                for (uint32_t c = 0; c < 4; ++c)
                    for (uint32_t j = 0; j < 4; ++j) {
                        b[c] += weights[k][c][j] * base[j];
                        m[c] += weights[k][c][j] * emissive[j];
                    }
                texturing.baseUv.push_back(b);
                texturing.emissiveUv.push_back(m);
            }
        }
        first.push_back(uint32_t(patches.size()));
    }
    e.mesh.patches = std::move(patches);
    e.mesh.extraPolygons = std::move(extras);
    if (textured) e.mesh.texturing = std::move(texturing);
    e.parent = std::move(parent);
    e.first = std::move(first);
    e.level = std::move(level);
    return origin;
}

}  // namespace luz
