// The window's swapchain and present render pass.
#include "view/window/swapchain.h"

#include <algorithm>

#include "core/error.h"
#include "core/log.h"
#include "vk/check.h"
#include "vk/context.h"

namespace luz::view {
namespace {

VkSurfaceFormatKHR chooseFormat(VkPhysicalDevice device, VkSurfaceKHR surface) {
    uint32_t count = 0;
    VK_CHECK(vkGetPhysicalDeviceSurfaceFormatsKHR(device, surface, &count, nullptr));
    std::vector<VkSurfaceFormatKHR> formats(count);
    VK_CHECK(vkGetPhysicalDeviceSurfaceFormatsKHR(device, surface, &count, formats.data()));
    if (formats.empty()) throw Error("the window surface offers no image formats");
    for (VkFormat wanted : {VK_FORMAT_B8G8R8A8_SRGB, VK_FORMAT_R8G8B8A8_SRGB})
        for (const auto& f : formats)
            if (f.format == wanted && f.colorSpace == VK_COLOR_SPACE_SRGB_NONLINEAR_KHR) return f;
    return formats.front();
}

VkPresentModeKHR choosePresentMode(VkPhysicalDevice device, VkSurfaceKHR surface, bool vsync) {
    if (vsync) return VK_PRESENT_MODE_FIFO_KHR;  // always supported
    uint32_t count = 0;
    VK_CHECK(vkGetPhysicalDeviceSurfacePresentModesKHR(device, surface, &count, nullptr));
    std::vector<VkPresentModeKHR> modes(count);
    VK_CHECK(vkGetPhysicalDeviceSurfacePresentModesKHR(device, surface, &count, modes.data()));
    for (VkPresentModeKHR wanted : {VK_PRESENT_MODE_IMMEDIATE_KHR, VK_PRESENT_MODE_MAILBOX_KHR})
        if (std::find(modes.begin(), modes.end(), wanted) != modes.end()) return wanted;
    log::warn("--no-vsync: the surface offers only FIFO presentation; frames stay at the display's rate");
    return VK_PRESENT_MODE_FIFO_KHR;
}

vk::RenderPass makePresentPass(VkDevice device, VkFormat format) {
    VkAttachmentDescription color{};
    color.format = format;
    color.samples = VK_SAMPLE_COUNT_1_BIT;
    color.loadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;  // a full-screen triangle covers every pixel
    color.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    color.stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
    color.stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    color.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    color.finalLayout = VK_IMAGE_LAYOUT_PRESENT_SRC_KHR;
    VkAttachmentReference ref{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
    VkSubpassDescription subpass{};
    subpass.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
    subpass.colorAttachmentCount = 1;
    subpass.pColorAttachments = &ref;
    // The acquire semaphore is waited at colour output: the layout change must wait for it too.
    VkSubpassDependency dependency{};
    dependency.srcSubpass = VK_SUBPASS_EXTERNAL;
    dependency.dstSubpass = 0;
    dependency.srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
    dependency.dstStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
    dependency.dstAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_COLOR_ATTACHMENT_READ_BIT;
    VkRenderPassCreateInfo info{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
    info.attachmentCount = 1;
    info.pAttachments = &color;
    info.subpassCount = 1;
    info.pSubpasses = &subpass;
    info.dependencyCount = 1;
    info.pDependencies = &dependency;
    VkRenderPass pass = VK_NULL_HANDLE;
    VK_CHECK(vkCreateRenderPass(device, &info, nullptr, &pass));
    return vk::RenderPass(device, pass);
}

}  // namespace

Semaphore makeSemaphore(VkDevice device) {
    VkSemaphoreCreateInfo info{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
    VkSemaphore s = VK_NULL_HANDLE;
    VK_CHECK(vkCreateSemaphore(device, &info, nullptr, &s));
    return Semaphore(device, s);
}

Swapchain::Swapchain(vk::Context& context, VkSurfaceKHR surface, VkExtent2D extent, bool vsync)
    : context_(context), surface_(surface), vsync_(vsync) {
    VkBool32 supported = VK_FALSE;
    VK_CHECK(vkGetPhysicalDeviceSurfaceSupportKHR(context.physicalDevice(), context.queueFamily(), surface, &supported));
    if (!supported)
        throw Error("Vulkan device '" + context.report().name + "' cannot present to this window (try --vk-device)");
    const VkSurfaceFormatKHR f = chooseFormat(context.physicalDevice(), surface);
    format_ = f.format;
    srgb_ = format_ == VK_FORMAT_B8G8R8A8_SRGB || format_ == VK_FORMAT_R8G8B8A8_SRGB;
    presentMode_ = choosePresentMode(context.physicalDevice(), surface, vsync);
    renderPass_ = makePresentPass(context.device(), format_);
    create(extent, VK_NULL_HANDLE);
}

Swapchain::~Swapchain() {
    try {
        drainPresents();
    } catch (const std::exception&) {
        // A hung device: waitFence already reported it; tear down regardless.
    }
    framebuffers_.clear();
    views_.clear();
    if (swapchain_) vkDestroySwapchainKHR(context_.device(), swapchain_, nullptr);
}

void Swapchain::drainPresents() {
    // Presentation has no fence (before VK_EXT_swapchain_maintenance1): an empty submission after
    // the last present, waited on with the finite timeout, is the bounded way to know the
    // presents' semaphore waits are behind us before anything they use is destroyed.
    context_.submitAndWait("view present drain", [](VkCommandBuffer) {});
}

void Swapchain::recreate(VkExtent2D extent) {
    drainPresents();
    framebuffers_.clear();
    views_.clear();
    VkSwapchainKHR old = swapchain_;
    swapchain_ = VK_NULL_HANDLE;
    try {
        create(extent, old);
    } catch (...) {
        vkDestroySwapchainKHR(context_.device(), old, nullptr);
        throw;
    }
    vkDestroySwapchainKHR(context_.device(), old, nullptr);
    ++recreations_;
}

void Swapchain::create(VkExtent2D extent, VkSwapchainKHR old) {
    const VkDevice device = context_.device();
    VkSurfaceCapabilitiesKHR caps;
    VK_CHECK(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(context_.physicalDevice(), surface_, &caps));
    if (caps.currentExtent.width != UINT32_MAX) extent = caps.currentExtent;
    extent.width = std::clamp(extent.width, std::max(caps.minImageExtent.width, 1u), std::max(caps.maxImageExtent.width, 1u));
    extent.height = std::clamp(extent.height, std::max(caps.minImageExtent.height, 1u), std::max(caps.maxImageExtent.height, 1u));
    extent_ = extent;
    uint32_t count = caps.minImageCount + 1;
    if (caps.maxImageCount) count = std::min(count, caps.maxImageCount);
    minImageCount_ = std::max(caps.minImageCount, 2u);

    VkSwapchainCreateInfoKHR info{VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR};
    info.surface = surface_;
    info.minImageCount = count;
    info.imageFormat = format_;
    info.imageColorSpace = VK_COLOR_SPACE_SRGB_NONLINEAR_KHR;
    info.imageExtent = extent_;
    info.imageArrayLayers = 1;
    info.imageUsage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT;
    info.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
    info.preTransform = (caps.supportedTransforms & VK_SURFACE_TRANSFORM_IDENTITY_BIT_KHR) ? VK_SURFACE_TRANSFORM_IDENTITY_BIT_KHR
                                                                                             : caps.currentTransform;
    info.compositeAlpha = (caps.supportedCompositeAlpha & VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR)
                              ? VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR
                              : VkCompositeAlphaFlagBitsKHR(caps.supportedCompositeAlpha & -caps.supportedCompositeAlpha);
    info.presentMode = presentMode_;
    info.clipped = VK_TRUE;
    info.oldSwapchain = old;
    VK_CHECK(vkCreateSwapchainKHR(device, &info, nullptr, &swapchain_));

    uint32_t n = 0;
    VK_CHECK(vkGetSwapchainImagesKHR(device, swapchain_, &n, nullptr));
    images_.resize(n);
    VK_CHECK(vkGetSwapchainImagesKHR(device, swapchain_, &n, images_.data()));
    for (VkImage image : images_) {
        VkImageViewCreateInfo viewInfo{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
        viewInfo.image = image;
        viewInfo.viewType = VK_IMAGE_VIEW_TYPE_2D;
        viewInfo.format = format_;
        viewInfo.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
        VkImageView view = VK_NULL_HANDLE;
        VK_CHECK(vkCreateImageView(device, &viewInfo, nullptr, &view));
        views_.emplace_back(device, view);
        VkFramebufferCreateInfo fb{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
        fb.renderPass = renderPass_;
        fb.attachmentCount = 1;
        fb.pAttachments = &view;
        fb.width = extent_.width;
        fb.height = extent_.height;
        fb.layers = 1;
        VkFramebuffer framebuffer = VK_NULL_HANDLE;
        VK_CHECK(vkCreateFramebuffer(device, &fb, nullptr, &framebuffer));
        framebuffers_.emplace_back(device, framebuffer);
        // Kept across recreations (only added to): a semaphore a present still waits on is never
        // destroyed mid-run.
        if (renderFinished_.size() < framebuffers_.size()) renderFinished_.push_back(makeSemaphore(device));
    }
}

bool Swapchain::acquire(VkSemaphore acquired, uint32_t* index) {
    const VkResult r = vkAcquireNextImageKHR(context_.device(), swapchain_, context_.fenceTimeoutNs(), acquired,
                                             VK_NULL_HANDLE, index);
    if (r == VK_ERROR_OUT_OF_DATE_KHR) return false;
    if (r == VK_TIMEOUT || r == VK_NOT_READY)
        throw Error("the window's swapchain gave no image within " + std::to_string(context_.fenceTimeoutNs() / 1'000'000) +
                    " ms");
    if (r != VK_SUBOPTIMAL_KHR) VK_CHECK(r);
    return true;
}

bool Swapchain::present(uint32_t index) {
    VkSemaphore wait = renderFinished_[index];
    VkPresentInfoKHR info{VK_STRUCTURE_TYPE_PRESENT_INFO_KHR};
    info.waitSemaphoreCount = 1;
    info.pWaitSemaphores = &wait;
    info.swapchainCount = 1;
    info.pSwapchains = &swapchain_;
    info.pImageIndices = &index;
    const VkResult r = vkQueuePresentKHR(context_.queue(), &info);
    if (r == VK_ERROR_OUT_OF_DATE_KHR || r == VK_SUBOPTIMAL_KHR) return false;
    VK_CHECK(r);
    return true;
}

}  // namespace luz::view
