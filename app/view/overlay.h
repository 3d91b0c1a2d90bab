// luz view's overlay: Dear ImGui (Debian's libimgui-dev 1.86 with its GLFW and Vulkan backends)
// drawn last in the swapchain's render pass. The panel shows the frame and solve figures and
// returns what the user changed; the caller owns every setting.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

#include "vk/handle.h"
#include "view/live_solver.h"

namespace luz::vk {
class Context;
}

namespace luz::view {

class Window;
class Swapchain;

// What the panel shows.
struct PanelInfo {
    double frameMs = 0.0;                 // median of the last frames
    LiveSolverStats solve;
    std::vector<std::pair<std::string, double>> stageMs;  // GPU and CPU time per stage, this frame
    uint32_t width = 0, height = 0;
    std::string device;
    std::string lastScreenshot;
    bool rayOnGpu = false;
    size_t rayPixels = 0;                   // pixels the reflection pass replaced, last frame
    std::vector<std::string> emitterNames;  // emissive materials, in emissionScale order
    size_t elements = 0;                    // --subdivide-threshold: the elements shown (0: patches)
};

// What the user can change (read and written by the panel).
struct PanelControls {
    bool reflections = false;
    bool wireframe = false;
    bool autoExposure = true;
    float exposure = 1.0f;
    bool paused = false;
    std::vector<float> emissionScale;  // per emitter of PanelInfo::emitterNames
    // One-shot requests, set by buttons.
    bool restart = false, screenshot = false, emissionChanged = false, printCamera = false;
};

class Overlay {
public:
    Overlay(vk::Context& context, Window& window, const Swapchain& swapchain);
    ~Overlay();
    Overlay(const Overlay&) = delete;
    Overlay& operator=(const Overlay&) = delete;

    void onSwapchainRecreated(const Swapchain& swapchain);
    // Starts an ImGui frame and builds the panel.
    void build(const PanelInfo& info, PanelControls& controls);
    // Inside the swapchain render pass.
    void record(VkCommandBuffer cmd);
    bool wantsMouse() const;
    bool wantsKeyboard() const;

private:
    vk::DescriptorPool pool_;
};

}  // namespace luz::view
