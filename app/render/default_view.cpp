// Choosing the side a camera-less scene is seen from (see default_view.h).
#include "render/default_view.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "raytrace/accel/bvh.h"
#include "raytrace/accel/ray.h"
#include "raytrace/whitted_cpu.h"
#include "render/camera_math.h"

namespace luz {
namespace {

constexpr uint32_t kProbeSide = 24;

std::string sideName(const glm::vec3& d) {
    std::string name;
    const char* axes = "XYZ";
    for (int i = 0; i < 3; ++i)
        if (d[i] != 0.0f) name += std::string(d[i] > 0.0f ? "+" : "-") + axes[i];
    return name;
}

Camera framedFrom(const Bounds& bounds, const glm::vec3& direction) {
    Camera c = defaultCamera(bounds);  // distance, field of view, near and far planes
    const float distance = glm::length(c.position - bounds.centre());
    const glm::vec3 d = glm::normalize(direction);
    c.position = bounds.centre() + distance * d;
    c.forward = -d;
    // Up is +Y, except looking straight along Y, where -Z (from above) or +Z (from below) is up.
    c.up = std::abs(d.y) > 0.999f ? glm::vec3(0.0f, 0.0f, d.y > 0.0f ? -1.0f : 1.0f) : glm::vec3(0.0f, 1.0f, 0.0f);
    c.up = glm::normalize(c.up - glm::dot(c.up, c.forward) * c.forward);
    return c;
}

}  // namespace

DefaultView defaultView(const Scene& scene) {
    TriangleSoup soup;
    std::vector<uint8_t> twoSided;
    for (const TriangleMesh& mesh : scene.meshes) {
        const bool both = mesh.material < scene.materials.size() && scene.materials[mesh.material].doubleSided;
        for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
            for (int k = 0; k < 3; ++k) soup.corners.push_back(mesh.positions[mesh.indices[t + size_t(k)]]);
            twoSided.push_back(both ? 1 : 0);
        }
    }
    const Bvh bvh = Bvh::build(soup);

    std::vector<glm::vec3> candidates = {{0, 0, 1}, {0, 0, -1}, {1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}};
    for (float x : {1.0f, -1.0f})
        for (float y : {1.0f, -1.0f})
            for (float z : {1.0f, -1.0f}) candidates.push_back({x, y, z});

    std::vector<DefaultView> views;
    for (const glm::vec3& d : candidates) {
        DefaultView view;
        view.camera = framedFrom(scene.bounds, d);
        view.side = sideName(d);
        RayCounters counters;
        int score = 0;
        for (uint32_t y = 0; y < kProbeSide; ++y)
            for (uint32_t x = 0; x < kProbeSide; ++x) {
                const Ray ray = primaryRay(view.camera, kProbeSide, kProbeSide, float(x) + 0.5f, float(y) + 0.5f);
                const RayHit hit = bvh.closestHit(prepareRay(ray), soup, counters);
                if (!hit.hit()) continue;
                const glm::vec3 n = triangleNormal(soup.corner(hit.triangle, 0), soup.corner(hit.triangle, 1),
                                                   soup.corner(hit.triangle, 2));
                score += twoSided[hit.triangle] || glm::dot(n, ray.dir) < 0.0f ? 1 : -1;
            }
        view.score = float(score) / float(kProbeSide * kProbeSide);
        views.push_back(view);
    }
    size_t best = 1;
    for (size_t i = 2; i < views.size(); ++i)
        if (views[i].score > views[best].score) best = i;
    const float front = views[0].score;
    const bool clearlyBetter = views[best].score > 1.25f * front && views[best].score > front + 0.05f;
    return clearlyBetter ? views[best] : views[0];
}

}  // namespace luz
