// The GPU hemicube's specular pass: the extended form factors' device twin.
#include "radiosity/form_factors/gpu/hemicube_specular_gpu.h"

#include <algorithm>
#include <vector>

#include "core/error.h"
#include "core/strings.h"
#include "raytrace/accel/accel.h"
#include "shared/hemicube_specular_gpu.h"
#include "spirv/hemicube_specular_comp.h"
#include "vk/context.h"
#include "vk/timer.h"

namespace luz {

namespace sh = luz::shared;

namespace {

template <class T>
vk::Buffer upload(vk::Context& context, const std::vector<T>& data) {
    return vk::deviceBufferWith(context, data.empty() ? nullptr : data.data(), data.size() * sizeof(T));
}

}  // namespace

bool deviceSpecularSupports(const Scene& scene, const SpecularPathOptions& options, std::string* why) {
    std::string reason;
    static_assert(sh::kSpecularMaxDepth >= kMaxSpecularDepth, "the device follows every depth the paths take");
    if (options.maxDepth > sh::kSpecularMaxDepth) reason = "--max-depth is above the device's limit";
    else if (options.blockCells > sh::kSpecularMaxBlock) reason = "its cell blocks are above 8 cells a side";
    // Rows that can sum past 2 take fewer fraction bits (HemicubeGpu, rowFixedBits): the bound is
    // at most --max-depth + 2 = 66, far within the 16 bits of room.
    if (!reason.empty() && why) *why = reason;
    return reason.empty();
}

bool deviceSpecularSupports(const SpecularPaths& paths, std::string* why) {
    return deviceSpecularSupports(paths.scene(), paths.options(), why);
}

HemicubeSpecularGpu::HemicubeSpecularGpu(vk::Context& context, const SpecularPaths& paths, const Buffers& buffers,
                                         uint32_t patchCount, uint32_t resolution, uint32_t batch)
    : context_(context), paths_(paths), patchCount_(patchCount), resolution_(resolution), batch_(batch) {
    std::string why;
    if (!deviceSpecularSupports(paths, &why))
        throw Error("extended form factors on the device: " + why + "; solve the radiosity on the CPU (--device cpu)");
    const TriangleSoup& soup = paths.caster().soup();
    const Bvh& bvh = paths.caster().bvh();
    const std::span<const uint32_t> owner = paths.trianglePatches();
    const size_t triangles = owner.size();
    std::vector<glm::vec4> corners(soup.corners.size());
    for (size_t i = 0; i < corners.size(); ++i) corners[i] = glm::vec4(soup.corners[i], 0.0f);
    std::vector<glm::uvec2> tri(triangles);
    for (size_t t = 0; t < triangles; ++t) tri[t] = {owner[t], soup.flag(uint32_t(t)) & kFrontOnly ? 1u : 0u};
    static_assert(kFrontOnly == sh::kSpecularFrontOnly, "the soup's front-only flag is the shader's");
    std::vector<sh::SpecularPatchGpu> table(patchCount);
    for (uint32_t p = 0; p < patchCount; ++p) {
        const Material& m = paths.scene().materials.at(paths.mesh().patches[p].material);
        table[p] = {glm::vec4(m.metalReflectance, m.dielectricWeight), glm::vec4(m.transmissionTint, m.ior),
                    glm::uvec4(paths.specular(p) ? 1u : 0u, paths.keepsOwnCells(p) ? 1u : 0u, 0u, 0u)};
    }
    // The shading normals in the ray pass's layout: a first index per triangle, three per smooth one.
    const ShadingNormalTable& shading = paths.shadingNormals();
    std::vector<uint32_t> first(triangles, sh::kSpecularFlat);
    if (!shading.triangleFirst.empty()) std::copy(shading.triangleFirst.begin(), shading.triangleFirst.end(), first.begin());
    static_assert(ShadingNormalTable::kFlat == sh::kSpecularFlat, "the flat marker is the shader's");
    std::vector<glm::vec4> normals(shading.normals.size());
    for (size_t i = 0; i < normals.size(); ++i) normals[i] = glm::vec4(shading.normals[i], 0.0f);

    corners_ = upload(context, corners);
    triangles_ = upload(context, tri);
    nodes_ = upload(context, bvh.nodes);
    indices_ = upload(context, bvh.triangleIndices);
    patches_ = upload(context, table);
    shading_ = upload(context, first);
    normals_ = upload(context, normals);
    rays_ = vk::deviceBuffer(context, VkDeviceSize(batch) * sizeof(uint32_t));
    nodeCount_ = uint32_t(bvh.nodes.size());
    // The stack this depth needs (a branch pending per level, plus the one being followed).
    const uint32_t stack[] = {paths.options().maxDepth + 2};
    kernel_ = std::make_unique<vk::ComputeKernel>(context, spirv_hemicube_specular_comp, sh::kSpecularBindings,
                                                  uint32_t(sizeof(sh::HemicubeSpecularPush)), 1, 0, stack);
    static_assert(sh::kSpecularSpecStack == 0, "specialization[0] is the stack's size");
    static_assert(sh::kSpecularVisibilityBinding == 0 && sh::kSpecularPolygonsBinding == 1 &&
                      sh::kSpecularFramesBinding == 2 && sh::kSpecularDeltaBinding == 3 && sh::kSpecularRowsBinding == 4 &&
                      sh::kSpecularCornersBinding == 5 && sh::kSpecularTrianglesBinding == 6 &&
                      sh::kSpecularNodesBinding == 7 && sh::kSpecularIndicesBinding == 8 &&
                      sh::kSpecularPatchesBinding == 9 && sh::kSpecularShadingBinding == 10 &&
                      sh::kSpecularNormalsBinding == 11 && sh::kSpecularRaysBinding == 12 &&
                      sh::kSpecularThroughBinding == 13 && sh::kSpecularChannelsBinding == 14,
                  "makeSet lists the bindings in order");
    set_ = kernel_->makeSet({buffers.visibility, buffers.polygons, buffers.frames, buffers.cellDelta, buffers.rows,
                             &corners_, &triangles_, &nodes_, &indices_, &patches_, &shading_, &normals_, &rays_,
                             buffers.through, buffers.channels});
}

HemicubeSpecularGpu::~HemicubeSpecularGpu() = default;

void HemicubeSpecularGpu::record(VkCommandBuffer cmd, uint32_t count, vk::GpuTimer* timer) const {
    const SpecularPathOptions& options = paths_.options();
    const uint32_t n = resolution_, block = std::max(1u, options.blockCells);
    const uint32_t across = (n + block - 1) / block, sideRows = (n / 2 + block - 1) / block;
    const uint32_t blocks = across * across + 4 * across * sideRows;
    const sh::HemicubeSpecularPush push{n,
                                        patchCount_,
                                        count,
                                        block,
                                        options.maxDepth,
                                        options.minWeight,
                                        paths_.offsetScale(),
                                        nodeCount_,
                                        paths_.chromatic() ? 3u : 1u,
                                        0,
                                        0,
                                        0};
    const uint32_t scope = timer ? timer->begin(cmd, "specular") : 0;
    kernel_->dispatch(cmd, set_, &push, (blocks + sh::kSpecularGroupSize - 1) / sh::kSpecularGroupSize, count);
    if (timer) timer->end(cmd, scope);
}

uint64_t HemicubeSpecularGpu::bytes() const {
    uint64_t sum = 0;
    for (const vk::Buffer* b : {&corners_, &triangles_, &nodes_, &indices_, &patches_, &shading_, &normals_, &rays_})
        sum += b->size();
    return sum;
}

uint64_t HemicubeSpecularGpu::rays() const {
    std::vector<uint32_t> perSlot(batch_);
    vk::readBack(context_, rays_, perSlot.data(), perSlot.size() * sizeof(uint32_t));
    uint64_t sum = 0;
    for (uint32_t r : perSlot) sum += r;
    return sum;
}

}  // namespace luz
