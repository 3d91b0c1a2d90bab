// One adaptive-subdivision pass over the elements that keeps the light already found (Cohen,
// Greenberg, Immel & Brock 1986, section 4; the rule is radiosity/subdivision.h): elements with
// too much variation are split, and the children share out what their parent received, so the
// solve goes on from where it was instead of starting again. It is independent of how the light
// was found: the progressive shooter (element_stepper.h) and a gathering solver call it alike
// with their current received light and what each patch has sent so far.
//
// Re-gathering: the patches that sent the most (those that together sent ElementOptions::
// regatherCover of all the power sent, at most maxRegatherShooters) make new rows over the new
// elements. In irradiance H (received light over rho), child c of element e gets
// H_c = H_e + (G_c - mean G) + f (I_c - mean I), means area-weighted over e's children, with
// G_c = sum_s F_c,s S_s (S_s: all the radiosity s has sent), I_c the Gouraud interpolant of H
// before the split at c's centre, and f = 1 - mean G / H_e the part of e's light the chosen
// patches did not send. The children thus share out what e received, by the variation the main
// senders' hemicubes see within e and, for the rest, as the image showed it (a split never makes
// the picture blockier); their mean is exactly e's (a channel that would go negative is clipped
// and rescaled). B_c = E_c + rho_c H_c; where a child's E or rho differs from e's (punctual lights,
// sky, textures), its patch's radiosity changes by the area-weighted difference (patchChange,
// which a shooter adds to the patch's unshot radiosity). Otherwise patch radiosities, unshot
// power and energy are unchanged by a split.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "radiosity/element_options.h"
#include "radiosity/element_rows.h"
#include "radiosity/elements.h"
#include "radiosity/problem.h"

namespace luz {

// Patch-level E, rho, area: the area-weighted means of each patch's elements (rho: of the patch's
// material, as its elements share it).
RadiosityProblem patchProblemOf(const ElementMesh& elements, const RadiosityProblem& element);

// What a solver over elements holds that a split rewrites: the mesh, E, rho and area per element
// (problemFor's), the patches' means of them (patchProblemOf), and the light each element has
// received so far (its B minus E, that is rho H, without any ambient term).
struct ElementLight {
    ElementMesh& elements;
    RadiosityProblem& element;
    RadiosityProblem& patch;
    std::vector<glm::dvec3>& received;
};

struct SplitPass {
    size_t elementsSplit = 0;              // 0: nothing was split and nothing changed
    std::vector<glm::dvec3> patchChange;   // per patch: its radiosity after the split minus before
    std::vector<uint32_t> origin;          // per new element: its index before (a child: its parent's)
    uint64_t regatherRows = 0;             // rows made to re-gather
    double rowSeconds = 0.0;               // wall time making them
};

// The elements the next pass would split (one flag each): the split rule on B measured with each
// patch's mean reflectance (so a texture's own detail is no variation). Changes nothing.
std::vector<uint8_t> splitFlags(const ElementLight& light, const SubdivisionOptions& options);

// One pass: flags the elements by the split rule (B measured with each patch's mean reflectance,
// so a texture's own detail is no variation), splits them, asks problemFor for the new elements'
// E and rho, resets `rows` to the new elements (rows the caller cached are over the old ones:
// drop them) and re-gathers. sent[p]: all the radiosity patch p has sent so far (a shooter: the
// sum of its shots; a gathering solver: its current B).
SplitPass splitAndShare(const ElementLight& light, std::span<const glm::dvec3> sent, ElementRowSource& rows,
                        const ElementProblemFn& problemFor, const ElementOptions& options);

}  // namespace luz
