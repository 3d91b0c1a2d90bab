// Watertight ray-triangle test (Woop, Benthin & Wald 2013), slab test, Wachter & Binder ray offsets.
#include "raytrace/ray.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <utility>

namespace luz {
namespace {

// gamma(3) = 3 eps / (1 - 3 eps) for float (PBRT's bound on three roundings).
constexpr float kGamma3 = 3.0f * 5.9604645e-8f / (1.0f - 3.0f * 5.9604645e-8f);

}  // namespace

PreparedRay prepareRay(const Ray& ray) {
    PreparedRay p;
    p.origin = ray.origin;
    p.dir = ray.dir;
    p.tMin = ray.tMin;
    p.tMax = ray.tMax;
    for (int i = 0; i < 3; ++i) {
        const float d = ray.dir[i];
        p.invDir[i] = std::fabs(d) > 1e-30f ? 1.0f / d : std::copysign(1e30f, d);
        p.dirNegative[i] = std::signbit(d) ? 1u : 0u;
    }
    const glm::vec3 a = glm::abs(ray.dir);
    p.kz = a.x >= a.y ? (a.x >= a.z ? 0 : 2) : (a.y >= a.z ? 1 : 2);
    p.kx = (p.kz + 1) % 3;
    p.ky = (p.kx + 1) % 3;
    if (ray.dir[p.kz] < 0.0f) std::swap(p.kx, p.ky);  // keeps the winding (sign of det) meaningful
    p.sx = ray.dir[p.kx] / ray.dir[p.kz];
    p.sy = ray.dir[p.ky] / ray.dir[p.kz];
    p.sz = 1.0f / ray.dir[p.kz];
    return p;
}

bool intersectTriangle(const PreparedRay& ray, const glm::vec3& p0, const glm::vec3& p1, const glm::vec3& p2,
                       bool frontOnly, float tMaxInclusive, float& t, float& u, float& v) {
    const glm::vec3 a = p0 - ray.origin;
    const glm::vec3 b = p1 - ray.origin;
    const glm::vec3 c = p2 - ray.origin;
    const int kx = ray.kx, ky = ray.ky, kz = ray.kz;
    // Shear and scale so the ray runs along +z from the origin (2D problem in x, y).
    const float ax = a[kx] - ray.sx * a[kz], ay = a[ky] - ray.sy * a[kz];
    const float bx = b[kx] - ray.sx * b[kz], by = b[ky] - ray.sy * b[kz];
    const float cx = c[kx] - ray.sx * c[kz], cy = c[ky] - ray.sy * c[kz];
    // Scaled barycentrics: edge functions of the edges opposite corners 0, 1, 2.
    float e0 = cx * by - cy * bx;
    float e1 = ax * cy - ay * cx;
    float e2 = bx * ay - by * ax;
    if (e0 == 0.0f || e1 == 0.0f || e2 == 0.0f) {
        // On an edge in float: decide in double so neighbours sharing the edge agree (the paper's
        // fallback; the products of floats are exact in double).
        e0 = float(double(cx) * double(by) - double(cy) * double(bx));
        e1 = float(double(ax) * double(cy) - double(ay) * double(cx));
        e2 = float(double(bx) * double(ay) - double(by) * double(ax));
    }
    // det > 0: the ray sees the front (counter-clockwise) side.
    if (frontOnly) {
        if (e0 < 0.0f || e1 < 0.0f || e2 < 0.0f) return false;
    } else if ((e0 < 0.0f || e1 < 0.0f || e2 < 0.0f) && (e0 > 0.0f || e1 > 0.0f || e2 > 0.0f)) {
        return false;
    }
    const float det = e0 + e1 + e2;
    if (det == 0.0f || !std::isfinite(det)) return false;
    const float az = ray.sz * a[kz], bz = ray.sz * b[kz], cz = ray.sz * c[kz];
    const float tScaled = e0 * az + e1 * bz + e2 * cz;
    const float inv = 1.0f / det;
    const float tHit = tScaled * inv;
    if (!(tHit > ray.tMin && tHit <= tMaxInclusive)) return false;
    t = tHit;
    u = e1 * inv;
    v = e2 * inv;
    return true;
}

bool intersectBox(const PreparedRay& ray, const glm::vec3& boxMin, const glm::vec3& boxMax, float tMaxInclusive,
                  float& tEnter) {
    float t0 = ray.tMin, t1 = tMaxInclusive;
    for (int i = 0; i < 3; ++i) {
        float tNear = (boxMin[i] - ray.origin[i]) * ray.invDir[i];
        float tFar = (boxMax[i] - ray.origin[i]) * ray.invDir[i];
        if (tNear > tFar) std::swap(tNear, tFar);
        tFar *= 1.0f + 2.0f * kGamma3;
        t0 = tNear > t0 ? tNear : t0;
        t1 = tFar < t1 ? tFar : t1;
        if (t0 > t1) return false;
    }
    tEnter = t0;
    return true;
}

glm::vec3 triangleNormal(const glm::vec3& p0, const glm::vec3& p1, const glm::vec3& p2) {
    return glm::cross(p1 - p0, p2 - p0);
}

glm::vec3 offsetRayOrigin(const glm::vec3& p, const glm::vec3& n, float scale) {
    const float kOrigin = scale / 32.0f;
    const float kFloatScale = scale / 65536.0f;
    constexpr float kIntScale = 256.0f;
    glm::vec3 out;
    for (int i = 0; i < 3; ++i) {
        if (std::fabs(p[i]) < kOrigin) {  // near zero ulps are tiny: a fixed step instead
            out[i] = p[i] + kFloatScale * n[i];
            continue;
        }
        // Moving the bit pattern away from (towards) zero grows (shrinks) |p_i| by whole ulps.
        const int32_t ulps = int32_t(kIntScale * n[i]);
        const uint32_t step = uint32_t(p[i] < 0.0f ? -ulps : ulps);
        out[i] = std::bit_cast<float>(std::bit_cast<uint32_t>(p[i]) + step);
    }
    return out;
}

float offsetScale(const TriangleSoup& soup) {
    float largest = 0.0f;
    for (const glm::vec3& c : soup.corners) largest = std::max({largest, std::fabs(c.x), std::fabs(c.y), std::fabs(c.z)});
    if (!(largest > 0.0f) || !std::isfinite(largest) || largest >= 0.5f) return 1.0f;
    int exponent = 0;
    const float mantissa = std::frexp(largest, &exponent);  // largest = mantissa 2^exponent, mantissa in [0.5, 1)
    return std::ldexp(1.0f, mantissa == 0.5f ? exponent - 1 : exponent);
}

}  // namespace luz
