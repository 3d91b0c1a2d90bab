// Element Jacobi sweeps in compute shaders (see element_jacobi_gpu.h).
#include "radiosity/elements/element_jacobi_gpu.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>

#include "core/error.h"
#include "core/strings.h"
#include "radiosity/solve/gpu_real.h"
#include "shared/element_jacobi_gpu.h"
#include "spirv/element_jacobi_comp.h"
#include "spirv/element_jacobi_f64_comp.h"
#include "spirv/element_patch_mean_comp.h"
#include "spirv/element_patch_mean_f64_comp.h"
#include "vk/compute.h"
#include "vk/context.h"
#include "vk/timer.h"

namespace luz {

SolveResult solveElementJacobiGpu(vk::Context& context, const ElementMatrix& F, const ElementMesh& elements,
                                  const RadiosityProblem& problem, const SolveOptions& options,
                                  std::vector<glm::dvec3> start, const GpuSolveOptions& gpu) {
    const uint32_t n = F.elements, patches = F.patches;
    if (gpu.float64 && !context.report().float64)
        throw Error("--precision double: " + context.report().name + " has no shaderFloat64");
    if (n != elements.size() || patches != elements.patchCount() || problem.size() != n || n == 0)
        throw Error("element Jacobi (GPU): matrix, elements and problem of different sizes");
    if (start.empty()) start = problem.emission;
    if (start.size() != n) throw Error("element Jacobi (GPU): a starting point of the wrong size");
    if ((F.channels != 1 && F.channels != 3) || F.values.size() != size_t(F.channels) * n * patches)
        throw Error(strf("element Jacobi (GPU): a matrix of %zu values for %u channels of %u x %u", F.values.size(),
                         F.channels, n, patches));
    SolveResult r;
    r.solver = "jacobi";

    std::vector<glm::vec4> emission(n), rho(n);
    for (uint32_t i = 0; i < n; ++i) {
        emission[i] = glm::vec4(glm::vec3(problem.emission[i]), 0.0f);
        rho[i] = glm::vec4(glm::vec3(problem.rho[i]), 0.0f);
    }
    // A_e / A_p in the solve's precision (float weights would cap a double solve at ~1e-8).
    std::vector<double> patchArea(patches, 0.0), w(n);
    for (uint32_t e = 0; e < n; ++e) patchArea[elements.parent[e]] += problem.area[e];
    for (uint32_t e = 0; e < n; ++e) {
        const double a = patchArea[elements.parent[e]];
        const uint32_t p = elements.parent[e];
        w[e] = a > 0.0 ? problem.area[e] / a : 1.0 / double(elements.first[p + 1] - elements.first[p]);
    }
    std::vector<char> weight(n * (gpu.float64 ? sizeof(double) : sizeof(float)));
    for (uint32_t e = 0; e < n; ++e) {
        if (gpu.float64) std::memcpy(weight.data() + e * sizeof(double), &w[e], sizeof(double));
        else {
            const float f = float(w[e]);
            std::memcpy(weight.data() + e * sizeof(float), &f, sizeof(float));
        }
    }
    const std::vector<char> initial = packReal(start, gpu.float64);
    const std::vector<char> initialPatch = packReal(patchMeans(elements, problem, start), gpu.float64);
    auto fBuffer = vk::deviceBufferWith(context, F.values.data(), F.values.size() * sizeof(float));
    auto eBuffer = vk::deviceBufferWith(context, emission.data(), emission.size() * sizeof(glm::vec4));
    auto rhoBuffer = vk::deviceBufferWith(context, rho.data(), rho.size() * sizeof(glm::vec4));
    auto weightBuffer = vk::deviceBufferWith(context, weight.data(), weight.size());
    auto firstBuffer = vk::deviceBufferWith(context, elements.first.data(), elements.first.size() * sizeof(uint32_t));
    auto patchBuffer = vk::deviceBufferWith(context, initialPatch.data(), initialPatch.size());
    vk::Buffer bBuffers[2] = {vk::deviceBufferWith(context, initial.data(), initial.size()),
                              vk::deviceBufferWith(context, initial.data(), initial.size())};
    auto residualBuffer = vk::Buffer::hostVisible(context, 16, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT |
                                                                   VK_BUFFER_USAGE_TRANSFER_DST_BIT);
    const uint32_t pushBytes = sizeof(shared::ElementJacobiPush);
    vk::ComputeKernel sweep = gpu.float64 ? vk::ComputeKernel(context, spirv_element_jacobi_f64_comp, 7, pushBytes, 2)
                                          : vk::ComputeKernel(context, spirv_element_jacobi_comp, 7, pushBytes, 2);
    vk::ComputeKernel mean = gpu.float64
                                 ? vk::ComputeKernel(context, spirv_element_patch_mean_f64_comp, 4, pushBytes, 2)
                                 : vk::ComputeKernel(context, spirv_element_patch_mean_comp, 4, pushBytes, 2);
    const VkDescriptorSet sweepSets[2] = {
        sweep.makeSet({&fBuffer, &eBuffer, &rhoBuffer, &bBuffers[0], &bBuffers[1], &patchBuffer, &residualBuffer}),
        sweep.makeSet({&fBuffer, &eBuffer, &rhoBuffer, &bBuffers[1], &bBuffers[0], &patchBuffer, &residualBuffer})};
    // The mean of what sweep k wrote (buffer 1 after set 0, buffer 0 after set 1).
    const VkDescriptorSet meanSets[2] = {mean.makeSet({&bBuffers[1], &weightBuffer, &firstBuffer, &patchBuffer}),
                                         mean.makeSet({&bBuffers[0], &weightBuffer, &firstBuffer, &patchBuffer})};

    // Sweeps per submission: bounded work per submission even for big matrices (drivers kill long ones).
    const uint64_t maxCellsPerSubmit = uint64_t(1) << 28;
    const uint32_t sweepsPerSubmit = uint32_t(std::clamp<uint64_t>(
        maxCellsPerSubmit / std::max<uint64_t>(uint64_t(F.channels) * n * patches, 1), 1, std::max(gpu.checkEvery, 1u)));
    const uint32_t limit = options.maxIterations ? options.maxIterations : kDefaultMaxSweeps;
    const double q = elementReflectedFractionBound(F, elements, problem);  // the stop bounds the error (problem.h)
    const uint32_t maxGroups = 65535;  // per dispatch dimension (Vulkan's guaranteed minimum)
    vk::GpuTimer timer(context, 2);
    double gpuMs = 0.0;
    uint32_t current = 0;  // which buffer holds the latest B_e
    double res = INFINITY;
    for (;;) {
        // Sweeps of this submission; the residual read back is that of the last sweep's input. The
        // first submission is one sweep: a solve resumed from a converged solution stops at once.
        const uint32_t sweeps =
            r.history.empty() ? 1u : std::min(sweepsPerSubmit, limit - std::min(limit, r.iterations) + 1);
        context.submitAndWait("element jacobi", [&](VkCommandBuffer cmd) {
            timer.reset(cmd);
            const uint32_t scope = timer.begin(cmd, "element jacobi");
            for (uint32_t s = 0; s < sweeps; ++s) {
                if (s + 1 == sweeps) {
                    vkCmdFillBuffer(cmd, residualBuffer.handle(), 0, 16, 0);
                    vk::computeBarrier(cmd);
                }
                for (uint32_t row = 0; row < n; row += maxGroups) {
                    const shared::ElementJacobiPush push{n, patches, row, F.channels};
                    sweep.dispatch(cmd, sweepSets[current], &push, std::min(maxGroups, n - row));
                }
                vk::computeBarrier(cmd);
                const shared::ElementJacobiPush push{n, patches, 0, F.channels};
                mean.dispatch(cmd, meanSets[current], &push,
                              (patches + shared::kPatchMeanWorkgroupSize - 1) / shared::kPatchMeanWorkgroupSize);
                vk::computeBarrier(cmd);
                current ^= 1u;
            }
            timer.end(cmd, scope);
            vk::computeToHostBarrier(cmd);
        });
        for (const auto& scope : timer.read()) gpuMs += scope.milliseconds;
        res = sweepResidual(residualBuffer.mapped());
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
    describeBoundedStop(r, options.tolerance, res, q, "jacobi (elements, GPU)");
    if (gpu.gpuSeconds) *gpu.gpuSeconds += gpuMs / 1e3;
    return r;
}

ElementGatherFn gpuElementJacobi(vk::Context& context, const GpuSolveOptions& gpu) {
    return [&context, gpu](const ElementMatrix& F, const ElementMesh& elements, const RadiosityProblem& problem,
                           const SolveOptions& options, std::vector<glm::dvec3> start) {
        return solveElementJacobiGpu(context, F, elements, problem, options, std::move(start), gpu);
    };
}

}  // namespace luz
