// The gathering solvers over patches and elements (Cohen, Greenberg, Immel & Brock, "An Efficient
// Radiosity Approach for Realistic Image Synthesis", IEEE CG&A 1986, substructuring): Jacobi,
// Gauss-Seidel and Gaussian elimination with a matrix of patches x elements.
//
// One hemicube at each patch p over the elements (ElementRowSource, element_rows.h) gives F_e,p for
// every element e, the receiver factor by shooting.h's rule (closed form from e's centre to p times
// the visibility p's hemicube saw). Those P x E floats are the whole matrix. Each element gathers
// from the patches, and a patch's radiosity is the area-weighted mean of its elements':
//
//     B_e = E_e + rho_e sum_p F_e,p B_p,      B_p = sum_{e in p} (A_e / A_p) B_e.
//
// - Jacobi: every B_e from the last sweep's patch means; Gauss-Seidel: elements in order, each
//   patch mean updated as soon as one of its elements changes. Both stop as the patch solvers do
//   (solvers.h, describeBoundedStop): when residual / (1 - q) is below the tolerance, with the
//   residual over elements (CONVENTIONS.md's, max_e |B_e - E_e - rho_e sum_p F_e,p B_p| / max B_e)
//   and q from the bound below.
// - The error bound. The element operator is T = R W (W: elements to patch means, norm 1; R: patch
//   radiosities to what each element reflects, norm q_e = max_e max_c rho_e,c sum_p F_e,p), and
//   (I - T)^-1 = I + R (I - K)^-1 W with K = W R the patch operator (norm q_p = max_p of the
//   area mean of its elements' rho_e sum F_e,p). So |B - B*| <= residual (1 + q_e / (1 - q_p)),
//   which is 1 / (1 - q) with q = q_e / (1 - q_p + q_e): the patch solvers' q when q_e = q_p (one
//   element per patch). With the rows capped at 1 (elementMatrix), q_e <= max rho < 1, so the
//   bound always exists (with surfaces both mirror and diffuse, capped at the rows' bound, it
//   need not: then there is none).
// - Direct: substituting the elements into the patch means gives the patch system
//   (I - K) B_p = E_p with K_pq = sum_{e in p} (A_e / A_p) rho_e F_e,q (per channel, P x P),
//   solved by the patch solver's Gaussian elimination; then each B_e by one gather.
//
// Adaptive subdivision (subdivision.h) after a converged solve: the pass is element_split.h's
// (splitAndShare, the shooter's, without its re-gathering rows), the matrix is made again over
// the new elements (P hemicubes a pass), and the solve goes on
// from the current solution: an element not split keeps its B, a child starts from one gather of
// the current patch radiosities (E_c + rho_c sum_p F_c,p B_p), not from B = E. The direct solver
// simply solves again.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "radiosity/elements/element_solver.h"
#include "radiosity/solve/solvers.h"

namespace luz {

// F_e,p for every element e and patch p, stored element-major: row e (the patches it gathers
// from) is contiguous, so a sweep reads the matrix in order. P x E floats in all.
// With channels 3 (mirrors or glass that tint, ElementRowSource::channels), channel c's matrix is
// the block at values[c elements patches]; with 1 it serves all three channels.
struct ElementMatrix {
    uint32_t elements = 0, patches = 0;
    std::vector<float> values;  // values[e * patches + p] = F_e,p
    uint32_t capped = 0;        // rows that summed above the cap and were scaled to it (elementMatrix)
    double cap = 1.0;           // 1, or the rows' bound (ElementRowSource::rowBound)
    uint32_t channels = 1;
    const float* row(uint32_t e, int c = 0) const {
        return values.data() + (channels == 3 ? size_t(c) * elements * patches : 0) + size_t(e) * patches;
    }
    float at(uint32_t e, uint32_t p, int c = 0) const { return row(e, c)[p]; }
    static uint64_t bytesFor(uint64_t patches, uint64_t elements, uint32_t channels = 1) {
        return channels * patches * elements * sizeof(float);
    }
};

// One row source call per batch of patches (rows.reset(elements) must have been called). An
// element sees at most its whole hemisphere, so a row that sums above 1 is scaled to sum 1: the
// receiver factors of a tiny element next to a big patch can sum to 1.45 (the Cornell box's 8 mm
// floor elements at the short block: where no hemicube cell falls on a receiver, shooting.h counts
// it as visible from every patch in front, so what the block hides from it is counted too), which
// creates light and leaves the iteration no error bound (q >= 1). Where surfaces both mirror and
// diffuse land the same light again, the cap is the rows' bound instead (rows.rowBound()).
// Progressive refinement uses the rows as they are (capRows false: these rows too, for comparing
// the two).
ElementMatrix elementMatrix(const ElementMesh& elements, ElementRowSource& rows, bool capRows = true);

// B_p = area-weighted mean of p's elements' B (areas from the element problem).
std::vector<glm::dvec3> patchMeans(const ElementMesh& elements, const RadiosityProblem& problem,
                                   std::span<const glm::dvec3> elementB);
// The residual over elements and the q of the error bound (see above; q_p when q_p >= 1: no bound).
double elementResidual(const ElementMatrix& F, const ElementMesh& elements, const RadiosityProblem& problem,
                       std::span<const glm::dvec3> elementB);
double elementReflectedFractionBound(const ElementMatrix& F, const ElementMesh& elements,
                                     const RadiosityProblem& problem);

// The solvers. problem: per element. start: B_e to start from (empty: E). The result's radiosity
// is per element; iterations, residual, history and message as the patch solvers'.
SolveResult solveElementJacobi(const ElementMatrix& F, const ElementMesh& elements, const RadiosityProblem& problem,
                               const SolveOptions& options, std::vector<glm::dvec3> start = {});
SolveResult solveElementGaussSeidel(const ElementMatrix& F, const ElementMesh& elements,
                                    const RadiosityProblem& problem, const SolveOptions& options,
                                    std::vector<glm::dvec3> start = {});
// Throws luz::Error above kDirectSolverMaxPatches patches (the patch system is P x P).
SolveResult solveElementDirect(const ElementMatrix& F, const ElementMesh& elements, const RadiosityProblem& problem);

// A solver of the three above shape (the GPU Jacobi, radiosity/elements/element_jacobi_gpu.h, is one).
using ElementGatherFn = std::function<SolveResult(const ElementMatrix&, const ElementMesh&, const RadiosityProblem&,
                                                  const SolveOptions&, std::vector<glm::dvec3> start)>;
// The CPU solver for `solver` (jacobi, gauss-seidel or direct; luz::Error for progressive).
ElementGatherFn cpuElementGather(Solver solver);

struct ElementGatherOptions {
    SubdivisionOptions subdivision;  // threshold 0: one element per patch, no subdivision
    uint32_t maxPasses = 8;          // subdivision passes at most
    // Bytes of the P x E matrix allowed (0: no limit). The first matrix (one element per patch)
    // above it is a luz::Error; a split whose matrix would exceed it is not made (a warning), and
    // the solution stays on the elements it has.
    uint64_t matrixBudgetBytes = 0;
    std::string source;  // the scene's file, for the messages
    bool capRows = true;  // elementMatrix's cap of rows above 1
};

// The whole element solve: elements = patches, the matrix, the solve, then split passes while the
// solve converged and something is split. result.radiosity per patch (the area mean of its
// elements'), iterations the sweeps of all passes together; rowsMade counts hemicubes.
ElementSolution solveElementsGathering(const PatchMesh& patches, ElementRowSource& rows,
                                       const ElementProblemFn& problemFor, const ElementGatherFn& solve,
                                       const SolveOptions& options, const ElementGatherOptions& gather);

}  // namespace luz
