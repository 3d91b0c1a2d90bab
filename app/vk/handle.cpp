// Shader modules from embedded SPIR-V.
#include "vk/handle.h"

#include "vk/check.h"

namespace luz::vk {

ShaderModule makeShaderModule(VkDevice device, const uint32_t* code, size_t words) {
    VkShaderModuleCreateInfo info{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    info.codeSize = words * sizeof(uint32_t);
    info.pCode = code;
    VkShaderModule module = VK_NULL_HANDLE;
    VK_CHECK(vkCreateShaderModule(device, &info, nullptr, &module));
    return ShaderModule(device, module);
}

}  // namespace luz::vk
