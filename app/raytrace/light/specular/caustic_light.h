// The punctual lights' light that reaches diffuse patches through glass and curved mirrors, for
// the radiosity's first shot: caustics at patch resolution (issue 19, items 4 and 5). A point light
// seen in a curved mirror or through a lens has no image a shadow ray could aim at, so its light is
// traced forwards instead: rays leave the light towards the specular surfaces, each carrying the
// flux of its own solid angle (I dw; for a directional light E dA), are followed through reflections
// and refractions by the extended form factors' own branches (radiosity/form_factors/
// specular_paths.h: the same k_r, k_t, shading normals, --max-depth and --min-weight), and land,
// times the k's met, on the diffuse patch each branch ends on: H_j += k Phi / A_j (Arvo 1986,
// "Backward ray tracing": light rays deposited on diffuse surfaces; the caustic pass of Chen,
// Rushmeier, Miller & Turner 1991, "A progressive multi-pass method for global illumination").
//
// Only directions that can meet a specular surface are traced (Jensen 1996, "Global illumination
// using photon maps": projection maps): the specular triangles are clustered in a grid over their
// bounds, a cube map of directions around the light (for a directional light, a grid over the plane
// across its beam) marks the cells whose cone meets a cluster's bounding sphere, and each marked
// cell is split into stratified sub-cells, one jittered ray each (PCG32 seeded by the light and the
// cell: the result does not depend on the thread count), weighted by its solid-angle element.
//
// What is counted, so that nothing is counted twice: the first hit is the shadow rays'
// (direct_light.h); a path through flat mirrors only is the lights' images' (mirror_lights.h) up to
// their depth for that light, and counted here only beyond it (a faceted metal whose images were
// left out); a path with a bounce off glass or a curved mirror is counted here only. Shadow rays
// stop at glass, so light through a pane is this pass's too.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "radiosity/form_factors/specular_paths.h"
#include "radiosity/mesh/patch_mesh.h"
#include "shared/punctual.h"

namespace luz {

struct CausticOptions {
    // Rays per light and patch of the mesh (landings per patch, and so the noise, then hold as the
    // mesh is refined), spread evenly over the solid angle that can meet a specular surface; at
    // most 2^22 over all lights (a huge mesh or many lights: fewer a patch).
    uint32_t raysPerPatch = 32;
    uint32_t faceCells = 64;  // the cube map's cells per face side (the projection map's resolution)
};

struct CausticStats {
    uint64_t rays = 0;       // every ray cast, bounces included
    uint64_t landings = 0;   // branches that put light on a patch
    double markedFraction = 0.0;  // of the directions around the lights (mean over the lights)
    double seconds = 0.0;
};

struct CausticLight {
    std::vector<glm::dvec3> irradiance;  // H_j per patch, per channel, W / m^2; empty: nothing traced
    CausticStats stats;
};

// lights: the scene's punctual lights (punctualLightData); imageDepth: per light, the flat-mirror
// reflections its images cover (MirrorLights::imageDepth; empty: none). paths must be made for
// `mesh`. Returns an empty irradiance when paths has no specular patch.
CausticLight computeCausticLight(const PatchMesh& mesh, const SpecularPaths& paths,
                                 std::span<const shared::PunctualLightData> lights,
                                 std::span<const uint32_t> imageDepth, const CausticOptions& options = {});

}  // namespace luz
