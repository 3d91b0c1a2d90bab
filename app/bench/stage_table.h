// `luz bench table`: every stage of a render on the Vulkan device and on the CPU, measured in one
// run on the same patches (median of several runs each), with the GPU/CPU ratio, and each
// stage's scaling with patch count as the least-squares exponent k of time ~ N^k on log-log axes
// (so a 10x larger scene costs 10^k times as much). Written as Markdown (docs/gpu_cpu_table.md).
#pragma once

#include <filesystem>
#include <vector>

namespace luz {

struct StageTableOptions {
    std::filesystem::path scene;            // the radiosity stages (Cornell box)
    std::filesystem::path reflectionScene;  // the ray pass (a scene with mirrors and glass)
    std::vector<uint32_t> patchCounts{150, 300, 600, 1200, 2400};
    uint32_t hemicube = 64;
    uint32_t runs = 5;
    uint32_t width = 256, height = 256;
    double tolerance = 1e-3;
    std::filesystem::path markdown;  // empty: stdout only
};

// In an existing --markdown file, this line and everything after it (the hand-written reading of
// the numbers) survive a rerun; the generated tables above it are replaced.
inline constexpr const char* kKeptNotesMarker = "<!-- kept by luz bench table: notes below -->";

int runStageTable(const StageTableOptions& options);

// Least-squares slope of log(y) against log(x) over the points with y > 0 (NaN with fewer than 2).
double logLogSlope(const std::vector<double>& x, const std::vector<double>& y);

}  // namespace luz
