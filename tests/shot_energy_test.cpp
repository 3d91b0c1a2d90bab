// Every shot of progressive refinement conserves energy (issue 16 item 1), on hostile geometry of
// our own making (support/hostile_meshes.h): the receiver factors of any shooter deliver at most
// what the shooter's hemicube sees (sum_j A_j F_ji <= A_i), so a shot distributes at most rho_max
// times the power it shoots and the unshot power never grows, shot after shot. The CPU path here;
// the device's in shot_energy_gpu_test.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "radiosity/hemicube_cpu.h"
#include "radiosity/physical_bounds.h"
#include "radiosity/progressive_stepper.h"
#include "radiosity/radiosity_cpu.h"
#include "support/extreme_scenes.h"
#include "support/hostile_meshes.h"

namespace luz {
namespace {

constexpr double kRho = 0.9;

class ShotEnergy : public ::testing::TestWithParam<size_t> {};

// sum_j A_j F_ji / A_i <= 1 for every shooter. Slack 1e-5: the factors are float32 (2^-24
// relative each) summed over a few hundred receivers.
TEST_P(ShotEnergy, NoShooterDeliversMoreThanItSends) {
    const test::HostileMesh h = test::hostileMeshes()[GetParam()];
    SCOPED_TRACE(h.name);
    HemicubeSettings settings;
    settings.resolution = 64;
    const HemicubeCpu hemicube(h.mesh, settings);
    const FormFactorRowFn rows = shootingRowFn(h.mesh, hemicube);
    std::vector<float> row(h.mesh.size());
    double worst = 0.0;
    for (uint32_t i = 0; i < h.mesh.size(); ++i) {
        rows(i, row);
        double delivered = 0.0;
        for (uint32_t j = 0; j < h.mesh.size(); ++j) {
            ASSERT_GE(row[j], 0.0f);
            // F_ij = A_j F_ji / A_i <= 1 for each receiver alone.
            ASSERT_LE(double(row[j]) * h.mesh.patches[j].area, double(h.mesh.patches[i].area) * (1.0 + 1e-6)) << i << " -> " << j;
            delivered += double(row[j]) * h.mesh.patches[j].area;
        }
        worst = std::max(worst, delivered / h.mesh.patches[i].area);
    }
    EXPECT_LE(worst, 1.0 + 1e-5);
}

// The furnace problem (every patch emits pi, reflects 0.9) solved by progressive refinement with
// those factors: the unshot fraction after each shot is at most the one before (1e-9 relative:
// double sums); no patch above the bound E / (1 - rho) = 10 pi by more than the discretised view
// excess physical_bounds.h allows for (kViewExcess rho / (1 - rho), 27 % here), and luz render's
// check passes. Measured: 1.147 of the bound on the room wall facing the nested coincident boxes
// (its receiver factors' view sums to 1.02, near occluders the shooter's visibility samples
// differently), 1.033 and 1.037 next to the stacked quads and the tiny patch, under 0.94 elsewhere.
TEST_P(ShotEnergy, UnshotPowerNeverGrowsAndTheBoundHolds) {
    const test::HostileMesh h = test::hostileMeshes()[GetParam()];
    SCOPED_TRACE(h.name);
    HemicubeSettings settings;
    settings.resolution = 64;
    const HemicubeCpu hemicube(h.mesh, settings);
    const RadiosityProblem problem = test::furnaceProblem(h.mesh, kRho);
    SolveOptions options;
    options.tolerance = 1e-4;
    ProgressiveStepper stepper(shootingRowFn(h.mesh, hemicube), problem, options);
    while (!stepper.done()) stepper.step();
    const SolveResult r = stepper.result();
    ASSERT_GT(r.history.size(), h.mesh.size());
    for (size_t k = 1; k < r.history.size(); ++k)
        ASSERT_LE(r.history[k], r.history[k - 1] * (1.0 + 1e-9)) << "shot " << k;
    EXPECT_TRUE(r.converged) << r.message;
    double worst = 0.0;
    for (const auto& b : r.radiosity) worst = std::max({worst, b.x, b.y, b.z});
    EXPECT_LE(worst, 10.0 * std::numbers::pi * (1.0 + kViewExcess * kRho / (1.0 - kRho)));
    std::printf("%s: max B %.4f of E / (1 - rho)\n", h.name.c_str(), worst / (10.0 * std::numbers::pi));
    const auto v = findBoundViolation(r.radiosity, radiosityBound(problem), r.errorBound);
    EXPECT_FALSE(v.has_value()) << "patch " << v->index << " (of " << h.mesh.size() << ", normal "
                                << h.mesh.patches[v->index].normal.x << "," << h.mesh.patches[v->index].normal.y << ","
                                << h.mesh.patches[v->index].normal.z << ") B " << v->value.x << " > " << v->allowed
                                << "; error bound " << r.errorBound;
}

INSTANTIATE_TEST_SUITE_P(Hostile, ShotEnergy, ::testing::Range<size_t>(0, 5));

}  // namespace
}  // namespace luz
