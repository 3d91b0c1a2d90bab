// The GPU Whitted tracer: scene and accelerator upload, banded dispatches, counters summed on the host.
#include "raytrace/whitted_gpu.h"

#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <cmath>

#include "core/cpu_time.h"
#include "core/error.h"
#include "core/strings.h"
#include "render/raster/visibility.h"
#include "shared/whitted_gpu.h"
#include "spirv/whitted_bvh_comp.h"
#include "spirv/whitted_bvh_direct_comp.h"
#include "spirv/whitted_grid_comp.h"
#include "spirv/whitted_grid_direct_comp.h"
#include "spirv/whitted_none_comp.h"
#include "spirv/whitted_none_direct_comp.h"
#include "vk/context.h"
#include "vk/timer.h"

namespace luz {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

static_assert(sizeof(BvhNode) == 32 && sizeof(ObjectBox) == 32, "whitted.comp reads both as its Box");
static_assert(shared::kWhittedFrontOnly == kFrontOnly, "one triangle flag for both tracers");

// With --direct pixel, the build that holds its direct light code; without, the one that has none
// (shaders/whitted.comp's LUZ_DIRECT_PIXEL: lavapipe's pipeline build cost grows with the SPIR-V).
std::span<const uint32_t> shaderFor(Accel accel, bool directPixel) {
    using Spirv = std::span<const uint32_t>;
    switch (accel) {
        case Accel::bvh: return directPixel ? Spirv(spirv_whitted_bvh_direct_comp) : Spirv(spirv_whitted_bvh_comp);
        case Accel::grid: return directPixel ? Spirv(spirv_whitted_grid_direct_comp) : Spirv(spirv_whitted_grid_comp);
        case Accel::none: break;
    }
    return directPixel ? Spirv(spirv_whitted_none_direct_comp) : Spirv(spirv_whitted_none_comp);
}

const TraceOptions& checked(const vk::Context& context, const TraceOptions& options) {
    if (options.maxDepth > shared::kWhittedMaxDepth)
        throw Error(strf("GPU ray pass: --max-depth %u exceeds the %u the shader's fixed stack supports (use "
                         "--device cpu for deeper trees)",
                         options.maxDepth, shared::kWhittedMaxDepth));
    if (!context.report().float64)
        throw Error("GPU ray pass: " + context.report().name +
                    " lacks shaderFloat64 (the watertight test's edge fallback and Fresnel run in double)");
    return options;
}

// The shader's optional parts this scene and these options can reach (shared/whitted_gpu.h): each
// is on whenever the shader's runtime test could pass, so switching the rest off changes no pixel,
// only what lavapipe compiles (and the registers the walk holds).
std::array<uint32_t, shared::kWhittedSpecCount> specialization(const TraceScene& scene, const TraceOptions& options) {
    const auto any = [&](auto&& test) {
        for (uint32_t t = 0; t < scene.size(); ++t)
            if (test(t)) return true;
        return false;
    };
    std::array<uint32_t, shared::kWhittedSpecCount> on{};
    on[shared::kWhittedSpecLights] = !scene.lights.empty();
    on[shared::kWhittedSpecEmitters] =
        options.directPixel && any([&](uint32_t t) { return scene.materials[scene.triangleMaterial[t]].emits(); });
    on[shared::kWhittedSpecSky] = options.directPixel && options.sky != glm::vec3(0.0f);
    on[shared::kWhittedSpecTextures] =
        !scene.triangleTexture.empty() &&
        any([&](uint32_t t) { return scene.triangleTexture[t] != TraceScene::kUntextured; });
    return on;
}

template <typename T>
vk::Buffer upload(vk::Context& context, const std::vector<T>& data) {
    return vk::deviceBufferWith(context, data.empty() ? nullptr : data.data(), data.size() * sizeof(T));
}

}  // namespace

uint32_t gpuTracerMaxDepth() { return shared::kWhittedMaxDepth; }

GpuWhittedTracer::GpuWhittedTracer(vk::Context& context, const TraceScene& scene, const TraceOptions& options)
    : context_(context),
      options_(checked(context, options)),
      scene_(scene),
      triangleCount_(scene.size()),
      caster_(scene.triangles, options.accel, scene.triangleObject),
      kernel_(context, shaderFor(options.accel, options.directPixel), shared::kWhittedBindingCount,
              sizeof(shared::WhittedPush), 4, 0, specialization(scene, options)) {
    buildSeconds_ = caster_.buildSeconds();
    offsetScale_ = offsetScale(scene.triangles);  // as WhittedTracer's
    const auto t0 = Clock::now();
    const uint32_t n = scene.size();
    std::vector<glm::vec4> corners(3 * size_t(n));
    std::vector<glm::uvec2> triangles(n);
    for (size_t i = 0; i < 3 * size_t(n); ++i) corners[i] = glm::vec4(scene.triangles.corners[i], 0.0f);
    for (uint32_t t = 0; t < n; ++t) triangles[t] = {scene.triangleMaterial[t], scene.triangles.flag(t)};
    if (scene.textures.materials.size() / 3 >= (1u << 24))
        throw Error(strf("GPU ray pass: %zu textured materials, above the 2^24 the shader indexes exactly",
                         scene.textures.materials.size() / 3));
    std::vector<shared::WhittedMaterial> materials;
    for (const Material& m : scene.materials)
        materials.push_back({glm::vec4(m.metalReflectance, m.dielectricWeight), glm::vec4(m.transmissionTint, m.ior),
                             glm::uvec4(m.specular() ? 1u : 0u, m.emits() ? 1u : 0u, 0u, 0u),
                             glm::vec4(shared::highlightExponent(m.roughness), 0.0f, 0.0f, 0.0f), glm::vec4(m.rho, 0.0f)});
    corners_ = upload(context, corners);
    updateRadiance();
    triangles_ = upload(context, triangles);
    materials_ = upload(context, materials);
    // Texture buffers (16 zero bytes when untextured: deviceBufferWith's minimum keeps bindings valid).
    texels_ = upload(context, scene.textures.texels);
    textureRecords_ = upload(context, scene.textures.records);
    textureMaterials_ = upload(context, scene.textures.materials);
    cornerUv_ = upload(context, scene.cornerUv);
    // Shading normals: an index per triangle (flat when the table has none) and vec4 normals.
    static_assert(shared::kWhittedFlat == ShadingNormalTable::kFlat, "one flat marker for both tracers");
    const std::vector<uint32_t> shading =
        scene.shading.empty() ? std::vector<uint32_t>(n, shared::kWhittedFlat) : scene.shading.triangleFirst;
    if (shading.size() != n)
        throw Error(strf("GPU ray pass: %zu shading-normal entries for %u triangles", shading.size(), n));
    std::vector<glm::vec4> normals;
    for (const glm::vec3& v : scene.shading.normals) normals.push_back(glm::vec4(v, 0.0f));
    triangleShading_ = upload(context, shading);
    shadingNormals_ = upload(context, normals);
    switch (options_.accel) {
        case Accel::bvh:
            nodes_ = upload(context, caster_.bvh().nodes);
            indices_ = upload(context, caster_.bvh().triangleIndices);
            break;
        case Accel::grid:
            nodes_ = upload(context, caster_.grid().cellOffsets);
            indices_ = upload(context, caster_.grid().cellTriangles);
            break;
        case Accel::none:
            nodes_ = upload(context, caster_.bruteForce().objects);
            indices_ = upload(context, caster_.bruteForce().triangleIndices);
            break;
    }
    uploadLights();
    uploadSeconds_ = since(t0) - (buildSeconds_ - caster_.buildSeconds());
}

void GpuWhittedTracer::updateRadiance() {
    if (scene_.cornerRadiance.size() != 3 * size_t(triangleCount_))
        throw Error(strf("GPU ray pass: %zu corner radiances for %u triangles", scene_.cornerRadiance.size(), triangleCount_));
    std::vector<glm::vec4> radiance(scene_.cornerRadiance.size());
    for (size_t i = 0; i < radiance.size(); ++i) radiance[i] = glm::vec4(scene_.cornerRadiance[i], 0.0f);
    // Textured triangles: 1 + their texture material in the first corner's alpha (shared/whitted_gpu.h).
    for (uint32_t t = 0; t < triangleCount_ && !scene_.triangleTexture.empty(); ++t)
        if (scene_.triangleTexture[t] != TraceScene::kUntextured) radiance[3 * size_t(t)].a = float(scene_.triangleTexture[t] + 1);
    radiance_ = upload(context_, radiance);
}

void GpuWhittedTracer::uploadLights() {
    // Light data, then every light's cells one after another (absolute offsets into the entries).
    std::vector<shared::WhittedLight> lights;
    std::vector<uint32_t> cells;
    std::vector<glm::uvec2> entries;
    const PixelDirectOptions direct{options_.lightSamples, options_.sky};
    const bool anyHit = options_.directPixel && PixelDirectLight::needsAnyHitBvh(scene_, direct);
    if (!scene_.lights.empty() || anyHit) {
        shadows_.emplace(scene_.triangles, scene_.lights, anyHit);  // the CPU twin's build, the same lists
        buildSeconds_ += shadows_->buildSeconds();
        for (uint32_t l = 0; l < shadows_->lightCount(); ++l) {
            const LightBuffer& lb = shadows_->lightBuffers()[l];
            shared::WhittedLight light{shadows_->light(l), glm::uvec4(uint32_t(cells.size()), lb.resolution(), 0u, 0u)};
            if (lb.empty()) light.cells = glm::uvec4(0u);  // directional: the BVH
            lights.push_back(light);
            if (lb.empty()) continue;
            const uint32_t base = uint32_t(entries.size());
            for (uint32_t start : lb.cellStarts()) cells.push_back(base + start);
            for (size_t k = 0; k < lb.triangles().size(); ++k)
                entries.push_back({lb.triangles()[k], std::bit_cast<uint32_t>(lb.nearDistances()[k])});
        }
    }
    lights_ = upload(context_, lights);
    lightCells_ = upload(context_, cells);
    lightEntries_ = upload(context_, entries);
    const Bvh empty;
    const Bvh& bvh = shadows_ ? shadows_->bvh() : empty;
    shadowNodes_ = upload(context_, bvh.nodes);
    shadowIndices_ = upload(context_, bvh.triangleIndices);
    // --direct pixel's emitters (nothing to sample otherwise: 16 zero bytes keep the bindings valid).
    if (options_.directPixel) emitters_ = emitterTable(scene_);
    emitterRanges_ = upload(context_, emitters_.ranges);
    emitterEntries_ = upload(context_, emitters_.entries);
    triangleEmitter_ = upload(context_, emitters_.triangleEmitter);
    const Bvh emitterNodes = options_.directPixel ? emitterBvh(scene_.triangles, emitters_) : Bvh{};
    emitterNodes_ = upload(context_, emitterNodes.nodes);
    emitterIndices_ = upload(context_, emitterNodes.triangleIndices);
    emitterNodeCount_ = uint32_t(emitterNodes.nodes.size());
}

VkDescriptorSet GpuWhittedTracer::makeSet(const vk::Buffer& visibility, const vk::Buffer& params, const vk::Buffer& output,
                                          const vk::Buffer& counters, const vk::Buffer& pixels) {
    return kernel_.makeSet({&visibility, &params, &corners_, &triangles_, &radiance_, &materials_, &nodes_, &indices_,
                            &output, &counters, &pixels, &lights_, &lightCells_, &lightEntries_, &shadowNodes_,
                            &shadowIndices_, &texels_, &textureRecords_, &textureMaterials_, &cornerUv_,
                            &emitterRanges_, &emitterEntries_, &triangleEmitter_, &triangleShading_, &shadingNormals_,
                            &emitterNodes_, &emitterIndices_});
}

shared::WhittedParams GpuWhittedTracer::makeParams(const Camera& camera, uint32_t width, uint32_t height,
                                                   PixelSample sample) const {
    shared::WhittedParams params{};
    // The eye frame exactly as primaryRay (whitted_cpu.cpp) makes it.
    const glm::vec3 f = glm::normalize(camera.forward);
    const glm::vec3 r = glm::normalize(glm::cross(f, camera.up));
    const glm::vec3 u = glm::cross(r, f);
    params.cameraPosition = glm::vec4(camera.position, 1.0f);
    params.cameraForward = glm::vec4(f, std::tan(0.5f * camera.yfov));
    params.cameraRight = glm::vec4(r, float(width) / float(std::max(height, 1u)));
    params.cameraUp = glm::vec4(u, 0.0f);
    if (options_.accel == Accel::grid) {
        const UniformGrid& g = caster_.grid();
        params.gridBoundsMin = glm::vec4(g.boundsMin, 0.0f);
        params.gridBoundsMax = glm::vec4(g.boundsMax, 0.0f);
        params.gridCellSize = glm::vec4(g.cellSize, 0.0f);
        params.gridInvCellSize = glm::vec4(g.invCellSize, 0.0f);
        params.gridResolution = glm::uvec4(g.cellOffsets.empty() ? glm::uvec3(0u) : g.resolution, 0u);
    }
    params.image = glm::uvec4(width, height, options_.maxDepth, triangleCount_);
    params.counts = glm::uvec4(options_.accel == Accel::bvh    ? uint32_t(caster_.bvh().nodes.size())
                               : options_.accel == Accel::none ? uint32_t(caster_.bruteForce().objects.size())
                                                               : 0u,
                               uint32_t(shadows_ ? shadows_->lightCount() : 0),
                               uint32_t(shadows_ ? shadows_->bvh().nodes.size() : 0), 0u);
    params.weights = glm::vec4(options_.minWeight, offsetScale_, kShadowRayEnd, 0.0f);
    params.sky = glm::vec4(options_.sky, 0.0f);
    params.direct = glm::uvec4(directOn_ ? 1u : 0u, std::max(options_.lightSamples, 1u),
                               uint32_t(emitters_.ranges.size()), directSeedBase(sample, width * height));
    params.subpixel = glm::vec4(sample.offset, 0.0f, 0.0f);
    params.share = glm::uvec4(directSlot(sample), directSlots(sample), emitterNodeCount_, 0u);
    return params;
}

GpuTraceResult GpuWhittedTracer::trace(const vk::Buffer& visibility, std::span<const VisibilitySample> hostVisibility,
                                       uint32_t width, uint32_t height, const Camera& camera, PixelSample sample,
                                       std::span<const uint8_t> only) {
    const auto callStart = Clock::now();
    const size_t pixels = size_t(width) * height;
    if (visibility.size() < pixels * sizeof(VisibilitySample) || hostVisibility.size() != pixels ||
        (!only.empty() && only.size() != pixels))
        throw Error(strf("GPU ray pass: visibility buffer of %llu bytes (%zu samples on the host, a mask of %zu) for a "
                         "%u x %u image", (unsigned long long)visibility.size(), hostVisibility.size(), only.size(),
                         width, height));
    std::vector<uint32_t> list;
    for (size_t i = 0; i < pixels; ++i) {
        const VisibilitySample& s = hostVisibility[i];
        if (!only.empty() && !only[i]) continue;
        if (s.hit() && s.triangle < triangleCount_ &&
            (directOn_ || scene_.materials[scene_.triangleMaterial[s.triangle]].specular()))
            list.push_back(uint32_t(i));
    }
    const shared::WhittedParams params = makeParams(camera, width, height, sample);
    vk::Buffer paramsBuffer = vk::deviceBufferWith(context_, &params, sizeof(params));
    // Results per listed pixel (a tenth of the image on mirror_glass): less to clear and read back.
    vk::Buffer output = vk::deviceBuffer(context_, list.size() * sizeof(glm::vec4));
    vk::Buffer counters = vk::deviceBuffer(context_, list.size() * sizeof(shared::WhittedPixelCounters));
    vk::Buffer pixelList = upload(context_, list);
    kernel_.resetSets();  // the previous call's set: its work has finished (every wait is inside trace)
    const VkDescriptorSet set = makeSet(visibility, paramsBuffer, output, counters, pixelList);

    // Bands of the list, sized so each submission takes about 0.25 s (far from the fence timeout,
    // whatever the accelerator and scene): the first band is small, later ones scale by its rate.
    GpuTraceResult result;
    const auto start = Clock::now();
    const double cpuStart = processCpuSeconds();
    double gpuSeconds = 0.0;
    bool timed = true;
    uint32_t band = 16 * shared::kWhittedGroupSize;
    vk::GpuTimer timer(context_, 1);
    const uint32_t items = uint32_t(list.size());
    for (uint32_t first = 0; first < items;) {
        const uint32_t count = std::min(band, items - first);
        const shared::WhittedPush push{first, count};
        const auto bandStart = Clock::now();
        context_.submitAndWait("ray pass", [&](VkCommandBuffer cmd) {
            timer.reset(cmd);
            const uint32_t scope = timer.begin(cmd, "ray pass");
            kernel_.dispatch(cmd, set, &push, (count + shared::kWhittedGroupSize - 1) / shared::kWhittedGroupSize);
            timer.end(cmd, scope);
        });
        const double bandSeconds = since(bandStart);
        const auto scopes = timer.read();
        if (scopes.empty()) timed = false;
        else gpuSeconds += scopes[0].milliseconds / 1e3;
        first += count;
        const double scale = std::clamp(0.25 / std::max(bandSeconds, 1e-4), 0.5, 8.0);
        band = std::max(shared::kWhittedGroupSize,
                        uint32_t(std::min(double(count) * scale, 1e8)) / shared::kWhittedGroupSize * shared::kWhittedGroupSize);
    }
    result.submitSeconds = since(start);
    result.cpuSeconds = processCpuSeconds() - cpuStart;

    std::vector<glm::vec4> traced(list.size());
    std::vector<shared::WhittedPixelCounters> perPixel(list.size());
    if (!list.empty()) {  // (a copy of 0 bytes is invalid)
        vk::readBack(context_, output, traced.data(), traced.size() * sizeof(glm::vec4));
        vk::readBack(context_, counters, perPixel.data(), perPixel.size() * sizeof(shared::WhittedPixelCounters));
    }
    result.radiance.assign(pixels, glm::vec4(0.0f));
    for (size_t k = 0; k < list.size(); ++k) result.radiance[list[k]] = traced[k];
    TraceStats& s = result.stats;
    for (const shared::WhittedPixelCounters& c : perPixel) {  // pixel order (the list's): deterministic sums
        s.rays += c.work.x;
        s.boxTests += c.work.y;
        s.triangleTests += c.work.z;
        s.cellVisits += c.work.w;
        s.reflectionRays += c.branches.x;
        s.transmissionRays += c.branches.y;
        s.totalInternalReflections += c.branches.z;
        s.cutByWeight += c.branches.w;
        s.cutByDepth += c.more.x;
        result.tracedPixels += c.more.y;
        s.shadowRays += c.shadow.x;
        s.shadowTriangleTests += c.shadow.y;
        s.highlights += c.shadow.w;
        s.directShadowRays += c.more.z;
        s.directShadowTests += c.more.w;
    }
    s.primaryRays = result.tracedPixels;
    s.buildSeconds = buildSeconds_;
    s.traceSeconds = result.submitSeconds;
    result.gpuSeconds = timed ? gpuSeconds : -1.0;
    result.callSeconds = since(callStart);
    return result;
}

void GpuWhittedTracer::recordListed(VkCommandBuffer cmd, const vk::Buffer& visibility, const vk::Buffer& list,
                                    const vk::Buffer& indirect, const vk::Buffer& output, uint32_t width, uint32_t height,
                                    const Camera& camera, PixelSample sample) {
    shared::WhittedParams params = makeParams(camera, width, height, sample);
    params.counts.w = 1u;  // no per-pixel counters: nothing reads them, and they would be 64 bytes a pixel
    if (!frameParams_.handle())
        frameParams_ = vk::Buffer::hostVisible(context_, sizeof(params), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
    if (!frameCounters_.handle()) frameCounters_ = vk::deviceBuffer(context_, sizeof(shared::WhittedPixelCounters));
    frameParams_.upload(std::span<const shared::WhittedParams>(&params, 1));
    kernel_.resetSets();  // the previous frame's set: its fence was waited before this one is recorded
    const VkDescriptorSet set = makeSet(visibility, frameParams_, output, frameCounters_, list);
    const shared::WhittedPush push{0u, 0xffffffffu};  // the indirect dispatch bounds the items
    kernel_.dispatchIndirect(cmd, set, &push, indirect);
}

}  // namespace luz
