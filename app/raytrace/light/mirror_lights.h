// Punctual lights seen in planar mirrors, for the radiosity's first shot (issue 19 item 5). A
// light's mirror image in a mirror's plane is a virtual light (Wallace, Cohen & Greenberg 1987,
// "A two-pass solution to the rendering equation": mirror images of the scene): a point x gets
// k_r I cos / d^2 from it, d the distance from x to the virtual light (the length of the real path
// light -> mirror -> x), but only through the mirror's polygon and only where both legs are clear.
// Both are decided by rays: x's ray towards the virtual light must first meet a triangle of that
// mirror's plane (so the mirror point lies inside the polygon and the leg mirror -> x is clear),
// and a shadow ray from that mirror point must reach the real light.
//
// What counts as a planar mirror: triangles of a metal (metalReflectance > 0, no dielectric part),
// flat (no glTF NORMALs bending them: a curved mirror's facets are not planes, and the extended
// form factors reflect about its shading normals), grouped by plane. One bounce (light -> mirror ->
// x): paths through two mirrors are left out. k_r per channel, as the first shot is per channel.
// Glass (Fresnel k_r, transmission) is left out.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "radiosity/mesh/patch_mesh.h"
#include "raytrace/accel/ray.h"
#include "raytrace/light/shadow_rays.h"
#include "scene/scene.h"

namespace luz {

struct MirrorPlane {
    glm::vec3 normal{0.0f};  // unit, towards the reflecting side
    float offset = 0.0f;     // normal . p for p on the plane
    Bounds bounds;           // of its triangles: a mirror point outside needs no ray
};

class MirrorLights {
public:
    // soup: the shadow rays' triangles (shadowSoup, in mesh.trianglePatches() order); it must
    // outlive this object.
    MirrorLights(const Scene& scene, const PatchMesh& mesh, const TriangleSoup& soup);
    // No mirrors (the lights' first shot without their images).
    explicit MirrorLights(const TriangleSoup& soup) : soup_(&soup) {}

    bool empty() const { return planes_.empty(); }
    const std::vector<MirrorPlane>& planes() const { return planes_; }

    // Irradiance at `point` (unit `normal`; `origin`: the point moved off its surface) from light
    // `light` of `tester` by one reflection in each planar mirror, k_r included, per channel.
    // tester must have its BVH (ShadowTester's anyHitBvh). Rays of both legs count in stats.
    glm::vec3 irradiance(const ShadowTester& tester, uint32_t light, const glm::vec3& point, const glm::vec3& normal,
                         const glm::vec3& origin, ShadowStats& stats) const;

private:
    static constexpr uint32_t kNoPlane = 0xffffffffu;
    const TriangleSoup* soup_;
    float scale_ = 1.0f;                  // offsetScale of the soup
    std::vector<MirrorPlane> planes_;
    std::vector<uint32_t> trianglePlane_;  // per soup triangle: its mirror plane, or kNoPlane
    std::vector<glm::vec3> triangleKr_;    // per soup triangle: k_r (0 off mirrors)
};

// The light mirrored in a plane (unit normal n, n . p = offset): position and axis reflected, so
// punctualLightSample of the image at x gives the real path's direction at x, its length and the
// spot's cone at the real light.
shared::PunctualLightData mirroredLight(const shared::PunctualLightData& light, const glm::vec3& n, float offset);

}  // namespace luz
