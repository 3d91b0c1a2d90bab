// CPU radiosity solvers (see solvers.h).
#include "radiosity/solve/solvers.h"

#include <algorithm>
#include <cmath>

#include <tbb/parallel_for.h>

#include "core/error.h"
#include "core/strings.h"
#include "radiosity/solve/progressive_stepper.h"

namespace luz {
namespace {

double maxComponent(const std::vector<glm::dvec3>& v) {
    double m = 0.0;
    for (const auto& x : v) m = std::max({m, x.x, x.y, x.z});
    return m;
}

bool finite(const std::vector<glm::dvec3>& v) {
    return std::all_of(v.begin(), v.end(), [](const glm::dvec3& x) {
        return std::isfinite(x.x) && std::isfinite(x.y) && std::isfinite(x.z);
    });
}

uint32_t sweepLimit(const SolveOptions& o) { return o.maxIterations ? o.maxIterations : kDefaultMaxSweeps; }

}  // namespace

void describeStop(SolveResult& r, double tolerance, const char* measure, double value, const std::string& label) {
    const std::string name = label.empty() ? r.solver : label;
    const char* steps = r.solver == "progressive" ? "shots" : "iterations";
    r.converged = value < tolerance;
    r.message = r.converged ? strf("%s converged: %s %.3g < %.3g after %u %s", name.c_str(), measure, value, tolerance,
                                   r.iterations, steps)
                            : strf("%s stopped without converging: %s %.3g >= %.3g after %u %s (the limit)", name.c_str(),
                                   measure, value, tolerance, r.iterations, steps);
}

void describeBoundedStop(SolveResult& r, double tolerance, double res, double q, const std::string& label) {
    r.errorBound = errorBound(res, q);
    describeStop(r, tolerance, "error bound", r.errorBound, label);
    r.message += strf(" (residual %.3g / (1 - q), q = %.6g the largest row of rho F)", res, q);
}

const char* solverName(Solver s) {
    switch (s) {
        case Solver::progressive: return "progressive";
        case Solver::jacobi: return "jacobi";
        case Solver::gaussSeidel: return "gauss-seidel";
        case Solver::direct: return "direct";
    }
    return "?";
}

double jacobiSweep(const FormFactorMatrix& F, const RadiosityProblem& problem, const std::vector<glm::dvec3>& B,
                   std::vector<glm::dvec3>& next) {
    const uint32_t n = F.n;
    next.resize(n);
    std::vector<double> rowChange(n);
    tbb::parallel_for(tbb::blocked_range<uint32_t>(0, n, 32), [&](const tbb::blocked_range<uint32_t>& range) {
        for (uint32_t i = range.begin(); i != range.end(); ++i) {
            next[i] = problem.emission[i] + problem.rho[i] * gatherRow(F, i, B);
            const glm::dvec3 d = glm::abs(next[i] - B[i]);
            rowChange[i] = std::max({d.x, d.y, d.z});
        }
    });
    const double maxB = maxComponent(B);
    const double change = n ? *std::max_element(rowChange.begin(), rowChange.end()) : 0.0;
    return maxB > 0.0 ? change / maxB : change;
}

SolveResult solveJacobi(const FormFactorMatrix& F, const RadiosityProblem& problem, const SolveOptions& options) {
    SolveResult r;
    r.solver = "jacobi";
    std::vector<glm::dvec3> B = problem.emission, next;
    const uint32_t limit = sweepLimit(options);
    const double q = reflectedFractionBound(F, problem);
    double res = 0.0;
    for (;;) {
        // next = E + rho F B; its difference from B is exactly B's residual.
        res = jacobiSweep(F, problem, B, next);
        r.history.push_back(res);
        if (errorBound(res, q) < options.tolerance || r.iterations >= limit || !std::isfinite(res)) break;
        B.swap(next);
        ++r.iterations;
    }
    r.radiosity = std::move(B);  // the iterate whose residual was just measured
    r.residual = res;
    describeBoundedStop(r, options.tolerance, res, q);
    return r;
}

SolveResult solveGaussSeidel(const FormFactorMatrix& F, const RadiosityProblem& problem, const SolveOptions& options) {
    const uint32_t n = F.n;
    SolveResult r;
    r.solver = "gauss-seidel";
    std::vector<glm::dvec3> B = problem.emission;
    const uint32_t limit = sweepLimit(options);
    const double q = reflectedFractionBound(F, problem);
    double res = residual(F, problem, B);
    r.history.push_back(res);
    while (!(errorBound(res, q) < options.tolerance) && r.iterations < limit && std::isfinite(res)) {
        for (uint32_t i = 0; i < n; ++i) {
            const glm::dvec3 gathered = gatherRow(F, i, B);
            // Solve row i for B_i with the self term F_ii (zero for planar patches; a patch seeing
            // itself in a mirror) moved left.
            const glm::dvec3 fii(F.at(i, i, 0), F.at(i, i, 1), F.at(i, i, 2));
            const glm::dvec3 self = problem.rho[i] * fii;
            B[i] = (problem.emission[i] + problem.rho[i] * (gathered - fii * B[i])) / (1.0 - self);
        }
        ++r.iterations;
        res = residual(F, problem, B);
        r.history.push_back(res);
    }
    r.radiosity = std::move(B);
    r.residual = res;
    describeBoundedStop(r, options.tolerance, res, q);
    return r;
}

void gaussianElimination(std::vector<double>& A, std::vector<double>& b, uint32_t n) {
    if (A.size() != size_t(n) * n || b.size() != n) throw Error("gaussian elimination: matrix of the wrong size");
    // Partial pivoting; row updates in parallel.
    for (uint32_t k = 0; k < n; ++k) {
        uint32_t pivot = k;
        for (uint32_t i = k + 1; i < n; ++i)
            if (std::abs(A[size_t(i) * n + k]) > std::abs(A[size_t(pivot) * n + k])) pivot = i;
        if (!(std::abs(A[size_t(pivot) * n + k]) > 1e-300))
            throw Error("direct solver: the radiosity system is singular (is some reflectance 1?)");
        if (pivot != k) {
            std::swap_ranges(A.begin() + long(size_t(k) * n), A.begin() + long(size_t(k + 1) * n),
                             A.begin() + long(size_t(pivot) * n));
            std::swap(b[k], b[pivot]);
        }
        const double* pivotRow = A.data() + size_t(k) * n;
        tbb::parallel_for(tbb::blocked_range<uint32_t>(k + 1, n, 16), [&](const tbb::blocked_range<uint32_t>& range) {
            for (uint32_t i = range.begin(); i != range.end(); ++i) {
                double* row = A.data() + size_t(i) * n;
                const double f = row[k] / pivotRow[k];
                if (f == 0.0) continue;
                for (uint32_t j = k; j < n; ++j) row[j] -= f * pivotRow[j];
                b[i] -= f * b[k];
            }
        });
    }
    for (uint32_t i = n; i-- > 0;) {
        double s = b[i];
        for (uint32_t j = i + 1; j < n; ++j) s -= A[size_t(i) * n + j] * b[j];
        b[i] = s / A[size_t(i) * n + i];
    }
}

SolveResult solveDirect(const FormFactorMatrix& F, const RadiosityProblem& problem) {
    const uint32_t n = F.n;
    if (n > kDirectSolverMaxPatches)
        throw Error(strf("the direct solver handles at most %u patches (O(N^3) time, %.1f GiB for this scene); this "
                         "scene has %u: use --solver jacobi, gauss-seidel or progressive, or fewer patches",
                         kDirectSolverMaxPatches, double(n) * n * 8 / (1u << 30), n));
    SolveResult r;
    r.solver = "direct";
    r.radiosity.assign(n, glm::dvec3(0.0));
    std::vector<double> A(size_t(n) * n), b(n);
    for (int c = 0; c < 3; ++c) {
        for (uint32_t i = 0; i < n; ++i) {
            for (uint32_t j = 0; j < n; ++j) A[size_t(i) * n + j] = -problem.rho[i][c] * double(F.at(i, j, c));
            A[size_t(i) * n + i] += 1.0;
            b[i] = problem.emission[i][c];
        }
        gaussianElimination(A, b, n);
        for (uint32_t i = 0; i < n; ++i) r.radiosity[i][c] = b[i];
    }
    r.iterations = 1;
    r.residual = residual(F, problem, r.radiosity);
    r.errorBound = errorBound(r.residual, reflectedFractionBound(F, problem));
    r.history.push_back(r.residual);
    r.converged = finite(r.radiosity);
    r.message = strf("direct solve of %u patches: residual %.3g", n, r.residual);
    return r;
}

SolveResult solveProgressive(const FormFactorRowFn& receiverFn, const RadiosityProblem& problem, const SolveOptions& options,
                             const ProgressiveOptions& progressive) {
    ProgressiveStepper stepper(receiverFn, problem, options, progressive);
    while (!stepper.done()) stepper.step();
    return stepper.result();
}

}  // namespace luz
