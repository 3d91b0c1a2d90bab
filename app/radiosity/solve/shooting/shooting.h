// What a shot delivers: the receivers' form factors to the shooter, F_ji, from the shooter's own
// hemicube row F_ij. Plain reciprocity (F_ji = F_ij A_i / A_j) inherits the hemicube's
// point-sampling error, which is large for near receivers and breaks energy balance; instead
// F_ji is the closed form from receiver j's centre to the shooter polygon (summed over the
// polygons of a grouped shooter), times the visibility
// the hemicube measured (the cells j wins over the cells j covers before the depth test, so the
// cell aliasing cancels), after Baum, Rushmeier, Winget (SIGGRAPH 1989). Unoccluded pairs are then
// exact and the hemicube only decides how much of each receiver the shooter sees. A receiver no
// cell centre falls on (too small or grazing for the resolution) counts as visible if it is in
// front of the shooter: the hemicube has no say there, and dropping it would lose energy. Where a
// segment test is given, such a receiver also needs a clear line from the shooter's centre to its
// own (the ray casting Baum, Rushmeier & Winget use for visibility): without it a small or grazing
// receiver behind a wall (the part of a wall above a ceiling) is lit through the wall.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <span>

#include <glm/glm.hpp>

#include "radiosity/mesh/patch_mesh.h"

namespace luz {

// A receiver takes the closed form from its own centre unless it is more than
// kReceiverCentredAreaRatio times the shooter's area AND the shooter is a point at their distance
// (its size, sqrt(area), under 1/kShooterPointDistanceRatio of the distance between centres):
// then from the shooter's centre, by reciprocity (see shooting.cpp; the GPU's twins are in
// shaders/shared/progressive_gpu.h).
constexpr double kReceiverCentredAreaRatio = 16.0;
constexpr double kShooterPointDistanceRatio = 10.0;
// The receiver's closed form is averaged over four points of each of its polygons where its size,
// sqrt(area), is above 1/kNearReceiverRatio of the distance between the centres (shooting.cpp).
constexpr double kNearReceiverRatio = 2.0;
// A polygon whose radius about its centroid is under 1/kFarPolygonRatio of its distance from the
// point takes the closed form's far field (shooting.cpp): within 0.4 % of it.
constexpr double kFarPolygonRatio = 16.0;

// Differential area (p, n) to a polygon (3 or 4 corners): pointToPolygonFormFactor's closed form,
// or its far field (the centroid's cos cos a / (pi r^2)) where the polygon's radius about its
// centroid is under 1/kFarPolygonRatio of the distance and every corner is in front of p.
double pointToPolygonFactor(const glm::dvec3& p, const glm::dvec3& n, std::span<const glm::dvec3> polygon);

// A polygon's far-field terms (area centroid, half the corners' cross products, radius about the
// centroid), made once where one polygon meets many points (a shooter's, over all its receivers).
struct FarFieldPolygon {
    explicit FarFieldPolygon(std::span<const glm::dvec3> polygon);
    std::array<glm::dvec3, 4> corner{};
    size_t count = 0;
    bool degenerate = false;  // no area: the closed form alone
    glm::dvec3 centroid{0.0}, areaVector{0.0};
    double radius2 = 0.0;
};
double pointToPolygonFactor(const glm::dvec3& p, const glm::dvec3& n, const FarFieldPolygon& polygon);

// hemicubeRow[j] = F_ij from the shooter's hemicube, coverage[j] the same without the depth test
// (HemicubeCpu::formFactorRow); out[j] = F_ji (receiver j to the shooter). segmentClear(a, b):
// nothing lies between points a and b (may be empty: no test). Thread-safe if it is.
using SegmentClearFn = std::function<bool(const glm::vec3& from, const glm::vec3& to)>;
void shootingFactors(const PatchMesh& mesh, uint32_t shooter, std::span<const float> hemicubeRow,
                     std::span<const float> coverage, std::span<float> out, const SegmentClearFn& segmentClear = {});

// Patches and elements (Cohen, Greenberg, Immel & Brock 1986): the shooter is patch `shooter` of
// `shooters`, the receivers are the elements of `receivers` (hemicubeRow and coverage from a
// hemicube at the patch over the elements, HemicubeView); out[j] = F_ji for element j, 0 for the
// shooter's own elements [skipFirst, skipFirst + skipCount). The same arithmetic as above, which
// is this with receivers == shooters and skip = {shooter}.
//
// Every shot conserves energy, for any geometry (coincident, touching, overlapping, nested
// surfaces; areas orders of magnitude apart): the row is scaled so that sum_j A_j F_ji is A_i times
// what the shooter's hemicube sees (sum_j F_ij <= 1), and each F_ji is at most min(1, A_i / A_j)
// (F_ij <= 1) after it, so a shot never sends more power than it has towards surfaces. The same
// rules on the device: shaders/progressive_factor.comp and shared/shot_scale.h. docs/stability.md
// says what it costs.
void shootingFactors(const PatchMesh& shooters, uint32_t shooter, const PatchMesh& receivers, uint32_t skipFirst,
                     uint32_t skipCount, std::span<const float> hemicubeRow, std::span<const float> coverage,
                     std::span<float> out, const SegmentClearFn& segmentClear = {});

// The row-wide half of the rule above, on receiver factors already made: scales out (F_ji) so that
// sum_j A_j F_ji = A_i sum_j F_ij over the receivers outside [skipFirst, skipFirst + skipCount),
// then caps each at min(1, A_i / A_j). Returns the shot's landing fraction after it, sum_j A_j F_ji
// / A_i (the part of the shooter's power that reaches a surface: the ambient term's openness,
// ambient.h).
double conserveShot(float shooterArea, const PatchMesh& receivers, uint32_t skipFirst, uint32_t skipCount,
                    std::span<const float> hemicubeRow, std::span<float> out);

// Extended form factors in a shot (radiosity/form_factors/specular_paths.h): throughSpecular[j] = F_ij^s, the
// part of the shooter's hemicube row that reached j through mirrors and glass, given to the
// receivers by reciprocity, out[j] += F_ij^s A_i / A_j (ideal specular paths are reciprocal,
// Sillion & Puech 1989), each F_ji still at most cap min(1, A_i / A_j). cap: 1, or the row bound
// where surfaces both mirror and diffuse visit a receiver again and again (two facing half-metal
// plates: entries of 3, extendedRowBound, SpecularPaths::rowBound); a cap of 1 there cut the
// plates' progressive B to 0.15 of Jacobi's. The closed forms shootingFactors
// uses have no say on a reflected path, and the reciprocal form adds exactly A_i sum_j F_ij^s to
// sum_j A_j F_ji: with the direct part scaled to the direct cells' view (conserveShot), a shot
// delivers at most what the whole hemicube sees. The shooter may reach itself (a patch facing a
// mirror sees its own image): out[shooter] gets F_ii^s too, and the shot gives it back.
void addSpecularShot(float shooterArea, const PatchMesh& receivers, std::span<const float> throughSpecular,
                     std::span<float> out, double cap = 1.0);

// Receiver j's factor, per channel, in a row of `channels` channels (1: one factor for all three;
// 3: channel c's at [c n + j], where mirrors or glass tint, HemicubeCpu::channels()).
inline glm::dvec3 receiverFactor(const float* row, size_t n, uint32_t channels, size_t j) {
    return channels == 3 ? glm::dvec3(row[j], row[n + j], row[2 * n + j]) : glm::dvec3(double(row[j]));
}

// The same in every channel of a row: out's first n entries (n = receivers.size()) hold the direct
// part, the same for every channel. With throughChannels (3 n: R, G, B, ExtendedRowParts::
// throughSpecularChannels) out is 3 n, and each channel gets the direct part plus its own
// reciprocal part; else out is n and gets throughSpecular (n, or empty: nothing).
void addSpecularShots(float shooterArea, const PatchMesh& receivers, std::span<const float> throughSpecular,
                      std::span<const float> throughChannels, std::span<float> out, double cap = 1.0);

}  // namespace luz
