// The `luz view` window: GLFW (no client API: Vulkan draws into it), its Vulkan surface, and the
// input and size events a frame needs. No display is a luz::Error naming the cause, not a crash.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

#include "view/input/input_state.h"

struct GLFWwindow;

namespace luz::view {

class Window {
public:
    // Throws luz::Error when GLFW cannot start (no X server / DISPLAY) or has no Vulkan loader.
    Window(const std::string& title, uint32_t width, uint32_t height);
    ~Window();
    Window(const Window&) = delete;
    Window& operator=(const Window&) = delete;

    // The instance extensions a surface for this window needs (VK_KHR_surface + the platform's).
    static std::vector<std::string> requiredInstanceExtensions();

    GLFWwindow* handle() const { return window_; }
    bool shouldClose() const;
    void requestClose();
    void pollEvents();
    // Blocks (bounded, in 50 ms steps while events arrive) while the window is minimised.
    void waitWhileMinimised();
    VkExtent2D framebufferSize() const;
    void setSize(uint32_t width, uint32_t height);
    void setTitle(const std::string& title);
    // True once after the framebuffer changed size (the swapchain must be recreated).
    bool takeResized();
    // The keys since the previous call, from GLFW's key callback (call after pollEvents).
    KeyFrame takeKeys();
    // GLFW's clock, the one the key events are stamped with (seconds).
    static double now();
    // The window layer's entry for one key event: GLFW's key callback calls it; tests may too.
    void onKey(int key, int action);

private:
    GLFWwindow* window_ = nullptr;
    bool resized_ = false;
    InputState input_;
    static void framebufferSizeCallback(GLFWwindow* window, int width, int height);
    static void keyCallback(GLFWwindow* window, int key, int scancode, int action, int mods);
    static void focusCallback(GLFWwindow* window, int focused);
};

// Owner of the window's VkSurfaceKHR (destroyed before the instance).
class Surface {
public:
    Surface(VkInstance instance, const Window& window);
    ~Surface();
    Surface(const Surface&) = delete;
    Surface& operator=(const Surface&) = delete;
    VkSurfaceKHR handle() const { return surface_; }

private:
    VkInstance instance_ = VK_NULL_HANDLE;
    VkSurfaceKHR surface_ = VK_NULL_HANDLE;
};

}  // namespace luz::view
