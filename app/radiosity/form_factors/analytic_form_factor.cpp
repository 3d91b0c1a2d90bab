// Closed-form differential-area-to-polygon form factor.
#include "radiosity/form_factors/analytic_form_factor.h"

#include <array>
#include <cmath>
#include <numbers>

namespace luz {

double pointToPolygonFormFactor(const glm::dvec3& p, const glm::dvec3& n, std::span<const glm::dvec3> polygon) {
    // Clip to the half-space in front of the differential area (Sutherland-Hodgman, one plane):
    // the formula holds for what the area can see.
    std::array<glm::dvec3, 8> clipped;
    size_t count = 0;
    const size_t m = polygon.size();
    for (size_t k = 0; k < m && count + 2 <= clipped.size(); ++k) {
        const glm::dvec3 a = polygon[k] - p, b = polygon[k + 1 == m ? 0 : k + 1] - p;  // no modulo: a division
        const double da = glm::dot(a, n), db = glm::dot(b, n);
        if (da > 0.0) clipped[count++] = a;
        if ((da > 0.0) != (db > 0.0)) clipped[count++] = a + (b - a) * (da / (da - db));
    }
    if (count < 3) return 0.0;
    double sum = 0.0;
    for (size_t k = 0; k < count; ++k) {
        const glm::dvec3& a = clipped[k];
        const glm::dvec3& b = clipped[k + 1 == count ? 0 : k + 1];
        const glm::dvec3 c = glm::cross(a, b);
        const double cl = glm::length(c);
        if (!(cl > 0.0)) continue;
        const double gamma = std::atan2(cl, glm::dot(a, b));
        sum += gamma * glm::dot(n, c) / cl;
    }
    return std::abs(sum) / (2.0 * std::numbers::pi);
}

}  // namespace luz
