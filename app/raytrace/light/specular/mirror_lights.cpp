// Virtual lights: punctual lights mirrored in planar mirrors, each seen through its mirror's polygon.
#include "raytrace/light/specular/mirror_lights.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <unordered_map>

#include "raytrace/shading_normals.h"

namespace luz {

namespace {

glm::vec3 reflectPoint(const glm::vec3& p, const glm::vec3& n, float offset) {
    return p - 2.0f * (glm::dot(n, p) - offset) * n;
}
glm::vec3 reflectDirection(const glm::vec3& v, const glm::vec3& n) { return v - 2.0f * glm::dot(n, v) * n; }

}  // namespace

shared::PunctualLightData mirroredLight(const shared::PunctualLightData& light, const glm::vec3& n, float offset) {
    shared::PunctualLightData image = light;
    if (light.positionType.w != shared::kLightDirectional)
        image.positionType = glm::vec4(reflectPoint(glm::vec3(light.positionType), n, offset), light.positionType.w);
    image.directionRange = glm::vec4(reflectDirection(glm::vec3(light.directionRange), n), light.directionRange.w);
    return image;
}

MirrorLights::MirrorLights(const Scene& scene, const PatchMesh& mesh, const TriangleSoup& soup)
    : soup_(&soup), scale_(offsetScale(soup)) {
    const std::vector<uint32_t> patches = mesh.trianglePatches();
    const uint32_t count = soup.size();
    trianglePlane_.assign(count, kNoPlane);
    triangleKr_.assign(count, glm::vec3(0.0f));
    std::vector<uint32_t> material(count);
    bool anyMetal = false;
    for (uint32_t t = 0; t < count; ++t) {
        material[t] = mesh.patches[patches[t]].material;
        const Material& m = scene.materials.at(material[t]);
        anyMetal = anyMetal || (m.metalReflectance != glm::vec3(0.0f) && m.dielectricWeight == 0.0f);
    }
    if (!anyMetal) return;  // nothing is built for a scene without mirrors
    // Curved mirrors reflect about their NORMALs (shading_normals.h): not planes, left out.
    const ShadingNormalTable shading = shadingNormalsFor(scene, soup, material);
    // Triangles of one plane share it, found by hashing the plane quantised to 2^-16 (normal
    // components, and offset in the scene's scale): the mesher's cuts of one glTF quad are coplanar
    // to float rounding, so a mirror made of pieces of one plane is one mirror, the polygon it is,
    // in time linear in the triangles. A plane split in two by a bin edge (rare) only makes two
    // mirrors of nearly the same plane, each with its own triangles: which plane a hit belongs to is
    // its triangle's, so no light is doubled or lost.
    using Key = std::array<int64_t, 4>;
    struct KeyHash {
        size_t operator()(const Key& k) const {
            size_t h = 1469598103934665603ull;
            for (int64_t v : k) h = (h ^ size_t(v)) * 1099511628211ull;
            return h;
        }
    };
    const auto keyOf = [this](const glm::vec3& n, float offset) {
        const auto q = [](float v) { return int64_t(std::llround(double(v) * 65536.0)); };
        return Key{q(n.x), q(n.y), q(n.z), q(offset / scale_)};
    };
    std::unordered_map<Key, uint32_t, KeyHash> planeOf;
    for (uint32_t t = 0; t < count; ++t) {
        const Material& m = scene.materials.at(material[t]);
        if (m.metalReflectance == glm::vec3(0.0f) || m.dielectricWeight > 0.0f || shading.smooth(t)) continue;
        const glm::vec3 p0 = soup.corner(t, 0), p1 = soup.corner(t, 1), p2 = soup.corner(t, 2);
        const glm::vec3 ng = triangleNormal(p0, p1, p2);
        const float length = glm::length(ng);
        if (!(length > 0.0f) || !std::isfinite(length)) continue;
        const glm::vec3 n = ng / length;
        const float offset = glm::dot(n, (p0 + p1 + p2) / 3.0f);
        const auto [it, added] = planeOf.try_emplace(keyOf(n, offset), uint32_t(planes_.size()));
        const uint32_t plane = it->second;
        if (added) {
            planes_.push_back({n, offset, Bounds{}});
            planeKr_.push_back(0.0f);
        }
        for (const glm::vec3& p : {p0, p1, p2}) planes_[plane].bounds.extend(p);
        trianglePlane_[t] = plane;
        triangleKr_[t] = m.metalReflectance;
        planeKr_[plane] = std::max({planeKr_[plane], m.metalReflectance.x, m.metalReflectance.y, m.metalReflectance.z});
    }
    // A doubleSided mirror's two sides are two planes (the key negated): light cannot go from one
    // to the other (it would pass through the mirror), so a chain never takes them in a row.
    twin_.assign(planes_.size(), kNoPlane);
    for (const auto& [key, plane] : planeOf) {
        const auto other = planeOf.find(Key{-key[0], -key[1], -key[2], -key[3]});
        if (other != planeOf.end()) twin_[plane] = other->second;
    }
}

namespace {

// Whether light (or an image) reaches the front of the plane: it lies in front (point, spot), or
// travels against the plane's normal (directional).
bool inFront(const shared::PunctualLightData& light, const MirrorPlane& plane) {
    if (light.positionType.w == shared::kLightDirectional)
        return glm::dot(glm::vec3(light.directionRange), plane.normal) < 0.0f;
    return glm::dot(plane.normal, glm::vec3(light.positionType)) - plane.offset > 0.0f;
}

}  // namespace

void MirrorLights::prepare(const ShadowTester& tester, uint32_t maxBounces, float minWeight) {
    chains_.assign(tester.lightCount(), {});
    imageDepth_.assign(tester.lightCount(), 0);
    chainPlanes_.clear();
    deepest_ = 0;
    leftOut_ = false;
    if (planes_.empty() || maxBounces == 0) return;
    struct Node {
        shared::PunctualLightData image;
        std::vector<uint32_t> planes;  // from the light
        float weight;
    };
    for (uint32_t l = 0; l < tester.lightCount(); ++l) {
        std::vector<Chain>& out = chains_[l];
        imageDepth_[l] = maxBounces;
        std::vector<Node> level = {{tester.light(l), {}, 1.0f}};
        for (uint32_t depth = 1; depth <= maxBounces && !level.empty(); ++depth) {
            std::vector<Node> next;
            bool over = false;
            for (const Node& parent : level) {
                for (uint32_t q = 0; q < planes_.size() && !over; ++q) {
                    // No plane twice in a row, nor its other side.
                    if (!parent.planes.empty() && (parent.planes.back() == q || twin_[parent.planes.back()] == q))
                        continue;
                    if (!inFront(parent.image, planes_[q])) continue;
                    const float weight = parent.weight * planeKr_[q];
                    if (depth > 1 && weight < minWeight) continue;
                    over = out.size() + next.size() >= kMaxImageChains;
                    if (over) break;
                    Node child{mirroredLight(parent.image, planes_[q].normal, planes_[q].offset), parent.planes, weight};
                    child.planes.push_back(q);
                    next.push_back(std::move(child));
                }
                if (over) break;
            }
            if (over) {  // this depth would pass the cap: left out whole
                if (depth == 1) leftOut_ = true;
                imageDepth_[l] = depth - 1;
                break;
            }
            for (const Node& node : next) {
                out.push_back({node.image, uint32_t(chainPlanes_.size()), depth});
                chainPlanes_.insert(chainPlanes_.end(), node.planes.begin(), node.planes.end());
            }
            if (!next.empty()) deepest_ = std::max(deepest_, depth);
            level = std::move(next);
        }
    }
}

glm::vec3 MirrorLights::irradiance(const ShadowTester& tester, uint32_t light, const glm::vec3& point,
                                   const glm::vec3& normal, const glm::vec3& origin, ShadowStats& stats) const {
    glm::vec3 sum(0.0f);
    if (light >= chains_.size()) return sum;
    for (const Chain& chain : chains_[light]) sum += chainIrradiance(tester, light, chain, point, normal, origin, stats);
    return sum;
}

glm::vec3 MirrorLights::chainIrradiance(const ShadowTester& tester, uint32_t light, const Chain& chain,
                                        const glm::vec3& point, const glm::vec3& normal, const glm::vec3& origin,
                                        ShadowStats& stats) const {
    const uint32_t* sequence = chainPlanes_.data() + chain.first;
    const MirrorPlane& last = planes_[sequence[chain.depth - 1]];
    const bool directional = chain.image.positionType.w == shared::kLightDirectional;
    const float margin = 1e-4f * scale_;  // of the bounds test only: the ray decides
    const auto outside = [margin](const MirrorPlane& plane, const glm::vec3& p) {
        return glm::any(glm::lessThan(p, plane.bounds.min - margin)) ||
               glm::any(glm::greaterThan(p, plane.bounds.max + margin));
    };
    // Cheap rejects first (a faceted metal has a plane a facet): the point on the last mirror's
    // reflecting side, the line to the image through that mirror's box, the image in front of the
    // receiver.
    const float height = glm::dot(last.normal, origin) - last.offset;
    if (!(height > 0.0f)) return glm::vec3(0.0f);
    const glm::vec3 toImage = directional ? -glm::vec3(chain.image.directionRange)
                                          : glm::vec3(chain.image.positionType) - origin;
    const float towards = -glm::dot(last.normal, toImage);  // > 0: the line meets the plane
    if (!(towards > 0.0f) || !(glm::dot(normal, toImage) > 0.0f)) return glm::vec3(0.0f);
    if (outside(last, origin + (height / towards) * toImage)) return glm::vec3(0.0f);  // no ray
    const shared::LightSample s = shared::punctualLightSample(chain.image, point);
    const float cosTheta = glm::dot(normal, s.direction);
    if (!(cosTheta > 0.0f) || s.irradiance == glm::vec3(0.0f)) return glm::vec3(0.0f);

    // From the receiver back towards the light: at each mirror, the first surface along the ray
    // must be that mirror (the mirror point inside its polygon, the leg before it clear), and the
    // reflected ray goes on towards the previous image.
    glm::vec3 from = origin, dir = s.direction, weight(1.0f), mirrorPoint(0.0f);
    for (uint32_t j = chain.depth; j-- > 0;) {
        const uint32_t q = sequence[j];
        const MirrorPlane& plane = planes_[q];
        const float h = glm::dot(plane.normal, from) - plane.offset;
        const float in = -glm::dot(plane.normal, dir);
        if (!(h > 0.0f) || !(in > 0.0f)) return glm::vec3(0.0f);
        const float tPlane = h / in;
        if (j + 1 < chain.depth && outside(plane, from + tPlane * dir)) return glm::vec3(0.0f);
        ++stats.shadowRays;
        RayCounters counters;
        const RayHit hit = tester.bvh().closestHit(
            prepareRay(Ray{from, dir, 0.0f, tPlane * (1.0f + 1e-3f) + margin}), *soup_, counters);
        stats.triangleTests += counters.triangleTests;
        stats.boxTests += counters.boxTests;
        if (!hit.hit() || trianglePlane_[hit.triangle] != q) {
            ++stats.occluded;
            return glm::vec3(0.0f);
        }
        weight *= triangleKr_[hit.triangle];
        mirrorPoint = from + hit.t * dir;
        from = offsetRayOrigin(mirrorPoint, plane.normal, scale_);  // off the mirror, on its reflecting side
        dir = reflectDirection(dir, plane.normal);
    }
    // The leg from the first mirror to the light: a shadow ray.
    const shared::PunctualLightData& real = tester.light(light);
    if (!tester.visible(light, from, shared::punctualLightSample(real, mirrorPoint), stats)) return glm::vec3(0.0f);
    return weight * cosTheta * s.irradiance;
}

}  // namespace luz
