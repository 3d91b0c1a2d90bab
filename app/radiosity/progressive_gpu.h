// Progressive refinement on the GPU (Cohen, Chen, Wallace, Greenberg 1988): each shot chooses the
// shooter by a GPU reduction, records its hemicube row through a RowSource, and distributes its
// unshot radiosity to all patches in a compute shader, with many shots per submission and the
// unshot fraction read back once per submission. The ambient term is added for display.
#pragma once

#include <functional>

#include "radiosity/patch_mesh.h"
#include "radiosity/problem.h"
#include "shared/progressive_gpu.h"
#include "vk/buffer.h"

namespace luz {

namespace vk {
class Context;
}

// Records, into cmd, the row of the patch whose index is in `state` (shared::ShotState::shooter,
// written by an earlier dispatch of the same command buffer) into `row` and `coverage` (uint[n],
// fixed point 2^-31). receiverFactors: the row already holds F_ji and coverage is unused.
struct RowSource {
    std::function<void(VkCommandBuffer cmd, const vk::Buffer& state, const vk::Buffer& row, const vk::Buffer& coverage)> record;
    bool receiverFactors = false;
};

struct ProgressiveGpuOptions {
    uint32_t shotsPerSubmit = 32;  // to start with; then adapted to ~0.1-0.5 s per submission
    uint32_t maxShotsPerSubmit = 1024;  // the adaptation's cap (1: a history entry per shot, for tests)
    bool float64 = false;  // radiosity and unshot radiosity in double (needs shaderFloat64)
    double* gpuSeconds = nullptr;
};

SolveResult solveProgressiveGpu(vk::Context& context, const PatchMesh& mesh, const RadiosityProblem& problem,
                                const RowSource& rows, const SolveOptions& options,
                                const ProgressiveGpuOptions& gpu = {});

// The patches as the shooting shaders see them; their polygons are appended to `polygons`
// (PatchGpu::polygons indexes that buffer).
std::vector<shared::PatchGpu> patchesForGpu(const PatchMesh& mesh, std::vector<shared::PolygonGpu>& polygons);

// A RowSource that serves columns of a stored gathering matrix (for tests and benchmarks).
class MatrixColumnSource {
public:
    MatrixColumnSource(vk::Context& context, const FormFactorMatrix& F);
    RowSource source();

private:
    struct Impl;
    std::shared_ptr<Impl> impl_;
};

}  // namespace luz
