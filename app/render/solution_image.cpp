// From a radiosity solution to luz render's image (see solution_image.h).
#include "render/solution_image.h"

#include <chrono>
#include <optional>

#include "core/log.h"
#include "core/strings.h"
#include "radiosity/elements/element_display.h"
#include "radiosity/mesh/vertex_radiosity.h"
#include "raytrace/trace_textures.h"
#include "render/raster/gouraud_raster.h"
#include "render/raster/raster_mesh.h"
#include "vk/context.h"

namespace luz {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

}  // namespace

SolutionImage renderSolutionImage(vk::Context& context, const Scene& scene, const PatchMesh& mesh,
                                  const RadiositySolution& solution, const Camera& camera, uint32_t width,
                                  uint32_t height, const SolutionImageOptions& options) {
    SolutionImage out;
    // --direct pixel: the patches (elements) show B without the direct light their first shot
    // received; the ray pass adds each pixel's own (raytrace/light/indirect_light.h).
    std::vector<glm::dvec3> shownPatches, shownElements;
    if (options.directPixel) {
        const auto t0 = Clock::now();
        if (solution.elements)
            shownElements = elementRadiosityWithoutDirect(scene, mesh, *solution.elements, options.hemicube, &out.split);
        else
            shownPatches = radiosityWithoutDirect(scene, mesh, solution.result.radiosity, solution.emission,
                                                  solution.mirroredShot, options.hemicube, &out.split);
        out.indirectSeconds = since(t0);
        log::info(strf("--direct pixel: the direct light of %zu emitting %s taken out of the solution (%.3f s)",
                       out.split.emitters,
                       solution.elements && solution.elements->directRaySamples == 0 ? "elements" : "patches",
                       out.indirectSeconds));
    }
    const std::vector<glm::dvec3>& patchB = options.directPixel && !solution.elements ? shownPatches
                                                                                      : solution.result.radiosity;
    const std::vector<glm::dvec3>* elementB =
        solution.elements ? (options.directPixel ? &shownElements : &solution.elements->elementRadiosity) : nullptr;

    // With elements, the Gouraud mesh is theirs, T-junctions mended (radiosity/elements/element_display.h).
    const auto t0 = Clock::now();
    ElementDisplay display;
    if (solution.elements) display = elementDisplay(solution.elements->elements, *elementB);
    const PatchMesh& shaded = solution.elements ? display.mesh : mesh;
    const auto vertexB = solution.elements ? display.vertexRadiosity : vertexRadiosity(mesh, patchB);
    // Textured patches are shown as irradiance x texel reflectance (raster_mesh.h), in the ray pass too.
    std::vector<glm::dvec3> vertexH;
    if (!solution.elements) vertexH = texturedVertexIrradiance(mesh, patchB);
    else if (!shaded.texturing.empty())
        vertexH = elementDisplay(solution.elements->elements, patchIrradiance(solution.elements->elements.mesh, *elementB))
                      .vertexRadiosity;
    RasterMesh rasterMesh = makeRasterMesh(scene, shaded, vertexB, vertexH);
    rasterMesh.background = glm::vec3(float(options.sky));  // pixels that see no surface see the sky
    GouraudRaster raster(context, width, height);
    raster.upload(rasterMesh);
    out.rasterSetupSeconds = since(t0);

    // The view-dependent passes once per subpixel sample (render/antialiased_image.h): the raster
    // pass, then the ray pass over the same geometry, from the raster pass's visibility buffer,
    // shaded with the interpolated radiosity: on the device or on its CPU twin.
    AntialiasOptions aa;
    aa.samplesPerPixel = options.spp;
    aa.refine = options.refine;
    std::optional<TraceScene> traceScene;
    TraceOptions& trace = aa.traceOptions;
    trace.maxDepth = options.maxDepth;
    trace.minWeight = options.minWeight;
    trace.accel = options.accel;
    trace.sky = glm::vec3(float(options.sky));
    trace.directPixel = options.directPixel;
    // --light-samples is per pixel: its shadow rays are shared out over the pixel's subpixel
    // samples, which then also stratify the direct light over the pixel's area.
    const uint32_t perPixel = options.lightSamples ? options.lightSamples : TraceOptions::kDefaultLightSamples;
    trace.lightSamples = lightSamplesPerSubpixelSample(perPixel, options.spp);
    if (options.rayPass) {
        const auto sceneStart = Clock::now();
        traceScene.emplace(makeTraceScene(scene, shaded, radianceFromRadiosity(vertexB)));
        if (!traceScene->shading.empty())
            log::info(strf("ray pass: %zu of %u triangles with shading normals (%.1f KiB), found in %.3f s",
                           traceScene->shading.normals.size() / 3, traceScene->size(),
                           double(traceScene->shading.normals.size() * sizeof(glm::vec3) +
                                  traceScene->shading.triangleFirst.size() * sizeof(uint32_t)) / 1024.0,
                           since(sceneStart)));
        addTraceTextures(*traceScene, scene, shaded, vertexH);
        traceScene->lights = scene.lights;  // highlights at specular hits (nothing built without lights)
        aa.trace = &*traceScene;
        aa.rayPassOnDevice = options.rayPassOnDevice;
    }
    out.drawn = renderAntialiased(context, raster, camera, scene.bounds.diagonal(), aa);
    out.trace = trace;
    return out;
}

}  // namespace luz
