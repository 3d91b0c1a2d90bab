// `luz bench rays`: GPU and CPU ray passes timed in one run from one visibility buffer.
#include "bench/ray_pass_bench.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <optional>
#include <sstream>
#include <thread>

#include "core/cpu_time.h"
#include "core/error.h"
#include "core/strings.h"
#include "radiosity/mesh/mesher.h"
#include "radiosity/solve/problem.h"
#include "radiosity/mesh/vertex_radiosity.h"
#include "raytrace/trace_scene.h"
#include "raytrace/whitted_cpu.h"
#include "raytrace/whitted_gpu.h"
#include "render/composite.h"
#include "render/raster/gouraud_raster.h"
#include "render/raster/raster_mesh.h"
#include "scene/gltf_loader.h"
#include "vk/context.h"

namespace luz {
namespace {

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n == 0 ? 0.0 : (n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]));
}

struct Row {
    std::string device;
    Accel accel;
    TraceStats stats;           // of the last run (identical every run)
    double medianSeconds = 0.0;  // tracing only (the accelerator is built once, before)
    double medianCpuSeconds = 0.0;  // the process's CPU time over the same span (processCpuSeconds)
    double medianCallSeconds = 0.0;  // GPU: the whole trace call (buffers, dispatches, readback)
    // GPU: making the tracer (accelerator build, pipeline, uploads), which `luz render` pays once a
    // render and `luz bench table`'s ray pass row once a run: lavapipe compiles the shader here.
    double medianSetupSeconds = 0.0;
    double medianSetupCpuSeconds = 0.0;  // the same span's process CPU time: robust to other jobs' load
};

}  // namespace

int runRayBench(const RayBenchOptions& o) {
    if (o.repeats == 0) throw UsageError("bench rays: --repeats must be at least 1");
    const Scene scene = loadScene(o.scene);
    if (scene.cameras.empty()) throw Error(o.scene.string() + ": bench rays needs a glTF camera");
    const Camera& camera = scene.cameras.front();
    const uint32_t width = o.width;
    const uint32_t height =
        camera.aspectRatio > 0.0f ? std::max(1u, uint32_t(std::lround(width / camera.aspectRatio))) : width;
    MeshingOptions m;
    m.maxPatches = o.maxPatches;
    const PatchMesh mesh = meshScene(scene, m);
    // The ray pass's cost does not depend on the radiosity values, only on geometry and the
    // specular materials: I_local is emission plus a made-up ambient B = E + 0.5 pi rho.
    const RadiosityProblem problem = RadiosityProblem::fromScene(scene, mesh);
    std::vector<glm::dvec3> B(mesh.size());
    for (size_t i = 0; i < B.size(); ++i) B[i] = problem.emission[i] + 0.5 * std::numbers::pi * problem.rho[i];
    const auto vertexB = vertexRadiosity(mesh, B);
    const TraceScene traceScene = makeTraceScene(scene, mesh, radianceFromRadiosity(vertexB));

    vk::Context context(vk::ContextOptions::fromEnvironment());
    GouraudRaster raster(context, width, height);
    const ImageRGB gouraud = raster.render(makeRasterMesh(scene, mesh, vertexB), camera, scene.bounds.diagonal());

    std::vector<Row> rows;
    for (Accel accel : o.accels) {
        TraceOptions t;
        t.accel = accel;
        t.maxDepth = o.maxDepth;
        t.minWeight = o.minWeight;
        t.directPixel = o.directPixel;
        if (o.gpu) {
            std::optional<GpuWhittedTracer> made;
            std::vector<double> setupSeconds, setupCpuSeconds;
            for (uint32_t k = 0; k < o.repeats; ++k) {
                made.reset();
                const auto t0 = std::chrono::steady_clock::now();
                const double c0 = processCpuSeconds();
                made.emplace(context, traceScene, t);
                setupCpuSeconds.push_back(processCpuSeconds() - c0);
                setupSeconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
            }
            GpuWhittedTracer& tracer = *made;
            tracer.trace(raster.visibilityBuffer(), raster.visibility(), width, height, camera);  // warm-up (first dispatch)
            Row row{context.report().name, accel};
            std::vector<double> seconds, cpuSeconds, callSeconds;
            for (uint32_t k = 0; k < o.repeats; ++k) {
                const GpuTraceResult r = tracer.trace(raster.visibilityBuffer(), raster.visibility(), width, height, camera);
                cpuSeconds.push_back(r.cpuSeconds);
                callSeconds.push_back(r.callSeconds);
                seconds.push_back(r.stats.traceSeconds);
                row.stats = r.stats;
            }
            row.medianSeconds = median(seconds);
            row.medianCpuSeconds = median(cpuSeconds);
            row.medianCallSeconds = median(callSeconds);
            row.medianSetupSeconds = median(setupSeconds);
            row.medianSetupCpuSeconds = median(setupCpuSeconds);
            rows.push_back(row);
        }
        if (o.cpu) {
            Row row{"cpu", accel};
            std::vector<double> seconds, cpuSeconds;
            for (uint32_t k = 0; k < o.repeats; ++k) {
                ImageRGB image = gouraud;
                const double c0 = processCpuSeconds();
                const ReflectionPassStats pass =
                    compositeReflectionsFromVisibility(image, raster.visibility(), traceScene, camera, t);
                cpuSeconds.push_back(processCpuSeconds() - c0);
                seconds.push_back(pass.trace.traceSeconds);
                row.stats = pass.trace;
            }
            row.medianSeconds = median(seconds);
            row.medianCpuSeconds = median(cpuSeconds);
            rows.push_back(row);
        }
    }

    std::ostringstream md;
    md << strf("Scene %s, %u x %u, %zu patches (%u triangles), max depth %u, min weight %g, --direct %s; "
               "%u timed runs each (median of the pass's wall time: submissions and fence waits on the GPU, the TBB loop on the CPU; "
               "accelerator built before), after one warm-up on the GPU. GPU: %s; CPU: whitted_cpu on %u threads "
               "(TBB). cpu s: the process's CPU time (every thread) over the same span, median: load from other jobs "
               "inflates it far less than the wall time. call s (GPU): the whole trace call, pixel list, buffers "
               "and readback included. setup s (GPU): making the tracer (accelerator build, pipeline compile, "
               "uploads), median of as many; setup cpu s: its process CPU time.\n\n",
               o.scene.filename().c_str(), width, height, mesh.size(), traceScene.size(), o.maxDepth, o.minWeight,
               o.directPixel ? "pixel" : "patch", o.repeats, context.report().name.c_str(),
               std::thread::hardware_concurrency());
    md << "| accel | device | traced pixels | rays | median s | rays/s | cpu s | call s | setup s | setup cpu s | "
          "box tests/ray | triangle tests/ray | grid cells/ray | build s |\n";
    md << "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    for (const Row& r : rows) {
        const double rate = r.medianSeconds > 0.0 ? double(r.stats.rays) / r.medianSeconds : 0.0;
        const bool cpu = r.device == "cpu";
        md << strf("| %s | %s | %llu | %llu | %.4f | %.3g | %.4f | %s | %s | %s | %.1f | %.1f | %.1f | %.3f |\n",
                   accelName(r.accel), cpu ? "CPU" : "GPU", (unsigned long long)r.stats.primaryRays,
                   (unsigned long long)r.stats.rays, r.medianSeconds, rate, r.medianCpuSeconds,
                   cpu ? "" : strf("%.4f", r.medianCallSeconds).c_str(),
                   cpu ? "" : strf("%.4f", r.medianSetupSeconds).c_str(),
                   cpu ? "" : strf("%.4f", r.medianSetupCpuSeconds).c_str(),
                   r.stats.boxTestsPerRay(),
                   r.stats.triangleTestsPerRay(), r.stats.cellVisitsPerRay(), r.stats.buildSeconds);
    }
    std::fputs(md.str().c_str(), stdout);
    if (!o.markdown.empty()) {
        std::ofstream out(o.markdown);
        out << md.str();
        if (!out) throw Error(o.markdown.string() + ": cannot write");
    }
    return 0;
}

}  // namespace luz
