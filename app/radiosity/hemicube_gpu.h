// GPU hemicube form factors (Cohen & Greenberg, "The Hemi-Cube", SIGGRAPH 1985), matching the CPU
// reference (radiosity/hemicube_cpu.h): same hemicube placement, frame, faces, cells and
// normalised delta form factors.
//
// Batched: the patches are uploaded once as a triangle list; each submission z-buffers a batch
// of hemicubes (five face viewports each) into one R32_UINT item-buffer atlas, then a compute pass
// adds every cell's delta form factor to its patch's entry in that hemicube's row. The sums are
// 32-bit fixed point (2^-31) with integer atomics, so results are bitwise reproducible. Cells
// differ from the CPU's only where the rasterizer's snapped edges (subPixelPrecisionBits) and the
// CPU's exact float edges disagree about a cell centre.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "radiosity/hemicube_cpu.h"
#include "radiosity/patch_mesh.h"
#include "vk/buffer.h"
#include "vk/handle.h"
#include "vk/image.h"

namespace luz {

namespace vk {
class Context;
}

class HemicubeGpu {
public:
    // Keeps references to context and mesh, which must outlive this object. Throws Error on bad
    // settings or patches (as HemicubeCpu does) or when the device cannot hold one hemicube.
    HemicubeGpu(vk::Context& context, const PatchMesh& mesh, HemicubeSettings settings);

    // Rows firstPatch .. firstPatch + count - 1 of F, row-major, mesh.size() floats each
    // (rows.size() must be count * mesh.size()). One submission per batch of hemicubes.
    void formFactorRows(uint32_t firstPatch, uint32_t count, std::span<float> rows);

    // The whole N x N matrix, row-major.
    std::vector<float> formFactorMatrix();

    uint32_t batchSize() const { return batch_; }  // hemicubes per submission
    uint32_t resolution() const { return settings_.resolution; }
    uint32_t submissions() const { return submissions_; }  // so far

private:
    void recordBatch(VkCommandBuffer cmd, uint32_t firstPatch, uint32_t count);

    vk::Context& context_;
    const PatchMesh& mesh_;
    HemicubeSettings settings_;
    float eyeOffset_ = 0.0f;
    float nearPlane_ = 0.0f;
    uint32_t batch_ = 1;
    uint32_t vertexCount_ = 0;
    uint32_t submissions_ = 0;

    vk::Buffer vertices_;  // three per triangle: position, patch, patch normal, patch centre
    vk::Buffer delta_;     // fixed-point delta form factors, CPU cell order
    vk::Buffer rows_;      // batch x patches fixed-point sums (device)
    vk::Buffer readback_;  // host copy of rows_
    vk::Image atlas_, depth_;
    vk::RenderPass renderPass_;
    vk::Framebuffer framebuffer_;
    vk::PipelineLayout rasterLayout_;
    vk::Pipeline rasterPipeline_;
    vk::DescriptorSetLayout reduceSetLayout_;
    vk::DescriptorPool descriptorPool_;
    VkDescriptorSet reduceSet_ = VK_NULL_HANDLE;  // freed with the pool
    vk::PipelineLayout reduceLayout_;
    vk::Pipeline reducePipeline_;
};

}  // namespace luz
