// Jacobi, Gauss-Seidel and direct solvers over patches and elements (see element_gathering.h).
#include "radiosity/elements/element_gathering.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <tbb/parallel_for.h>

#include "core/error.h"
#include "core/log.h"
#include "core/strings.h"
#include "radiosity/elements/element_split.h"

namespace luz {
namespace {

using Clock = std::chrono::steady_clock;

uint32_t sweepLimit(const SolveOptions& o) { return o.maxIterations ? o.maxIterations : kDefaultMaxSweeps; }

double maxComponent(std::span<const glm::dvec3> v) {
    double m = 0.0;
    for (const auto& x : v) m = std::max({m, x.x, x.y, x.z});
    return m;
}

// sum_p F_e,p B_p for element e, per channel.
glm::dvec3 gather(const ElementMatrix& F, uint32_t e, std::span<const glm::dvec3> patchB) {
    glm::dvec3 sum(0.0);
    if (F.channels != 3) {
        const float* row = F.row(e);
        for (uint32_t p = 0; p < F.patches; ++p) sum += double(row[p]) * patchB[p];
        return sum;
    }
    for (int c = 0; c < 3; ++c) {
        const float* row = F.row(e, c);
        for (uint32_t p = 0; p < F.patches; ++p) sum[c] += double(row[p]) * patchB[p][c];
    }
    return sum;
}

// A_e / A_p per element.
std::vector<double> areaWeights(const ElementMesh& elements, const RadiosityProblem& problem) {
    std::vector<double> w(elements.size(), 0.0);
    for (uint32_t p = 0; p < elements.patchCount(); ++p) {
        double area = 0.0;
        for (uint32_t e = elements.first[p]; e < elements.first[p + 1]; ++e) area += problem.area[e];
        for (uint32_t e = elements.first[p]; e < elements.first[p + 1]; ++e)
            w[e] = area > 0.0 ? problem.area[e] / area : 1.0 / double(elements.first[p + 1] - elements.first[p]);
    }
    return w;
}

void checkSizes(const ElementMatrix& F, const ElementMesh& elements, const RadiosityProblem& problem) {
    if (F.elements != elements.size() || F.patches != elements.patchCount() || problem.size() != elements.size() ||
        F.values.size() != size_t(F.channels) * F.elements * F.patches || (F.channels != 1 && F.channels != 3))
        throw Error(strf("element solver: a %u x %u matrix, %zu elements on %u patches and a problem of %zu",
                         F.elements, F.patches, elements.size(), elements.patchCount(), problem.size()));
}

std::vector<glm::dvec3> startingPoint(const RadiosityProblem& problem, std::vector<glm::dvec3> start) {
    if (start.empty()) return problem.emission;
    if (start.size() != problem.size()) throw Error("element solver: a starting point of the wrong size");
    return start;
}

}  // namespace

ElementMatrix elementMatrix(const ElementMesh& elements, ElementRowSource& rows, bool capRows) {
    ElementMatrix F;
    F.elements = uint32_t(elements.size());
    F.patches = elements.patchCount();
    F.channels = rows.channels();
    const size_t block = size_t(F.elements) * F.patches;
    F.values.assign(F.channels * block, 0.0f);
    // Rows come patch-major (one hemicube per patch); transposed into element rows batch by batch.
    const uint32_t batch = 32;
    std::vector<uint32_t> shooters;
    std::vector<float> out;
    const size_t rowSize = size_t(F.channels) * F.elements;
    for (uint32_t p0 = 0; p0 < F.patches; p0 += batch) {
        const uint32_t count = std::min(batch, F.patches - p0);
        shooters.resize(count);
        for (uint32_t k = 0; k < count; ++k) shooters[k] = p0 + k;
        out.resize(size_t(count) * rowSize);
        rows.rows(shooters, out);
        tbb::parallel_for(tbb::blocked_range<uint32_t>(0, F.elements, 256), [&](const tbb::blocked_range<uint32_t>& r) {
            for (uint32_t c = 0; c < F.channels; ++c)
                for (uint32_t e = r.begin(); e != r.end(); ++e)
                    for (uint32_t k = 0; k < count; ++k)
                        F.values[c * block + size_t(e) * F.patches + p0 + k] = out[k * rowSize + c * F.elements + e];
        });
    }
    // No element receives from more than its whole hemisphere (in any channel): a row above 1 is
    // scaled to 1. Where surfaces both mirror and diffuse pass the same light on again and again,
    // rows sum to more (two facing polished half-metal plates: 1.78): the cap is then the rows'
    // bound (extendedRowBound), which at 1 had read those plates 2.2 for 50.
    F.cap = rows.rowBound();
    if (!capRows) return F;
    std::vector<uint8_t> capped(F.elements, 0);
    tbb::parallel_for(uint32_t(0), F.elements, [&](uint32_t e) {
        for (uint32_t c = 0; c < F.channels; ++c) {
            float* row = F.values.data() + c * block + size_t(e) * F.patches;
            double sum = 0.0;
            for (uint32_t p = 0; p < F.patches; ++p) sum += double(row[p]);
            if (!(sum > F.cap)) continue;
            for (uint32_t p = 0; p < F.patches; ++p) row[p] = float(double(row[p]) * F.cap / sum);
            capped[e] = 1;
        }
    });
    F.capped = uint32_t(std::count(capped.begin(), capped.end(), uint8_t(1)));
    return F;
}

std::vector<glm::dvec3> patchMeans(const ElementMesh& elements, const RadiosityProblem& problem,
                                   std::span<const glm::dvec3> elementB) {
    const std::vector<double> w = areaWeights(elements, problem);
    std::vector<glm::dvec3> out(elements.patchCount(), glm::dvec3(0.0));
    for (uint32_t p = 0; p < elements.patchCount(); ++p)
        for (uint32_t e = elements.first[p]; e < elements.first[p + 1]; ++e) out[p] += w[e] * elementB[e];
    return out;
}

double elementResidual(const ElementMatrix& F, const ElementMesh& elements, const RadiosityProblem& problem,
                       std::span<const glm::dvec3> elementB) {
    const std::vector<glm::dvec3> patchB = patchMeans(elements, problem, elementB);
    std::vector<double> rowResidual(F.elements, 0.0);
    tbb::parallel_for(tbb::blocked_range<uint32_t>(0, F.elements, 64), [&](const tbb::blocked_range<uint32_t>& r) {
        for (uint32_t e = r.begin(); e != r.end(); ++e) {
            const glm::dvec3 d = glm::abs(elementB[e] - problem.emission[e] - problem.rho[e] * gather(F, e, patchB));
            rowResidual[e] = std::max({d.x, d.y, d.z});
        }
    });
    const double maxB = maxComponent(elementB);
    const double maxR = rowResidual.empty() ? 0.0 : *std::max_element(rowResidual.begin(), rowResidual.end());
    return maxB > 0.0 ? maxR / maxB : maxR;
}

double elementReflectedFractionBound(const ElementMatrix& F, const ElementMesh& elements,
                                     const RadiosityProblem& problem) {
    const std::vector<double> w = areaWeights(elements, problem);
    std::vector<glm::dvec3> rowSum(F.elements);  // rho_e sum_p F_e,p per channel
    tbb::parallel_for(uint32_t(0), F.elements, [&](uint32_t e) {
        glm::dvec3 sum(0.0);
        for (int c = 0; c < 3; ++c) {
            const float* row = F.row(e, c);
            for (uint32_t p = 0; p < F.patches; ++p) sum[c] += double(row[p]);
        }
        rowSum[e] = problem.rho[e] * sum;
    });
    double qe = 0.0, qp = 0.0;
    for (uint32_t e = 0; e < F.elements; ++e) qe = std::max({qe, rowSum[e].x, rowSum[e].y, rowSum[e].z});
    for (uint32_t p = 0; p < elements.patchCount(); ++p) {
        glm::dvec3 sum(0.0);
        for (uint32_t e = elements.first[p]; e < elements.first[p + 1]; ++e) sum += w[e] * rowSum[e];
        qp = std::max({qp, sum.x, sum.y, sum.z});
    }
    if (!(qp < 1.0)) return qp;  // no bound (cannot happen with rows capped at 1 and rho < 1)
    // 1 / (1 - q) = 1 + qe / (1 - qp); exactly qe = qp = q with one element per patch.
    return qe == qp ? qe : qe / (1.0 - qp + qe);
}

SolveResult solveElementJacobi(const ElementMatrix& F, const ElementMesh& elements, const RadiosityProblem& problem,
                               const SolveOptions& options, std::vector<glm::dvec3> start) {
    checkSizes(F, elements, problem);
    SolveResult r;
    r.solver = "jacobi";
    std::vector<glm::dvec3> B = startingPoint(problem, std::move(start)), next(B.size());
    std::vector<double> change(B.size());
    const uint32_t limit = sweepLimit(options);
    const double q = elementReflectedFractionBound(F, elements, problem);
    double res = 0.0;
    for (;;) {
        // next = E + rho F (means of B); its difference from B is exactly B's residual.
        const std::vector<glm::dvec3> patchB = patchMeans(elements, problem, B);
        tbb::parallel_for(tbb::blocked_range<uint32_t>(0, F.elements, 32), [&](const tbb::blocked_range<uint32_t>& rg) {
            for (uint32_t e = rg.begin(); e != rg.end(); ++e) {
                next[e] = problem.emission[e] + problem.rho[e] * gather(F, e, patchB);
                const glm::dvec3 d = glm::abs(next[e] - B[e]);
                change[e] = std::max({d.x, d.y, d.z});
            }
        });
        const double maxB = maxComponent(B);
        const double maxChange = change.empty() ? 0.0 : *std::max_element(change.begin(), change.end());
        res = maxB > 0.0 ? maxChange / maxB : maxChange;
        r.history.push_back(res);
        if (errorBound(res, q) < options.tolerance || r.iterations >= limit || !std::isfinite(res)) break;
        B.swap(next);
        ++r.iterations;
    }
    r.radiosity = std::move(B);  // the iterate whose residual was just measured
    r.residual = res;
    describeBoundedStop(r, options.tolerance, res, q, "jacobi (elements)");
    return r;
}

SolveResult solveElementGaussSeidel(const ElementMatrix& F, const ElementMesh& elements,
                                    const RadiosityProblem& problem, const SolveOptions& options,
                                    std::vector<glm::dvec3> start) {
    checkSizes(F, elements, problem);
    SolveResult r;
    r.solver = "gauss-seidel";
    std::vector<glm::dvec3> B = startingPoint(problem, std::move(start));
    const std::vector<double> w = areaWeights(elements, problem);
    const uint32_t limit = sweepLimit(options);
    const double q = elementReflectedFractionBound(F, elements, problem);
    double res = elementResidual(F, elements, problem, B);
    r.history.push_back(res);
    while (!(errorBound(res, q) < options.tolerance) && r.iterations < limit && std::isfinite(res)) {
        // The means exactly from B at the start of each sweep (no drift from the updates below).
        std::vector<glm::dvec3> patchB = patchMeans(elements, problem, B);
        for (uint32_t e = 0; e < F.elements; ++e) {
            // F_e,parent(e) is 0 (a patch's hemicube does not see its own elements): no self term.
            const glm::dvec3 b = problem.emission[e] + problem.rho[e] * gather(F, e, patchB);
            patchB[elements.parent[e]] += w[e] * (b - B[e]);
            B[e] = b;
        }
        ++r.iterations;
        res = elementResidual(F, elements, problem, B);
        r.history.push_back(res);
    }
    r.radiosity = std::move(B);
    r.residual = res;
    describeBoundedStop(r, options.tolerance, res, q, "gauss-seidel (elements)");
    return r;
}

SolveResult solveElementDirect(const ElementMatrix& F, const ElementMesh& elements, const RadiosityProblem& problem) {
    checkSizes(F, elements, problem);
    const uint32_t n = F.patches;
    if (n > kDirectSolverMaxPatches)
        throw Error(strf("the direct solver handles at most %u patches (O(N^3) time, %.1f GiB for this scene); this "
                         "scene has %u: use --solver jacobi, gauss-seidel or progressive, or fewer patches",
                         kDirectSolverMaxPatches, double(n) * n * 8 / (1u << 30), n));
    SolveResult r;
    r.solver = "direct";
    const std::vector<double> w = areaWeights(elements, problem);
    std::vector<glm::dvec3> patchE = patchMeans(elements, problem, problem.emission), patchB(n, glm::dvec3(0.0));
    std::vector<double> A(size_t(n) * n), b(n);
    for (int c = 0; c < 3; ++c) {
        // A = I - K, K_pq = sum_{e in p} (A_e / A_p) rho_e F_e,q; rows of K in parallel.
        tbb::parallel_for(tbb::blocked_range<uint32_t>(0, n, 8), [&](const tbb::blocked_range<uint32_t>& range) {
            for (uint32_t p = range.begin(); p != range.end(); ++p) {
                double* row = A.data() + size_t(p) * n;
                std::fill(row, row + n, 0.0);
                for (uint32_t e = elements.first[p]; e < elements.first[p + 1]; ++e) {
                    const double k = w[e] * problem.rho[e][c];
                    if (k == 0.0) continue;
                    const float* f = F.row(e, c);
                    for (uint32_t j = 0; j < n; ++j) row[j] -= k * double(f[j]);
                }
                row[p] += 1.0;
                b[p] = patchE[p][c];
            }
        });
        gaussianElimination(A, b, n);
        for (uint32_t p = 0; p < n; ++p) patchB[p][c] = b[p];
    }
    r.radiosity.resize(F.elements);
    tbb::parallel_for(uint32_t(0), F.elements, [&](uint32_t e) {
        r.radiosity[e] = problem.emission[e] + problem.rho[e] * gather(F, e, patchB);
    });
    r.iterations = 1;
    r.residual = elementResidual(F, elements, problem, r.radiosity);
    r.history.push_back(r.residual);
    r.converged = std::all_of(r.radiosity.begin(), r.radiosity.end(), [](const glm::dvec3& x) {
        return std::isfinite(x.x) && std::isfinite(x.y) && std::isfinite(x.z);
    });
    r.message = strf("direct solve of %u patches (%u elements): residual %.3g", n, F.elements, r.residual);
    return r;
}

ElementGatherFn cpuElementGather(Solver solver) {
    switch (solver) {
        case Solver::jacobi: return solveElementJacobi;
        case Solver::gaussSeidel: return solveElementGaussSeidel;
        case Solver::direct:
            return [](const ElementMatrix& F, const ElementMesh& e, const RadiosityProblem& problem,
                      const SolveOptions&, std::vector<glm::dvec3>) { return solveElementDirect(F, e, problem); };
        case Solver::progressive: break;
    }
    throw Error("element gathering: progressive refinement shoots (element_solver.h), it does not gather");
}

namespace {

class GatheringSolve {
public:
    GatheringSolve(const PatchMesh& patches, ElementRowSource& rows, const ElementProblemFn& problemFor,
                   const ElementGatherFn& solve, const SolveOptions& options, const ElementGatherOptions& gather,
                   ElementSolution& out)
        : rows_(rows), problemFor_(problemFor), solve_(solve), options_(options), gather_(gather), out_(out),
          e_(out.elements) {
        e_ = makeElements(patches);
        rows_.reset(e_);  // before any hemicube: it says how many channels the matrix has
        const uint64_t bytes = ElementMatrix::bytesFor(patches.size(), patches.size(), rows_.channels());
        if (gather.matrixBudgetBytes && bytes > gather.matrixBudgetBytes)
            throw Error(strf("%s: the patches x elements matrix (%zu x %zu%s, %.1f MiB) is above the memory budget of "
                             "%.1f MiB: use --solver progressive (O(N) memory) or fewer patches",
                             gather.source.c_str(), patches.size(), patches.size(),
                             rows_.channels() == 3 ? ", three channels for tinted mirrors or glass" : "",
                             bytes / 1048576.0, gather.matrixBudgetBytes / 1048576.0));
        problem_ = problemFor_(e_.mesh);
        buildMatrix();
    }

    void run() {
        solveFrom({});
        for (uint32_t pass = 0; pass < gather_.maxPasses && out_.result.converged; ++pass) {
            if (!refine()) break;
            ++out_.passes;
        }
        finish();
    }

private:
    void buildMatrix() {
        const auto t0 = Clock::now();
        F_ = elementMatrix(e_, rows_, gather_.capRows);
        out_.rowSeconds += std::chrono::duration<double>(Clock::now() - t0).count();
        out_.rowsMade += e_.patchCount();
    }

    void solveFrom(std::vector<glm::dvec3> start) {
        const SolveResult r = solve_(F_, e_, problem_, options_, std::move(start));
        B_ = r.radiosity;
        SolveResult& total = out_.result;
        const uint32_t before = total.iterations;
        const std::vector<double> history = std::move(total.history);
        total = r;
        total.iterations = before + r.iterations;
        total.history = history;
        total.history.insert(total.history.end(), r.history.begin(), r.history.end());
    }

    // One subdivision pass after a converged solve; false when nothing was (or could be) split.
    bool refine() {
        // The split itself is element_split's (the same pass the shooter makes): flags by the
        // split rule, the split, the new elements' E and rho, the rows reset.
        RadiosityProblem patch = patchProblemOf(e_, problem_);
        std::vector<glm::dvec3> received(e_.size());
        for (size_t i = 0; i < received.size(); ++i) received[i] = B_[i] - problem_.emission[i];
        const ElementLight light{e_, problem_, patch, received};
        const std::vector<uint8_t> split = splitFlags(light, gather_.subdivision);
        const size_t count = size_t(std::count(split.begin(), split.end(), uint8_t(1)));
        if (count == 0) return false;
        const uint64_t bytes = ElementMatrix::bytesFor(e_.patchCount(), e_.size() + 3 * count, rows_.channels());
        if (gather_.matrixBudgetBytes && bytes > gather_.matrixBudgetBytes) {
            log::warn(strf("%s: subdivision stopped at %zu elements: splitting %zu more needs a %u x %zu matrix (%.1f "
                           "MiB), above the memory budget of %.1f MiB",
                           gather_.source.c_str(), e_.size(), count, e_.patchCount(), e_.size() + 3 * count,
                           bytes / 1048576.0, gather_.matrixBudgetBytes / 1048576.0));
            return false;
        }
        const std::vector<glm::dvec3> patchB = patchMeans(e_, problem_, B_), before = B_;
        // No re-gathering rows: the whole matrix over the new elements comes next, and the children
        // start from one gather with it (their shared-out light is not used).
        ElementOptions options;
        options.subdivision = gather_.subdivision;
        options.maxRegatherShooters = 0;
        const SplitPass pass = splitAndShare(light, patchB, rows_, problemFor_, options);
        out_.elementsSplit += pass.elementsSplit;
        buildMatrix();  // rows_ are over the new elements already
        // Resume: an element not split keeps its B; a child gathers once from the patch radiosities.
        std::vector<uint8_t> child(e_.size());
        for (size_t i = 0; i < child.size(); ++i) child[i] = split[pass.origin[i]];
        std::vector<glm::dvec3> start(e_.size());
        tbb::parallel_for(uint32_t(0), uint32_t(e_.size()), [&](uint32_t i) {
            start[i] =
                child[i] ? problem_.emission[i] + problem_.rho[i] * gather(F_, i, patchB) : before[pass.origin[i]];
        });
        solveFrom(std::move(start));
        return true;
    }

    void finish() {
        if (F_.capped)
            log::info(strf("%s: %u of %u element rows summed above %g (receiver factors of small elements) and were "
                           "scaled to it", gather_.source.c_str(), F_.capped, F_.elements, F_.cap));
        if (out_.passes > 0)
            out_.result.message += strf("; the last of %u solves (one per subdivision pass), %u iterations in all",
                                        out_.passes + 1, out_.result.iterations);
        out_.elementRadiosity = B_;
        out_.elementEmission = problem_.emission;
    out_.elementMirroredShot = problem_.mirroredShot;
        out_.result.radiosity = patchMeans(e_, problem_, B_);
    }

    ElementRowSource& rows_;
    const ElementProblemFn& problemFor_;
    const ElementGatherFn& solve_;
    SolveOptions options_;
    ElementGatherOptions gather_;
    ElementSolution& out_;
    ElementMesh& e_;
    RadiosityProblem problem_;
    ElementMatrix F_;
    std::vector<glm::dvec3> B_;
};

}  // namespace

ElementSolution solveElementsGathering(const PatchMesh& patches, ElementRowSource& rows,
                                       const ElementProblemFn& problemFor, const ElementGatherFn& solve,
                                       const SolveOptions& options, const ElementGatherOptions& gather) {
    ElementSolution out;
    GatheringSolve(patches, rows, problemFor, solve, options, gather, out).run();
    return out;
}

}  // namespace luz
