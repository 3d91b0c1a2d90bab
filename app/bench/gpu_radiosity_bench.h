// `luz bench gpu`: the radiosity stages on the Vulkan device and on the CPU reference, measured in
// the same run on the same patches (Cornell box at several patch counts and hemicube
// resolutions), with hemicubes per second and the hemicube pass against the rasterizer's raw rate.
#pragma once

#include <filesystem>
#include <vector>

namespace luz {

struct GpuBenchOptions {
    std::filesystem::path scene;
    std::vector<uint32_t> patchCounts{500, 2000, 8000};
    std::vector<uint32_t> hemicubes{64, 128, 256};
    std::filesystem::path markdown;  // empty: stdout only
    bool cpu = true;                 // also time the CPU reference
    double tolerance = 1e-3;
};

int runGpuBench(const GpuBenchOptions& options);

}  // namespace luz
