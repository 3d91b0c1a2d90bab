// luz view's panel (see overlay_panel.h).
#include "view/window/overlay_panel.h"

#include <imgui.h>

#include <algorithm>
#include <cmath>

namespace luz::view {

float PanelControls::exposure() const {
    return referenceExposure * std::exp2(std::clamp(exposureStops, -kExposureStops, kExposureStops));
}

const char* rayPassName(bool onGpu) { return onGpu ? "GPU ray pass" : "CPU ray pass"; }

namespace {

// After a resize ImGui only keeps a sliver of a window inside the display (and moves it to negative
// coordinates while the display is smaller than it): put the whole title bar back on screen.
void keepTitleBarOnScreen() {
    const ImVec2 display = ImGui::GetIO().DisplaySize, pos = ImGui::GetWindowPos(), size = ImGui::GetWindowSize();
    const float title = ImGui::GetFrameHeight();
    const ImVec2 kept(std::clamp(pos.x, 0.0f, std::max(0.0f, display.x - size.x)),
                      std::clamp(pos.y, 0.0f, std::max(0.0f, display.y - title)));
    if (kept.x != pos.x || kept.y != pos.y) ImGui::SetWindowPos(kept);
}

}  // namespace

void buildPanel(const PanelInfo& info, PanelControls& c) {
    if (!c.visible) return;
    ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowBgAlpha(0.6f);
    ImGui::Begin("luz view (F1 hides)", nullptr, ImGuiWindowFlags_AlwaysAutoResize);
    keepTitleBarOnScreen();
    const LiveSolverStats& s = info.solve;
    ImGui::Text("%.1f ms (%.0f fps)  %u x %u", info.frameMs, info.frameMs > 0 ? 1000.0 / info.frameMs : 0.0, info.width,
                info.height);
    ImGui::Text("%s %u, %s %.2g: %s", s.solver == "progressive" ? "shots" : "sweeps", s.iterations,
                s.solver == "progressive" ? "unshot" : "error", s.measure,
                s.done ? (s.converged ? "converged" : "stopped (limit)") : s.paused ? "paused" : "solving");
    // What each part of the frame takes: the solve keeps its share whatever the ray pass costs.
    if (info.rayPassMs > 0.0)
        ImGui::Text("solve %.0f ms + ray pass %.0f ms of %.0f", info.solveSliceMs, info.rayPassMs, info.frameMs);
    else if (!s.done)
        ImGui::Text("solve %.0f ms of %.0f", info.solveSliceMs, info.frameMs);
    if (ImGui::Button(c.paused ? "resume" : "pause")) c.paused = !c.paused;
    ImGui::SameLine();
    if (ImGui::Button("restart")) c.restart = true;
    ImGui::SameLine();
    if (ImGui::Button("shot")) c.screenshot = true;
    ImGui::SameLine();
    if (ImGui::Button("print")) c.printCamera = true;
    if (!info.lastScreenshot.empty()) ImGui::TextUnformatted(info.lastScreenshot.c_str());

    if (!ImGui::CollapsingHeader("details")) {
        ImGui::End();
        return;
    }
    if (ImGui::TreeNode("solve")) {
        ImGui::TextUnformatted(info.device.c_str());
        ImGui::Text("%s, %zu patches", s.solver.c_str(), s.patches);
        if (info.elements) ImGui::Text("%zu elements (adaptive subdivision)", info.elements);
        ImGui::Text("%s %.3g", s.measureName.c_str(), s.measure);
        ImGui::Text("form-factor rows made %llu, remade %llu", (unsigned long long)s.rowsMade,
                    (unsigned long long)s.rowsRemade);
        ImGui::Text("form factors %.2f s (all runs), this solve %.2f s", s.formFactorSeconds, s.solveSeconds);
        ImGui::TreePop();
    }
    if (!info.emitterNames.empty() && ImGui::TreeNode("lights")) {
        for (size_t k = 0; k < info.emitterNames.size() && k < c.emissionScale.size(); ++k)
            if (ImGui::SliderFloat(("x " + info.emitterNames[k]).c_str(), &c.emissionScale[k], 0.0f, 4.0f, "%.2f"))
                c.emissionChanged = true;
        ImGui::TreePop();
    }
    if (ImGui::TreeNodeEx("display", ImGuiTreeNodeFlags_DefaultOpen)) {
        ImGui::Checkbox((std::string("reflections (") + rayPassName(info.rayOnGpu) + ")").c_str(), &c.reflections);
        if (c.reflections) ImGui::Text("%zu pixels traced last frame", info.rayPixels);
        ImGui::Checkbox("per-pixel direct light (L)", &c.directPixel);
        if (c.directPixel && !info.solveDone) ImGui::TextUnformatted("  after the solve; radiosity shown now");
        else if (c.directPixel) ImGui::Text("  %.0f %% of the view traced (at rest)", 100.0 * info.directProgress);
        if (info.samplesPerPixel > 1)
            ImGui::Text("%u of %u samples per pixel (at rest)", info.samplesSummed, info.samplesPerPixel);
        if (info.samplesPerPixel > 1 && info.samplesSummed == info.samplesPerPixel && info.refinedPixels > 0)
            ImGui::Text("%zu pixels sampled again: %.0f %%", info.refinedPixels, 100.0 * info.refineProgress);
        ImGui::Checkbox(info.elements ? "element wireframe" : "patch wireframe", &c.wireframe);
        ImGui::Checkbox("auto exposure", &c.autoExposure);
        ImGui::SliderFloat("stops", &c.exposureStops, -kExposureStops, kExposureStops, "%+.1f");
        ImGui::SameLine();
        if (ImGui::SmallButton("0")) c.exposureStops = 0.0f;
        ImGui::Text("exposure %.4g", double(c.exposure()));
        ImGui::Text("F12 writes to %s", info.screenshotDir.c_str());
        ImGui::TreePop();
    }
    if (ImGui::TreeNode("timings")) {
        for (const auto& [name, ms] : info.stageMs) ImGui::Text("%-26s %7.2f ms", name.c_str(), ms);
        ImGui::TreePop();
    }
    ImGui::End();
}

}  // namespace luz::view
