// Howell's closed forms and the hemicube's surface-to-surface factor.
#include "metrics/form_factor_error.h"

#include <cmath>
#include <numbers>
#include <vector>

#include "core/error.h"
#include "core/strings.h"

namespace luz {

double howellParallelRectangles(double a, double b, double c) {
    const double x = a / c, y = b / c;
    const double x2 = 1.0 + x * x, y2 = 1.0 + y * y;
    const double sum = std::log(std::sqrt(x2 * y2 / (x2 + y2 - 1.0))) + x * std::sqrt(y2) * std::atan(x / std::sqrt(y2)) +
                       y * std::sqrt(x2) * std::atan(y / std::sqrt(x2)) - x * std::atan(x) - y * std::atan(y);
    return 2.0 / (std::numbers::pi * x * y) * sum;
}

double howellPerpendicularRectangles(double w, double h, double l) {
    const double W = w / l, H = h / l;
    const double W2 = W * W, H2 = H * H, S = W2 + H2;
    const double logTerm = std::log((1.0 + W2) * (1.0 + H2) / (1.0 + S)) +
                           W2 * std::log(W2 * (1.0 + S) / ((1.0 + W2) * S)) +
                           H2 * std::log(H2 * (1.0 + S) / ((1.0 + H2) * S));
    return (W * std::atan(1.0 / W) + H * std::atan(1.0 / H) - std::sqrt(S) * std::atan(1.0 / std::sqrt(S)) +
            0.25 * logTerm) /
           (std::numbers::pi * W);
}

double howellCoaxialDiscs(double r1, double r2, double d) {
    const double R1 = r1 / d, R2 = r2 / d;
    const double X = 1.0 + (1.0 + R2 * R2) / (R1 * R1);
    return 0.5 * (X - std::sqrt(X * X - 4.0 * (R2 / R1) * (R2 / R1)));
}

double howellPointToCoaxialDisc(double r, double d) { return r * r / (r * r + d * d); }

double hemicubeSurfaceFormFactor(const HemicubeCpu& hemicube, const PatchMesh& mesh, uint32_t s0, uint32_t s1,
                                 uint32_t r0, uint32_t r1) {
    if (s0 >= s1 || r0 >= r1 || s1 > mesh.size() || r1 > mesh.size())
        throw Error(strf("form factor: senders [%u, %u) and receivers [%u, %u) of %zu patches", s0, s1, r0, r1,
                         mesh.size()));
    std::vector<float> row(mesh.size());
    double weighted = 0.0, area = 0.0;
    for (uint32_t i = s0; i < s1; ++i) {
        hemicube.formFactorRow(i, row);
        double sum = 0.0;
        for (uint32_t j = r0; j < r1; ++j) sum += row[j];
        weighted += double(mesh.patches[i].area) * sum;
        area += mesh.patches[i].area;
    }
    return weighted / area;
}

double relativeFormFactorError(double estimate, double exact) { return std::abs(estimate - exact) / std::abs(exact); }

}  // namespace luz
