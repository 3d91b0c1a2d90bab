// Patches and elements run to the end (see element_solver.h).
#include "radiosity/elements/element_solver.h"

#include "radiosity/elements/element_stepper.h"

namespace luz {

ElementSolution solveElements(const PatchMesh& patches, ElementRowSource& rows, const ElementProblemFn& problemFor,
                              const SolveOptions& solve, const ElementOptions& options) {
    ElementStepper stepper(patches, rows, problemFor, solve, options);
    while (!stepper.done()) stepper.step();
    return stepper.solution();
}

}  // namespace luz
