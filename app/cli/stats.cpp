// The --stats JSON object.
#include "cli/stats.h"

#include <fstream>

#include <nlohmann/json.hpp>

#include "render/output/atomic_file.h"

namespace luz {
namespace {

template <typename T>
nlohmann::json orNull(const std::optional<T>& v) {
    return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

}  // namespace

void writeStats(const std::filesystem::path& path, const RunStats& s) {
    nlohmann::json j;
    j["scene"] = s.scene;
    j["patches"] = s.patches;
    j["triangles"] = s.triangles;
    j["scene_index"] = s.sceneIndex;
    j["degenerate_triangles_dropped"] = s.degenerateTriangles;
    j["patches_cut_at_contacts"] = s.patchesCut;
    j["patches_hidden"] = s.patchesHidden;
    j["elements"] = s.elements ? s.elements : s.patches;
    j["subdivision_passes"] = s.subdivisionPasses;
    j["hemicube"] = s.hemicube;
    j["solver"] = s.solver;
    j["device"] = s.device;
    j["stage_devices"] = {{"form_factors", s.formFactorDevice}, {"solve", s.solveDevice}, {"render", s.device},
                          {"reflections", s.reflectionDevice}};
    j["iterations"] = orNull(s.iterations);
    j["residual"] = orNull(s.residual);
    j["unshot_fraction"] = orNull(s.unshotFraction);
    j["converged"] = orNull(s.converged);
    j["precision"] = s.precision;
    j["width"] = s.width;
    j["height"] = s.height;
    j["form_factor_bytes"] = s.formFactorBytes;
    j["receivers_above_hemisphere"] = s.receiversAboveHemisphere;
    j["largest_receiver_sum"] = s.largestReceiverSum;
    j["reflection_pixels"] = s.reflectionPixels;
    j["rays"] = s.rays;
    j["lights"] = s.lights;
    j["sky"] = s.sky;
    j["sky_fraction"] = orNull(s.skyFraction);
    j["grouped_patches"] = s.groupedPatches;
    j["shadow_rays"] = s.shadowRays;
    j["direct"] = s.direct;
    j["light_samples"] = s.lightSamples;
    j["spp"] = s.spp;
    j["refine_spp"] = s.refineSpp;
    j["refined_pixels"] = s.refinedPixels;
    j["refine_primary_rays"] = s.refinePrimaryRays;
    j["direct_shadow_rays"] = s.directShadowRays;
    j["caustic_rays"] = s.causticRays;
    j["shadow_tests_per_ray"] = orNull(s.shadowTestsPerRay);
    j["ray_pass"] = {{"device", s.reflectionDevice},
                     {"accel", s.accel},
                     {"rays", s.rays},
                     {"primary_rays", s.primaryRays},
                     {"reflection_rays", s.reflectionRays},
                     {"transmission_rays", s.transmissionRays},
                     {"box_tests_per_ray", s.boxTestsPerRay},
                     {"triangle_tests_per_ray", s.triangleTestsPerRay},
                     {"cell_visits_per_ray", s.cellVisitsPerRay},
                     {"rays_per_second", s.raysPerSecond}};
    j["peak_device_bytes"] = s.peakDeviceBytes;
    j["peak_host_bytes"] = s.peakHostBytes;
    nlohmann::json seconds = nlohmann::json::object();
    for (const auto& [k, v] : s.seconds) seconds[k] = orNull(v);
    j["seconds"] = seconds;
    for (const auto& [k, v] : s.seconds) j[k] = orNull(v);  // also flat, as the contract lists them
    j["gpu_raster_seconds"] = orNull(s.gpuRasterSeconds);
    j["validation"] = s.validation;
    j["validation_errors"] = s.validationErrors;
    writeAtomically(path, [&](const std::filesystem::path& tmp) {
        std::ofstream out(tmp);
        out << j.dump(2) << "\n";
        if (!out) throw std::runtime_error("write failed");
    });
}

}  // namespace luz
