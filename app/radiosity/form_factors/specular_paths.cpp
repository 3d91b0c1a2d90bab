// Extended form factors: hemicube cells continued through ideal specular surfaces (Wallace,
// Cohen & Greenberg 1987; Sillion & Puech 1989).
#include "radiosity/form_factors/specular_paths.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/strings.h"
#include "raytrace/accel/accel.h"
#include "raytrace/accel/ray.h"
#include "scene/materials.h"
#include "shared/ray_math.h"

namespace luz {
namespace {

float maxChannel(const glm::vec3& c) { return std::max({c.r, c.g, c.b}); }

}  // namespace

bool sceneHasSpecular(const Scene& scene) {
    for (const Material& m : scene.materials)
        if (m.specular()) return true;
    return false;
}

bool specularTints(const Material& m) {
    auto grey = [](const glm::vec3& c) { return c.r == c.g && c.g == c.b; };
    return m.specular() && (!grey(m.metalReflectance) || (m.dielectricWeight > 0.0f && !grey(m.transmissionTint)));
}

bool sceneSpecularTints(const Scene& scene) {
    for (const Material& m : scene.materials)
        if (specularTints(m)) return true;
    return false;
}

namespace {

// A surface that keeps its own cells: specular and diffuse, or specular and emitting.
bool keepsOwnCells(const Material& m) { return m.specular() && (m.rho != glm::vec3(0.0f) || m.emits()); }

// What such a surface passes on at most in channel c: its metal's k_r plus its glass's Fresnel
// terms (which add up to 1) times the tint where it is above 1 (raySpecularSplit).
double passedOn(const Material& m, int c) {
    return double(m.metalReflectance[c]) + double(m.dielectricWeight) * std::max(1.0f, m.transmissionTint[c]);
}

}  // namespace

double extendedRowBound(const Scene& scene, const SpecularPathOptions& options) {
    double k = 0.0;
    for (const Material& m : scene.materials)
        if (keepsOwnCells(m))
            for (int c = 0; c < 3; ++c) k = std::max(k, passedOn(m, c));
    if (k == 0.0 || options.maxDepth == 0) return 1.0;
    // Level 0 is the cell's own deposit; level n's branches weigh k^n at most together, and none
    // lighter than --min-weight is followed.
    double sum = 1.0, weight = 1.0;
    for (uint32_t n = 1; n <= options.maxDepth + 1; ++n) {
        weight *= std::min(k, 1.0);
        if (weight < double(options.minWeight)) break;
        sum += weight;
    }
    return sum;
}

double passingAlbedo(const Scene& scene) {
    double albedo = 0.0;
    for (const Material& m : scene.materials)
        if (keepsOwnCells(m))
            for (int c = 0; c < 3; ++c) albedo = std::max(albedo, double(m.rho[c]) + passedOn(m, c));
    return albedo;
}

SpecularPaths::SpecularPaths(const Scene& scene, const PatchMesh& mesh, SpecularPathOptions options)
    : scene_(scene), mesh_(mesh), options_(options) {
    if (options.maxDepth > kMaxSpecularDepth)
        throw Error(strf("extended form factors: --max-depth %u is above %u", options.maxDepth, kMaxSpecularDepth));
    if (!(options.minWeight >= 0.0f && options.minWeight <= 1.0f))
        throw Error(strf("extended form factors: --min-weight %g must be in [0, 1]", double(options.minWeight)));
    rowBound_ = extendedRowBound(scene, options);
    specular_.assign(mesh.size(), 0);
    ownCells_.assign(mesh.size(), 1);
    transmits_.assign(mesh.size(), 0);
    for (uint32_t p = 0; p < mesh.size(); ++p) {
        const Material& m = scene.materials.at(mesh.patches[p].material);
        if (!m.specular()) continue;
        specular_[p] = 1;
        transmits_[p] = m.dielectricWeight > 0.0f;
        any_ = true;
        // What a branch's weight is multiplied by here (walk below): a metal's k_r, a dielectric's
        // Fresnel terms (the same in every channel) times its transmission tint.
        if (specularTints(m)) chromatic_ = true;
        const glm::vec3 rho = mesh.texturing.empty() ? m.rho : mesh.texturing.reflectance[p];
        const glm::vec3 emitted = mesh.texturing.empty() ? m.emittedRadiance : mesh.texturing.emittedRadiance[p];
        ownCells_[p] = rho != glm::vec3(0.0f) || emitted != glm::vec3(0.0f);
    }
    // The patch polygons as triangles. A double-sided material's surface has a twin patch facing
    // the other way: each triangle then counts from its front only, so a ray takes the twin that
    // faces it (as the ray pass's soup does, trace_scene.cpp).
    TriangleSoup soup;
    const std::vector<uint32_t> indices = mesh.triangleIndices();
    trianglePatch_ = mesh.trianglePatches();
    soup.corners.reserve(indices.size());
    for (uint32_t index : indices) soup.corners.push_back(mesh.vertices[index]);
    soup.flags.resize(trianglePatch_.size());
    for (size_t t = 0; t < trianglePatch_.size(); ++t)
        soup.flags[t] = scene.materials.at(mesh.patches[trianglePatch_[t]].material).doubleSided ? kFrontOnly : 0u;
    offsetScale_ = luz::offsetScale(soup);
    // The glTF NORMALs of curved mirrors and glass on these triangles, as the ray pass carries
    // them (the same soup order as makeTraceScene's: triangleIndices, trianglePatches).
    std::vector<uint32_t> triangleMaterial(trianglePatch_.size());
    for (size_t t = 0; t < trianglePatch_.size(); ++t) triangleMaterial[t] = mesh.patches[trianglePatch_[t]].material;
    shading_ = shadingNormalsFor(scene, soup, triangleMaterial);
    caster_ = std::make_unique<RayCaster>(std::move(soup), Accel::bvh);
}

SpecularPaths::~SpecularPaths() = default;

template <class Land, class Escape>
void SpecularPaths::walk(const Ray& ray, Land&& land, Escape&& escape, uint64_t& rays) const {
    struct Branch {
        Ray ray;
        glm::vec3 weight;
        uint32_t depth;
        bool nonPlanar;  // some bounce off glass or a curved mirror
        float distance;  // travelled from the ray's origin, metres
    };
    // Depth first, each level leaves at most one sibling pending: maxDepth + 2 entries.
    Branch stack[kMaxSpecularDepth + 2];
    int top = 0;
    stack[top++] = {ray, glm::vec3(1.0f), 0, false, 0.0f};
    RayCounters counters;
    while (top > 0) {
        const Branch b = stack[--top];
        ++rays;
        const RayHit hit = caster_->closestHit(b.ray, counters);
        if (!hit.hit()) {  // out of the scene: the sky's, as an empty cell is
            escape(b.weight, b.depth);
            continue;
        }
        const TriangleSoup& soup = caster_->soup();
        const glm::vec3 p0 = soup.corner(hit.triangle, 0), p1 = soup.corner(hit.triangle, 1),
                        p2 = soup.corner(hit.triangle, 2);
        const glm::vec3 ng = triangleNormal(p0, p1, p2);
        const float ngLength = glm::length(ng);
        if (!(ngLength > 0.0f) || !std::isfinite(ngLength)) continue;
        const glm::vec3 normal = ng / ngLength;  // flat: the geometric normal of the triangle hit
        const glm::vec3 v = glm::normalize(b.ray.dir);
        const float distance = b.distance + hit.t * glm::length(b.ray.dir);
        const bool front = glm::dot(v, normal) < 0.0f;
        const uint32_t patch = trianglePatch_[hit.triangle];
        const Material& m = scene_.materials[mesh_.patches[patch].material];
        const bool dielectric = m.dielectricWeight > 0.0f;
        if (!front && !dielectric) continue;  // the back of an opaque surface: absorbed, as in the hemicube
        if (front && keepsOwnCells(patch)) land(SpecularLanding{patch, b.weight, b.depth, b.nonPlanar, distance});
        if (!specular(patch) || b.depth >= options_.maxDepth) continue;

        // The same k_r, k_t and directions as the ray pass (whitted_cpu.cpp): about the interpolated
        // shading normal where the triangle has one and the guard of shared/ray_math.h keeps it
        // (else the flat normal); ray origins offset along the geometric normal.
        const glm::vec3 facing = front ? normal : -normal;
        const glm::vec3 point = (1.0f - hit.u - hit.v) * p0 + hit.u * p1 + hit.v * p2;
        const float etaI = front ? 1.0f : m.ior, etaT = front ? m.ior : 1.0f;
        const float eta = etaI / etaT;
        const glm::vec3 shading = shading_.at(hit.triangle, hit.u, hit.v);
        const glm::vec3 n = shared::raySpecularNormal(v, facing, front ? shading : -shading, dielectric ? eta : 0.0f);
        const shared::RaySpecularSplit split =
            shared::raySpecularSplit(v, n, etaI, etaT, m.metalReflectance, m.dielectricWeight, m.transmissionTint);
        const glm::vec3 kr = split.kr, kt = split.kt, transmitted = split.transmitted;
        // Flat mirrors are what the punctual lights' images cover (raytrace/light/specular/mirror_lights.h).
        const bool nonPlanar = b.nonPlanar || dielectric || shading_.smooth(hit.triangle);
        const glm::vec3 wt = b.weight * kt, wr = b.weight * kr;
        if (maxChannel(wt) > 0.0f && maxChannel(wt) >= options_.minWeight)
            stack[top++] = {Ray{offsetRayOrigin(point, -facing, offsetScale_), transmitted, 0.0f, kRayInfinity}, wt,
                            b.depth + 1, nonPlanar, distance};
        if (maxChannel(wr) > 0.0f && maxChannel(wr) >= options_.minWeight)
            stack[top++] = {Ray{offsetRayOrigin(point, facing, offsetScale_),
                                shared::rayMirrorDirection(v, n), 0.0f, kRayInfinity},
                            wr, b.depth + 1, nonPlanar, distance};
    }
}

double SpecularPaths::followCell(const glm::vec3& eye, const glm::vec3& dir, double dff,
                                 std::span<glm::dvec3> deposit, uint64_t& rays, double* throughSpecular,
                                 bool cellCounted) const {
    double escaped = 0.0;
    walk(
        Ray{eye, dir, 0.0f, kRayInfinity},
        [&](const SpecularLanding& l) {
            if (cellCounted && l.depth == 0) return;  // the row has the cell for its patch already
            if (!deposit.empty()) deposit[l.patch] += dff * glm::dvec3(l.weight);
        },
        [&](const glm::vec3& weight, uint32_t depth) {
            const double share = dff * luminance(glm::dvec3(weight));
            escaped += share;
            if (throughSpecular && depth > 0) *throughSpecular += share;
        },
        rays);
    return escaped;
}

void SpecularPaths::followLight(const glm::vec3& origin, const glm::vec3& dir,
                                const std::function<void(const SpecularLanding&)>& land, uint64_t& rays) const {
    walk(Ray{origin, dir, 0.0f, kRayInfinity}, land, [](const glm::vec3&, uint32_t) {}, rays);
}

std::shared_ptr<const SpecularPaths> makeSpecularPaths(const Scene& scene, const PatchMesh& mesh,
                                                       SpecularPathOptions options) {
    if (options.maxDepth == 0 || !sceneHasSpecular(scene)) return nullptr;
    auto paths = std::make_shared<SpecularPaths>(scene, mesh, options);
    if (!paths->any()) return nullptr;
    return paths;
}

}  // namespace luz
