// Progressive refinement on the GPU (Cohen, Chen, Wallace, Greenberg 1988): each shot chooses the
// shooter by a GPU reduction, records its hemicube row through a RowSource, and distributes its
// unshot radiosity to all patches in a compute shader, with many shots per submission and the
// unshot fraction read back once per submission. Where every row is in the device cache the
// shooters' factors are made once, batched, and the shots loop inside one dispatch with the stop
// test on the device (no pass, barrier or round trip per shot). The ambient term is added for
// display.
#pragma once

#include <functional>

#include "radiosity/mesh/patch_mesh.h"
#include "radiosity/solve/problem.h"
#include "radiosity/solve/shooting/shot_balance.h"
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
    // Where every shooter's row and coverage are on the device already (HemicubeGpu::
    // fillShooterCache; fixed point, shooters x items), these return them, else null (or are
    // empty). Asked when a solve starts: the solve then makes each shooter's factors once and
    // loops the shots inside one dispatch (shooter_factors_gpu.h, progressive_shoot.comp).
    std::function<const vk::Buffer*()> allRows, allCoverage;
    // Rows with a specular part (extended form factors through mirrors and glass): the part each
    // cached row holds (fixed point, as allRows), shot by reciprocity after the direct part's
    // closed forms. Where the rows are not cached, shotThrough gives the part of the row record()
    // made last (and shotChannelThrough its three channels, one row each), and each shot makes
    // its own whole factors from them (progressive_factors.comp, kFactorShotRow).
    bool specularParts = false;
    std::function<const vk::Buffer*()> allThrough, shotThrough, shotChannelThrough;
    // 3 where mirrors or glass tint: each cached row's specular part per channel too (three
    // planes of shooters x items), and the shots take a factor per channel.
    uint32_t channels = 1;
    std::function<const vk::Buffer*()> allChannelThrough;
    // The rows' fixed-point unit (HemicubeGpu::rowUnit: coarser where extended rows can pass 2).
    float rowUnit = shared::kRowFixedScale;
    // The specular part's cap (shooting.h, addSpecularShot; SpecularPaths::rowBound).
    float specularCap = 1.0f;
};

struct ProgressiveGpuOptions {
    uint32_t shotsPerSubmit = 32;  // to start with; then adapted to ~0.1-0.5 s per submission
    // The adaptation's cap (1: a history entry per shot, for tests). Shots recorded one by one
    // (rows not all cached) are capped at 1024 a submission besides.
    uint32_t maxShotsPerSubmit = uint32_t(1) << 20;
    bool float64 = false;  // radiosity and unshot radiosity in double (needs shaderFloat64)
    // Every row cached: the shooters' factors (4 N^2 bytes) are made once where they fit this, and
    // the shots loop inside one dispatch; else each shot makes its own (one pass more a shot).
    uint64_t factorBytes = uint64_t(512) << 20;
    double* gpuSeconds = nullptr;
    bool* batched = nullptr;  // if set: whether the shots looped on the device (every row cached)
    // If set, with every row cached: what the column bound on the batched factors did
    // (shot_balance.h; rows made one by one are not balanced, as on the CPU beyond its cache).
    ShotBalance* shotBalance = nullptr;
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
