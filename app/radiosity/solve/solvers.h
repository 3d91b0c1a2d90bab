// CPU radiosity solvers on one RadiosityProblem: Jacobi and Gauss-Seidel iteration, Gaussian
// elimination with partial pivoting, and progressive refinement shooting (Cohen, Chen, Wallace,
// Greenberg, "A Progressive Refinement Approach to Fast Radiosity Image Generation", SIGGRAPH 1988).
#pragma once

#include "radiosity/solve/problem.h"

namespace luz {

enum class Solver { progressive, jacobi, gaussSeidel, direct };
const char* solverName(Solver s);

// Default iteration limits when SolveOptions::maxIterations is 0.
constexpr uint32_t kDefaultMaxSweeps = 10000;
// Progressive refinement: shots per patch, times the patch count.
constexpr uint32_t kDefaultShotsPerPatch = 50;
// Gaussian elimination is O(N^3) time and O(N^2) doubles: refused above this size.
constexpr uint32_t kDirectSolverMaxPatches = 4096;

// One Jacobi sweep, next = E + rho (F B), in parallel; returns B's residual (CONVENTIONS.md),
// which is exactly max |next - B| / max B. solveJacobi and the live solver of `luz view` share it.
double jacobiSweep(const FormFactorMatrix& F, const RadiosityProblem& problem, const std::vector<glm::dvec3>& B,
                   std::vector<glm::dvec3>& next);

// B <- E + rho (F B), from B = E, all three channels at once.
SolveResult solveJacobi(const FormFactorMatrix& F, const RadiosityProblem& problem, const SolveOptions& options);

// In-place sweeps in patch order; the residual is evaluated exactly after each sweep.
SolveResult solveGaussSeidel(const FormFactorMatrix& F, const RadiosityProblem& problem, const SolveOptions& options);

// (I - diag(rho) F) B = E per channel in double precision. Throws luz::Error above
// kDirectSolverMaxPatches.
SolveResult solveDirect(const FormFactorMatrix& F, const RadiosityProblem& problem);

// Solves A x = b by Gaussian elimination with partial pivoting (row updates in parallel), A
// row-major n x n: A is destroyed and b becomes x. Throws luz::Error when A is singular.
// solveDirect and the element direct solver (element_gathering.h) share it.
void gaussianElimination(std::vector<double>& A, std::vector<double>& b, uint32_t n);

// Shoots from the patch with the most unshot power until the unshot fraction is below the
// tolerance. receiverFn(i, row) gives, for shooter i, row[j] = F_ji: the form factor of each
// receiver j to the shooter (from one hemicube at i, see shooting.h), so a shot adds
// dB_j = rho_j F_ji dB_i. Rows are cached while they fit cacheBytes. The returned radiosity
// includes the ambient term (ambient.h) for display. It runs a
// ProgressiveStepper (progressive_stepper.h) to the end.
struct ProgressiveOptions {
    size_t cacheBytes = size_t(256) << 20;
    // Rows made at once on a cache miss (the shooter's and the next uncached ones by unshot
    // power), in parallel; receiverFn must then be thread-safe. 1: one row at a time.
    uint32_t prefetch = 1;
    double* rowSeconds = nullptr;  // if set: wall time spent making rows (the rest is shooting)
    // Channels of each row receiverFn makes: 1 (one for all three), or 3 where mirrors or glass
    // tint (rows of 3 n: channel c's F_ji at [c n + j], HemicubeCpu::channels()).
    uint32_t channels = 1;
    // The most a row sums to: 1, or SpecularPaths::rowBound where surfaces both mirror and diffuse
    // pass light back and forth; it caps a shot's landing fraction (ambient.h).
    double rowBound = 1.0;
};
SolveResult solveProgressive(const FormFactorRowFn& receiverFn, const RadiosityProblem& problem, const SolveOptions& options,
                             const ProgressiveOptions& progressive = {});

// Sets r.converged (value < tolerance) and the one-line r.message every solver reports, naming
// the solver (or label) and the measure: "... stopped without converging ... (the limit)".
void describeStop(SolveResult& r, double tolerance, const char* measure, double value, const std::string& label = "");

// describeStop for the gathering solvers (Jacobi, Gauss-Seidel, CPU and GPU): they stop when the
// error bound residual / (1 - q) is below the tolerance (q = reflectedFractionBound, problem.h),
// not the residual alone, whose error can be 1 / (1 - q) times larger (500x at rho = 0.998).
// The message names both numbers.
void describeBoundedStop(SolveResult& r, double tolerance, double residual, double q, const std::string& label = "");

}  // namespace luz
