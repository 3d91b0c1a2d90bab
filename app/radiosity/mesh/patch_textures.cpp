// Texture means over patches and corner texture coordinates (see patch_textures.h).
#include "radiosity/mesh/patch_textures.h"

#include <algorithm>
#include <cmath>

#include <tbb/parallel_for.h>

#include "core/log.h"
#include "raytrace/accel/bvh.h"
#include "raytrace/accel/ray.h"
#include "scene/texture_sampler.h"

namespace luz {
namespace {

constexpr uint32_t kMinSamplesPerSide = 2, kMaxSamplesPerSide = 32;

// Input triangles of textured materials, and where each came from.
struct Sources {
    TriangleSoup soup;
    std::vector<uint32_t> mesh, firstIndex;  // per soup triangle: scene mesh, index of its first corner
    Bvh bvh;
};

// The affine map from a point in a source triangle's plane to one texture coordinate set.
struct UvMap {
    glm::vec3 p0{0.0f}, e1{0.0f}, e2{0.0f};
    glm::vec2 t0{0.0f}, d1{0.0f}, d2{0.0f};
    float d00 = 0, d01 = 0, d11 = 0, inverse = 0;

    UvMap() = default;
    UvMap(const TriangleMesh& m, uint32_t first, uint32_t set, const TextureRef& ref) {
        const uint32_t a = m.indices[first], b = m.indices[first + 1], c = m.indices[first + 2];
        p0 = m.positions[a], e1 = m.positions[b] - p0, e2 = m.positions[c] - p0;
        const auto& uv = m.texcoords[set];
        t0 = transformUv(ref, uv[a]), d1 = transformUv(ref, uv[b]) - t0, d2 = transformUv(ref, uv[c]) - t0;
        d00 = glm::dot(e1, e1), d01 = glm::dot(e1, e2), d11 = glm::dot(e2, e2);
        const float det = d00 * d11 - d01 * d01;
        inverse = det > 0.0f ? 1.0f / det : 0.0f;
    }
    glm::vec2 at(const glm::vec3& x) const {
        const glm::vec3 v = x - p0;
        const float d20 = glm::dot(v, e1), d21 = glm::dot(v, e2);
        const float b1 = (d11 * d20 - d01 * d21) * inverse, b2 = (d00 * d21 - d01 * d20) * inverse;
        return t0 + b1 * d1 + b2 * d2;
    }
    // Texels per metre (geometric mean over both directions) for an image of w x h texels.
    float texelsPerMetre(uint32_t w, uint32_t h) const {
        const float worldArea = glm::length(glm::cross(e1, e2));
        const float uvArea = std::abs(d1.x * d2.y - d1.y * d2.x);
        return worldArea > 0.0f ? std::sqrt(uvArea * float(w) * float(h) / worldArea) : 0.0f;
    }
};

struct SampleMaps {
    bool hit = false;
    UvMap base, emissive;
};

class PatchTexturer {
public:
    PatchTexturer(const Scene& scene, const Sources& sources) : scene_(scene), sources_(sources) {}

    // The maps of the source triangle of `material` under x (a ray along -normal from above).
    SampleMaps mapsAt(const glm::vec3& x, const glm::vec3& normal, float reach, uint32_t material) const {
        SampleMaps maps;
        Ray ray{x + reach * normal, -normal, 0.0f, 2.0f * reach};
        RayCounters counters;
        const RayHit hit = sources_.bvh.closestHit(prepareRay(ray), sources_.soup, counters);
        if (!hit.hit()) return maps;
        const TriangleMesh& m = scene_.meshes[sources_.mesh[hit.triangle]];
        if (m.material != material) return maps;
        const Material& mat = scene_.materials[material];
        const uint32_t first = sources_.firstIndex[hit.triangle];
        if (mat.baseColorTexture.used()) maps.base = UvMap(m, first, mat.baseColorTexture.texCoord, mat.baseColorTexture);
        if (mat.emissiveTexture.used())
            maps.emissive = UvMap(m, first, mat.emissiveTexture.texCoord, mat.emissiveTexture);
        maps.hit = true;
        return maps;
    }

    // Patch i, whose polygons start at entry firstPolygon of the per-polygon arrays.
    void texture(const PatchMesh& mesh, size_t i, size_t firstPolygon, PatchTexturing& out) const {
        const Patch& p = mesh.patches[i];
        const Material& mat = scene_.materials[p.material];
        out.reflectance[i] = mat.rho;
        out.emittedRadiance[i] = mat.emittedRadiance;
        if (!mat.textured()) return;
        glm::dvec3 base(0.0), emitted(0.0);
        double weights = 0.0;
        bool anyHit = false;
        for (uint32_t k = 0; k < p.polygonCount(); ++k) {
            const PatchPolygon poly = mesh.polygon(uint32_t(i), k);
            anyHit = polygon(mesh, poly, mat, p.material, out.baseUv[firstPolygon + k], out.emissiveUv[firstPolygon + k],
                             base, emitted, weights) ||
                     anyHit;
        }
        if (!anyHit || !(weights > 0.0)) {  // should not happen: patches lie on their triangles
            if (mat.baseColorTexture.used()) out.reflectance[i] *= textureMean(scene_, mat.baseColorTexture.texture);
            if (mat.emissiveTexture.used()) out.emittedRadiance[i] *= textureMean(scene_, mat.emissiveTexture.texture);
            out.reflectance[i] = glm::min(out.reflectance[i], glm::vec3(0.999f));
            return;
        }
        out.textured[i] = 1;
        if (mat.baseColorTexture.used())
            out.reflectance[i] = glm::min(mat.rho * glm::vec3(base / weights), glm::vec3(0.999f));
        if (mat.emissiveTexture.used()) out.emittedRadiance[i] = mat.emittedRadiance * glm::vec3(emitted / weights);
    }

    // One polygon: corner texture coordinates from the input triangle under its centroid, and the
    // area-weighted texture sums over it. False when no input triangle was found under it.
    bool polygon(const PatchMesh& mesh, const PatchPolygon& poly, const Material& mat, uint32_t material,
                 std::array<glm::vec2, 4>& baseUv, std::array<glm::vec2, 4>& emissiveUv, glm::dvec3& base,
                 glm::dvec3& emitted, double& weights) const {
        std::array<glm::vec3, 4> c{};
        for (uint32_t k = 0; k < poly.cornerCount; ++k) c[k] = mesh.vertices[poly.corners[k]];
        glm::vec3 area = glm::cross(c[1] - c[0], c[2] - c[0]);
        glm::vec3 centroid = (c[0] + c[1] + c[2]) / 3.0f;
        if (poly.cornerCount == 4) {
            area += glm::cross(c[2] - c[0], c[3] - c[0]);
            centroid = 0.25f * (c[0] + c[1] + c[2] + c[3]);
        }
        const float twiceArea = glm::length(area);
        if (!(twiceArea > 0.0f)) return false;
        const glm::vec3 normal = area / twiceArea;
        const float size = std::sqrt(0.5f * twiceArea);
        const float reach = 0.05f * size + 1e-6f * scene_.bounds.diagonal();
        const SampleMaps centre = mapsAt(centroid, normal, reach, material);
        if (!centre.hit) return false;
        for (uint32_t k = 0; k < poly.cornerCount; ++k) {
            if (mat.baseColorTexture.used()) baseUv[k] = centre.base.at(c[k]);
            if (mat.emissiveTexture.used()) emissiveUv[k] = centre.emissive.at(c[k]);
        }
        float texels = 0.0f;
        auto density = [&](const TextureRef& ref, const UvMap& map) {
            if (!ref.used()) return;
            const TextureImage& image = scene_.images[scene_.textures[size_t(ref.texture)].image];
            texels = std::max(texels, map.texelsPerMetre(image.width, image.height) * size);
        };
        density(mat.baseColorTexture, centre.base);
        density(mat.emissiveTexture, centre.emissive);
        const uint32_t n = std::clamp(uint32_t(std::ceil(2.0f * texels - 1e-3f)), kMinSamplesPerSide, kMaxSamplesPerSide);

        auto sample = [&](const glm::vec3& x, double weight) {
            SampleMaps maps = mapsAt(x, normal, reach, material);
            if (!maps.hit) maps = centre;  // off the material's triangles by rounding: the centroid's map
            if (mat.baseColorTexture.used())
                base += weight * glm::dvec3(sampleTexture(scene_, mat.baseColorTexture.texture, maps.base.at(x)));
            if (mat.emissiveTexture.used())
                emitted += weight * glm::dvec3(sampleTexture(scene_, mat.emissiveTexture.texture, maps.emissive.at(x)));
            weights += weight;
        };
        if (poly.cornerCount == 4) {
            for (uint32_t j = 0; j < n; ++j)
                for (uint32_t k = 0; k < n; ++k) {
                    const float s = (float(k) + 0.5f) / float(n), t = (float(j) + 0.5f) / float(n);
                    const glm::vec3 x = (1 - s) * (1 - t) * c[0] + s * (1 - t) * c[1] + s * t * c[2] + (1 - s) * t * c[3];
                    const glm::vec3 ds = (1 - t) * (c[1] - c[0]) + t * (c[2] - c[3]);
                    const glm::vec3 dt = (1 - s) * (c[3] - c[0]) + s * (c[2] - c[1]);
                    // Bilinear cells: weight by area (the cell's share of the polygon).
                    sample(x, double(glm::length(glm::cross(ds, dt))) / double(n * n));
                }
        } else {
            // n^2 equal sub-triangles, each sampled at its centroid.
            const double w = 0.5 * double(twiceArea) / double(n * n);
            auto at = [&](float u, float v) { return c[0] + u / float(n) * (c[1] - c[0]) + v / float(n) * (c[2] - c[0]); };
            for (uint32_t a = 0; a < n; ++a)
                for (uint32_t b = 0; a + b < n; ++b) {
                    sample(at(float(a) + 1.0f / 3.0f, float(b) + 1.0f / 3.0f), w);
                    if (a + b + 1 < n) sample(at(float(a) + 2.0f / 3.0f, float(b) + 2.0f / 3.0f), w);
                }
        }
        return true;
    }

private:
    const Scene& scene_;
    const Sources& sources_;
};

}  // namespace

void texturePatches(const Scene& scene, PatchMesh& mesh) {
    mesh.texturing = {};
    const bool any = std::any_of(mesh.patches.begin(), mesh.patches.end(),
                                 [&](const Patch& p) { return scene.materials.at(p.material).textured(); });
    if (!any) return;

    Sources sources;
    for (size_t m = 0; m < scene.meshes.size(); ++m) {
        const TriangleMesh& mesh_ = scene.meshes[m];
        if (!scene.materials[mesh_.material].textured()) continue;
        for (uint32_t t = 0; t + 2 < mesh_.indices.size(); t += 3) {
            for (uint32_t k = 0; k < 3; ++k) sources.soup.corners.push_back(mesh_.positions[mesh_.indices[t + k]]);
            sources.mesh.push_back(uint32_t(m));
            sources.firstIndex.push_back(t);
        }
    }
    sources.bvh = Bvh::build(sources.soup);

    PatchTexturing& out = mesh.texturing;
    const size_t n = mesh.size();
    out.reflectance.resize(n);
    out.emittedRadiance.resize(n);
    out.textured.assign(n, 0);
    std::vector<size_t> firstPolygon(n + 1, 0);
    for (size_t i = 0; i < n; ++i) firstPolygon[i + 1] = firstPolygon[i] + mesh.patches[i].polygonCount();
    out.baseUv.assign(firstPolygon[n], {});
    out.emissiveUv.assign(firstPolygon[n], {});
    const PatchTexturer texturer(scene, sources);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 16), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t i = r.begin(); i != r.end(); ++i) texturer.texture(mesh, i, firstPolygon[i], out);
    });
}

}  // namespace luz
