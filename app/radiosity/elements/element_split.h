// One adaptive-subdivision pass over the elements that keeps the light already found (Cohen,
// Greenberg, Immel & Brock 1986, section 4; the rule is radiosity/mesh/subdivision.h): elements with
// too much variation are split, and the children share out what their parent received, so the
// solve goes on from where it was instead of starting again. It is independent of how the light
// was found: the progressive shooter (element_stepper.h) and a gathering solver call it alike
// with their current received light and what each patch has sent so far.
//
// Re-gathering: the main senders (those that together sent ElementOptions::regatherCover of all
// the power sent, at most maxRegatherShooters; a shooter keeps the set it chose at its first
// split, MainLight) give the children their light anew. In irradiance H (received light over
// rho), child c of element e gets H_c = G_c + R_e + f (I_c - mean I), with G_c = sum_s F_c,s S_s
// the main senders' light by new factors over c (S_s: all the radiosity s has sent; F_c,s by
// shadow rays to s's area, ray_factors.h, where ElementOptions::regatherRays is set, else by s's
// hemicube over the new elements), R_e = H_e - G_e the rest of e's light (G_e: what e had from
// the main senders: MainLight's tally, or from their rows over the old elements), I_c the Gouraud
// interpolant of H before the split at c's centre, mean I its area mean over e's children, and
// f = R_e / H_e: the rest varies as the image showed it (a split never makes the picture
// blockier). The main senders' part is replaced, not shared out: keeping e's own value froze in
// the error of its one closed form at its centre and one visibility for all of it (the Cornell
// box at 103 patches stayed 11 % too bright however fine its elements). A channel that would go
// negative is clipped and rescaled to the mean. B_c = E_c + rho_c H_c. Each patch's change of
// radiosity (the correction, and where a child's E or rho differs from e's: punctual lights,
// sky, textures) is patchChange, which a shooter adds to the patch's unshot radiosity: that may
// go negative (it is shot like any other, by magnitude), and B_p - dB_p, the light a patch has
// already sent on, is unchanged by a split. Without main senders (regatherCover 0) the children
// share out e's light and patch radiosities are unchanged.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "radiosity/elements/element_options.h"
#include "radiosity/elements/element_rows.h"
#include "radiosity/elements/elements.h"
#include "radiosity/solve/problem.h"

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
    // The patches (the senders' polygons), for re-gathering by rays; null: by rows only.
    const PatchMesh* patches = nullptr;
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

// What each element has received from the main senders, kept by a shooter from its first split
// on: it adds every shot of theirs (irradiance, F times the radiosity shot) and splitAndShare
// rewrites it for the new elements.
struct MainLight {
    bool chosen = false;
    std::vector<uint32_t> senders;
    std::vector<uint8_t> isMain;            // per patch
    std::vector<glm::dvec3> received;       // per element
    // false: the caller does not add the shots (a device shooter); each split then adds what the
    // main senders sent since the last one (sent minus sentAtSplit) by their rows.
    bool tallied = true;
    std::vector<glm::dvec3> sentAtSplit;    // per main sender
    std::vector<uint8_t> byRays;            // per element: its main light was re-gathered by rays
};

// One pass: flags the elements by the split rule (B measured with each patch's mean reflectance,
// so a texture's own detail is no variation), splits them, asks problemFor for the new elements'
// E and rho, resets `rows` to the new elements (rows the caller cached are over the old ones:
// drop them) and re-gathers. sent[p]: all the radiosity patch p has sent so far (a shooter: the
// sum of its shots; a gathering solver: its current B).
// main: a shooter's tally (chosen at its first split); null: the main senders are chosen anew
// and what each element had from them is read from their rows over the old elements (exact for a
// gathering solver, whose received light is those rows times the patch radiosities).
SplitPass splitAndShare(const ElementLight& light, std::span<const glm::dvec3> sent, ElementRowSource& rows,
                        const ElementProblemFn& problemFor, const ElementOptions& options, MainLight* main = nullptr);

}  // namespace luz
