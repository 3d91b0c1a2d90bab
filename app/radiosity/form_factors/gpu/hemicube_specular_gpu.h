// The GPU hemicube's specular pass: extended form factors on the device (Wallace, Cohen &
// Greenberg 1987; Sillion & Puech 1989). Between the compute rasterizer and the reduction
// (hemicube_visibility.h), shaders/hemicube_specular.comp continues every cell that sees a mirror
// or glass as a ray through a BVH of the patch mesh, as HemicubeCpu::gatherCells and
// SpecularPaths::walk do on the CPU (specular_paths.h): same blocks of cells, directions, BVH,
// shading normals, Fresnel split and cuts, so the device's rows are the CPU's extended rows.
//
// Besides the rows: each row's specular part alone (`through`: progressive refinement's shots give
// it by reciprocity) and, in the rows' tail (shared/hemicube_gpu.h, kHemicubeRowTail), what the
// continued cells absorbed and passed on to the sky (the sky's share, sky_light.h).
//
// Scope: every --max-depth (the pipeline's stack is specialised to it), the compute rasterizer
// (deviceSpecularSupports); the callers solve the raster hemicube's scenes on the CPU
// (radiosity/solve/radiosity_gpu.h, radiosityOnDevice).
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "radiosity/form_factors/specular_paths.h"
#include "vk/buffer.h"
#include "vk/compute.h"

namespace luz {

namespace vk {
class Context;
class GpuTimer;
}  // namespace vk

// Whether the specular pass can make these paths' rows: true, or false with why (for the log).
// The scene's form also answers before a mesh exists (radiosityOnDevice).
bool deviceSpecularSupports(const SpecularPaths& paths, std::string* why = nullptr);
bool deviceSpecularSupports(const Scene& scene, const SpecularPathOptions& options, std::string* why = nullptr);

class HemicubeSpecularGpu {
public:
    // The rasterizer's and HemicubeGpu's buffers, which must outlive this object.
    struct Buffers {
        // through: the rows' specular part alone (the same deposits), zeroed with the rows;
        // channels: each channel's deposits where the paths tint (3 x the rows; else unused)
        const vk::Buffer *visibility, *polygons, *frames, *cellDelta, *rows, *through, *channels;
    };
    // Uploads the paths' soup, BVH, per-patch tables and shading normals. paths must outlive this
    // object. Throws luz::Error where deviceSpecularSupports is false.
    HemicubeSpecularGpu(vk::Context& context, const SpecularPaths& paths, const Buffers& buffers, uint32_t patchCount,
                        uint32_t resolution, uint32_t batch);
    ~HemicubeSpecularGpu();

    // The pass over `count` hemicubes of the batch (their cells rasterized, not yet reduced);
    // timer: a "specular" scope.
    void record(VkCommandBuffer cmd, uint32_t count, vk::GpuTimer* timer) const;
    // Rays cast so far (one bounded readback).
    uint64_t rays() const;
    // Device memory it uploaded (the path soup, BVH, tables, normals, counters).
    uint64_t bytes() const;

private:
    vk::Context& context_;
    const SpecularPaths& paths_;
    uint32_t patchCount_, resolution_, batch_, nodeCount_ = 0;
    vk::Buffer corners_, triangles_, nodes_, indices_, patches_, shading_, normals_, rays_;
    std::unique_ptr<vk::ComputeKernel> kernel_;
    VkDescriptorSet set_ = VK_NULL_HANDLE;
};

}  // namespace luz
