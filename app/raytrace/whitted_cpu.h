// Whitted ray tracing on the CPU (Whitted 1980, "An Improved Illumination Model for Shaded Display").
// I = I_local + k_r I_r + k_t I_t, the ray tree walked iteratively with an explicit stack.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include <glm/glm.hpp>

#include "raytrace/accel/accel.h"
#include "raytrace/light/pixel_direct.h"
#include "raytrace/accel/ray.h"
#include "raytrace/light/shadow_rays.h"
#include "raytrace/trace_scene.h"
#include "render/image.h"
#include "scene/scene.h"

namespace luz {

struct TraceOptions {
    uint32_t maxDepth = 5;    // bounces after the primary ray; 0: I_local only
    float minWeight = 0.01f;  // a branch whose product of k's (max channel) falls below is not traced
    Accel accel = Accel::bvh;
    glm::vec3 sky{0.0f};      // radiance a ray that leaves the scene returns (the uniform sky; 0: black)
    // `--direct pixel`: every diffuse hit (the first one included) adds rho H / pi, H its direct
    // irradiance by shadow rays (raytrace/light/pixel_direct.h), to I_local, which then must hold the
    // solution without its direct light (raytrace/light/indirect_light.h). The sky's direct light comes
    // from `sky` by visibility rays.
    bool directPixel = false;
    uint32_t lightSamples = kDefaultLightSamples;  // per shading point and emitter (and sky directions)
    static constexpr uint32_t kDefaultLightSamples = 16;
};

struct TraceStats {
    uint64_t primaryRays = 0;
    uint64_t rays = 0;               // every ray cast: primary, reflected, transmitted
    uint64_t reflectionRays = 0;
    uint64_t transmissionRays = 0;
    uint64_t totalInternalReflections = 0;
    uint64_t cutByWeight = 0;        // branches left untraced: weight below minWeight
    uint64_t cutByDepth = 0;         // specular hits at maxDepth (their branches left untraced)
    uint64_t boxTests = 0;
    uint64_t triangleTests = 0;
    uint64_t cellVisits = 0;         // grid only
    uint64_t shadowRays = 0;         // highlight shadow rays towards punctual lights (not in rays)
    uint64_t shadowTriangleTests = 0;  // their ray-triangle tests (light-buffer lists)
    uint64_t highlights = 0;         // highlights added (lights seen at specular hits)
    uint64_t directPoints = 0;       // shading points given direct light by shadow rays (--direct pixel)
    uint64_t directShadowRays = 0;   // their shadow and sky rays (not in rays nor shadowRays)
    uint64_t directShadowTests = 0;  // their ray-triangle tests
    double buildSeconds = 0.0;       // accelerator build
    double traceSeconds = 0.0;       // wall time of traceImage's rays

    double boxTestsPerRay() const { return rays ? double(boxTests) / double(rays) : 0.0; }
    double triangleTestsPerRay() const { return rays ? double(triangleTests) / double(rays) : 0.0; }
    double cellVisitsPerRay() const { return rays ? double(cellVisits) / double(rays) : 0.0; }
    double testsPerShadowRay() const { return shadowRays ? double(shadowTriangleTests) / double(shadowRays) : 0.0; }
    double raysPerSecond() const { return traceSeconds > 0.0 ? double(rays) / traceSeconds : 0.0; }
    TraceStats& operator+=(const TraceStats& o);
};

enum class SegmentKind : uint8_t { primary, reflection, transmission };

// One ray of the tree, as traceRay's optional path records them (in the order they are cast).
struct TraceSegment {
    Ray ray;
    glm::vec3 weight{1.0f};  // product of the k's above it
    uint32_t depth = 0;
    SegmentKind kind = SegmentKind::primary;
    RayHit hit;
};

// Builds the chosen accelerator once; keeps a reference to the scene (which must outlive it).
// At a hit: the front side (counter-clockwise) adds weight x I_local; metals reflect
// metalReflectance; dielectrics split dielectricWeight by exact Fresnel, entering (index 1/n) when
// the ray meets the front side, leaving (n) otherwise, all to reflection under total internal
// reflection. The back of a one-sided non-dielectric surface is black and ends the branch (it has no
// patches); triangles of doubleSided materials are hit from the front only (their twin covers the
// back), so a doubleSided dielectric is always "entered". Specular hits reflect and refract about the
// interpolated shading normal where the triangle has one (scene.shading), with shared/ray_math.h's
// guard falling back to the geometric normal; flat facets elsewhere.
// Punctual lights (scene.lights) add a highlight at each specular hit whose branch is traced on
// (below maxDepth, weight above minWeight), behind a shadow ray through the light's light buffer:
// k_r f(l, v) E cos(theta_l) with the microfacet Blinn-Phong lobe of shaders/shared/punctual.h,
// k_r the hit's mirror coefficient (metalReflectance, or dielectricWeight x Fresnel). Without
// lights nothing is built and nothing is cast.
class WhittedTracer {
public:
    WhittedTracer(const TraceScene& scene, const TraceOptions& options);

    // Radiance arriving at ray.origin along -ray.dir. stats (added to) and path may be null.
    // pixel: fixes the direct light's random numbers (raytrace/light/pixel_direct.h).
    glm::vec3 traceRay(const Ray& ray, TraceStats* stats = nullptr, std::vector<TraceSegment>* path = nullptr,
                       uint32_t pixel = 0) const;
    // The same tree when the primary ray's first hit is known already (the visibility buffer, or
    // firstFrontHit): seesEmitter (if not null): whether that hit is the front of an emitter.
    // `firstHit` is taken as the primary ray's hit, which is not cast and not counted in stats.rays
    // (only in primaryRays); every ray after it is. share: which part of the pixel's one set of
    // light samples this subpixel sample draws (--spp; every slot passes the same pixel).
    glm::vec3 traceFromHit(const Ray& primary, const RayHit& firstHit, TraceStats* stats = nullptr,
                           std::vector<TraceSegment>* path = nullptr, uint32_t pixel = 0, LightShare share = {},
                           bool* seesEmitter = nullptr) const;
    // The raster pass's first hit along a primary ray: the nearest triangle that faces the ray (the
    // raster pass culls back faces; a doubleSided surface's twin is its back), or a miss. casts:
    // added to with the rays it cast (one, and one more past each back face).
    RayHit firstFrontHit(const Ray& primary, uint64_t& casts, TraceStats* stats = nullptr) const;
    // One primary ray per pixel centre, rows in parallel (TBB); the image does not depend on the
    // thread count. emitterMask marks pixels whose primary ray hits the front of an emitter.
    ImageRGB traceImage(const Camera& camera, uint32_t width, uint32_t height, TraceStats* stats = nullptr) const;

    const RayCaster& caster() const { return caster_; }
    const TraceOptions& options() const { return options_; }
    const TraceScene& scene() const { return scene_; }
    // Which pixels the ray pass replaces: a specular visible triangle, or any with --direct pixel.
    bool traces(uint32_t triangle) const;
    // luz view: a tracer built with directPixel shades its diffuse hits with the solution alone
    // (--direct patch's trees) while `on` is false, so one accelerator serves the window while it
    // moves and once it rests. Built without directPixel, it stays off.
    void setDirectPixel(bool on) { directOn_ = on && direct_.has_value(); }
    bool directPixel() const { return directOn_; }

private:
    struct Pending {
        Ray ray;
        glm::vec3 weight;
        uint32_t depth;
        SegmentKind kind;
    };
    glm::vec3 trace(const Ray& ray, std::vector<Pending>& stack, TraceStats& stats, std::vector<TraceSegment>* path,
                    bool* seesEmitter, const RayHit* firstHit = nullptr, uint32_t pixel = 0,
                    LightShare share = {}) const;
    // Sum of the unshadowed lights' highlights at a specular hit (facing: unit geometric normal on
    // the viewer's side, which offsets the shadow rays; shading: the normal the lobe is about;
    // specular: k_r there).
    glm::vec3 highlights(const glm::vec3& point, const glm::vec3& facing, const glm::vec3& shading,
                         const glm::vec3& toViewer, const glm::vec3& specular, float roughness, TraceStats& stats) const;

    const TraceScene& scene_;
    TraceOptions options_;
    RayCaster caster_;
    float offsetScale_ = 1.0f;  // offsetRayOrigin's scale for this scene
    std::optional<ShadowTester> shadows_;  // when the scene has punctual lights, or for --direct pixel
    std::optional<PixelDirectLight> direct_;  // --direct pixel only
    bool directOn_ = false;                   // direct_ is used (setDirectPixel)
};

// The primary ray through image point (px, py) in pixels (pixel centres at +0.5), row 0 at the top,
// matching the raster pass's camera (camera_math.h): unit direction, t from the near plane on.
Ray primaryRay(const Camera& camera, uint32_t width, uint32_t height, float px, float py);

// One-shot forms (build the accelerator, then trace).
ImageRGB traceImage(const TraceScene& scene, const Camera& camera, uint32_t width, uint32_t height,
                    const TraceOptions& options, TraceStats* stats = nullptr);
glm::vec3 traceRay(const TraceScene& scene, const glm::vec3& origin, const glm::vec3& dir, const TraceOptions& options,
                   TraceStats* stats = nullptr, std::vector<TraceSegment>* path = nullptr);

}  // namespace luz
