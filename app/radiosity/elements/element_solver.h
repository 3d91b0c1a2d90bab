// Progressive refinement over patches and elements with adaptive subdivision, run to the end:
// the patches shoot, the elements receive, and when the shooting has converged the elements with
// too much variation are split without starting again (Cohen, Greenberg, Immel & Brock 1986;
// Cohen, Chen, Wallace & Greenberg 1988, section 5). The shooting is radiosity/elements/element_stepper.h
// (which luz view runs in slices), the split and the sharing out of the parents' light
// radiosity/elements/element_split.h.
#pragma once

#include <cstdint>
#include <vector>

#include "radiosity/elements/element_options.h"
#include "radiosity/elements/element_rows.h"
#include "radiosity/elements/elements.h"
#include "radiosity/solve/problem.h"

namespace luz {

struct ElementSolution {
    ElementMesh elements;
    std::vector<glm::dvec3> elementRadiosity;  // B_e to display (with the ambient term)
    std::vector<glm::dvec3> elementEmission;   // E_e
    std::vector<glm::dvec3> elementMirroredShot;  // the part of E_e through mirrors and glass (may be empty)
    SolveResult result;                        // radiosity: per patch, the area-weighted mean of its elements'
    uint32_t passes = 0;                       // subdivision passes that split something
    size_t elementsSplit = 0;                  // in all
    uint64_t rowsMade = 0;                     // hemicubes, shots and re-gathering together
    uint64_t regatherRows = 0;                 // of those, made to re-gather
    double rowSeconds = 0.0;                   // wall time making rows
    // The main senders' light at every element re-gathered by this many shadow rays (progressive,
    // after a split pass: element_split.h); 0: the rows' alone. --direct pixel takes the area
    // emitters' direct light back out the same way (indirect_light.h).
    uint32_t directRaySamples = 0;
};

ElementSolution solveElements(const PatchMesh& patches, ElementRowSource& rows, const ElementProblemFn& problemFor,
                              const SolveOptions& solve, const ElementOptions& options = {});

}  // namespace luz
