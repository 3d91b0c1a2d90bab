// A uniform sky for scenes without emitters or punctual lights (issue 10): the sky radiance L
// reaches patch i through the part of its hemisphere that sees no surface, F_i,sky = 1 - sum_j
// F_ij over the cells that see nothing at all (a back face is a surface: it occludes). Patch i
// then receives irradiance pi L F_i,sky, which enters the radiosity as a first shot,
// E_i += rho_i pi L F_i,sky, for every solver on every device (as punctual lights do).
//
// F_i,sky is measured once per patch, before any solve, by cosine-weighted visibility rays through
// a BVH of the patch mesh: stratified over the patch (lights' patchSamples: a k x k grid, or a
// grouped patch's polygons) and over the projected hemisphere (Malley's method: a uniform point
// on the disc, polar map of a k x k grid in (u1, u2) with a per-point Cranley-Patterson rotation,
// lifted to the hemisphere is cosine-distributed).
// Rays are the fallback. Near rho = 1 the answer is 1 / (1 - rho) times as sensitive to how
// F_i,sky and the solver's own view of the surfaces (its rows of F) add up: the 256 rays a patch
// estimate F_i,sky within a few percent (+-6 % against the hemicube rows, on an open box), and at
// rho 0.999 an open box read up to 1.06 L. So wherever the solver has every patch's hemicube row
// before it solves (the gathering solvers' matrix; progressive refinement's rows made first where
// they fit the memory budget, as under a sky every patch has light to shoot), F_i,sky is the part
// of that patch's own hemicube that sees no surface, 1 - sum_j F_ij, exactly complementary to the
// rows: skyLightFromView. Elements, and rows beyond the budget, take the rays.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "radiosity/mesh/patch_mesh.h"
#include "scene/scene.h"

namespace luz {

class SpecularPaths;

struct SkyOptions {
    double radiance = 0.0;          // L; 0: no sky
    uint32_t pointsPerSide = 4;     // patchSamples' k: up to k^2 points on a patch
    uint32_t directionsPerSide = 4; // k x k cosine-weighted direction strata per point
};

struct SkyStats {
    bool added = false;            // the sky was part of the problem
    double radiance = 0.0;         // L
    uint64_t rays = 0;
    double visibleFraction = 0.0;  // area-weighted mean of F_i,sky
    bool fromHemicubes = false;    // F_i,sky = 1 - the patch's hemicube row sum (no rays)
    double seconds = 0.0;
};

struct SkyLight {
    std::vector<double> fraction;  // F_i,sky per patch, in [0, 1]
    // Of fraction, the part seen through mirrors and glass (empty: none). --direct pixel's sky
    // rays stop at any surface, so this part of the first shot stays in the radiosity's indirect
    // part (RadiosityProblem::mirroredShot, raytrace/light/indirect_light.h).
    std::vector<double> throughSpecular;
    SkyStats stats;
};

// The sky radiance a scene gets: `requested` (--sky L) when it has no emissive material and no
// punctual light, else 0 (a lit scene gets no sky).
double skyRadianceFor(const Scene& scene, double requested);

// Nothing is traced when options.radiance is 0. specular: the mesh's mirrors and glass (extended
// form factors, radiosity/form_factors/specular_paths.h), or null: then a ray that meets any
// surface sees no sky. With it, a ray that meets a specular surface goes on through it as the
// hemicube's cells do (k_r, Fresnel, --max-depth, --min-weight), and the part that leaves the
// scene counts, weighted: the sky seen in a mirror, as in the rows made by hemicubes.
SkyLight computeSkyLight(const Scene& scene, const PatchMesh& mesh, const SkyOptions& options,
                         const SpecularPaths* specular = nullptr);
// F_i,sky = 1 - surfaceView[i], each patch's hemicube row sum (clamped to [0, 1]); nothing when
// options.radiance is 0. specularSky (empty, or one per patch): of that, what the rows' cells saw
// through mirrors and glass (ExtendedRowParts::skyThroughSpecular). Throws luz::Error on a size
// mismatch.
SkyLight skyLightFromView(const PatchMesh& mesh, const SkyOptions& options, std::span<const double> surfaceView,
                          std::span<const double> specularSky = {});

}  // namespace luz
