// luz view's Dear ImGui overlay (see overlay.h).
#include "view/overlay.h"

#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_vulkan.h>

#include "core/error.h"
#include "view/swapchain.h"
#include "view/window.h"
#include "vk/check.h"
#include "vk/context.h"

namespace luz::view {
namespace {

void checkImGuiVk(VkResult result) {
    if (result != VK_SUCCESS) throw Error(std::string("Dear ImGui's Vulkan backend: ") + string_VkResult(result));
}

}  // namespace

Overlay::Overlay(vk::Context& context, Window& window, const Swapchain& swapchain) {
    const VkDevice device = context.device();
    VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 4};
    VkDescriptorPoolCreateInfo poolInfo{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    poolInfo.flags = VK_DESCRIPTOR_POOL_CREATE_FREE_DESCRIPTOR_SET_BIT;
    poolInfo.maxSets = 4;
    poolInfo.poolSizeCount = 1;
    poolInfo.pPoolSizes = &size;
    VkDescriptorPool pool = VK_NULL_HANDLE;
    VK_CHECK(vkCreateDescriptorPool(device, &poolInfo, nullptr, &pool));
    pool_ = vk::DescriptorPool(device, pool);

    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;  // write no imgui.ini into the working directory
    ImGui::StyleColorsDark();
    ImGui_ImplGlfw_InitForVulkan(window.handle(), true);
    ImGui_ImplVulkan_InitInfo info{};
    info.Instance = context.instance();
    info.PhysicalDevice = context.physicalDevice();
    info.Device = device;
    info.QueueFamily = context.queueFamily();
    info.Queue = context.queue();
    info.DescriptorPool = pool_;
    info.Subpass = 0;
    info.MinImageCount = swapchain.minImageCount();
    info.ImageCount = std::max(swapchain.imageCount(), swapchain.minImageCount());
    info.MSAASamples = VK_SAMPLE_COUNT_1_BIT;
    info.CheckVkResultFn = checkImGuiVk;
    if (!ImGui_ImplVulkan_Init(&info, swapchain.renderPass())) throw Error("Dear ImGui's Vulkan backend did not start");
    context.submitAndWait("overlay fonts", [](VkCommandBuffer cmd) { ImGui_ImplVulkan_CreateFontsTexture(cmd); });
    ImGui_ImplVulkan_DestroyFontUploadObjects();
}

Overlay::~Overlay() {
    ImGui_ImplVulkan_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
}

void Overlay::onSwapchainRecreated(const Swapchain& swapchain) {
    ImGui_ImplVulkan_SetMinImageCount(swapchain.minImageCount());
}

bool Overlay::wantsMouse() const { return ImGui::GetIO().WantCaptureMouse; }
bool Overlay::wantsKeyboard() const { return ImGui::GetIO().WantCaptureKeyboard; }

void Overlay::build(const PanelInfo& info, PanelControls& c) {
    ImGui_ImplVulkan_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowBgAlpha(0.75f);
    ImGui::Begin("luz view", nullptr, ImGuiWindowFlags_AlwaysAutoResize);
    ImGui::Text("%.2f ms / frame (%.0f fps), %u x %u", info.frameMs, info.frameMs > 0 ? 1000.0 / info.frameMs : 0.0,
                info.width, info.height);
    ImGui::TextUnformatted(info.device.c_str());
    const LiveSolverStats& s = info.solve;
    ImGui::Separator();
    ImGui::Text("%s, %zu patches", s.solver.c_str(), s.patches);
    ImGui::Text("%s %u, %s %.3g", s.solver == "progressive" ? "shots" : "iterations", s.iterations, s.measureName.c_str(),
                s.measure);
    ImGui::Text("form-factor rows made %llu, remade %llu", (unsigned long long)s.rowsMade, (unsigned long long)s.rowsRemade);
    ImGui::Text("form factors %.2f s, solve %.2f s", s.formFactorSeconds, s.solveSeconds);
    ImGui::TextUnformatted(s.done ? (s.converged ? "converged" : "stopped (limit)") : s.paused ? "paused" : "solving...");
    if (ImGui::Button(c.paused ? "resume" : "pause")) c.paused = !c.paused;
    ImGui::SameLine();
    if (ImGui::Button("restart")) c.restart = true;
    for (size_t k = 0; k < info.emitterNames.size() && k < c.emissionScale.size(); ++k)
        if (ImGui::SliderFloat(("x " + info.emitterNames[k]).c_str(), &c.emissionScale[k], 0.0f, 4.0f, "%.2f"))
            c.emissionChanged = true;
    ImGui::Separator();
    for (const auto& [name, ms] : info.stageMs) ImGui::Text("%-18s %7.2f ms", name.c_str(), ms);
    ImGui::Separator();
    ImGui::Checkbox(info.rayOnGpu ? "reflections (GPU ray pass)" : "reflections (CPU ray pass)", &c.reflections);
    if (c.reflections) ImGui::Text("%zu specular pixels traced", info.rayPixels);
    ImGui::Checkbox(info.elements ? "element wireframe" : "patch wireframe", &c.wireframe);
    if (info.elements) ImGui::Text("%zu elements (adaptive subdivision)", info.elements);
    ImGui::Checkbox("auto exposure", &c.autoExposure);
    ImGui::SameLine();
    if (ImGui::SliderFloat("exposure", &c.exposure, 1e-3f, 1e3f, "%.3g", ImGuiSliderFlags_Logarithmic)) c.autoExposure = false;
    if (ImGui::Button("screenshot (EXR + PNG)")) c.screenshot = true;
    ImGui::SameLine();
    if (ImGui::Button("print camera")) c.printCamera = true;
    if (!info.lastScreenshot.empty()) ImGui::TextUnformatted(info.lastScreenshot.c_str());
    ImGui::End();
    ImGui::Render();
}

void Overlay::record(VkCommandBuffer cmd) { ImGui_ImplVulkan_RenderDrawData(ImGui::GetDrawData(), cmd); }

}  // namespace luz::view
