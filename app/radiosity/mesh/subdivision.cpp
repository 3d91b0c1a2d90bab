// Adaptive subdivision: which elements to split (see subdivision.h).
#include "radiosity/mesh/subdivision.h"

#include <algorithm>

#include "radiosity/mesh/vertex_radiosity.h"

namespace luz {
namespace {

double maxChannel(const glm::dvec3& v) { return std::max({v.x, v.y, v.z}); }
bool emits(const glm::dvec3& e) { return e.x > 0.0 || e.y > 0.0 || e.z > 0.0; }

}  // namespace

std::vector<uint8_t> elementsToSplit(const ElementMesh& elements, std::span<const glm::dvec3> elementB,
                                     std::span<const glm::dvec3> emission, const SubdivisionOptions& options) {
    const PatchMesh& mesh = elements.mesh;
    std::vector<uint8_t> split(mesh.size(), 0);
    if (!(options.threshold > 0.0)) return split;
    double reference = 0.0, all = 0.0;
    for (size_t e = 0; e < mesh.size(); ++e) {
        if (!emits(emission[e])) reference = std::max(reference, maxChannel(elementB[e]));
        all = std::max(all, maxChannel(elementB[e]));
    }
    if (!(reference > 0.0)) reference = all;  // everything emits (a furnace)
    if (!(reference > 0.0)) return split;
    const double limit = options.threshold * reference;
    const std::vector<glm::dvec3> corner = vertexRadiosity(mesh, elementB);
    for (uint32_t e = 0; e < mesh.size(); ++e) {
        const Patch& p = mesh.patches[e];
        if (p.extraCount > 0) continue;
        if (options.minElementSize > 0.0f ? longestEdge(mesh, e) * 0.5f < options.minElementSize
                                          : elements.level[e] >= options.autoLevels)
            continue;
        glm::dvec3 lo = elementB[e], hi = elementB[e];
        for (uint32_t k = 0; k < p.cornerCount; ++k) {
            lo = glm::min(lo, corner[p.corners[k]]);
            hi = glm::max(hi, corner[p.corners[k]]);
        }
        split[e] = maxChannel(hi - lo) > limit;
    }
    return split;
}

}  // namespace luz
