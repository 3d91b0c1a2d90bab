// `luz bench rays`: the reflection pass's rays per second on the GPU path (shaders/whitted.comp on
// the Vulkan device) and on the CPU path (whitted_cpu, TBB threads) in the same run, from the same
// visibility buffer, with bvh, grid and none, and the box/triangle tests per ray of each.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "raytrace/accel/accel.h"

namespace luz {

struct RayBenchOptions {
    std::filesystem::path scene;
    uint32_t width = 512;       // height from the camera's aspect (square when it has none)
    uint32_t maxPatches = 2000;
    uint32_t repeats = 5;       // timed runs per (device, accel); the median is reported
    uint32_t maxDepth = 5;
    float minWeight = 0.01f;
    std::vector<Accel> accels{Accel::bvh, Accel::grid, Accel::none};
    bool cpu = true, gpu = true;
    // --direct pixel (luz render's default): every visible pixel traced, direct light by shadow rays
    // at each diffuse hit; off: only the specular pixels' reflection trees (--direct patch).
    bool directPixel = false;
    std::filesystem::path markdown;  // empty: stdout only
};

int runRayBench(const RayBenchOptions& options);

}  // namespace luz
