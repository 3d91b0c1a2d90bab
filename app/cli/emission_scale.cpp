// --emission-scale (see emission_scale.h).
#include "cli/emission_scale.h"

#include <algorithm>
#include <cctype>

#include "core/error.h"
#include "core/strings.h"

namespace luz {
namespace {

// A name the option can carry unquoted and unsplit; else the material's index stands for it.
bool plainName(const std::string& name) {
    return !name.empty() && std::all_of(name.begin(), name.end(), [](unsigned char c) {
        return std::isalnum(c) || c == '_' || c == '-' || c == '.';
    }) && !std::all_of(name.begin(), name.end(), [](unsigned char c) { return std::isdigit(c); });
}

}  // namespace

std::vector<float> emissionScalePerMaterial(const Scene& scene, const std::vector<std::pair<std::string, float>>& given) {
    std::vector<float> scale(scene.materials.size(), 1.0f);
    for (const auto& [key, factor] : given) {
        size_t m = scene.materials.size();
        for (size_t k = 0; k < scene.materials.size() && m == scene.materials.size(); ++k)
            if (scene.materials[k].name == key) m = k;
        if (m == scene.materials.size() && !key.empty() && std::all_of(key.begin(), key.end(), ::isdigit))
            m = std::stoul(key) < scene.materials.size() ? std::stoul(key) : m;
        std::string emitters;
        for (size_t k = 0; k < scene.materials.size(); ++k)
            if (scene.materials[k].emits())
                emitters += (emitters.empty() ? "" : ", ") +
                            (scene.materials[k].name.empty() ? std::to_string(k) : scene.materials[k].name);
        if (m == scene.materials.size() || !scene.materials[m].emits())
            throw UsageError("--emission-scale: '" + key + "' is not an emissive material of " + scene.source.string() +
                             (emitters.empty() ? " (it has none)" : " (emissive: " + emitters + ")"));
        scale[m] = factor;
    }
    return scale;
}

void scaleEmission(Scene& scene, const std::vector<float>& perMaterial) {
    for (size_t m = 0; m < scene.materials.size() && m < perMaterial.size(); ++m)
        scene.materials[m].emittedRadiance *= perMaterial[m];
}

std::string emissionScaleArgument(const Scene& scene, const std::vector<float>& perMaterial) {
    std::string items;
    for (size_t m = 0; m < scene.materials.size() && m < perMaterial.size(); ++m)
        if (perMaterial[m] != 1.0f)
            items += (items.empty() ? "" : ",") +
                     (plainName(scene.materials[m].name) ? scene.materials[m].name : std::to_string(m)) + "=" +
                     strf("%.4g", double(perMaterial[m]));
    return items.empty() ? "" : " --emission-scale " + items;
}

}  // namespace luz
