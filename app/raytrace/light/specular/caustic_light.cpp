// Light rays from the punctual lights through glass and curved mirrors onto diffuse patches.
#include "raytrace/light/specular/caustic_light.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>

#include <tbb/parallel_for.h>

#include "pathtrace/random.h"

namespace luz {
namespace {

// A cluster of specular triangles: what the projection map aims at.
struct Sphere {
    glm::vec3 centre{0.0f};
    float radius = 0.0f;
    bool nonPlanar = false;  // of glass or curved mirrors; else of flat mirrors
};

// The specular triangles grouped by the cell of a kGrid^3 grid over their bounds their centroid
// falls in, flat mirrors apart from the rest, each group's bounding sphere (that of its box).
std::vector<Sphere> specularClusters(const PatchMesh& mesh, const SpecularPaths& paths) {
    constexpr int kGrid = 16;
    const std::vector<uint32_t> indices = mesh.triangleIndices();
    const std::vector<uint32_t> patches = mesh.trianglePatches();
    Bounds all;
    for (size_t t = 0; t < patches.size(); ++t)
        if (paths.specular(patches[t]))
            for (int k = 0; k < 3; ++k) all.extend(mesh.vertices[indices[3 * t + k]]);
    if (all.empty()) return {};
    const glm::vec3 extent = glm::max(all.max - all.min, glm::vec3(1e-6f));
    const size_t perKind = size_t(kGrid) * kGrid * kGrid;
    std::vector<Bounds> cells(2 * perKind);
    for (size_t t = 0; t < patches.size(); ++t) {
        if (!paths.specular(patches[t])) continue;
        const glm::vec3 p0 = mesh.vertices[indices[3 * t]], p1 = mesh.vertices[indices[3 * t + 1]],
                        p2 = mesh.vertices[indices[3 * t + 2]];
        const glm::ivec3 c = glm::clamp(glm::ivec3(((p0 + p1 + p2) / 3.0f - all.min) / extent * float(kGrid)),
                                        glm::ivec3(0), glm::ivec3(kGrid - 1));
        Bounds& b = cells[(paths.nonPlanar(uint32_t(t)) ? perKind : 0) + (size_t(c.z) * kGrid + size_t(c.y)) * kGrid +
                          size_t(c.x)];
        b.extend(p0);
        b.extend(p1);
        b.extend(p2);
    }
    std::vector<Sphere> out;
    for (size_t c = 0; c < cells.size(); ++c)
        if (!cells[c].empty())
            out.push_back({cells[c].centre(), 0.5f * cells[c].diagonal(), c >= perKind});
    return out;
}

// One cell of the projection map: a square of a cube face (point and spot lights) or of the plane
// across a directional light's beam; split into m x m sub-cells, one ray each.
struct Cell {
    uint32_t index = 0;  // its place among all cells (the PCG32 stream)
    uint32_t side = 1;   // m
};

// Where one branch put light: patch and irradiance gained.
struct Landing {
    uint32_t patch;
    glm::vec3 irradiance;
};

uint32_t sideFor(double share, double rays) {
    return uint32_t(std::clamp(std::lround(std::sqrt(share * rays)), 1l, 4096l));
}

class CausticTracer {
public:
    CausticTracer(const PatchMesh& mesh, const SpecularPaths& paths, size_t lights, const CausticOptions& options)
        : mesh_(mesh), paths_(paths), options_(options), lights_(std::max<size_t>(lights, 1)),
          clusters_(specularClusters(mesh, paths)),
          resolution_(std::max(options.faceCells, 1u)) {
        for (const glm::vec3& v : mesh.vertices) scene_.extend(v);
    }

    bool empty() const { return clusters_.empty(); }

    // Traces light `l`; appends its landings, block by block in cell order.
    void trace(uint32_t l, const shared::PunctualLightData& light, uint32_t imageDepth, CausticLight& out) {
        const bool directional = light.positionType.w == shared::kLightDirectional;
        imageDepth_ = imageDepth;
        const std::vector<Cell> cells = directional ? markPlane(light) : markSphere(light);
        // Blocks of 16 cells in parallel, a chunk of 256 blocks at a time (so the landings held at
        // once stay bounded), summed in cell order: the sum does not depend on the threads.
        constexpr size_t kBlock = 16, kChunk = 256;
        const size_t blocks = (cells.size() + kBlock - 1) / kBlock;
        std::vector<std::vector<Landing>> landed(std::min(blocks, kChunk));
        std::vector<uint64_t> rays(landed.size());
        for (size_t first = 0; first < blocks; first += kChunk) {
            const size_t count = std::min(kChunk, blocks - first);
            tbb::parallel_for(size_t(0), count, [&](size_t k) {
                landed[k].clear();
                rays[k] = 0;
                const size_t b = first + k;
                for (size_t c = b * kBlock; c < std::min(cells.size(), (b + 1) * kBlock); ++c)
                    directional ? shootPlane(l, light, cells[c], landed[k], rays[k])
                                : shootSphere(l, light, cells[c], landed[k], rays[k]);
            });
            for (size_t k = 0; k < count; ++k) {
                out.stats.rays += rays[k];
                out.stats.landings += landed[k].size();
                for (const Landing& h : landed[k]) out.irradiance[h.patch] += glm::dvec3(h.irradiance);
            }
        }
    }
    double markedFraction() const { return marked_; }

private:
    // Cube face f (axis f / 2, sign by f % 2): the unnormalised direction at (u, v) in [-1, 1]^2.
    static glm::vec3 faceDirection(uint32_t f, float u, float v) {
        const int a = int(f / 2);
        glm::vec3 d(0.0f);
        d[a] = (f % 2) ? -1.0f : 1.0f;
        d[(a + 1) % 3] = u;
        d[(a + 2) % 3] = v;
        return d;
    }
    float cellSize() const { return 2.0f / float(resolution_); }
    glm::vec2 cellCorner(uint32_t index) const {
        const uint32_t i = index % resolution_, j = (index / resolution_) % resolution_;
        return {-1.0f + float(i) * cellSize(), -1.0f + float(j) * cellSize()};
    }

    // The cube-map cells whose cone can meet a cluster (and, for a spot, its outer cone).
    std::vector<Cell> markSphere(const shared::PunctualLightData& light) {
        const glm::vec3 position(light.positionType);
        const bool spot = light.positionType.w == shared::kLightSpot;
        const float spotAngle = std::acos(std::clamp(light.cone.x, -1.0f, 1.0f));
        struct Target {
            glm::vec3 dir;
            float angle;  // half-angle of the cluster seen from the light; >= pi: around it
            bool nonPlanar;
        };
        std::vector<Target> targets;
        for (const Sphere& s : clusters_) {
            const glm::vec3 d = s.centre - position;
            const float distance = glm::length(d);
            if (!(distance > s.radius * 1.0001f)) {
                targets.push_back({glm::vec3(0.0f, 0.0f, 1.0f), float(std::numbers::pi), s.nonPlanar});
                continue;
            }
            targets.push_back({d / distance, std::asin(std::min(1.0f, s.radius / distance)), s.nonPlanar});
        }
        const uint32_t perFace = resolution_ * resolution_;
        std::vector<Cell> cells;
        std::vector<double> solidAngle, densities;
        for (uint32_t index = 0; index < 6 * perFace; ++index) {
            const uint32_t f = index / perFace;
            const glm::vec2 c0 = cellCorner(index), c1 = c0 + cellSize();
            const glm::vec3 axis = glm::normalize(faceDirection(f, 0.5f * (c0.x + c1.x), 0.5f * (c0.y + c1.y)));
            float cosRadius = 1.0f;  // of the cell's cone: its farthest corner
            for (const glm::vec2 q : {c0, c1, glm::vec2(c0.x, c1.y), glm::vec2(c1.x, c0.y)})
                cosRadius = std::min(cosRadius, glm::dot(axis, glm::normalize(faceDirection(f, q.x, q.y))));
            const float radius = std::acos(std::clamp(cosRadius, -1.0f, 1.0f));
            if (spot && std::acos(std::clamp(glm::dot(axis, glm::vec3(light.directionRange)), -1.0f, 1.0f)) >
                            spotAngle + radius)
                continue;  // outside the spot's cone: no light leaves that way
            double want = 0.0;
            for (const Target& t : targets) {
                const float reach = t.angle + radius;
                if (reach >= float(std::numbers::pi) || glm::dot(axis, t.dir) >= std::cos(reach)) {
                    want = std::max(want, density(t.nonPlanar));
                    if (want == 1.0) break;
                }
            }
            if (want == 0.0) continue;
            const glm::vec2 mid = 0.5f * (c0 + c1);
            const float len2 = 1.0f + glm::dot(mid, mid);
            cells.push_back({index, 1});
            solidAngle.push_back(double(cellSize() * cellSize()) / double(len2 * std::sqrt(len2)));
            densities.push_back(want);
        }
        marked_ = share(cells, solidAngle, densities) / (4.0 * std::numbers::pi);
        return cells;
    }

    // The ray density (relative) of a cell that can meet a cluster of this kind: 1, but a fraction
    // for flat mirrors whose paths the images cover already (their rays matter only where a path
    // goes on to glass or a curved mirror).
    double density(bool nonPlanar) const {
        return nonPlanar || imageDepth_ < paths_.options().maxDepth ? 1.0 : kFlatMirrorDensity;
    }
    static constexpr double kFlatMirrorDensity = 1.0 / 8.0;

    // Shares the light's rays out over the cells by size (solid angle or area) times density: each
    // gets m x m sub-cells. Returns the cells' total size.
    double share(std::vector<Cell>& cells, const std::vector<double>& size, const std::vector<double>& density) const {
        double total = 0.0, weighted = 0.0;
        for (size_t c = 0; c < cells.size(); ++c) total += size[c], weighted += size[c] * density[c];
        const double rays = raysPerLight();
        for (size_t c = 0; c < cells.size(); ++c) cells[c].side = sideFor(size[c] * density[c] / weighted, rays);
        return total;
    }

    void shootSphere(uint32_t l, const shared::PunctualLightData& light, const Cell& cell, std::vector<Landing>& out,
                     uint64_t& rays) const {
        const glm::vec3 position(light.positionType);
        const uint32_t f = cell.index / (resolution_ * resolution_);
        const glm::vec2 c0 = cellCorner(cell.index);
        const float step = cellSize() / float(cell.side);
        Pcg32 random(l, cell.index);
        for (uint32_t j = 0; j < cell.side; ++j)
            for (uint32_t i = 0; i < cell.side; ++i) {
                const float u = c0.x + (float(i) + random.uniform()) * step;
                const float v = c0.y + (float(j) + random.uniform()) * step;
                const glm::vec3 d = faceDirection(f, u, v);
                const float length = glm::length(d);
                const glm::vec3 dir = d / length;
                // dw of a face element du dv at distance 1 seen at `length`: du dv cos / length^2.
                const float omega = step * step / (length * length * length);
                float intensity = 1.0f;
                if (light.positionType.w == shared::kLightSpot)
                    intensity = shared::punctualSpotFactor(glm::dot(dir, glm::vec3(light.directionRange)),
                                                           light.cone.x, light.cone.y);
                if (!(intensity > 0.0f)) continue;
                const glm::vec3 flux = glm::vec3(light.intensity) * (intensity * omega);
                follow(position, dir, flux, light.directionRange.w, out, rays);
            }
    }

    // The plane across a directional light's beam, before the scene: cells of a grid over the
    // scene's shadow on it that a cluster's disc can cover.
    void planeFrame(const shared::PunctualLightData& light) {
        along_ = glm::normalize(glm::vec3(light.directionRange));
        const glm::vec3 helper = std::abs(along_.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
        across_[0] = glm::normalize(glm::cross(along_, helper));
        across_[1] = glm::cross(along_, across_[0]);
        planeMin_ = glm::vec2(std::numeric_limits<float>::max());
        glm::vec2 planeMax(-std::numeric_limits<float>::max());
        float start = std::numeric_limits<float>::max();
        for (int k = 0; k < 8; ++k) {
            const glm::vec3 p((k & 1) ? scene_.max.x : scene_.min.x, (k & 2) ? scene_.max.y : scene_.min.y,
                              (k & 4) ? scene_.max.z : scene_.min.z);
            const glm::vec2 q(glm::dot(p, across_[0]), glm::dot(p, across_[1]));
            planeMin_ = glm::min(planeMin_, q);
            planeMax = glm::max(planeMax, q);
            start = std::min(start, glm::dot(p, along_));
        }
        planeStep_ = glm::max(planeMax - planeMin_, glm::vec2(1e-6f)) / float(resolution_);
        start_ = start - 1e-3f * glm::length(scene_.max - scene_.min) - 1e-3f;
    }

    std::vector<Cell> markPlane(const shared::PunctualLightData& light) {
        planeFrame(light);
        std::vector<Cell> cells;
        std::vector<double> area, densities;
        for (uint32_t index = 0; index < resolution_ * resolution_; ++index) {
            const glm::vec2 c0 = planeMin_ + glm::vec2(float(index % resolution_), float(index / resolution_)) * planeStep_;
            const glm::vec2 c1 = c0 + planeStep_;
            double want = 0.0;
            for (const Sphere& s : clusters_) {
                const glm::vec2 q(glm::dot(s.centre, across_[0]), glm::dot(s.centre, across_[1]));
                const glm::vec2 nearest = glm::clamp(q, c0, c1);
                if (glm::length(q - nearest) <= s.radius) {
                    want = std::max(want, density(s.nonPlanar));
                    if (want == 1.0) break;
                }
            }
            if (want == 0.0) continue;
            cells.push_back({index, 1});
            area.push_back(double(planeStep_.x) * planeStep_.y);
            densities.push_back(want);
        }
        const double total = share(cells, area, densities);
        marked_ = total / (double(planeStep_.x) * planeStep_.y * resolution_ * resolution_);
        return cells;
    }

    void shootPlane(uint32_t l, const shared::PunctualLightData& light, const Cell& cell, std::vector<Landing>& out,
                    uint64_t& rays) const {
        const glm::vec2 c0 =
            planeMin_ + glm::vec2(float(cell.index % resolution_), float(cell.index / resolution_)) * planeStep_;
        const glm::vec2 step = planeStep_ / float(cell.side);
        const glm::vec3 flux = glm::vec3(light.intensity) * (step.x * step.y);  // E dA
        Pcg32 random(l, cell.index);
        for (uint32_t j = 0; j < cell.side; ++j)
            for (uint32_t i = 0; i < cell.side; ++i) {
                const glm::vec2 q = c0 + glm::vec2(float(i) + random.uniform(), float(j) + random.uniform()) * step;
                follow(q.x * across_[0] + q.y * across_[1] + start_ * along_, along_, flux, 0.0f, out, rays);
            }
    }

    void follow(const glm::vec3& origin, const glm::vec3& dir, const glm::vec3& flux, float range,
                std::vector<Landing>& out, uint64_t& rays) const {
        paths_.followLight(
            origin, dir,
            [&](const SpecularLanding& h) {
                // The first hit (depth 0) is the shadow rays' light, a path through flat mirrors
                // alone the images' up to their depth.
                if (!h.nonPlanar && h.depth <= imageDepth_) return;
                const float window = shared::punctualRangeWindow(h.distance, range);
                const float area = mesh_.patches[h.patch].area;
                if (!(window > 0.0f) || !(area > 0.0f)) return;
                out.push_back({h.patch, flux * h.weight * (window / area)});
            },
            rays);
    }

    double raysPerLight() const {
        // Capped so a huge mesh or many lights stay a bounded cost (the landings per patch then fall).
        return std::min(double(options_.raysPerPatch) * double(mesh_.size()), double(kMaxRays) / double(lights_));
    }
    static constexpr uint64_t kMaxRays = uint64_t(1) << 22;  // over all lights, bounces not counted

    const PatchMesh& mesh_;
    const SpecularPaths& paths_;
    CausticOptions options_;
    size_t lights_;
    std::vector<Sphere> clusters_;
    uint32_t resolution_;
    Bounds scene_;
    uint32_t imageDepth_ = 0;
    double marked_ = 0.0;
    glm::vec3 along_{0.0f}, across_[2]{};
    glm::vec2 planeMin_{0.0f}, planeStep_{1.0f};
    float start_ = 0.0f;
};

}  // namespace

CausticLight computeCausticLight(const PatchMesh& mesh, const SpecularPaths& paths,
                                 std::span<const shared::PunctualLightData> lights,
                                 std::span<const uint32_t> imageDepth, const CausticOptions& options) {
    CausticLight out;
    const auto start = std::chrono::steady_clock::now();
    CausticTracer tracer(mesh, paths, lights.size(), options);
    if (tracer.empty() || lights.empty()) return out;
    out.irradiance.assign(mesh.size(), glm::dvec3(0.0));
    for (uint32_t l = 0; l < lights.size(); ++l) {
        tracer.trace(l, lights[l], l < imageDepth.size() ? imageDepth[l] : 0, out);
        out.stats.markedFraction += tracer.markedFraction() / double(lights.size());
    }
    out.stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return out;
}

}  // namespace luz
