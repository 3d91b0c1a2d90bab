// `luz reference`: the path-traced ground truth in luz render's units: OUT.exr (mean radiance),
// OUT.stderr.exr (standard error of each pixel's mean), OUT.png (exposed), optional --stats JSON.
#include <chrono>
#include <fstream>

#include <nlohmann/json.hpp>

#include "cli/camera_choice.h"
#include "cli/commands.h"
#include "cli/emission_scale.h"
#include "cli/scene_camera.h"
#include "core/error.h"
#include "core/log.h"
#include "core/strings.h"
#include "pathtrace/path_tracer.h"
#include "raytrace/light/sky_light.h"
#include "render/output/atomic_file.h"
#include "render/output/exr_io.h"
#include "render/output/image_fit.h"
#include "render/output/png_io.h"
#include "render/output/tonemap.h"
#include "scene/gltf_loader.h"

namespace luz {

namespace {

// Host bytes a pixel of luz reference takes at its peak: the mean and its standard error (float RGB,
// 12 + 12), the emitter mask (1), the 8-bit PNG and its encoder's rows (about 8). Measured: peak
// RSS 4.68 GB at 12 000 x 12 000 (the Cornell box, 1 sample), 32.5 bytes a pixel.
constexpr uint64_t kReferenceHostBytesPerPixel = 33;

}  // namespace

std::filesystem::path standardErrorPath(const std::filesystem::path& output) {
    return std::filesystem::path(output).replace_extension(".stderr.exr");
}

int runReference(const RenderOptions& options) {
    const auto start = std::chrono::steady_clock::now();
    // Fail on an unusable destination before any work starts (as luz render does).
    if (options.outputDefaulted) std::filesystem::create_directories(options.output.parent_path());
    const auto pngPath = std::filesystem::path(options.output).replace_extension(".png");
    const auto errorPath = standardErrorPath(options.output);
    checkWritableDestination(options.output);
    checkWritableDestination(pngPath);  // and its siblings: a directory there failed after the tracing
    checkWritableDestination(errorPath);
    if (!options.stats.empty()) checkWritableDestination(options.stats);

    // The scene, camera and sky luz render would use with the same options (--scene, --camera and the
    // free pose, --sky for a scene with no emitter and no punctual light).
    Scene scene = loadScene(options.scene, {}, options.sceneIndex);
    // After the load: a scene that is not a scene (a PNG given as the scene, beside which the
    // default -o would write) is named as such first; nothing has been written either way.
    checkDistinctFiles({{"the scene", options.scene}, {"-o", options.output}, {"the PNG beside -o", pngPath},
                        {"the standard error beside -o", errorPath}, {"--stats", options.stats}});
    scaleEmission(scene, emissionScalePerMaterial(scene, options.emissionScale));  // as luz render
    const Camera camera = chooseCamera(scene, options);
    const uint32_t width = options.width, height = imageHeight(camera, options.width, options.height);
    // As luz render does: an image the host cannot hold is refused now, naming the largest that
    // fits, not killed (or out of memory) after the tracing.
    checkHostImageFits(width, height, kReferenceHostBytesPerPixel);
    const bool unlit = skyRadianceFor(scene, 1.0) > 0.0;
    const double sky = skyRadianceFor(scene, options.sky);

    PathTraceOptions trace;
    trace.samplesPerPixel = options.samples;
    trace.accel = options.accel;
    trace.sky = float(sky);
    const PathTracer tracer(scene, trace);
    if (unlit && sky > 0.0)
        log::info(strf("%s: no emissive material and no punctual light: added a uniform sky of radiance %g "
                       "(--sky L sets it, --sky 0 turns it off)", scene.source.string().c_str(), sky));
    else if (unlit)
        log::warn(scene.source.string() +
                  ": no emissive material, no punctual light and --sky 0: the image will be black");
    log::info(strf("%s: path tracing %zu triangles (%zu emitting), %zu punctual lights, %u x %u, %u samples per pixel",
                   scene.source.string().c_str(), tracer.triangleCount(), tracer.emitterCount(),
                   tracer.punctualLightCount(), width, height, options.samples));
    const PathTraceImage image = tracer.render(camera, width, height);

    const float exposure = options.exposure > 0.0f ? options.exposure : autoExposure(image.radiance);
    writePng(pngPath, width, height, toneMapSrgb8(image.radiance, exposure));
    writeExr(errorPath, image.standardError);
    writeExr(options.output, image.radiance);
    const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!options.stats.empty()) {
        nlohmann::json j;
        j["scene"] = options.scene.string();
        j["scene_index"] = scene.sceneIndex;
        j["sky"] = sky;
        j["device"] = "cpu";
        j["solver"] = "path tracing";
        j["width"] = width;
        j["height"] = height;
        j["samples_per_pixel"] = image.samplesPerPixel;
        j["triangles"] = tracer.triangleCount();
        j["emitting_triangles"] = tracer.emitterCount();
        j["punctual_lights"] = tracer.punctualLightCount();
        j["rays"] = image.rays;
        j["mean_standard_error"] = image.meanStandardError;
        j["mean_relative_standard_error"] = image.meanRelativeStandardError;
        j["standard_error_image"] = errorPath.string();
        j["seconds"] = {{"trace", image.seconds}, {"total", total}};
        j["total"] = total;
        writeAtomically(options.stats, [&](const std::filesystem::path& tmp) {
            std::ofstream out(tmp);
            out << j.dump(2) << "\n";
            if (!out) throw std::runtime_error("write failed");
        });
    }
    log::info(strf("%u samples per pixel, %.3g rays in %.2f s (%.3g rays/s); mean standard error %.4g "
                   "(%.3g %% of the pixel, non-emitter pixels)",
                   image.samplesPerPixel, double(image.rays), image.seconds,
                   image.seconds > 0 ? double(image.rays) / image.seconds : 0.0, image.meanStandardError,
                   100.0 * image.meanRelativeStandardError));
    log::info(strf("wrote %s, %s and %s (%.2f s)", options.output.string().c_str(), errorPath.string().c_str(),
                   pngPath.string().c_str(), total));
    return kExitOk;
}

}  // namespace luz
