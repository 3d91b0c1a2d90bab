// Every shooter's receiver factors on the device (see shooter_factors_gpu.h).
#include "radiosity/form_factors/gpu/shooter_factors_gpu.h"

#include <algorithm>
#include <bit>
#include <vector>

#include "shared/progressive_gpu.h"
#include "spirv/progressive_factors_comp.h"
#include "spirv/shot_balance_comp.h"
#include "vk/compute.h"
#include "vk/context.h"
#include "vk/timer.h"

namespace luz {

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
                                     std::span<const uint8_t> canShoot) {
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
