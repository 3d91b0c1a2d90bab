// The Embree anchor for luz's CPU ray pass (issue 5 item 8): the closest-hit rays the reflection
// pass casts (reflection and transmission rays below every specular pixel; first hits come from
// the visibility buffer and are not cast) through luz's CPU BVH (Wald 2007 binned SAH, watertight
// test) and through Intel Embree 3 (rtcIntersect1, one ray at a time), one thread each, so both
// figures are rays per second per core. Medians of --repeats runs, in one process.
//
//     luz_embree_anchor [SCENE] [--width W] [--max-patches N] [--repeats R]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <embree3/rtcore.h>

#include "core/error.h"
#include "radiosity/mesh/mesher.h"
#include "raytrace/whitted_cpu.h"
#include "scene/gltf_loader.h"

using namespace luz;

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct Options {
    std::string scene = std::string(LUZ_SOURCE_DIR) + "/scenes/mirror_glass.gltf";
    uint32_t width = 256;
    uint32_t maxPatches = 2000;
    int repeats = 5;
};

Options parse(int argc, char** argv) {
    Options o;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        const auto value = [&]() -> std::string {
            if (i + 1 >= argc) throw UsageError(a + " needs a value");
            return argv[++i];
        };
        if (a == "--width") o.width = uint32_t(std::stoul(value()));
        else if (a == "--max-patches") o.maxPatches = uint32_t(std::stoul(value()));
        else if (a == "--repeats") o.repeats = std::max(1, std::stoi(value()));
        else if (!a.empty() && a[0] == '-') throw UsageError("unknown option " + a);
        else o.scene = a;
    }
    return o;
}

// The rays the CPU reflection pass casts below the specular pixels of a width x width image.
std::vector<Ray> reflectionPassRays(const TraceScene& scene, const Camera& camera, uint32_t width, uint32_t height) {
    const WhittedTracer tracer(scene, TraceOptions{});
    std::vector<Ray> rays;
    std::vector<TraceSegment> path;
    for (uint32_t y = 0; y < height; ++y)
        for (uint32_t x = 0; x < width; ++x) {
            const Ray primary = primaryRay(camera, width, height, float(x) + 0.5f, float(y) + 0.5f);
            RayCounters c;
            const RayHit hit = tracer.caster().closestHit(primary, c);
            if (!hit.hit() || !scene.materials[scene.triangleMaterial[hit.triangle]].specular()) continue;
            path.clear();
            tracer.traceRay(primary, nullptr, &path);
            for (const TraceSegment& s : path)
                if (s.kind != SegmentKind::primary) rays.push_back(s.ray);
        }
    return rays;
}

struct EmbreeScene {
    RTCDevice device = nullptr;
    RTCScene scene = nullptr;
    double buildSeconds = 0.0;

    explicit EmbreeScene(const TriangleSoup& soup) {
        device = rtcNewDevice("threads=1");
        if (!device) throw Error("Embree: rtcNewDevice failed");
        const auto t0 = Clock::now();
        scene = rtcNewScene(device);
        rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
        RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
        auto* v = static_cast<float*>(
            rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), soup.corners.size()));
        auto* idx = static_cast<unsigned*>(
            rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), soup.size()));
        for (size_t i = 0; i < soup.corners.size(); ++i)
            v[3 * i] = soup.corners[i].x, v[3 * i + 1] = soup.corners[i].y, v[3 * i + 2] = soup.corners[i].z;
        for (unsigned i = 0; i < 3 * soup.size(); ++i) idx[i] = i;
        rtcCommitGeometry(g);
        rtcAttachGeometry(scene, g);
        rtcReleaseGeometry(g);
        rtcCommitScene(scene);
        buildSeconds = since(t0);
    }
    ~EmbreeScene() {
        if (scene) rtcReleaseScene(scene);
        if (device) rtcReleaseDevice(device);
    }
    EmbreeScene(const EmbreeScene&) = delete;
    EmbreeScene& operator=(const EmbreeScene&) = delete;

    RayHit closestHit(const Ray& r, RTCIntersectContext& context) const {
        RTCRayHit rh{};
        rh.ray.org_x = r.origin.x, rh.ray.org_y = r.origin.y, rh.ray.org_z = r.origin.z;
        rh.ray.dir_x = r.dir.x, rh.ray.dir_y = r.dir.y, rh.ray.dir_z = r.dir.z;
        rh.ray.tnear = r.tMin;
        rh.ray.tfar = r.tMax;
        rh.ray.mask = 0xffffffffu;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(scene, &context, &rh);
        RayHit out;
        if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID) out = {rh.ray.tfar, rh.hit.primID, rh.hit.u, rh.hit.v};
        return out;
    }
};

}  // namespace

int main(int argc, char** argv) {
    try {
        const Options o = parse(argc, argv);
        const Scene scene = loadScene(o.scene);
        MeshingOptions meshing;
        meshing.maxPatches = o.maxPatches;
        const PatchMesh mesh = meshScene(scene, meshing);
        const TraceScene traceScene =
            makeTraceScene(scene.materials, mesh, std::vector<glm::vec3>(mesh.vertices.size(), glm::vec3(0.0f)));
        const Camera camera = scene.cameras.empty() ? Camera{} : scene.cameras.front();
        const std::vector<Ray> rays = reflectionPassRays(traceScene, camera, o.width, o.width);
        if (rays.empty()) throw Error(o.scene + ": no specular pixel, so the reflection pass casts no rays");

        const auto tb = Clock::now();
        const Bvh bvh = Bvh::build(traceScene.triangles);
        const double luzBuild = since(tb);
        const EmbreeScene embree(traceScene.triangles);
        std::vector<PreparedRay> prepared;  // preparation is part of a traversal: timed below
        std::vector<RayHit> luzHits(rays.size()), embreeHits(rays.size());
        std::vector<double> luzSeconds, embreeSeconds;
        RayCounters counters;
        for (int r = 0; r < o.repeats; ++r) {
            RayCounters c;
            auto t0 = Clock::now();
            for (size_t i = 0; i < rays.size(); ++i) luzHits[i] = bvh.closestHit(prepareRay(rays[i]), traceScene.triangles, c);
            luzSeconds.push_back(since(t0));
            counters = c;
            RTCIntersectContext context;
            rtcInitIntersectContext(&context);
            t0 = Clock::now();
            for (size_t i = 0; i < rays.size(); ++i) embreeHits[i] = embree.closestHit(rays[i], context);
            embreeSeconds.push_back(since(t0));
        }
        // Agreement: both hit or both miss, and where both hit, the same t to 1e-4 relative (twin
        // triangles of doubleSided materials and shared edges may report different ids).
        size_t sameHitOrMiss = 0, sameT = 0, bothHit = 0;
        for (size_t i = 0; i < rays.size(); ++i) {
            if (luzHits[i].hit() == embreeHits[i].hit()) ++sameHitOrMiss;
            if (luzHits[i].hit() && embreeHits[i].hit()) {
                ++bothHit;
                if (std::fabs(luzHits[i].t - embreeHits[i].t) <= 1e-4f * std::max(1.0f, luzHits[i].t)) ++sameT;
            }
        }
        const double luzRate = double(rays.size()) / median(luzSeconds);
        const double embreeRate = double(rays.size()) / median(embreeSeconds);
        std::printf("scene %s: %u triangles, %zu patches, %ux%u image, %zu reflection-pass rays, %d repeats\n",
                    o.scene.c_str(), traceScene.size(), mesh.size(), o.width, o.width, rays.size(), o.repeats);
        std::printf("luz BVH  (1 thread): %.3f Mrays/s median (%.1f box, %.1f triangle tests per ray; build %.3f s)\n",
                    luzRate / 1e6, double(counters.boxTests) / double(rays.size()),
                    double(counters.triangleTests) / double(rays.size()), luzBuild);
        std::printf("Embree 3 (1 thread): %.3f Mrays/s median (rtcIntersect1, build quality high; build %.3f s)\n",
                    embreeRate / 1e6, embree.buildSeconds);
        std::printf("Embree / luz: %.2fx per core (goal: <= 3x): %s\n", embreeRate / luzRate,
                    embreeRate / luzRate <= 3.0 ? "met" : "not met");
        std::printf("agreement: %.4f%% same hit/miss, %.4f%% of common hits at the same t\n",
                    100.0 * double(sameHitOrMiss) / double(rays.size()),
                    bothHit ? 100.0 * double(sameT) / double(bothHit) : 100.0);
        return 0;
    } catch (const UsageError& e) {
        std::fprintf(stderr, "luz_embree_anchor: %s\n", e.what());
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "luz_embree_anchor: %s\n", e.what());
        return 1;
    }
}
