// The radiosity solution without its direct light, for the two-pass image (`--direct pixel`):
// the view-dependent pass computes the direct light at each pixel by shadow rays
// (raytrace/light/pixel_direct.h) and takes only the rest from the patches (Shirley 1990; Chen,
// Rushmeier, Miller & Turner 1991, "A progressive multi-pass method for global illumination").
//
// Per patch (or element) i: R_i = B_i - rho_i H_i, H_i the direct irradiance its own first shot
// received: the punctual lights' and the sky's (already in the problem's E as rho_i H_i, so that
// part is E_problem - E_scene), and the area emitters', sum_j F_ij E_j over the emitting patches
// j, with F_ij from each emitter's own shooting hemicube (the receiver factors progressive
// refinement shoots with, radiosity/solve/shooting/shooting.h). R keeps the emission E and every bounce after
// the first, so R - E is the indirect light and the pixel adds rho(x) H(x) / pi back.
// Light that reaches the patch only through mirrors stays in R: the pixel's shadow rays do not
// follow mirrors. For the area emitters the plain hemicubes above see no mirror paths; for the
// punctual lights and the sky the part of E_problem through mirrors and glass
// (RadiosityProblem::mirroredShot: the lights' images in flat mirrors, their light rays through
// glass and curved mirrors, the sky seen in mirrors and through glass) is given apart and kept.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "radiosity/elements/element_solver.h"
#include "radiosity/mesh/patch_mesh.h"
#include "radiosity/solve/shooting/shooting.h"
#include "scene/scene.h"

namespace luz {

struct IndirectLightStats {
    size_t emitters = 0;    // emitting patches (or elements) whose hemicubes were made
    double seconds = 0.0;
};

// H_i of the area emitters: sum_j F_ij E_j, one CPU hemicube (resolution `hemicube`) per emitting
// item of `mesh`, accumulated in a fixed order (deterministic). emissionScale: per material, what
// the scene's E is scaled by (luz view's light sliders); empty: 1.
std::vector<glm::dvec3> emitterIrradiance(const Scene& scene, const PatchMesh& mesh, uint32_t hemicube,
                                          IndirectLightStats* stats = nullptr, std::span<const float> emissionScale = {});

// H_area at the elements of a progressive element solve that re-gathered its main senders' light
// by shadow rays (ElementSolution::directRaySamples, element_split.h): `samples` rays from each
// element to each emitting patch of `patches` (rayReceiverFactors, ray_factors.h), the estimator
// the elements' B holds. A hemicube at the emitter (above) sees a 1 cm element through a few cells
// or none, and counts one it misses as visible: in a shadow its H came out above the B the rays
// gave, R was clamped at E, and the floor by the Cornell box's short block read 0.667 of the
// reference in an 8 x 8 tile (--subdivide-threshold 0.02).
std::vector<glm::dvec3> emitterIrradianceByRays(const Scene& scene, const PatchMesh& patches, const PatchMesh& elements,
                                                uint32_t samples, const SegmentClearFn& segmentClear,
                                                IndirectLightStats* stats = nullptr,
                                                std::span<const float> emissionScale = {});

// R_i = B_i - (E_problem,i - E_scene,i - M_i) - rho_i H_area,i per item of `mesh`; problemEmission:
// the E the solver solved with (RadiositySolution::emission, ElementSolution::elementEmission), and
// E_scene the scene's, times emissionScale per material as the solver's was (empty: 1);
// mirroredShot: M, its part through mirrors and glass (RadiositySolution::mirroredShot,
// ElementSolution::elementMirroredShot; empty: none). Throws luz::Error on a size mismatch.
std::vector<glm::dvec3> radiosityWithoutDirect(const Scene& scene, const PatchMesh& mesh,
                                               std::span<const glm::dvec3> radiosity,
                                               std::span<const glm::dvec3> problemEmission,
                                               std::span<const glm::dvec3> mirroredShot, uint32_t hemicube,
                                               IndirectLightStats* stats = nullptr,
                                               std::span<const float> emissionScale = {});
// The same for an element solution over `patches`: H_area by the estimator its B holds (by rays
// where it re-gathered by rays, ElementSolution::directRaySamples, through the scene's segment
// test; else the hemicubes above).
std::vector<glm::dvec3> elementRadiosityWithoutDirect(const Scene& scene, const PatchMesh& patches,
                                                      const ElementSolution& solution, uint32_t hemicube,
                                                      IndirectLightStats* stats = nullptr,
                                                      std::span<const float> emissionScale = {});
// The same with H_area given (emitterIrradianceByRays).
std::vector<glm::dvec3> radiosityWithoutDirect(const Scene& scene, const PatchMesh& mesh,
                                               std::span<const glm::dvec3> radiosity,
                                               std::span<const glm::dvec3> problemEmission,
                                               std::span<const glm::dvec3> mirroredShot,
                                               std::span<const glm::dvec3> H, std::span<const float> emissionScale = {});

}  // namespace luz
