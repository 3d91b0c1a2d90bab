// Form-factor error against closed forms: Howell's catalogue of radiation configuration factors
// (J. R. Howell, "A Catalog of Radiation Heat Transfer Configuration Factors", entries C-11, C-14,
// C-41 and B-13), and the surface-to-surface factor a hemicube gives for the same configuration.
#pragma once

#include <cstdint>

#include "radiosity/form_factors/hemicube_cpu.h"
#include "radiosity/mesh/patch_mesh.h"

namespace luz {

// C-11: identical, parallel, directly opposed rectangles a x b at distance c.
double howellParallelRectangles(double a, double b, double c);
// C-14: from rectangle 1 (w x l) to rectangle 2 (h x l), perpendicular, sharing the edge of length l.
double howellPerpendicularRectangles(double w, double h, double l);
// C-41: from disc 1 (radius r1) to a parallel coaxial disc 2 (radius r2) at distance d.
double howellCoaxialDiscs(double r1, double r2, double d);
// B-13: from a differential area to a parallel coaxial disc of radius r at distance d, r^2/(r^2+d^2).
// (Irradiance there from a Lambertian disc of radiance L_e: pi L_e times this.)
double howellPointToCoaxialDisc(double r, double d);

// Surface-to-surface factor from hemicubes: the area-weighted mean over sender patches
// [senderBegin, senderEnd) of each hemicube row's sum over receivers [receiverBegin, receiverEnd)
// (the midpoint rule over the sender). Throws luz::Error on an empty or out-of-range range.
double hemicubeSurfaceFormFactor(const HemicubeCpu& hemicube, const PatchMesh& mesh, uint32_t senderBegin,
                                 uint32_t senderEnd, uint32_t receiverBegin, uint32_t receiverEnd);

// |estimate - exact| / exact.
double relativeFormFactorError(double estimate, double exact);

}  // namespace luz
