// --emission-scale M=S,...: the light sliders of luz view as luz render options. Each emissive
// material (by name or index) has its emitted radiance L_e (and so its emission texture's) scaled;
// luz view's P key prints the sliders in this form so the printed command reproduces the view.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "scene/scene.h"

namespace luz {

// One factor per material (1 where not named). Throws UsageError naming the material that does not
// exist or does not emit.
std::vector<float> emissionScalePerMaterial(const Scene& scene, const std::vector<std::pair<std::string, float>>& given);
// Scales each material's emittedRadiance by perMaterial[m].
void scaleEmission(Scene& scene, const std::vector<float>& perMaterial);
// " --emission-scale name=s,..." for every factor that is not 1 (empty when all are).
std::string emissionScaleArgument(const Scene& scene, const std::vector<float>& perMaterial);

}  // namespace luz
