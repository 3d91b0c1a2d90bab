// The view-dependent half of luz render, from a radiosity solution to the image: the patches (or
// elements) shown as their vertex radiosity (with --direct pixel, B less the direct light of its
// first shot: raytrace/light/indirect_light.h), the Gouraud raster pass, and the ray pass (the
// direct light per pixel by shadow rays, Whitted's trees at mirrors and glass) at each subpixel
// sample (render/antialiased_image.h). luz render and `luz bench tradeoff` both draw through it, so
// the trade study measures the image users get.
#pragma once

#include <cstdint>

#include "radiosity/mesh/patch_mesh.h"
#include "radiosity/solve/radiosity_cpu.h"
#include "raytrace/accel/accel.h"
#include "raytrace/light/indirect_light.h"
#include "raytrace/whitted_cpu.h"
#include "render/antialiased_image.h"
#include "scene/scene.h"

namespace luz {

namespace vk {
class Context;
}

struct SolutionImageOptions {
    bool directPixel = true;       // --direct pixel (else patch)
    bool rayPass = true;           // the ray pass runs (always with directPixel; else where something is specular)
    bool rayPassOnDevice = false;  // shaders/whitted.comp, else the CPU twin
    uint32_t spp = 1;              // subpixel samples
    RefineOptions refine;          // --refine-spp: the pixels sampled again (render/adaptive_samples.h)
    uint32_t lightSamples = 0;     // per pixel and emitter (0: TraceOptions::kDefaultLightSamples)
    uint32_t maxDepth = 5;
    float minWeight = 0.01f;
    Accel accel = Accel::bvh;
    double sky = 0.0;              // the unlit scene's sky radiance (0: none)
    uint32_t hemicube = 128;       // the split's hemicubes (--direct pixel)
};

struct SolutionImage {
    AntialiasedImage drawn;       // the image, and the passes' times and counts
    TraceOptions trace;           // what the ray pass ran with (per subpixel sample)
    IndirectLightStats split;     // --direct pixel: the direct light taken out of the solution
    double indirectSeconds = 0.0;
    double rasterSetupSeconds = 0.0;  // the Gouraud mesh, its upload and the raster's targets
};

// `mesh`: the patches `solution` was solved on (its elements, if any, are drawn instead).
SolutionImage renderSolutionImage(vk::Context& context, const Scene& scene, const PatchMesh& mesh,
                                  const RadiositySolution& solution, const Camera& camera, uint32_t width,
                                  uint32_t height, const SolutionImageOptions& options);

}  // namespace luz
