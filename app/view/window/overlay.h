// luz view's overlay: Dear ImGui (Debian's libimgui-dev 1.86 with its GLFW and Vulkan backends)
// drawn last in the swapchain's render pass. The panel shows the frame and solve figures and
// returns what the user changed; the caller owns every setting (view/window/overlay_panel.h).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

#include "vk/handle.h"
#include "view/window/overlay_panel.h"

namespace luz::vk {
class Context;
}

namespace luz::view {

class Window;
class Swapchain;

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
