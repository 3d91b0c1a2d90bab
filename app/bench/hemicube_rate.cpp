// `luz bench hemicube`: GPU hemicube rows per second by raster mode, against the CPU reference.
#include "bench/hemicube_rate.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <thread>
#include <vector>

#include <tbb/parallel_for.h>

#include "core/cpu_time.h"
#include "core/strings.h"
#include "radiosity/form_factors/hemicube_cpu.h"
#include "radiosity/form_factors/gpu/hemicube_gpu.h"
#include "radiosity/form_factors/specular_paths.h"
#include "radiosity/mesh/mesher.h"
#include "scene/gltf_loader.h"
#include "vk/context.h"

namespace luz {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
}

// Rows [first, first + count) of each block.
struct Block {
    uint32_t first, count;
};

struct ModeRuns {
    std::string name;
    std::vector<double> seconds, cpuSeconds;  // wall, and the process's CPU time (every thread)
    HemicubeGpu::StageTimes stages;  // summed over the runs
    double worstRowL1 = 0.0;         // against the CPU rows
};

}  // namespace

int runHemicubeRate(const HemicubeRateOptions& o) {
    const Scene scene = loadScene(o.scene);
    MeshingOptions m;
    m.maxPatches = o.patches;
    const PatchMesh mesh = meshScene(scene, m);
    const uint32_t n = uint32_t(mesh.size());
    HemicubeSettings base;
    base.resolution = o.hemicube;
    // Mirrors and glass: both sides make extended rows over the same paths (the compute
    // rasterizer's specular pass; the raster mode has none and is left out).
    const auto paths = makeSpecularPaths(scene, mesh, {});
    const size_t polygons = HemicubeCpu(mesh, base).drawPolygons().size();

    // The rows: all, or o.rows in 8 blocks spread over the patch list (patches come surface by surface).
    std::vector<Block> blocks;
    if (o.rows == 0 || o.rows >= n) blocks.push_back({0, n});
    else {
        const uint32_t per = std::max(1u, o.rows / 8);
        for (uint32_t b = 0; b < 8; ++b) blocks.push_back({uint32_t(uint64_t(b) * (n - per) / 7), per});
    }
    uint64_t rows = 0;
    for (const Block& b : blocks) rows += b.count;

    std::vector<float> cpuRows(rows * n), gpuRows(rows * n);
    std::vector<ModeRuns> modes;
    ModeRuns reference{"CPU reference"};
    // A device each: lavapipe (Mesa 22.3) writes a timestamp into its current scene, and once a
    // render pass has set a framebuffer on its queue, the timestamps around compute-only work all
    // land together at the end (measured: every compute scope 0.0-0.1 ms after the raster mode had
    // run on the same device, 100-700 ms per batch before). Its own device keeps the compute
    // mode's scopes meaningful. Pipelines are made here, outside the timing.
    std::vector<std::unique_ptr<vk::Context>> contexts;
    std::vector<std::unique_ptr<HemicubeGpu>> gpus;
    for (const std::string& name : o.modes) {
        if (paths && name != "compute") {
            std::printf("%s: mirrors and glass: the %s mode has no specular pass, left out\n", o.scene.filename().c_str(),
                        name.c_str());
            continue;
        }
        modes.push_back({name});
        HemicubeSettings h = base;
        h.raster = name == "compute" ? HemicubeRaster::compute : HemicubeRaster::raster;
        contexts.push_back(std::make_unique<vk::Context>(vk::ContextOptions::fromEnvironment()));
        gpus.push_back(std::make_unique<HemicubeGpu>(*contexts.back(), mesh, h, paths));
    }
    if (contexts.empty()) contexts.push_back(std::make_unique<vk::Context>(vk::ContextOptions::fromEnvironment()));
    const vk::Context& context = *contexts.front();
    const HemicubeCpu cpu(mesh, base, paths);
    for (uint32_t run = 0; run < o.runs; ++run) {
        if (o.cpu) {
            const auto t0 = Clock::now();
            const double c0 = processCpuSeconds();
            if (blocks.size() == 1) cpuRows = cpu.formFactorMatrix();  // its own parallel path
            else {
                size_t at = 0;
                for (const Block& b : blocks) {
                    tbb::parallel_for(uint32_t(0), b.count, [&](uint32_t k) {
                        cpu.formFactorRow(b.first + k, std::span<float>(cpuRows.data() + (at + k) * n, n));
                    });
                    at += b.count;
                }
            }
            reference.seconds.push_back(since(t0));
            reference.cpuSeconds.push_back(processCpuSeconds() - c0);
        }
        for (size_t k = 0; k < modes.size(); ++k) {
            const HemicubeGpu::StageTimes before = gpus[k]->stageTimes();
            const auto t0 = Clock::now();
            const double c0 = processCpuSeconds();
            size_t at = 0;
            for (const Block& b : blocks) {
                gpus[k]->formFactorRows(b.first, b.count, std::span<float>(gpuRows.data() + at * n, size_t(b.count) * n));
                at += b.count;
            }
            modes[k].seconds.push_back(since(t0));
            modes[k].cpuSeconds.push_back(processCpuSeconds() - c0);
            const HemicubeGpu::StageTimes& after = gpus[k]->stageTimes();
            modes[k].stages.setupMs += after.setupMs - before.setupMs;
            modes[k].stages.rasterMs += after.rasterMs - before.rasterMs;
            modes[k].stages.specularMs += after.specularMs - before.specularMs;
            modes[k].stages.reduceMs += after.reduceMs - before.reduceMs;
            modes[k].stages.trianglesDrawn = after.trianglesDrawn - before.trianglesDrawn;
            modes[k].stages.boxesRasterized = after.boxesRasterized - before.boxesRasterized;
            if (o.cpu)
                for (size_t i = 0; i < rows; ++i) {
                    double l1 = 0.0;
                    for (size_t j = 0; j < n; ++j) l1 += std::abs(double(gpuRows[i * n + j]) - double(cpuRows[i * n + j]));
                    modes[k].worstRowL1 = std::max(modes[k].worstRowL1, l1);
                }
        }
    }

    std::ostringstream md;
    md << strf("Device: %s (%s); CPU reference on %u threads; scene %s: %u patches (%zu polygons), hemicube %u, "
               "%llu rows in %zu block(s), %u runs (medians; min-max in brackets)%s.\n\n",
               context.report().name.c_str(), vk::deviceTypeName(context.report().type),
               std::thread::hardware_concurrency(), o.scene.filename().c_str(), n, polygons, o.hemicube,
               (unsigned long long)rows, blocks.size(), o.runs,
               paths ? "; extended rows through mirrors and glass on both sides" : "");
    md << "| hemicubes on | rows/s | wall s | process CPU s | rows per CPU s | device setup / raster / specular / reduce (s per run) | "
          "boxes or triangles per row | worst row L1 vs CPU |\n|---|---:|---:|---:|---:|---|---:|---:|\n";
    auto range = [](const std::vector<double>& v) {
        const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
        return strf("%.3f [%.3f-%.3f]", median(v), *lo, *hi);
    };
    auto times = [&](const ModeRuns& r) {
        return strf("%.0f | %s | %s | %.0f", rows / median(r.seconds), range(r.seconds).c_str(), range(r.cpuSeconds).c_str(),
                    rows / median(r.cpuSeconds));
    };
    if (o.cpu) md << strf("| CPU reference | %s | - | - | - |\n", times(reference).c_str());
    for (const ModeRuns& r : modes) {
        const double runs = double(std::max(1u, o.runs));
        const bool compute = r.name == "compute";
        md << strf("| device, %s%s | %s | %.2f / %.2f / %.2f / %.2f | %.0f %s | %s |\n", r.name.c_str(),
                   compute ? (gpus[&r - modes.data()]->int64Atomics() ? " (64-bit atomics)" : " (two 32-bit passes)") : "",
                   times(r).c_str(), r.stages.setupMs / 1e3 / runs, r.stages.rasterMs / 1e3 / runs,
                   r.stages.specularMs / 1e3 / runs, r.stages.reduceMs / 1e3 / runs,
                   double(compute ? r.stages.boxesRasterized : r.stages.trianglesDrawn) / double(rows),
                   compute ? "boxes" : "triangles", o.cpu ? strf("%.2e", r.worstRowL1).c_str() : "-");
    }
    std::fputs(md.str().c_str(), stdout);
    if (!o.markdown.empty()) {
        std::ofstream out(o.markdown);
        out << md.str();
    }
    return 0;
}

}  // namespace luz
