// Per-patch radiosity error against a reference solution.
#include "metrics/patch_error.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/strings.h"

namespace luz {

PatchError comparePatchRadiosity(std::span<const glm::dvec3> b, std::span<const glm::dvec3> ref, const PatchMesh& mesh) {
    if (b.size() != ref.size() || b.size() != mesh.size())
        throw Error(strf("patch comparison: %zu and %zu radiosities for %zu patches", b.size(), ref.size(), mesh.size()));
    PatchError e;
    e.patches = b.size();
    for (size_t i = 0; i < b.size(); ++i)
        for (int c = 0; c < 3; ++c) {
            if (!std::isfinite(b[i][c]) || !std::isfinite(ref[i][c]))
                throw Error(strf("patch comparison: patch %zu is not finite", i));
            e.maxReference = std::max(e.maxReference, ref[i][c]);
        }
    double area = 0.0, squared = 0.0, relative = 0.0, relativeArea = 0.0;
    for (size_t i = 0; i < b.size(); ++i) {
        const double a = mesh.patches[i].area;
        double absSum = 0.0, refSum = 0.0;
        for (int c = 0; c < 3; ++c) {
            const double d = std::abs(b[i][c] - ref[i][c]);
            if (d > e.maxAbsoluteError) e.maxAbsoluteError = d, e.worstPatch = i;
            squared += a * d * d;
            absSum += d;
            refSum += ref[i][c];
        }
        area += 3.0 * a;
        if (refSum > 0.0) relative += a * absSum / refSum, relativeArea += a;
    }
    if (e.maxReference > 0.0) {
        e.maxAbsoluteError /= e.maxReference;
        e.rmsError = area > 0.0 ? std::sqrt(squared / area) / e.maxReference : 0.0;
    }
    e.meanRelativeError = relativeArea > 0.0 ? relative / relativeArea : 0.0;
    return e;
}

}  // namespace luz
