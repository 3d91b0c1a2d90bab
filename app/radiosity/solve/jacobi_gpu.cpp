// Jacobi sweeps in a compute shader.
#include "radiosity/solve/jacobi_gpu.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>

#include "core/error.h"
#include "core/strings.h"
#include "radiosity/solve/gpu_real.h"
#include "radiosity/solve/solvers.h"
#include "shared/solver_gpu.h"
#include "spirv/jacobi_comp.h"
#include "spirv/jacobi_f64_comp.h"
#include "spirv/jacobi_fixed_comp.h"
#include "spirv/jacobi_fixed_f64_comp.h"
#include "vk/compute.h"
#include "vk/context.h"
#include "vk/timer.h"

namespace luz {

namespace {

// fBuffer: float F (fixed: the hemicubes' fixed point), n x n; q: reflectedFractionBound.
// channels: 1, or 3 (fBuffer holds three n x n blocks).
SolveResult sweep(vk::Context& context, const vk::Buffer& fBuffer, bool fixed, uint32_t n, uint32_t channels, double q,
                  const RadiosityProblem& problem, const SolveOptions& options, const GpuSolveOptions& gpu) {
    if (gpu.float64 && !context.report().float64)
        throw Error("--precision double: " + context.report().name + " has no shaderFloat64");
    SolveResult r;
    r.solver = "jacobi";

    std::vector<glm::vec4> emission(n), rho(n);
    for (uint32_t i = 0; i < n; ++i) {
        emission[i] = glm::vec4(glm::vec3(problem.emission[i]), 0.0f);
        rho[i] = glm::vec4(glm::vec3(problem.rho[i]), 0.0f);
    }
    const std::vector<char> initial = packReal(problem.emission, gpu.float64);  // B starts at E
    auto eBuffer = vk::deviceBufferWith(context, emission.data(), emission.size() * sizeof(glm::vec4));
    auto rhoBuffer = vk::deviceBufferWith(context, rho.data(), rho.size() * sizeof(glm::vec4));
    vk::Buffer bBuffers[2] = {vk::deviceBufferWith(context, initial.data(), initial.size()),
                              vk::deviceBufferWith(context, initial.data(), initial.size())};
    auto residualBuffer = vk::Buffer::hostVisible(context, 16, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT |
                                                                   VK_BUFFER_USAGE_TRANSFER_DST_BIT);
    const std::span<const uint32_t> spirv = fixed ? (gpu.float64 ? std::span<const uint32_t>(spirv_jacobi_fixed_f64_comp)
                                                                  : spirv_jacobi_fixed_comp)
                                                  : (gpu.float64 ? std::span<const uint32_t>(spirv_jacobi_f64_comp)
                                                                 : spirv_jacobi_comp);
    vk::ComputeKernel kernel(context, spirv, 6, sizeof(shared::JacobiPush), 2);
    VkDescriptorSet sets[2] = {
        kernel.makeSet({&fBuffer, &eBuffer, &rhoBuffer, &bBuffers[0], &bBuffers[1], &residualBuffer}),
        kernel.makeSet({&fBuffer, &eBuffer, &rhoBuffer, &bBuffers[1], &bBuffers[0], &residualBuffer})};

    // Rows per dispatch: bounded work per submission even for huge N (drivers kill long ones).
    const uint64_t maxCellsPerSubmit = uint64_t(1) << 28;
    const uint32_t sweepsPerSubmit = uint32_t(std::clamp<uint64_t>(maxCellsPerSubmit / std::max<uint64_t>(uint64_t(n) * n, 1),
                                                                   1, std::max(gpu.checkEvery, 1u)));
    const uint32_t limit = options.maxIterations ? options.maxIterations : kDefaultMaxSweeps;
    vk::GpuTimer timer(context, 2);
    double gpuMs = 0.0;
    uint32_t current = 0;  // which buffer holds the latest B
    double res = INFINITY;
    for (;;) {
        // Sweeps of this submission; the residual read back is that of the last sweep's input.
        const uint32_t sweeps = std::min(sweepsPerSubmit, limit - std::min(limit, r.iterations) + 1);
        context.submitAndWait("jacobi", [&](VkCommandBuffer cmd) {
            timer.reset(cmd);
            const uint32_t scope = timer.begin(cmd, "jacobi");
            for (uint32_t s = 0; s < sweeps; ++s) {
                if (s + 1 == sweeps) {
                    vkCmdFillBuffer(cmd, residualBuffer.handle(), 0, 16, 0);
                    vk::computeBarrier(cmd);
                }
                const shared::JacobiPush push{n, 0, channels, 0};
                kernel.dispatch(cmd, sets[current], &push, n);
                vk::computeBarrier(cmd);
                current ^= 1u;
            }
            timer.end(cmd, scope);
            vk::computeToHostBarrier(cmd);
        });
        for (const auto& scope : timer.read()) gpuMs += scope.milliseconds;
        res = sweepResidual(residualBuffer.mapped());
        // The last sweep's input (buffer current ^ 1) has residual res; its output is one sweep on.
        r.iterations += sweeps;
        r.history.push_back(res);
        if (errorBound(res, q) < options.tolerance || r.iterations > limit || !std::isfinite(res)) break;
    }
    // Report the iterate whose residual was measured: the input of the last sweep.
    r.iterations -= 1;
    std::vector<char> out(initial.size());
    vk::readBack(context, bBuffers[current ^ 1u], out.data(), out.size());
    r.radiosity = unpackReal(out, n, gpu.float64);
    r.residual = res;
    describeBoundedStop(r, options.tolerance, res, q, "jacobi (GPU)");
    if (gpu.gpuSeconds) *gpu.gpuSeconds = gpuMs / 1e3;
    return r;
}

}  // namespace

SolveResult solveJacobiGpu(vk::Context& context, const FormFactorMatrix& F, const RadiosityProblem& problem,
                           const SolveOptions& options, const GpuSolveOptions& gpu) {
    // Tinting mirrors and glass: three channels, each swept with its own block.
    if (F.channels != 1 && F.channels != 3) throw Error(strf("Jacobi (GPU): a matrix of %u channels", F.channels));
    if (uint64_t(F.channels) * F.n * F.n > UINT32_MAX)
        throw Error(strf("Jacobi (GPU): %u channels of %u x %u entries are more than the shader indexes", F.channels, F.n,
                         F.n));
    const auto fBuffer = vk::deviceBufferWith(context, F.values.data(), F.values.size() * sizeof(float));
    // The stop test bounds the error (problem.h; per channel's q where they tint).
    return sweep(context, fBuffer, false, F.n, F.channels, reflectedFractionBound(F, problem), problem, options, gpu);
}

SolveResult solveJacobiGpu(vk::Context& context, const vk::Buffer& fixedF, const std::vector<double>& rowSums,
                           const RadiosityProblem& problem, const SolveOptions& options, const GpuSolveOptions& gpu) {
    const uint32_t n = uint32_t(problem.size());
    if (rowSums.size() != n || fixedF.size() < VkDeviceSize(n) * n * sizeof(uint32_t))
        throw Error(strf("jacobi (GPU): a device matrix of %llu bytes and %zu row sums for %u patches",
                         (unsigned long long)fixedF.size(), rowSums.size(), n));
    return sweep(context, fixedF, true, n, 1, reflectedFractionBound(rowSums, problem), problem, options, gpu);
}

}  // namespace luz
