// Patches split along contacts and hidden patches culled (Baum, Mann, Smith & Winget 1991; see contacts.h).
#include "radiosity/mesh/contacts.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <memory>
#include <unordered_map>

#include <tbb/parallel_for.h>

#include "raytrace/accel/accel.h"

namespace luz {
namespace {

// Rays per hidden test: a patch is culled only when all of them meet back faces.
constexpr uint32_t kHiddenRays = 48;
// A triangle within 2 degrees of a patch's plane never cuts it (the mesher merges quads within 1).
const double kParallelCos = std::cos(2.0 * std::numbers::pi / 180.0);

struct SceneTriangle {
    std::array<glm::dvec3, 3> p;
    glm::dvec3 lo, hi;
    bool doubleSided = false;
};

std::vector<SceneTriangle> sceneTriangles(const Scene& scene, double minArea) {
    std::vector<SceneTriangle> out;
    for (const auto& mesh : scene.meshes) {
        const bool doubleSided = scene.materials.at(mesh.material).doubleSided;
        for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
            SceneTriangle tri;
            for (int k = 0; k < 3; ++k) tri.p[size_t(k)] = glm::dvec3(mesh.positions.at(mesh.indices[t + size_t(k)]));
            if (!(0.5 * glm::length(glm::cross(tri.p[1] - tri.p[0], tri.p[2] - tri.p[0])) > minArea)) continue;
            tri.lo = glm::min(tri.p[0], glm::min(tri.p[1], tri.p[2]));
            tri.hi = glm::max(tri.p[0], glm::max(tri.p[1], tri.p[2]));
            tri.doubleSided = doubleSided;
            out.push_back(tri);
        }
    }
    return out;
}

// Uniform grid of triangle boxes: which triangles may touch a box.
class TriangleGrid {
public:
    TriangleGrid(const std::vector<SceneTriangle>& tris, const Bounds& bounds) : tris_(tris) {
        lo_ = glm::dvec3(bounds.min);
        const glm::dvec3 extent = glm::max(glm::dvec3(bounds.max) - lo_, glm::dvec3(1e-30));
        const int r = std::clamp(int(std::ceil(std::cbrt(double(tris.size())))), 1, 64);
        res_ = glm::ivec3(r);
        cell_ = extent / double(r);
        cells_.resize(size_t(r) * r * r);
        for (uint32_t i = 0; i < tris.size(); ++i) {
            const glm::ivec3 a = cellOf(tris[i].lo), b = cellOf(tris[i].hi);
            for (int z = a.z; z <= b.z; ++z)
                for (int y = a.y; y <= b.y; ++y)
                    for (int x = a.x; x <= b.x; ++x) cells_[index(x, y, z)].push_back(i);
        }
    }
    // Triangles whose boxes overlap [lo, hi], ascending, each once.
    std::vector<uint32_t> query(const glm::dvec3& lo, const glm::dvec3& hi) const {
        std::vector<uint32_t> out;
        const glm::ivec3 a = cellOf(lo), b = cellOf(hi);
        for (int z = a.z; z <= b.z; ++z)
            for (int y = a.y; y <= b.y; ++y)
                for (int x = a.x; x <= b.x; ++x)
                    for (uint32_t t : cells_[index(x, y, z)])
                        if (glm::all(glm::lessThanEqual(tris_[t].lo, hi)) && glm::all(glm::lessThanEqual(lo, tris_[t].hi)))
                            out.push_back(t);
        std::sort(out.begin(), out.end());
        out.erase(std::unique(out.begin(), out.end()), out.end());
        return out;
    }

private:
    glm::ivec3 cellOf(const glm::dvec3& p) const {
        return glm::clamp(glm::ivec3(glm::floor((p - lo_) / cell_)), glm::ivec3(0), res_ - 1);
    }
    size_t index(int x, int y, int z) const { return (size_t(z) * res_.y + y) * res_.x + x; }

    const std::vector<SceneTriangle>& tris_;
    glm::dvec3 lo_, cell_;
    glm::ivec3 res_;
    std::vector<std::vector<uint32_t>> cells_;
};

// A cut: the contact segment [point, end] in the patch's plane, `normal` (in the plane) across it.
// It splits, along its whole line, only the pieces whose interior it passes through.
struct CutLine {
    glm::dvec3 point;
    glm::dvec3 normal;
    glm::dvec3 end;
};

struct Tolerances {
    double contact;  // a triangle vertex this close to a patch's plane lies on it (metres)
    double snap;     // a patch corner this close to a cut line lies on it; no sliver thinner than this
    double weld;     // cut points this close are one vertex
};

std::vector<glm::dvec3> cornersOf(const PatchMesh& mesh, const Patch& p) {
    std::vector<glm::dvec3> c;
    for (uint32_t k = 0; k < p.cornerCount; ++k) c.push_back(glm::dvec3(mesh.vertices[p.corners[k]]));
    return c;
}

// The lines along which scene triangles touch or cross the interior of patch p.
std::vector<CutLine> contactLines(const PatchMesh& mesh, const Patch& patch, const std::vector<SceneTriangle>& tris,
                                  const TriangleGrid& grid, const Tolerances& tol) {
    std::vector<CutLine> lines;
    const std::vector<glm::dvec3> x = cornersOf(mesh, patch);
    const glm::dvec3 n = glm::normalize(glm::dvec3(patch.normal)), c = glm::dvec3(patch.centre);
    glm::dvec3 lo = x[0], hi = x[0];
    for (const auto& p : x) lo = glm::min(lo, p), hi = glm::max(hi, p);
    // The patch's edges' inward planes (perpendicular to it), moved in by the snap distance.
    std::vector<std::pair<glm::dvec3, double>> sides;
    for (size_t k = 0; k < x.size(); ++k) {
        const glm::dvec3 inward = glm::normalize(glm::cross(n, x[(k + 1) % x.size()] - x[k]));
        sides.push_back({inward, glm::dot(inward, x[k]) + tol.snap});
    }
    for (uint32_t t : grid.query(lo - tol.contact, hi + tol.contact)) {
        // Nearly parallel triangles are the patch's own surface: a slightly warped quad's two input
        // triangles cross its bilinear patches' planes (by ~1 mm on the Cornell walls).
        const glm::dvec3 nT = glm::cross(tris[t].p[1] - tris[t].p[0], tris[t].p[2] - tris[t].p[0]);
        if (std::abs(glm::dot(glm::normalize(nT), n)) > kParallelCos) continue;
        // Only the part of the triangle over the patch counts (clipped to the prism the shrunk
        // patch sweeps along its normal): far parts of a long triangle would otherwise meet the
        // patch's plane extended, which a slightly warped (bilinear) patch does not lie on.
        std::vector<glm::dvec3> poly(tris[t].p.begin(), tris[t].p.end()), next;
        for (const auto& [m, offset] : sides) {
            next.clear();
            for (size_t k = 0; k < poly.size(); ++k) {
                const glm::dvec3 &a = poly[k], &b = poly[(k + 1) % poly.size()];
                const double da = glm::dot(m, a) - offset, db = glm::dot(m, b) - offset;
                if (da >= 0) next.push_back(a);
                if ((da >= 0) != (db >= 0)) next.push_back(a + (b - a) * (da / (da - db)));
            }
            poly.swap(next);
            if (poly.size() < 2) break;
        }
        if (poly.size() < 2) continue;
        std::vector<double> d(poly.size());
        size_t near = 0, pos = 0, neg = 0;
        for (size_t k = 0; k < poly.size(); ++k) {
            d[k] = glm::dot(n, poly[k] - c);
            if (std::abs(d[k]) <= tol.contact) ++near;
            else (d[k] > 0 ? pos : neg)++;
        }
        if (near == poly.size()) continue;         // coplanar: the same surface or one lying on it
        if (!(pos && neg) && near < 2) continue;  // apart, or touching at one point only
        std::vector<glm::dvec3> points;
        for (size_t k = 0; k < poly.size(); ++k) {
            const size_t a = k, b = (k + 1) % poly.size();
            if (std::abs(d[a]) <= tol.contact) points.push_back(poly[a] - n * d[a]);
            else if (std::abs(d[b]) > tol.contact && (d[a] > 0) != (d[b] > 0))
                points.push_back(poly[a] + (poly[b] - poly[a]) * (d[a] / (d[a] - d[b])));
        }
        if (points.size() < 2) continue;
        // The segment: the two points furthest apart.
        glm::dvec3 s0 = points[0], s1 = points[1];
        for (size_t i = 0; i < points.size(); ++i)
            for (size_t j = i + 1; j < points.size(); ++j)
                if (glm::distance(points[i], points[j]) > glm::distance(s0, s1)) s0 = points[i], s1 = points[j];
        const double length = glm::distance(s0, s1);
        if (!(length > tol.snap)) continue;
        const CutLine line{s0, glm::normalize(glm::cross(n, (s1 - s0) / length)), s1};
        // A segment on the line of a known one and within its extent adds nothing.
        bool known = false;
        for (const auto& l : lines) {
            if (!(std::abs(glm::dot(l.normal, line.normal)) > 1.0 - 1e-9 && std::abs(glm::dot(l.normal, line.point - l.point)) <= tol.snap &&
                  std::abs(glm::dot(l.normal, line.end - l.point)) <= tol.snap))
                continue;
            const glm::dvec3 u = l.end - l.point;
            const double lu = glm::dot(u, u), t0 = glm::dot(line.point - l.point, u) / lu, t1 = glm::dot(line.end - l.point, u) / lu;
            const double slack = tol.snap / std::sqrt(lu);
            if (std::min(t0, t1) >= -slack && std::max(t0, t1) <= 1.0 + slack) known = true;
        }
        if (!known) lines.push_back(line);
    }
    return lines;
}

// Welds new vertices per surface (a hash of cells of the weld size, neighbours searched).
class VertexWelder {
public:
    VertexWelder(PatchMesh& mesh, double weld) : mesh_(mesh), weld_(weld) {}

    uint32_t vertex(uint32_t surface, const glm::dvec3& p) {
        const glm::i64vec3 cell = cellOf(p);
        for (int64_t dz = -1; dz <= 1; ++dz)
            for (int64_t dy = -1; dy <= 1; ++dy)
                for (int64_t dx = -1; dx <= 1; ++dx) {
                    const auto it = cells_.find(key(surface, cell + glm::i64vec3(dx, dy, dz)));
                    if (it == cells_.end()) continue;
                    for (uint32_t v : it->second)
                        if (mesh_.vertexSurface[v] == surface && glm::distance(glm::dvec3(mesh_.vertices[v]), p) <= weld_)
                            return v;
                }
        const uint32_t v = uint32_t(mesh_.vertices.size());
        mesh_.vertices.push_back(glm::vec3(p));
        mesh_.vertexSurface.push_back(surface);
        cells_[key(surface, cell)].push_back(v);
        added_.push_back(v);
        return v;
    }
    const std::vector<uint32_t>& added() const { return added_; }

private:
    glm::i64vec3 cellOf(const glm::dvec3& p) const { return glm::i64vec3(glm::floor(p / weld_)); }
    static uint64_t key(uint32_t surface, const glm::i64vec3& c) {
        uint64_t h = surface * 0x9E3779B97F4A7C15ull;
        for (int k = 0; k < 3; ++k) h = (h ^ uint64_t(c[k])) * 0xBF58476D1CE4E5B9ull;
        return h;
    }

    PatchMesh& mesh_;
    double weld_;
    std::unordered_map<uint64_t, std::vector<uint32_t>> cells_;
    std::vector<uint32_t> added_;
};

// True when the segment of `line` passes through the interior of the convex loop shrunk by `snap`
// (the loop turns either way about the patch normal `n`).
bool crosses(const PatchMesh& mesh, const std::vector<uint32_t>& loop, const CutLine& line, const glm::dvec3& n, double snap) {
    glm::dvec3 areaVector(0.0);
    const glm::dvec3 o(mesh.vertices[loop[0]]);
    for (size_t k = 1; k + 1 < loop.size(); ++k)
        areaVector += glm::cross(glm::dvec3(mesh.vertices[loop[k]]) - o, glm::dvec3(mesh.vertices[loop[k + 1]]) - o);
    const double turn = glm::dot(areaVector, n) >= 0.0 ? 1.0 : -1.0;
    double t0 = 0.0, t1 = 1.0;
    const glm::dvec3 d = line.end - line.point;
    for (size_t k = 0; k < loop.size() && t0 < t1; ++k) {
        const glm::dvec3 a(mesh.vertices[loop[k]]), b(mesh.vertices[loop[(k + 1) % loop.size()]]);
        const glm::dvec3 edge = b - a;
        const double len = glm::length(edge);
        if (!(len > 0.0)) continue;
        const glm::dvec3 inward = turn * glm::cross(n, edge / len);
        // inside: dot(inward, p - a) >= snap, with p = point + t d
        const double f0 = glm::dot(inward, line.point - a) - snap, fd = glm::dot(inward, d);
        if (std::abs(fd) < 1e-300) {
            if (f0 < 0.0) return false;
            continue;
        }
        const double t = -f0 / fd;
        if (fd > 0.0) t0 = std::max(t0, t);
        else t1 = std::min(t1, t);
    }
    return t0 < t1;
}

// Splits a convex loop by a line; returns one loop (uncut) or two.
std::vector<std::vector<uint32_t>> split(const PatchMesh& mesh, uint32_t surface, const std::vector<uint32_t>& loop,
                                         const CutLine& line, double snap, VertexWelder& welder) {
    std::vector<double> s(loop.size());
    bool pos = false, neg = false;
    for (size_t k = 0; k < loop.size(); ++k) {
        s[k] = glm::dot(line.normal, glm::dvec3(mesh.vertices[loop[k]]) - line.point);
        if (std::abs(s[k]) <= snap) s[k] = 0.0;
        pos |= s[k] > 0, neg |= s[k] < 0;
    }
    if (!pos || !neg) return {loop};
    std::vector<uint32_t> a, b;
    for (size_t k = 0; k < loop.size(); ++k) {
        const size_t k1 = (k + 1) % loop.size();
        if (s[k] >= 0) a.push_back(loop[k]);
        if (s[k] <= 0) b.push_back(loop[k]);
        if ((s[k] > 0 && s[k1] < 0) || (s[k] < 0 && s[k1] > 0)) {
            // From the lower vertex id, so both patches sharing the edge compute the same point.
            uint32_t u = loop[k], w = loop[k1];
            double su = s[k], sw = s[k1];
            if (u > w) std::swap(u, w), std::swap(su, sw);
            const glm::dvec3 pu(mesh.vertices[u]), pw(mesh.vertices[w]);
            const uint32_t v = welder.vertex(surface, pu + (pw - pu) * (su / (su - sw)));
            a.push_back(v);
            b.push_back(v);
        }
    }
    return {a, b};
}

// A patch on `base`'s surface over a convex loop of 3 or 4 corners (area, centre as the mesher's).
bool makePatch(const PatchMesh& mesh, const Patch& base, const uint32_t* c, uint32_t count, Patch& p) {
    p = base;
    p.extraCount = 0;
    p.firstExtra = 0;
    p.cornerCount = count;
    for (uint32_t k = 0; k < count; ++k) p.corners[k] = c[k];
    const auto& v = mesh.vertices;
    const glm::dvec3 v0(v[c[0]]), v1(v[c[1]]), v2(v[c[2]]);
    const double a1 = 0.5 * glm::length(glm::cross(v1 - v0, v2 - v0));
    const glm::dvec3 g1 = (v0 + v1 + v2) / 3.0;
    if (count == 4) {
        const glm::dvec3 v3(v[c[3]]);
        const double a2 = 0.5 * glm::length(glm::cross(v2 - v0, v3 - v0));
        const glm::dvec3 g2 = (v0 + v2 + v3) / 3.0;
        p.area = float(0.5 * glm::length(glm::cross(v2 - v0, v3 - v1)));
        p.centre = glm::vec3(a1 + a2 > 0.0 ? (a1 * g1 + a2 * g2) / (a1 + a2) : g1);
    } else {
        p.area = float(a1);
        p.centre = glm::vec3(g1);
    }
    return p.area > 0.0f && std::isfinite(p.area);
}

// Convex loop -> patches: itself when 3 or 4 corners, else a fan of quads (and a last triangle).
void emitLoop(const PatchMesh& mesh, const Patch& base, const std::vector<uint32_t>& loop, std::vector<Patch>& out) {
    Patch p;
    if (loop.size() <= 4) {
        if (makePatch(mesh, base, loop.data(), uint32_t(loop.size()), p)) out.push_back(p);
        return;
    }
    size_t i = 1;
    while (i + 1 < loop.size()) {
        std::array<uint32_t, 4> c = {loop[0], loop[i], loop[i + 1], 0};
        uint32_t count = 3;
        if (i + 2 < loop.size()) c[3] = loop[i + 2], count = 4;
        if (makePatch(mesh, base, c.data(), count, p)) out.push_back(p);
        i += count - 2;
    }
}

// A convex loop with T-junction points inserted in its edges, as triangles without T-junctions:
// a fan around a point that is alone inside its edge (no fan triangle is then degenerate), else
// around a new vertex at the loop's centroid.
void emitFan(PatchMesh& mesh, const Patch& base, std::vector<uint32_t> loop, size_t apex, std::vector<Patch>& out) {
    Patch p;
    if (apex == SIZE_MAX) {
        glm::dvec3 c(0.0);
        for (uint32_t v : loop) c += glm::dvec3(mesh.vertices[v]);
        const uint32_t centre = uint32_t(mesh.vertices.size());
        mesh.vertices.push_back(glm::vec3(c / double(loop.size())));
        mesh.vertexSurface.push_back(base.surface);
        for (size_t i = 0; i < loop.size(); ++i) {
            const uint32_t tri[3] = {centre, loop[i], loop[(i + 1) % loop.size()]};
            if (makePatch(mesh, base, tri, 3, p)) out.push_back(p);
        }
        return;
    }
    // Around the apex: two neighbouring fan triangles as one quad where all four of its corners
    // are real corners (none lies inside an edge, the apex included), else a triangle.
    std::rotate(loop.begin(), loop.begin() + ptrdiff_t(apex), loop.end());
    const auto turns = [&](uint32_t a, uint32_t b, uint32_t c) {  // b is a corner of a -> b -> c
        const glm::dvec3 pa(mesh.vertices[a]), pb(mesh.vertices[b]), pc(mesh.vertices[c]);
        const double l = glm::length(pb - pa) * glm::length(pc - pb);
        return l > 0.0 && glm::length(glm::cross(pb - pa, pc - pb)) / l > 1e-3;
    };
    size_t i = 1;
    while (i + 1 < loop.size()) {
        if (i + 2 < loop.size() && turns(loop[i], loop[i + 1], loop[i + 2]) && turns(loop[i + 2], loop[0], loop[i])) {
            const uint32_t quad[4] = {loop[0], loop[i], loop[i + 1], loop[i + 2]};
            if (makePatch(mesh, base, quad, 4, p)) out.push_back(p);
            i += 2;
            continue;
        }
        const uint32_t tri[3] = {loop[0], loop[i], loop[i + 1]};
        if (makePatch(mesh, base, tri, 3, p)) out.push_back(p);
        ++i;
    }
}

// New vertices by surface and coarse cell, for finding T-junctions on patch edges.
class PointIndex {
public:
    PointIndex(const PatchMesh& mesh, const std::vector<uint32_t>& points, double cell) : mesh_(mesh), cell_(cell) {
        for (uint32_t v : points) cells_[key(mesh.vertexSurface[v], cellOf(glm::dvec3(mesh.vertices[v])))].push_back(v);
    }
    bool empty() const { return cells_.empty(); }
    // Points strictly inside edge (a, b) within `tol` of it, with their parameters along it.
    std::vector<std::pair<double, uint32_t>> onEdge(uint32_t surface, uint32_t a, uint32_t b, double tol) const {
        std::vector<std::pair<double, uint32_t>> out;
        const glm::dvec3 pa(mesh_.vertices[a]), pb(mesh_.vertices[b]);
        const double length = glm::distance(pa, pb);
        if (!(length > 0.0)) return out;
        const glm::i64vec3 lo = cellOf(glm::min(pa, pb) - tol), hi = cellOf(glm::max(pa, pb) + tol);
        const glm::dvec3 span(hi - lo + int64_t(1));
        if (span.x * span.y * span.z > 1e6) return out;  // cannot happen for real edges
        for (int64_t z = lo.z; z <= hi.z; ++z)
            for (int64_t y = lo.y; y <= hi.y; ++y)
                for (int64_t x = lo.x; x <= hi.x; ++x) {
                    const auto it = cells_.find(key(surface, {x, y, z}));
                    if (it == cells_.end()) continue;
                    for (uint32_t v : it->second) {
                        if (v == a || v == b || mesh_.vertexSurface[v] != surface) continue;
                        const glm::dvec3 p(mesh_.vertices[v]);
                        const double t = glm::dot(p - pa, pb - pa) / (length * length);
                        if (t * length <= tol || (1.0 - t) * length <= tol) continue;
                        if (glm::distance(pa + (pb - pa) * t, p) <= tol) out.push_back({t, v});
                    }
                }
        std::sort(out.begin(), out.end());
        return out;
    }

private:
    glm::i64vec3 cellOf(const glm::dvec3& p) const { return glm::i64vec3(glm::floor(p / cell_)); }
    static uint64_t key(uint32_t surface, const glm::i64vec3& c) {
        uint64_t h = surface * 0x9E3779B97F4A7C15ull;
        for (int k = 0; k < 3; ++k) h = (h ^ uint64_t(c[k])) * 0xBF58476D1CE4E5B9ull;
        return h;
    }
    const PatchMesh& mesh_;
    double cell_;
    std::unordered_map<uint64_t, std::vector<uint32_t>> cells_;
};

// True when every ray from just above point `at` meets the back of a one-sided surface first.
bool enclosed(const RayCaster& caster, const std::vector<SceneTriangle>& tris, const glm::dvec3& at, const glm::dvec3& n,
              double offset) {
    const glm::dvec3 helper = std::abs(n.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
    const glm::dvec3 t1 = glm::normalize(glm::cross(n, helper)), t2 = glm::cross(n, t1);
    const glm::dvec3 origin = at + n * offset;
    const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
    RayCounters counters;
    for (uint32_t i = 0; i < kHiddenRays; ++i) {
        // Fibonacci points over the hemisphere, uniform in cos(theta) from the pole to near grazing.
        const double z = 1.0 - (i + 0.5) / kHiddenRays, r = std::sqrt(1.0 - z * z), phi = golden * i;
        const glm::dvec3 dir = n * z + t1 * (r * std::cos(phi)) + t2 * (r * std::sin(phi));
        Ray ray;
        ray.origin = glm::vec3(origin);
        ray.dir = glm::vec3(dir);
        const RayHit hit = caster.closestHit(ray, counters);
        if (!hit.hit()) return false;
        const SceneTriangle& tri = tris[hit.triangle];
        if (tri.doubleSided) return false;
        if (!(glm::dot(dir, glm::cross(tri.p[1] - tri.p[0], tri.p[2] - tri.p[0])) > 0.0)) return false;  // a front face
    }
    return true;
}

// Hidden: enclosed at the centre and near every corner (pulled 1 % towards the centre), so a patch
// that reaches out from behind a near (not touching) surface is kept rather than leaving a hole.
// A cut piece's edges lie within the snap distance of the contacts they follow, so a thin sliver
// (between two nearly parallel cuts) may poke that far past a contact near its corners: there the
// corner is pulled further (5, 20 or 50 % of the way), until it lies twice the snap distance inside
// every edge of its polygon, or half way to the centre.
bool hidden(const RayCaster& caster, const std::vector<SceneTriangle>& tris, const PatchMesh& mesh, const Patch& p,
            double offset, double snap) {
    const glm::dvec3 n = glm::normalize(glm::dvec3(p.normal)), c(p.centre);
    if (!enclosed(caster, tris, c, n, offset)) return false;
    for (uint32_t q = 0; q < p.polygonCount(); ++q) {
        const PatchPolygon& poly = q == 0 ? PatchPolygon{p.corners, p.cornerCount, 0} : mesh.extraPolygons[p.firstExtra + q - 1];
        const auto inset = [&](const glm::dvec3& at) {  // distance to the nearest edge line of the polygon
            double d = 1e300;
            for (uint32_t k = 0; k < poly.cornerCount; ++k) {
                const glm::dvec3 a(mesh.vertices[poly.corners[k]]), b(mesh.vertices[poly.corners[(k + 1) % poly.cornerCount]]);
                const glm::dvec3 e = glm::cross(n, b - a);
                const double len = glm::length(e);
                if (len > 0.0) d = std::min(d, std::abs(glm::dot(e / len, at - a)));
            }
            return d;
        };
        for (uint32_t k = 0; k < poly.cornerCount; ++k) {
            const glm::dvec3 corner(mesh.vertices[poly.corners[k]]);
            glm::dvec3 at = corner + (c - corner) * 0.01;
            for (double f : {0.05, 0.2, 0.5})
                if (inset(at) < 2.0 * snap) at = corner + (c - corner) * f;
            if (!enclosed(caster, tris, at, n, offset)) return false;
        }
    }
    return true;
}

}  // namespace

ContactReport resolveContacts(const Scene& scene, PatchMesh& mesh) {
    ContactReport report;
    if (mesh.patches.empty()) return report;
    const double diagonal = std::max(double(scene.bounds.diagonal()), 1e-30);
    double area = 0.0;
    for (const auto& p : mesh.patches) area += p.area;
    const double patchSize = std::sqrt(area / double(mesh.size()));
    Tolerances tol;
    tol.contact = 1e-5 * diagonal;  // the hemicube's eye offset (HemicubeSettings::offsetFraction)
    tol.weld = 1e-6 * diagonal;     // the mesher's welding quantum
    tol.snap = std::max(tol.contact, 1e-3 * patchSize);
    const std::vector<SceneTriangle> tris = sceneTriangles(scene, diagonal * diagonal * 1e-14);
    if (tris.empty()) return report;
    const TriangleGrid grid(tris, scene.bounds);

    // 1. Contact lines per patch (in parallel), then the cuts (in patch order: deterministic).
    std::vector<std::vector<CutLine>> lines(mesh.size());
    tbb::parallel_for(size_t(0), mesh.size(), [&](size_t i) {
        // Grouped patches (several small input triangles, radiosity/mesh/grouping) are left whole.
        if (mesh.patches[i].extraCount == 0) lines[i] = contactLines(mesh, mesh.patches[i], tris, grid, tol);
    });
    VertexWelder welder(mesh, tol.weld);
    std::vector<Patch> patches;
    patches.reserve(mesh.size());
    for (size_t i = 0; i < mesh.size(); ++i) {
        const Patch& p = mesh.patches[i];
        if (lines[i].empty()) {
            patches.push_back(p);
            continue;
        }
        const glm::dvec3 n = glm::normalize(glm::dvec3(p.normal));
        std::vector<std::vector<uint32_t>> pieces = {std::vector<uint32_t>(p.corners.begin(), p.corners.begin() + p.cornerCount)};
        for (const auto& line : lines[i]) {
            std::vector<std::vector<uint32_t>> next;
            for (auto& piece : pieces) {
                if (!crosses(mesh, piece, line, n, tol.snap)) {
                    next.push_back(std::move(piece));
                    continue;
                }
                for (auto& part : split(mesh, p.surface, piece, line, tol.snap, welder)) next.push_back(std::move(part));
            }
            pieces = std::move(next);
        }
        if (pieces.size() > 1) ++report.patchesCut;
        for (const auto& piece : pieces) emitLoop(mesh, p, piece, patches);
    }

    // 2. T-junctions: a cut point inside an edge of a patch the cut did not reach.
    if (!welder.added().empty()) {
        const PointIndex index(mesh, welder.added(), std::max(patchSize, tol.snap));
        std::vector<Patch> mended;
        mended.reserve(patches.size());
        for (const Patch& p : patches) {
            if (p.extraCount > 0) {  // grouped: not mended (its polygons meet cut patches rarely)
                mended.push_back(p);
                continue;
            }
            std::vector<uint32_t> loop;
            size_t apex = SIZE_MAX;
            bool inserted = false;
            for (uint32_t k = 0; k < p.cornerCount; ++k) {
                loop.push_back(p.corners[k]);
                const auto points = index.onEdge(p.surface, p.corners[k], p.corners[(k + 1) % p.cornerCount], tol.weld);
                if (points.size() == 1 && apex == SIZE_MAX) apex = loop.size();
                for (const auto& [t, v] : points) loop.push_back(v);
                inserted |= !points.empty();
            }
            if (!inserted) {
                mended.push_back(p);
                continue;
            }
            ++report.patchesMended;
            emitFan(mesh, p, loop, apex, mended);
        }
        patches = std::move(mended);
    }

    // 3. Hidden patches: inside closed geometry or behind a touching surface.
    TriangleSoup soup;
    soup.corners.reserve(tris.size() * 3);
    for (const auto& t : tris)
        for (const auto& p : t.p) soup.corners.push_back(glm::vec3(p));
    const RayCaster caster(std::move(soup), Accel::bvh);
    std::vector<uint8_t> isHidden(patches.size(), 0);
    tbb::parallel_for(size_t(0), patches.size(), [&](size_t i) {
        isHidden[i] = hidden(caster, tris, mesh, patches[i], tol.contact, tol.snap);
    });
    // The kept patches, with the extra polygons of grouped ones renumbered.
    std::vector<PatchPolygon> extras;
    mesh.patches.clear();
    for (size_t i = 0; i < patches.size(); ++i) {
        if (isHidden[i]) {
            ++report.hiddenCulled;
            report.hiddenArea += patches[i].area;
            continue;
        }
        Patch p = patches[i];
        const uint32_t index = uint32_t(mesh.patches.size());
        if (p.extraCount > 0) {
            const uint32_t first = uint32_t(extras.size());
            for (uint32_t k = 0; k < p.extraCount; ++k) {
                PatchPolygon poly = mesh.extraPolygons[p.firstExtra + k];
                poly.patch = index;
                extras.push_back(poly);
            }
            p.firstExtra = first;
        } else {
            p.firstExtra = 0;
        }
        mesh.patches.push_back(p);
    }
    mesh.extraPolygons = std::move(extras);
    mesh.groupedPatches = mesh.groupedPolygons = 0;
    for (const Patch& p : mesh.patches)
        if (p.extraCount > 0) ++mesh.groupedPatches, mesh.groupedPolygons += p.polygonCount();
    return report;
}

SegmentClearFn sceneSegmentTest(const Scene& scene) {
    const double diagonal = std::max(double(scene.bounds.diagonal()), 1e-30);
    TriangleSoup soup;
    for (const auto& t : sceneTriangles(scene, diagonal * diagonal * 1e-14))
        for (const auto& p : t.p) soup.corners.push_back(glm::vec3(p));
    auto caster = std::make_shared<const RayCaster>(std::move(soup), Accel::bvh);
    const float margin = float(1e-5 * diagonal);
    return [caster, margin](const glm::vec3& from, const glm::vec3& to) {
        const float length = glm::distance(from, to);
        if (!(length > 2.0f * margin)) return true;
        Ray ray;
        ray.dir = (to - from) / length;
        ray.origin = from;
        ray.tMin = margin;
        ray.tMax = length - margin;
        RayCounters counters;
        return !caster->anyHit(ray, counters);
    };
}

}  // namespace luz
