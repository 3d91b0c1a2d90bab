// Receiver form factors for a shot: analytic factor times hemicube visibility.
#include "radiosity/shooting.h"

#include <algorithm>
#include <array>

#include "radiosity/analytic_form_factor.h"

namespace luz {
namespace {

size_t corners(const PatchMesh& mesh, const Patch& p, std::array<glm::dvec3, 4>& out) {
    for (uint32_t k = 0; k < p.cornerCount; ++k) out[k] = glm::dvec3(mesh.vertices[p.corners[k]]);
    return p.cornerCount;
}

}  // namespace

void shootingFactors(const PatchMesh& mesh, uint32_t shooter, std::span<const float> hemicubeRow,
                     std::span<const float> coverage, std::span<float> out) {
    const Patch& s = mesh.patches[shooter];
    std::array<glm::dvec3, 4> shooterPolygon;
    const size_t shooterCorners = corners(mesh, s, shooterPolygon);
    for (size_t j = 0; j < out.size(); ++j) {
        out[j] = 0.0f;
        if (hemicubeRow[j] <= 0.0f || j == shooter) continue;
        const Patch& r = mesh.patches[j];
        std::array<glm::dvec3, 4> receiverPolygon;
        const size_t receiverCorners = corners(mesh, r, receiverPolygon);
        const double reverse = pointToPolygonFormFactor(glm::dvec3(r.centre), glm::dvec3(r.normal),
                                                        std::span(shooterPolygon.data(), shooterCorners));
        if (coverage[j] > 0.0f && reverse > 0.0) {
            const double visibility = std::min(1.0, double(hemicubeRow[j]) / double(coverage[j]));
            out[j] = float(reverse * visibility);
        } else {
            // Grazing: the closed forms vanish where the hemicube still saw a sliver.
            out[j] = float(double(hemicubeRow[j]) * double(s.area) / double(r.area));
        }
    }
}

}  // namespace luz
