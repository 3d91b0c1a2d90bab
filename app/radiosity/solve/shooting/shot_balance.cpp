// Column bound on receiver factors by alternating column and row scaling.
#include "radiosity/solve/shooting/shot_balance.h"

#include <algorithm>
#include <vector>

#include <tbb/parallel_for.h>

namespace luz {

namespace {

// A receiver at this fraction of its hemisphere counts as full: rows give nothing more to it.
constexpr double kFull = 1.0 - 1e-4;
// Passes at most; the Cornell box, a furnace at rho 0.99 and a CAD assembly reach the fixed
// point (no column above 1 after a row pass) within 8.
constexpr uint32_t kMaxPasses = 16;
// Float rounding of a column just scaled to 1.
constexpr double kAbove = 1.0 + 1e-6;

// sum_i F_ji for every receiver j: blocks of columns, each over every row (rows read in
// contiguous runs of a block).
void columnSums(std::span<const float> rows, size_t n, size_t stride, std::vector<double>& out) {
    out.assign(n, 0.0);
    constexpr size_t kBlock = 256;
    tbb::parallel_for(size_t(0), (n + kBlock - 1) / kBlock, [&](size_t b) {
        const size_t j0 = b * kBlock, j1 = std::min(n, j0 + kBlock);
        for (size_t i = 0; i < n; ++i) {
            const float* row = rows.data() + i * stride;
            for (size_t j = j0; j < j1; ++j) out[j] += double(row[j]);
        }
    });
}

}  // namespace

ShotBalance balanceShots(const PatchMesh& mesh, std::span<float> rows, size_t rowStride) {
    ShotBalance report;
    const size_t n = mesh.size();
    std::vector<double> column, target(n, 0.0);
    columnSums(rows, n, rowStride, column);
    for (double c : column) {
        report.largestColumn = std::max(report.largestColumn, c);
        if (c > 1.0) ++report.receiversAbove;
    }
    if (report.receiversAbove == 0) {
        report.delivered = 1.0;
        return report;
    }
    // What each row delivers before: no row gives more than that.
    tbb::parallel_for(size_t(0), n, [&](size_t i) {
        const float* row = rows.data() + i * rowStride;
        double sum = 0.0;
        for (size_t j = 0; j < n; ++j) sum += double(mesh.patches[j].area) * double(row[j]);
        target[i] = sum;
    });
    std::vector<double> scale(n);
    std::vector<uint8_t> full(n);
    for (uint32_t pass = 0;; ++pass) {
        bool above = false;
        for (size_t j = 0; j < n; ++j) {
            above = above || column[j] > kAbove;
            scale[j] = column[j] > 1.0 ? 1.0 / column[j] : 1.0;
            full[j] = column[j] >= kFull;
        }
        if (!above) break;
        report.passes = pass + 1;
        const bool last = pass + 1 == kMaxPasses;
        tbb::parallel_for(size_t(0), n, [&](size_t i) {
            float* row = rows.data() + i * rowStride;
            const double shooterArea = double(mesh.patches[i].area);
            double given = 0.0, open = 0.0;
            for (size_t j = 0; j < n; ++j) {
                if (row[j] == 0.0f) continue;
                row[j] = float(double(row[j]) * scale[j]);
                (full[j] ? given : open) += double(mesh.patches[j].area) * double(row[j]);
            }
            if (last || !(open > 0.0) || !(target[i] > given + open)) return;
            const double k = (target[i] - given) / open;
            for (size_t j = 0; j < n; ++j) {
                if (full[j] || row[j] == 0.0f) continue;
                row[j] = float(std::min({double(row[j]) * k, 1.0, shooterArea / double(mesh.patches[j].area)}));
            }
        });
        if (last) break;
        columnSums(rows, n, rowStride, column);
    }
    double before = 0.0, after = 0.0;
    for (size_t i = 0; i < n; ++i) {
        const float* row = rows.data() + i * rowStride;
        double sum = 0.0;
        for (size_t j = 0; j < n; ++j) sum += double(mesh.patches[j].area) * double(row[j]);
        before += target[i];
        after += sum;
    }
    report.delivered = before > 0.0 ? after / before : 1.0;
    return report;
}

}  // namespace luz
