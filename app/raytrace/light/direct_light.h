// Direct light from punctual lights (KHR_lights_punctual) on every patch, with shadow rays, as the
// radiosity solution's first shot: a patch's emission gains rho_i H_i, H_i the mean direct
// irradiance over the patch (the two-pass idea of Wallace, Cohen & Greenberg 1987; point sources in
// radiosity as in Cohen & Wallace, "Radiosity and Realistic Image Synthesis", 1993, ch. 10).
// H_i averages k x k stratified points per patch, so a shadow edge across a big patch is averaged
// rather than decided by its centre. The light that reaches a patch through specular surfaces is
// kept apart, in DirectLight::mirrored: by reflections in planar mirrors, the light's mirror images
// seen through the mirrors (raytrace/light/specular/mirror_lights.h); through glass and curved mirrors, light
// rays traced from the light (raytrace/light/specular/caustic_light.h). The per-pixel direct light does not
// follow specular surfaces, so --direct pixel leaves it in the radiosity's indirect part
// (indirect_light.h).
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "radiosity/mesh/patch_mesh.h"
#include "raytrace/light/specular/caustic_light.h"
#include "raytrace/light/shadow_rays.h"
#include "scene/scene.h"

namespace luz {

struct DirectLightOptions {
    uint32_t samplesPerSide = 4;  // k: k x k points per quad patch, k^2 equal sub-triangles per triangle
    // The lights' mirror images in planar mirrors (mirror_lights.h): up to this many reflections
    // (the ray pass's --max-depth; 0: none, specular surfaces absorb, as the extended form factors
    // do then), chains whose product of k_r falls below minWeight (--min-weight) left out.
    uint32_t mirrorBounces = 5;
    float minWeight = 0.01f;
    // The light rays through glass and curved mirrors (and flat mirrors beyond the images); their
    // raysPerPatch 0: none. Up to mirrorBounces bounces, cut at minWeight, as the images.
    CausticOptions caustics;
};

struct DirectLightStats {
    size_t lights = 0;
    ShadowStats shadow;
    uint64_t lightBufferEntries = 0;  // summed over the lights' buffers
    size_t mirrorPlanes = 0;          // planar mirrors the lights are mirrored in (mirror_lights.h)
    uint32_t mirrorBounces = 0;       // the most reflections of any image kept
    bool mirrorImagesLeftOut = false; // more planes than MirrorLights::kMaxImageChains: no images for a light
    CausticStats caustics;            // the light rays (caustic_light.h); zero when none were traced
    double buildSeconds = 0.0;        // light buffers (and the BVH for directional lights)
    double seconds = 0.0;             // everything, build included
};

struct DirectLight {
    std::vector<glm::dvec3> irradiance;  // H_i per patch; empty when the scene has no punctual lights
    // H_i per patch through mirrors and glass (planar mirrors' images and the light rays), the k's
    // included, per channel; not in `irradiance`. Empty when the scene has no lights or nothing
    // specular.
    std::vector<glm::dvec3> mirrored;
    DirectLightStats stats;
};

// Nothing is built or traced for a scene without punctual lights.
DirectLight computeDirectLight(const Scene& scene, const PatchMesh& mesh, const DirectLightOptions& options = {});

// The points and weights (summing to 1, proportional to area) at which a patch is sampled.
struct PatchSample {
    glm::vec3 point;
    float weight;
};
std::vector<PatchSample> patchSamples(const PatchMesh& mesh, const Patch& patch, uint32_t samplesPerSide);

// The triangles shadow rays test: every patch triangle, kFrontOnly on doubleSided materials (their
// twin covers the other side), as the ray pass sees the scene.
TriangleSoup shadowSoup(const Scene& scene, const PatchMesh& mesh);

}  // namespace luz
