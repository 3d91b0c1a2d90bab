// The physical bounds of a radiosity solution, checked (see physical_bounds.h).
#include "radiosity/solve/physical_bounds.h"

#include <algorithm>
#include <numbers>

#include "core/error.h"
#include "core/strings.h"

namespace luz {

RadiosityBound radiosityBound(const RadiosityProblem& problem, const PassingSurfaces& passing) {
    double maxE = 0.0, rhoMax = 0.0;
    for (size_t i = 0; i < problem.size(); ++i) {
        const glm::dvec3 e = problem.emission[i], r = problem.rho[i];
        maxE = std::max({maxE, e.x, e.y, e.z});
        rhoMax = std::max({rhoMax, r.x, r.y, r.z});
    }
    RadiosityBound b;
    b.rhoMax = rhoMax;
    b.why = strf("max E / (1 - rho_max) = %.6g / (1 - %.6g)", maxE, rhoMax);
    if (passing.rowBound > 1.0) {
        const double byRows = rhoMax * passing.rowBound, byAlbedo = std::max(rhoMax, passing.albedo);
        b.rhoMax = std::min(byRows, byAlbedo);
        b.why = byRows <= byAlbedo
                    ? strf("max E / (1 - rho_max S) = %.6g / (1 - %.6g x %.6g), S the bound of rows through surfaces both "
                           "mirror and diffuse", maxE, rhoMax, passing.rowBound)
                    : strf("max E / (1 - a) = %.6g / (1 - %.6g), a the largest albedo of a surface both mirror and "
                           "diffuse, or rho_max", maxE, byAlbedo);
    }
    b.limit = b.rhoMax < 1.0 ? maxE / (1.0 - b.rhoMax) : INFINITY;
    return b;
}

RadiosityBound withSky(RadiosityBound bound, double skyRadiance) {
    const double sky = std::numbers::pi * skyRadiance;
    if (skyRadiance > 0.0 && sky < bound.limit) {
        bound.limit = sky;
        bound.why = strf("pi L under a uniform sky of radiance L = %.6g", skyRadiance);
    }
    return bound;
}

double allowedRadiosity(const RadiosityBound& bound, double errorBound, double maxB) {
    if (!(bound.rhoMax < 1.0)) return INFINITY;
    const double discretisation = kViewExcess * bound.rhoMax / (1.0 - bound.rhoMax);
    return bound.limit * (1.0 + kBoundRoundingSlack + discretisation) + std::max(errorBound, 0.0) * maxB;
}

std::optional<BoundViolation> findBoundViolation(const std::vector<glm::dvec3>& B, const RadiosityBound& bound,
                                                 double errorBound) {
    double maxB = 0.0;
    for (const glm::dvec3& b : B) maxB = std::max({maxB, b.x, b.y, b.z});
    const double allowed = allowedRadiosity(bound, errorBound, maxB);
    for (size_t i = 0; i < B.size(); ++i) {
        const glm::dvec3& b = B[i];
        const bool finite = std::isfinite(b.x) && std::isfinite(b.y) && std::isfinite(b.z);
        if (!finite || std::max({b.x, b.y, b.z}) > allowed) return BoundViolation{i, b, allowed};
    }
    return std::nullopt;
}

void checkPhysicalBounds(const std::vector<glm::dvec3>& B, const RadiosityBound& bound, double errorBound,
                         const std::string& source, const std::string& solver, const std::string& what) {
    const auto v = findBoundViolation(B, bound, errorBound);
    if (!v) return;
    const glm::dvec3 b = v->value;
    const bool finite = std::isfinite(b.x) && std::isfinite(b.y) && std::isfinite(b.z);
    const std::string problem = finite ? strf("above the physical bound %.6g (%s, with its tolerance)", v->allowed,
                                              bound.why.c_str())
                                       : std::string("not finite");
    throw Error(strf("%s: %s: %s %zu has B = (%.6g, %.6g, %.6g), %s: a bug in luz's solve; nothing was written",
                     source.c_str(), solver.c_str(), what.c_str(), v->index, b.x, b.y, b.z, problem.c_str()));
}

}  // namespace luz
