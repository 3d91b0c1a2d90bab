// The Vulkan context: instance, validation, device selection with reasons, bounded submission.
#include "vk/context.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "core/error.h"
#include "core/log.h"
#include "core/strings.h"
#include "vk/check.h"

namespace luz::vk {
namespace {

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";
constexpr uint32_t kMinApiVersion = VK_API_VERSION_1_2;

bool envFlag(const char* name) {
    const char* v = std::getenv(name);
    return v && *v && std::strcmp(v, "0") != 0;
}

bool hasLayer(const char* name) {
    uint32_t count = 0;
    vkEnumerateInstanceLayerProperties(&count, nullptr);
    std::vector<VkLayerProperties> layers(count);
    vkEnumerateInstanceLayerProperties(&count, layers.data());
    return std::any_of(layers.begin(), layers.end(),
                       [&](const VkLayerProperties& l) { return std::strcmp(l.layerName, name) == 0; });
}

std::vector<std::string> deviceExtensions(VkPhysicalDevice device) {
    uint32_t count = 0;
    vkEnumerateDeviceExtensionProperties(device, nullptr, &count, nullptr);
    std::vector<VkExtensionProperties> props(count);
    vkEnumerateDeviceExtensionProperties(device, nullptr, &count, props.data());
    std::vector<std::string> names;
    for (const auto& p : props) names.emplace_back(p.extensionName);
    return names;
}

bool contains(const std::vector<std::string>& names, const char* name) {
    return std::find(names.begin(), names.end(), name) != names.end();
}

int typeScore(VkPhysicalDeviceType type) {
    switch (type) {
        case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return 400;
        case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return 300;
        case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return 200;
        case VK_PHYSICAL_DEVICE_TYPE_CPU: return 100;  // lavapipe: accepted, never rejected
        default: return 50;
    }
}

// Graphics + compute queue family, or UINT32_MAX.
uint32_t findQueueFamily(VkPhysicalDevice device, uint32_t* timestampBits) {
    uint32_t count = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(device, &count, nullptr);
    std::vector<VkQueueFamilyProperties> families(count);
    vkGetPhysicalDeviceQueueFamilyProperties(device, &count, families.data());
    for (uint32_t i = 0; i < count; ++i) {
        const VkQueueFlags need = VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT;
        if ((families[i].queueFlags & need) == need) {
            if (timestampBits) *timestampBits = families[i].timestampValidBits;
            return i;
        }
    }
    return UINT32_MAX;
}

DeviceReport inspect(VkPhysicalDevice device, uint32_t index, const ContextOptions& options) {
    DeviceReport r;
    r.index = index;
    VkPhysicalDeviceDriverProperties driver{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES};
    VkPhysicalDeviceProperties2 props{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2, &driver};
    vkGetPhysicalDeviceProperties2(device, &props);
    r.name = props.properties.deviceName;
    r.type = props.properties.deviceType;
    r.apiVersion = props.properties.apiVersion;
    r.driver = std::string(driver.driverName) + " " + driver.driverInfo;
    r.timestampPeriodNs = props.properties.limits.timestampPeriod;
    r.maxImageDimension2D = props.properties.limits.maxImageDimension2D;

    VkPhysicalDeviceMemoryProperties memory;
    vkGetPhysicalDeviceMemoryProperties(device, &memory);
    for (uint32_t i = 0; i < memory.memoryHeapCount; ++i)
        if (memory.memoryHeaps[i].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT) r.deviceLocalBytes += memory.memoryHeaps[i].size;

    const auto extensions = deviceExtensions(device);
    VkPhysicalDeviceShaderAtomicFloatFeaturesEXT atomicFloat{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SHADER_ATOMIC_FLOAT_FEATURES_EXT};
    VkPhysicalDeviceVulkan11Features v11{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_1_FEATURES};
    if (contains(extensions, VK_EXT_SHADER_ATOMIC_FLOAT_EXTENSION_NAME)) v11.pNext = &atomicFloat;
    VkPhysicalDeviceVulkan12Features v12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES, &v11};
    VkPhysicalDeviceFeatures2 features{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2,
                                       props.properties.apiVersion >= VK_API_VERSION_1_2 ? (void*)&v12 : (void*)&v11};
    vkGetPhysicalDeviceFeatures2(device, &features);
    r.int64Atomics = features.features.shaderInt64 && v12.shaderBufferInt64Atomics;
    r.float64 = features.features.shaderFloat64;
    r.geometryShader = features.features.geometryShader;
    r.fragmentStoresAndAtomics = features.features.fragmentStoresAndAtomics;
    r.multiview = v11.multiview;
    r.atomicFloatAdd = atomicFloat.shaderBufferFloat32AtomicAdd;

    uint32_t timestampBits = 0;
    const uint32_t family = findQueueFamily(device, &timestampBits);
    r.timestamps = family != UINT32_MAX && timestampBits > 0 && props.properties.limits.timestampComputeAndGraphics;

    r.score = typeScore(r.type);
    if (r.apiVersion < kMinApiVersion) r.rejectReasons.push_back("Vulkan 1.2 or newer is required");
    if (family == UINT32_MAX) r.rejectReasons.push_back("no queue family with both graphics and compute");
    if (options.swapchain && !contains(extensions, VK_KHR_SWAPCHAIN_EXTENSION_NAME))
        r.rejectReasons.push_back("no VK_KHR_swapchain");
    if (!r.rejectReasons.empty()) r.score = -1;
    return r;
}

VkInstance createInstance(const ContextOptions& options, bool validation) {
    VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
    app.pApplicationName = "luz";
    app.applicationVersion = VK_MAKE_VERSION(0, 1, 0);
    app.pEngineName = "luz";
    app.apiVersion = VK_API_VERSION_1_2;

    std::vector<const char*> extensions;
    for (const auto& e : options.instanceExtensions) extensions.push_back(e.c_str());
    std::vector<const char*> layers;
    if (validation) {
        if (!hasLayer(kValidationLayer))
            throw Error(strf("validation was requested but %s is not installed "
                             "(Debian package vulkan-validationlayers)", kValidationLayer));
        layers.push_back(kValidationLayer);
        extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
    }
    VkInstanceCreateInfo info{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
    info.pApplicationInfo = &app;
    info.enabledLayerCount = uint32_t(layers.size());
    info.ppEnabledLayerNames = layers.data();
    info.enabledExtensionCount = uint32_t(extensions.size());
    info.ppEnabledExtensionNames = extensions.data();

    VkValidationFeatureEnableEXT enables[] = {VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT};
    VkValidationFeaturesEXT features{VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT};
    if (validation && options.synchronizationValidation) {
        features.enabledValidationFeatureCount = 1;
        features.pEnabledValidationFeatures = enables;
        info.pNext = &features;
    }
    VkInstance instance = VK_NULL_HANDLE;
    const VkResult result = vkCreateInstance(&info, nullptr, &instance);
    if (result == VK_ERROR_INCOMPATIBLE_DRIVER)
        throw Error("no Vulkan driver found (install mesa-vulkan-drivers for lavapipe)");
    VK_CHECK(result);
    return instance;
}

std::vector<VkPhysicalDevice> physicalDevices(VkInstance instance) {
    uint32_t count = 0;
    VK_CHECK(vkEnumeratePhysicalDevices(instance, &count, nullptr));
    std::vector<VkPhysicalDevice> devices(count);
    VK_CHECK(vkEnumeratePhysicalDevices(instance, &count, devices.data()));
    return devices;
}

// The device the options ask for, or the best usable one; throws with every device's reasons.
uint32_t pickDevice(const std::vector<DeviceReport>& reports, const std::string& override) {
    if (reports.empty()) throw Error("no Vulkan device found (install mesa-vulkan-drivers for lavapipe)");
    if (!override.empty()) {
        char* end = nullptr;
        const unsigned long index = std::strtoul(override.c_str(), &end, 10);
        for (const auto& r : reports) {
            const bool match = (end && *end == '\0') ? r.index == index : r.name.find(override) != std::string::npos;
            if (!match) continue;
            if (r.score < 0) throw Error("Vulkan device '" + r.name + "' cannot be used: " + r.rejectReasons.front());
            return r.index;
        }
        throw Error("no Vulkan device matches '" + override + "' (see `luz info`)");
    }
    int best = -1;
    uint32_t bestIndex = 0;
    for (const auto& r : reports)
        if (r.score > best) best = r.score, bestIndex = r.index;
    if (best < 0) {
        std::string why;
        for (const auto& r : reports) why += " " + r.name + ": " + r.rejectReasons.front() + ";";
        throw Error("no usable Vulkan device:" + why);
    }
    return bestIndex;
}

}  // namespace

const char* deviceTypeName(VkPhysicalDeviceType type) {
    switch (type) {
        case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return "discrete GPU";
        case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return "integrated GPU";
        case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return "virtual GPU";
        case VK_PHYSICAL_DEVICE_TYPE_CPU: return "CPU";
        default: return "other";
    }
}

ContextOptions ContextOptions::fromEnvironment() {
    ContextOptions o;
    o.validation = envFlag("LUZ_VALIDATION");
    if (const char* d = std::getenv("LUZ_DEVICE")) o.device = d;
    return o;
}

VKAPI_ATTR VkBool32 VKAPI_CALL Context::debugCallback(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                      VkDebugUtilsMessageTypeFlagsEXT,
                                                      const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
    auto* self = static_cast<Context*>(user);
    if (severity >= VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) {
        self->validationErrors_.fetch_add(1);
        std::fprintf(stderr, "luz: validation error: %s\n", data->pMessage);
    } else if (severity >= VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT) {
        std::fprintf(stderr, "luz: validation warning: %s\n", data->pMessage);
    }
    return VK_FALSE;
}

std::vector<DeviceReport> Context::listDevices(const ContextOptions& options) {
    VkInstance instance = createInstance(options, false);
    std::vector<DeviceReport> reports;
    try {
        const auto devices = physicalDevices(instance);
        for (uint32_t i = 0; i < devices.size(); ++i) reports.push_back(inspect(devices[i], i, options));
    } catch (...) {
        vkDestroyInstance(instance, nullptr);
        throw;
    }
    vkDestroyInstance(instance, nullptr);
    return reports;
}

Context::Context(const ContextOptions& options) : validation_(options.validation) {
    if (const char* t = std::getenv("LUZ_FENCE_TIMEOUT_MS")) fenceTimeoutNs_ = std::strtoull(t, nullptr, 10) * 1'000'000ull;
    instance_ = createInstance(options, validation_);
    try {
        if (validation_) {
            VkDebugUtilsMessengerCreateInfoEXT info{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
            info.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
            info.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                               VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
            info.pfnUserCallback = &Context::debugCallback;
            info.pUserData = this;
            auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
                vkGetInstanceProcAddr(instance_, "vkCreateDebugUtilsMessengerEXT"));
            if (!create) throw Error("validation layer loaded but vkCreateDebugUtilsMessengerEXT is missing");
            VK_CHECK(create(instance_, &info, nullptr, &messenger_));
        }
        const auto devices = physicalDevices(instance_);
        std::vector<DeviceReport> reports;
        for (uint32_t i = 0; i < devices.size(); ++i) reports.push_back(inspect(devices[i], i, options));
        const uint32_t chosen = pickDevice(reports, options.device);
        physicalDevice_ = devices[chosen];
        report_ = reports[chosen];
        vkGetPhysicalDeviceProperties(physicalDevice_, &properties_);
        vkGetPhysicalDeviceMemoryProperties(physicalDevice_, &memoryProperties_);
        queueFamily_ = findQueueFamily(physicalDevice_, nullptr);

        const float priority = 1.0f;
        VkDeviceQueueCreateInfo queueInfo{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
        queueInfo.queueFamilyIndex = queueFamily_;
        queueInfo.queueCount = 1;
        queueInfo.pQueuePriorities = &priority;

        const auto available = deviceExtensions(physicalDevice_);
        std::vector<const char*> extensions;
        if (options.swapchain) extensions.push_back(VK_KHR_SWAPCHAIN_EXTENSION_NAME);
        VkPhysicalDeviceShaderAtomicFloatFeaturesEXT atomicFloat{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SHADER_ATOMIC_FLOAT_FEATURES_EXT};
        VkPhysicalDeviceVulkan11Features v11{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_1_FEATURES};
        VkPhysicalDeviceVulkan12Features v12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES, &v11};
        if (report_.atomicFloatAdd) {
            extensions.push_back(VK_EXT_SHADER_ATOMIC_FLOAT_EXTENSION_NAME);
            atomicFloat.shaderBufferFloat32AtomicAdd = VK_TRUE;
            v11.pNext = &atomicFloat;
        }
        v11.multiview = report_.multiview;
        VkPhysicalDeviceFeatures2 features{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &v12};
        features.features.shaderFloat64 = report_.float64;
        features.features.geometryShader = report_.geometryShader;
        features.features.fragmentStoresAndAtomics = report_.fragmentStoresAndAtomics;
        features.features.shaderInt64 = report_.int64Atomics;
        v12.shaderBufferInt64Atomics = report_.int64Atomics;

        VkDeviceCreateInfo deviceInfo{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO, &features};
        deviceInfo.queueCreateInfoCount = 1;
        deviceInfo.pQueueCreateInfos = &queueInfo;
        deviceInfo.enabledExtensionCount = uint32_t(extensions.size());
        deviceInfo.ppEnabledExtensionNames = extensions.data();
        VK_CHECK(vkCreateDevice(physicalDevice_, &deviceInfo, nullptr, &device_));
        vkGetDeviceQueue(device_, queueFamily_, 0, &queue_);

        VkCommandPoolCreateInfo poolInfo{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
        poolInfo.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
        poolInfo.queueFamilyIndex = queueFamily_;
        VK_CHECK(vkCreateCommandPool(device_, &poolInfo, nullptr, &commandPool_));
        VkFenceCreateInfo fenceInfo{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
        VK_CHECK(vkCreateFence(device_, &fenceInfo, nullptr, &fence_));
    } catch (...) {
        destroy();
        throw;
    }
}

Context::~Context() { destroy(); }

void Context::destroy() {
    if (device_) {
        // No vkDeviceWaitIdle (an unbounded wait): every submission was waited on with the finite
        // fence timeout before its resources could go, and a hung one ended the process there.
        if (fence_) vkDestroyFence(device_, fence_, nullptr);
        if (commandPool_) vkDestroyCommandPool(device_, commandPool_, nullptr);
        vkDestroyDevice(device_, nullptr);
        device_ = VK_NULL_HANDLE;
    }
    if (messenger_) {
        auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
            vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
        if (destroy) destroy(instance_, messenger_, nullptr);
        messenger_ = VK_NULL_HANDLE;
    }
    if (instance_) vkDestroyInstance(instance_, nullptr);
    instance_ = VK_NULL_HANDLE;
}

void Context::noteAllocation(int64_t bytes) const {
    const int64_t now = liveBytes_.fetch_add(bytes) + bytes;
    uint64_t peak = peakBytes_.load();
    while (now > 0 && uint64_t(now) > peak && !peakBytes_.compare_exchange_weak(peak, uint64_t(now))) {
    }
}

uint32_t Context::findMemoryType(uint32_t typeBits, VkMemoryPropertyFlags properties) const {
    for (uint32_t i = 0; i < memoryProperties_.memoryTypeCount; ++i)
        if ((typeBits & (1u << i)) && (memoryProperties_.memoryTypes[i].propertyFlags & properties) == properties) return i;
    throw Error(strf("no Vulkan memory type with properties 0x%x on %s", properties, report_.name.c_str()));
}

VkCommandBuffer Context::beginOneShot() {
    VkCommandBufferAllocateInfo alloc{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    alloc.commandPool = commandPool_;
    alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    alloc.commandBufferCount = 1;
    VkCommandBuffer cmd = VK_NULL_HANDLE;
    VK_CHECK(vkAllocateCommandBuffers(device_, &alloc, &cmd));
    VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    VK_CHECK(vkBeginCommandBuffer(cmd, &begin));
    return cmd;
}

void Context::freeOneShot(VkCommandBuffer cmd) { vkFreeCommandBuffers(device_, commandPool_, 1, &cmd); }

void Context::endOneShotAndWait(VkCommandBuffer cmd, const char* stage) {
    struct Free {
        Context* self;
        VkCommandBuffer cmd;
        ~Free() { self->freeOneShot(cmd); }
    } freeOnExit{this, cmd};
    VK_CHECK(vkEndCommandBuffer(cmd));
    VK_CHECK(vkResetFences(device_, 1, &fence_));
    VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
    submit.commandBufferCount = 1;
    submit.pCommandBuffers = &cmd;
    VK_CHECK(vkQueueSubmit(queue_, 1, &submit, fence_));
    waitFence(fence_, stage);
}

void Context::waitFence(VkFence fence, const char* stage) const {
    const VkResult result = vkWaitForFences(device_, 1, &fence, VK_TRUE, fenceTimeoutNs_);
    if (result == VK_TIMEOUT) {
        const std::string message = strf("%s: GPU work did not finish within %.0f ms on %s", stage, fenceTimeoutNs_ / 1e6,
                                         report_.name.c_str());
        // Unwinding destroys buffers and images the late work still uses: give it a bounded grace
        // period to finish first. If it does not (a hung device), leave without destroying anything
        // rather than crash or hang: nothing partial has been written (outputs are renamed last).
        const uint64_t grace = std::max<uint64_t>(fenceTimeoutNs_, 2'000'000'000ull);
        if (vkWaitForFences(device_, 1, &fence, VK_TRUE, grace) == VK_SUCCESS) throw Error(message);
        std::fprintf(stderr, "luz: %s (still running after a further %.0f ms; exiting)\n", message.c_str(), grace / 1e6);
        std::_Exit(1);
    }
    if (result == VK_ERROR_DEVICE_LOST) throw Error(strf("%s: Vulkan device lost (%s)", stage, report_.name.c_str()));
    VK_CHECK(result);
}

}  // namespace luz::vk
