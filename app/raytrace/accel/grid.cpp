// Uniform grid build and 3D-DDA traversal (Amanatides & Woo 1987, "A Fast Voxel Traversal Algorithm").
#include "raytrace/accel/grid.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

namespace luz {
namespace {

// Slab test that also returns the exit distance (the grid needs both ends).
bool clipToBox(const PreparedRay& ray, const glm::vec3& lo, const glm::vec3& hi, float& t0, float& t1) {
    t0 = ray.tMin;
    t1 = ray.tMax;
    for (int i = 0; i < 3; ++i) {
        float tNear = (lo[i] - ray.origin[i]) * ray.invDir[i];
        float tFar = (hi[i] - ray.origin[i]) * ray.invDir[i];
        if (tNear > tFar) std::swap(tNear, tFar);
        tFar *= 1.0f + 1e-6f;
        t0 = std::max(t0, tNear);
        t1 = std::min(t1, tFar);
        if (t0 > t1) return false;
    }
    return true;
}

// Cell coordinate of x on an axis, clamped in float first (no out-of-range or NaN conversion).
int cellCoordinate(float x, float lo, float invSize, uint32_t resolution) {
    const float c = std::floor((x - lo) * invSize);
    return c >= 0.0f ? int(std::min(c, float(resolution - 1))) : 0;
}

// Per-ray mailbox: the last few triangles tested, so one spanning neighbouring cells is not retested.
struct Mailbox {
    std::array<uint32_t, 8> ids;
    uint32_t next = 0;
    Mailbox() { ids.fill(kNoTriangle); }
    bool seen(uint32_t id) {
        for (uint32_t v : ids)
            if (v == id) return true;
        ids[next++ & 7u] = id;
        return false;
    }
};

// The DDA state of Amanatides & Woo: current cell, the t of the next boundary on each axis, the t
// between boundaries, and the step direction.
struct Dda {
    glm::ivec3 cell{0};
    glm::ivec3 step{0};
    glm::ivec3 stop{0};
    glm::vec3 tNext{kRayInfinity};
    glm::vec3 tDelta{kRayInfinity};
};

Dda startDda(const UniformGrid& g, const PreparedRay& ray, float t0) {
    Dda s;
    const glm::vec3 p = ray.origin + t0 * ray.dir;
    for (int i = 0; i < 3; ++i) {
        const int res = int(g.resolution[i]);
        s.cell[i] = cellCoordinate(p[i], g.boundsMin[i], g.invCellSize[i], g.resolution[i]);
        const float d = ray.dir[i];
        if (d > 0.0f) {
            s.step[i] = 1;
            s.stop[i] = res;
            s.tNext[i] = (g.boundsMin[i] + float(s.cell[i] + 1) * g.cellSize[i] - ray.origin[i]) / d;
            s.tDelta[i] = g.cellSize[i] / d;
        } else if (d < 0.0f) {
            s.step[i] = -1;
            s.stop[i] = -1;
            s.tNext[i] = (g.boundsMin[i] + float(s.cell[i]) * g.cellSize[i] - ray.origin[i]) / d;
            s.tDelta[i] = -g.cellSize[i] / d;
        }
    }
    return s;
}

// Steps into the next cell across the nearest boundary; false when the ray leaves the grid.
bool advance(Dda& s) {
    const int a = s.tNext.x < s.tNext.y ? (s.tNext.x < s.tNext.z ? 0 : 2) : (s.tNext.y < s.tNext.z ? 1 : 2);
    s.cell[a] += s.step[a];
    if (s.cell[a] == s.stop[a]) return false;
    s.tNext[a] += s.tDelta[a];
    return true;
}

uint32_t cellIndex(const UniformGrid& g, const glm::ivec3& c) {
    return uint32_t(c.x) + g.resolution.x * (uint32_t(c.y) + g.resolution.y * uint32_t(c.z));
}

float cellExit(const Dda& s) { return std::min(s.tNext.x, std::min(s.tNext.y, s.tNext.z)); }

}  // namespace

UniformGrid UniformGrid::build(const TriangleSoup& soup, const GridBuildOptions& options) {
    UniformGrid g;
    const uint32_t n = soup.size();
    if (n == 0) return g;
    glm::vec3 lo(kRayInfinity), hi(-kRayInfinity);
    for (const glm::vec3& p : soup.corners) lo = glm::min(lo, p), hi = glm::max(hi, p);
    // Give flat (or point-like) scenes a thickness, and pad so boundary triangles sit inside.
    const glm::vec3 extent = hi - lo;
    const float maxExtent = std::max(extent.x, std::max(extent.y, extent.z));
    const float magnitude = std::max(glm::length(glm::max(glm::abs(lo), glm::abs(hi))), 1e-20f);
    const float minExtent = std::max(maxExtent * 1e-3f, magnitude * 1e-6f);
    glm::vec3 size;
    for (int i = 0; i < 3; ++i) {
        const float e = std::max(extent[i], minExtent);
        const float pad = std::max(e, maxExtent) * 1e-4f + magnitude * 1e-6f;
        const float centre = 0.5f * (lo[i] + hi[i]);
        g.boundsMin[i] = centre - 0.5f * e - pad;
        g.boundsMax[i] = centre + 0.5f * e + pad;
        size[i] = g.boundsMax[i] - g.boundsMin[i];
    }
    // Cells about cbrt(V / (lambda N)) on a side, so their count is near lambda N.
    const double volume = double(size.x) * double(size.y) * double(size.z);
    const double side = std::cbrt(volume / (double(std::max(options.cellsPerTriangle, 0.01f)) * double(n)));
    const uint32_t maxRes = std::max(options.maxResolution, 1u);
    for (int i = 0; i < 3; ++i) {
        const double cells = std::round(double(size[i]) / side);
        g.resolution[i] = uint32_t(std::clamp(cells, 1.0, double(maxRes)));
        g.cellSize[i] = size[i] / float(g.resolution[i]);
        g.invCellSize[i] = 1.0f / g.cellSize[i];
    }

    // (cell, triangle) pairs, then a counting sort into the flat arrays.
    std::vector<std::pair<uint32_t, uint32_t>> pairs;
    pairs.reserve(size_t(n) * 2);
    const glm::vec3 eps = g.cellSize * 1e-4f;
    for (uint32_t t = 0; t < n; ++t) {
        const glm::vec3 p0 = soup.corner(t, 0), p1 = soup.corner(t, 1), p2 = soup.corner(t, 2);
        const glm::vec3 bmin = glm::min(p0, glm::min(p1, p2)) - eps;
        const glm::vec3 bmax = glm::max(p0, glm::max(p1, p2)) + eps;
        glm::ivec3 c0, c1;
        for (int i = 0; i < 3; ++i) {
            c0[i] = cellCoordinate(bmin[i], g.boundsMin[i], g.invCellSize[i], g.resolution[i]);
            c1[i] = cellCoordinate(bmax[i], g.boundsMin[i], g.invCellSize[i], g.resolution[i]);
        }
        const glm::vec3 normal = triangleNormal(p0, p1, p2);
        const glm::vec3 absNormal = glm::abs(normal);
        const glm::vec3 half = 0.5f * g.cellSize + eps;
        for (int z = c0.z; z <= c1.z; ++z)
            for (int y = c0.y; y <= c1.y; ++y)
                for (int x = c0.x; x <= c1.x; ++x) {
                    // Plane-box overlap (the triangle's plane crosses the widened cell).
                    const glm::vec3 centre = g.boundsMin + (glm::vec3(x, y, z) + 0.5f) * g.cellSize;
                    const glm::vec3 rel = centre - p0;
                    const float distance = std::fabs(glm::dot(normal, rel));
                    const float radius = glm::dot(absNormal, half);
                    const float slack = 1e-5f * glm::dot(absNormal, glm::abs(rel)) + 1e-4f * radius;
                    if (distance > radius + slack) continue;
                    pairs.emplace_back(uint32_t(x) + g.resolution.x * (uint32_t(y) + g.resolution.y * uint32_t(z)), t);
                }
    }
    g.cellOffsets.assign(size_t(g.cellCount()) + 1, 0u);
    for (const auto& [cell, t] : pairs) ++g.cellOffsets[cell + 1];
    for (size_t i = 1; i < g.cellOffsets.size(); ++i) g.cellOffsets[i] += g.cellOffsets[i - 1];
    g.cellTriangles.resize(pairs.size());
    std::vector<uint32_t> cursor(g.cellOffsets.begin(), g.cellOffsets.end() - 1);
    for (const auto& [cell, t] : pairs) g.cellTriangles[cursor[cell]++] = t;  // triangles ascending per cell
    return g;
}

RayHit UniformGrid::closestHit(const PreparedRay& ray, const TriangleSoup& soup, RayCounters& counters) const {
    RayHit best;
    best.t = ray.tMax;
    if (cellOffsets.empty()) return best;
    ++counters.boxTests;
    float t0, t1;
    if (clipToBox(ray, boundsMin, boundsMax, t0, t1)) {
        Dda s = startDda(*this, ray, t0);
        Mailbox mailbox;
        for (;;) {
            ++counters.cellVisits;
            const uint32_t cell = cellIndex(*this, s.cell);
            for (uint32_t i = cellOffsets[cell]; i < cellOffsets[cell + 1]; ++i) {
                const uint32_t t = cellTriangles[i];
                if (!mailbox.seen(t)) updateClosest(ray, soup, t, best, counters);
            }
            // Done once the closest hit so far (or the ray's end) lies inside this cell: every
            // triangle that could be hit before it is listed in this cell or one already visited.
            if (best.t <= cellExit(s) || cellExit(s) > t1) break;
            if (!advance(s)) break;
        }
    }
    if (!best.hit()) best.t = kRayInfinity;
    return best;
}

bool UniformGrid::anyHit(const PreparedRay& ray, const TriangleSoup& soup, RayCounters& counters) const {
    if (cellOffsets.empty()) return false;
    ++counters.boxTests;
    float t0, t1;
    if (!clipToBox(ray, boundsMin, boundsMax, t0, t1)) return false;
    Dda s = startDda(*this, ray, t0);
    Mailbox mailbox;
    for (;;) {
        ++counters.cellVisits;
        const uint32_t cell = cellIndex(*this, s.cell);
        for (uint32_t i = cellOffsets[cell]; i < cellOffsets[cell + 1]; ++i) {
            const uint32_t t = cellTriangles[i];
            if (mailbox.seen(t)) continue;
            ++counters.triangleTests;
            float th, u, v;
            if (intersectTriangle(ray, soup.corner(t, 0), soup.corner(t, 1), soup.corner(t, 2),
                                  (soup.flag(t) & kFrontOnly) != 0, ray.tMax, th, u, v))
                return true;
        }
        if (cellExit(s) >= t1) return false;
        if (!advance(s)) return false;
    }
}

}  // namespace luz
