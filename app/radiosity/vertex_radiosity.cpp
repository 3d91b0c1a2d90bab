// Area-weighted vertex radiosity.
#include "radiosity/vertex_radiosity.h"

namespace luz {

std::vector<glm::dvec3> vertexRadiosity(const PatchMesh& mesh, std::span<const glm::dvec3> patchRadiosity) {
    std::vector<glm::dvec3> sum(mesh.vertices.size(), glm::dvec3(0.0));
    std::vector<double> weight(mesh.vertices.size(), 0.0);
    for (size_t i = 0; i < mesh.patches.size(); ++i) {
        const Patch& p = mesh.patches[i];
        for (uint32_t k = 0; k < p.cornerCount; ++k) {
            sum[p.corners[k]] += patchRadiosity[i] * double(p.area);
            weight[p.corners[k]] += double(p.area);
        }
    }
    for (size_t v = 0; v < sum.size(); ++v)
        if (weight[v] > 0.0) sum[v] /= weight[v];
    return sum;
}

}  // namespace luz
