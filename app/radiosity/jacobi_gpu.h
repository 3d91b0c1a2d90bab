// Jacobi iteration in a compute shader: B <- E + rho (F B) over all three channels with F in a
// device buffer; the residual is reduced on the GPU and read back only every few sweeps.
// float32 or float64 accumulation (--precision), the CPU solvers' twin for --device gpu.
#pragma once

#include "radiosity/problem.h"

namespace luz {

namespace vk {
class Context;
}

struct GpuSolveOptions {
    bool float64 = false;        // needs shaderFloat64 (lavapipe has it)
    uint32_t checkEvery = 8;     // sweeps per submission; the residual is read after each
    double* gpuSeconds = nullptr;  // if set: GPU time of the sweeps (timestamps)
};

// Throws luz::Error when float64 is asked for and the device lacks it.
SolveResult solveJacobiGpu(vk::Context& context, const FormFactorMatrix& F, const RadiosityProblem& problem,
                           const SolveOptions& options, const GpuSolveOptions& gpu = {});

}  // namespace luz
