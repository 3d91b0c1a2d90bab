// Surfaces cut into conforming quad and triangle patch grids (see mesher.h).
#include "radiosity/mesh/mesher.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <unordered_map>

#include "core/error.h"
#include "core/strings.h"
#include "radiosity/mesh/clustering.h"
#include "radiosity/mesh/contacts.h"
#include "radiosity/mesh/grouping.h"
#include "radiosity/mesh/patch_textures.h"

namespace luz {
namespace {

// Neighbouring triangles whose normals differ by less than this belong to one surface.
const float kCreaseCos = std::cos(glm::radians(20.0f));
// Two triangles are merged into one quad only when (nearly) coplanar.
const float kQuadCoplanarCos = std::cos(glm::radians(1.0f));

struct UnionFind {
    std::vector<uint32_t> parent;
    explicit UnionFind(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
    uint32_t find(uint32_t x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
    }
    void unite(uint32_t a, uint32_t b) {
        a = find(a), b = find(b);
        if (a != b) parent[std::max(a, b)] = std::min(a, b);  // deterministic roots
    }
};

uint64_t edgeKey(uint32_t a, uint32_t b) { return a < b ? (uint64_t(a) << 32) | b : (uint64_t(b) << 32) | a; }

struct Element {
    std::array<uint32_t, 4> v{};  // welded vertex ids, counter-clockwise
    uint32_t count = 3;
    uint32_t surface = 0;         // local to its PreparedMesh
    std::array<uint32_t, 4> edges{};  // edge ids: (v0,v1), (v1,v2), (v2,v3|v0), (v3,v0)
};

// One side of one primitive, welded and grouped into surfaces, independent of the patch size.
struct PreparedMesh {
    uint32_t material = 0;
    std::vector<glm::vec3> welded;
    std::vector<Element> elements;
    uint32_t surfaceCount = 0;
    std::vector<float> edgeLength;     // per edge id, metres
    std::vector<float> elementLength;  // per element: its longest edge, metres
    std::optional<ElementGrouper> grouper;  // the elements' areas, normals and adjacency
};

constexpr uint32_t kNoGroup = UINT32_MAX;

// How one prepared mesh is cut at one patch size. Elements no longer than the size are "small"
// and grouped (grouping.h); the others are cut into grids whose counts belong to edge classes
// (edges that must agree: opposite sides of a quad, all sides of a triangle, both uses of an
// edge) formed over the large elements only, so small triangles neither take a large
// neighbour's subdivision nor pass it on. A small element's edge shared with a large one is
// split as the large one splits it (the small element is then fanned from its centroid), so
// grouped and gridded regions still meet without T-junctions.
struct Plan {
    std::vector<uint32_t> divisions;  // per edge id
    std::vector<uint32_t> group;      // per element: its group, kNoGroup for a large element
    uint32_t groupCount = 0;
    size_t patches = 0;
};

struct Welder {
    std::unordered_map<uint64_t, uint32_t> map;
    float quantum;
    uint64_t key(const glm::vec3& p) const {
        auto q = [&](float x) { return uint64_t(int64_t(std::llround(double(x) / quantum)) & 0x1FFFFF); };
        return q(p.x) | (q(p.y) << 21) | (q(p.z) << 42);
    }
};

std::vector<uint32_t> weld(const TriangleMesh& mesh, float quantum, std::vector<glm::vec3>& out) {
    // Exact-position welding on a fine grid (quantum = scene diagonal * 1e-6); the grid hash may
    // collide, so a hit is accepted only when the positions really are within a quantum.
    std::unordered_multimap<uint64_t, uint32_t> map;
    Welder w{{}, quantum};
    std::vector<uint32_t> remap(mesh.positions.size());
    for (size_t i = 0; i < mesh.positions.size(); ++i) {
        const glm::vec3& p = mesh.positions[i];
        const uint64_t k = w.key(p);
        uint32_t found = UINT32_MAX;
        auto [lo, hi] = map.equal_range(k);
        for (auto it = lo; it != hi; ++it)
            if (glm::all(glm::lessThanEqual(glm::abs(out[it->second] - p), glm::vec3(quantum)))) found = it->second;
        if (found == UINT32_MAX) {
            found = uint32_t(out.size());
            out.push_back(p);
            map.emplace(k, found);
        }
        remap[i] = found;
    }
    return remap;
}

PreparedMesh prepare(const TriangleMesh& mesh, bool backSide, float quantum, float minArea, size_t* degenerate) {
    PreparedMesh pm;
    pm.material = mesh.material;
    const auto remap = weld(mesh, quantum, pm.welded);

    struct Tri {
        std::array<uint32_t, 3> v;
        glm::vec3 n;
    };
    std::vector<Tri> tris;
    for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
        std::array<uint32_t, 3> v = {remap[mesh.indices[t]], remap[mesh.indices[t + 1]], remap[mesh.indices[t + 2]]};
        if (backSide) std::swap(v[1], v[2]);
        const glm::vec3 c = glm::cross(pm.welded[v[1]] - pm.welded[v[0]], pm.welded[v[2]] - pm.welded[v[0]]);
        const float area = 0.5f * glm::length(c);
        if (v[0] == v[1] || v[1] == v[2] || v[0] == v[2] || !(area > minArea)) {
            if (degenerate) ++*degenerate;
            continue;
        }
        tris.push_back({v, c / (2.0f * area)});
    }

    // Adjacency: an edge used once in each direction joins two triangles.
    // (A sorted list rather than a hash map of vectors: models of 100k triangles come here.)
    struct EdgeUse {
        uint64_t key;
        uint32_t tri, corner;
        bool operator<(const EdgeUse& o) const { return key != o.key ? key < o.key : tri != o.tri ? tri < o.tri : corner < o.corner; }
    };
    std::vector<EdgeUse> uses;
    uses.reserve(tris.size() * 3);
    for (uint32_t t = 0; t < tris.size(); ++t)
        for (uint32_t k = 0; k < 3; ++k) uses.push_back({edgeKey(tris[t].v[k], tris[t].v[(k + 1) % 3]), t, k});
    std::sort(uses.begin(), uses.end());
    std::vector<int64_t> mate(tris.size() * 3, -1);  // (tri << 2 | corner) across an edge used exactly twice
    for (size_t a = 0; a < uses.size();) {
        size_t b = a;
        while (b < uses.size() && uses[b].key == uses[a].key) ++b;
        if (b - a == 2 && uses[a].tri != uses[a + 1].tri) {
            mate[size_t(uses[a].tri) * 3 + uses[a].corner] = int64_t(uses[a + 1].tri) << 2 | uses[a + 1].corner;
            mate[size_t(uses[a + 1].tri) * 3 + uses[a + 1].corner] = int64_t(uses[a].tri) << 2 | uses[a].corner;
        }
        a = b;
    }
    auto neighbour = [&](uint32_t t, uint32_t k) -> int64_t {
        const int64_t other = mate[size_t(t) * 3 + k];  // -1: boundary or non-manifold edge
        if (other < 0) return -1;
        // Consistent orientation: the neighbour runs the edge the other way.
        if (tris[size_t(other >> 2)].v[other & 3] != tris[t].v[(k + 1) % 3]) return -1;
        return other;
    };

    UnionFind surfaces(tris.size());
    for (uint32_t t = 0; t < tris.size(); ++t)
        for (uint32_t k = 0; k < 3; ++k) {
            const int64_t nb = neighbour(t, k);
            if (nb >= 0 && glm::dot(tris[t].n, tris[size_t(nb >> 2)].n) > kCreaseCos) surfaces.unite(t, uint32_t(nb >> 2));
        }
    std::unordered_map<uint32_t, uint32_t> surfaceIds;
    std::vector<uint32_t> surfaceOf(tris.size());
    for (uint32_t t = 0; t < tris.size(); ++t) {
        auto [it, inserted] = surfaceIds.try_emplace(surfaces.find(t), uint32_t(surfaceIds.size()));
        surfaceOf[t] = it->second;
    }
    pm.surfaceCount = uint32_t(surfaceIds.size());

    // Quads: a triangle pairs with the neighbour across its longest edge when that edge is the
    // neighbour's longest too (the diagonal of a split quad), they are coplanar and convex.
    auto len2 = [&](uint32_t t, uint32_t k) {
        const glm::vec3 d = pm.welded[tris[t].v[(k + 1) % 3]] - pm.welded[tris[t].v[k]];
        return glm::dot(d, d);
    };
    auto longest = [&](uint32_t t) {
        uint32_t best = 0;
        for (uint32_t k = 1; k < 3; ++k)
            if (len2(t, k) > len2(t, best)) best = k;
        return best;
    };
    std::vector<bool> used(tris.size(), false);
    for (uint32_t t = 0; t < tris.size(); ++t) {
        if (used[t]) continue;
        const uint32_t k = longest(t);
        const int64_t nb = neighbour(t, k);
        bool paired = false;
        if (nb >= 0) {
            const uint32_t o = uint32_t(nb >> 2), ok = uint32_t(nb & 3);
            if (!used[o] && longest(o) == ok && surfaceOf[o] == surfaceOf[t] &&
                glm::dot(tris[t].n, tris[o].n) > kQuadCoplanarCos) {
                // t = (p, q, r) with shared edge (q, r) after rotation; o contributes s.
                const uint32_t p = tris[t].v[(k + 2) % 3], q = tris[t].v[k], r = tris[t].v[(k + 1) % 3];
                const uint32_t s = tris[o].v[(ok + 2) % 3];
                const std::array<uint32_t, 4> quad = {p, q, s, r};
                bool convex = true;
                const glm::vec3 n = tris[t].n + tris[o].n;
                for (int c = 0; c < 4; ++c) {
                    const glm::vec3 a = pm.welded[quad[c]], b = pm.welded[quad[(c + 1) % 4]], d = pm.welded[quad[(c + 2) % 4]];
                    if (glm::dot(glm::cross(b - a, d - b), n) <= 0.0f) convex = false;
                }
                if (convex) {
                    Element e;
                    e.v = quad;
                    e.count = 4;
                    e.surface = surfaceOf[t];
                    pm.elements.push_back(e);
                    used[t] = used[o] = paired = true;
                }
            }
        }
        if (!paired) {
            Element e;
            e.v = {tris[t].v[0], tris[t].v[1], tris[t].v[2], 0};
            e.count = 3;
            e.surface = surfaceOf[t];
            pm.elements.push_back(e);
            used[t] = true;
        }
    }

    // Edge ids (both uses of an edge share one) and lengths.
    std::unordered_map<uint64_t, uint32_t> edgeIds;
    auto edgeId = [&](uint32_t a, uint32_t b) {
        auto [it, inserted] = edgeIds.try_emplace(edgeKey(a, b), uint32_t(pm.edgeLength.size()));
        if (inserted) pm.edgeLength.push_back(glm::length(pm.welded[a] - pm.welded[b]));
        return it->second;
    };
    for (auto& e : pm.elements) {
        float longestEdge = 0.0f;
        for (uint32_t k = 0; k < e.count; ++k) {
            e.edges[k] = edgeId(e.v[k], e.v[(k + 1) % e.count]);
            longestEdge = std::max(longestEdge, pm.edgeLength[e.edges[k]]);
        }
        pm.elementLength.push_back(longestEdge);
    }
    std::vector<GroupElement> groupElements;
    groupElements.reserve(pm.elements.size());
    for (const Element& e : pm.elements) groupElements.push_back({e.v, e.count, e.surface});
    pm.grouper.emplace(pm.welded, groupElements);
    return pm;
}

Plan makePlan(const PreparedMesh& pm, float size) {
    Plan plan;
    const size_t edges = pm.edgeLength.size();
    UnionFind classes(edges);
    std::vector<bool> large(edges, false);
    std::vector<uint8_t> small(pm.elements.size(), 0);
    bool anySmall = false;
    for (uint32_t i = 0; i < pm.elements.size(); ++i) {
        const Element& e = pm.elements[i];
        if (pm.elementLength[i] <= size) {
            small[i] = 1;
            anySmall = true;
            continue;
        }
        for (uint32_t k = 0; k < e.count; ++k) large[e.edges[k]] = true;
        if (e.count == 4) {
            classes.unite(e.edges[0], e.edges[2]);  // (v0,v1) ~ (v2,v3)
            classes.unite(e.edges[1], e.edges[3]);  // (v1,v2) ~ (v3,v0)
        } else {
            classes.unite(e.edges[0], e.edges[1]);
            classes.unite(e.edges[1], e.edges[2]);
        }
    }
    std::vector<float> classLength(edges, 0.0f);
    for (uint32_t i = 0; i < edges; ++i)
        if (large[i]) classLength[classes.find(i)] = std::max(classLength[classes.find(i)], pm.edgeLength[i]);
    plan.divisions.assign(edges, 1u);
    for (uint32_t i = 0; i < edges; ++i)
        if (large[i]) {
            const double n = std::ceil(double(classLength[classes.find(i)]) / double(size) - 1e-6);
            plan.divisions[i] = uint32_t(std::clamp(n, 1.0, 1e6));
        }
    plan.group.assign(pm.elements.size(), kNoGroup);
    static_assert(kNoGroup == kUngrouped);
    for (uint32_t i = 0; i < pm.elements.size(); ++i) {
        if (pm.elementLength[i] <= size) continue;
        const Element& e = pm.elements[i];
        const size_t a = plan.divisions[e.edges[0]], b = plan.divisions[e.edges[1]];
        plan.patches += e.count == 4 ? a * b : a * a;
    }
    if (anySmall) {
        GroupingSettings settings;
        settings.size = size;
        plan.group = pm.grouper->group(small, settings, &plan.groupCount);
        plan.patches += plan.groupCount;
    }
    return plan;
}

size_t countPatches(const std::vector<PreparedMesh>& meshes, float size) {
    size_t total = 0;
    for (const auto& pm : meshes) total += makePlan(pm, size).patches;
    return total;
}

// countPatches without running the grouping: the large elements' grids exactly, the small
// elements' groups estimated from their area (groups fill about 60 % of size^2 on average).
// Whether any element is small at this size goes to *anySmall.
size_t estimatePatches(const std::vector<PreparedMesh>& meshes, float size, bool* anySmall) {
    size_t total = 0;
    for (const auto& pm : meshes) {
        std::vector<double> smallArea(pm.surfaceCount, 0.0);
        UnionFind classes(pm.edgeLength.size());
        std::vector<bool> large(pm.edgeLength.size(), false);
        for (uint32_t i = 0; i < pm.elements.size(); ++i) {
            const Element& e = pm.elements[i];
            if (pm.elementLength[i] <= size) {
                const auto& w = pm.welded;
                double a = 0.5 * glm::length(glm::cross(w[e.v[1]] - w[e.v[0]], w[e.v[2]] - w[e.v[0]]));
                if (e.count == 4) a += 0.5 * glm::length(glm::cross(w[e.v[2]] - w[e.v[0]], w[e.v[3]] - w[e.v[0]]));
                smallArea[e.surface] += a;
                *anySmall = true;
                continue;
            }
            for (uint32_t k = 0; k < e.count; ++k) large[e.edges[k]] = true;
            if (e.count == 4) {
                classes.unite(e.edges[0], e.edges[2]);
                classes.unite(e.edges[1], e.edges[3]);
            } else {
                classes.unite(e.edges[0], e.edges[1]);
                classes.unite(e.edges[1], e.edges[2]);
            }
        }
        std::vector<float> classLength(pm.edgeLength.size(), 0.0f);
        for (uint32_t i = 0; i < pm.edgeLength.size(); ++i)
            if (large[i]) classLength[classes.find(i)] = std::max(classLength[classes.find(i)], pm.edgeLength[i]);
        auto divisions = [&](uint32_t edge) {
            const double n = std::ceil(double(classLength[classes.find(edge)]) / double(size) - 1e-6);
            return size_t(std::clamp(n, 1.0, 1e6));
        };
        for (uint32_t i = 0; i < pm.elements.size(); ++i) {
            if (pm.elementLength[i] <= size) continue;
            const Element& e = pm.elements[i];
            const size_t a = divisions(e.edges[0]), b = divisions(e.edges[1]);
            total += e.count == 4 ? a * b : a * a;
        }
        for (double a : smallArea)
            if (a > 0.0) total += size_t(std::ceil(a / (0.6 * double(size) * double(size))));
    }
    return total;
}

// Emits the patches of one prepared mesh into `out`.
class Generator {
public:
    Generator(const PreparedMesh& pm, PatchMesh& out, const Plan& plan)
        : pm_(pm), out_(out), plan_(plan), surfaceBase_(out.surfaceCount) {}

    void run() {
        std::vector<std::vector<uint32_t>> members(plan_.groupCount);
        for (uint32_t i = 0; i < pm_.elements.size(); ++i)
            if (plan_.group[i] != kNoGroup) members[plan_.group[i]].push_back(i);
        // Patches in element order: a large element's grid, or a group at its first element.
        for (uint32_t i = 0; i < pm_.elements.size(); ++i) {
            const Element& e = pm_.elements[i];
            const uint32_t g = plan_.group[i];
            if (g == kNoGroup) e.count == 4 ? quad(e) : triangle(e);
            else if (members[g].front() == i) group(members[g]);
        }
        out_.surfaceCount += pm_.surfaceCount;
    }

private:
    struct Key {
        uint32_t surface, a, b, k;
        bool operator==(const Key&) const = default;
    };
    struct KeyHash {
        size_t operator()(const Key& k) const {
            return std::hash<uint64_t>()((uint64_t(k.surface) << 40) ^ (uint64_t(k.a) << 20) ^ k.b ^ (uint64_t(k.k) << 52));
        }
    };

    uint32_t addVertex(uint32_t surface, const glm::vec3& p) {
        out_.vertices.push_back(p);
        out_.vertexSurface.push_back(surfaceBase_ + surface);
        return uint32_t(out_.vertices.size() - 1);
    }
    uint32_t corner(uint32_t surface, uint32_t v) {
        auto [it, inserted] = shared_.try_emplace(Key{surface, v, UINT32_MAX, 0}, 0u);
        if (inserted) it->second = addVertex(surface, pm_.welded[v]);
        return it->second;
    }
    // Point k of n along edge (a, b), computed from the lower vertex id so both elements that
    // share the edge get the bitwise-same point and the same vertex.
    uint32_t edgePoint(uint32_t surface, uint32_t a, uint32_t b, uint32_t k, uint32_t n) {
        if (k == 0) return corner(surface, a);
        if (k == n) return corner(surface, b);
        if (a > b) std::swap(a, b), k = n - k;
        auto [it, inserted] = shared_.try_emplace(Key{surface, a, b, k}, 0u);
        if (inserted) {
            const float t = float(k) / float(n);
            it->second = addVertex(surface, pm_.welded[a] + (pm_.welded[b] - pm_.welded[a]) * t);
        }
        return it->second;
    }
    void emit(const Element& e, std::array<uint32_t, 4> c, uint32_t count) {
        Patch p;
        p.corners = c;
        p.cornerCount = count;
        p.surface = surfaceBase_ + e.surface;
        p.material = pm_.material;
        const auto& v = out_.vertices;
        if (count == 4) {
            const glm::vec3 cr = glm::cross(v[c[2]] - v[c[0]], v[c[3]] - v[c[1]]);
            p.area = 0.5f * glm::length(cr);
            const float a1 = 0.5f * glm::length(glm::cross(v[c[1]] - v[c[0]], v[c[2]] - v[c[0]]));
            const float a2 = 0.5f * glm::length(glm::cross(v[c[2]] - v[c[0]], v[c[3]] - v[c[0]]));
            const glm::vec3 g1 = (v[c[0]] + v[c[1]] + v[c[2]]) / 3.0f, g2 = (v[c[0]] + v[c[2]] + v[c[3]]) / 3.0f;
            p.centre = (a1 + a2) > 0.0f ? (a1 * g1 + a2 * g2) / (a1 + a2) : g1;
            p.normal = cr / (2.0f * p.area);
        } else {
            const glm::vec3 cr = glm::cross(v[c[1]] - v[c[0]], v[c[2]] - v[c[0]]);
            p.area = 0.5f * glm::length(cr);
            p.centre = (v[c[0]] + v[c[1]] + v[c[2]]) / 3.0f;
            p.normal = cr / (2.0f * p.area);
        }
        if (!(p.area > 0.0f) || !std::isfinite(p.area)) return;  // cannot happen for valid elements
        out_.patches.push_back(p);
    }
    void quad(const Element& e) {
        const uint32_t nu = plan_.divisions[e.edges[0]], nv = plan_.divisions[e.edges[1]];
        const auto& w = pm_.welded;
        const glm::vec3 a = w[e.v[0]], b = w[e.v[1]], c = w[e.v[2]], d = w[e.v[3]];
        std::vector<uint32_t> grid(size_t(nu + 1) * (nv + 1));
        auto at = [&](uint32_t i, uint32_t j) -> uint32_t& { return grid[size_t(j) * (nu + 1) + i]; };
        for (uint32_t j = 0; j <= nv; ++j)
            for (uint32_t i = 0; i <= nu; ++i) {
                if (j == 0) at(i, j) = edgePoint(e.surface, e.v[0], e.v[1], i, nu);
                else if (j == nv) at(i, j) = edgePoint(e.surface, e.v[3], e.v[2], i, nu);
                else if (i == 0) at(i, j) = edgePoint(e.surface, e.v[0], e.v[3], j, nv);
                else if (i == nu) at(i, j) = edgePoint(e.surface, e.v[1], e.v[2], j, nv);
                else {
                    const float s = float(i) / float(nu), t = float(j) / float(nv);
                    at(i, j) = addVertex(e.surface, (1 - s) * (1 - t) * a + s * (1 - t) * b + s * t * c + (1 - s) * t * d);
                }
            }
        for (uint32_t j = 0; j < nv; ++j)
            for (uint32_t i = 0; i < nu; ++i) emit(e, {at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)}, 4);
    }
    void triangle(const Element& e) {
        const uint32_t n = plan_.divisions[e.edges[0]];
        const auto& w = pm_.welded;
        const glm::vec3 a = w[e.v[0]], b = w[e.v[1]], c = w[e.v[2]];
        // Barycentric grid: point (i, j) = a + i/n (b - a) + j/n (c - a), i + j <= n.
        std::vector<uint32_t> grid(size_t(n + 1) * (n + 1), UINT32_MAX);
        auto at = [&](uint32_t i, uint32_t j) -> uint32_t& { return grid[size_t(j) * (n + 1) + i]; };
        for (uint32_t j = 0; j <= n; ++j)
            for (uint32_t i = 0; i + j <= n; ++i) {
                if (j == 0) at(i, j) = edgePoint(e.surface, e.v[0], e.v[1], i, n);
                else if (i == 0) at(i, j) = edgePoint(e.surface, e.v[0], e.v[2], j, n);
                else if (i + j == n) at(i, j) = edgePoint(e.surface, e.v[1], e.v[2], j, n);
                else at(i, j) = addVertex(e.surface, a + (b - a) * (float(i) / float(n)) + (c - a) * (float(j) / float(n)));
            }
        for (uint32_t j = 0; j < n; ++j)
            for (uint32_t i = 0; i + j < n; ++i) {
                emit(e, {at(i, j), at(i + 1, j), at(i, j + 1), 0}, 3);
                if (i + j + 1 < n) emit(e, {at(i + 1, j), at(i + 1, j + 1), at(i, j + 1), 0}, 3);
            }
    }

    // The polygons of a group of small elements as one patch. An element whose edge a large
    // neighbour splits is fanned from its centroid over the split points (no T-junction).
    void group(const std::vector<uint32_t>& elements) {
        std::vector<PatchPolygon> polygons;
        const uint32_t surface = pm_.elements[elements.front()].surface;
        for (uint32_t i : elements) {
            const Element& e = pm_.elements[i];
            bool split = false;
            for (uint32_t k = 0; k < e.count; ++k) split = split || plan_.divisions[e.edges[k]] > 1;
            if (!split) {
                PatchPolygon p;
                p.cornerCount = e.count;
                for (uint32_t k = 0; k < e.count; ++k) p.corners[k] = corner(surface, e.v[k]);
                polygons.push_back(p);
                continue;
            }
            std::vector<uint32_t> loop;
            glm::vec3 centroid(0.0f);
            for (uint32_t k = 0; k < e.count; ++k) {
                const uint32_t a = e.v[k], b = e.v[(k + 1) % e.count], n = plan_.divisions[e.edges[k]];
                for (uint32_t t = 0; t < n; ++t) loop.push_back(edgePoint(surface, a, b, t, n));
                centroid += pm_.welded[a];
            }
            const uint32_t apex = addVertex(surface, centroid / float(e.count));
            for (size_t k = 0; k < loop.size(); ++k) {
                PatchPolygon p;
                p.cornerCount = 3;
                p.corners = {apex, loop[k], loop[(k + 1) % loop.size()], 0};
                polygons.push_back(p);
            }
        }
        if (polygons.size() == 1) {
            emit(pm_.elements[elements.front()], polygons[0].corners, polygons[0].cornerCount);
            return;
        }
        // Area, area-weighted normal and centroid over the polygons (quads as two triangles).
        const auto& v = out_.vertices;
        double area = 0.0;
        glm::dvec3 normal(0.0), centroid(0.0);
        for (const PatchPolygon& p : polygons)
            for (uint32_t k = 1; k + 1 < p.cornerCount; ++k) {
                const glm::dvec3 a(v[p.corners[0]]), b(v[p.corners[k]]), c(v[p.corners[k + 1]]);
                const glm::dvec3 cr = glm::cross(b - a, c - a);
                const double t = 0.5 * glm::length(cr);
                area += t;
                normal += cr;
                centroid += t * (a + b + c) / 3.0;
            }
        if (!(area > 0.0) || !(glm::length(normal) > 0.0)) return;  // cannot happen for valid elements
        centroid /= area;
        // The hemicube sits on the patch: at the point of a member nearest the centroid.
        glm::dvec3 centre(v[polygons[0].corners[0]]);
        double nearest = std::numeric_limits<double>::max();
        for (const PatchPolygon& p : polygons)
            for (uint32_t k = 1; k + 1 < p.cornerCount; ++k) {
                const glm::dvec3 q = closestPointOnTriangle(centroid, glm::dvec3(v[p.corners[0]]),
                                                            glm::dvec3(v[p.corners[k]]), glm::dvec3(v[p.corners[k + 1]]));
                const double d = glm::dot(q - centroid, q - centroid);
                if (d < nearest) nearest = d, centre = q;
            }
        Patch patch;
        patch.corners = polygons[0].corners;
        patch.cornerCount = polygons[0].cornerCount;
        patch.surface = surfaceBase_ + surface;
        patch.material = pm_.material;
        patch.centre = glm::vec3(centre);
        patch.normal = glm::vec3(glm::normalize(normal));
        patch.area = float(area);
        patch.firstExtra = uint32_t(out_.extraPolygons.size());
        patch.extraCount = uint32_t(polygons.size() - 1);
        const uint32_t index = uint32_t(out_.patches.size());
        for (size_t k = 1; k < polygons.size(); ++k) {
            polygons[k].patch = index;
            out_.extraPolygons.push_back(polygons[k]);
        }
        out_.patches.push_back(patch);
        ++out_.groupedPatches;
        out_.groupedPolygons += polygons.size();
    }

    const PreparedMesh& pm_;
    PatchMesh& out_;
    const Plan& plan_;
    uint32_t surfaceBase_;
    std::unordered_map<Key, uint32_t, KeyHash> shared_;
};

}  // namespace

PatchMesh meshScene(const Scene& scene, const MeshingOptions& options) {
    const float diagonal = std::max(scene.bounds.diagonal(), 1e-30f);
    const float quantum = diagonal * 1e-6f;
    const float minArea = diagonal * diagonal * 1e-14f;
    std::vector<PreparedMesh> prepared;
    size_t degenerate = 0;
    double area = 0.0;
    for (const auto& mesh : scene.meshes) {
        const bool twoSided = scene.materials.at(mesh.material).doubleSided;
        prepared.push_back(prepare(mesh, false, quantum, minArea, &degenerate));
        if (twoSided) prepared.push_back(prepare(mesh, true, quantum, minArea, nullptr));
    }
    for (const auto& pm : prepared)
        for (const auto& e : pm.elements) {
            const auto& w = pm.welded;
            area += 0.5 * glm::length(glm::cross(w[e.v[1]] - w[e.v[0]], w[e.v[2]] - w[e.v[0]]));
            if (e.count == 4) area += 0.5 * glm::length(glm::cross(w[e.v[2]] - w[e.v[0]], w[e.v[3]] - w[e.v[0]]));
        }
    if (!(area > 0.0)) throw Error(scene.source.string() + ": no surface with a non-zero area to cut into patches");

    // The largest patch count not above a target: count(size) falls as size grows, so bisect on
    // size between a patch per element and sqrt(area / target) / 4. With small elements grouped,
    // the count is estimated during the bisection (grouping is the expensive part) and then made
    // exact by a short geometric bisection around it.
    const auto sizeFor = [&](uint32_t target) {
        target = std::max<uint32_t>(target, 1);
        float size;
        float lo = float(std::sqrt(area / target)) * 0.25f, hi = diagonal * 2.0f;
        bool unusedSmall = false;
        if (estimatePatches(prepared, hi, &unusedSmall) > target) size = hi;  // even the coarsest is too many
        else {
            for (int it = 0; it < 40; ++it) {
                const float mid = 0.5f * (lo + hi);
                (estimatePatches(prepared, mid, &unusedSmall) > target ? lo : hi) = mid;
            }
            size = hi;
        }
        bool grouping = false;
        estimatePatches(prepared, size, &grouping);
        if (grouping) {
            // Bracket [lo, hi] with count(lo) > target >= count(hi), then bisect to 2 %.
            lo = hi = size;
            for (int it = 0; it < 30 && countPatches(prepared, hi) > target; ++it) lo = hi, hi *= 1.25f;
            if (lo == hi)
                for (int it = 0; it < 30 && countPatches(prepared, lo) <= target; ++it) hi = lo, lo /= 1.25f;
            while (hi > lo * 1.02f) {
                const float mid = std::sqrt(lo * hi);
                (countPatches(prepared, mid) > target ? lo : hi) = mid;
            }
            size = hi;
        }
        return size;
    };
    const bool budgeted = !(options.patchSize > 0.0f);
    // More separate surfaces than the budget (a CAD assembly of hundreds of parts): even the
    // coarsest patch size leaves one patch or more per surface, above the budget. Then large
    // surfaces are cut at the budget's mean patch size, sqrt(area / budget), small ones grouped
    // as usual, contacts resolved, and the patches clustered across surfaces down to the budget
    // (clustering.h), the clusters at most 4 such sizes across.
    const auto cluster = [&](PatchMesh& out) {
        ClusteringSettings settings;
        settings.targetPatches = options.maxPatches;
        settings.maxExtent = 4.0f * float(std::sqrt(area / double(options.maxPatches)));
        clusterPatches(scene, out, settings);
    };
    // The mesh at one patch size, contacts resolved; count: the patches before the cuts.
    const auto meshAt = [&](float size, const char* before, const char* remedy, size_t& count) {
        count = countPatches(prepared, size);
        if (count > options.hardPatchLimit)
            throw Error(strf("%s: patch size %g m gives %zu patches%s, above the limit of %zu%s",
                             scene.source.string().c_str(), double(size), count, before, options.hardPatchLimit,
                             remedy));
        PatchMesh out;
        out.degenerateTrianglesDropped = degenerate;
        out.patches.reserve(count);
        for (const auto& pm : prepared) Generator(pm, out, makePlan(pm, size)).run();
        if (options.resolveContacts) out.contacts = resolveContacts(scene, out);
        return out;
    };
    if (budgeted && countPatches(prepared, diagonal * 2.0f) > options.maxPatches) {
        size_t count = 0;
        PatchMesh out = meshAt(float(std::sqrt(area / double(options.maxPatches))), " before clustering", "", count);
        cluster(out);
        texturePatches(scene, out);
        return out;
    }
    uint32_t target = options.maxPatches;
    for (int attempt = 0;; ++attempt) {
        const float size = budgeted ? sizeFor(target) : options.patchSize;
        size_t count = 0;
        PatchMesh out = meshAt(size, "", " (raise --patch-size)", count);
        // Cuts along contacts add patches: shrink the budget for the grid until the total fits.
        // Texture means come last, over the final (cut, culled) patches.
        uint32_t next = target;
        if (budgeted && out.size() > options.maxPatches && attempt < 4 && count > 1) {
            const uint32_t added = uint32_t(std::min<size_t>(out.size() - count, options.maxPatches));
            next = std::max<uint32_t>(1, std::min(target - 1, options.maxPatches - added));
        }
        if (next >= target) {
            // Still above the budget after the contact cuts: cluster the rest away.
            if (budgeted && out.size() > options.maxPatches) cluster(out);
            texturePatches(scene, out);
            return out;
        }
        target = next;
    }
}

}  // namespace luz
