// The radiosity stage on the Vulkan device (`--device gpu`): hemicube form factors rasterized on
// the GPU, then Jacobi or progressive refinement in compute shaders. Gauss-Seidel and Gaussian
// elimination have no GPU form here: they take the GPU's matrix and solve on the CPU, and the
// stats say so.
#pragma once

#include "radiosity/radiosity_cpu.h"

namespace luz {

namespace vk {
class Context;
}

struct GpuRadiositySolution {
    RadiositySolution solution;
    const char* formFactorDevice = "gpu";
    const char* solveDevice = "gpu";
};

GpuRadiositySolution solveRadiosityGpu(vk::Context& context, const Scene& scene, const PatchMesh& mesh,
                                       const RadiositySettings& settings, bool float64);

}  // namespace luz
