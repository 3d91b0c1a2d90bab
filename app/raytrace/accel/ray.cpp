// Watertight ray-triangle test (Woop, Benthin & Wald 2013), slab test, Wachter & Binder ray offsets.
#include "raytrace/accel/ray.h"

#include <algorithm>
#include <cmath>

#include "shared/ray_math.h"

namespace luz {

// The arithmetic lives in shaders/shared/ray_math.h, which the GPU tracer includes too.
PreparedRay prepareRay(const Ray& ray) {
    PreparedRay p;
    p.origin = ray.origin;
    p.dir = ray.dir;
    p.tMin = ray.tMin;
    p.tMax = ray.tMax;
    for (int i = 0; i < 3; ++i) {
        p.invDir[i] = shared::raySafeInverse(ray.dir[i]);
        p.dirNegative[i] = std::signbit(ray.dir[i]) ? 1u : 0u;
    }
    glm::ivec3 axes;
    glm::vec3 shear;
    shared::rayShear(ray.dir, axes, shear);
    p.kx = axes.x, p.ky = axes.y, p.kz = axes.z;
    p.sx = shear.x, p.sy = shear.y, p.sz = shear.z;
    return p;
}

bool intersectTriangle(const PreparedRay& ray, const glm::vec3& p0, const glm::vec3& p1, const glm::vec3& p2,
                       bool frontOnly, float tMaxInclusive, float& t, float& u, float& v) {
    return shared::rayTriangleWatertight(p0 - ray.origin, p1 - ray.origin, p2 - ray.origin,
                                         glm::ivec3(ray.kx, ray.ky, ray.kz), glm::vec3(ray.sx, ray.sy, ray.sz),
                                         frontOnly, ray.tMin, tMaxInclusive, t, u, v);
}

glm::vec3 triangleNormal(const glm::vec3& p0, const glm::vec3& p1, const glm::vec3& p2) {
    return glm::cross(p1 - p0, p2 - p0);
}

glm::vec3 offsetRayOrigin(const glm::vec3& p, const glm::vec3& n, float scale) {
    return shared::rayOffsetOrigin(p, n, scale);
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
