// GPU hemicube form factors: setup, compaction, raster (item-buffer atlas or compute visibility buffer) and reduction per batch; the shooters' rows are in hemicube_gpu_shooters.cpp.
#include "radiosity/form_factors/gpu/hemicube_gpu.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numeric>

#include "core/error.h"
#include "core/log.h"
#include "core/strings.h"
#include "radiosity/form_factors/gpu/hemicube_specular_gpu.h"
#include "radiosity/form_factors/gpu/hemicube_visibility.h"
#include "radiosity/form_factors/specular_paths.h"
#include "shared/hemicube.h"
#include "shared/hemicube_gpu.h"
#include "spirv/hemicube_compact_comp.h"
#include "spirv/hemicube_frag.h"
#include "spirv/hemicube_reduce_comp.h"
#include "spirv/hemicube_setup_comp.h"
#include "shared/progressive_gpu.h"
#include "shared/solver_gpu.h"
#include "spirv/matrix_row_sums_comp.h"
#include "spirv/hemicube_vert.h"
#include "vk/check.h"
#include "vk/render_pass.h"
#include "vk/context.h"
#include "vk/graphics_pipeline.h"
#include "vk/pipeline_layout.h"

namespace luz {

namespace sh = luz::shared;

namespace {

constexpr VkFormat kItemFormat = VK_FORMAT_R32_UINT;
constexpr VkFormat kDepthFormat = VK_FORMAT_D32_SFLOAT;
// Bounds on one submission, so each stays well under a second on a CPU device (lavapipe) and
// far under the context's fence timeout anywhere.
constexpr uint32_t kMaxBatch = 64;
constexpr uint64_t kMaxCellsPerSubmission = uint64_t(1) << 24;     // item-buffer cells
constexpr uint64_t kMaxVerticesPerSubmission = uint64_t(1) << 23;  // vertex invocations
constexpr uint64_t kMaxSetupBytes = uint64_t(64) << 20;              // per-batch setup buffer
constexpr VkShaderStageFlags kRasterStages = VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT;

// The CPU's normalised delta form factors (all faces, its cell order) as fixed point with `bits`
// fraction bits, rounded so that they add up to exactly 2^bits (largest remainders get the
// leftover units): a plain row can never overflow 32 bits at 31 bits, nor an extended one whose
// rows stay below 2^(32 - bits) (rowFixedBits).
std::vector<uint32_t> fixedDeltaFormFactors(const HemicubeCpu& cpu, uint32_t bits) {
    std::vector<double> scaled;
    for (uint32_t face = 0; face < sh::kHemicubeFaces; ++face) {
        const auto d = cpu.deltaFormFactors(face);
        scaled.insert(scaled.end(), d.begin(), d.end());
    }
    const double one = std::ldexp(1.0, int(bits));
    std::vector<uint32_t> fixed(scaled.size());
    std::vector<double> remainder(scaled.size());
    int64_t total = 0;
    for (size_t c = 0; c < scaled.size(); ++c) {
        const double v = scaled[c] * one;
        const double f = std::floor(v);
        fixed[c] = uint32_t(f);
        remainder[c] = v - f;
        total += int64_t(f);
    }
    const int64_t leftover = std::clamp<int64_t>(int64_t(one) - total, 0, int64_t(scaled.size()));
    std::vector<uint32_t> order(scaled.size());
    std::iota(order.begin(), order.end(), 0u);
    std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return remainder[a] > remainder[b]; });
    for (int64_t k = 0; k < leftover; ++k) ++fixed[order[size_t(k)]];
    return fixed;
}

vk::RenderPass makeRenderPass(VkDevice device) {
    vk::ColorDepthPassDesc desc;
    desc.colorFormat = kItemFormat;
    desc.colorFinalLayout = VK_IMAGE_LAYOUT_GENERAL;
    desc.depthFormat = kDepthFormat;
    // Before: the previous batch read the atlas in a compute shader and wrote both attachments.
    desc.before = {VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT |
                       VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT,
                   VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT};
    // After: the reduction reads the item buffer.
    desc.after = {VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT};
    return vk::makeColorDepthRenderPass(device, desc);
}

vk::Pipeline makeRasterPipeline(VkDevice device, VkRenderPass pass, VkPipelineLayout layout) {
    const auto vert = vk::makeShaderModule(device, spirv_hemicube_vert);
    const auto frag = vk::makeShaderModule(device, spirv_hemicube_frag);
    // No vertex attributes: the vertex stage reads its patch from a storage buffer. Proposal quads
    // are not culled: the fragment stage decides coverage. It writes the CPU's inverse depth
    // (times a power of two): larger is nearer; strictly greater keeps the first drawn patch on a
    // tie, as the CPU's strict comparison in patch order does.
    vk::GraphicsPipelineDesc desc;
    desc.vertex = vert;
    desc.fragment = frag;
    desc.depthCompare = VK_COMPARE_OP_GREATER;
    desc.colorWriteMask = VK_COLOR_COMPONENT_R_BIT;
    desc.layout = layout;
    desc.renderPass = pass;
    return vk::makeGraphicsPipeline(device, desc);
}

template <size_t N>
vk::Pipeline makeComputePipeline(VkDevice device, VkPipelineLayout layout, const uint32_t (&code)[N]) {
    const auto comp = vk::makeShaderModule(device, code);
    VkComputePipelineCreateInfo info{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
    info.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_COMPUTE_BIT, comp, "main"};
    info.layout = layout;
    VkPipeline pipeline = VK_NULL_HANDLE;
    VK_CHECK(vkCreateComputePipelines(device, VK_NULL_HANDLE, 1, &info, nullptr, &pipeline));
    return vk::Pipeline(device, pipeline);
}

vk::PipelineLayout makePipelineLayout(VkDevice device, VkShaderStageFlags stages, uint32_t pushBytes,
                                      const VkDescriptorSetLayout* setLayout) {
    const VkPushConstantRange push{stages, 0, pushBytes};
    return vk::makePipelineLayout(device, {setLayout, setLayout ? 1u : 0u}, {&push, 1});
}

vk::DescriptorSetLayout makeSetLayout(VkDevice device, const VkDescriptorSetLayoutBinding* bindings, uint32_t count) {
    VkDescriptorSetLayoutCreateInfo info{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    info.bindingCount = count;
    info.pBindings = bindings;
    VkDescriptorSetLayout layout = VK_NULL_HANDLE;
    VK_CHECK(vkCreateDescriptorSetLayout(device, &info, nullptr, &layout));
    return vk::DescriptorSetLayout(device, layout);
}

}  // namespace

uint32_t rowFixedBits(double bound) {
    uint32_t bits = sh::kHemicubeFixedBits;
    // A row of sum s holds s 2^bits units: below 2^32 with room for the delta form factors' rounding.
    while (bits > 16 && std::ldexp(std::max(bound, 1.0), int(bits)) >= 0.9995 * 4294967296.0) --bits;
    return bits;
}

HemicubeGpu::HemicubeGpu(vk::Context& context, const PatchMesh& mesh, HemicubeSettings settings,
                         std::shared_ptr<const SpecularPaths> specular)
    : context_(context), mesh_(mesh), settings_(settings), specular_(std::move(specular)), timer_(context, 4) {
    // The CPU reference validates settings and patches and owns the delta form factors and the
    // eye offset; the GPU takes them from it so both agree bit for bit on the inputs.
    const HemicubeCpu cpu(mesh, settings);
    const uint32_t n = settings.resolution;
    eyeOffset_ = cpu.eyeOffset(), planeEpsilon_ = cpu.planeEpsilon();
    glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
    for (const glm::vec3& v : mesh.vertices) {
        lo = glm::min(lo, v);
        hi = glm::max(hi, v);
    }
    const float diagonal = mesh.vertices.empty() ? 0.0f : glm::length(hi - lo);
    nearPlane_ = std::max(1e-9f * diagonal, std::numeric_limits<float>::min());  // the CPU's
    int exponent = 0;
    std::frexp(nearPlane_, &exponent);  // near = m 2^exponent, m in [0.5, 1)
    depthScale_ = std::ldexp(1.0f, exponent - 2);  // <= near / 2: depth < 1 even a little inside near
    if (mesh.size() > (std::numeric_limits<uint32_t>::max() >> 3))
        throw Error(strf("hemicube (GPU): %zu patches are too many", mesh.size()));

    // Polygons as the setup pass reads them: the CPU's drawing list (a grouped patch is several
    // polygons under one item). The faces draw them in list order, and the depth test (strictly
    // greater) keeps the first drawn on a tie, as the CPU keeps the first.
    const auto& drawn = cpu.drawPolygons();
    polygonCount_ = uint32_t(drawn.size());
    std::vector<sh::HemicubePatch> patches(std::max<size_t>(1, drawn.size()));
    for (size_t p = 0; p < drawn.size(); ++p) {
        const HemicubeCpu::DrawPolygon& poly = drawn[p];
        sh::HemicubePatch& out = patches[p];
        for (uint32_t k = 0; k < 4; ++k)
            out.corner[k] = glm::vec4(k < poly.cornerCount ? mesh.vertices[poly.corners[k]] : glm::vec3(0.0f), 1.0f);
        out.normal = glm::vec4(poly.normal, 0.0f);
        out.centre = glm::vec4(poly.point, 1.0f);
        out.info = glm::uvec4(poly.cornerCount, poly.patch, 0, 0);
    }
    // The frames progressive refinement's shooter kernel places hemicubes from: one per patch.
    std::vector<sh::HemicubePatch> frames(std::max<size_t>(1, mesh.size()));
    for (size_t p = 0; p < mesh.size(); ++p) {
        frames[p].normal = glm::vec4(mesh.patches[p].normal, 0.0f);
        frames[p].centre = glm::vec4(mesh.patches[p].centre, 1.0f);
        frames[p].info = glm::uvec4(mesh.patches[p].cornerCount, uint32_t(p), uint32_t(p), 0);  // not drawn: itself
    }
    // One quad (two triangles over four vertices) per polygon.
    std::vector<uint32_t> indices;
    indices.reserve(patches.size() * 6);
    for (uint32_t p = 0; p < polygonCount_; ++p)
        for (uint32_t k : {0u, 1u, 2u, 2u, 1u, 3u}) indices.push_back(4 * p + k);

    const VkPhysicalDeviceLimits& limits = context.properties().limits;
    const uint32_t maxWidth = std::min(limits.maxFramebufferWidth, context.report().maxImageDimension2D);
    const uint32_t maxHeight = std::min(limits.maxFramebufferHeight, context.report().maxImageDimension2D);
    if (n > maxWidth || 3 * n > maxHeight)
        throw Error(strf("hemicube (GPU): resolution %u needs a %u x %u item buffer; %s allows %u x %u", n, n, 3 * n,
                         context.report().name.c_str(), maxWidth, maxHeight));
    const uint64_t cells = 3ull * n * n;
    uint64_t batch = std::min<uint64_t>(kMaxBatch, maxWidth / n);
    batch = std::min<uint64_t>(batch, std::max<uint64_t>(1, kMaxCellsPerSubmission / cells));
    batch = std::min<uint64_t>(batch, std::max<uint64_t>(1, kMaxVerticesPerSubmission / (20ull * patches.size())));
    batch = std::min<uint64_t>(batch, std::max<uint64_t>(1, kMaxSetupBytes / (5ull * sizeof(sh::HemicubeSetup) *
                                                                                patches.size())));
    batch = std::min<uint64_t>(batch, std::max<size_t>(1, mesh.size()));
    batch_ = uint32_t(std::max<uint64_t>(1, batch));

    patches_ = vk::Buffer::hostVisible(context, patches.size() * sizeof(sh::HemicubePatch), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
    patches_.upload(std::span<const sh::HemicubePatch>(patches));
    patchFrames_ = vk::Buffer::hostVisible(context, frames.size() * sizeof(sh::HemicubePatch), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
    patchFrames_.upload(std::span<const sh::HemicubePatch>(frames));
    frames_ = vk::Buffer::hostVisible(context, VkDeviceSize(batch_) * sizeof(sh::HemicubeFrame), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
    setups_ = vk::Buffer(context, VkDeviceSize(batch_) * sh::kHemicubeFaces * patches.size() * sizeof(sh::HemicubeSetup),
                         VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    seen_ = vk::Buffer(context, VkDeviceSize(batch_) * sh::kHemicubeFaces * patches.size() * sizeof(uint32_t),
                       VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    draws_ = vk::Buffer(context, VkDeviceSize(batch_) * sh::kHemicubeFaces * sizeof(VkDrawIndexedIndirectCommand),
                        VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT |
                            VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                        VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    indices_ = vk::Buffer::hostVisible(context, std::max<VkDeviceSize>(64, indices.size() * sizeof(uint32_t)),
                                       VK_BUFFER_USAGE_INDEX_BUFFER_BIT);
    indices_.upload(std::span<const uint32_t>(indices));
    // Extended rows can sum above 1 (surfaces both mirror and diffuse): fewer fraction bits where
    // their bound needs the room, so no entry or sum wraps (rowFixedBits).
    if (specular_) fixedBits_ = rowFixedBits(extendedRowBound(specular_->scene(), specular_->options()));
    const std::vector<uint32_t> delta = fixedDeltaFormFactors(cpu, fixedBits_);
    delta_ = vk::Buffer::hostVisible(context, delta.size() * sizeof(uint32_t), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
    delta_.upload(std::span<const uint32_t>(delta));
    // The batch's rows, then each hemicube's back-face view (shared/hemicube_gpu.h, kHemicubeBackFace).
    const VkDeviceSize rowBytes =
        std::max<VkDeviceSize>(16, VkDeviceSize(batch_) * (mesh.size() + sh::kHemicubeRowTail) * sizeof(uint32_t));
    backView_.assign(mesh.size(), 0.0);
    specularView_.assign(specular_ ? mesh.size() : 0, 0.0);
    specularSky_.assign(specular_ ? mesh.size() : 0, 0.0);
    backReadback_ = vk::Buffer::hostVisible(context, VkDeviceSize(batch_) * sh::kHemicubeRowTail * sizeof(uint32_t),
                                            VK_BUFFER_USAGE_TRANSFER_DST_BIT);
    rows_ = vk::Buffer(context, rowBytes,
                       VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                       VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    readback_ = vk::Buffer::hostVisible(context, rowBytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT);
    drawsReadback_ = vk::Buffer::hostVisible(context, draws_.size(), VK_BUFFER_USAGE_TRANSFER_DST_BIT);
    coverage_ = vk::Buffer(context, std::max<VkDeviceSize>(16, VkDeviceSize(batch_) * mesh.size() * sizeof(uint32_t)),
                           VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                           VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);

    if (settings.raster == HemicubeRaster::compute) {
        if (polygonCount_ >= (1u << 31))
            throw Error(strf("hemicube (GPU): %u polygons are too many for the visibility buffer", polygonCount_));
        // The rows' specular part, kept apart for progressive refinement's shots (shooting.h).
        if (specular_)
            through_ = vk::Buffer(context, std::max<VkDeviceSize>(16, VkDeviceSize(batch_) * mesh.size() * sizeof(uint32_t)),
                                  VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT |
                                      VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                  VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
        channels_ = specular_ && specular_->chromatic() ? 3 : 1;
        if (channels_ == 3) {
            const VkDeviceSize part = std::max<VkDeviceSize>(16, VkDeviceSize(batch_) * mesh.size() * sizeof(uint32_t));
            channelThrough_ = vk::Buffer(context, 3 * part,
                                         VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT |
                                             VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                         VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
            throughReadback_ = vk::Buffer::hostVisible(context, part, VK_BUFFER_USAGE_TRANSFER_DST_BIT);
            channelReadback_ = vk::Buffer::hostVisible(context, 3 * part, VK_BUFFER_USAGE_TRANSFER_DST_BIT);
        }
        const HemicubeVisibility::Buffers buffers{&patches_, &frames_, &setups_,   &draws_,
                                                  &seen_,    &coverage_, &delta_, &rows_,
                                                  specular_ ? &through_ : nullptr,
                                                  channels_ == 3 ? &channelThrough_ : nullptr};
        visibility_ = std::make_unique<HemicubeVisibility>(context, buffers, polygonCount_, uint32_t(mesh.size()), n, batch_,
                                                           settings.int64Atomics && context.report().int64Atomics,
                                                           specular_.get());
    } else {
        if (specular_)
            throw Error("hemicube (GPU): light through mirrors and glass (extended form factors) needs the compute "
                        "rasterizer (--hemicube-raster compute)");
        makeRasterPasses();
    }
}

// The fixed-function path: item-buffer atlas, depth buffer, render pass, and the setup,
// compaction, raster and reduction pipelines over two descriptor sets.
void HemicubeGpu::makeRasterPasses() {
    vk::Context& context = context_;
    const VkDevice device = context.device();
    const uint32_t n = settings_.resolution;
    const uint32_t width = batch_ * n, height = 3 * n;
    atlas_ = vk::Image(context, width, height, kItemFormat,
                       VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_STORAGE_BIT, VK_IMAGE_ASPECT_COLOR_BIT);
    depth_ = vk::Image(context, width, height, kDepthFormat, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT,
                       VK_IMAGE_ASPECT_DEPTH_BIT);
    renderPass_ = makeRenderPass(device);
    framebuffer_ = vk::makeFramebuffer(device, renderPass_, atlas_.view(), depth_.view(), width, height);

    // Two descriptor sets: the geometry (patches, frames, setups, seen, draws) for the setup,
    // compaction and raster passes,
    // and the reduction's (atlas, delta form factors, rows).
    constexpr VkShaderStageFlags setupAndRaster = VK_SHADER_STAGE_COMPUTE_BIT | kRasterStages;
    const VkDescriptorSetLayoutBinding geometryBindings[7] = {
        {sh::kHemicubePatchesBinding, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr},
        {sh::kHemicubeFramesBinding, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr},
        {sh::kHemicubeSetupsBinding, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, setupAndRaster, nullptr},
        {sh::kHemicubeDrawsBinding, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr},
        {sh::kHemicubeSeenBinding, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1,
         VK_SHADER_STAGE_COMPUTE_BIT | VK_SHADER_STAGE_VERTEX_BIT, nullptr},
        {sh::kHemicubeCoverageBinding, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_FRAGMENT_BIT, nullptr},
        {sh::kHemicubeCellDeltaBinding, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_FRAGMENT_BIT, nullptr}};
    const VkDescriptorSetLayoutBinding reduceBindings[3] = {
        {sh::kHemicubeAtlasBinding, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr},
        {sh::kHemicubeDeltaBinding, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr},
        {sh::kHemicubeRowsBinding, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr}};
    geometrySetLayout_ = makeSetLayout(device, geometryBindings, 7);
    reduceSetLayout_ = makeSetLayout(device, reduceBindings, 3);
    VkDescriptorPoolSize poolSizes[2] = {{VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, 1}, {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 9}};
    VkDescriptorPoolCreateInfo poolInfo{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    poolInfo.maxSets = 2;
    poolInfo.poolSizeCount = 2;
    poolInfo.pPoolSizes = poolSizes;
    VkDescriptorPool pool = VK_NULL_HANDLE;
    VK_CHECK(vkCreateDescriptorPool(device, &poolInfo, nullptr, &pool));
    descriptorPool_ = vk::DescriptorPool(device, pool);
    const VkDescriptorSetLayout geometrySetLayout = geometrySetLayout_, reduceSetLayout = reduceSetLayout_;
    const VkDescriptorSetLayout setLayouts[2] = {geometrySetLayout, reduceSetLayout};
    VkDescriptorSetAllocateInfo allocInfo{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    allocInfo.descriptorPool = descriptorPool_;
    allocInfo.descriptorSetCount = 2;
    allocInfo.pSetLayouts = setLayouts;
    VkDescriptorSet sets[2] = {};
    VK_CHECK(vkAllocateDescriptorSets(device, &allocInfo, sets));
    geometrySet_ = sets[0];
    reduceSet_ = sets[1];
    const VkDescriptorBufferInfo patchesInfo{patches_.handle(), 0, VK_WHOLE_SIZE};
    const VkDescriptorBufferInfo framesInfo{frames_.handle(), 0, VK_WHOLE_SIZE};
    const VkDescriptorBufferInfo setupsInfo{setups_.handle(), 0, VK_WHOLE_SIZE};
    const VkDescriptorBufferInfo drawsInfo{draws_.handle(), 0, VK_WHOLE_SIZE};
    const VkDescriptorBufferInfo seenInfo{seen_.handle(), 0, VK_WHOLE_SIZE};
    const VkDescriptorImageInfo atlasInfo{VK_NULL_HANDLE, atlas_.view(), VK_IMAGE_LAYOUT_GENERAL};
    const VkDescriptorBufferInfo deltaInfo{delta_.handle(), 0, VK_WHOLE_SIZE};
    const VkDescriptorBufferInfo rowsInfo{rows_.handle(), 0, VK_WHOLE_SIZE};
    const VkDescriptorBufferInfo coverageInfo{coverage_.handle(), 0, VK_WHOLE_SIZE};
    VkWriteDescriptorSet writes[10]{};
    auto write = [&](int k, VkDescriptorSet set, uint32_t binding, const VkDescriptorBufferInfo* info) {
        writes[k] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
        writes[k].dstSet = set;
        writes[k].dstBinding = binding;
        writes[k].descriptorCount = 1;
        writes[k].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
        writes[k].pBufferInfo = info;
    };
    write(0, geometrySet_, sh::kHemicubePatchesBinding, &patchesInfo);
    write(1, geometrySet_, sh::kHemicubeFramesBinding, &framesInfo);
    write(2, geometrySet_, sh::kHemicubeSetupsBinding, &setupsInfo);
    write(3, reduceSet_, sh::kHemicubeAtlasBinding, nullptr);
    writes[3].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE;
    writes[3].pImageInfo = &atlasInfo;
    write(4, reduceSet_, sh::kHemicubeDeltaBinding, &deltaInfo);
    write(5, reduceSet_, sh::kHemicubeRowsBinding, &rowsInfo);
    write(6, geometrySet_, sh::kHemicubeDrawsBinding, &drawsInfo);
    write(7, geometrySet_, sh::kHemicubeSeenBinding, &seenInfo);
    write(8, geometrySet_, sh::kHemicubeCoverageBinding, &coverageInfo);
    write(9, geometrySet_, sh::kHemicubeCellDeltaBinding, &deltaInfo);
    vkUpdateDescriptorSets(device, 10, writes, 0, nullptr);

    setupLayout_ = makePipelineLayout(device, VK_SHADER_STAGE_COMPUTE_BIT, sizeof(sh::HemicubeSetupPush), &geometrySetLayout);
    setupPipeline_ = makeComputePipeline(device, setupLayout_, spirv_hemicube_setup_comp);
    compactPipeline_ = makeComputePipeline(device, setupLayout_, spirv_hemicube_compact_comp);
    rasterLayout_ = makePipelineLayout(device, kRasterStages, sizeof(sh::HemicubeRasterPush), &geometrySetLayout);
    rasterPipeline_ = makeRasterPipeline(device, renderPass_, rasterLayout_);
    reduceLayout_ = makePipelineLayout(device, VK_SHADER_STAGE_COMPUTE_BIT, sizeof(sh::HemicubeReducePush), &reduceSetLayout);
    reducePipeline_ = makeComputePipeline(device, reduceLayout_, spirv_hemicube_reduce_comp);
}

void HemicubeGpu::recordBatch(VkCommandBuffer cmd, uint32_t firstPatch, uint32_t count, const vk::Buffer* matrix) {
    const VkDeviceSize rowBytes = VkDeviceSize(count) * mesh_.size() * sizeof(uint32_t);

    // Frames of this batch's hemicubes: exactly HemicubeCpu::computeRow's. The previous
    // submission has completed (its fence was waited on), so the host may overwrite them.
    auto* frames = static_cast<sh::HemicubeFrame*>(frames_.mapped());
    for (uint32_t h = 0; h < count; ++h) {
        const uint32_t self = firstPatch + h;
        const Patch& sender = mesh_.patches[self];
        const glm::vec3 z = sender.normal;
        const glm::vec3 x = sh::hemicubeTangent(z, sh::hemicubeRotation(self));
        const glm::vec3 y = glm::cross(z, x);
        const glm::vec3 eye = sender.centre + z * eyeOffset_;
        frames[h] = {glm::vec4(eye, 1.0f), glm::vec4(x, 0.0f), glm::vec4(y, 0.0f), glm::vec4(z, 0.0f),
                     glm::uvec4(self, 0, 0, 0)};
    }

    recordPasses(cmd, count, false, true);
    const VkBufferCopy copy{0, matrix ? VkDeviceSize(firstPatch) * mesh_.size() * sizeof(uint32_t) : 0, rowBytes};
    vkCmdCopyBuffer(cmd, rows_.handle(), matrix ? matrix->handle() : readback_.handle(), 1, &copy);
    if (channels_ == 3 && !matrix) {  // each channel's specular parts, and the luminance ones they replace
        vkCmdCopyBuffer(cmd, through_.handle(), throughReadback_.handle(), 1, &copy);
        const VkBufferCopy channels{0, 0, 3 * rowBytes};
        vkCmdCopyBuffer(cmd, channelThrough_.handle(), channelReadback_.handle(), 1, &channels);
        for (VkBuffer b : {throughReadback_.handle(), channelReadback_.handle()})
            vk::bufferBarrier(cmd, b, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                              VK_PIPELINE_STAGE_HOST_BIT, VK_ACCESS_HOST_READ_BIT);
    }
    recordBackViewCopy(cmd, count);
    if (visibility_) {  // the raster pass's list lengths (the pass's last barrier covers them)
        const VkBufferCopy argsCopy{0, 0, visibility_->rasterArgs().size()};
        vkCmdCopyBuffer(cmd, visibility_->rasterArgs().handle(), drawsReadback_.handle(), 1, &argsCopy);
    } else {
        vk::bufferBarrier(cmd, draws_.handle(), VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT, VK_ACCESS_INDIRECT_COMMAND_READ_BIT,
                      VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT);
        const VkBufferCopy drawsCopy{0, 0, VkDeviceSize(count) * sh::kHemicubeFaces * sizeof(VkDrawIndexedIndirectCommand)};
        vkCmdCopyBuffer(cmd, draws_.handle(), drawsReadback_.handle(), 1, &drawsCopy);
    }
    vk::bufferBarrier(cmd, drawsReadback_.handle(), VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                  VK_PIPELINE_STAGE_HOST_BIT, VK_ACCESS_HOST_READ_BIT);
    if (matrix)
        vk::bufferBarrier(cmd, matrix->handle(), VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                      VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT);
    else
        vk::bufferBarrier(cmd, readback_.handle(), VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                      VK_PIPELINE_STAGE_HOST_BIT, VK_ACCESS_HOST_READ_BIT);
}

void HemicubeGpu::recordBackViewCopy(VkCommandBuffer cmd, uint32_t count) {
    // After recordPasses' last barrier (rows_: shader writes before transfer reads).
    const VkBufferCopy copy{VkDeviceSize(count) * mesh_.size() * sizeof(uint32_t), 0,
                            VkDeviceSize(count) * sh::kHemicubeRowTail * sizeof(uint32_t)};
    vkCmdCopyBuffer(cmd, rows_.handle(), backReadback_.handle(), 1, &copy);
    vk::bufferBarrier(cmd, backReadback_.handle(), VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                      VK_PIPELINE_STAGE_HOST_BIT, VK_ACCESS_HOST_READ_BIT);
}

void HemicubeGpu::recordCoveredPasses(VkCommandBuffer cmd, uint32_t count) {
    vk::bufferBarrier(cmd, coverage_.handle(), VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                      VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_READ_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
                      VK_ACCESS_TRANSFER_WRITE_BIT);
    vkCmdFillBuffer(cmd, coverage_.handle(), 0, VK_WHOLE_SIZE, 0);
    vk::bufferBarrier(cmd, coverage_.handle(), VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                      VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
    recordPasses(cmd, count, true, true);
    vk::bufferBarrier(cmd, coverage_.handle(), VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                      VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT);
}

void HemicubeGpu::recordPasses(VkCommandBuffer cmd, uint32_t count, bool coverage, bool timed,
                               const vk::Buffer* indirect) {
    auto dispatch = [&](uint32_t which, uint32_t x, uint32_t y) {
        if (indirect) vkCmdDispatchIndirect(cmd, indirect->handle(), VkDeviceSize(which) * 16);
        else vkCmdDispatch(cmd, x, y, 1);
    };
    const uint32_t n = settings_.resolution;
    const uint32_t patchCount = uint32_t(mesh_.size());
    const VkDeviceSize rowBytes = VkDeviceSize(count) * patchCount * sizeof(uint32_t);
    const uint32_t polygonCount = polygonCount_;
    const float cell = 2.0f / float(n);  // as hemicubeCellCentre computes it
    // The previous batch drew from the setups and draws and reduced into and copied out of the rows.
    vk::bufferBarrier(cmd, setups_.handle(), VK_PIPELINE_STAGE_VERTEX_SHADER_BIT | VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT,
                  VK_ACCESS_SHADER_READ_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT);
    vk::bufferBarrier(cmd, draws_.handle(), VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT, VK_ACCESS_INDIRECT_COMMAND_READ_BIT,
                  VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT);
    vk::bufferBarrier(cmd, seen_.handle(), VK_PIPELINE_STAGE_VERTEX_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT,
                  VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT);
    vk::bufferBarrier(cmd, rows_.handle(), VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                  VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_READ_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
                  VK_ACCESS_TRANSFER_WRITE_BIT);
    vkCmdFillBuffer(cmd, rows_.handle(), 0, rowBytes + VkDeviceSize(count) * sh::kHemicubeRowTail * sizeof(uint32_t),
                    0);  // and the tail: back-face views, the specular pass's sums
    if (through_.handle()) {
        vk::bufferBarrier(cmd, through_.handle(), VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                          VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_READ_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
                          VK_ACCESS_TRANSFER_WRITE_BIT);
        vkCmdFillBuffer(cmd, through_.handle(), 0, std::max<VkDeviceSize>(rowBytes, 4), 0);
    }
    if (channelThrough_.handle()) {
        vk::bufferBarrier(cmd, channelThrough_.handle(),
                          VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                          VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_READ_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
                          VK_ACCESS_TRANSFER_WRITE_BIT);
        vkCmdFillBuffer(cmd, channelThrough_.handle(), 0, std::max<VkDeviceSize>(3 * rowBytes, 4), 0);
    }
    if (visibility_) {  // the compute rasterizer: its own setup, raster and reduction passes
        visibility_->record(cmd, count, coverage, nearPlane_, planeEpsilon_, indirect, timed ? &timer_ : nullptr);
        return;
    }

    // Setup: one invocation per (patch, hemicube), all five faces; then one per (hemicube, face)
    // lists the patches the face sees, in patch order.
    if (timed) timer_.reset(cmd);
    uint32_t scope = timed ? timer_.begin(cmd, "setup") : 0;
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, setupPipeline_);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, setupLayout_, 0, 1, &geometrySet_, 0, nullptr);
    const sh::HemicubeSetupPush setupPush{polygonCount, count, nearPlane_, cell, 0, planeEpsilon_};
    vkCmdPushConstants(cmd, setupLayout_, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(setupPush), &setupPush);
    dispatch(sh::kHemicubeIndirectSetup, (polygonCount + sh::kHemicubeSetupGroupSize - 1) / sh::kHemicubeSetupGroupSize, count);
    vk::bufferBarrier(cmd, seen_.handle(), VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                  VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, compactPipeline_);
    dispatch(sh::kHemicubeIndirectCompact, (count * sh::kHemicubeFaces + sh::kHemicubeCompactGroupSize - 1) / sh::kHemicubeCompactGroupSize, 1);
    if (timed) timer_.end(cmd, scope);
    vk::bufferBarrier(cmd, setups_.handle(), VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                  VK_PIPELINE_STAGE_VERTEX_SHADER_BIT | VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT);
    vk::bufferBarrier(cmd, draws_.handle(), VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                  VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT, VK_ACCESS_INDIRECT_COMMAND_READ_BIT);
    vk::bufferBarrier(cmd, seen_.handle(), VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                  VK_PIPELINE_STAGE_VERTEX_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT);
    if (timed) scope = timer_.begin(cmd, "raster");

    // Raster: every face of every hemicube of the batch into its own atlas viewport, one quad per
    // patch it sees (the setup pass's count).
    VkClearValue clears[2];
    clears[0].color.uint32[0] = sh::kHemicubeNoPatch;
    clears[0].color.uint32[1] = clears[0].color.uint32[2] = clears[0].color.uint32[3] = 0;
    clears[1].depthStencil = {0.0f, 0};  // inverse depth 0: nothing
    VkRenderPassBeginInfo begin{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
    begin.renderPass = renderPass_;
    begin.framebuffer = framebuffer_;
    begin.renderArea = {{0, 0}, {count * n, 3 * n}};
    begin.clearValueCount = 2;
    begin.pClearValues = clears;
    vkCmdBeginRenderPass(cmd, &begin, VK_SUBPASS_CONTENTS_INLINE);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, rasterPipeline_);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, rasterLayout_, 0, 1, &geometrySet_, 0, nullptr);
    vkCmdBindIndexBuffer(cmd, indices_.handle(), 0, VK_INDEX_TYPE_UINT32);
    sh::HemicubeRasterPush push{};
    push.cell = cell;
    push.depthScale = depthScale_;
    push.coverage = coverage ? 1u : 0u;
    push.resolution = n;
    for (uint32_t h = 0; h < count; ++h) {
        for (uint32_t face = 0; face < sh::kHemicubeFaces; ++face) {
            const bool top = face == sh::kHemicubeTopFace;
            const uint32_t row0 = top ? 0 : n + (face - 1) * (n / 2);
            const uint32_t rows = top ? n : n / 2;
            const VkViewport viewport{float(h * n), float(row0), float(n), float(rows), 0.0f, 1.0f};
            const VkRect2D scissor{{int32_t(h * n), int32_t(row0)}, {n, rows}};
            vkCmdSetViewport(cmd, 0, 1, &viewport);
            vkCmdSetScissor(cmd, 0, 1, &scissor);
            push.face = face;
            push.setupBase = (h * sh::kHemicubeFaces + face) * polygonCount;
            push.originX = h * n;
            push.originY = row0;
            push.coverageBase = h * patchCount;
            vkCmdPushConstants(cmd, rasterLayout_, kRasterStages, 0, sizeof(push), &push);
            vkCmdDrawIndexedIndirect(cmd, draws_.handle(),
                                     VkDeviceSize(h * sh::kHemicubeFaces + face) * sizeof(VkDrawIndexedIndirectCommand), 1,
                                     sizeof(VkDrawIndexedIndirectCommand));
        }
    }
    vkCmdEndRenderPass(cmd);
    if (timed) timer_.end(cmd, scope);

    // Reduction into the rows, then the copy to the host.
    vk::bufferBarrier(cmd, rows_.handle(), VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                  VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
    if (timed) scope = timer_.begin(cmd, "reduce");
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, reducePipeline_);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, reduceLayout_, 0, 1, &reduceSet_, 0, nullptr);
    sh::HemicubeReducePush reduce{};
    reduce.resolution = n;
    reduce.patchCount = patchCount;
    reduce.hemicubes = count;
    reduce.runsPerRow = (n + sh::kHemicubeReduceRun - 1) / sh::kHemicubeReduceRun;
    vkCmdPushConstants(cmd, reduceLayout_, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(reduce), &reduce);
    const uint64_t slots = 3ull * n * reduce.runsPerRow;
    dispatch(sh::kHemicubeIndirectReduce, uint32_t((slots + sh::kHemicubeReduceGroupSize - 1) / sh::kHemicubeReduceGroupSize), count);
    if (timed) timer_.end(cmd, scope);

    vk::bufferBarrier(cmd, rows_.handle(), VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                  VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT);
}

void HemicubeGpu::formFactorRows(uint32_t firstPatch, uint32_t count, std::span<float> rows) {
    const size_t patches = mesh_.size();
    if (uint64_t(firstPatch) + count > patches)
        throw Error(strf("hemicube (GPU): rows %u..%u are out of range (%zu patches)", firstPatch,
                         firstPatch + count, patches));
    if (rows.size() != size_t(count) * patches)
        throw Error(strf("hemicube (GPU): %zu floats for %u rows of %zu", rows.size(), count, patches));
    formFactorBatches(firstPatch, count, nullptr, rows.data());
}

void HemicubeGpu::formFactorBatches(uint32_t firstPatch, uint32_t count, const vk::Buffer* matrix, float* rows,
                                    float* channelMatrix) {
    const size_t patches = mesh_.size();
    const double unit = rowUnit();
    auto lastReport = std::chrono::steady_clock::now();
    for (uint32_t done = 0; done < count;) {
        if (std::chrono::steady_clock::now() - lastReport > std::chrono::seconds(2)) {
            log::info(strf("form factors (GPU): %u of %u hemicubes", done, count));
            lastReport = std::chrono::steady_clock::now();
        }
        const uint32_t batch = std::min(batch_, count - done);
        context_.submitAndWait("hemicube form factors",
                               [&](VkCommandBuffer cmd) { recordBatch(cmd, firstPatch + done, batch, matrix); });
        ++submissions_;
        addStageTimes();
        if (visibility_) {
            const auto* args = static_cast<const uint32_t*>(drawsReadback_.mapped());
            stageTimes_.boxesRasterized += uint64_t(args[sh::kHemicubeSmallArgs + 3]) + args[sh::kHemicubeLargeArgs + 3];
        } else {
            const auto* draws = static_cast<const VkDrawIndexedIndirectCommand*>(drawsReadback_.mapped());
            for (uint32_t d = 0; d < batch * sh::kHemicubeFaces; ++d)
                stageTimes_.trianglesDrawn += uint64_t(draws[d].indexCount / 3) * draws[d].instanceCount;
        }
        if (!matrix) {
            const uint32_t* fixed = static_cast<const uint32_t*>(readback_.mapped());
            float* out = rows + size_t(done) * patches;
            for (size_t k = 0; k < size_t(batch) * patches; ++k) out[k] = float(double(fixed[k]) * unit);
        }
        if (channelMatrix && channels_ == 3) {
            // Channel c's entry: the row's own cells (the row less its luminance deposits, exact
            // in fixed point) plus that channel's deposits.
            const uint32_t* fixed = static_cast<const uint32_t*>(readback_.mapped());
            const uint32_t* through = static_cast<const uint32_t*>(throughReadback_.mapped());
            const uint32_t* channel = static_cast<const uint32_t*>(channelReadback_.mapped());
            for (uint32_t h = 0; h < batch; ++h) {
                const size_t row = size_t(firstPatch) + done + h;
                for (size_t j = 0; j < patches; ++j) {
                    const uint32_t own = fixed[h * patches + j] - through[h * patches + j];
                    for (size_t c = 0; c < 3; ++c)
                        channelMatrix[(c * patches + row) * patches + j] =
                            float(double(own + channel[(c * batch + h) * patches + j]) * unit);
                }
            }
        }
        for (uint32_t h = 0; h < batch; ++h) readTail(h, batch, firstPatch + done + h);
        done += batch;
    }
}

void HemicubeGpu::writeFrames(std::span<const HemicubeView> views) {
    // Each frame exactly as HemicubeCpu::computeRow makes it from the view. The previous
    // submission has completed, so the host may overwrite them.
    auto* frames = static_cast<sh::HemicubeFrame*>(frames_.mapped());
    for (size_t h = 0; h < views.size(); ++h) {
        const HemicubeView& view = views[h];
        const glm::vec3 z = view.normal;
        const glm::vec3 x = sh::hemicubeTangent(z, sh::hemicubeRotation(view.rotationSeed));
        const glm::vec3 y = glm::cross(z, x);
        const glm::vec3 eye = view.centre + z * eyeOffset_;
        frames[h] = {glm::vec4(eye, 1.0f), glm::vec4(x, 0.0f), glm::vec4(y, 0.0f), glm::vec4(z, 0.0f),
                     glm::uvec4(view.skipFirst, 0, view.skipCount, view.rotationSeed)};
    }
}

void HemicubeGpu::formFactorRow(const HemicubeView& view, std::span<float> row, std::span<float> unoccluded) {
    formFactorRows(std::span(&view, 1), row, unoccluded);
}

void HemicubeGpu::formFactorRows(std::span<const HemicubeView> views, std::span<float> rows, std::span<float> unoccluded) {
    formFactorRows(views, rows, unoccluded, {}, {});
}

void HemicubeGpu::formFactorRows(std::span<const HemicubeView> views, std::span<float> rows, std::span<float> unoccluded,
                                 std::span<float> through, std::span<float> throughChannels) {
    const size_t n = mesh_.size();
    if (rows.size() != views.size() * n || unoccluded.size() != views.size() * n)
        throw Error(strf("hemicube (GPU): %zu views need %zu row and coverage entries, got %zu and %zu", views.size(),
                         views.size() * n, rows.size(), unoccluded.size()));
    const bool wantThrough = !through.empty() && specular_, wantChannels = !throughChannels.empty() && channels_ == 3;
    if ((!through.empty() && through.size() != views.size() * n) ||
        (!throughChannels.empty() && throughChannels.size() != 3 * views.size() * n))
        throw Error(strf("hemicube (GPU): %zu views need %zu and %zu specular entries, got %zu and %zu", views.size(),
                         views.size() * n, 3 * views.size() * n, through.size(), throughChannels.size()));
    if (wantThrough && !throughReadback_.handle())
        throughReadback_ = vk::Buffer::hostVisible(context_, through_.size(), VK_BUFFER_USAGE_TRANSFER_DST_BIT);
    std::fill(through.begin(), through.end(), 0.0f);
    std::fill(throughChannels.begin(), throughChannels.end(), 0.0f);
    if (!visibility_ && !context_.report().fragmentStoresAndAtomics)
        throw Error("hemicube visibility on " + context_.report().name + " needs fragmentStoresAndAtomics; use --device cpu");
    if (!coverageReadback_.handle())
        coverageReadback_ = vk::Buffer::hostVisible(context_, coverage_.size(), VK_BUFFER_USAGE_TRANSFER_DST_BIT);
    const double unit = rowUnit();
    for (size_t done = 0; done < views.size();) {
        const uint32_t count = uint32_t(std::min<size_t>(batch_, views.size() - done));
        writeFrames(views.subspan(done, count));
        const VkDeviceSize bytes = VkDeviceSize(count) * n * sizeof(uint32_t);
        context_.submitAndWait("hemicubes from views", [&](VkCommandBuffer cmd) {
            recordCoveredPasses(cmd, count);
            const VkBufferCopy copy{0, 0, std::max<VkDeviceSize>(bytes, 4)};
            vkCmdCopyBuffer(cmd, rows_.handle(), readback_.handle(), 1, &copy);
            vkCmdCopyBuffer(cmd, coverage_.handle(), coverageReadback_.handle(), 1, &copy);
            if (wantThrough) {
                vkCmdCopyBuffer(cmd, through_.handle(), throughReadback_.handle(), 1, &copy);
                vk::bufferBarrier(cmd, throughReadback_.handle(), VK_PIPELINE_STAGE_TRANSFER_BIT,
                                  VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_HOST_BIT, VK_ACCESS_HOST_READ_BIT);
            }
            if (wantChannels) {
                const VkBufferCopy channels{0, 0, std::max<VkDeviceSize>(3 * bytes, 4)};
                vkCmdCopyBuffer(cmd, channelThrough_.handle(), channelReadback_.handle(), 1, &channels);
                vk::bufferBarrier(cmd, channelReadback_.handle(), VK_PIPELINE_STAGE_TRANSFER_BIT,
                                  VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_HOST_BIT, VK_ACCESS_HOST_READ_BIT);
            }
            vk::bufferBarrier(cmd, readback_.handle(), VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                          VK_PIPELINE_STAGE_HOST_BIT, VK_ACCESS_HOST_READ_BIT);
            vk::bufferBarrier(cmd, coverageReadback_.handle(), VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                          VK_PIPELINE_STAGE_HOST_BIT, VK_ACCESS_HOST_READ_BIT);
        });
        ++submissions_;
        addStageTimes();
        const uint32_t* fixedRow = static_cast<const uint32_t*>(readback_.mapped());
        const uint32_t* fixedCoverage = static_cast<const uint32_t*>(coverageReadback_.mapped());
        float* outRow = rows.data() + done * n;
        float* outCoverage = unoccluded.data() + done * n;
        for (size_t j = 0; j < size_t(count) * n; ++j) {
            outRow[j] = float(double(fixedRow[j]) * unit);
            outCoverage[j] = float(double(fixedCoverage[j]) * unit);
        }
        if (wantThrough) {
            const uint32_t* fixed = static_cast<const uint32_t*>(throughReadback_.mapped());
            for (size_t j = 0; j < size_t(count) * n; ++j) through[done * n + j] = float(double(fixed[j]) * unit);
        }
        if (wantChannels) {  // batch plane c, view h -> view h's channel c
            const uint32_t* fixed = static_cast<const uint32_t*>(channelReadback_.mapped());
            for (uint32_t h = 0; h < count; ++h)
                for (size_t c = 0; c < 3; ++c)
                    for (size_t j = 0; j < n; ++j)
                        throughChannels[((done + h) * 3 + c) * n + j] = float(double(fixed[(c * count + h) * n + j]) * unit);
        }
        done += count;
    }
}

vk::Buffer HemicubeGpu::formFactorMatrixOnDevice(std::vector<double>* rowSums) {
    const uint32_t n = uint32_t(mesh_.size());
    vk::Buffer matrix = vk::deviceBuffer(context_, std::max<VkDeviceSize>(16, VkDeviceSize(n) * n * sizeof(uint32_t)));
    formFactorBatches(0, n, &matrix, nullptr);
    if (rowSums) {
        auto sums = vk::deviceBuffer(context_, std::max<VkDeviceSize>(16, VkDeviceSize(n) * sizeof(uint32_t)));
        vk::ComputeKernel kernel(context_, spirv_matrix_row_sums_comp, 2, sizeof(sh::JacobiPush), 1);
        const VkDescriptorSet set = kernel.makeSet({&matrix, &sums});
        context_.submitAndWait("form factor row sums", [&](VkCommandBuffer cmd) {
            const sh::JacobiPush push{n, 0, 0, 0};
            kernel.dispatch(cmd, set, &push, (n + sh::kJacobiWorkgroupSize - 1) / sh::kJacobiWorkgroupSize);
            vk::computeBarrier(cmd);
        });
        std::vector<uint32_t> fixed(n);
        if (n) vk::readBack(context_, sums, fixed.data(), fixed.size() * sizeof(uint32_t));
        rowSums->resize(n);
        for (uint32_t i = 0; i < n; ++i) (*rowSums)[i] = double(fixed[i]) * rowUnit();
    }
    return matrix;
}

HemicubeGpu::~HemicubeGpu() = default;

void HemicubeGpu::addStageTimes() {
    for (const vk::GpuTimer::Scope& scope : timer_.read()) {
        if (scope.name == "setup") stageTimes_.setupMs += scope.milliseconds;
        else if (scope.name == "raster") stageTimes_.rasterMs += scope.milliseconds;
        else if (scope.name == "specular") stageTimes_.specularMs += scope.milliseconds;
        else if (scope.name == "reduce") stageTimes_.reduceMs += scope.milliseconds;
    }
}

void HemicubeGpu::readTail(uint32_t h, uint32_t count, uint32_t patch) {
    const double unit = rowUnit();
    const uint32_t* tail = static_cast<const uint32_t*>(backReadback_.mapped());
    backView_[patch] = double(tail[h]) * unit;
    if (specularView_.empty()) return;
    // The continued cells that keep nothing of their own are a surface but for what left the
    // scene; the row already counts every deposit their rays made (HemicubeCpu's surfaceView).
    const double continued = double(tail[count + h]) * unit, escaped = double(tail[2 * count + h]) * unit,
                 deposited = double(tail[3 * count + h]) * unit;
    specularView_[patch] = continued - escaped - deposited;
    specularSky_[patch] = escaped;
}

uint64_t HemicubeGpu::specularBytes() const {
    if (!visibility_ || !visibility_->specular()) return 0;
    return visibility_->specular()->bytes() + through_.size() + (throughCache_.handle() ? throughCache_.size() : 0);
}

uint64_t HemicubeGpu::specularRays() const {
    return visibility_ && visibility_->specular() ? visibility_->specular()->rays() : 0;
}

bool HemicubeGpu::int64Atomics() const { return visibility_ && visibility_->int64Atomics(); }

std::vector<float> HemicubeGpu::formFactorMatrix() {
    std::vector<float> matrix(mesh_.size() * mesh_.size());
    formFactorRows(0, uint32_t(mesh_.size()), matrix);
    return matrix;
}

std::vector<float> HemicubeGpu::formFactorMatrix(uint32_t channels) {
    if (channels == 1) return formFactorMatrix();
    if (channels != channels_)
        throw Error(strf("hemicube (GPU): %u channels of rows asked for, the paths give %u", channels, channels_));
    const size_t n = mesh_.size();
    std::vector<float> matrix(3 * n * n);
    // The luminance rows land in channel 0's block first; its own rows then replace them.
    formFactorBatches(0, uint32_t(n), nullptr, matrix.data(), matrix.data());
    return matrix;
}

}  // namespace luz
