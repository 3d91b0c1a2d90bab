// `luz bench gpu`: GPU and CPU radiosity stages measured in one run.
#include "bench/gpu_radiosity_bench.h"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <thread>

#include "bench/raster_rate.h"
#include "core/strings.h"
#include "radiosity/form_factors/hemicube_cpu.h"
#include "radiosity/form_factors/gpu/hemicube_gpu.h"
#include "radiosity/solve/jacobi_gpu.h"
#include "radiosity/mesh/mesher.h"
#include "radiosity/solve/progressive_gpu.h"
#include "radiosity/solve/shooting/shooting.h"
#include "radiosity/solve/solvers.h"
#include "scene/gltf_loader.h"
#include "vk/context.h"

namespace luz {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

}  // namespace

int runGpuBench(const GpuBenchOptions& o) {
    const Scene scene = loadScene(o.scene);
    vk::Context context(vk::ContextOptions::fromEnvironment());
    std::ostringstream md;
    md << strf("Device: %s (%s); CPU reference on %u threads; scene %s; tolerance %g.\n\n", context.report().name.c_str(),
               vk::deviceTypeName(context.report().type), std::thread::hardware_concurrency(),
               o.scene.filename().c_str(), o.tolerance);
    md << "| patches | hemicube | FF GPU (s) | FF CPU (s) | GPU/CPU speed | hemicubes/s GPU | GPU setup / raster / reduce (s) | "
          "raster tri/s | raw tri/s | raster cells/s | raw fill px/s | Jacobi GPU (s) | Jacobi CPU (s) | progressive GPU (s) | "
          "progressive CPU (s) |\n";
    md << "|---:|---:|---:|---:|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    std::fputs(md.str().c_str(), stdout);
    for (uint32_t target : o.patchCounts) {
        MeshingOptions m;
        m.maxPatches = target;
        const PatchMesh mesh = meshScene(scene, m);
        const RadiosityProblem problem = RadiosityProblem::fromScene(scene, mesh);
        const uint32_t n = uint32_t(mesh.size());
        for (uint32_t res : o.hemicubes) {
            HemicubeSettings h;
            h.resolution = res;
            HemicubeGpu gpu(context, mesh, h);
            auto t0 = Clock::now();
            FormFactorMatrix F;
            F.n = n;
            F.values = gpu.formFactorMatrix();
            const double ffGpu = since(t0);
            const auto stages = gpu.stageTimes();
            double ffCpu = 0.0;
            FormFactorMatrix Fc;
            if (o.cpu) {
                t0 = Clock::now();
                Fc.n = n;
                Fc.values = HemicubeCpu(mesh, h).formFactorMatrix();
                ffCpu = since(t0);
            }
            // The raster pass against the device's raw rate: the triangles it drew and the
            // item-buffer cells it filled per second of raster time, and a minimal z-buffered draw
            // of the same number of triangles per hemicube, each about the average drawn quad's
            // half (the atlas' cells shared by the quads), on a target of the same size.
            const double cells = double(n) * 3.0 * res * res;
            const double rasterSeconds = stages.rasterMs / 1e3;
            const double cellRate = rasterSeconds > 0 ? cells / rasterSeconds : 0.0;
            const double triRate = rasterSeconds > 0 ? double(stages.trianglesDrawn) / rasterSeconds : 0.0;
            const double trianglesPerHemicube = std::max(1.0, double(stages.trianglesDrawn) / n);
            const double pixelsPerTriangle = std::max(1.0, 3.0 * res * res / trianglesPerHemicube);
            const uint32_t rawTriangles = uint32_t(std::min(2e6, trianglesPerHemicube * gpu.batchCapacity()));
            const RasterRate raw = measureRasterRate(context, res, 3 * res, rawTriangles, pixelsPerTriangle, 5 * gpu.batchCapacity());
            SolveOptions so;
            so.tolerance = o.tolerance;
            t0 = Clock::now();
            const SolveResult jg = solveJacobiGpu(context, F, problem, so);
            const double jacobiGpu = since(t0);
            double jacobiCpu = 0.0;
            if (o.cpu) {
                t0 = Clock::now();
                solveJacobi(Fc, problem, so);
                jacobiCpu = since(t0);
            }
            t0 = Clock::now();
            solveProgressiveGpu(context, mesh, problem, gpu.shooterRowSource(), so);
            const double progressiveGpu = since(t0);
            double progressiveCpu = 0.0;
            if (o.cpu) {
                const HemicubeCpu cpuHemicube(mesh, h);
                std::vector<float> f(n), c(n);
                t0 = Clock::now();
                solveProgressive(
                    [&](uint32_t i, std::span<float> row) {
                        cpuHemicube.formFactorRow(i, f, c);
                        shootingFactors(mesh, i, f, c, row);
                    },
                    problem, so);
                progressiveCpu = since(t0);
            }
            (void)jg;
            const std::string line =
                strf("| %u | %u | %.3f | %s | %s | %.0f | %.2f / %.2f / %.2f | %.3g | %.3g | %.3g | %.3g | %.3f | %s | %.3f | %s |\n",
                     n, res, ffGpu, o.cpu ? strf("%.3f", ffCpu).c_str() : "-",
                     o.cpu ? strf("%.2f", ffCpu / ffGpu).c_str() : "-", n / ffGpu, stages.setupMs / 1e3,
                     stages.rasterMs / 1e3, stages.reduceMs / 1e3, triRate, raw.trianglesPerSecond, cellRate,
                     raw.pixelsPerSecond, jacobiGpu,
                     o.cpu ? strf("%.3f", jacobiCpu).c_str() : "-", progressiveGpu,
                     progressiveCpu > 0 ? strf("%.3f", progressiveCpu).c_str() : "-");
            std::fputs(line.c_str(), stdout);
            std::fflush(stdout);
            md << line;
        }
    }
    if (!o.markdown.empty()) {
        std::ofstream out(o.markdown);
        out << md.str();
    }
    return 0;
}

}  // namespace luz
