// Progressive refinement over patches and elements on the GPU (see element_shooter_gpu.h).
#include "radiosity/elements/element_shooter_gpu.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <optional>

#include "core/error.h"
#include "core/log.h"
#include "core/strings.h"
#include "radiosity/solve/ambient.h"
#include "radiosity/solve/gpu_real.h"
#include "radiosity/form_factors/gpu/hemicube_gpu.h"
#include "radiosity/form_factors/gpu/shooter_factors_gpu.h"
#include "radiosity/solve/progressive_gpu.h"
#include "shared/progressive_gpu.h"
#include "spirv/progressive_element_distribute_comp.h"
#include "spirv/progressive_element_distribute_f64_comp.h"
#include "spirv/progressive_element_gather_comp.h"
#include "spirv/progressive_element_gather_f64_comp.h"
#include "spirv/progressive_factor_comp.h"
#include "spirv/progressive_factors_comp.h"
#include "spirv/progressive_select_comp.h"
#include "spirv/progressive_select_f64_comp.h"
#include "vk/compute.h"
#include "vk/context.h"
#include "vk/timer.h"

namespace luz {

namespace sh = luz::shared;

struct ElementShooterGpu::Impl {
    vk::Context& context;
    const PatchMesh& patches;
    HemicubeSettings hemicube;
    ElementShooterGpuOptions options;
    vk::ComputeKernel select, factor, shotFactors, distribute, gather;
    vk::GpuTimer timer;
    uint32_t submissions = 0;
    uint64_t hemicubes = 0;
    double gpuMs = 0.0;

    Impl(vk::Context& c, const PatchMesh& p, const HemicubeSettings& h, const ElementShooterGpuOptions& o)
        : context(c), patches(p), hemicube(h), options(o),
          select(c, o.float64 ? std::span<const uint32_t>(spirv_progressive_select_f64_comp) : spirv_progressive_select_comp,
                 sh::kShootBindings, sizeof(sh::ShootPush), 2),
          factor(c, spirv_progressive_factor_comp, sh::kFactorBindings, sizeof(sh::FactorPush), 2),
          shotFactors(c, spirv_progressive_factors_comp, sh::kFactorBatchBindings, sizeof(sh::FactorBatchPush), 2),
          distribute(c, o.float64 ? std::span<const uint32_t>(spirv_progressive_element_distribute_f64_comp)
                                  : spirv_progressive_element_distribute_comp,
                     sh::kElementShootBindings, sizeof(sh::ElementShootPush), 2),
          gather(c, o.float64 ? std::span<const uint32_t>(spirv_progressive_element_gather_f64_comp)
                              : spirv_progressive_element_gather_comp,
                 sh::kElementShootBindings, sizeof(sh::ElementShootPush), 2),
          timer(c, 1) {}
};

ElementShooterGpu::ElementShooterGpu(vk::Context& context, const PatchMesh& patches, const HemicubeSettings& hemicube,
                                     const ElementShooterGpuOptions& options) {
    if (options.float64 && !context.report().float64)
        throw Error("--precision double: " + context.report().name + " has no shaderFloat64");
    if (!context.report().fragmentStoresAndAtomics)
        throw Error("patches and elements on " + context.report().name +
                    " need fragmentStoresAndAtomics for hemicube visibility; use --device cpu");
    impl_ = std::make_unique<Impl>(context, patches, hemicube, options);
}

ElementShooterGpu::~ElementShooterGpu() = default;

uint32_t ElementShooterGpu::submissions() const { return impl_->submissions; }
uint64_t ElementShooterGpu::hemicubes() const { return impl_->hemicubes; }
double ElementShooterGpu::gpuSeconds() const { return impl_->gpuMs / 1e3; }

void ElementShooterGpu::shoot(const ElementMesh& e, const RadiosityProblem& element, const RadiosityProblem& patch,
                              ElementShotState& state, double tolerance, uint64_t limit,
                              std::shared_ptr<const SpecularPaths> specular) {
    Impl& m = *impl_;
    vk::Context& context = m.context;
    const bool f64 = m.options.float64;
    const uint32_t np = e.patchCount(), ne = uint32_t(e.size());
    if (np != m.patches.size() || element.size() != ne || patch.size() != np || state.received.size() != ne ||
        state.unshot.size() != np || state.sent.size() != np)
        throw Error(strf("element shooting (GPU): %u patches and %u elements, state for %zu and %zu", np, ne,
                         state.unshot.size(), state.received.size()));
    const uint64_t cap = std::min<uint64_t>(limit, UINT32_MAX);
    state.fraction = unshotFraction(patch, state.unshot);
    // Nothing to shoot (a split that changed no patch's light): no hemicube, no upload.
    if (np == 0 || ne == 0 || !(state.fraction >= tolerance) || state.shots >= cap) return;

    // The shooters' and the receivers' polygons in one buffer (receiver_factor.h reads both).
    std::vector<sh::PolygonGpu> polygons;
    const std::vector<sh::PatchGpu> shooters = patchesForGpu(m.patches, polygons);
    const std::vector<sh::PatchGpu> receivers = patchesForGpu(e.mesh, polygons);
    // The shooter choice weighs unshot radiosity by the patch area the CPU's stepper uses (its
    // elements' sum).
    std::vector<sh::PatchGpu> choice = shooters;
    for (uint32_t p = 0; p < np; ++p) choice[p].centreArea.w = float(patch.area[p]);
    std::vector<glm::vec4> rho(ne);
    std::vector<float> weight(ne);
    for (uint32_t i = 0; i < ne; ++i) {
        rho[i] = glm::vec4(glm::vec3(element.rho[i]), 0.0f);
        const double a = patch.area[e.parent[i]];
        weight[i] = a > 0.0 ? float(element.area[i] / a) : 0.0f;
    }
    const std::vector<glm::dvec3> zeros(ne, glm::dvec3(0.0));
    const std::vector<glm::vec4> zeros4(ne, glm::vec4(0.0f));
    auto upload = [&](const auto& v) {
        return vk::deviceBufferWith(context, v.data(), v.size() * sizeof(v[0]));
    };
    auto uploadReal = [&](const std::vector<glm::dvec3>& v) {
        const std::vector<char> bytes = packReal(v, f64);
        return vk::deviceBufferWith(context, bytes.data(), bytes.size());
    };
    auto shooterBuffer = upload(shooters), choiceBuffer = upload(choice), receiverBuffer = upload(receivers);
    auto polygonBuffer = upload(polygons), rhoBuffer = upload(rho), weightBuffer = upload(weight);
    auto firstBuffer = upload(e.first);
    auto receivedBuffer = uploadReal(state.received), deltaBuffer = uploadReal(zeros);
    auto compensationBuffer = upload(zeros4);
    auto unshotBuffer = uploadReal(state.unshot), sentBuffer = uploadReal(state.sent);
    auto rowBuffer = vk::deviceBuffer(context, VkDeviceSize(ne) * 4);
    auto coverageBuffer = vk::deviceBuffer(context, VkDeviceSize(ne) * 4);
    auto dummy = vk::deviceBuffer(context, 64);
    // The shot's receiver factors, their per-workgroup sums and each patch's landing fraction
    // (progressive_factor.comp, shared/shot_scale.h), kept from call to call.
    const uint32_t elementGroups = (ne + sh::kDistributeWorkgroupSize - 1) / sh::kDistributeWorkgroupSize;
    auto factorBuffer = vk::deviceBuffer(context, VkDeviceSize(ne) * 4);
    auto partialBuffer = vk::deviceBuffer(context, VkDeviceSize(elementGroups) * sizeof(glm::vec2));
    if (state.landing.size() != np) state.landing.assign(np, kLandingUnknown);
    const std::vector<float> landingStart(state.landing.begin(), state.landing.end());
    auto landingBuffer = upload(landingStart);
    auto stateBuffer = vk::Buffer::hostVisible(context, sizeof(sh::ShotState),
                                               VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT);
    sh::ShotState initial{};
    initial.shots = uint32_t(std::min<uint64_t>(state.shots, UINT32_MAX));
    std::memcpy(stateBuffer.mapped(), &initial, sizeof(initial));

    // The hemicube over these elements, placed at the patch the device chose; through mirrors and
    // glass its specular cells continue on the device.
    HemicubeGpu hemicube(context, e.mesh, m.hemicube, specular);
    const bool extended = specular != nullptr;
    const uint32_t channels = hemicube.channels();
    // Extended rows need their factors made whole before a shot: every shooter's at once where
    // rows and factors fit the cache together and every shooter will shoot (the first call), else
    // the shot's own from the hemicube it draws (after a split, a few shots: mirror_lit_room's
    // element solve took 119 s on lavapipe when each pass made all 1 799 hemicubes again).
    const bool wholeCache = !extended || (m.options.prefill && state.shots == 0 &&
                                          hemicube.cacheBytesPerEntry() * uint64_t(np) * ne +
                                                  shooterFactorBytes(np, ne, channels) <=
                                              m.options.cacheBytes);
    const uint64_t cacheBytes = wholeCache ? m.options.cacheBytes : 0;
    const RowSource rows = hemicube.shooterRowSource(m.patches, e.first, cacheBytes);
    // Where the rows fit the cache, every patch that can shoot (light to shoot now, or a
    // reflectance to get some) has its hemicube made first, batched: the shots then draw nothing.
    // Only from the start, when every patch with light will shoot: after a split the shooting goes
    // on for a few shots (the patches' change), whose rows are better drawn as they come.
    if (m.options.prefill && state.shots == 0) {
        std::vector<uint32_t> able;
        for (uint32_t p = 0; p < np; ++p) {
            const glm::dvec3 u = state.unshot[p], r = patch.rho[p];
            if (u.x + u.y + u.z > 0.0 || r.x + r.y + r.z > 0.0) able.push_back(p);
        }
        hemicube.fillShooterCache(able);
    }
    // With every row cached the shots read them in place: no hemicube pass and no copy per shot.
    const bool inPlace = hemicube.cachedRows() != nullptr;
    const vk::Buffer& rowBinding = inPlace ? *hemicube.cachedRows() : rowBuffer;
    const vk::Buffer& coverageBinding = inPlace ? *hemicube.cachedCoverage() : coverageBuffer;
    // Extended rows: each shooter's whole factors and landing fraction, made once here where every
    // row is cached, else by each shot (shotFactorBuffer, shotLandingBuffer).
    std::optional<ShooterFactorsGpu> whole;
    if (extended && inPlace)
        whole = makeShooterFactors(context, shooterBuffer, np, receiverBuffer, ne, polygonBuffer, *hemicube.cachedRows(),
                                   *hemicube.cachedCoverage(), firstBuffer, true, rows.rowUnit, rows.specularCap,
                                   &m.gpuMs,
                                   hemicube.cachedThrough(), hemicube.cachedChannelThrough());
    auto shotFactorBuffer = vk::deviceBuffer(context, VkDeviceSize(extended && !inPlace ? channels : 1) * ne * 4);
    auto shotLandingBuffer = vk::deviceBuffer(context, VkDeviceSize(np) * 4);
    const vk::Buffer& factorBinding = whole ? whole->factors : extended ? shotFactorBuffer : factorBuffer;
    const vk::Buffer& rowLandingBinding = whole ? whole->landing : shotLandingBuffer;

    m.select.resetSets();
    m.factor.resetSets();
    m.shotFactors.resetSets();
    m.distribute.resetSets();
    m.gather.resetSets();
    // progressive_select.comp reads patches (binding 0), unshot (4) and the state (5) only.
    const VkDescriptorSet selectSet = m.select.makeSet(
        {&choiceBuffer, &dummy, &dummy, &dummy, &unshotBuffer, &stateBuffer, &dummy, &dummy, &dummy, &dummy, &dummy,
         &dummy, &dummy, &dummy});
    const std::initializer_list<vk::KernelBinding> bindings = {
        &shooterBuffer, &receiverBuffer, &rhoBuffer,   &receivedBuffer, &compensationBuffer,
        &stateBuffer,   &rowBinding,     &coverageBinding, &polygonBuffer, &deltaBuffer,
        &firstBuffer,   &weightBuffer,   &unshotBuffer, &sentBuffer,    &factorBinding,
        &partialBuffer, &landingBuffer,  &rowLandingBinding};
    const VkDescriptorSet distributeSet = m.distribute.makeSet(bindings), gatherSet = m.gather.makeSet(bindings);
    const VkDescriptorSet factorSet = m.factor.makeSet({&shooterBuffer, &receiverBuffer, &polygonBuffer, &stateBuffer,
                                                        &rowBinding, &coverageBinding, &firstBuffer, &factorBuffer,
                                                        &partialBuffer});
    const sh::FactorPush factorPush{ne, np, inPlace ? ne : 0u, sh::kFactorElements, rows.rowUnit, 0, 0, 0};
    // A shot's own extended factors (no cache): progressive_factors.comp on the row it drew.
    const vk::Buffer* shotThrough = hemicube.shotThrough();
    const vk::Buffer* shotChannels = hemicube.shotChannelThrough();
    const VkDescriptorSet shotFactorSet =
        extended && !inPlace
            ? m.shotFactors.makeSet({&shooterBuffer, &receiverBuffer, &polygonBuffer, &stateBuffer, &rowBuffer,
                                     &coverageBuffer, &firstBuffer, &shotFactorBuffer, &shotLandingBuffer,
                                     shotThrough ? shotThrough : &rowBuffer, shotChannels ? shotChannels : &rowBuffer})
            : VK_NULL_HANDLE;
    const uint32_t specularFlags = sh::kFactorThroughSpecular | (channels == 3 ? sh::kFactorThroughChannels : 0u);
    const sh::FactorBatchPush shotFactorPush{
        ne, np, 0, sh::kFactorElements | sh::kFactorShotRow | specularFlags, rows.rowUnit, rows.specularCap, 0, 0};

    double emitted = 0.0;
    for (uint32_t p = 0; p < np; ++p)
        emitted += (patch.emission[p].x + patch.emission[p].y + patch.emission[p].z) * patch.area[p];
    const sh::ShootPush selectPush{np, 0, uint32_t(cap), float(tolerance * emitted)};
    const uint32_t shootFlags =
        extended ? sh::kElementShootFactorRows | (channels == 3 ? sh::kElementShootChannels : 0u) : 0u;
    const sh::ElementShootPush push{ne, np, inPlace ? ne : 0u, shootFlags};
    const uint32_t patchGroups = (np + sh::kDistributeWorkgroupSize - 1) / sh::kDistributeWorkgroupSize;

    std::vector<char> bytes(packReal(state.unshot, f64).size());
    auto hostFraction = [&]() {
        vk::readBack(context, unshotBuffer, bytes.data(), bytes.size());
        state.unshot = unpackReal(bytes, np, f64);
        return unshotFraction(patch, state.unshot);
    };
    auto lastReport = std::chrono::steady_clock::now();
    uint32_t shotsPerSubmit = std::max(m.options.shotsPerSubmit, 1u);
    while (state.fraction >= tolerance && state.shots < cap) {
        if (std::chrono::steady_clock::now() - lastReport > std::chrono::seconds(2)) {
            log::info(strf("progressive over elements (GPU): %llu shots, unshot fraction %.3g",
                           (unsigned long long)state.shots, state.fraction));
            lastReport = std::chrono::steady_clock::now();
        }
        const uint32_t shots = uint32_t(std::min<uint64_t>(shotsPerSubmit, cap - state.shots));
        const auto submitted = std::chrono::steady_clock::now();
        context.submitAndWait("progressive refinement over elements", [&](VkCommandBuffer cmd) {
            m.timer.reset(cmd);
            const uint32_t scope = m.timer.begin(cmd, "shots");
            for (uint32_t k = 0; k < shots; ++k) {
                m.select.dispatch(cmd, selectSet, &selectPush, 1);
                vk::computeBarrier(cmd);
                if (!inPlace) {
                    rows.record(cmd, stateBuffer, rowBuffer, coverageBuffer);
                    vk::computeBarrier(cmd);
                }
                if (!extended) {
                    m.factor.dispatch(cmd, factorSet, &factorPush, elementGroups);
                    vk::computeBarrier(cmd);
                } else if (!inPlace) {
                    m.shotFactors.dispatch(cmd, shotFactorSet, &shotFactorPush, 1);
                    vk::computeBarrier(cmd);
                }
                m.distribute.dispatch(cmd, distributeSet, &push, elementGroups);
                vk::computeBarrier(cmd);
                m.gather.dispatch(cmd, gatherSet, &push, patchGroups);
                vk::computeBarrier(cmd);
            }
            m.timer.end(cmd, scope);
            vk::computeToHostBarrier(cmd);  // the shot state is read on the host
        });
        ++m.submissions;
        for (const auto& s : m.timer.read()) m.gpuMs += s.milliseconds;
        const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - submitted).count();
        if (took > 0.5 && shotsPerSubmit > 1) shotsPerSubmit /= 2;
        else if (took < 0.1 && shotsPerSubmit < 1024) shotsPerSubmit *= 2;
        const auto* shotState = static_cast<const sh::ShotState*>(stateBuffer.mapped());
        state.shots = shotState->shots;
        state.fraction = hostFraction();
        state.history.push_back(state.fraction);
        if (shotState->shooter >= np) break;  // the device stopped (its float sum is below the tolerance)
    }
    const uint64_t shotsBefore = initial.shots;
    const uint64_t rasterized = hemicube.shooterHemicubes();
    m.hemicubes += rasterized > 0 ? rasterized : state.shots - shotsBefore;
    // What the shots left: received light (float: plus its compensation), unshot and sent radiosity.
    std::vector<char> elementBytes(packReal(zeros, f64).size());
    vk::readBack(context, receivedBuffer, elementBytes.data(), elementBytes.size());
    state.received = unpackReal(elementBytes, ne, f64);
    if (!f64) {
        std::vector<glm::vec4> lost(ne);
        vk::readBack(context, compensationBuffer, lost.data(), lost.size() * sizeof(glm::vec4));
        for (uint32_t i = 0; i < ne; ++i) state.received[i] += glm::dvec3(glm::vec3(lost[i]));
    }
    vk::readBack(context, unshotBuffer, bytes.data(), bytes.size());
    state.unshot = unpackReal(bytes, np, f64);
    vk::readBack(context, sentBuffer, bytes.data(), bytes.size());
    state.sent = unpackReal(bytes, np, f64);
    std::vector<float> landing(np);
    vk::readBack(context, landingBuffer, landing.data(), landing.size() * sizeof(float));
    state.landing.assign(landing.begin(), landing.end());
    state.fraction = unshotFraction(patch, state.unshot);
}

}  // namespace luz
