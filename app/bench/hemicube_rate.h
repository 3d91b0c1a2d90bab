// `luz bench hemicube`: hemicube rows per second on the Vulkan device, for each way it rasterizes
// the faces (--hemicube-raster compute and raster), against the CPU reference on the same rows,
// patches and resolution; medians of several runs, the modes interleaved within each run so that
// a change in the machine's load touches all of them alike.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace luz {

struct HemicubeRateOptions {
    std::filesystem::path scene;
    uint32_t patches = 2000;   // meshing target (MeshingOptions::maxPatches)
    uint32_t hemicube = 128;
    uint32_t runs = 3;
    uint32_t rows = 0;         // rows timed, in 8 evenly spread blocks; 0: every patch's
    bool cpu = true;
    std::vector<std::string> modes = {"compute", "raster"};  // the device's raster modes timed
    std::filesystem::path markdown;  // empty: stdout only
};

int runHemicubeRate(const HemicubeRateOptions& options);

}  // namespace luz
