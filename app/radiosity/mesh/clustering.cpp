// Patches merged across surfaces by proximity and orientation (see clustering.h).
#include "radiosity/mesh/clustering.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <queue>

namespace luz {
namespace {

constexpr uint32_t kNone = UINT32_MAX;

// Per input patch: what the merge rules need.
struct PatchInfo {
    glm::dvec3 areaVector{0.0};    // sum of its polygons' area vectors (m^2)
    glm::dvec3 areaCentroid{0.0};  // sum of area * centroid over its polygons
    glm::dvec3 lo{std::numeric_limits<double>::max()}, hi{-std::numeric_limits<double>::max()};
    double area = 0.0;
    glm::dvec3 normal{0.0};  // unit: areaVector's direction
    double halfAngle = 0.0;  // radians: the largest angle of one of its polygons' normals from `normal`
    uint32_t materialClass = 0;
};

glm::dvec3 polygonAreaVector(const PatchMesh& mesh, const PatchPolygon& p, glm::dvec3* areaCentroid, double* area) {
    glm::dvec3 sum(0.0);
    const glm::dvec3 a(mesh.vertices[p.corners[0]]);
    for (uint32_t k = 1; k + 1 < p.cornerCount; ++k) {
        const glm::dvec3 b(mesh.vertices[p.corners[k]]), c(mesh.vertices[p.corners[k + 1]]);
        const glm::dvec3 cr = 0.5 * glm::cross(b - a, c - a);
        const double t = glm::length(cr);
        sum += cr;
        if (areaCentroid) *areaCentroid += t * (a + b + c) / 3.0;
        if (area) *area += t;
    }
    return sum;
}

// k nearest neighbours among points (an implicit kd-tree: the median of each range at its middle).
class NearestPoints {
public:
    explicit NearestPoints(std::vector<std::pair<glm::dvec3, uint32_t>> points) : points_(std::move(points)) {
        axis_.assign(points_.size(), 0);
        build(0, points_.size());
    }
    // The ids of the k nearest points to `q` other than `self`, nearest first (ties by id).
    std::vector<uint32_t> nearest(const glm::dvec3& q, uint32_t self, uint32_t k) const {
        heap_.clear();
        search(0, points_.size(), q, self, k);
        std::sort(heap_.begin(), heap_.end());
        std::vector<uint32_t> out;
        for (const auto& h : heap_) out.push_back(h.second);
        return out;
    }

private:
    void build(size_t b, size_t e) {
        if (e - b <= 1) return;
        glm::dvec3 lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
        for (size_t i = b; i < e; ++i) lo = glm::min(lo, points_[i].first), hi = glm::max(hi, points_[i].first);
        const glm::dvec3 d = hi - lo;
        const int a = d.x >= d.y && d.x >= d.z ? 0 : d.y >= d.z ? 1 : 2;
        const size_t m = (b + e) / 2;
        std::nth_element(points_.begin() + long(b), points_.begin() + long(m), points_.begin() + long(e),
                         [a](const auto& p, const auto& q) { return p.first[a] != q.first[a] ? p.first[a] < q.first[a] : p.second < q.second; });
        axis_[m] = uint8_t(a);
        build(b, m);
        build(m + 1, e);
    }
    void search(size_t b, size_t e, const glm::dvec3& q, uint32_t self, uint32_t k) const {
        if (b >= e) return;
        const size_t m = (b + e) / 2;
        const auto& p = points_[m];
        if (p.second != self) {
            const glm::dvec3 d = p.first - q;
            const std::pair<double, uint32_t> entry{glm::dot(d, d), p.second};
            if (heap_.size() < k) heap_.push_back(entry), std::push_heap(heap_.begin(), heap_.end());
            else if (entry < heap_.front()) {
                std::pop_heap(heap_.begin(), heap_.end());
                heap_.back() = entry;
                std::push_heap(heap_.begin(), heap_.end());
            }
        }
        const int a = axis_[m];
        const double diff = q[a] - p.first[a];
        const bool left = diff < 0.0;
        if (left) search(b, m, q, self, k);
        else search(m + 1, e, q, self, k);
        if (heap_.size() < k || diff * diff <= heap_.front().first) {
            if (left) search(m + 1, e, q, self, k);
            else search(b, m, q, self, k);
        }
    }
    std::vector<std::pair<glm::dvec3, uint32_t>> points_;
    std::vector<uint8_t> axis_;
    mutable std::vector<std::pair<double, uint32_t>> heap_;  // max-heap on (distance^2, id)
};

struct Cluster {
    glm::dvec3 areaVector{0.0}, areaCentroid{0.0}, lo{0.0}, hi{0.0};
    double area = 0.0;
    uint32_t materialClass = 0, version = 0;
    bool alive = true;
    std::vector<uint32_t> members;     // input patches
    std::vector<uint32_t> neighbours;  // clusters (possibly merged away: resolve with root())
};

struct Candidate {
    double cost;
    uint32_t a, b, versionA, versionB;
    bool operator>(const Candidate& o) const {
        if (cost != o.cost) return cost > o.cost;
        if (a != o.a) return a > o.a;
        return b > o.b;
    }
};

}  // namespace

bool sameMaterialClass(const Material& a, const Material& b) {
    if (a.textured() || b.textured()) return &a == &b;
    return a.baseColor == b.baseColor && a.metallic == b.metallic && a.roughness == b.roughness &&
           a.transmission == b.transmission && a.ior == b.ior && a.doubleSided == b.doubleSided &&
           a.emittedRadiance == b.emittedRadiance && a.rho == b.rho && a.metalReflectance == b.metalReflectance &&
           a.dielectricWeight == b.dielectricWeight && a.transmissionTint == b.transmissionTint;
}

// Closest point to p on triangle abc (Ericson, "Real-Time Collision Detection", 5.1.5).
glm::dvec3 closestPointOnTriangle(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
    const glm::dvec3 ab = b - a, ac = c - a, ap = p - a;
    const double d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
    if (d1 <= 0.0 && d2 <= 0.0) return a;
    const glm::dvec3 bp = p - b;
    const double d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
    if (d3 >= 0.0 && d4 <= d3) return b;
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return a + ab * (d1 / (d1 - d3));
    const glm::dvec3 cp = p - c;
    const double d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
    if (d6 >= 0.0 && d5 <= d6) return c;
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return a + ac * (d2 / (d2 - d6));
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    const double denom = 1.0 / (va + vb + vc);
    return a + ab * (vb * denom) + ac * (vc * denom);
}

ClusteringReport clusterPatches(const Scene& scene, PatchMesh& mesh, const ClusteringSettings& settings) {
    ClusteringReport report;
    const uint32_t n = uint32_t(mesh.size());
    report.patchesBefore = n;
    if (n <= settings.targetPatches) return report;
    // The rules, relaxed step by step (cone + 15 degrees up to 60, extent x 1.5 up to 4 times)
    // when no merge they allow is left and the count is still above the target.
    double coneDegrees = settings.coneDegrees, extent = settings.maxExtent;
    double cone = glm::radians(coneDegrees), maxExtent2 = extent * extent;

    // Material classes: the first material equal to each.
    std::vector<uint32_t> classOf(scene.materials.size());
    std::vector<uint32_t> representatives;
    for (uint32_t m = 0; m < scene.materials.size(); ++m) {
        uint32_t c = kNone;
        for (uint32_t r = 0; r < representatives.size() && c == kNone; ++r)
            if (sameMaterialClass(scene.materials[representatives[r]], scene.materials[m])) c = r;
        if (c == kNone) c = uint32_t(representatives.size()), representatives.push_back(m);
        classOf[m] = c;
    }

    std::vector<PatchInfo> info(n);
    for (uint32_t i = 0; i < n; ++i) {
        PatchInfo& p = info[i];
        p.materialClass = classOf.at(mesh.patches[i].material);
        std::vector<glm::dvec3> normals;
        for (uint32_t k = 0; k < mesh.patches[i].polygonCount(); ++k) {
            const PatchPolygon poly = mesh.polygon(i, k);
            const glm::dvec3 v = polygonAreaVector(mesh, poly, &p.areaCentroid, &p.area);
            p.areaVector += v;
            if (glm::length(v) > 0.0) normals.push_back(glm::normalize(v));
            for (uint32_t c = 0; c < poly.cornerCount; ++c) {
                p.lo = glm::min(p.lo, glm::dvec3(mesh.vertices[poly.corners[c]]));
                p.hi = glm::max(p.hi, glm::dvec3(mesh.vertices[poly.corners[c]]));
            }
        }
        p.normal = glm::length(p.areaVector) > 0.0 ? glm::normalize(p.areaVector) : glm::dvec3(mesh.patches[i].normal);
        for (const glm::dvec3& q : normals) p.halfAngle = std::max(p.halfAngle, std::acos(std::clamp(glm::dot(q, p.normal), -1.0, 1.0)));
    }

    std::vector<Cluster> clusters(n);
    std::vector<uint32_t> parent(n);
    std::iota(parent.begin(), parent.end(), 0u);
    auto root = [&](uint32_t x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
    };
    for (uint32_t i = 0; i < n; ++i) {
        Cluster& c = clusters[i];
        c.areaVector = info[i].areaVector;
        c.areaCentroid = info[i].areaCentroid;
        c.area = info[i].area;
        c.lo = info[i].lo;
        c.hi = info[i].hi;
        c.materialClass = info[i].materialClass;
        c.members = {i};
    }
    // Cost of merging a and b; infinity where a rule forbids it.
    const double kForbidden = std::numeric_limits<double>::infinity();
    auto cost = [&](uint32_t a, uint32_t b) {
        const Cluster &x = clusters[a], &y = clusters[b];
        if (x.materialClass != y.materialClass) return kForbidden;
        const glm::dvec3 d = glm::max(x.hi, y.hi) - glm::min(x.lo, y.lo);
        const double extent2 = glm::dot(d, d);
        if (extent2 > maxExtent2) return kForbidden;
        const glm::dvec3 s = x.areaVector + y.areaVector;
        const double len = glm::length(s);
        if (!(len > 0.0)) return kForbidden;
        const glm::dvec3 mean = s / len;
        for (const Cluster* c : {&x, &y})
            for (uint32_t m : c->members)
                if (std::acos(std::clamp(glm::dot(mean, info[m].normal), -1.0, 1.0)) + info[m].halfAngle > cone) return kForbidden;
        return extent2 * (1.0 + 4.0 * (1.0 - len / (x.area + y.area)));
    };

    std::priority_queue<Candidate, std::vector<Candidate>, std::greater<>> queue;
    auto offer = [&](uint32_t a, uint32_t b) {
        if (a == b) return;
        if (a > b) std::swap(a, b);
        const double c = cost(a, b);
        if (c < kForbidden) queue.push({c, a, b, clusters[a].version, clusters[b].version});
    };
    // Proximity graph over the live clusters: each one's nearest of its class by area centroid.
    auto connect = [&]() {
        std::vector<std::vector<std::pair<glm::dvec3, uint32_t>>> byClass(representatives.size());
        for (uint32_t i = 0; i < n; ++i)
            if (clusters[i].alive) byClass[clusters[i].materialClass].push_back({clusters[i].areaCentroid / clusters[i].area, i});
        for (auto& points : byClass) {
            if (points.size() < 2) continue;
            const std::vector<std::pair<glm::dvec3, uint32_t>> copy = points;
            const NearestPoints tree(std::move(points));
            for (const auto& [p, i] : copy)
                for (uint32_t j : tree.nearest(p, i, settings.neighbours)) {
                    clusters[i].neighbours.push_back(j);
                    clusters[j].neighbours.push_back(i);
                    offer(i, j);
                }
        }
    };

    uint32_t alive = n;
    for (int round = 0, relaxed = 0; round < 16 && alive > settings.targetPatches; ++round) {
        const uint32_t before = alive;
        connect();
        while (alive > settings.targetPatches && !queue.empty()) {
            const Candidate c = queue.top();
            queue.pop();
            Cluster &x = clusters[c.a], &y = clusters[c.b];
            if (!x.alive || !y.alive || x.version != c.versionA || y.version != c.versionB) continue;
            // Merge b into a (a < b: the root is the cluster's lowest patch id).
            x.areaVector += y.areaVector;
            x.areaCentroid += y.areaCentroid;
            x.area += y.area;
            x.lo = glm::min(x.lo, y.lo);
            x.hi = glm::max(x.hi, y.hi);
            x.members.insert(x.members.end(), y.members.begin(), y.members.end());
            x.neighbours.insert(x.neighbours.end(), y.neighbours.begin(), y.neighbours.end());
            y.alive = false;
            y.members.clear();
            y.neighbours.clear();
            parent[c.b] = c.a;
            ++x.version;
            --alive;
            std::vector<uint32_t> resolved;
            for (uint32_t nb : x.neighbours)
                if (root(nb) != c.a) resolved.push_back(root(nb));
            std::sort(resolved.begin(), resolved.end());
            resolved.erase(std::unique(resolved.begin(), resolved.end()), resolved.end());
            x.neighbours = resolved;
            for (uint32_t nb : resolved) offer(c.a, nb);
        }
        queue = {};
        if (alive == before) {  // no merge the rules allow is left: relax them
            if (relaxed == 4) break;
            ++relaxed;
            coneDegrees = std::min(coneDegrees + 15.0, std::max(60.0, double(settings.coneDegrees)));
            extent *= 1.5;
            cone = glm::radians(coneDegrees);
            maxExtent2 = extent * extent;
        }
    }
    report.coneDegrees = float(coneDegrees);
    report.maxExtent = float(extent);

    // The merged mesh: patches in order of their lowest member.
    PatchMesh out;
    out.vertices = std::move(mesh.vertices);
    out.vertexSurface = std::move(mesh.vertexSurface);
    out.surfaceCount = mesh.surfaceCount;
    out.degenerateTrianglesDropped = mesh.degenerateTrianglesDropped;
    out.contacts = mesh.contacts;
    const double cos10 = std::cos(glm::radians(10.0));
    for (uint32_t r = 0; r < n; ++r) {
        Cluster& c = clusters[r];
        if (!c.alive) continue;
        std::sort(c.members.begin(), c.members.end());
        std::vector<PatchPolygon> polygons;
        for (uint32_t m : c.members)
            for (uint32_t k = 0; k < mesh.patches[m].polygonCount(); ++k) polygons.push_back(mesh.polygon(m, k));
        const uint32_t index = uint32_t(out.patches.size());
        Patch patch = mesh.patches[c.members.front()];
        if (c.members.size() > 1) {
            ++report.clusters;
            report.clusteredPatches += c.members.size();
            const glm::dvec3 mean = glm::normalize(c.areaVector);  // the area-weighted mean normal
            // The hemicube's eye: at the area centroid of the largest member polygon among those
            // facing within 10 degrees of the mean (or the best-facing ones): a large face is the
            // cluster's most exposed part, where a point near the area centroid of scattered
            // members can fall in a crevice between parts and see little but their backs.
            std::vector<double> facing(polygons.size()), polygonArea(polygons.size(), 0.0);
            std::vector<glm::dvec3> polygonCentroid(polygons.size(), glm::dvec3(0.0));
            double best = -2.0;
            for (size_t k = 0; k < polygons.size(); ++k) {
                const glm::dvec3 v = polygonAreaVector(out, polygons[k], &polygonCentroid[k], &polygonArea[k]);
                facing[k] = glm::length(v) > 0.0 ? glm::dot(glm::normalize(v), mean) : -2.0;
                best = std::max(best, facing[k]);
            }
            const double threshold = std::min(cos10, best);
            size_t eye = 0;
            for (size_t k = 0; k < polygons.size(); ++k)
                if (facing[k] >= threshold && (facing[eye] < threshold || polygonArea[k] > polygonArea[eye])) eye = k;
            const glm::dvec3 centre = polygonArea[eye] > 0.0 ? polygonCentroid[eye] / polygonArea[eye]
                                                             : glm::dvec3(out.vertices[polygons[eye].corners[0]]);
            patch.centre = glm::vec3(centre);
            patch.normal = glm::vec3(mean);
            double area = 0.0;
            for (uint32_t m : c.members) area += double(mesh.patches[m].area);
            patch.area = float(area);
        }
        patch.corners = polygons[0].corners;
        patch.cornerCount = polygons[0].cornerCount;
        patch.firstExtra = uint32_t(out.extraPolygons.size());
        patch.extraCount = uint32_t(polygons.size() - 1);
        for (size_t k = 1; k < polygons.size(); ++k) {
            polygons[k].patch = index;
            out.extraPolygons.push_back(polygons[k]);
        }
        out.patches.push_back(patch);
        if (patch.extraCount > 0) ++out.groupedPatches, out.groupedPolygons += patch.polygonCount();
    }
    out.clustering = report;
    mesh = std::move(out);
    return report;
}

}  // namespace luz
