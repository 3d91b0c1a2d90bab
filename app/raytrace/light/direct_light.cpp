// Direct irradiance of punctual lights on patches, with shadow rays through light buffers.
#include "raytrace/light/direct_light.h"

#include <chrono>

#include "radiosity/form_factors/specular_paths.h"
#include "raytrace/light/specular/mirror_lights.h"

#include <tbb/blocked_range.h>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>

namespace luz {

std::vector<PatchSample> patchSamples(const PatchMesh& mesh, const Patch& patch, uint32_t k) {
    k = std::max(k, 1u);
    std::vector<PatchSample> out;
    if (patch.extraCount > 0) {
        // A grouped patch (radiosity/mesh/grouping.h: many small triangles): its polygons are the
        // strata, one sample at each one's centroid, weighted by its area.
        double total = 0.0;
        for (uint32_t q = 0; q < patch.polygonCount(); ++q) {
            const PatchPolygon poly = q == 0 ? PatchPolygon{patch.corners, patch.cornerCount, 0}
                                             : mesh.extraPolygons[patch.firstExtra + q - 1];
            const glm::vec3 a = mesh.vertices[poly.corners[0]];
            for (uint32_t c = 1; c + 1 < poly.cornerCount; ++c) {
                const glm::vec3 b = mesh.vertices[poly.corners[c]], d = mesh.vertices[poly.corners[c + 1]];
                const float w = 0.5f * glm::length(glm::cross(b - a, d - a));
                out.push_back({(a + b + d) / 3.0f, w});
                total += w;
            }
        }
        for (PatchSample& s : out) s.weight = total > 0.0 ? float(s.weight / total) : 1.0f / float(out.size());
        return out;
    }
    out.reserve(size_t(k) * k);
    const glm::vec3 p0 = mesh.vertices[patch.corners[0]], p1 = mesh.vertices[patch.corners[1]],
                    p2 = mesh.vertices[patch.corners[2]];
    if (patch.cornerCount == 4) {
        // Bilinear patch p(s, t), the midpoint of each of k x k strata, weighted by |dp/ds x dp/dt|
        // so a non-parallelogram quad is still integrated by area.
        const glm::vec3 p3 = mesh.vertices[patch.corners[3]];
        double total = 0.0;
        for (uint32_t j = 0; j < k; ++j)
            for (uint32_t i = 0; i < k; ++i) {
                const float s = (float(i) + 0.5f) / float(k), t = (float(j) + 0.5f) / float(k);
                const glm::vec3 p = (1 - s) * (1 - t) * p0 + s * (1 - t) * p1 + s * t * p2 + (1 - s) * t * p3;
                const glm::vec3 ds = (1 - t) * (p1 - p0) + t * (p2 - p3), dt = (1 - s) * (p3 - p0) + s * (p2 - p1);
                const float w = glm::length(glm::cross(ds, dt));
                out.push_back({p, w});
                total += w;
            }
        for (PatchSample& s : out) s.weight = total > 0.0 ? float(s.weight / total) : 1.0f / float(out.size());
        return out;
    }
    // Triangle: k^2 congruent sub-triangles (k steps along each edge), at their centroids.
    const float w = 1.0f / float(k * k);
    for (uint32_t i = 0; i < k; ++i)
        for (uint32_t j = 0; i + j < k; ++j) {
            const auto at = [&](float a, float b) { return (1 - a - b) * p0 + a * p1 + b * p2; };
            out.push_back({at((float(i) + 1.0f / 3) / float(k), (float(j) + 1.0f / 3) / float(k)), w});
            if (i + j + 1 < k) out.push_back({at((float(i) + 2.0f / 3) / float(k), (float(j) + 2.0f / 3) / float(k)), w});
        }
    return out;
}

TriangleSoup shadowSoup(const Scene& scene, const PatchMesh& mesh) {
    const std::vector<uint32_t> indices = mesh.triangleIndices();
    const std::vector<uint32_t> patches = mesh.trianglePatches();
    TriangleSoup soup;
    soup.corners.resize(indices.size());
    soup.flags.resize(patches.size());
    for (size_t t = 0; t < patches.size(); ++t) {
        for (size_t k = 0; k < 3; ++k) soup.corners[3 * t + k] = mesh.vertices[indices[3 * t + k]];
        soup.flags[t] = scene.materials.at(mesh.patches[patches[t]].material).doubleSided ? kFrontOnly : 0u;
    }
    return soup;
}

DirectLight computeDirectLight(const Scene& scene, const PatchMesh& mesh, const DirectLightOptions& options) {
    DirectLight out;
    if (scene.lights.empty()) return out;  // model only what the scene requires
    const auto start = std::chrono::steady_clock::now();
    const TriangleSoup soup = shadowSoup(scene, mesh);
    MirrorLights mirrors = options.mirrorBounces > 0 ? MirrorLights(scene, mesh, soup) : MirrorLights(soup);
    // The mirror legs' closest hits need the BVH (built otherwise only for directional lights).
    const ShadowTester tester(soup, scene.lights, !mirrors.empty());
    mirrors.prepare(tester, options.mirrorBounces, options.minWeight);
    const float scale = offsetScale(soup);  // ray origins moved off surfaces in proportion to the scene
    out.stats.lights = scene.lights.size();
    out.stats.mirrorPlanes = mirrors.planes().size();
    out.stats.mirrorBounces = mirrors.deepestChain();
    out.stats.mirrorImagesLeftOut = mirrors.leftOut();
    out.stats.buildSeconds = tester.buildSeconds();
    for (const LightBuffer& lb : tester.lightBuffers()) out.stats.lightBufferEntries += lb.stats().entries;

    out.irradiance.assign(mesh.size(), glm::dvec3(0.0));
    if (!mirrors.empty()) out.mirrored.assign(mesh.size(), glm::dvec3(0.0));
    tbb::combinable<ShadowStats> stats;
    tbb::parallel_for(tbb::blocked_range<size_t>(0, mesh.size(), 16), [&](const tbb::blocked_range<size_t>& r) {
        ShadowStats& local = stats.local();
        for (size_t i = r.begin(); i != r.end(); ++i) {
            const Patch& patch = mesh.patches[i];
            const glm::vec3 n = patch.normal;
            glm::dvec3 sum(0.0), mirrored(0.0);
            for (const PatchSample& s : patchSamples(mesh, patch, options.samplesPerSide)) {
                const glm::vec3 origin = offsetRayOrigin(s.point, n, scale);
                for (uint32_t l = 0; l < tester.lightCount(); ++l) {
                    if (!mirrors.empty())
                        mirrored += double(s.weight) * glm::dvec3(mirrors.irradiance(tester, l, s.point, n, origin, local));
                    const shared::LightSample ls = shared::punctualLightSample(tester.light(l), s.point);
                    const float cosTheta = glm::dot(n, ls.direction);
                    if (!(cosTheta > 0.0f) || ls.irradiance == glm::vec3(0.0f)) continue;  // no ray needed
                    if (tester.visible(l, origin, ls, local)) sum += double(s.weight * cosTheta) * glm::dvec3(ls.irradiance);
                }
            }
            out.irradiance[i] = sum;
            if (!mirrors.empty()) out.mirrored[i] = mirrored;
        }
    });
    stats.combine_each([&](const ShadowStats& s) { out.stats.shadow += s; });

    // What the images cannot aim at: glass, curved mirrors, flat-mirror paths beyond the images.
    if (options.mirrorBounces > 0 && options.caustics.raysPerPatch > 0) {
        const std::shared_ptr<const SpecularPaths> paths =
            makeSpecularPaths(scene, mesh, SpecularPathOptions{options.mirrorBounces, options.minWeight});
        if (paths) {
            std::vector<shared::PunctualLightData> lights;
            std::vector<uint32_t> imageDepth;
            for (uint32_t l = 0; l < tester.lightCount(); ++l) {
                lights.push_back(tester.light(l));
                imageDepth.push_back(mirrors.imageDepth(l));
            }
            const CausticLight caustic = computeCausticLight(mesh, *paths, lights, imageDepth, options.caustics);
            out.stats.caustics = caustic.stats;
            if (!caustic.irradiance.empty()) {
                if (out.mirrored.empty()) out.mirrored.assign(mesh.size(), glm::dvec3(0.0));
                for (size_t i = 0; i < mesh.size(); ++i) out.mirrored[i] += caustic.irradiance[i];
            }
        }
    }
    out.stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return out;
}

}  // namespace luz
