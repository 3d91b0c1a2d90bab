// Receiver form factors for a shot: analytic factor times hemicube visibility.
#include "radiosity/solve/shooting/shooting.h"

#include <algorithm>
#include <array>
#include <numbers>
#include <vector>

#include "core/error.h"
#include "core/strings.h"
#include "radiosity/form_factors/analytic_form_factor.h"

namespace luz {

// Differential area (p, n) to a polygon: the closed form, or its far field where the polygon is
// small against its distance from p and wholly in front of p's plane. There the integrand
// cos_p cos_s / (pi r^2) is nearly constant over the polygon and the factor is its value at the
// centroid times the area: relatively within (R/r)^2 of the closed form to second order, R the
// polygon's radius about its centroid (a facing disk: R^2 / (R^2 + r^2) against R^2 / r^2),
// under 1/kFarPolygonRatio^2 = 0.4 % of what it gives facing p squarely, a / (pi r^2) (tests/
// shot_energy_test.cpp, FarField). It skips the closed form's arctangents for most pairs of a
// big scene (a clustered CAD assembly: 2 000 shooters of ~18 polygons each, times every receiver),
// and the shot's row is scaled to what the shooter's hemicube sees anyway (conserveShot).
// shared/receiver_factor.h does the same on the device.
FarFieldPolygon::FarFieldPolygon(std::span<const glm::dvec3> polygon) : count(polygon.size()) {
    std::copy(polygon.begin(), polygon.end(), corner.begin());
    // The area centroid (for a quad, of its two triangles): the vertex mean of an irregular quad
    // is off it by up to a fifth of its size, a first-order error (4 % at the ratio).
    const glm::dvec3 t0 = glm::cross(polygon[1] - polygon[0], polygon[2] - polygon[0]);
    const glm::dvec3 t1 = polygon.size() == 4 ? glm::cross(polygon[2] - polygon[0], polygon[3] - polygon[0]) : glm::dvec3(0.0);
    const double a0 = glm::length(t0), a1 = glm::length(t1);
    degenerate = !(a0 + a1 > 0.0);
    if (degenerate) return;
    const glm::dvec3 c0 = (polygon[0] + polygon[1] + polygon[2]) / 3.0;
    const glm::dvec3 c1 = polygon.size() == 4 ? (polygon[0] + polygon[2] + polygon[3]) / 3.0 : c0;
    centroid = (a0 * c0 + a1 * c1) / (a0 + a1);
    areaVector = 0.5 * (t0 + t1);
    for (const glm::dvec3& c : polygon) radius2 = std::max(radius2, glm::dot(c - centroid, c - centroid));
}

double pointToPolygonFactor(const glm::dvec3& p, const glm::dvec3& n, const FarFieldPolygon& polygon) {
    const std::span<const glm::dvec3> corners(polygon.corner.data(), polygon.count);
    if (polygon.degenerate) return pointToPolygonFormFactor(p, n, corners);
    const glm::dvec3 d = polygon.centroid - p;
    const double d2 = glm::dot(d, d);
    if (!(polygon.radius2 * kFarPolygonRatio * kFarPolygonRatio < d2)) return pointToPolygonFormFactor(p, n, corners);
    for (const glm::dvec3& c : corners)
        if (!(glm::dot(c - p, n) > 0.0)) return pointToPolygonFormFactor(p, n, corners);
    // |cos_s| a: the closed form does not care which way the polygon faces.
    return glm::dot(n, d) * std::abs(glm::dot(polygon.areaVector, d)) / (std::numbers::pi * d2 * d2);
}

double pointToPolygonFactor(const glm::dvec3& p, const glm::dvec3& n, std::span<const glm::dvec3> polygon) {
    return pointToPolygonFactor(p, n, FarFieldPolygon(polygon));
}

namespace {

// The polygons of patch i, their far-field terms made once (a shooter's are used for every
// receiver point of its shot).
void patchPolygons(const PatchMesh& mesh, uint32_t i, std::vector<FarFieldPolygon>& out) {
    out.clear();
    std::array<glm::dvec3, 4> corner;
    for (uint32_t k = 0; k < mesh.patches[i].polygonCount(); ++k) {
        const PatchPolygon p = mesh.polygon(i, k);
        for (uint32_t c = 0; c < p.cornerCount; ++c) corner[c] = glm::dvec3(mesh.vertices[p.corners[c]]);
        out.emplace_back(std::span<const glm::dvec3>(corner.data(), p.cornerCount));
    }
}

// Closed-form factor from the differential area (point, normal) to every polygon of a patch:
// the polygons of a group do not overlap, so their factors add.
double pointToPolygons(std::span<const FarFieldPolygon> polygons, const glm::dvec3& point, const glm::dvec3& normal) {
    double sum = 0.0;
    for (const FarFieldPolygon& polygon : polygons) sum += pointToPolygonFactor(point, normal, polygon);
    return sum;
}

double pointToPatch(const PatchMesh& mesh, uint32_t i, const glm::dvec3& point, const glm::dvec3& normal) {
    thread_local std::vector<FarFieldPolygon> polygons;
    patchPolygons(mesh, i, polygons);
    return pointToPolygons(polygons, point, normal);
}

// The closed form from receiver j to shooter i averaged over j: at its centre when j is small
// against the distance between them; else over four points of each of j's polygons (the centres
// of its four midpoint sub-quads or sub-triangles, area-weighted), so near receivers (neighbours
// at a corner, a wall under a block) are not a midpoint rule (kNearReceiverRatio, shooting.h).
double receiverToPatch(std::span<const FarFieldPolygon> shooter, const glm::dvec3& shooterCentre,
                       const PatchMesh& receivers, uint32_t j) {
    const Patch& r = receivers.patches[j];
    const glm::dvec3 centre(r.centre), normal(r.normal);
    const glm::dvec3 d = centre - shooterCentre;
    if (double(r.area) * kNearReceiverRatio * kNearReceiverRatio < glm::dot(d, d))
        return pointToPolygons(shooter, centre, normal);
    double sum = 0.0, area = 0.0;
    for (uint32_t k = 0; k < r.polygonCount(); ++k) {
        const PatchPolygon polygon = receivers.polygon(j, k);
        std::array<glm::dvec3, 4> c;
        for (uint32_t m = 0; m < polygon.cornerCount; ++m) c[m] = glm::dvec3(receivers.vertices[polygon.corners[m]]);
        std::array<glm::dvec3, 4> points;
        std::array<double, 4> weights;
        if (polygon.cornerCount == 4) {
            // Bilinear (0.25 / 0.75) points, a quarter each (the sub-quads' areas for a parallelogram).
            const double u[4] = {0.25, 0.75, 0.75, 0.25}, v[4] = {0.25, 0.25, 0.75, 0.75};
            for (int q = 0; q < 4; ++q) {
                points[q] = (1 - u[q]) * (1 - v[q]) * c[0] + u[q] * (1 - v[q]) * c[1] + u[q] * v[q] * c[2] +
                            (1 - u[q]) * v[q] * c[3];
                weights[q] = 0.25;
            }
        } else {
            // The centroids of the four midpoint sub-triangles, a quarter of the area each.
            const glm::dvec3 m01 = 0.5 * (c[0] + c[1]), m12 = 0.5 * (c[1] + c[2]), m20 = 0.5 * (c[2] + c[0]);
            points = {(c[0] + m01 + m20) / 3.0, (c[1] + m12 + m01) / 3.0, (c[2] + m20 + m12) / 3.0,
                      (m01 + m12 + m20) / 3.0};
            weights = {0.25, 0.25, 0.25, 0.25};
        }
        const double a = 0.5 * glm::length(glm::cross(c[1] - c[0], c[2] - c[0])) +
                         (polygon.cornerCount == 4 ? 0.5 * glm::length(glm::cross(c[2] - c[0], c[3] - c[0])) : 0.0);
        area += a;
        // A polygon of a grouped receiver that is itself small against its distance from the
        // shooter takes the same rule as a whole receiver: its centre (the four points' mean).
        const glm::dvec3 mid = 0.25 * (points[0] + points[1] + points[2] + points[3]);
        const glm::dvec3 dm = mid - shooterCentre;
        if (a * kNearReceiverRatio * kNearReceiverRatio < glm::dot(dm, dm)) {
            sum += a * pointToPolygons(shooter, mid, normal);
            continue;
        }
        for (int q = 0; q < 4; ++q) sum += a * weights[q] * pointToPolygons(shooter, points[q], normal);
    }
    return area > 0.0 ? sum / area : pointToPolygons(shooter, centre, normal);
}

}  // namespace

void shootingFactors(const PatchMesh& mesh, uint32_t shooter, std::span<const float> hemicubeRow,
                     std::span<const float> coverage, std::span<float> out, const SegmentClearFn& segmentClear) {
    shootingFactors(mesh, shooter, mesh, shooter, 1, hemicubeRow, coverage, out, segmentClear);
}

void shootingFactors(const PatchMesh& shooters, uint32_t shooter, const PatchMesh& receivers, uint32_t skipFirst,
                     uint32_t skipCount, std::span<const float> hemicubeRow, std::span<const float> coverage,
                     std::span<float> out, const SegmentClearFn& segmentClear) {
    const PatchMesh& mesh = receivers;
    const Patch& s = shooters.patches[shooter];
    thread_local std::vector<FarFieldPolygon> shooterPolygons;
    patchPolygons(shooters, shooter, shooterPolygons);
    for (size_t j = 0; j < out.size(); ++j) {
        out[j] = 0.0f;
        if (j - skipFirst < skipCount) continue;
        const Patch& r = mesh.patches[j];
        double visibility;
        if (coverage[j] > 0.0f) {
            visibility = std::min(1.0, double(hemicubeRow[j]) / double(coverage[j]));
            if (!(visibility > 0.0)) continue;  // every cell it covers shows something nearer
        } else {
            // No cell centre falls on j (small or grazing at this resolution): the hemicube cannot
            // tell, so j counts as visible when it is in front of the shooter at all. Without this
            // such receivers get nothing and energy is lost (furnaces came out 0.5 % low at N = 32).
            // "In front" is a plane test on j's corners, not the solid angle from the shooter's
            // centre: that is 0 for a small receiver seen edge-on from the centre of a large
            // shooter (a 1 cm plate level with a 10 m wall's centre), which then got no light
            // from the wall at all although the plate's top sees the wall's upper half.
            bool inFront = false;
            for (uint32_t k = 0; k < r.polygonCount() && !inFront; ++k) {
                const PatchPolygon polygon = mesh.polygon(uint32_t(j), k);
                for (uint32_t c = 0; c < polygon.cornerCount; ++c)
                    inFront = inFront || glm::dot(glm::dvec3(mesh.vertices[polygon.corners[c]]) - glm::dvec3(s.centre),
                                                  glm::dvec3(s.normal)) > 0.0;
            }
            if (!inFront) continue;
            // Its centre too must be ahead: a piece cut off above a ceiling only touches its plane.
            if (!(glm::dot(s.normal, r.centre - s.centre) > 0.0f)) continue;
            if (segmentClear && !segmentClear(s.centre, r.centre)) continue;  // behind something
            visibility = 1.0;
        }
        // A centre stands for its patch only when the patch is small against the distance. For a
        // receiver much larger than the shooter (a wall lit by a 1 cm patch) the receiver's centre
        // overstates F_ji (1.27 A_i / A_j for a 10 m ceiling over a 1 cm plate 5 m away: shots
        // created 27 % energy), so there F_ji = F_ij A_i / A_j with F_ij the closed form from the
        // shooter's centre, which keeps sum_j A_j F_ji <= A_i. Between patches of similar size the
        // receiver's centre is kept: those terms are a midpoint rule for the shooter's whole
        // hemisphere and balance exactly in a furnace, which mixing the two forms spoils: a
        // receiver's row then adds its centre's view of some shooters to the average view of
        // others. So the shooter's centre is used only where it is exact to O((size/distance)^2),
        // the shooter being a point at that distance; there the two forms agree to that order and
        // the mix costs the furnace nothing measurable. (Between neighbours, as in the grouped
        // fine-triangle furnace where a group is 20 times a single triangle next to it, the mix
        // put the furnace 1.1 % high.)
        // The closed form from the shooter's centre counts j whichever way j faces (its polygon is
        // only clipped to the shooter's half-space), so it needs the shooter in front of j's plane:
        // without this, the back of a box (whose back faces absorb in the hemicube, so coverage 0
        // and visibility 1) was lit, and small shooters in the Cornell box sent 1.25 to 1.6 times
        // their power. The form from the receiver's centre has the test built in (its clip).
        const bool facesShooter = glm::dot(glm::dvec3(r.normal), glm::dvec3(s.centre) - glm::dvec3(r.centre)) > 0.0;
        const double d2 = glm::dot(glm::dvec3(r.centre) - glm::dvec3(s.centre), glm::dvec3(r.centre) - glm::dvec3(s.centre));
        const bool shooterIsAPoint = double(s.area) * kShooterPointDistanceRatio * kShooterPointDistanceRatio < d2;
        // A receiver whose centre is not ahead of the shooter straddles (or lies behind) the
        // shooter's plane: its centre sees the shooter's back, and the closed form from there
        // (clipped to the receiver's half-space only) counted the whole shooter (a 4 m wall under a
        // block's side face got 30 times what the hemicube saw of it, and the nested-box furnace
        // came out 2 % above its bound). There the hemicube's own F_ij, by reciprocity, is used.
        const bool centreAhead = glm::dot(glm::dvec3(s.normal), glm::dvec3(r.centre) - glm::dvec3(s.centre)) > 0.0;
        const double reverse =
            !centreAhead ? 0.0
            : !(double(r.area) > kReceiverCentredAreaRatio * double(s.area) && shooterIsAPoint)
                ? receiverToPatch(shooterPolygons, glm::dvec3(s.centre), mesh, uint32_t(j))
            : facesShooter
                ? pointToPatch(mesh, uint32_t(j), glm::dvec3(s.centre), glm::dvec3(s.normal)) * double(s.area) / double(r.area)
                : 0.0;
        double factor = 0.0;
        if (reverse > 0.0) factor = reverse * visibility;
        else if (hemicubeRow[j] > 0.0f)  // grazing: the closed form vanishes where a sliver was seen
            factor = double(hemicubeRow[j]) * double(s.area) / double(r.area);
        // F_ij = F_ji A_j / A_i is at most 1: no receiver takes more than all of the shooter's power
        // (a big receiver lying on a small shooter, whose centre sees the shooter fill its hemisphere).
        out[j] = float(std::min({factor, 1.0, double(s.area) / double(r.area)}));
    }
    conserveShot(shooters.patches[shooter].area, receivers, skipFirst, skipCount, hemicubeRow, out);
}

double conserveShot(float shooterArea, const PatchMesh& receivers, uint32_t skipFirst, uint32_t skipCount,
                    std::span<const float> hemicubeRow, std::span<float> out) {
    // What the shooter's hemicube says it sees (its delta form factors sum to 1 over the whole
    // hemisphere, so this is at most 1 up to rounding) and what the factors would deliver.
    double seen = 0.0, delivered = 0.0;
    for (size_t j = 0; j < out.size(); ++j) {
        if (j - skipFirst < skipCount) continue;
        seen += double(hemicubeRow[j]);
        delivered += double(receivers.patches[j].area) * double(out[j]);
    }
    seen = std::min(seen, 1.0);
    const double area = double(shooterArea);
    if (!(area > 0.0) || !(delivered > 0.0)) return 0.0;
    // The row delivers exactly what the shooter's hemicube sees (Baum, Rushmeier & Winget 1989
    // normalise analytic factors by the hemicube's view the same way): scaled down where the
    // closed forms claim more (a shot never sends more than it has towards surfaces), and up where
    // they claim less. Both ways matter: a closed room's closed forms sum over each receiver's
    // view to 1, so their rows err both ways around 1 (0.967 to 1.034 on the 150-patch furnace);
    // only scaling the high ones down lost that much light on every pass, 1 / (1 - rho) times
    // over (the furnace at rho 0.99 came out 50 % low), while scaling each row to its view keeps
    // the total exact and leaves a zero-mean pattern the interreflection smooths.
    const double scale = seen * area / delivered;
    double after = 0.0;
    for (size_t j = 0; j < out.size(); ++j) {
        if (out[j] == 0.0f) continue;
        const double a = double(receivers.patches[j].area);
        // F_ij <= 1 for each receiver still (a scaled-up row must not pour into one small patch).
        out[j] = float(std::min({double(out[j]) * scale, 1.0, area / a}));
        after += a * double(out[j]);
    }
    return std::min(after / area, 1.0);
}

void addSpecularShot(float shooterArea, const PatchMesh& receivers, std::span<const float> throughSpecular,
                     std::span<float> out, double cap) {
    const double area = double(shooterArea);
    if (!(area > 0.0)) return;
    for (size_t j = 0; j < out.size() && j < throughSpecular.size(); ++j) {
        if (!(throughSpecular[j] > 0.0f)) continue;
        const double a = double(receivers.patches[j].area);
        if (!(a > 0.0)) continue;
        out[j] = float(std::min({double(out[j]) + double(throughSpecular[j]) * area / a, cap, cap * area / a}));
    }
}

void addSpecularShots(float shooterArea, const PatchMesh& receivers, std::span<const float> throughSpecular,
                      std::span<const float> throughChannels, std::span<float> out, double cap) {
    const size_t n = receivers.size();
    if (throughChannels.empty()) {
        if (!throughSpecular.empty()) addSpecularShot(shooterArea, receivers, throughSpecular, out, cap);
        return;
    }
    if (throughChannels.size() != 3 * n || out.size() != 3 * n)
        throw Error(strf("specular shot: %zu and %zu factors for 3 channels of %zu receivers", throughChannels.size(),
                         out.size(), n));
    for (size_t c = 1; c < 3; ++c) std::copy_n(out.begin(), n, out.begin() + ptrdiff_t(c * n));
    for (size_t c = 0; c < 3; ++c)
        addSpecularShot(shooterArea, receivers, throughChannels.subspan(c * n, n), out.subspan(c * n, n), cap);
}

}  // namespace luz
