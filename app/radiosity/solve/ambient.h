// The ambient term of progressive refinement (Cohen, Chen, Wallace & Greenberg 1988, section 4),
// for open scenes too. Between shots the estimate B_i + rho_i H_i is shown, H_i an estimate of the
// irradiance the unshot light will still bring. Cohen et al. spread the unshot power over the whole
// area and multiply by 1 / (1 - rho_avg) for its interreflections, which assumes a closed room:
// under a sky, with rho near 1, that multiplied the last 1e-3 of unshot power by ~1000 though
// almost none of it comes back (a lone plane read 1.51 L instead of rho L).
//
// Here each patch's openness enters: its landing fraction lambda_i, the part of its shot power
// that reaches a surface (sum_j A_j F_ji / A_i of its shot, known once it has shot; until then the
// area-weighted mean of the known ones, 1 before any shot: Cohen's closed room). The unshot light
// landing on surfaces, sum_i lambda_i dB_i A_i, is spread as a uniform ambient radiosity a over the
// surfaces, which patch j sees over the part lambda_j of its hemicube that sees surfaces (H_j =
// lambda_j a); of what j reflects, lambda_j lands again. So
//     a = (sum_i lambda_i dB_i A_i / W) / (1 - h),   W = sum_j lambda_j A_j,
//     h = sum_j rho_j lambda_j^2 A_j / W,
// per channel. In a closed scene (every lambda 1) this is Cohen's term exactly; a patch that sees
// no surface gets none, and light that escapes is not brought back.
#pragma once

#include <vector>

#include <glm/glm.hpp>

#include "radiosity/solve/problem.h"

namespace luz {

// Landing fraction of a patch that has not shot yet.
constexpr double kLandingUnknown = -1.0;
// The most of the ambient light taken to land again, a guard (ambient.cpp).
constexpr double kAmbientMaxReflected = 1.0 - 1e-6;

// H_i per patch (per channel, W/m^2): the display adds rho_i H_i. landing[i] in [0, 1] (up to the
// rows' bound where surfaces both mirror and diffuse pass light back and forth: the same light
// lands again and again, ProgressiveOptions::rowBound) or kLandingUnknown; empty: all unknown.
std::vector<glm::dvec3> ambientIrradiance(const RadiosityProblem& problem, const std::vector<glm::dvec3>& unshot,
                                          const std::vector<double>& landing);

// The ambient term's largest share of the displayed B, max rho_i H_i / max B (0 without B): the
// progressive solvers' SolveResult::errorBound (physical_bounds.h).
double ambientShare(const RadiosityProblem& problem, const std::vector<glm::dvec3>& H,
                    const std::vector<glm::dvec3>& displayed);

// The landing fraction of a shot from the receiver factors it used: sum_j A_j F_ji / A_i over the
// receivers (areas receiverArea), clamped to [0, cap]: cap 1, or the rows' bound where a shot's
// light can land more than once (ProgressiveOptions::rowBound). Two facing polished half-metal
// plates land 1.78 of a shot (bound 1.80); clamped to 1, the ambient term took their light for
// 0.55 reflected a bounce instead of 0.98 and showed 0.80 of the answer.
double landingFraction(const float* receiverFactors, const std::vector<double>& receiverArea, double shooterArea,
                       double cap = 1.0);
// The same for a row of `channels` channels (shooting.h's receiverFactor): one number a patch, the
// channels' mean.
double landingFraction(const float* receiverFactors, const std::vector<double>& receiverArea, double shooterArea,
                       uint32_t channels, double cap = 1.0);

}  // namespace luz
