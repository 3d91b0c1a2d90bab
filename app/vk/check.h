// VK_CHECK: every Vulkan call's result checked in every build type, naming the call, file, line
// and the VkResult (an assert would vanish in Release).
#pragma once

#include <string>

#include <vulkan/vk_enum_string_helper.h>
#include <vulkan/vulkan.h>

#include "core/error.h"

namespace luz::vk {

[[noreturn]] void throwVkError(VkResult result, const char* call, const char* file, int line);

}  // namespace luz::vk

#define VK_CHECK(call)                                                      \
    do {                                                                    \
        VkResult luzVkResult_ = (call);                                     \
        if (luzVkResult_ != VK_SUCCESS)                                     \
            ::luz::vk::throwVkError(luzVkResult_, #call, __FILE__, __LINE__); \
    } while (false)
