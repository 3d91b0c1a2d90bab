// GPU timestamps for any stage: write a pair of queries around the work, read milliseconds after
// the submission's fence. Devices without timestamps report nothing rather than fail.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "vk/handle.h"

namespace luz::vk {

class Context;

class GpuTimer {
public:
    GpuTimer(const Context& context, uint32_t maxScopes = 64);

    // Resets the pool (record before any begin in this command buffer).
    void reset(VkCommandBuffer cmd);
    // Returns a scope index to pass to end().
    uint32_t begin(VkCommandBuffer cmd, const std::string& name);
    void end(VkCommandBuffer cmd, uint32_t scope);

    struct Scope {
        std::string name;
        double milliseconds = 0.0;
    };
    // Reads the scopes written since reset(); call after the submission completed.
    std::vector<Scope> read() const;
    bool available() const { return available_; }

private:
    VkDevice device_ = VK_NULL_HANDLE;
    QueryPool pool_;
    uint32_t maxScopes_ = 0;
    double periodNs_ = 1.0;
    bool available_ = false;
    std::vector<std::string> names_;
};

}  // namespace luz::vk
