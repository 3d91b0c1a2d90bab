// The radiosity stage on the Vulkan device (`--device gpu`): hemicube form factors rasterized on
// the GPU, then Jacobi or progressive refinement in compute shaders. Gauss-Seidel and Gaussian
// elimination have no GPU form here: they take the GPU's matrix and solve on the CPU, and the
// stats say so.
#pragma once

#include <string>

#include "radiosity/solve/radiosity_cpu.h"

namespace luz {

namespace vk {
class Context;
}

struct GpuRadiositySolution {
    RadiositySolution solution;
    const char* formFactorDevice = "gpu";
    const char* solveDevice = "gpu";
};

// The device's row cache and shooter factors for progressive refinement: the memory budget
// (settings.matrixBudgetBytes), at least HemicubeGpu's default (kShooterCacheBytes).
uint64_t shooterCacheBytes(const RadiositySettings& settings);

// Whether solveRadiosityGpu solves this scene: every scene without mirrors
// and glass (or with --max-depth 0: they absorb). With them the rows are extended form factors
// (specular_paths.h), which the device makes at every --max-depth where the hemicube
// rasterizer is compute (deviceSpecularSupports) (hemicube_specular_gpu.h), for every solver over patches and over
// patches and elements, in three channels where mirrors or glass tint; progressive refinement's
// shots make their whole factors once for every shooter where the rows fit the device cache, else
// each from the row it draws. Else false, with why (for the log), and the scene's radiosity
// belongs on the CPU: the device must not give the old rows.
bool radiosityOnDevice(const Scene& scene, const RadiositySettings& settings, std::string* why = nullptr);

// Throws luz::Error where radiosityOnDevice is false.
GpuRadiositySolution solveRadiosityGpu(vk::Context& context, const Scene& scene, const PatchMesh& mesh,
                                       const RadiositySettings& settings, bool float64);

}  // namespace luz
