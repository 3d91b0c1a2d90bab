// `luz bench cpu`: timings of the CPU reference radiosity stages.
#include "bench/cpu_radiosity_bench.h"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <sys/resource.h>
#include <thread>

#include "core/strings.h"
#include "radiosity/form_factors/hemicube_cpu.h"
#include "radiosity/mesh/mesher.h"
#include "radiosity/solve/shooting/shooting.h"
#include "radiosity/solve/solvers.h"
#include "scene/gltf_loader.h"

namespace luz {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

double peakRssMiB() {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return double(usage.ru_maxrss) / 1024.0;
}

}  // namespace

int runCpuBench(const CpuBenchOptions& o) {
    const Scene scene = loadScene(o.scene);
    std::ofstream csv;
    if (!o.csv.empty()) {
        csv.open(o.csv);
        csv << "patches,hemicube,solver,form_factor_s,solve_s,iterations,converged,matrix_mib,peak_rss_mib\n";
    }
    std::printf("CPU reference radiosity, %s, %u threads, tolerance %g\n\n", o.scene.filename().c_str(),
                std::thread::hardware_concurrency(), o.tolerance);
    std::printf("| patches | hemicube | solver | form factors (s) | solve (s) | iterations | F (MiB) | peak RSS (MiB) |\n");
    std::printf("|---:|---:|---|---:|---:|---:|---:|---:|\n");
    for (uint32_t target : o.patchCounts) {
        MeshingOptions m;
        m.maxPatches = target;
        const PatchMesh mesh = meshScene(scene, m);
        const RadiosityProblem problem = RadiosityProblem::fromScene(scene, mesh);
        const uint32_t n = uint32_t(mesh.size());
        for (uint32_t res : o.hemicubes) {
            HemicubeSettings h;
            h.resolution = res;
            const HemicubeCpu hemicube(mesh, h);
            auto row = [&](const char* solver, double ff, const SolveResult& r, double solve, double mib) {
                std::printf("| %u | %u | %s | %.3f | %.3f | %u%s | %.1f | %.0f |\n", n, res, solver, ff, solve, r.iterations,
                            r.converged ? "" : " (not converged)", mib, peakRssMiB());
                std::fflush(stdout);
                if (csv) csv << n << "," << res << "," << solver << "," << ff << "," << solve << "," << r.iterations << ","
                             << r.converged << "," << mib << "," << peakRssMiB() << "\n";
            };
            SolveOptions so;
            so.tolerance = o.tolerance;
            // Progressive: hemicubes on demand, one per distinct shooter (rows cached).
            {
                double ffSeconds = 0.0;
                std::vector<float> hemicubeRow(n), coverage(n);
                auto fn = [&](uint32_t i, std::span<float> out) {
                    const auto t0 = Clock::now();
                    hemicube.formFactorRow(i, hemicubeRow, coverage);
                    shootingFactors(mesh, i, hemicubeRow, coverage, out);
                    ffSeconds += since(t0);
                };
                const auto t0 = Clock::now();
                const SolveResult r = solveProgressive(fn, problem, so);
                row("progressive", ffSeconds, r, since(t0) - ffSeconds, std::min(256.0, double(n) * n * 4 / 1048576.0));
            }
            auto t0 = Clock::now();
            FormFactorMatrix F;
            F.n = n;
            F.values = hemicube.formFactorMatrix();
            const double ff = since(t0);
            const double mib = double(FormFactorMatrix::bytesFor(n)) / 1048576.0;
            t0 = Clock::now();
            const SolveResult j = solveJacobi(F, problem, so);
            row("jacobi", ff, j, since(t0), mib);
            t0 = Clock::now();
            const SolveResult g = solveGaussSeidel(F, problem, so);
            row("gauss-seidel", ff, g, since(t0), mib);
            if (n <= kDirectSolverMaxPatches) {
                t0 = Clock::now();
                const SolveResult d = solveDirect(F, problem);
                row("direct", ff, d, since(t0), mib + double(n) * n * 8 / 1048576.0);
            }
        }
    }
    return 0;
}

}  // namespace luz
