// Ray-cast receiver factors: closed form times weighted shadow-ray visibility.
#include "radiosity/form_factors/ray_factors.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <tbb/parallel_for.h>

#include "radiosity/form_factors/analytic_form_factor.h"

namespace luz {
namespace {

// A small integer hash (for the per-receiver jitter): deterministic, no shared state.
uint32_t hash(uint32_t x) {
    x ^= x >> 16;
    x *= 0x7feb352du;
    x ^= x >> 15;
    x *= 0x846ca68bu;
    x ^= x >> 16;
    return x;
}

double unit(uint32_t h) { return double(h >> 8) * (1.0 / 16777216.0); }

struct Sample {
    glm::dvec3 point;
    double area;  // of the polygon share it stands for
};

// Stratified points on one planar polygon (triangle: the square warped onto it; quad: bilinear),
// n x n strata, jittered by `seed`.
void polygonSamples(const std::array<glm::dvec3, 4>& c, uint32_t corners, uint32_t n, uint32_t seed,
                    std::vector<Sample>& out) {
    const double area = corners == 3 ? 0.5 * glm::length(glm::cross(c[1] - c[0], c[2] - c[0]))
                                     : 0.5 * glm::length(glm::cross(c[2] - c[0], c[3] - c[1]));
    const double share = area / double(n * n);
    for (uint32_t a = 0; a < n; ++a)
        for (uint32_t b = 0; b < n; ++b) {
            const uint32_t h = hash(seed ^ (a * 9781u + b * 6271u + 1u));
            const double u = (a + unit(h)) / n, v = (b + unit(hash(h))) / n;
            glm::dvec3 p;
            if (corners == 3) {
                const double su = std::sqrt(u);
                p = c[0] * (1.0 - su) + c[1] * (su * (1.0 - v)) + c[2] * (su * v);
            } else {
                p = (c[0] * (1.0 - u) + c[1] * u) * (1.0 - v) + (c[3] * (1.0 - u) + c[2] * u) * v;
            }
            out.push_back({p, share});
        }
}

}  // namespace

void rayReceiverFactors(const PatchMesh& shooters, uint32_t shooter, const PatchMesh& receivers,
                        std::span<const uint32_t> which, uint32_t samples, const SegmentClearFn& segmentClear,
                        std::span<float> out) {
    const Patch& s = shooters.patches[shooter];
    const glm::dvec3 sn(s.normal);
    const uint32_t n = std::max(1u, uint32_t(std::ceil(std::sqrt(double(std::max(samples, 1u))))));
    const size_t stride = n % 7 == 0 ? 5 : 7;  // coprime to n * n
    tbb::parallel_for(size_t(0), which.size(), [&](size_t k) {
        const Patch& r = receivers.patches[which[k]];
        const glm::dvec3 x(r.centre), rn(r.normal);
        std::array<glm::dvec3, 4> c;
        // Stratified points of the receiver (its first polygon): each ray starts at its own, so
        // the visible fraction is the element's mean, not its centre's (a shadow edge across the
        // element moves its value smoothly rather than in steps of one stratum), and the closed
        // form is their mean too: at the centre alone it misses the curvature of F across a
        // large element (a wall's top element under the ceiling it meets: the midpoint rule).
        std::vector<Sample> starts;
        const PatchPolygon own = receivers.polygon(which[k], 0);
        for (uint32_t i = 0; i < own.cornerCount; ++i) c[i] = glm::dvec3(receivers.vertices[own.corners[i]]);
        // Seeded by the receiver alone: the same points for every shooter, so a receiver's factors
        // to the polygons around it sum as the closed forms do (to 1 in a closed box; with points
        // drawn per shooter the sums scattered by 0.8 % and a furnace lost light).
        polygonSamples(c, own.cornerCount, n, hash(which[k] * 83492791u + 7u), starts);
        const bool single = r.polygonCount() == 1;  // a group's points would be its first polygon's only
        double analytic = 0.0;
        std::vector<Sample> points;
        for (uint32_t q = 0; q < s.polygonCount(); ++q) {
            const PatchPolygon poly = shooters.polygon(shooter, q);
            for (uint32_t i = 0; i < poly.cornerCount; ++i) c[i] = glm::dvec3(shooters.vertices[poly.corners[i]]);
            const std::span<const glm::dvec3> polygon(c.data(), poly.cornerCount);
            if (single) {
                double sum = 0.0;
                for (const Sample& from : starts) sum += pointToPolygonFormFactor(from.point, rn, polygon);
                analytic += sum / double(starts.size());
            } else {
                analytic += pointToPolygonFormFactor(x, rn, polygon);
            }
            polygonSamples(c, poly.cornerCount, n, hash(which[k] * 2654435761u + shooter * 40503u + q), points);
        }
        if (!(analytic > 0.0)) {
            out[k] = 0.0f;
            return;
        }
        // Visibility weighted by each point's differential factor cos cos / r^2 dA, so a ray to
        // the near edge of a large shooter counts for what that part of it sends.
        double seen = 0.0, all = 0.0;
        const double liftR = 1e-3 * std::sqrt(double(r.area)), liftS = 1e-3 * std::sqrt(double(s.area));
        for (size_t m = 0; m < points.size(); ++m) {
            const Sample& p = points[m];
            // Pair the strata scrambled (a stride coprime to the count), not row with row.
            const glm::dvec3 from = single ? starts[(m * stride + 3) % starts.size()].point : x;
            const glm::dvec3 d = p.point - from;
            const double r2 = glm::dot(d, d);
            if (!(r2 > 0.0)) continue;
            const double w = std::max(glm::dot(rn, d), 0.0) * std::max(-glm::dot(sn, d), 0.0) / (r2 * r2) * p.area;
            if (!(w > 0.0)) continue;
            all += w;
            // Both ends lifted off their surfaces by 1e-3 of their patch's size: a ray between
            // points near a shared corner is grazing, and the segment test's end margins (a
            // fixed share of the scene's diagonal) may not keep it off the surfaces it starts and
            // ends on. (A precaution: the furnace measured the same with and without it.)
            if (segmentClear(glm::vec3(from + rn * liftR), glm::vec3(p.point + sn * liftS))) seen += w;
        }
        out[k] = all > 0.0 ? float(analytic * seen / all) : 0.0f;
    });
}

}  // namespace luz
