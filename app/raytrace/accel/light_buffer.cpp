// Haines & Greenberg's light buffer (1986): a direction cube of candidate-occluder lists per light.
#include "raytrace/accel/light_buffer.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>

#include <tbb/parallel_for.h>

namespace luz {
namespace {

using dvec3 = glm::dvec3;

// Closest point of triangle abc to p (C. Ericson, "Real-Time Collision Detection", 5.1.5).
dvec3 closestPointOnTriangle(const dvec3& p, const dvec3& a, const dvec3& b, const dvec3& c) {
    const dvec3 ab = b - a, ac = c - a, ap = p - a;
    const double d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
    if (d1 <= 0.0 && d2 <= 0.0) return a;
    const dvec3 bp = p - b;
    const double d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
    if (d3 >= 0.0 && d4 <= d3) return b;
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return a + ab * (d1 / (d1 - d3));
    const dvec3 cp = p - c;
    const double d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
    if (d6 >= 0.0 && d5 <= d6) return c;
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return a + ac * (d2 / (d2 - d6));
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    const double denom = 1.0 / (va + vb + vc);
    if (!std::isfinite(denom)) return p;  // degenerate (never hit): distance 0 keeps the bound safe
    return a + ab * (vb * denom) + ac * (vc * denom);
}

// A triangle's cells on one face: columns i0..i1, rows j0..j1 (inclusive); face < 0: none.
struct FaceRect {
    int face = -1;
    int i0 = 0, i1 = -1, j0 = 0, j1 = -1;
};

// Face f looks along axis f / 2, positive for even f. Its coordinates: w along the axis, u and v
// along the next two axes (cyclically); the face covers |u|, |v| <= w.
struct FaceFrame {
    int axis;
    double sign;
};
FaceFrame faceFrame(int face) { return {face / 2, face % 2 == 0 ? 1.0 : -1.0}; }

// Clipping keeps a slightly wider pyramid than the face's so rounding never loses a direction on
// the boundary between two faces; cell bounds get a further margin.
constexpr double kFrustumSlack = 1e-4;
constexpr double kCellMargin = 1e-3;  // of a cell

// Sutherland-Hodgman against one plane a.q >= 0 (q = (u, v, w)).
int clipPolygon(const std::array<dvec3, 8>& in, int count, const dvec3& plane, std::array<dvec3, 8>& out) {
    int n = 0;
    for (int k = 0; k < count; ++k) {
        const dvec3& a = in[k];
        const dvec3& b = in[(k + 1) % count];
        const double da = glm::dot(plane, a), db = glm::dot(plane, b);
        if (da >= 0.0) out[n++] = a;
        if ((da >= 0.0) != (db >= 0.0) && n < 8) out[n++] = a + (b - a) * (da / (da - db));
        if (n >= 8) break;
    }
    return n;
}

FaceRect faceCells(const std::array<dvec3, 3>& relative, int face, int res) {
    const FaceFrame f = faceFrame(face);
    std::array<dvec3, 8> poly{}, tmp{};
    for (int k = 0; k < 3; ++k) {
        const dvec3& r = relative[k];
        poly[k] = {r[(f.axis + 1) % 3], r[(f.axis + 2) % 3], f.sign * r[f.axis]};
    }
    int count = 3;
    const double s = 1.0 + kFrustumSlack;
    const std::array<dvec3, 4> planes = {dvec3(-1, 0, s), dvec3(1, 0, s), dvec3(0, -1, s), dvec3(0, 1, s)};
    for (const dvec3& plane : planes) {
        count = clipPolygon(poly, count, plane, tmp);
        poly = tmp;
        if (count == 0) return {};
    }
    double xMin = 1e30, xMax = -1e30, yMin = 1e30, yMax = -1e30;
    bool wholeFace = false;
    for (int k = 0; k < count; ++k) {
        const dvec3& q = poly[k];
        const double scale = std::fabs(q.x) + std::fabs(q.y) + q.z;
        if (!(q.z > 1e-9 * scale) || !(scale > 0.0)) {  // at (or through) the light: every direction
            wholeFace = true;
            break;
        }
        xMin = std::min(xMin, q.x / q.z), xMax = std::max(xMax, q.x / q.z);
        yMin = std::min(yMin, q.y / q.z), yMax = std::max(yMax, q.y / q.z);
    }
    FaceRect r;
    r.face = face;
    if (wholeFace) {
        r.i0 = r.j0 = 0;
        r.i1 = r.j1 = res - 1;
        return r;
    }
    const auto cell = [res](double x, double margin) {
        return int(std::clamp(std::floor((x + 1.0) * 0.5 * res + margin), 0.0, double(res - 1)));
    };
    r.i0 = cell(xMin, -kCellMargin), r.i1 = cell(xMax, kCellMargin);
    r.j0 = cell(yMin, -kCellMargin), r.j1 = cell(yMax, kCellMargin);
    return r;
}

}  // namespace

uint32_t LightBuffer::cellOf(const glm::vec3& d) const {
    const glm::vec3 a = glm::abs(d);
    const int axis = a.x >= a.y ? (a.x >= a.z ? 0 : 2) : (a.y >= a.z ? 1 : 2);
    const int face = 2 * axis + (d[axis] < 0.0f ? 1 : 0);
    const float w = a[axis];
    const float x = d[(axis + 1) % 3] / w, y = d[(axis + 2) % 3] / w;
    const float res = float(resolution_);
    const auto index = [&](float c) { return uint32_t(std::clamp(std::floor((c + 1.0f) * 0.5f * res), 0.0f, res - 1.0f)); };
    return uint32_t(face) * resolution_ * resolution_ + index(y) * resolution_ + index(x);
}

LightBuffer LightBuffer::build(const TriangleSoup& soup, const glm::vec3& lightPosition, uint32_t resolution) {
    const auto start = std::chrono::steady_clock::now();
    LightBuffer lb;
    lb.position_ = lightPosition;
    const uint32_t n = soup.size();
    if (resolution == 0)
        resolution = std::clamp(2u * uint32_t(std::ceil(std::sqrt(double(n) / 6.0))), 8u, 256u);
    lb.resolution_ = resolution;
    const int res = int(resolution);
    const size_t cellCount = 6 * size_t(resolution) * resolution;

    // Per triangle: its distance bound and its cell rectangle on each face (parallel).
    std::vector<std::array<FaceRect, 6>> rects(n);
    std::vector<float> nearDistance(n);
    const dvec3 light(lightPosition);
    tbb::parallel_for(uint32_t(0), n, [&](uint32_t t) {
        const std::array<dvec3, 3> rel = {dvec3(soup.corner(t, 0)) - light, dvec3(soup.corner(t, 1)) - light,
                                          dvec3(soup.corner(t, 2)) - light};
        double d = glm::length(closestPointOnTriangle(dvec3(0.0), rel[0], rel[1], rel[2]));
        if (!std::isfinite(d)) d = 0.0;
        // A lower bound in float: shrink by more than the rounding of the distance and of the query.
        nearDistance[t] = float(std::max(0.0, d * (1.0 - 1e-5) - 1e-30));
        for (int face = 0; face < 6; ++face) rects[t][face] = faceCells(rel, face, res);
    });

    // Count, prefix-sum, fill (triangle order), then sort each cell nearest first.
    std::vector<uint32_t> counts(cellCount + 1, 0);
    const auto cellIndex = [&](int face, int i, int j) { return size_t(face) * resolution * resolution + size_t(j) * resolution + i; };
    for (uint32_t t = 0; t < n; ++t)
        for (const FaceRect& r : rects[t])
            if (r.face >= 0)
                for (int j = r.j0; j <= r.j1; ++j)
                    for (int i = r.i0; i <= r.i1; ++i) ++counts[cellIndex(r.face, i, j)];
    lb.cellStart_.assign(cellCount + 1, 0);
    for (size_t c = 0; c < cellCount; ++c) lb.cellStart_[c + 1] = lb.cellStart_[c] + counts[c];
    const uint32_t entries = lb.cellStart_[cellCount];
    lb.triangles_.resize(entries);
    std::vector<uint32_t> fill(lb.cellStart_.begin(), lb.cellStart_.end() - 1);
    for (uint32_t t = 0; t < n; ++t)
        for (const FaceRect& r : rects[t])
            if (r.face >= 0)
                for (int j = r.j0; j <= r.j1; ++j)
                    for (int i = r.i0; i <= r.i1; ++i) lb.triangles_[fill[cellIndex(r.face, i, j)]++] = t;
    lb.nearDistance_.resize(entries);
    tbb::parallel_for(size_t(0), cellCount, [&](size_t c) {
        const auto first = lb.triangles_.begin() + lb.cellStart_[c], last = lb.triangles_.begin() + lb.cellStart_[c + 1];
        std::sort(first, last, [&](uint32_t a, uint32_t b) {
            return nearDistance[a] < nearDistance[b] || (nearDistance[a] == nearDistance[b] && a < b);
        });
        for (uint32_t k = lb.cellStart_[c]; k < lb.cellStart_[c + 1]; ++k) lb.nearDistance_[k] = nearDistance[lb.triangles_[k]];
    });
    lb.stats_.resolution = resolution;
    lb.stats_.entries = entries;
    for (size_t c = 0; c < cellCount; ++c) lb.stats_.longestList = std::max(lb.stats_.longestList, counts[c]);
    lb.stats_.buildSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return lb;
}

bool LightBuffer::occluded(const Ray& ray, const TriangleSoup& soup, RayCounters& counters) const {
    if (cellStart_.empty()) return false;
    const glm::vec3 fromLight = ray.origin - position_;
    const float length = glm::length(ray.dir);  // the point's distance from the light
    if (!(length > 0.0f) || fromLight == glm::vec3(0.0f)) return false;
    const uint32_t cell = cellOf(fromLight);
    const PreparedRay p = prepareRay(ray);
    // Hits lie within `length` of the light; a candidate whose nearest point lies farther (with
    // room for rounding) cannot block, and neither can any after it.
    const float stop = length * (1.0f + 1e-4f);
    for (uint32_t k = cellStart_[cell]; k < cellStart_[cell + 1]; ++k) {
        if (nearDistance_[k] > stop) break;
        const uint32_t t = triangles_[k];
        ++counters.triangleTests;
        float th, u, v;
        if (intersectTriangle(p, soup.corner(t, 0), soup.corner(t, 1), soup.corner(t, 2), (soup.flag(t) & kFrontOnly) != 0,
                              p.tMax, th, u, v))
            return true;
    }
    return false;
}

}  // namespace luz
