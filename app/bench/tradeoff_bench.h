// `luz bench tradeoff`: the speed/accuracy trade of luz's radiosity against the path-traced ground
// truth (pathtrace/path_tracer.h). For each scene: a reference image made once and cached, then a
// sweep of patch count x hemicube resolution, solvers, tolerances, and float vs double on the GPU
// solvers, each row timed (wall seconds, mesh to final image) and measured (metrics/image_error.h),
// the Pareto front of (time, error) marked. CSV out; tools/plot_tradeoff.py draws the SVGs.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace luz {

struct TradeoffOptions {
    std::vector<std::filesystem::path> scenes;  // default: cornell_box, hard_light (quick: cornell_box)
    bool quick = false;                         // a seconds-long smoke run (ctest)
    std::filesystem::path csv;                  // default out/tradeoff.csv
    std::filesystem::path cacheDir;             // reference images; default <luz binary dir>/out/reference
    uint32_t width = 0;                         // 0: 128 (quick: 32); height from the camera
    uint32_t referenceSamples = 0;              // 0: 8192 (quick: 64)
    bool gpu = true;                            // the GPU (float vs double) rows
    std::filesystem::path dumpDir;              // if set: each row's image and its difference as PNG
    std::vector<std::string> groups;            // only these row groups (grid, adaptive, solver, ...); empty: all
};

int runTradeoffBench(const TradeoffOptions& options);

}  // namespace luz
