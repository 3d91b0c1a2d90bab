// Jacobi iteration in a compute shader: B <- E + rho (F B) over all three channels with F in a
// device buffer (uploaded, or left there by the device's hemicubes); the residual is reduced on
// the GPU and read back only once per submission of several sweeps.
// float32 or float64 accumulation (--precision), the CPU solvers' twin for --device gpu.
#pragma once

#include <vector>

#include "radiosity/solve/problem.h"
#include "vk/buffer.h"

namespace luz {

namespace vk {
class Context;
}

struct GpuSolveOptions {
    bool float64 = false;        // needs shaderFloat64 (lavapipe has it)
    uint32_t checkEvery = 8;     // sweeps per submission; the residual is read after each
    double* gpuSeconds = nullptr;  // if set: GPU time of the sweeps (timestamps)
};

// F of one channel, or of three (tinting mirrors and glass: each channel swept with its own
// block). Throws luz::Error when float64 is asked for and the device lacks it.
SolveResult solveJacobiGpu(vk::Context& context, const FormFactorMatrix& F, const RadiosityProblem& problem,
                           const SolveOptions& options, const GpuSolveOptions& gpu = {});

// The same on a matrix the device made and kept (HemicubeGpu::formFactorMatrixOnDevice: n x n,
// fixed point), read in place: no copy of F to or from the host. rowSums: its row sums (for the
// stop test's bound q, reflectedFractionBound).
SolveResult solveJacobiGpu(vk::Context& context, const vk::Buffer& fixedF, const std::vector<double>& rowSums,
                           const RadiosityProblem& problem, const SolveOptions& options, const GpuSolveOptions& gpu = {});

}  // namespace luz
