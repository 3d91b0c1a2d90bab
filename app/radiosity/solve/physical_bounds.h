// The bounds physics puts on any radiosity solution (CONVENTIONS.md), checked after every solve:
// a violation is a bug in luz, not a property of the scene, so it stops the run (exit 1) before
// anything is written.
//
// - Every value finite.
// - No patch above max E / (1 - rho_max): B = E + rho F B with rows of F summing to at most 1 gives
//   |B|_inf <= |E|_inf + rho_max |B|_inf (E here is the problem's: emission plus the first shots
//   of punctual lights and of the sky). Surfaces both mirror and diffuse (PassingSurfaces) make
//   rows that sum to more: then rho_max is the smaller of rho_max times the rows' bound (the same
//   argument) and the largest albedo, diffuse plus specular, of any surface (what reaches a point
//   is at most max E / (1 - albedo) / pi a steradian, and B_i = E_i + rho_i H_i, rho_i <= albedo).
// - Under a uniform sky of radiance L and no other light, no radiance above L: B <= pi L (what
//   reaches any point is at most L from every direction).
//
// The bounds hold exactly for the continuous problem; the discrete one meets them only as far as
// each receiver's discretised view of the rest of the scene sums to at most 1: progressive
// refinement's receiver factors (the closed form from the receiver's centre times the shooter's
// hemicube visibility) sum, per receiver, to its view within a few percent where occluders are
// near (measured 2 % over, the furnace of two coincident nested boxes, tests/shot_energy_test.cpp),
// and the sky's fraction by rays and the hemicube's rows estimate complementary parts of a
// hemisphere separately. A view sum over by epsilon moves the answer by up to epsilon rho / (1 -
// rho) of the bound (the Neumann series' first order), so the tolerance is
//     limit (1 + kBoundRoundingSlack + kViewExcess rho_max / (1 - rho_max)) + errorBound max B,
// kBoundRoundingSlack for float32 rows (fixed point on the device) and sums, errorBound the
// solver's own (SolveResult::errorBound, relative to max B: residual / (1 - q) for the gathering
// solvers; for progressive refinement the ambient term, the estimate of the light still unshot,
// since the shot part of B grows towards the answer from below). Near rho = 1 this is loose (30
// times the bound at rho_max = 0.999): there it catches divergence and non-finite values, and the
// tests hold the answers to the bounds themselves.
#pragma once

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "radiosity/solve/problem.h"

namespace luz {

constexpr double kBoundRoundingSlack = 1e-3;
constexpr double kViewExcess = 0.03;

struct RadiosityBound {
    double limit = INFINITY;  // no channel of any B above this (the problem's units of exitance)
    double rhoMax = 0.0;      // the largest reflectance of the problem, as above (the tolerance's amplification)
    std::string why;          // which bound, with its numbers
};

// Surfaces that keep their own radiosity and pass light on (specular and diffuse or emitting,
// radiosity/form_factors/specular_paths.h): rowBound, the most an extended row sums to
// (extendedRowBound); albedo, the most such a surface sends on of what reaches it (passingAlbedo).
// The defaults: no such surface.
struct PassingSurfaces {
    double rowBound = 1.0;
    double albedo = 0.0;
};

// max E / (1 - rho_max) of the problem, rho_max as above.
RadiosityBound radiosityBound(const RadiosityProblem& problem, const PassingSurfaces& passing = {});
// The tighter of `bound` and the sky's pi L (a scene lit only by a uniform sky of radiance L).
RadiosityBound withSky(RadiosityBound bound, double skyRadiance);

struct BoundViolation {
    size_t index = 0;  // the patch (or element)
    glm::dvec3 value{0.0};
    double allowed = 0.0;
};

// The value allowed by the tolerance above (errorBound < 0: none) for this max B.
double allowedRadiosity(const RadiosityBound& bound, double errorBound, double maxB);
// The first value that is non-finite or above allowedRadiosity; nothing when all are within.
std::optional<BoundViolation> findBoundViolation(const std::vector<glm::dvec3>& B, const RadiosityBound& bound,
                                                 double errorBound);

// Throws luz::Error when findBoundViolation finds one: "<source>: <solver>: <what> <index> ...".
void checkPhysicalBounds(const std::vector<glm::dvec3>& B, const RadiosityBound& bound, double errorBound,
                         const std::string& source, const std::string& solver, const std::string& what);

}  // namespace luz
