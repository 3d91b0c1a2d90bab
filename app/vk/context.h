// The Vulkan context: instance (with the Khronos validation layer and a debug messenger when
// asked), the physical device luz picks and why, one logical device with a graphics+compute queue,
// and bounded submission. Headless is the main path; CPU devices (lavapipe) are first-class.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

namespace luz::vk {

struct ContextOptions {
    // Khronos validation with a debug messenger; every error-severity message is counted and
    // printed. Default: on when the environment has LUZ_VALIDATION=1 (tests always set it).
    bool validation = false;
    // Also the layer's synchronization validation (VkValidationFeaturesEXT).
    bool synchronizationValidation = true;
    // Device override: an index into the physical-device list or a substring of its name.
    // Default: the environment's LUZ_DEVICE, else the best device by type.
    std::string device;
    // Extra instance extensions (the window's surface extensions).
    std::vector<std::string> instanceExtensions;
    bool swapchain = false;  // enable VK_KHR_swapchain on the device
    static ContextOptions fromEnvironment();
};

// What luz sees in one physical device and whether it would use it.
struct DeviceReport {
    uint32_t index = 0;
    std::string name;
    VkPhysicalDeviceType type = VK_PHYSICAL_DEVICE_TYPE_OTHER;
    uint32_t apiVersion = 0;
    std::string driver;
    uint64_t deviceLocalBytes = 0;
    bool float64 = false;
    bool geometryShader = false;
    bool multiview = false;
    bool atomicFloatAdd = false;
    bool fragmentStoresAndAtomics = false;
    bool int64Atomics = false;  // shaderInt64 and shaderBufferInt64Atomics (the hemicube's visibility buffer)
    bool timestamps = false;
    float timestampPeriodNs = 0.0f;
    uint32_t maxImageDimension2D = 0;
    int score = 0;                 // higher is preferred; < 0 means unusable
    std::vector<std::string> rejectReasons;
};

const char* deviceTypeName(VkPhysicalDeviceType type);

class Context {
public:
    explicit Context(const ContextOptions& options);
    ~Context();
    Context(const Context&) = delete;
    Context& operator=(const Context&) = delete;

    // Every physical device with its report (for `luz info`), without creating a device.
    static std::vector<DeviceReport> listDevices(const ContextOptions& options);

    VkInstance instance() const { return instance_; }
    VkPhysicalDevice physicalDevice() const { return physicalDevice_; }
    VkDevice device() const { return device_; }
    VkQueue queue() const { return queue_; }
    uint32_t queueFamily() const { return queueFamily_; }
    VkCommandPool commandPool() const { return commandPool_; }
    const DeviceReport& report() const { return report_; }
    const VkPhysicalDeviceProperties& properties() const { return properties_; }
    const VkPhysicalDeviceMemoryProperties& memoryProperties() const { return memoryProperties_; }
    bool validationEnabled() const { return validation_; }

    // Error-severity validation messages seen so far (warnings are printed, not counted).
    uint32_t validationErrors() const { return validationErrors_.load(); }

    // Device memory luz holds now and at most so far (Buffer and Image report to it).
    void noteAllocation(int64_t bytes) const;
    uint64_t peakDeviceBytes() const { return peakBytes_.load(); }

    // Index of a memory type with the given bits and properties; throws if none.
    uint32_t findMemoryType(uint32_t typeBits, VkMemoryPropertyFlags properties) const;

    // Records commands into a fresh primary command buffer, submits it and waits with a finite
    // timeout (fenceTimeoutNs). A timeout or device loss throws luz::Error naming `stage`.
    template <typename Record>
    void submitAndWait(const char* stage, Record&& record) {
        VkCommandBuffer cmd = beginOneShot();
        try {
            record(cmd);
        } catch (...) {
            freeOneShot(cmd);
            throw;
        }
        endOneShotAndWait(cmd, stage);
    }
    VkCommandBuffer beginOneShot();
    void endOneShotAndWait(VkCommandBuffer cmd, const char* stage);
    void freeOneShot(VkCommandBuffer cmd);

    // Finite wait for any GPU work (default 20 s; LUZ_FENCE_TIMEOUT_MS overrides, for tests).
    uint64_t fenceTimeoutNs() const { return fenceTimeoutNs_; }
    // Waits on a fence with the finite timeout; throws naming the stage on timeout (after a
    // bounded grace wait so unwinding never frees resources in use; a device that stays hung
    // ends the process with exit status 1) or on device loss.
    void waitFence(VkFence fence, const char* stage) const;

    static VKAPI_ATTR VkBool32 VKAPI_CALL debugCallback(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                        VkDebugUtilsMessageTypeFlagsEXT types,
                                                        const VkDebugUtilsMessengerCallbackDataEXT* data,
                                                        void* user);

private:
    void destroy();

    VkInstance instance_ = VK_NULL_HANDLE;
    VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
    VkPhysicalDevice physicalDevice_ = VK_NULL_HANDLE;
    VkDevice device_ = VK_NULL_HANDLE;
    VkQueue queue_ = VK_NULL_HANDLE;
    uint32_t queueFamily_ = 0;
    VkCommandPool commandPool_ = VK_NULL_HANDLE;
    VkFence fence_ = VK_NULL_HANDLE;
    VkPhysicalDeviceProperties properties_{};
    VkPhysicalDeviceMemoryProperties memoryProperties_{};
    DeviceReport report_;
    bool validation_ = false;
    uint64_t fenceTimeoutNs_ = 20'000'000'000ull;
    std::atomic<uint32_t> validationErrors_{0};
    mutable std::atomic<int64_t> liveBytes_{0};
    mutable std::atomic<uint64_t> peakBytes_{0};  // a wait timed out: work may still be in flight
};

}  // namespace luz::vk
