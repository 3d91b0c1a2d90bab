// Virtual lights: punctual lights mirrored in planar mirrors, each seen through its mirror's polygon.
#include "raytrace/light/mirror_lights.h"

#include <cmath>

#include "raytrace/shading_normals.h"

namespace luz {

namespace {

glm::vec3 reflectPoint(const glm::vec3& p, const glm::vec3& n, float offset) {
    return p - 2.0f * (glm::dot(n, p) - offset) * n;
}
glm::vec3 reflectDirection(const glm::vec3& v, const glm::vec3& n) { return v - 2.0f * glm::dot(n, v) * n; }

}  // namespace

shared::PunctualLightData mirroredLight(const shared::PunctualLightData& light, const glm::vec3& n, float offset) {
    shared::PunctualLightData image = light;
    if (light.positionType.w != shared::kLightDirectional)
        image.positionType = glm::vec4(reflectPoint(glm::vec3(light.positionType), n, offset), light.positionType.w);
    image.directionRange = glm::vec4(reflectDirection(glm::vec3(light.directionRange), n), light.directionRange.w);
    return image;
}

MirrorLights::MirrorLights(const Scene& scene, const PatchMesh& mesh, const TriangleSoup& soup)
    : soup_(&soup), scale_(offsetScale(soup)) {
    const std::vector<uint32_t> patches = mesh.trianglePatches();
    const uint32_t count = soup.size();
    trianglePlane_.assign(count, kNoPlane);
    triangleKr_.assign(count, glm::vec3(0.0f));
    std::vector<uint32_t> material(count);
    bool anyMetal = false;
    for (uint32_t t = 0; t < count; ++t) {
        material[t] = mesh.patches[patches[t]].material;
        const Material& m = scene.materials.at(material[t]);
        anyMetal = anyMetal || (m.metalReflectance != glm::vec3(0.0f) && m.dielectricWeight == 0.0f);
    }
    if (!anyMetal) return;  // nothing is built for a scene without mirrors
    // Curved mirrors reflect about their NORMALs (shading_normals.h): not planes, left out.
    const ShadingNormalTable shading = shadingNormalsFor(scene, soup, material);
    // Triangles of one plane share it: normals within ~1.4e-3 rad (1 - cos < 1e-6) and offsets
    // within 64e-6 of the scene's scale (the mesher's cuts of one glTF quad are coplanar to float
    // rounding, far inside both); a mirror made of pieces of one plane is then one mirror, the
    // polygon it is. Which plane a hit belongs to is the triangle's, so a tolerance too loose would
    // only reflect about a slightly different plane, never double a mirror.
    const float offsetTolerance = 1e-6f * scale_ * 64.0f;
    for (uint32_t t = 0; t < count; ++t) {
        const Material& m = scene.materials.at(material[t]);
        if (m.metalReflectance == glm::vec3(0.0f) || m.dielectricWeight > 0.0f || shading.smooth(t)) continue;
        const glm::vec3 p0 = soup.corner(t, 0), p1 = soup.corner(t, 1), p2 = soup.corner(t, 2);
        const glm::vec3 ng = triangleNormal(p0, p1, p2);
        const float length = glm::length(ng);
        if (!(length > 0.0f) || !std::isfinite(length)) continue;
        const glm::vec3 n = ng / length;
        const float offset = glm::dot(n, (p0 + p1 + p2) / 3.0f);
        uint32_t plane = kNoPlane;
        for (uint32_t q = 0; q < planes_.size() && plane == kNoPlane; ++q)
            if (glm::dot(planes_[q].normal, n) > 1.0f - 1e-6f && std::fabs(planes_[q].offset - offset) < offsetTolerance)
                plane = q;
        if (plane == kNoPlane) {
            plane = uint32_t(planes_.size());
            planes_.push_back({n, offset, Bounds{}});
        }
        for (const glm::vec3& p : {p0, p1, p2}) planes_[plane].bounds.extend(p);
        trianglePlane_[t] = plane;
        triangleKr_[t] = m.metalReflectance;
    }
}

glm::vec3 MirrorLights::irradiance(const ShadowTester& tester, uint32_t light, const glm::vec3& point,
                                   const glm::vec3& normal, const glm::vec3& origin, ShadowStats& stats) const {
    const shared::PunctualLightData& real = tester.light(light);
    const bool directional = real.positionType.w == shared::kLightDirectional;
    const float margin = 1e-4f * scale_;  // of the bounds test only: the ray decides
    glm::vec3 sum(0.0f);
    for (uint32_t q = 0; q < planes_.size(); ++q) {
        const MirrorPlane& plane = planes_[q];
        // Cheap rejects first (a faceted metal has a plane a facet): the point and the light on the
        // mirror's reflecting side, the line to the image through the mirror's box, the image in
        // front of the receiver.
        const float height = glm::dot(plane.normal, origin) - plane.offset;
        if (!(height > 0.0f)) continue;
        glm::vec3 toImage;  // from origin towards the image (directional: a direction)
        if (directional) {
            if (!(glm::dot(glm::vec3(real.directionRange), plane.normal) < 0.0f)) continue;
            toImage = -reflectDirection(glm::vec3(real.directionRange), plane.normal);
        } else {
            const glm::vec3 position(real.positionType);
            if (!(glm::dot(plane.normal, position) - plane.offset > 0.0f)) continue;
            toImage = reflectPoint(position, plane.normal, plane.offset) - origin;
        }
        const float towards = -glm::dot(plane.normal, toImage);  // > 0: the line meets the plane
        if (!(towards > 0.0f) || !(glm::dot(normal, toImage) > 0.0f)) continue;
        const glm::vec3 onPlane = origin + (height / towards) * toImage;
        if (glm::any(glm::lessThan(onPlane, plane.bounds.min - margin)) ||
            glm::any(glm::greaterThan(onPlane, plane.bounds.max + margin)))
            continue;  // outside the mirror's box: no ray
        const shared::PunctualLightData image = mirroredLight(real, plane.normal, plane.offset);
        const shared::LightSample s = shared::punctualLightSample(image, point);
        const float cosTheta = glm::dot(normal, s.direction);
        if (!(cosTheta > 0.0f) || s.irradiance == glm::vec3(0.0f)) continue;
        const float unitTowards = -glm::dot(plane.normal, s.direction);
        if (!(unitTowards > 0.0f)) continue;
        const float tPlane = height / unitTowards;
        // Leg mirror -> point: the first surface towards the image must be this mirror.
        ++stats.shadowRays;
        RayCounters counters;
        const RayHit hit = tester.bvh().closestHit(
            prepareRay(Ray{origin, s.direction, 0.0f, tPlane * (1.0f + 1e-3f) + margin}), *soup_, counters);
        stats.triangleTests += counters.triangleTests;
        stats.boxTests += counters.boxTests;
        if (!hit.hit() || trianglePlane_[hit.triangle] != q) {
            ++stats.occluded;
            continue;
        }
        // Leg light -> mirror: a shadow ray from the mirror point, off the mirror on its reflecting side.
        const glm::vec3 mirrorPoint = origin + hit.t * s.direction;
        const glm::vec3 mirrorOrigin = offsetRayOrigin(mirrorPoint, plane.normal, scale_);
        if (!tester.visible(light, mirrorOrigin, shared::punctualLightSample(real, mirrorPoint), stats)) continue;
        sum += triangleKr_[hit.triangle] * cosTheta * s.irradiance;
    }
    return sum;
}

}  // namespace luz
