// Progressive refinement on the GPU.
#include "radiosity/solve/progressive_gpu.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <optional>

#include "core/error.h"
#include "core/log.h"
#include "core/strings.h"
#include "radiosity/solve/ambient.h"
#include "radiosity/solve/gpu_real.h"
#include "radiosity/form_factors/gpu/shooter_factors_gpu.h"
#include "radiosity/solve/solvers.h"
#include "shared/progressive_gpu.h"
#include "spirv/matrix_column_comp.h"
#include "spirv/progressive_distribute_comp.h"
#include "spirv/progressive_distribute_f64_comp.h"
#include "spirv/progressive_factor_comp.h"
#include "spirv/progressive_factors_comp.h"
#include "spirv/progressive_select_comp.h"
#include "spirv/progressive_select_f64_comp.h"
#include "spirv/progressive_shoot_comp.h"
#include "spirv/progressive_shoot_f64_comp.h"
#include "vk/compute.h"
#include "vk/context.h"
#include "vk/timer.h"

namespace luz {

std::vector<shared::PatchGpu> patchesForGpu(const PatchMesh& mesh, std::vector<shared::PolygonGpu>& polygons) {
    std::vector<shared::PatchGpu> out(mesh.size());
    for (uint32_t i = 0; i < mesh.size(); ++i) {
        const Patch& p = mesh.patches[i];
        out[i].centreArea = glm::vec4(p.centre, p.area);
        out[i].normal = glm::vec4(p.normal, 0.0f);
        out[i].polygons = glm::uvec4(uint32_t(polygons.size()), p.polygonCount(), 0, 0);
        for (uint32_t k = 0; k < p.polygonCount(); ++k) {
            const PatchPolygon poly = mesh.polygon(i, k);
            shared::PolygonGpu g;
            for (uint32_t c = 0; c < 4; ++c)
                g.corners[c] = glm::vec4(mesh.vertices[poly.corners[c < poly.cornerCount ? c : 0]], 0.0f);
            g.corners[0].w = float(poly.cornerCount);
            polygons.push_back(g);
        }
    }
    return out;
}

namespace {

std::vector<glm::vec4> toVec4(const std::vector<glm::dvec3>& v) {
    std::vector<glm::vec4> out(v.size());
    for (size_t i = 0; i < v.size(); ++i) out[i] = glm::vec4(glm::vec3(v[i]), 0.0f);
    return out;
}

}  // namespace

struct MatrixColumnSource::Impl {
    vk::Buffer F;
    vk::ComputeKernel kernel;
    uint32_t n;
    Impl(vk::Context& c, const FormFactorMatrix& m)
        : F(vk::deviceBufferWith(c, m.values.data(), m.values.size() * sizeof(float))),
          kernel(c, spirv_matrix_column_comp, 3, sizeof(shared::ShootPush), 4), n(m.n) {}
};

MatrixColumnSource::MatrixColumnSource(vk::Context& context, const FormFactorMatrix& F)
    : impl_(std::make_shared<Impl>(context, F)) {}

RowSource MatrixColumnSource::source() {
    RowSource s;
    s.receiverFactors = true;
    auto impl = impl_;
    VkDescriptorSet set = VK_NULL_HANDLE;
    s.record = [impl, set](VkCommandBuffer cmd, const vk::Buffer& state, const vk::Buffer& row, const vk::Buffer&) mutable {
        if (!set) set = impl->kernel.makeSet({&impl->F, &state, &row});
        const shared::ShootPush push{impl->n, shared::kShootRowIsReceiverFactor, 0, 0};
        impl->kernel.dispatch(cmd, set, &push, (impl->n + shared::kDistributeWorkgroupSize - 1) / shared::kDistributeWorkgroupSize);
    };
    return s;
}

SolveResult solveProgressiveGpu(vk::Context& context, const PatchMesh& mesh, const RadiosityProblem& problem,
                                const RowSource& rows, const SolveOptions& options, const ProgressiveGpuOptions& gpu) {
    const uint32_t n = uint32_t(mesh.size());
    SolveResult r;
    r.solver = "progressive";
    std::vector<shared::PolygonGpu> polygons;
    const auto patches = patchesForGpu(mesh, polygons);
    if (polygons.empty()) polygons.emplace_back();  // no zero-sized buffers
    if (gpu.float64 && !context.report().float64)
        throw Error("--precision double: " + context.report().name + " has no shaderFloat64");
    const auto emission = toVec4(problem.emission), rho = toVec4(problem.rho);
    const auto initial = packReal(problem.emission, gpu.float64);
    auto patchBuffer = vk::deviceBufferWith(context, patches.data(), patches.size() * sizeof(shared::PatchGpu));
    auto polygonBuffer = vk::deviceBufferWith(context, polygons.data(), polygons.size() * sizeof(shared::PolygonGpu));
    auto eBuffer = vk::deviceBufferWith(context, emission.data(), emission.size() * sizeof(glm::vec4));
    auto rhoBuffer = vk::deviceBufferWith(context, rho.data(), rho.size() * sizeof(glm::vec4));
    auto bBuffer = vk::deviceBufferWith(context, initial.data(), initial.size());
    auto unshotBuffer = vk::deviceBufferWith(context, initial.data(), initial.size());
    auto state = vk::Buffer::hostVisible(context, sizeof(shared::ShotState),
                                         VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT);
    std::memset(state.mapped(), 0, sizeof(shared::ShotState));
    auto rowBuffer = vk::deviceBuffer(context, VkDeviceSize(n) * 4);
    auto coverageBuffer = vk::deviceBuffer(context, VkDeviceSize(n) * 4);
    // float32: the compensation of B's sums (progressive_distribute.comp), added to B at the end.
    const std::vector<glm::vec4> zeros(std::max(n, 1u), glm::vec4(0.0f));
    auto compensationBuffer = vk::deviceBufferWith(context, zeros.data(), zeros.size() * sizeof(glm::vec4));
    // The shot's receiver factors, their per-workgroup sums and each shooter's landing fraction
    // (progressive_factor.comp, shared/shot_scale.h).
    const uint32_t groups = std::max(1u, (n + shared::kDistributeWorkgroupSize - 1) / shared::kDistributeWorkgroupSize);
    // Mirrors and glass: a shot's factors are made whole first, a plane per channel where they tint.
    const uint32_t shotPlanes = rows.specularParts ? rows.channels : 1u;
    auto factorBuffer = vk::deviceBuffer(context, VkDeviceSize(shotPlanes) * std::max(n, 1u) * 4);
    auto rowLandingBuffer = vk::deviceBuffer(context, VkDeviceSize(std::max(n, 1u)) * 4);
    auto partialBuffer = vk::deviceBuffer(context, VkDeviceSize(groups) * sizeof(glm::vec2));
    const std::vector<float> unknown(std::max(n, 1u), float(kLandingUnknown));
    auto landingBuffer = vk::deviceBufferWith(context, unknown.data(), unknown.size() * sizeof(float));
    auto noFirst = vk::deviceBuffer(context, 16);

    vk::ComputeKernel select = gpu.float64
                                   ? vk::ComputeKernel(context, spirv_progressive_select_f64_comp, shared::kShootBindings, sizeof(shared::ShootPush), 1)
                                   : vk::ComputeKernel(context, spirv_progressive_select_comp, shared::kShootBindings, sizeof(shared::ShootPush), 1);
    vk::ComputeKernel distribute =
        gpu.float64 ? vk::ComputeKernel(context, spirv_progressive_distribute_f64_comp, shared::kShootBindings, sizeof(shared::ShootPush), 1)
                    : vk::ComputeKernel(context, spirv_progressive_distribute_comp, shared::kShootBindings, sizeof(shared::ShootPush), 1);
    vk::ComputeKernel factor(context, spirv_progressive_factor_comp, shared::kFactorBindings, sizeof(shared::FactorPush), 1);
    std::initializer_list<vk::KernelBinding> bindings = {&patchBuffer,    &eBuffer,        &rhoBuffer,     &bBuffer,
                                                         &unshotBuffer,   &state,          &rowBuffer,     &coverageBuffer,
                                                         &polygonBuffer,  &compensationBuffer, &factorBuffer,
                                                         &partialBuffer,  &landingBuffer,  &rowLandingBuffer};
    VkDescriptorSet selectSet = select.makeSet(bindings), distributeSet = distribute.makeSet(bindings);
    const VkDescriptorSet factorSet = factor.makeSet({&patchBuffer, &patchBuffer, &polygonBuffer, &state, &rowBuffer,
                                                      &coverageBuffer, &noFirst, &factorBuffer, &partialBuffer});
    const shared::FactorPush factorPush{
        n, n, 0, rows.receiverFactors ? shared::kFactorRowIsReceiverFactor : 0u, rows.rowUnit, 0, 0, 0};
    double emitted = 0.0;
    for (uint32_t i = 0; i < n; ++i) emitted += (problem.emission[i].x + problem.emission[i].y + problem.emission[i].z) * problem.area[i];
    const uint64_t limit = std::min<uint64_t>(
        options.maxIterations ? options.maxIterations : uint64_t(kDefaultShotsPerPatch) * std::max(n, 1u), UINT32_MAX);
    const uint32_t shootFlags = rows.receiverFactors ? shared::kShootRowIsReceiverFactor
                                : rows.specularParts ? shared::kShootWholeFactors |
                                                           (rows.channels == 3 ? shared::kShootChannels : 0u)
                                                     : 0u;
    const shared::ShootPush push{n, shootFlags, uint32_t(limit), float(options.tolerance * emitted)};
    vk::GpuTimer timer(context, 1);
    double gpuMs = 0.0;
    // Every row cached: each shooter's factors once, then the shots in one dispatch
    // (progressive_shoot.comp), a dispatch per kShootLoopMaxShots.
    const vk::Buffer* cachedRows = rows.allRows ? rows.allRows() : nullptr;
    const vk::Buffer* cachedCoverage = rows.allCoverage ? rows.allCoverage() : nullptr;
    const bool batched = n > 0 && cachedRows && cachedCoverage && !rows.receiverFactors &&
                         shooterFactorBytes(n, n, rows.channels) <= gpu.factorBytes;
    const vk::Buffer* cachedThrough = rows.allThrough ? rows.allThrough() : nullptr;
    const vk::Buffer* cachedChannels = rows.allChannelThrough ? rows.allChannelThrough() : nullptr;
    // Through mirrors and glass, the rows' specular parts: every cached row's (the factors made
    // once for all shooters), else the part of the row each shot draws, whose whole factors the
    // shot makes (progressive_factors.comp, kFactorShotRow) before its distribution.
    const vk::Buffer* shotThrough = rows.shotThrough ? rows.shotThrough() : nullptr;
    const vk::Buffer* shotChannels = rows.shotChannelThrough ? rows.shotChannelThrough() : nullptr;
    const bool cachedParts = batched && cachedThrough && (rows.channels == 1 || cachedChannels);
    const bool shotParts = !cachedRows && shotThrough && (rows.channels == 1 || shotChannels);
    if (rows.specularParts && !cachedParts && !shotParts)
        throw Error(strf("progressive refinement (GPU): shots through mirrors and glass with the rows of %u patches "
                         "cached but not their factors (%.0f MiB, above the budget): use --device cpu",
                         n, double(shooterFactorBytes(n, n, rows.channels)) / (1 << 20)));
    std::optional<vk::ComputeKernel> shotFactors;
    VkDescriptorSet shotFactorSet = VK_NULL_HANDLE;
    const shared::FactorBatchPush shotFactorPush{
        n, n, 0,
        shared::kFactorShotRow | shared::kFactorThroughSpecular |
            (rows.channels == 3 ? shared::kFactorThroughChannels : 0u),
        rows.rowUnit, rows.specularCap, 0, 0};
    if (rows.specularParts && !cachedParts) {
        shotFactors.emplace(context, spirv_progressive_factors_comp, shared::kFactorBatchBindings,
                            sizeof(shared::FactorBatchPush), 1);
        shotFactorSet = shotFactors->makeSet({&patchBuffer, &patchBuffer, &polygonBuffer, &state, &rowBuffer,
                                              &coverageBuffer, &noFirst, &factorBuffer, &rowLandingBuffer, shotThrough,
                                              shotChannels ? shotChannels : shotThrough});
    }
    std::optional<ShooterFactorsGpu> shooterFactors;
    std::optional<vk::ComputeKernel> shoot;
    VkDescriptorSet shootSet = VK_NULL_HANDLE;
    double factorMs = 0.0;
    uint32_t submissions = 0;
    double factorSeconds = 0.0;
    if (batched) {
        const auto t0 = std::chrono::steady_clock::now();
        // No receiver gathers more than its hemisphere (shot_balance.h), as on the CPU, over the
        // rows of the patches that can shoot (they emit or reflect).
        ShotBalance balance;
        const std::vector<uint8_t> canShoot = problem.canShoot();
        shooterFactors = makeShooterFactors(context, patchBuffer, n, patchBuffer, n, polygonBuffer, *cachedRows,
                                            *cachedCoverage, noFirst, false, rows.rowUnit, rows.specularCap, &factorMs,
                                            rows.specularParts ? cachedThrough : nullptr,
                                            rows.channels == 3 ? cachedChannels : nullptr, &balance, canShoot, &mesh);
        if (gpu.shotBalance) *gpu.shotBalance = balance;
        gpuMs += factorMs;
        factorSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        shoot.emplace(context, gpu.float64 ? std::span<const uint32_t>(spirv_progressive_shoot_f64_comp)
                                           : spirv_progressive_shoot_comp,
                      shared::kLoopBindings, sizeof(shared::ShootLoopPush), 1);
        shootSet = shoot->makeSet({&patchBuffer, &rhoBuffer, &bBuffer, &unshotBuffer, &state, &shooterFactors->factors,
                                   &shooterFactors->landing, &landingBuffer, &compensationBuffer});
    }
    double fraction = 1.0;
    std::vector<char> bytes(initial.size());
    std::vector<glm::dvec3> unshot(n);
    auto hostFraction = [&]() {
        vk::readBack(context, unshotBuffer, bytes.data(), bytes.size());
        unshot = unpackReal(bytes, n, gpu.float64);
        double left = 0.0;
        for (uint32_t i = 0; i < n; ++i) left += (unshot[i].x + unshot[i].y + unshot[i].z) * problem.area[i];
        return emitted > 0.0 ? left / emitted : 0.0;
    };
    fraction = hostFraction();
    r.history.push_back(fraction);
    const auto shooting = std::chrono::steady_clock::now();
    auto lastReport = std::chrono::steady_clock::now();
    // Shots per submission adapt so each submission takes about a quarter of a second: bounded
    // work per submission however large the scene (drivers kill long ones), few round trips.
    // Shots recorded one by one are capped at 1024 a submission (command buffer size).
    const uint32_t maxShotsPerSubmit = std::clamp(gpu.maxShotsPerSubmit, 1u, batched ? UINT32_MAX : 1024u);
    uint32_t shotsPerSubmit = std::clamp(gpu.shotsPerSubmit, 1u, maxShotsPerSubmit);
    while (fraction >= options.tolerance && r.iterations < limit && n > 0) {
        if (std::chrono::steady_clock::now() - lastReport > std::chrono::seconds(2)) {
            log::info(strf("progressive (GPU): %u shots, unshot fraction %.3g", r.iterations, fraction));
            lastReport = std::chrono::steady_clock::now();
        }
        const uint32_t shots = uint32_t(std::min<uint64_t>(shotsPerSubmit, limit - r.iterations));
        const auto submitted = std::chrono::steady_clock::now();
        context.submitAndWait("progressive refinement", [&](VkCommandBuffer cmd) {
            timer.reset(cmd);
            const uint32_t scope = timer.begin(cmd, "shots");
            for (uint32_t k = 0; batched && k < shots; k += shared::kShootLoopMaxShots) {
                const shared::ShootLoopPush loop{n, uint32_t(limit), push.stopPower,
                                                 std::min(shots - k, shared::kShootLoopMaxShots), rows.channels, 0, 0, 0};
                shoot->dispatch(cmd, shootSet, &loop, 1);
                vk::computeBarrier(cmd);
            }
            for (uint32_t k = 0; !batched && k < shots; ++k) {
                select.dispatch(cmd, selectSet, &push, 1);
                vkCmdFillBuffer(cmd, rowBuffer.handle(), 0, VK_WHOLE_SIZE, 0);
                vkCmdFillBuffer(cmd, coverageBuffer.handle(), 0, VK_WHOLE_SIZE, 0);
                vk::computeBarrier(cmd);
                rows.record(cmd, state, rowBuffer, coverageBuffer);
                vk::computeBarrier(cmd);
                if (shotFactors) shotFactors->dispatch(cmd, shotFactorSet, &shotFactorPush, 1);
                else factor.dispatch(cmd, factorSet, &factorPush, groups);
                vk::computeBarrier(cmd);
                distribute.dispatch(cmd, distributeSet, &push, groups);
                vk::computeBarrier(cmd);
            }
            timer.end(cmd, scope);
            vk::computeToHostBarrier(cmd);  // the shot state is read on the host
        });
        ++submissions;
        for (const auto& s : timer.read()) gpuMs += s.milliseconds;
        const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - submitted).count();
        if (took > 0.5 && shotsPerSubmit > 1) shotsPerSubmit /= 2;
        else if (took < 0.1 && shotsPerSubmit < maxShotsPerSubmit) shotsPerSubmit = std::min(2 * shotsPerSubmit, maxShotsPerSubmit);
        const auto* shotState = static_cast<const shared::ShotState*>(state.mapped());
        r.iterations = shotState->shots;
        fraction = hostFraction();
        r.history.push_back(fraction);
        if (shotState->shooter >= n) break;  // the device stopped (its float sum is below the tolerance)
    }
    vk::readBack(context, bBuffer, bytes.data(), bytes.size());
    std::vector<glm::dvec3> B = unpackReal(bytes, n, gpu.float64);
    if (!gpu.float64 && n > 0) {
        std::vector<glm::vec4> lost(n);
        vk::readBack(context, compensationBuffer, lost.data(), lost.size() * sizeof(glm::vec4));
        for (uint32_t i = 0; i < n; ++i) B[i] += glm::dvec3(glm::vec3(lost[i]));
    }
    std::vector<float> landingRead(std::max(n, 1u));
    vk::readBack(context, landingBuffer, landingRead.data(), landingRead.size() * sizeof(float));
    const std::vector<double> landing(landingRead.begin(), landingRead.begin() + n);
    const std::vector<glm::dvec3> H = ambientIrradiance(problem, unshot, landing);
    r.radiosity.resize(n);
    for (uint32_t i = 0; i < n; ++i) r.radiosity[i] = B[i] + problem.rho[i] * H[i];
    r.unshotFraction = fraction;
    r.errorBound = ambientShare(problem, H, r.radiosity);
    describeStop(r, options.tolerance, "unshot fraction", fraction, "progressive (GPU)");
    if (gpu.gpuSeconds) *gpu.gpuSeconds = gpuMs / 1e3;
    if (gpu.batched) *gpu.batched = batched;
    if (batched)
        log::info(strf("progressive (GPU): the shooters' factors in %.3f s, %u shots in %.3f s (%u submissions)",
                       factorSeconds, r.iterations,
                       std::chrono::duration<double>(std::chrono::steady_clock::now() - shooting).count(), submissions));
    return r;
}

}  // namespace luz
