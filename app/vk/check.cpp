// Turns a failed Vulkan call into a luz::Error that names it.
#include "vk/check.h"

#include <filesystem>

#include "core/strings.h"

namespace luz::vk {

void throwVkError(VkResult result, const char* call, const char* file, int line) {
    const std::string where = std::filesystem::path(file).filename().string();
    if (result == VK_ERROR_DEVICE_LOST)
        throw Error(strf("Vulkan device lost during %s (%s:%d)", call, where.c_str(), line));
    if (result == VK_ERROR_OUT_OF_DEVICE_MEMORY || result == VK_ERROR_OUT_OF_HOST_MEMORY)
        throw Error(strf("out of memory (%s) in %s (%s:%d)", string_VkResult(result), call, where.c_str(), line));
    throw Error(strf("Vulkan call %s failed with %s (%s:%d)", call, string_VkResult(result), where.c_str(), line));
}

}  // namespace luz::vk
