// Small elements grown into compact groups (see grouping.h).
#include "radiosity/mesh/grouping.h"

#include <algorithm>
#include <cmath>
#include <queue>
#include <unordered_map>

namespace luz {
namespace {

constexpr uint32_t kNone = kUngrouped;

struct FaceData {
    glm::vec3 centroid;
    glm::vec3 normal;
    float area;
};

FaceData faceOf(std::span<const glm::vec3> p, const GroupElement& e) {
    glm::vec3 cross(0.0f), weighted(0.0f);
    float area = 0.0f;
    for (uint32_t k = 1; k + 1 < e.count; ++k) {
        const glm::vec3 c = glm::cross(p[e.v[k]] - p[e.v[0]], p[e.v[k + 1]] - p[e.v[0]]);
        const float a = 0.5f * glm::length(c);
        cross += c;
        weighted += a * (p[e.v[0]] + p[e.v[k]] + p[e.v[k + 1]]) / 3.0f;
        area += a;
    }
    const float len = glm::length(cross);
    return {area > 0.0f ? weighted / area : p[e.v[0]], len > 0.0f ? cross / len : glm::vec3(0.0f), area};
}

uint64_t edgeKey(uint32_t a, uint32_t b) { return a < b ? (uint64_t(a) << 32) | b : (uint64_t(b) << 32) | a; }

struct Candidate {
    float cost;
    uint32_t element, group;
    bool operator>(const Candidate& o) const {
        if (cost != o.cost) return cost > o.cost;
        if (element != o.element) return element > o.element;
        return group > o.group;
    }
};

}  // namespace

ElementGrouper::ElementGrouper(std::span<const glm::vec3> positions, std::span<const GroupElement> elements) {
    const size_t n = elements.size();
    faces_.resize(n);
    surface_.resize(n);
    for (size_t i = 0; i < n; ++i) {
        const FaceData f = faceOf(positions, elements[i]);
        faces_[i] = {f.centroid, f.normal, f.area};
        surface_[i] = elements[i].surface;
    }

    // Edge adjacency (compressed): neighbours of i are adjacency[first[i] .. first[i + 1]).
    std::vector<std::pair<uint64_t, uint32_t>> edges;
    edges.reserve(n * 4);
    for (uint32_t i = 0; i < n; ++i)
        for (uint32_t k = 0; k < elements[i].count; ++k)
            edges.push_back({edgeKey(elements[i].v[k], elements[i].v[(k + 1) % elements[i].count]), i});
    std::sort(edges.begin(), edges.end());
    std::vector<std::pair<uint32_t, uint32_t>> links;  // (element, neighbour)
    for (size_t a = 0; a < edges.size();) {
        size_t b = a;
        while (b < edges.size() && edges[b].first == edges[a].first) ++b;
        for (size_t x = a; x < b; ++x)
            for (size_t y = a; y < b; ++y)
                if (x != y && elements[edges[x].second].surface == elements[edges[y].second].surface)
                    links.push_back({edges[x].second, edges[y].second});
        a = b;
    }
    std::sort(links.begin(), links.end());
    links.erase(std::unique(links.begin(), links.end()), links.end());
    first_.assign(n + 1, 0);
    adjacency_.reserve(links.size());
    for (const auto& [e, nb] : links) ++first_[e + 1], adjacency_.push_back(nb);
    for (size_t i = 0; i < n; ++i) first_[i + 1] += first_[i];
}

std::vector<uint32_t> ElementGrouper::group(std::span<const uint8_t> eligible, const GroupingSettings& settings,
                                            uint32_t* groupCount) const {
    const size_t n = faces_.size();
    const float size = settings.size;
    const float maxArea = size * size;
    const float maxRadius2 = (settings.radiusFactor * size) * (settings.radiusFactor * size);
    const float minCos = std::cos(glm::radians(settings.coneDegrees));
    const auto& faces = faces_;
    const auto& first = first_;
    const auto& adjacency = adjacency_;

    std::vector<uint32_t> group(n, kNone);
    // Ineligible elements are marked taken for the flood and restored at the end.
    constexpr uint32_t kBlocked = kNone - 1;
    for (size_t i = 0; i < n; ++i)
        if (!eligible[i]) group[i] = kBlocked;
    std::vector<uint32_t> seedOf;  // per group: its seed element
    std::vector<float> groupArea;
    std::priority_queue<Candidate, std::vector<Candidate>, std::greater<>> queue;

    auto cost = [&](uint32_t e, uint32_t g) {
        const glm::vec3 d = faces[e].centroid - faces[seedOf[g]].centroid;
        return glm::dot(d, d);
    };
    auto admits = [&](uint32_t e, uint32_t g) {
        const Face& s = faces[seedOf[g]];
        return glm::dot(faces[e].normal, s.normal) >= minCos && groupArea[g] + faces[e].area <= maxArea &&
               cost(e, g) <= maxRadius2;
    };
    auto flood = [&]() {
        while (!queue.empty()) {
            const Candidate c = queue.top();
            queue.pop();
            if (group[c.element] != kNone || !admits(c.element, c.group)) continue;
            group[c.element] = c.group;
            groupArea[c.group] += faces[c.element].area;
            for (uint32_t k = first[c.element]; k < first[c.element + 1]; ++k) {
                const uint32_t nb = adjacency[k];
                if (group[nb] == kNone) queue.push({cost(nb, c.group), nb, c.group});
            }
        }
    };
    auto seed = [&](uint32_t e) {
        const uint32_t g = uint32_t(seedOf.size());
        seedOf.push_back(e);
        groupArea.push_back(0.0f);
        queue.push({0.0f, e, g});
    };

    // Grid seeds: per (surface, cell), the element whose centroid is nearest the cell's centre.
    struct CellKey {
        uint32_t surface;
        int64_t x, y, z;
        bool operator==(const CellKey&) const = default;
    };
    struct CellHash {
        size_t operator()(const CellKey& k) const {
            return std::hash<int64_t>()(k.x * 73856093 ^ k.y * 19349663 ^ k.z * 83492791 ^ int64_t(k.surface) * 2654435761);
        }
    };
    std::unordered_map<CellKey, std::pair<float, uint32_t>, CellHash> best;
    for (uint32_t i = 0; i < n; ++i) {
        if (!eligible[i]) continue;
        const glm::dvec3 q = glm::dvec3(faces[i].centroid) / double(size);
        const glm::dvec3 cell = glm::floor(q);
        const CellKey key{surface_[i], int64_t(cell.x), int64_t(cell.y), int64_t(cell.z)};
        const glm::dvec3 d = q - (cell + 0.5);
        const float dist = float(glm::dot(d, d));
        auto [it, inserted] = best.try_emplace(key, dist, i);
        if (!inserted && (dist < it->second.first || (dist == it->second.first && i < it->second.second)))
            it->second = {dist, i};
    }
    std::vector<uint32_t> seeds;
    seeds.reserve(best.size());
    for (const auto& [key, value] : best) seeds.push_back(value.second);
    std::sort(seeds.begin(), seeds.end());  // group numbering independent of the hash order
    for (uint32_t e : seeds) seed(e);
    flood();
    // What no region could take seeds regions of its own.
    for (uint32_t i = 0; i < n; ++i)
        if (group[i] == kNone) {  // eligible and untaken
            seed(i);
            flood();
        }

    // Merge regions far below the area bound (seeds that landed near a cell's corner) into the
    // smallest neighbouring region of the same surface, with a compatible seed normal, that has room.
    const uint32_t groups = uint32_t(seedOf.size());
    std::vector<uint32_t> merged(groups);
    for (uint32_t g = 0; g < groups; ++g) merged[g] = g;
    auto root = [&](uint32_t g) {
        while (merged[g] != g) g = merged[g] = merged[merged[g]];
        return g;
    };
    std::vector<std::vector<uint32_t>> members(groups);
    for (uint32_t i = 0; i < n; ++i)
        if (eligible[i]) members[group[i]].push_back(i);
    for (uint32_t g = 0; g < groups; ++g) {
        if (groupArea[g] >= 0.25f * maxArea || root(g) != g) continue;
        uint32_t target = kNone;
        for (uint32_t e : members[g])
            for (uint32_t k = first[e]; k < first[e + 1]; ++k) {
                if (!eligible[adjacency[k]]) continue;
                const uint32_t h = root(group[adjacency[k]]);
                if (h == g || groupArea[h] + groupArea[g] > maxArea) continue;
                if (glm::dot(faces[seedOf[h]].normal, faces[seedOf[g]].normal) < minCos) continue;
                if (target == kNone || groupArea[h] < groupArea[target] || (groupArea[h] == groupArea[target] && h < target))
                    target = h;
            }
        if (target == kNone) continue;
        merged[g] = target;
        groupArea[target] += groupArea[g];
    }
    // Renumber densely, in order of first element.
    std::vector<uint32_t> number(groups, kNone);
    uint32_t count = 0;
    for (uint32_t i = 0; i < n; ++i) {
        if (!eligible[i]) {
            group[i] = kNone;
            continue;
        }
        const uint32_t r = root(group[i]);
        if (number[r] == kNone) number[r] = count++;
        group[i] = number[r];
    }
    if (groupCount) *groupCount = count;
    return group;
}

}  // namespace luz
