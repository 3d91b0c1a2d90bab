// luz bench table's scaling exponent: the least-squares slope of log(time) on log(patches).
#include <gtest/gtest.h>

#include <cmath>

#include "bench/stage_table.h"

namespace luz {
namespace {

TEST(StageTable, SlopeOfAPowerLawIsItsExponent) {
    const std::vector<double> n = {145, 298, 573, 1174};
    std::vector<double> t;
    for (double x : n) t.push_back(3e-7 * std::pow(x, 2.5));
    EXPECT_NEAR(logLogSlope(n, t), 2.5, 1e-12);
    EXPECT_NEAR(logLogSlope({n[2], n[3]}, {t[2], t[3]}), 2.5, 1e-12);
    // Stages a side does not have (time < 0) are left out of the fit; fewer than two points: NaN.
    EXPECT_NEAR(logLogSlope(n, {-1.0, t[1], t[2], t[3]}), 2.5, 1e-12);
    EXPECT_TRUE(std::isnan(logLogSlope({n[0]}, {t[0]})));
}

}  // namespace
}  // namespace luz
