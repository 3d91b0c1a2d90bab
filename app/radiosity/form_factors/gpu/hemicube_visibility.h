// The GPU hemicube's compute rasterizer (`--hemicube-raster compute`): the setup pass's boxes
// rasterized by a compute shader into a visibility buffer, one 64-bit atomicMin of (depth, polygon)
// per covered cell (Burns & Hunt, "The Visibility Buffer", JCGT 2013; Laine & Karras,
// "High-Performance Software Rasterization on GPUs", HPG 2011), then the usual reduction.
//
// Why: on a CPU device (lavapipe) the fixed-function draw of hemicube.frag pays a serial vertex
// stage, a render pass per batch and late depth writes for every proposed cell (its fragment
// stage writes the CPU's exact depth, so no early depth test); docs/gpu_radiosity.md measured that
// pass at 75-85 % of form-factor time. Here the same cell test (the CPU's edge functions, inverse
// depth, back-face step and first-drawn tie rule: shared/hemicube_gpu.h) runs in compute: no
// compaction in polygon order is needed, since the key's low word carries the drawing order.
// Without 64-bit buffer atomics, two 32-bit passes (depth, then polygon at equal depth) give the
// same words.
#pragma once

#include <cstdint>
#include <memory>

#include "shared/hemicube_gpu.h"
#include "vk/buffer.h"
#include "vk/compute.h"

namespace luz {
class HemicubeSpecularGpu;
class SpecularPaths;

namespace vk {
class Context;
class GpuTimer;
}  // namespace vk

class HemicubeVisibility {
public:
    // HemicubeGpu's buffers, which must outlive this object.
    struct Buffers {
        const vk::Buffer *patches, *frames, *setups, *draws, *seen, *coverage, *cellDelta, *rows;
        const vk::Buffer* through = nullptr;   // with a specular pass: the rows' specular part
        const vk::Buffer* channels = nullptr;  // and each channel's (HemicubeSpecularGpu::Buffers)
    };
    // int64Atomics: one pass of 64-bit atomics (the device must have them enabled), else two.
    // specular (may be null; must outlive this object): the cells that see mirrors and glass are
    // continued between the raster pass and the reduction (hemicube_specular_gpu.h).
    HemicubeVisibility(vk::Context& context, const Buffers& buffers, uint32_t polygonCount, uint32_t patchCount,
                       uint32_t resolution, uint32_t batch, bool int64Atomics, const SpecularPaths* specular = nullptr);
    ~HemicubeVisibility();

    // Setup, raster, the specular pass where there is one, and reduction of `count` hemicubes whose
    // frames are written, into rows (zeroed by the caller) and, with `coverage`, coverage
    // (likewise). indirect: the shooter mode's setup and reduction sizes (shared::
    // kHemicubeIndirect*), else computed here. timer: scopes setup, raster, specular, reduce. Ends with compute writes visible to compute and transfers.
    void record(VkCommandBuffer cmd, uint32_t count, bool coverage, float nearPlane, float planeEpsilon, const vk::Buffer* indirect,
                vk::GpuTimer* timer);
    // The raster pass's arguments (shared::kHemicubeSmallArgs, kHemicubeLargeArgs: lengths at + 3).
    const vk::Buffer& rasterArgs() const { return args_; }
    bool int64Atomics() const { return int64_; }
    // The specular pass (null without one).
    const HemicubeSpecularGpu* specular() const { return specular_.get(); }

private:
    vk::Context& context_;
    Buffers in_;
    uint32_t polygonCount_, patchCount_, resolution_;
    bool int64_;
    bool cleared_ = false;  // the visibility buffer's one fill has been recorded
    vk::Buffer smallWork_, largeWork_, args_, visibility_;
    std::unique_ptr<vk::ComputeKernel> setup_, raster_, reduce_;
    std::unique_ptr<HemicubeSpecularGpu> specular_;
    VkDescriptorSet setupSet_ = VK_NULL_HANDLE, rasterSet_ = VK_NULL_HANDLE, reduceSet_ = VK_NULL_HANDLE;
};

}  // namespace luz
