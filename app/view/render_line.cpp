// P's image options (see render_line.h).
#include "view/render_line.h"

#include <charconv>

#include "radiosity/solve/solvers.h"

namespace luz::view {
namespace {

// The shortest decimal that parses back to the same value (0.01, not 0.00999999978).
template <typename T>
std::string shortest(T value) {
    char text[40];
    const auto [end, ec] = std::to_chars(text, text + sizeof(text), value);
    return ec == std::errc() ? std::string(text, end) : std::to_string(value);
}

}  // namespace

std::string viewImageArguments(const RenderOptions& o, bool reflectionsOn, bool directPixel) {
    const RenderOptions defaults;
    std::string line = directPixel ? " --direct pixel" : " --direct patch";
    if (directPixel && o.lightSamples != defaults.lightSamples) line += " --light-samples " + std::to_string(o.lightSamples);
    line += reflectionsOn ? " --reflections on" : " --reflections off";
    if (o.spp) line += " --spp " + std::to_string(o.spp);  // the window sums as many at rest
    // ... and samples its disagreeing pixels again as render does (view/still/still_refinement.h).
    if (directPixel && o.refineSpp && *o.refineSpp != kDefaultRefineSpp) line += " --refine-spp " + std::to_string(*o.refineSpp);
    if (directPixel && o.refineContrast != kDefaultRefineContrast) line += " --refine-contrast " + shortest(o.refineContrast);
    if (o.patchSize > 0.0f) line += " --patch-size " + shortest(o.patchSize);
    else line += " --max-patches " + std::to_string(o.maxPatches);
    line += " --hemicube " + std::to_string(o.hemicube);
    if (o.contacts != defaults.contacts) line += o.contacts ? " --contacts on" : " --contacts off";
    if (o.solver != defaults.solver) line += std::string(" --solver ") + solverName(o.solver);
    if (o.subdivideThreshold != defaults.subdivideThreshold) line += " --subdivide-threshold " + shortest(o.subdivideThreshold);
    if (o.minElementSize != defaults.minElementSize) line += " --min-element-size " + shortest(o.minElementSize);
    if (o.tolerance != defaults.tolerance) line += " --tolerance " + shortest(o.tolerance);
    if (o.maxIterations != defaults.maxIterations) line += " --max-iterations " + std::to_string(o.maxIterations);
    if (o.maxDepth != defaults.maxDepth) line += " --max-depth " + std::to_string(o.maxDepth);
    if (o.minWeight != defaults.minWeight) line += " --min-weight " + shortest(o.minWeight);
    if (o.causticRays != defaults.causticRays) line += " --caustic-rays " + std::to_string(o.causticRays);
    if (o.sky != defaults.sky) line += " --sky " + shortest(o.sky);
    if (!o.vkDevice.empty())
        line += " --vk-device " + (o.vkDevice.find_first_of(" '") == std::string::npos ? o.vkDevice : "'" + o.vkDevice + "'");
    return line;
}

}  // namespace luz::view
