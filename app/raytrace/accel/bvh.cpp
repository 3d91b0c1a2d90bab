// Binned SAH BVH build (Wald 2007, "On fast construction of SAH-based BVHs"), ordered traversal.
// Built with an explicit work stack, flattened depth-first as it goes.
#include "raytrace/accel/bvh.h"

#include <algorithm>
#include <array>

namespace luz {
namespace {

struct Box {
    glm::vec3 min{kRayInfinity};
    glm::vec3 max{-kRayInfinity};
    void extend(const glm::vec3& p) { min = glm::min(min, p); max = glm::max(max, p); }
    void extend(const Box& b) { min = glm::min(min, b.min); max = glm::max(max, b.max); }
    // Half the surface area (the SAH only needs ratios); 0 for an empty box.
    float halfArea() const {
        if (min.x > max.x) return 0.0f;
        const glm::vec3 d = max - min;
        return d.x * d.y + d.y * d.z + d.z * d.x;
    }
};

struct Task {
    uint32_t begin, end;
    uint32_t parent;  // node whose childOrFirst is this node's index, or kNoTriangle (a first child)
    uint32_t depth;
};

struct Split {
    int axis = -1;
    uint32_t bin = 0;  // triangles in bins <= bin go to the first child
    float cost = kRayInfinity;
};

class Builder {
public:
    Builder(const TriangleSoup& soup, const BvhBuildOptions& options) : options_(options) {
        options_.bins = std::clamp(options_.bins, 2u, 64u);
        options_.maxLeafTriangles = std::max(options_.maxLeafTriangles, 1u);
        const uint32_t n = soup.size();
        boxes_.resize(n);
        centroids_.resize(n);
        for (uint32_t i = 0; i < n; ++i) {
            for (uint32_t k = 0; k < 3; ++k) boxes_[i].extend(soup.corner(i, k));
            centroids_[i] = 0.5f * (boxes_[i].min + boxes_[i].max);
        }
    }

    Bvh run() {
        Bvh bvh;
        const uint32_t n = uint32_t(boxes_.size());
        bvh.triangleIndices.resize(n);
        for (uint32_t i = 0; i < n; ++i) bvh.triangleIndices[i] = i;
        if (n == 0) return bvh;
        bvh.nodes.reserve(2 * size_t(n) / options_.maxLeafTriangles + 1);
        std::vector<Task> stack{{0, n, kNoTriangle, 0}};
        while (!stack.empty()) {
            const Task task = stack.back();
            stack.pop_back();
            const uint32_t index = uint32_t(bvh.nodes.size());
            bvh.nodes.emplace_back();
            if (task.parent != kNoTriangle) bvh.nodes[task.parent].childOrFirst = index;
            bvh.depth = std::max(bvh.depth, task.depth);

            Box bounds, centroidBounds;
            for (uint32_t i = task.begin; i < task.end; ++i) {
                bounds.extend(boxes_[bvh.triangleIndices[i]]);
                centroidBounds.extend(centroids_[bvh.triangleIndices[i]]);
            }
            bvh.nodes[index].boxMin = bounds.min;
            bvh.nodes[index].boxMax = bounds.max;

            const uint32_t count = task.end - task.begin;
            const uint32_t mid = count > 1 && task.depth < kBvhMaxDepth
                                     ? chooseSplit(bvh.triangleIndices, task, bounds, centroidBounds)
                                     : task.begin;
            if (mid == task.begin) {  // leaf
                bvh.nodes[index].childOrFirst = task.begin;
                bvh.nodes[index].countAxis = count << 2;
                ++bvh.leafCount;
                continue;
            }
            bvh.nodes[index].countAxis = uint32_t(lastAxis_);
            // Second child first on the stack, so the first child is the very next node (depth-first).
            stack.push_back({mid, task.end, index, task.depth + 1});
            stack.push_back({task.begin, mid, kNoTriangle, task.depth + 1});
        }
        return bvh;
    }

private:
    uint32_t binOf(const glm::vec3& c, int axis, const Box& cb) const {
        const float extent = cb.max[axis] - cb.min[axis];
        const float scaled = (c[axis] - cb.min[axis]) * (float(options_.bins) / extent);
        return scaled >= 0.0f ? uint32_t(std::min(scaled, float(options_.bins - 1))) : 0u;  // NaN: bin 0
    }

    // Returns the first index of the second child, or task.begin for a leaf; sets lastAxis_.
    uint32_t chooseSplit(std::vector<uint32_t>& indices, const Task& task, const Box& bounds, const Box& cb) {
        const uint32_t count = task.end - task.begin;
        const uint32_t bins = options_.bins;
        Split best;
        for (int axis = 0; axis < 3; ++axis) {
            if (!(cb.max[axis] > cb.min[axis])) continue;  // all centroids in one plane
            std::array<Box, 64> binBox{};
            std::array<uint32_t, 64> binCount{};
            for (uint32_t i = task.begin; i < task.end; ++i) {
                const uint32_t t = indices[i];
                const uint32_t b = binOf(centroids_[t], axis, cb);
                binBox[b].extend(boxes_[t]);
                ++binCount[b];
            }
            // Sweep from the right: area and count of bins > b; then from the left.
            std::array<float, 64> rightCost{};
            Box acc;
            uint32_t accCount = 0;
            for (uint32_t b = bins - 1; b > 0; --b) {
                acc.extend(binBox[b]);
                accCount += binCount[b];
                rightCost[b - 1] = acc.halfArea() * float(accCount);
            }
            acc = Box{};
            accCount = 0;
            for (uint32_t b = 0; b + 1 < bins; ++b) {
                acc.extend(binBox[b]);
                accCount += binCount[b];
                if (accCount == 0 || accCount == count) continue;
                const float cost = acc.halfArea() * float(accCount) + rightCost[b];
                if (cost < best.cost) best = {axis, b, cost};
            }
        }
        const float area = bounds.halfArea();
        const float splitCost = options_.traversalCost + (area > 0.0f ? best.cost / area : 0.0f);
        const bool small = count <= options_.maxLeafTriangles;
        if (best.axis < 0) {
            if (small) return task.begin;
            // Every centroid coincides: no plane separates them, so halve the list as it is.
            lastAxis_ = 0;
            return task.begin + count / 2;
        }
        if (small && float(count) <= splitCost) return task.begin;
        lastAxis_ = best.axis;
        const auto first = indices.begin() + task.begin, last = indices.begin() + task.end;
        const auto middle = std::partition(first, last, [&](uint32_t t) {
            return binOf(centroids_[t], best.axis, cb) <= best.bin;
        });
        const uint32_t mid = uint32_t(middle - indices.begin());
        if (mid == task.begin || mid == task.end) return small ? task.begin : task.begin + count / 2;
        return mid;
    }

    BvhBuildOptions options_;
    std::vector<Box> boxes_;
    std::vector<glm::vec3> centroids_;
    int lastAxis_ = 0;
};

}  // namespace

Bvh Bvh::build(const TriangleSoup& soup, const BvhBuildOptions& options) {
    return Builder(soup, options).run();
}

RayHit Bvh::closestHit(const PreparedRay& ray, const TriangleSoup& soup, RayCounters& counters) const {
    RayHit best;
    best.t = ray.tMax;
    if (nodes.empty()) return best;
    std::array<uint32_t, 64> stack;
    uint32_t sp = 0;
    uint32_t node = 0;
    for (;;) {
        const BvhNode& n = nodes[node];
        ++counters.boxTests;
        float tEnter;
        // Inclusive of best.t: a box starting exactly at the closest hit may hold a tie.
        if (intersectBox(ray, n.boxMin, n.boxMax, best.t, tEnter)) {
            if (n.leaf()) {
                const uint32_t end = n.childOrFirst + n.count();
                for (uint32_t i = n.childOrFirst; i < end; ++i)
                    updateClosest(ray, soup, triangleIndices[i], best, counters);
            } else {
                uint32_t nearChild = node + 1, farChild = n.childOrFirst;
                if (ray.dirNegative[n.axis()]) std::swap(nearChild, farChild);
                stack[sp++] = farChild;
                node = nearChild;
                continue;
            }
        }
        if (sp == 0) break;
        node = stack[--sp];
    }
    if (!best.hit()) best.t = kRayInfinity;
    return best;
}

bool Bvh::anyHit(const PreparedRay& ray, const TriangleSoup& soup, RayCounters& counters) const {
    if (nodes.empty()) return false;
    std::array<uint32_t, 64> stack;
    uint32_t sp = 0;
    uint32_t node = 0;
    for (;;) {
        const BvhNode& n = nodes[node];
        ++counters.boxTests;
        float tEnter;
        if (intersectBox(ray, n.boxMin, n.boxMax, ray.tMax, tEnter)) {
            if (n.leaf()) {
                const uint32_t end = n.childOrFirst + n.count();
                for (uint32_t i = n.childOrFirst; i < end; ++i) {
                    const uint32_t t = triangleIndices[i];
                    ++counters.triangleTests;
                    float th, u, v;
                    if (intersectTriangle(ray, soup.corner(t, 0), soup.corner(t, 1), soup.corner(t, 2),
                                          (soup.flag(t) & kFrontOnly) != 0, ray.tMax, th, u, v))
                        return true;
                }
            } else {
                uint32_t nearChild = node + 1, farChild = n.childOrFirst;
                if (ray.dirNegative[n.axis()]) std::swap(nearChild, farChild);
                stack[sp++] = farChild;
                node = nearChild;
                continue;
            }
        }
        if (sp == 0) break;
        node = stack[--sp];
    }
    return false;
}

}  // namespace luz
