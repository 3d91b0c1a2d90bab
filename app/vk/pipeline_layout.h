// Pipeline layouts, made in one place (every compute and graphics pipeline of luz needs one).
#pragma once

#include <span>

#include "vk/handle.h"

namespace luz::vk {

// A pipeline layout over `setLayouts` (set k = setLayouts[k]) with `pushRanges`; either may be empty.
PipelineLayout makePipelineLayout(VkDevice device, std::span<const VkDescriptorSetLayout> setLayouts,
                                  std::span<const VkPushConstantRange> pushRanges);

}  // namespace luz::vk
