// Every shooter's receiver factors on the device (see shooter_factors_gpu.h).
#include "radiosity/form_factors/gpu/shooter_factors_gpu.h"

#include <algorithm>
#include <bit>
#include <vector>

#include <tbb/parallel_for.h>

#include "core/log.h"
#include "core/strings.h"
#include "radiosity/solve/shooting/shooting.h"
#include "shared/progressive_gpu.h"
#include "spirv/progressive_factors_comp.h"
#include "spirv/shot_balance_comp.h"
#include "vk/compute.h"
#include "vk/context.h"
#include "vk/timer.h"

namespace luz {

namespace {

// gallivm (lavapipe) ends an invocation's loops silently once its 8-lane group has run 65 535
// loop iterations in all (LP_MAX_TGSI_LOOP_ITERATIONS, counted over every loop of the shader;
// docs/ray_pass.md). progressive_factors.comp's lanes each take receivers j = lane (mod 64), and a
// receiver near a clustered shooter costs its points times the shooter's polygons: on a CAD
// assembly (clusters of 700 polygons) lanes ran out and receivers got 0, half the factors of the
// largest shooters lost (docs/cad_assemblies.md). The most iterations a group of shooter s needs,
// counted generously (every loop of receiver_factor.h at its longest).
constexpr uint64_t kLoopBudget = 60000;  // of gallivm's 65 535, a margin for loops not counted

uint64_t factorLoopIterations(const PatchMesh& mesh, uint32_t s) {
    const Patch& shooter = mesh.patches[s];
    const uint64_t shooterPolygons = shooter.polygonCount();
    const uint64_t perPoint = 1 + 14 * shooterPolygons;  // pointToPatch: per polygon two corner loops and a clip
    uint64_t worst = 0;
    const uint32_t n = uint32_t(mesh.size());
    for (uint32_t group = 0; group < shared::kDistributeWorkgroupSize; group += 8) {
        uint64_t total = 0;
        for (uint32_t base = group; base < n; base += shared::kDistributeWorkgroupSize) {
            uint64_t lanes = 0;
            for (uint32_t l = 0; l < 8 && base + l < n; ++l) {
                const Patch& r = mesh.patches[base + l];
                const glm::vec3 d = r.centre - shooter.centre;
                const bool near = !(r.area * kNearReceiverRatio * kNearReceiverRatio < glm::dot(d, d));
                const uint64_t polygons = r.polygonCount();
                const uint64_t cost = 3 + 22 * polygons + (near ? polygons * 4 * perPoint : perPoint);
                lanes = std::max(lanes, cost);
            }
            total += lanes;
        }
        worst = std::max(worst, total);
    }
    return worst;
}

// The batched factors on the host, from the device's cached rows (fixed point), where a CPU
// device's loop budget cannot make them (above): the CPU's rules (shooting.h), then the column
// bound and the specular parts (shooting_rows.cpp), laid out as progressive_factors.comp writes them.
ShooterFactorsGpu hostShooterFactors(vk::Context& context, const PatchMesh& mesh, const vk::Buffer& rows,
                                     const vk::Buffer& coverage, float rowUnit, float specularCap,
                                     const vk::Buffer* through, const vk::Buffer* channelThrough,
                                     ShotBalance* balance, std::span<const uint8_t> canShoot) {
    const size_t n = mesh.size(), cells = n * n;
    const bool channels = through && channelThrough;
    std::vector<uint32_t> rowFixed(cells), coverageFixed(cells), throughFixed(through ? cells : 0),
        channelFixed(channels ? 3 * cells : 0);
    vk::readBack(context, rows, rowFixed.data(), 4 * cells);
    vk::readBack(context, coverage, coverageFixed.data(), 4 * cells);
    if (through) vk::readBack(context, *through, throughFixed.data(), 4 * cells);
    if (channels) vk::readBack(context, *channelThrough, channelFixed.data(), 12 * cells);
    std::vector<float> direct(cells, 0.0f);
    tbb::parallel_for(size_t(0), n, [&](size_t s) {
        if (!canShoot.empty() && !canShoot[s]) return;  // never shoots: its cache row is stale
        std::vector<float> row(n), cover(n);
        for (size_t j = 0; j < n; ++j) {
            const size_t k = s * n + j;
            row[j] = float(rowFixed[k] - (through ? throughFixed[k] : 0u)) * rowUnit;
            cover[j] = float(coverageFixed[k]) * rowUnit;
        }
        shootingFactors(mesh, uint32_t(s), row, cover, std::span(direct).subspan(s * n, n));
    });
    if (balance) *balance = balanceShots(mesh, direct, n);  // as the device's path: only where asked
    const size_t planes = channels ? 3 : 1;
    std::vector<float> factors(planes * cells), landing(n, 0.0f);
    tbb::parallel_for(size_t(0), n, [&](size_t s) {
        std::vector<float> out(planes * n), specular(through ? n : 0), perChannel(channels ? 3 * n : 0);
        std::copy_n(direct.begin() + ptrdiff_t(s * n), n, out.begin());
        if (canShoot.empty() || canShoot[s]) {
            for (size_t j = 0; j < specular.size(); ++j) specular[j] = float(throughFixed[s * n + j]) * rowUnit;
            for (size_t c = 0; c < 3 && channels; ++c)
                for (size_t j = 0; j < n; ++j) perChannel[c * n + j] = float(channelFixed[c * cells + s * n + j]) * rowUnit;
            addSpecularShots(mesh.patches[s].area, mesh, specular, perChannel, out, specularCap);
        }
        double delivered = 0.0;
        for (size_t c = 0; c < planes; ++c)
            for (size_t j = 0; j < n; ++j) {
                factors[c * cells + s * n + j] = out[c * n + j];
                delivered += double(mesh.patches[j].area) * double(out[c * n + j]) / double(planes);
            }
        const double area = double(mesh.patches[s].area);
        landing[s] = area > 0.0 ? float(std::clamp(delivered / area, 0.0, double(specularCap))) : 0.0f;
    });
    return ShooterFactorsGpu{vk::deviceBufferWith(context, factors.data(), 4 * std::max<size_t>(factors.size(), 4)),
                             vk::deviceBufferWith(context, landing.data(), 4 * std::max<size_t>(landing.size(), 4))};
}

}  // namespace

ShotBalance balanceShotsGpu(vk::Context& context, const vk::Buffer& patches, uint32_t n, const vk::Buffer& factors,
                            std::span<const uint8_t> canShoot) {
    vk::ComputeKernel kernel(context, spirv_shot_balance_comp, shared::kBalanceBindings, sizeof(shared::BalancePush), 2);
    const VkDeviceSize bytes = std::max<VkDeviceSize>(16, VkDeviceSize(4) * n);
    vk::Buffer columns = vk::deviceBuffer(context, bytes), targets = vk::deviceBuffer(context, bytes),
               after = vk::deviceBuffer(context, bytes),
               state = vk::deviceBuffer(context, 4 * shared::kBalanceStateWords);
    const VkDescriptorSet set = kernel.makeSet({&patches, &factors, &columns, &targets, &state});
    const VkDescriptorSet afterSet = kernel.makeSet({&patches, &factors, &columns, &after, &state});
    const auto dispatch = [&](VkCommandBuffer cmd, VkDescriptorSet s, uint32_t mode, uint32_t pass) {
        const shared::BalancePush push{n, mode, pass, 0};
        const uint32_t groups = mode == shared::kBalanceModeColumns
                                    ? (n + shared::kDistributeWorkgroupSize - 1) / shared::kDistributeWorkgroupSize
                                    : n;
        kernel.dispatch(cmd, s, &push, groups);
        vk::computeBarrier(cmd);
    };
    context.submitAndWait("column bound: targets", [&](VkCommandBuffer cmd) {
        // The rows of patches that never shoot are not made (their cache rows are stale): 0.
        for (uint32_t i = 0; i < n && i < canShoot.size(); ++i)
            if (!canShoot[i]) vkCmdFillBuffer(cmd, factors.handle(), VkDeviceSize(4) * i * n, VkDeviceSize(4) * n, 0);
        vk::bufferBarrier(cmd, factors.handle(), VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                          VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
        dispatch(cmd, set, shared::kBalanceModeTargets, 0);
    });
    // A pass reads every factor twice: one a submission keeps each bounded. Passes after the
    // device's stop test return at once.
    for (uint32_t p = 0; p < shared::kBalanceMaxPasses; ++p)
        context.submitAndWait("column bound: a pass", [&](VkCommandBuffer cmd) {
            dispatch(cmd, set, shared::kBalanceModeColumns, p);
            dispatch(cmd, set, shared::kBalanceModeRows, p);
        });
    context.submitAndWait("column bound: delivered", [&](VkCommandBuffer cmd) {
        dispatch(cmd, afterSet, shared::kBalanceModeTargets, 0);
    });
    std::vector<uint32_t> words(shared::kBalanceStateWords);
    std::vector<float> before(n), delivered(n);
    vk::readBack(context, state, words.data(), 4 * words.size());
    vk::readBack(context, targets, before.data(), 4 * VkDeviceSize(n));
    vk::readBack(context, after, delivered.data(), 4 * VkDeviceSize(n));
    ShotBalance report;
    report.receiversAbove = words[shared::kBalanceAbove];
    report.largestColumn = double(std::bit_cast<float>(words[shared::kBalanceLargest]));
    report.passes = words[shared::kBalancePasses];
    double b = 0.0, a = 0.0;
    for (uint32_t i = 0; i < n; ++i) b += double(before[i]), a += double(delivered[i]);
    report.delivered = b > 0.0 ? a / b : 1.0;
    return report;
}

ShooterFactorsGpu makeShooterFactors(vk::Context& context, const vk::Buffer& shooters, uint32_t shooterCount,
                                     const vk::Buffer& receivers, uint32_t receiverCount, const vk::Buffer& polygons,
                                     const vk::Buffer& rows, const vk::Buffer& coverage, const vk::Buffer& first,
                                     bool elements, float rowUnit, float specularCap, double* gpuMs,
                                     const vk::Buffer* through,
                                     const vk::Buffer* channelThrough, ShotBalance* balance,
                                     std::span<const uint8_t> canShoot, const PatchMesh* mesh) {
    if (mesh && !elements && context.report().type == VK_PHYSICAL_DEVICE_TYPE_CPU) {
        uint64_t worst = 0;
        for (uint32_t s = 0; s < shooterCount; ++s) worst = std::max(worst, factorLoopIterations(*mesh, s));
        if (worst > kLoopBudget) {
            log::info(strf("receiver factors: a shooter's lanes need up to %llu loop iterations, past %s's limit of 65 535 "
                           "(it stops loops silently): made on the host from the device's hemicube rows",
                           (unsigned long long)worst, context.report().name.c_str()));
            return hostShooterFactors(context, *mesh, rows, coverage, rowUnit, specularCap, through, channelThrough,
                                      balance, canShoot);
        }
    }
    const uint64_t planes = through && channelThrough ? 3 : 1;
    ShooterFactorsGpu out{vk::deviceBuffer(context, std::max<uint64_t>(16, 4 * planes * shooterCount * receiverCount)),
                          vk::deviceBuffer(context, std::max<uint64_t>(16, uint64_t(4) * shooterCount))};
    vk::ComputeKernel kernel(context, spirv_progressive_factors_comp, shared::kFactorBatchBindings,
                             sizeof(shared::FactorBatchPush), 1);
    // progressive_factors.comp reads no shot state (binding kFactorState) without kFactorShotRow,
    // nor `through` without its flag: any buffer will do.
    const VkDescriptorSet set = kernel.makeSet({&shooters, &receivers, &polygons, &rows, &rows, &coverage, &first,
                                                &out.factors, &out.landing, through ? through : &rows,
                                                planes == 3 ? channelThrough : &rows});
    const uint32_t flags = (elements ? shared::kFactorElements : 0u) | (through ? shared::kFactorThroughSpecular : 0u) |
                           (planes == 3 ? shared::kFactorThroughChannels : 0u);
    // About 2^18 receiver factors per submission (a few closed forms each, ~0.1 s on lavapipe):
    // bounded work however large the scene.
    const uint32_t perSubmit = uint32_t(std::clamp<uint64_t>((uint64_t(1) << 18) / std::max(receiverCount, 1u), 1, 65535));
    vk::GpuTimer timer(context, 1);
    const auto pass = [&](uint32_t passFlags) {
        for (uint32_t done = 0; done < shooterCount; done += perSubmit) {
            const uint32_t count = std::min(perSubmit, shooterCount - done);
            context.submitAndWait("receiver factors of the shooters", [&](VkCommandBuffer cmd) {
                timer.reset(cmd);
                const uint32_t scope = timer.begin(cmd, "shooter factors");
                const shared::FactorBatchPush push{receiverCount, shooterCount, done, passFlags, rowUnit, specularCap, 0, 0};
                kernel.dispatch(cmd, set, &push, count);
                timer.end(cmd, scope);
                vk::computeBarrier(cmd);
            });
            if (gpuMs)
                for (const auto& s : timer.read()) *gpuMs += s.milliseconds;
        }
    };
    // Patches: the direct parts, the column bound on them, then the parts through mirrors and glass
    // and the landing fractions, as the CPU's shootingRows (radiosity_cpu.cpp).
    if (!balance || elements) {
        pass(flags);
        return out;
    }
    pass(flags | shared::kFactorDirectOnly);
    *balance = balanceShotsGpu(context, receivers, receiverCount, out.factors, canShoot);
    pass(flags | shared::kFactorFinish);
    return out;
}

}  // namespace luz
