// Every shooter's receiver factors on the device (see shooter_factors_gpu.h).
#include "radiosity/form_factors/gpu/shooter_factors_gpu.h"

#include <algorithm>

#include "shared/progressive_gpu.h"
#include "spirv/progressive_factors_comp.h"
#include "vk/compute.h"
#include "vk/context.h"
#include "vk/timer.h"

namespace luz {

ShooterFactorsGpu makeShooterFactors(vk::Context& context, const vk::Buffer& shooters, uint32_t shooterCount,
                                     const vk::Buffer& receivers, uint32_t receiverCount, const vk::Buffer& polygons,
                                     const vk::Buffer& rows, const vk::Buffer& coverage, const vk::Buffer& first,
                                     bool elements, float rowUnit, float specularCap, double* gpuMs,
                                     const vk::Buffer* through,
                                     const vk::Buffer* channelThrough) {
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
    for (uint32_t done = 0; done < shooterCount; done += perSubmit) {
        const uint32_t count = std::min(perSubmit, shooterCount - done);
        context.submitAndWait("receiver factors of the shooters", [&](VkCommandBuffer cmd) {
            timer.reset(cmd);
            const uint32_t scope = timer.begin(cmd, "shooter factors");
            const shared::FactorBatchPush push{receiverCount, shooterCount, done, flags, rowUnit, specularCap, 0, 0};
            kernel.dispatch(cmd, set, &push, count);
            timer.end(cmd, scope);
            vk::computeBarrier(cmd);
        });
        if (gpuMs)
            for (const auto& s : timer.read()) *gpuMs += s.milliseconds;
    }
    return out;
}

}  // namespace luz
