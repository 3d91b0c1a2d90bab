// `luz bench table`: every render stage, GPU and CPU, in one run (see stage_table.h).
#include "bench/stage_table.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iterator>
#include <sstream>
#include <thread>

#include "core/strings.h"
#include "radiosity/form_factors/hemicube_cpu.h"
#include "radiosity/form_factors/gpu/hemicube_gpu.h"
#include "radiosity/solve/jacobi_gpu.h"
#include "radiosity/mesh/mesher.h"
#include "radiosity/solve/radiosity_cpu.h"
#include "radiosity/solve/radiosity_gpu.h"
#include "radiosity/solve/solvers.h"
#include "radiosity/mesh/vertex_radiosity.h"
#include "raytrace/trace_scene.h"
#include "render/camera_math.h"
#include "render/composite.h"
#include "render/composite_gpu.h"
#include "render/raster/gouraud_raster.h"
#include "render/raster/raster_mesh.h"
#include "scene/gltf_loader.h"
#include "vk/context.h"

namespace luz {
namespace {

using Clock = std::chrono::steady_clock;

// Median wall time of `runs` calls of f (seconds).
double medianSeconds(uint32_t runs, const std::function<void()>& f) {
    std::vector<double> t;
    for (uint32_t k = 0; k < std::max(runs, 1u); ++k) {
        const auto t0 = Clock::now();
        f();
        t.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
    }
    std::sort(t.begin(), t.end());
    return t.size() % 2 ? t[t.size() / 2] : 0.5 * (t[t.size() / 2 - 1] + t[t.size() / 2]);
}

Camera sceneCamera(const Scene& scene) { return scene.cameras.empty() ? defaultCamera(scene.bounds) : scene.cameras.front(); }

// One stage's medians at each patch count; a negative time: that side has no such stage.
struct StageRow {
    std::string name;
    std::vector<double> gpu, cpu;
};

std::string seconds(double s) { return s < 0.0 ? "-" : strf("%.4g", s); }

}  // namespace

double logLogSlope(const std::vector<double>& x, const std::vector<double>& y) {
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    size_t m = 0;
    for (size_t i = 0; i < std::min(x.size(), y.size()); ++i) {
        if (!(x[i] > 0.0) || !(y[i] > 0.0)) continue;
        const double lx = std::log(x[i]), ly = std::log(y[i]);
        sx += lx, sy += ly, sxx += lx * lx, sxy += lx * ly;
        ++m;
    }
    const double d = double(m) * sxx - sx * sx;
    return m >= 2 && d > 0.0 ? (double(m) * sxy - sx * sy) / d : NAN;
}

int runStageTable(const StageTableOptions& o) {
    const auto start = Clock::now();
    const Scene scene = loadScene(o.scene);
    const Scene mirrors = loadScene(o.reflectionScene);
    vk::Context context(vk::ContextOptions::fromEnvironment());
    SolveOptions solve;
    solve.tolerance = o.tolerance;

    std::vector<double> patches;
    StageRow formFactors{"form factors (N x N hemicube matrix)", {}, {}};
    StageRow jacobi{"Jacobi solve (on that matrix)", {}, {}};
    StageRow gaussSeidel{"Gauss-Seidel solve", {}, {}};
    StageRow direct{"direct solve (Gaussian elimination)", {}, {}};
    StageRow progressive{"progressive refinement (its hemicubes + shooting, as `luz render` runs it)", {}, {}};
    StageRow elements{"patches and elements (progressive, --subdivide-threshold 0.05, as `luz render` runs it)", {}, {}};
    StageRow raster{"final raster (Gouraud, " + strf("%u x %u", o.width, o.height) + ")", {}, {}};
    StageRow reflections{"reflections (Whitted ray pass, " + mirrors.source.filename().string() + ")", {}, {}};

    for (uint32_t target : o.patchCounts) {
        MeshingOptions m;
        m.maxPatches = target;
        const PatchMesh mesh = meshScene(scene, m);
        const RadiosityProblem problem = RadiosityProblem::fromScene(scene, mesh);
        const uint32_t n = uint32_t(mesh.size());
        patches.push_back(n);
        std::fprintf(stderr, "luz bench table: %u patches\n", n);

        HemicubeSettings h;
        h.resolution = o.hemicube;
        FormFactorMatrix F;
        F.n = n;
        {
            HemicubeGpu gpu(context, mesh, h);  // pipelines made once, outside the timing
            formFactors.gpu.push_back(medianSeconds(o.runs, [&] { F.values = gpu.formFactorMatrix(); }));
        }
        formFactors.cpu.push_back(medianSeconds(o.runs, [&] { F.values = HemicubeCpu(mesh, h).formFactorMatrix(); }));
        jacobi.gpu.push_back(medianSeconds(o.runs, [&] { solveJacobiGpu(context, F, problem, solve); }));
        jacobi.cpu.push_back(medianSeconds(o.runs, [&] { solveJacobi(F, problem, solve); }));
        gaussSeidel.gpu.push_back(-1.0);
        gaussSeidel.cpu.push_back(medianSeconds(o.runs, [&] { solveGaussSeidel(F, problem, solve); }));
        direct.gpu.push_back(-1.0);
        direct.cpu.push_back(n <= kDirectSolverMaxPatches ? medianSeconds(o.runs, [&] { solveDirect(F, problem); }) : -1.0);

        RadiositySettings settings;
        settings.solver = Solver::progressive;
        settings.hemicube = o.hemicube;
        settings.solve = solve;
        RadiositySolution solution;
        progressive.gpu.push_back(medianSeconds(o.runs, [&] { solveRadiosityGpu(context, scene, mesh, settings, false); }));
        progressive.cpu.push_back(medianSeconds(o.runs, [&] { solution = solveRadiosityCpu(scene, mesh, settings); }));

        // Patches and elements: the shots on the device and the splits on the CPU, or all on the CPU.
        RadiositySettings adaptive = settings;
        adaptive.elements.subdivision.threshold = 0.05;
        elements.gpu.push_back(medianSeconds(o.runs, [&] { solveRadiosityGpu(context, scene, mesh, adaptive, false); }));
        elements.cpu.push_back(medianSeconds(o.runs, [&] { solveRadiosityCpu(scene, mesh, adaptive); }));

        const auto vertexB = vertexRadiosity(mesh, solution.result.radiosity);
        const RasterMesh rasterMesh = makeRasterMesh(scene, mesh, vertexB);
        GouraudRaster gouraud(context, o.width, o.height);
        const Camera camera = sceneCamera(scene);
        gouraud.render(rasterMesh, camera, scene.bounds.diagonal());  // warm-up: first-use costs untimed
        raster.gpu.push_back(medianSeconds(o.runs, [&] { gouraud.render(rasterMesh, camera, scene.bounds.diagonal()); }));
        raster.cpu.push_back(-1.0);

        // The ray pass on the mirror scene at the same patch budget, from its raster pass's
        // visibility buffer, as `luz render` runs it: on the device (--device gpu) or its CPU twin.
        const PatchMesh mirrorMesh = meshScene(mirrors, m);
        RadiositySettings quick = settings;
        quick.solve.tolerance = 1e-2;
        const RadiositySolution mirrorSolution = solveRadiosityCpu(mirrors, mirrorMesh, quick);
        const auto mirrorB = vertexRadiosity(mirrorMesh, mirrorSolution.result.radiosity);
        GouraudRaster mirrorRaster(context, o.width, o.height);
        const Camera mirrorCamera = sceneCamera(mirrors);
        const ImageRGB mirrorImage =
            mirrorRaster.render(makeRasterMesh(mirrors, mirrorMesh, mirrorB), mirrorCamera, mirrors.bounds.diagonal());
        const TraceScene traceScene = makeTraceScene(mirrors, mirrorMesh, radianceFromRadiosity(mirrorB));
        reflections.gpu.push_back(medianSeconds(o.runs, [&] {
            ImageRGB image = mirrorImage;
            compositeReflectionsGpu(context, image, mirrorRaster, traceScene, mirrorCamera, TraceOptions{});
        }));
        reflections.cpu.push_back(medianSeconds(o.runs, [&] {
            ImageRGB image = mirrorImage;
            compositeReflectionsFromVisibility(image, mirrorRaster.visibility(), traceScene, mirrorCamera, TraceOptions{});
        }));
    }
    const double wall = std::chrono::duration<double>(Clock::now() - start).count();

    std::ostringstream md;
    md << "# GPU and CPU, stage by stage\n\n";
    md << "Generated by `luz bench table` (app/bench/stage_table.cpp); every number below comes from one run of it.\n\n";
    md << strf("- Vulkan device: **%s** (%s); CPU stages on %u threads (TBB). Same process, same patches.\n",
               context.report().name.c_str(), vk::deviceTypeName(context.report().type), std::thread::hardware_concurrency());
    md << strf("- Scene %s (radiosity stages, raster), %s (ray pass); hemicube %u; tolerance %g (error bound for "
               "Jacobi/Gauss-Seidel, unshot fraction for progressive); image %u x %u; float32 on the GPU.\n",
               scene.source.filename().c_str(), mirrors.source.filename().c_str(), o.hemicube, o.tolerance, o.width, o.height);
    md << strf("- Each time is the median of %u runs: wall seconds, uploads and read-backs included. The hemicube "
               "matrix and raster pipelines are made once, outside the timing; the GPU solvers make theirs per "
               "solve, as `luz render` does. The whole bench took %.0f s.\n\n", o.runs, wall);

    const size_t last = patches.size() - 1;
    md << strf("## At %.0f patches\n\n", patches[last]);
    md << "| stage | GPU (s) | CPU (s) | GPU time / CPU time |\n|---|---:|---:|---:|\n";
    const std::vector<const StageRow*> rows = {&formFactors, &jacobi, &gaussSeidel, &direct, &progressive, &elements,
                                               &raster, &reflections};
    for (const StageRow* r : rows) {
        const double g = r->gpu[last], c = r->cpu[last];
        md << strf("| %s | %s | %s | %s |\n", r->name.c_str(), seconds(g).c_str(), seconds(c).c_str(),
                   g > 0.0 && c > 0.0 ? strf("%.3g", g / c).c_str() : "-");
    }
    md << "\n## Scaling with patch count\n\n";
    // The fit over all sizes mixes fixed costs (pipelines, dispatches, uploads: large at small N)
    // with the asymptotic term; the slope between the two largest sizes is closer to what the
    // next 10x costs, so both are given.
    md << "Least-squares fit of log(time) against log(patches): time ~ N^k, so 10x the patches costs 10^k times "
          "as long. k (last two) is the slope between the two largest sizes alone, nearer the asymptotic "
          "cost where fixed per-solve costs flatten the small sizes.\n\n| stage | device |";
    for (double p : patches) md << strf(" %.0f patches (s) |", p);
    md << " k | 10x patches costs | k (last two) |\n|---|---|";
    for (size_t i = 0; i < patches.size(); ++i) md << "---:|";
    md << "---:|---:|---:|\n";
    for (const StageRow* r : rows)
        for (int side = 0; side < 2; ++side) {
            const std::vector<double>& t = side == 0 ? r->gpu : r->cpu;
            if (std::all_of(t.begin(), t.end(), [](double x) { return x < 0.0; })) continue;
            const double k = logLogSlope(patches, t);
            md << strf("| %s | %s |", r->name.c_str(), side == 0 ? "GPU" : "CPU");
            for (double x : t) md << " " << seconds(x) << " |";
            md << (std::isfinite(k) ? strf(" %.2f | %.3gx |", k, std::pow(10.0, k)) : std::string(" - | - |"));
            const double local = patches.size() >= 2 ? logLogSlope({patches[last - 1], patches[last]}, {t[last - 1], t[last]}) : NAN;
            md << (std::isfinite(local) ? strf(" %.2f |\n", local) : std::string(" - |\n"));
        }
    std::fputs(md.str().c_str(), stdout);
    if (!o.markdown.empty()) {
        // The reading of the numbers is written by hand below kKeptNotesMarker; a rerun replaces
        // the tables above it and keeps the notes, so the lead can re-measure on an idle machine.
        std::string kept;
        if (std::ifstream in(o.markdown); in) {
            const std::string old((std::istreambuf_iterator<char>(in)), {});
            if (const size_t at = old.find(kKeptNotesMarker); at != std::string::npos) kept = old.substr(at);
        }
        std::ofstream out(o.markdown);
        out << md.str() << (kept.empty() ? "" : "\n") << kept;
    }
    return 0;
}

}  // namespace luz
