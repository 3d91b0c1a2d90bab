// The ground truth: an unbiased Monte Carlo path tracer (Kajiya 1986, "The Rendering Equation") over
// the scene's own triangles and luz's material model (CONVENTIONS.md): Lambertian rho, Lambertian
// emitters, and the Whitted pass's ideal specular terms (metals k_r = m c, dielectrics split by exact
// Fresnel with entering/leaving and total internal reflection as raytrace/whitted_cpu decides them).
// Next-event estimation on emissive triangles combined with the BSDF's own samples by multiple
// importance sampling, power heuristic (Veach & Guibas 1995, "Optimally Combining Sampling
// Techniques for Monte Carlo Rendering"). Russian roulette by albedo: a path survives a hit with
// probability mean(rho + k_r + k_t) and its weight is divided by that probability (Arvo & Kirk 1990).
// Punctual lights (KHR_lights_punctual) are delta lights: found only by next-event estimation, one
// shadow ray per light at every diffuse hit, with the falloff of shaders/shared/punctual.h that the
// radiosity's first shot uses, and at every specular hit the Whitted pass's highlight of each light
// (the normalised Blinn-Phong lobe of shared/punctual.h weighted by k_r), so both passes model the
// same surfaces.
// The uniform sky of unlit scenes (raytrace/light/sky_light.h, luz render's --sky): a path that leaves the
// scene, the camera's own ray included, picks up the sky's radiance L. Only the BSDF's samples find
// it (it is no emitter for next-event estimation), so it is counted at weight 1; any surface a path
// meets hides it, the back of a one-sided one too, as the radiosity's sky rays decide.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "pathtrace/random.h"
#include "raytrace/accel/accel.h"
#include "raytrace/accel/ray.h"
#include "raytrace/shading_normals.h"
#include "render/image.h"
#include "scene/scene.h"
#include "shared/punctual.h"

namespace luz {

// How direct light from emissive triangles is found (all unbiased; tests compare them).
enum class LightSampling { mis, bsdfOnly, lightOnly };

struct PathTraceOptions {
    uint32_t samplesPerPixel = 256;
    uint64_t seed = 0;
    LightSampling lightSampling = LightSampling::mis;
    Accel accel = Accel::bvh;
    // A safety cap on the number of surface hits per path. Roulette ends paths long before it where
    // every surface absorbs something (rho <= 0.999: a path reaches 10 000 hits with probability
    // below 0.999^10000 = 4.5e-5 and carries no more weight than that).
    uint32_t maxHits = 10000;
    // Radiance of the uniform sky a path sees when it leaves the scene (skyRadianceFor: luz render's
    // --sky L for a scene with no emitter and no punctual light); 0: none, the void is black.
    float sky = 0.0f;
};

// One pixel's estimate: mean and standard error of the mean per channel.
struct PixelEstimate {
    glm::dvec3 mean{0.0};
    glm::dvec3 standardError{0.0};
};

struct PathTraceImage {
    ImageRGB radiance;       // mean of the samples (linear radiance); emitterMask filled
    ImageRGB standardError;  // per pixel and channel: standard error of that mean
    uint32_t samplesPerPixel = 0;
    uint64_t rays = 0;
    double seconds = 0.0;
    // Over the pixels that do not see an emitter (or the sky): the mean standard error (radiance units) and the
    // mean of standardError / mean radiance per pixel (channels summed), the figure a user quotes.
    double meanStandardError = 0.0;
    double meanRelativeStandardError = 0.0;
};

// Builds the accelerator over every non-degenerate triangle of scene.meshes and the emitter
// distribution (emissive triangles in proportion to area x sum of L_e). Keeps a reference to scene.
class PathTracer {
public:
    PathTracer(const Scene& scene, const PathTraceOptions& options);

    // One sample of the radiance arriving at ray.origin along -ray.dir. seesEmitter (may be null):
    // the first hit is the emitting side of an emitter, or the ray sees the sky (as luz render's
    // raster marks its background: both read their radiance exactly).
    glm::dvec3 sample(const Ray& ray, Pcg32& rng, uint64_t& rays, bool* seesEmitter = nullptr) const;
    // samplesPerPixel samples along the same ray, mean and standard error.
    PixelEstimate estimate(const Ray& ray, uint64_t stream, uint64_t* rays = nullptr) const;
    PixelEstimate estimate(const Ray& ray, uint64_t stream, uint64_t* rays, bool* seesEmitter) const;
    // One pixel of a camera's image: the light over its area (a box filter, what luz render's
    // --spp samples), each path's camera ray (raytrace/whitted_cpu's primaryRay, the raster pass's
    // camera) through its own stratified random point of the pixel (pixelPoint), the generator
    // seeded by the pixel's index. seesEmitter: any of its camera rays sees an emitter (or the sky).
    PixelEstimate estimatePixel(const Camera& camera, uint32_t width, uint32_t height, uint32_t x, uint32_t y,
                                uint64_t* rays = nullptr, bool* seesEmitter = nullptr) const;
    // Every pixel's estimatePixel, rows in parallel: the image does not depend on the thread count.
    PathTraceImage render(const Camera& camera, uint32_t width, uint32_t height) const;
    // Sample s of n in the unit pixel: jittered in the cells of a side x side grid when n = side^2
    // (s % side, s / side), else in n columns (s) at a uniform height; both unbiased for the box
    // filter. Draws two numbers from rng.
    static glm::vec2 pixelPoint(uint32_t s, uint32_t n, Pcg32& rng);

    size_t triangleCount() const { return caster_.soup().size(); }
    size_t emitterCount() const { return emitters_.size(); }
    size_t punctualLightCount() const { return lights_.size(); }

private:
    struct Emitter {
        uint32_t triangle;
        float area;
    };
    // Chooses an emitter triangle by the CDF; returns its index in emitters_.
    uint32_t pickEmitter(float u) const;

    const Scene& scene_;
    PathTraceOptions options_;
    std::vector<uint32_t> triangleMaterial_;  // per soup triangle (filled before caster_ is built)
    ShadingNormalTable shading_;              // the specular triangles' NORMALs (filled with them)
    RayCaster caster_;
    std::vector<Emitter> emitters_;
    std::vector<float> emitterCdf_;         // inclusive prefix sums, last = 1
    std::vector<float> emitterAreaPdf_;     // per soup triangle: selection probability / area (0: none)
    std::vector<shared::PunctualLightData> lights_;
    float offsetScale_ = 1.0f;  // offsetRayOrigin's scale for this scene (as the Whitted pass uses it)
};

// The pixels any part of which may see an emitter (or the sky, where `sky` > 0), for error
// measures to leave out (a partly covered pixel mixes L_e with the surfaces' light): those any of
// kEmitterMaskSamples stratified camera rays of which sees one, grown by one pixel.
inline constexpr uint32_t kEmitterMaskSamples = 16;
std::vector<uint8_t> emitterPixels(const Scene& scene, const Camera& camera, uint32_t width, uint32_t height,
                                   float sky = 0.0f);

}  // namespace luz
