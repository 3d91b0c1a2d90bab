// Progressive refinement over patches and elements (Cohen, Greenberg, Immel & Brock 1986; Cohen,
// Chen, Wallace & Greenberg 1988, section 5): the patch with the most unshot power shoots its
// unshot radiosity dB_i to every element, B_e += rho_e F_e,i dB_i; what an element receives is
// unshot radiosity of its patch in proportion to area (dB_p += dB_e A_e / A_p), so the patch's
// radiosity stays the area-weighted mean of its elements'. Memory and hemicubes are O(patches),
// the accuracy of the shading that of the elements.
//
// Adaptive subdivision (subdivision.h) runs when the shooting has converged: elements with too
// much variation are split, and the children get their share of the light already shot without
// starting again. Re-gathering: the shooters that sent the most power (those that together sent
// ElementOptions::regatherCover of it, at most maxRegatherShooters) make new rows over the new
// elements. In irradiance H (received light over rho), child c of element e gets
// H_c = H_e + (G_c - mean G) + f (I_c - mean I), means area-weighted over e's children, with
// G_c = sum_s F_c,s S_s (S_s: all the radiosity s has shot), I_c the Gouraud interpolant of H before
// the split at c's centre, and f = 1 - mean G / H_e the part of e's light the chosen shooters did
// not send. The children thus share out what e received, by the variation the main shooters'
// hemicubes see within e and, for the rest, as the image showed it (a split never makes the
// picture blockier); their mean is exactly e's (a channel that would go negative is clipped and
// rescaled). B_c = E_c + rho_c H_c; where a child's E or rho differs from e's (punctual lights,
// sky, textures), its patch's radiosity changes by the area-weighted difference, which is added to
// the patch's unshot radiosity. Otherwise patch radiosities, unshot power and energy are unchanged
// by a split. Shooting then goes on with the new elements receiving, and the next pass may split
// further.
#pragma once

#include <cstdint>
#include <functional>

#include "radiosity/element_rows.h"
#include "radiosity/elements.h"
#include "radiosity/problem.h"
#include "radiosity/subdivision.h"

namespace luz {

struct ElementOptions {
    SubdivisionOptions subdivision;  // threshold 0: one element per patch, no subdivision
    uint32_t maxPasses = 8;          // subdivision passes at most (each may split every element once)
    // Re-gathering after a split: from the shooters that sent this fraction of all the power shot,
    // at most maxRegatherShooters of them (the emitters first: they make the sharp shadows).
    double regatherCover = 0.5;
    uint32_t maxRegatherShooters = 32;
    size_t cacheBytes = size_t(256) << 20;  // rows kept (over the current elements) while they fit
    uint32_t prefetch = 1;           // rows made at once on a cache miss (the next shooters by power)
};

// E, rho and area per element (emission with the punctual lights' and the sky's first shots). It
// may update the elements' texture means (texturePatches) before reading them.
using ElementProblemFn = std::function<RadiosityProblem(PatchMesh& elements)>;

struct ElementSolution {
    ElementMesh elements;
    std::vector<glm::dvec3> elementRadiosity;  // B_e to display (with the ambient term)
    std::vector<glm::dvec3> elementEmission;   // E_e
    SolveResult result;                        // radiosity: per patch, the area-weighted mean of its elements'
    uint32_t passes = 0;                       // subdivision passes that split something
    size_t elementsSplit = 0;                  // in all
    uint64_t rowsMade = 0;                     // hemicubes, shots and re-gathering together
    uint64_t regatherRows = 0;                 // of those, made to re-gather
    double rowSeconds = 0.0;                   // wall time making rows
};

ElementSolution solveElements(const PatchMesh& patches, ElementRowSource& rows, const ElementProblemFn& problemFor,
                              const SolveOptions& solve, const ElementOptions& options = {});

}  // namespace luz
