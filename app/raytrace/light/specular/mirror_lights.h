// Punctual lights seen in planar mirrors, for the radiosity's first shot (issue 19 item 5). A
// light's mirror image in a mirror's plane is a virtual light (Wallace, Cohen & Greenberg 1987,
// "A two-pass solution to the rendering equation": mirror images of the scene): a point x gets
// k_r I cos / d^2 from it, d the distance from x to the virtual light (the length of the real path
// light -> mirror -> x), but only through the mirror's polygon and only where both legs are clear.
// Both are decided by rays: x's ray towards the virtual light must first meet a triangle of that
// mirror's plane (so the mirror point lies inside the polygon and the leg mirror -> x is clear),
// and a shadow ray from that mirror point must reach the real light.
//
// Several bounces: the image of an image (in another plane) is the light seen through two mirrors,
// and so on up to the ray pass's --max-depth, as in the acoustic image-source method (Allen &
// Berkley 1979): the ray from x towards the last image must meet the last mirror, its reflection
// the one before, and so on back to a shadow ray to the real light; the weight is the product of
// the k_r met. The chains of planes are made once per light (no plane twice in a row, nor its other
// side, each image
// on the reflecting side of the next plane, the product of the planes' largest k_r not below
// --min-weight), at most kMaxImageChains a light: a depth that would pass that is left out whole
// (a faceted metal of a few thousand planes keeps one reflection; one of more, none: the cost is
// samples x lights x chains, and the caller says so).
//
// What counts as a planar mirror: triangles of a metal (metalReflectance > 0, no dielectric part),
// flat (no glTF NORMALs bending them: a curved mirror's facets are not planes, and the extended
// form factors reflect about its shading normals), grouped by plane. k_r per channel, as the first
// shot is per channel. Glass (Fresnel k_r, transmission) is left out.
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

    // Makes each light's chains of images, up to maxBounces reflections (at least 1 where there is
    // a mirror) and down to a product of k_r of minWeight (the ray pass's --max-depth, --min-weight).
    void prepare(const ShadowTester& tester, uint32_t maxBounces, float minWeight);
    // Chains of light `light` made by prepare, and the most reflections any of them has.
    size_t chainCount(uint32_t light) const { return light < chains_.size() ? chains_[light].size() : 0; }
    uint32_t deepestChain() const { return deepest_; }
    // Whether a light had more single reflections than kMaxImageChains (its images all left out).
    bool leftOut() const { return leftOut_; }
    // The most reflections in flat mirrors alone that light `light`'s images stand for: every such
    // path of up to that many is theirs (prepare's maxBounces, less where a depth passed the cap;
    // 0 without mirrors). Longer ones are left to the light rays (caustic_light.h).
    uint32_t imageDepth(uint32_t light) const { return light < imageDepth_.size() ? imageDepth_[light] : 0; }

    // Irradiance at `point` (unit `normal`; `origin`: the point moved off its surface) from light
    // `light` of `tester` (the one given to prepare) through the planar mirrors, k_r included, per
    // channel. tester must have its BVH (ShadowTester's anyHitBvh). Every leg's ray counts in stats.
    glm::vec3 irradiance(const ShadowTester& tester, uint32_t light, const glm::vec3& point, const glm::vec3& normal,
                         const glm::vec3& origin, ShadowStats& stats) const;

    static constexpr size_t kMaxImageChains = 4096;

private:
    static constexpr uint32_t kNoPlane = 0xffffffffu;
    // One image: the light reflected in planes chainPlanes_[first .. first + depth) in that order
    // (the first met leaving the light first).
    struct Chain {
        shared::PunctualLightData image;
        uint32_t first = 0, depth = 0;
    };
    glm::vec3 chainIrradiance(const ShadowTester& tester, uint32_t light, const Chain& chain, const glm::vec3& point,
                              const glm::vec3& normal, const glm::vec3& origin, ShadowStats& stats) const;
    std::vector<std::vector<Chain>> chains_;  // per light
    std::vector<uint32_t> chainPlanes_;
    std::vector<uint32_t> imageDepth_;        // per light
    uint32_t deepest_ = 0;
    bool leftOut_ = false;
    std::vector<float> planeKr_;              // per plane: the largest k_r channel of its triangles
    std::vector<uint32_t> twin_;              // per plane: the other side's plane (doubleSided), or kNoPlane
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
