// The GPU hemicube's compute rasterizer: work-list setup, visibility-buffer raster, reduction.
#include "radiosity/form_factors/gpu/hemicube_visibility.h"

#include <algorithm>

#include "core/error.h"

#include "radiosity/form_factors/gpu/hemicube_specular_gpu.h"
#include "shared/hemicube.h"
#include "spirv/hemicube_reduce_visibility_comp.h"
#include "spirv/hemicube_setup_lists_comp.h"
#include "spirv/hemicube_visibility_comp.h"
#include "spirv/hemicube_visibility_int64_comp.h"
#include "vk/context.h"
#include "vk/timer.h"

namespace luz {

namespace sh = luz::shared;

namespace {

void memoryBarrier(VkCommandBuffer cmd, VkPipelineStageFlags srcStage, VkAccessFlags srcAccess,
                   VkPipelineStageFlags dstStage, VkAccessFlags dstAccess) {
    VkMemoryBarrier barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    barrier.srcAccessMask = srcAccess;
    barrier.dstAccessMask = dstAccess;
    vkCmdPipelineBarrier(cmd, srcStage, dstStage, 0, 1, &barrier, 0, nullptr, 0, nullptr);
}

constexpr VkPipelineStageFlags kComputeOrTransfer = VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT;
constexpr VkAccessFlags kShaderAccess = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT;

}  // namespace

HemicubeVisibility::HemicubeVisibility(vk::Context& context, const Buffers& buffers, uint32_t polygonCount,
                                       uint32_t patchCount, uint32_t resolution, uint32_t batch, bool int64Atomics,
                                       const SpecularPaths* specular)
    : context_(context), in_(buffers), polygonCount_(polygonCount), patchCount_(patchCount), resolution_(resolution),
      int64_(int64Atomics) {
    const VkBufferUsageFlags usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
    const VkDeviceSize listBytes = std::max<VkDeviceSize>(16, VkDeviceSize(batch) * sh::kHemicubeFaces *
                                                                  std::max(polygonCount, 1u) * sizeof(uint32_t));
    smallWork_ = vk::Buffer(context, listBytes, usage, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    largeWork_ = vk::Buffer(context, listBytes, usage, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    args_ = vk::Buffer(context, 8 * sizeof(uint32_t),
                       usage | VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                       VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    visibility_ = vk::Buffer(context, VkDeviceSize(batch) * 3 * resolution * resolution * sizeof(uint64_t), usage,
                             VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);

    // Every kernel sees the same twelve bindings (shared/hemicube_gpu.h numbers them).
    const auto makeKernel = [&](std::span<const uint32_t> code, uint32_t pushBytes) {
        return std::make_unique<vk::ComputeKernel>(context, code, sh::kHemicubeVisibilityBindings, pushBytes, 1);
    };
    setup_ = makeKernel(spirv_hemicube_setup_lists_comp, sizeof(sh::HemicubeSetupPush));
    raster_ = int64_ ? makeKernel(spirv_hemicube_visibility_int64_comp, sizeof(sh::HemicubeVisibilityPush))
                     : makeKernel(spirv_hemicube_visibility_comp, sizeof(sh::HemicubeVisibilityPush));
    reduce_ = makeKernel(spirv_hemicube_reduce_visibility_comp, sizeof(sh::HemicubeReducePush));
    static_assert(sh::kHemicubePatchesBinding == 0 && sh::kHemicubeFramesBinding == 1 && sh::kHemicubeSetupsBinding == 2 &&
                      sh::kHemicubeDrawsBinding == 3 && sh::kHemicubeSeenBinding == 4 &&
                      sh::kHemicubeCoverageBinding == 5 && sh::kHemicubeCellDeltaBinding == 6 &&
                      sh::kHemicubeSmallWorkBinding == 7 && sh::kHemicubeLargeWorkBinding == 8 &&
                      sh::kHemicubeRasterArgsBinding == 9 && sh::kHemicubeVisibilityBinding == 10 &&
                      sh::kHemicubeVisRowsBinding == 11 && sh::kHemicubeVisibilityBindings == 12,
                  "the order of the sets below");
    const auto makeSet = [&](vk::ComputeKernel& kernel) {
        return kernel.makeSet({in_.patches, in_.frames, in_.setups, in_.draws, in_.seen, in_.coverage, in_.cellDelta,
                               &smallWork_, &largeWork_, &args_, &visibility_, in_.rows});
    };
    setupSet_ = makeSet(*setup_);
    rasterSet_ = makeSet(*raster_);
    reduceSet_ = makeSet(*reduce_);
    if (specular && !in_.through) throw Error("hemicube visibility: a specular pass needs its through buffer");
    if (specular)
        specular_ = std::make_unique<HemicubeSpecularGpu>(
            context, *specular,
            HemicubeSpecularGpu::Buffers{&visibility_, in_.patches, in_.frames, in_.cellDelta, in_.rows, in_.through,
                                         in_.channels ? in_.channels : in_.through}, patchCount,
            resolution, batch);
}

HemicubeVisibility::~HemicubeVisibility() = default;

void HemicubeVisibility::record(VkCommandBuffer cmd, uint32_t count, bool coverage, float nearPlane, float planeEpsilon,
                                const vk::Buffer* indirect, vk::GpuTimer* timer) {
    const uint32_t n = resolution_;
    // The previous batch read the lists and arguments (indirectly too) and the visibility buffer.
    memoryBarrier(cmd, kComputeOrTransfer | VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                  VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT);
    const uint32_t args[8] = {0, 1, 1, 0, 0, 1, 1, 0};  // no groups, empty lists
    vkCmdUpdateBuffer(cmd, args_.handle(), 0, sizeof(args), args);
    if (!cleared_) {  // afterwards each reduction clears the cells it reads
        vkCmdFillBuffer(cmd, visibility_.handle(), 0, VK_WHOLE_SIZE, sh::kHemicubeKeyNone);
        cleared_ = true;
    }
    memoryBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                  kShaderAccess);

    // Setup: one invocation per (polygon, hemicube), all five faces, appending what it keeps.
    if (timer) timer->reset(cmd);
    uint32_t scope = timer ? timer->begin(cmd, "setup") : 0;
    const sh::HemicubeSetupPush setupPush{polygonCount_, count, nearPlane, 2.0f / float(n), n, planeEpsilon, 0, 0};
    if (indirect) setup_->dispatchIndirect(cmd, setupSet_, &setupPush, *indirect, sh::kHemicubeIndirectSetup * 16);
    else
        setup_->dispatch(cmd, setupSet_, &setupPush, (polygonCount_ + sh::kHemicubeSetupGroupSize - 1) / sh::kHemicubeSetupGroupSize,
                         count);
    if (timer) timer->end(cmd, scope);
    memoryBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                  VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT,
                  kShaderAccess | VK_ACCESS_INDIRECT_COMMAND_READ_BIT);

    // Raster: the small boxes' list, then the large boxes' (sizes from the setup pass).
    if (timer) scope = timer->begin(cmd, "raster");
    sh::HemicubeVisibilityPush push{polygonCount_, n, 2.0f / float(n), coverage ? 1u : 0u, patchCount_, 0, 0, 0};
    const uint32_t passes[2] = {int64_ ? 0u : 1u, 2u};  // one 64-bit pass, or depth then polygon
    for (uint32_t k = 0; k < (int64_ ? 1u : 2u); ++k) {
        const uint32_t pass = passes[k];
        if (pass == 2u) memoryBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                                      VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, kShaderAccess);
        push.pass = pass;
        push.large = 0;
        raster_->dispatchIndirect(cmd, rasterSet_, &push, args_, sh::kHemicubeSmallArgs * sizeof(uint32_t));
        push.large = 1;
        raster_->dispatchIndirect(cmd, rasterSet_, &push, args_, sh::kHemicubeLargeArgs * sizeof(uint32_t));
    }
    if (timer) timer->end(cmd, scope);
    memoryBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                  kShaderAccess);

    // Cells that see mirrors and glass continued as rays (they read the cells before the reduction
    // clears them, and clear those that keep nothing of their own).
    if (specular_) {
        specular_->record(cmd, count, timer);
        memoryBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                      VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, kShaderAccess);
    }

    // Reduction of the visibility buffer into the rows.
    if (timer) scope = timer->begin(cmd, "reduce");
    sh::HemicubeReducePush reduce{n, patchCount_, count, (n + sh::kHemicubeReduceRun - 1) / sh::kHemicubeReduceRun};
    const uint64_t slots = 3ull * n * reduce.runsPerRow;
    if (indirect) reduce_->dispatchIndirect(cmd, reduceSet_, &reduce, *indirect, sh::kHemicubeIndirectReduce * 16);
    else
        reduce_->dispatch(cmd, reduceSet_, &reduce,
                          uint32_t((slots + sh::kHemicubeReduceGroupSize - 1) / sh::kHemicubeReduceGroupSize), count);
    if (timer) timer->end(cmd, scope);
    // Rows and coverage to whatever reads them next (the caller's copies, the row cache).
    memoryBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT, kComputeOrTransfer,
                  kShaderAccess | VK_ACCESS_TRANSFER_READ_BIT | VK_ACCESS_TRANSFER_WRITE_BIT);
}

}  // namespace luz
