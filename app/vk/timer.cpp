// GPU timestamp queries around stages.
#include "vk/timer.h"

#include "core/error.h"
#include "vk/check.h"
#include "vk/context.h"

namespace luz::vk {

GpuTimer::GpuTimer(const Context& context, uint32_t maxScopes)
    : device_(context.device()), maxScopes_(maxScopes), periodNs_(context.report().timestampPeriodNs),
      available_(context.report().timestamps) {
    if (!available_) return;
    VkQueryPoolCreateInfo info{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
    info.queryType = VK_QUERY_TYPE_TIMESTAMP;
    info.queryCount = 2 * maxScopes;
    VkQueryPool pool = VK_NULL_HANDLE;
    VK_CHECK(vkCreateQueryPool(device_, &info, nullptr, &pool));
    pool_ = QueryPool(device_, pool);
}

void GpuTimer::reset(VkCommandBuffer cmd) {
    names_.clear();
    if (available_) vkCmdResetQueryPool(cmd, pool_, 0, 2 * maxScopes_);
}

uint32_t GpuTimer::begin(VkCommandBuffer cmd, const std::string& name) {
    if (names_.size() >= maxScopes_) throw Error("GpuTimer: more than " + std::to_string(maxScopes_) + " scopes");
    const uint32_t scope = uint32_t(names_.size());
    names_.push_back(name);
    if (available_) vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, pool_, 2 * scope);
    return scope;
}

void GpuTimer::end(VkCommandBuffer cmd, uint32_t scope) {
    if (available_) vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, pool_, 2 * scope + 1);
}

std::vector<GpuTimer::Scope> GpuTimer::read() const {
    std::vector<Scope> scopes;
    if (!available_ || names_.empty()) return scopes;
    std::vector<uint64_t> ticks(2 * names_.size());
    VK_CHECK(vkGetQueryPoolResults(device_, pool_, 0, uint32_t(ticks.size()), ticks.size() * sizeof(uint64_t),
                                   ticks.data(), sizeof(uint64_t), VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
    for (size_t i = 0; i < names_.size(); ++i)
        scopes.push_back({names_[i], double(ticks[2 * i + 1] - ticks[2 * i]) * periodNs_ / 1e6});
    return scopes;
}

}  // namespace luz::vk
