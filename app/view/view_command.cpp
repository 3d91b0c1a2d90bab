// `luz view` (the window) and `luz bench view` (its frame times with the reflection pass off and on).
#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>

#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "core/error.h"
#include "core/log.h"
#include "core/strings.h"
#include "render/output/atomic_file.h"
#include "view/viewer.h"

namespace luz {
namespace {

double median(std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

void writeJson(const std::filesystem::path& path, const nlohmann::json& j) {
    writeAtomically(path, [&](const std::filesystem::path& tmp) {
        std::ofstream out(tmp);
        out << j.dump(2) << "\n";
        if (!out) throw std::runtime_error("write failed");
    });
}

}  // namespace

int runView(const RenderOptions& options) {
    if (!options.stats.empty()) checkWritableDestination(options.stats);
    view::Viewer viewer(options);
    const view::ViewReport r = viewer.run();
    log::info(strf("%llu frames, median %.2f ms; %u %s, %llu form-factor rows made, %llu remade",
                   (unsigned long long)r.frames, median(r.frameMs), r.iterations,
                   options.solver == Solver::progressive ? "shots" : "iterations", (unsigned long long)r.rowsMade,
                   (unsigned long long)r.rowsRemade));
    if (!options.stats.empty()) {
        nlohmann::json j;
        j["scene"] = options.scene.string();
        j["device"] = r.device;
        j["solver"] = solverName(options.solver);
        j["frames"] = r.frames;
        j["frame_ms_median"] = median(r.frameMs);
        j["solve_done_frame"] = r.solveDoneFrame;
        j["frames_before_solve_done"] = r.framesBeforeSolveDone;
        if (options.subdivideThreshold > 0.0) {
            j["first_frame_elements"] = r.firstFrameElements;
            j["elements"] = r.elements;
        }
        j["iterations"] = r.iterations;
        j[options.solver == Solver::progressive ? "unshot_fraction" : "residual"] = r.measure;
        j["converged"] = r.converged;
        j["form_factor_rows_made"] = r.rowsMade;
        j["form_factor_rows_remade"] = r.rowsRemade;
        j["swapchain_recreations"] = r.swapchainRecreations;
        j["width"] = r.width;
        j["height"] = r.height;
        j["validation_errors"] = r.validationErrors;
        // The image at exit (before a --screenshot completes it): --direct pixel or patch as the
        // L toggle stood, and the share of the view given its per-pixel direct light.
        j["direct"] = r.directPixel ? "pixel" : "patch";
        j["direct_progress"] = r.directProgress;
        // --spp: the still view's subpixel samples summed at exit, of spp.
        j["spp"] = r.samplesPerPixel;
        j["samples_summed"] = r.samplesSummed;
        // --refine-spp: the still view's pixels picked to be sampled again, and the share done.
        j["refined_pixels"] = r.refinedPixels;
        j["refine_progress"] = r.refineProgress;
        writeJson(options.stats, j);
    }
    return kExitOk;
}

// `luz bench view [SCENE] [--frames N] [--width W --height H] [--device gpu|cpu] [--markdown FILE]`:
// solve first (not timed), then 10 warm-up frames and N frames with the reflection pass off, then
// N with it on (on the device, or the CPU twin with --device cpu), all --direct patch; then
// --direct pixel (reflections as the scene asks): the frames at rest until every pixel has its
// direct light, N more at rest, N with the camera turning. No vsync; medians.
int runViewBench(const std::vector<std::string>& args) {
    RenderOptions o;
    o.command = "view";
    o.scene = std::filesystem::path(LUZ_SOURCE_DIR) / "scenes" / "cornell_box.gltf";
    o.width = 1280, o.height = 720;
    o.vsync = false;
    uint32_t frames = 120;
    std::filesystem::path markdown;
    for (size_t i = 1; i < args.size(); ++i) {
        auto value = [&]() -> std::string {
            if (i + 1 >= args.size()) throw UsageError(args[i] + ": missing value");
            return args[++i];
        };
        auto number = [&](const std::string& flag) {
            const std::string v = value();
            uint32_t n = 0;
            auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), n);
            if (ec != std::errc() || end != v.data() + v.size() || n == 0 || n > 100000)
                throw UsageError(flag + ": expected a positive integer, got '" + v + "'");
            return n;
        };
        if (args[i] == "--frames") frames = number("--frames");
        else if (args[i] == "--width") o.width = number("--width");
        else if (args[i] == "--height") o.height = number("--height");
        else if (args[i] == "--markdown") markdown = value();
        else if (args[i] == "--spp") o.spp = number("--spp");
        else if (args[i] == "--vsync") o.vsync = true;
        else if (args[i] == "--device") {
            const std::string d = value();
            if (d != "auto" && d != "gpu" && d != "cpu") throw UsageError("--device: expected auto|gpu|cpu, got '" + d + "'");
            o.device = d == "auto" ? Device::automatic : d == "gpu" ? Device::gpu : Device::cpu;  // where the ray pass runs
        }
        else if (!args[i].empty() && args[i][0] == '-') throw UsageError("bench view: unknown option '" + args[i] + "'");
        else o.scene = args[i];
    }
    if (!markdown.empty()) checkWritableDestination(markdown);
    o.direct = DirectMode::patch;
    view::Viewer viewer(o);
    const bool sceneReflections = viewer.reflections();  // --reflections auto: on where a material is specular
    viewer.setReflections(false);
    // Phases: 0 solving (untimed), 1 10 warm frames off, 2 N frames off, 3 N frames on with the
    // camera still, 4 N frames on with the camera turning (yaw +-6 degrees about its up axis, a new
    // view every frame, as a user looking around: every cached ray tree stale); then --direct
    // pixel: 5 the frames at rest until the view is complete (at most kMaxRefineFrames), 6 N at
    // rest, 7 N turning.
    constexpr uint64_t kMaxRefineFrames = 5000;
    constexpr int kPhases = 8, kTimed = 6;  // phases 2..7 are timed
    uint64_t phaseStart = 0;
    int phase = 0;
    std::vector<uint64_t> phaseFrames(kPhases, 0);
    bool refineComplete = false;
    const Camera still = viewer.camera();
    // The profile: every stage's samples over the timed frames of each phase.
    std::vector<std::string> stageOrder;
    std::map<std::string, std::vector<double>> stageSamples[kTimed];
    view::FrameHook hook;
    hook.afterFrame = [&](uint64_t frame, bool solveDone) {
        if (phase >= 2 && frame > phaseStart)  // the frame that switched is left out, as below
            for (const auto& [name, ms] : viewer.frameStages()) {
                if (std::find(stageOrder.begin(), stageOrder.end(), name) == stageOrder.end()) stageOrder.push_back(name);
                stageSamples[phase - 2][name].push_back(ms);
            }
        if (phase == 0 && !solveDone) return true;
        const uint64_t inPhase = frame - phaseStart + 1;
        // With --spp N the view at rest is complete once all N samples are summed and its
        // disagreeing pixels sampled again (--refine-spp).
        const bool whole = viewer.directProgress() >= 1.0 &&
                           (viewer.samplesPerPixel() == 1 ||
                            (viewer.samplesSummed() >= viewer.samplesPerPixel() && viewer.refineProgress() >= 1.0));
        const bool next = phase == 0 || (phase == 5 ? (refineComplete = whole) || inPhase >= kMaxRefineFrames
                                                    : inPhase >= (phase == 1 ? 10 : frames));
        if (next) {
            phaseFrames[size_t(phase)] = frame + 1;
            ++phase;
            phaseStart = frame + 1;
            viewer.setReflections(phase == 3 || phase == 4 || (phase >= 5 && sceneReflections));
            viewer.setDirectPixel(phase >= 5);
            if (phase == 5) viewer.setCamera(still);
        }
        if (phase == 4 || phase == 7) {
            Camera c = still;
            const float yaw = glm::radians(6.0f) * std::sin(0.3f * float(frame - phaseStart + 1));
            const glm::vec3 up = glm::normalize(c.up), f = glm::normalize(c.forward);
            c.forward = f * std::cos(yaw) + glm::cross(up, f) * std::sin(yaw) + up * glm::dot(up, f) * (1.0f - std::cos(yaw));
            viewer.setCamera(c);
        }
        return phase < kPhases;
    };
    const view::ViewReport r = viewer.run(hook);
    // frameMs[k] is the wall time of frame k (from its start to frame k+1's start).
    auto slice = [&](uint64_t from, uint64_t to) {
        std::vector<double> v;
        for (uint64_t k = from; k < to && k < r.frameMs.size(); ++k) v.push_back(r.frameMs[k]);
        return v;
    };
    const auto off = slice(phaseFrames[1], phaseFrames[2]);
    const auto on = slice(phaseFrames[2] + 1, phaseFrames[3] - 1);  // skip the frame that switched
    const auto moving = slice(phaseFrames[3] + 1, phaseFrames[4] - 1);
    const auto refine = slice(phaseFrames[4] + 1, phaseFrames[5]);  // the last frame completed the view
    const auto rest = slice(phaseFrames[5] + 1, phaseFrames[6] - 1);
    const auto turning = slice(phaseFrames[6] + 1, phaseFrames[7] - 1);
    const double offMs = median(off), onMs = median(on), movingMs = median(moving);
    double refineSeconds = 0.0;
    for (const double ms : refine) refineSeconds += ms / 1000.0;
    // --device auto places the ray pass by the device's type (cli/stage_plan.h).
    const char* rayLabel = o.device == Device::gpu ? "GPU" : o.device == Device::cpu ? "CPU" : "auto-placed";
    std::string table = strf(
        "| scene | size | device | reflections | frames | median frame | fps | goal |\n"
        "|---|---|---|---|---|---|---|---|\n"
        "| %s | %u x %u | %s | off | %zu | %.2f ms | %.1f | 60 fps |\n"
        "| %s | %u x %u | %s | on (%s ray pass) | %zu | %.2f ms | %.1f | 10 fps |\n"
        "| %s | %u x %u | %s | on (%s ray pass), camera turning | %zu | %.2f ms | %.1f | 10 fps |\n",
        o.scene.filename().string().c_str(), r.width, r.height, r.device.c_str(), off.size(), offMs, 1000.0 / offMs,
        o.scene.filename().string().c_str(), r.width, r.height, r.device.c_str(), rayLabel,
        on.size(), onMs, 1000.0 / onMs, o.scene.filename().string().c_str(), r.width, r.height, r.device.c_str(),
        rayLabel, moving.size(), movingMs, 1000.0 / movingMs);
    const std::string directLabel = strf("--direct pixel, reflections %s (%s ray pass)", sceneReflections ? "on" : "off", rayLabel);
    for (const auto& [what, v] : {std::pair{std::string(", at rest, until every pixel is traced"), refine},
                                  std::pair{std::string(", at rest, complete"), rest},
                                  std::pair{std::string(", camera turning"), turning}})
        table += strf("| %s | %u x %u | %s | %s%s | %zu | %.2f ms | %.1f | 10 fps |\n", o.scene.filename().string().c_str(),
                      r.width, r.height, r.device.c_str(), directLabel.c_str(), what.c_str(), v.size(), median(v),
                      1000.0 / median(v));
    table += refineComplete ? strf("\nThe view at rest had every pixel's direct light after %zu frames, %.2f s.\n", refine.size(), refineSeconds)
                            : strf("\nThe view at rest was not complete after %llu frames.\n", (unsigned long long)kMaxRefineFrames);
    std::string profile = "\n| part of the frame (median ms) | reflections off | reflections on | on, camera turning | "
                          "pixel, refining | pixel, complete | pixel, turning |\n|---|---:|---:|---:|---:|---:|---:|\n";
    for (const std::string& name : stageOrder) {
        auto cell = [&](int p) {
            const auto it = stageSamples[p].find(name);
            return it == stageSamples[p].end() ? std::string("-") : strf("%.2f", median(it->second));
        };
        profile += "| " + name + " | " + cell(0) + " | " + cell(1) + " | " + cell(2) + " | " + cell(3) + " | " + cell(4) +
                   " | " + cell(5) + " |\n";
    }
    profile += strf("| frame (wall, start to start) | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f |\n", offMs, onMs, movingMs,
                    median(refine), median(rest), median(turning));
    table += profile;
    std::fputs(table.c_str(), stdout);
    if (!markdown.empty())
        writeAtomically(markdown, [&](const std::filesystem::path& tmp) {
            std::ofstream out(tmp);
            out << table;
            if (!out) throw std::runtime_error("write failed");
        });
    return kExitOk;
}

}  // namespace luz
