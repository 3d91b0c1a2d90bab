// Surfaces cut into conforming quad and triangle patch grids (see mesher.h).
#include "radiosity/mesher.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_map>

#include "core/error.h"
#include "core/strings.h"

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
    std::vector<uint32_t> edgeClass;   // per edge id
    std::vector<float> classLength;    // longest edge in each class, metres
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
    std::unordered_map<uint64_t, std::vector<std::pair<uint32_t, uint32_t>>> edgeUses;  // key -> (tri, corner)
    for (uint32_t t = 0; t < tris.size(); ++t)
        for (uint32_t k = 0; k < 3; ++k) edgeUses[edgeKey(tris[t].v[k], tris[t].v[(k + 1) % 3])].push_back({t, k});
    auto neighbour = [&](uint32_t t, uint32_t k) -> int64_t {
        const auto& uses = edgeUses[edgeKey(tris[t].v[k], tris[t].v[(k + 1) % 3])];
        if (uses.size() != 2) return -1;  // boundary or non-manifold edge
        const auto other = uses[0].first == t ? uses[1] : uses[0];
        if (other.first == t) return -1;
        // Consistent orientation: the neighbour runs the edge the other way.
        if (tris[other.first].v[other.second] != tris[t].v[(k + 1) % 3]) return -1;
        return int64_t(other.first) << 2 | other.second;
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

    // Edge classes: edges whose subdivision counts must agree.
    std::unordered_map<uint64_t, uint32_t> edgeIds;
    std::vector<float> edgeLength;
    auto edgeId = [&](uint32_t a, uint32_t b) {
        auto [it, inserted] = edgeIds.try_emplace(edgeKey(a, b), uint32_t(edgeLength.size()));
        if (inserted) edgeLength.push_back(glm::length(pm.welded[a] - pm.welded[b]));
        return it->second;
    };
    for (auto& e : pm.elements)
        for (uint32_t k = 0; k < e.count; ++k) e.edges[k] = edgeId(e.v[k], e.v[(k + 1) % e.count]);
    UnionFind classes(edgeLength.size());
    for (const auto& e : pm.elements) {
        if (e.count == 4) {
            classes.unite(e.edges[0], e.edges[2]);  // (v0,v1) ~ (v2,v3)
            classes.unite(e.edges[1], e.edges[3]);  // (v1,v2) ~ (v3,v0)
        } else {
            classes.unite(e.edges[0], e.edges[1]);
            classes.unite(e.edges[1], e.edges[2]);
        }
    }
    pm.edgeClass.resize(edgeLength.size());
    pm.classLength.assign(edgeLength.size(), 0.0f);
    for (uint32_t i = 0; i < edgeLength.size(); ++i) {
        pm.edgeClass[i] = classes.find(i);
        pm.classLength[pm.edgeClass[i]] = std::max(pm.classLength[pm.edgeClass[i]], edgeLength[i]);
    }
    return pm;
}

uint32_t divisions(const PreparedMesh& pm, uint32_t edge, float size) {
    const double n = std::ceil(double(pm.classLength[pm.edgeClass[edge]]) / double(size) - 1e-6);
    return uint32_t(std::clamp(n, 1.0, 1e6));
}

size_t countPatches(const std::vector<PreparedMesh>& meshes, float size) {
    size_t total = 0;
    for (const auto& pm : meshes)
        for (const auto& e : pm.elements) {
            const size_t a = divisions(pm, e.edges[0], size), b = divisions(pm, e.edges[1], size);
            total += e.count == 4 ? a * b : a * a;
        }
    return total;
}

// Emits the patches of one prepared mesh into `out`.
class Generator {
public:
    Generator(const PreparedMesh& pm, PatchMesh& out, float size)
        : pm_(pm), out_(out), size_(size), surfaceBase_(out.surfaceCount) {}

    void run() {
        for (const auto& e : pm_.elements) e.count == 4 ? quad(e) : triangle(e);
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
        const uint32_t nu = divisions(pm_, e.edges[0], size_), nv = divisions(pm_, e.edges[1], size_);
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
        const uint32_t n = divisions(pm_, e.edges[0], size_);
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

    const PreparedMesh& pm_;
    PatchMesh& out_;
    float size_;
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

    float size = options.patchSize;
    if (!(size > 0.0f)) {
        // The largest patch count not above maxPatches: count(size) falls as size grows, so
        // bisect on size between a patch per element and sqrt(area / maxPatches) / 4.
        const uint32_t target = std::max<uint32_t>(options.maxPatches, 1);
        float lo = float(std::sqrt(area / target)) * 0.25f, hi = diagonal * 2.0f;
        if (countPatches(prepared, hi) > target) size = hi;  // even one patch per element is too many
        else {
            for (int it = 0; it < 40; ++it) {
                const float mid = 0.5f * (lo + hi);
                (countPatches(prepared, mid) > target ? lo : hi) = mid;
            }
            size = hi;
        }
    }
    const size_t count = countPatches(prepared, size);
    if (count > options.hardPatchLimit)
        throw Error(strf("%s: patch size %g m gives %zu patches, above the limit of %zu (raise --patch-size)",
                         scene.source.string().c_str(), double(size), count, options.hardPatchLimit));

    PatchMesh out;
    out.degenerateTrianglesDropped = degenerate;
    out.patches.reserve(count);
    for (const auto& pm : prepared) Generator(pm, out, size).run();
    return out;
}

}  // namespace luz
