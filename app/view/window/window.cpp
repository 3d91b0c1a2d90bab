// The GLFW window and its Vulkan surface.
#include "view/window/window.h"

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>

#include <algorithm>
#include <cstdlib>
#include <utility>

#include "core/error.h"
#include "vk/check.h"

namespace luz::view {
namespace {

std::string lastGlfwError;

void onGlfwError(int code, const char* description) {
    lastGlfwError = std::string(description ? description : "unknown") + " (GLFW error " + std::to_string(code) + ")";
}

Window& owner(GLFWwindow* window) { return *static_cast<Window*>(glfwGetWindowUserPointer(window)); }

}  // namespace

void Window::framebufferSizeCallback(GLFWwindow* window, int, int) { owner(window).resized_ = true; }

// Installed before the overlay's ImGui backend, which chains to it (imgui_impl_glfw keeps the
// previous callbacks and calls them), so the panel and the viewer both see every event.
void Window::keyCallback(GLFWwindow* window, int key, int, int action, int) { owner(window).onKey(key, action); }

void Window::focusCallback(GLFWwindow* window, int focused) {
    if (!focused) owner(window).input_.releaseAll(now());
}

Window::Window(const std::string& title, uint32_t width, uint32_t height) {
    glfwSetErrorCallback(onGlfwError);
    if (!glfwInit()) {
        const char* display = std::getenv("DISPLAY");
        throw Error("cannot open a window: " + lastGlfwError +
                    (display && *display ? std::string(" (DISPLAY=") + display + ")"
                                         : std::string(" (DISPLAY is not set: run under X, or xvfb-run -a)")));
    }
    if (!glfwVulkanSupported()) {
        glfwTerminate();
        throw Error("cannot open a window: GLFW finds no Vulkan loader: " + lastGlfwError);
    }
    glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
    glfwWindowHint(GLFW_RESIZABLE, GLFW_TRUE);
    window_ = glfwCreateWindow(int(width), int(height), title.c_str(), nullptr, nullptr);
    if (!window_) {
        glfwTerminate();
        throw Error("cannot open a " + std::to_string(width) + " x " + std::to_string(height) + " window: " + lastGlfwError);
    }
    glfwSetWindowUserPointer(window_, this);
    glfwSetFramebufferSizeCallback(window_, framebufferSizeCallback);
    glfwSetKeyCallback(window_, keyCallback);
    glfwSetWindowFocusCallback(window_, focusCallback);
    input_ = InputState(now());
}

Window::~Window() {
    if (window_) glfwDestroyWindow(window_);
    glfwTerminate();
}

std::vector<std::string> Window::requiredInstanceExtensions() {
    uint32_t count = 0;
    const char** names = glfwGetRequiredInstanceExtensions(&count);
    if (!names) throw Error("cannot open a window: GLFW reports no Vulkan surface extensions: " + lastGlfwError);
    return std::vector<std::string>(names, names + count);
}

bool Window::shouldClose() const { return glfwWindowShouldClose(window_); }
void Window::requestClose() { glfwSetWindowShouldClose(window_, GLFW_TRUE); }
void Window::pollEvents() { glfwPollEvents(); }

void Window::waitWhileMinimised() {
    for (VkExtent2D e = framebufferSize(); (e.width == 0 || e.height == 0) && !shouldClose(); e = framebufferSize())
        glfwWaitEventsTimeout(0.05);
}

VkExtent2D Window::framebufferSize() const {
    int w = 0, h = 0;
    glfwGetFramebufferSize(window_, &w, &h);
    return {uint32_t(std::max(w, 0)), uint32_t(std::max(h, 0))};
}

void Window::setSize(uint32_t width, uint32_t height) { glfwSetWindowSize(window_, int(width), int(height)); }
void Window::setTitle(const std::string& title) { glfwSetWindowTitle(window_, title.c_str()); }

bool Window::takeResized() { return std::exchange(resized_, false); }
KeyFrame Window::takeKeys() { return input_.take(now()); }
double Window::now() { return glfwGetTime(); }
void Window::onKey(int key, int action) { input_.onKey(key, action, now()); }

Surface::Surface(VkInstance instance, const Window& window) : instance_(instance) {
    VK_CHECK(glfwCreateWindowSurface(instance, window.handle(), nullptr, &surface_));
}

Surface::~Surface() {
    if (surface_) vkDestroySurfaceKHR(instance_, surface_, nullptr);
}

}  // namespace luz::view
