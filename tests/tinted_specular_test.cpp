// Tinted mirrors and glass in the radiosity (radiosity/form_factors/specular_paths.h): a gold mirror
// or green glass passes each channel on by its own k_r or k_t (CONVENTIONS.md: B_i = E_i + rho_i
// sum_j F_ij B_j per channel, F weighted by the surfaces' k_r and k_t). The physics checked: the
// three channels are independent systems, so channel c of a scene whose mirror reflects (k_R, k_G,
// k_B) is exactly that channel of the same scene with a grey mirror of k_c. One scalar matrix
// weighted by luminance broke it by up to 5 % of a channel's largest B.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include "core/error.h"
#include "radiosity/form_factors/hemicube_cpu.h"
#include "radiosity/form_factors/specular_paths.h"
#include "radiosity/solve/radiosity_cpu.h"
#include "support/mirror_box.h"
#include "support/patch_builder.h"

namespace luz {
namespace {

const glm::vec3 kGold(0.95f, 0.64f, 0.27f);  // a gold-like metal: k_r per channel, far apart

// The mirror box lit by its z = 1 wall alone (the face opposite the mirror): most of the light on
// the side walls has come through the mirror once, so its colour is the mirror's.
test::MirrorBox litMirrorBox(glm::vec3 kr) {
    test::MirrorBox box = test::mirrorBox(6, 0.6f, 0.0f, kr);
    GltfMaterialFactors lamp;
    lamp.name = "lamp";
    lamp.baseColorFactor = glm::vec4(0.6f, 0.6f, 0.6f, 1.0f);
    lamp.metallicFactor = 0.0f;
    lamp.roughnessFactor = 1.0f;
    lamp.emissiveFactor = glm::vec3(float(1.0 / std::numbers::pi));  // E = 1
    box.scene.materials.push_back(mapMaterial(lamp));
    for (uint32_t p = box.k * box.k; p < 2 * box.k * box.k; ++p) box.mesh.patches[p].material = 2;
    return box;
}

RadiositySolution solve(const test::MirrorBox& box, Solver solver) {
    RadiositySettings settings;
    settings.solver = solver;
    settings.hemicube = 32;
    settings.solve.tolerance = 1e-7;
    return solveRadiosityCpu(box.scene, box.mesh, settings);
}

// The largest difference over the diffuse patches between channel c of `tinted` and of `grey`,
// relative to the largest B of that channel.
double channelError(const test::MirrorBox& box, const RadiositySolution& tinted, const RadiositySolution& grey, int c) {
    double worst = 0.0, top = 0.0;
    for (uint32_t i = 0; i < box.mesh.size(); ++i) {
        if (box.mirror(i)) continue;
        worst = std::max(worst, std::abs(tinted.result.radiosity[i][c] - grey.result.radiosity[i][c]));
        top = std::max(top, grey.result.radiosity[i][c]);
    }
    return worst / top;
}

TEST(TintedRows, ATintedMirrorGivesThreeChannelsAGreyOneOne) {
    const test::MirrorBox gold = litMirrorBox(kGold), grey = litMirrorBox(glm::vec3(0.64f));
    HemicubeSettings settings;
    settings.resolution = 32;
    const HemicubeCpu tinted(gold.mesh, settings, makeSpecularPaths(gold.scene, gold.mesh, {}));
    const HemicubeCpu plain(grey.mesh, settings, makeSpecularPaths(grey.scene, grey.mesh, {}));
    const HemicubeCpu none(grey.mesh, settings);
    EXPECT_EQ(tinted.channels(), 3u);
    EXPECT_EQ(plain.channels(), 1u);
    EXPECT_EQ(none.channels(), 1u);
    // Each channel's row: in this convex box a path meets the plane mirror at most once, so row c
    // sums to 1 - (1 - k_c) F_i,mirror; the scalar row is the channels' Rec. 709 luminance.
    const size_t n = gold.mesh.size();
    std::vector<float> r(n), g(n), b(n), scalar(n), direct(n);
    const HemicubeCpu bare(gold.mesh, settings);
    for (uint32_t i : {uint32_t(2 * 36 + 7), uint32_t(36 + 20), uint32_t(4 * 36 + 3)}) {
        SCOPED_TRACE(i);
        tinted.formFactorRow(i, {std::span<float>(r), std::span<float>(g), std::span<float>(b)});
        tinted.formFactorRow(i, scalar);
        bare.formFactorRow(i, direct);
        double toMirror = 0.0, sum[3] = {0, 0, 0}, lum = 0.0, lumOfChannels = 0.0;
        for (size_t j = 0; j < n; ++j) {
            if (gold.mirror(uint32_t(j))) toMirror += direct[j];
            sum[0] += r[j], sum[1] += g[j], sum[2] += b[j];
            lum += scalar[j];
            lumOfChannels += 0.2126 * r[j] + 0.7152 * g[j] + 0.0722 * b[j];
        }
        ASSERT_GT(toMirror, 0.05);
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(sum[c], 1.0 - (1.0 - kGold[c]) * toMirror, 2e-4) << "channel " << c;
        EXPECT_NEAR(lum, lumOfChannels, 1e-5);
    }
}

class TintedMirror : public ::testing::TestWithParam<Solver> {};

// Channel c of the gold-mirror box is the box with a grey mirror of k_c, for every solver (the
// same hemicube cells and paths; 1e-4 of the channel's largest B covers float sums and the
// solvers' tolerance). With one luminance-weighted matrix for the three channels the red channel
// was off by 3.9 % and the blue by 5.1 % of their largest B (every solver).
TEST_P(TintedMirror, EachChannelIsTheGreyMirrorOfThatChannel) {
    const test::MirrorBox gold = litMirrorBox(kGold);
    const RadiositySolution tinted = solve(gold, GetParam());
    ASSERT_TRUE(tinted.result.converged) << tinted.result.message;
    for (int c = 0; c < 3; ++c) {
        const test::MirrorBox grey = litMirrorBox(glm::vec3(kGold[c]));
        const RadiositySolution twin = solve(grey, GetParam());
        ASSERT_TRUE(twin.result.converged) << twin.result.message;
        const double error = channelError(gold, tinted, twin, c);
        std::printf("%s, channel %d (k %.2f): largest difference %.2e of the channel's largest B\n",
                    solverName(GetParam()), c, double(kGold[c]), error);
        EXPECT_LT(error, 1e-4) << "channel " << c;
    }
}

INSTANTIATE_TEST_SUITE_P(Solvers, TintedMirror,
                         ::testing::Values(Solver::jacobi, Solver::gaussSeidel, Solver::direct, Solver::progressive),
                         [](const auto& info) { return std::string(info.param == Solver::gaussSeidel ? "gauss_seidel"
                                                                                                      : solverName(info.param)); });

// The same through the patches-and-elements solvers (element_rows.h, ElementMatrix): elements
// asked for but never split (no passes), so the tinted box and its grey twins have the same
// elements, and each channel must agree as the patches' do.
class TintedElements : public ::testing::TestWithParam<Solver> {};

TEST_P(TintedElements, EachChannelIsTheGreyMirrorOfThatChannel) {
    auto solveElements = [](const test::MirrorBox& box) {
        RadiositySettings settings;
        settings.solver = GetParam();
        settings.hemicube = 32;
        settings.solve.tolerance = 1e-7;
        settings.elements.subdivision.threshold = 0.05;
        settings.elements.maxPasses = 0;
        return solveRadiosityCpu(box.scene, box.mesh, settings);
    };
    const test::MirrorBox gold = litMirrorBox(kGold);
    const RadiositySolution tinted = solveElements(gold);
    ASSERT_TRUE(tinted.elements);
    ASSERT_TRUE(tinted.result.converged) << tinted.result.message;
    for (int c = 0; c < 3; ++c) {
        const RadiositySolution twin = solveElements(litMirrorBox(glm::vec3(kGold[c])));
        ASSERT_TRUE(twin.result.converged) << twin.result.message;
        const double error = channelError(gold, tinted, twin, c);
        std::printf("elements, %s, channel %d: largest difference %.2e of the channel's largest B\n",
                    solverName(GetParam()), c, error);
        EXPECT_LT(error, 1e-4) << "channel " << c;
    }
}

INSTANTIATE_TEST_SUITE_P(Solvers, TintedElements,
                         ::testing::Values(Solver::jacobi, Solver::gaussSeidel, Solver::direct, Solver::progressive),
                         [](const auto& info) { return std::string(info.param == Solver::gaussSeidel ? "gauss_seidel"
                                                                                                      : solverName(info.param)); });

// Split elements keep each channel's light: the gold box with adaptive elements against the same
// box's patch solve, the diffuse walls' area-weighted mean per channel within 1 % (elements refine
// where the light goes, they do not add or lose it): measured 1.0003-1.0005 with some 11 000
// elements; with the elements' rows of one luminance channel 0.931, 1.010 and 1.103.
TEST(TintedElements, SplitElementsKeepEachChannelsLight) {
    const test::MirrorBox gold = litMirrorBox(kGold);
    RadiositySettings settings;
    settings.hemicube = 32;
    settings.solve.tolerance = 1e-5;
    const RadiositySolution patches = solveRadiosityCpu(gold.scene, gold.mesh, settings);
    settings.elements.subdivision.threshold = 0.02;
    const RadiositySolution elements = solveRadiosityCpu(gold.scene, gold.mesh, settings);
    ASSERT_TRUE(elements.elements);
    ASSERT_GT(elements.elements->elements.size(), gold.mesh.size()) << "nothing was split";
    glm::dvec3 a(0.0), b(0.0);
    for (uint32_t i = 0; i < gold.mesh.size(); ++i) {
        if (gold.mirror(i)) continue;
        a += elements.result.radiosity[i] * double(gold.mesh.patches[i].area);
        b += patches.result.radiosity[i] * double(gold.mesh.patches[i].area);
    }
    std::printf("%zu elements on %zu patches; elements / patches per channel: %.4f %.4f %.4f\n",
                elements.elements->elements.size(), gold.mesh.size(), a.r / b.r, a.g / b.g, a.b / b.b);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(a[c] / b[c], 1.0, 0.01) << "channel " << c;
}

// Three channels take three times the memory: the full matrix above the budget is refused with a
// message naming them, and progressive refinement with a row cache too small for a tenth of its
// rows (made again as they are needed) gives the solve with every row cached, exactly.
TEST(TintedRows, TheBudgetCountsThreeChannels) {
    const test::MirrorBox gold = litMirrorBox(kGold);
    const size_t n = gold.mesh.size();
    RadiositySettings settings;
    settings.solver = Solver::jacobi;
    settings.hemicube = 32;
    settings.matrixBudgetBytes = 2 * n * n * sizeof(float);  // one channel fits, three do not
    try {
        (void)solveRadiosityCpu(gold.scene, gold.mesh, settings);
        ADD_FAILURE() << "a three-channel matrix above the budget was made";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("three channels"), std::string::npos) << e.what();
    }
    settings.solver = Solver::progressive;
    settings.matrixBudgetBytes = 0;
    const RadiositySolution cached = solveRadiosityCpu(gold.scene, gold.mesh, settings);
    settings.matrixBudgetBytes = 3 * n * sizeof(float) * (n / 10);  // a tenth of the rows
    const RadiositySolution evicted = solveRadiosityCpu(gold.scene, gold.mesh, settings);
    ASSERT_EQ(cached.result.radiosity.size(), evicted.result.radiosity.size());
    for (size_t i = 0; i < n; ++i)
        for (int c = 0; c < 3; ++c)
            ASSERT_EQ(cached.result.radiosity[i][c], evicted.result.radiosity[i][c]) << "patch " << i << ", channel " << c;
}

// Green glass: a slab across the lit box passes k_t = (1 - F) c per channel and reflects F in all
// three (CONVENTIONS.md's table). Channel c is the slab of grey glass c_c. Depth-limited only
// (--min-weight 0), so that the faint channel is followed as far as its grey twin.
TEST(TintedGlass, EachChannelIsTheGreySlabOfThatChannel) {
    const glm::vec3 tint(0.3f, 0.9f, 0.5f);
    auto paned = [](glm::vec3 colour) {
        test::MirrorBox box = litMirrorBox(glm::vec3(0.0f));  // the mirror face black: a plain box
        for (uint32_t p = 0; p < box.k * box.k; ++p) box.mesh.patches[p].material = 0;
        GltfMaterialFactors glass = test::clearGlass();
        glass.baseColorFactor = glm::vec4(colour, 1.0f);
        box.scene.materials.push_back(mapMaterial(glass));
        test::addSlab(box, 3);
        return box;
    };
    const test::MirrorBox green = paned(tint);
    RadiositySettings settings;
    settings.solver = Solver::jacobi;
    settings.hemicube = 32;
    settings.solve.tolerance = 1e-7;
    settings.specular.maxDepth = 6;
    settings.specular.minWeight = 0.0f;
    const RadiositySolution tinted = solveRadiosityCpu(green.scene, green.mesh, settings);
    ASSERT_TRUE(tinted.result.converged) << tinted.result.message;
    for (int c = 0; c < 3; ++c) {
        const test::MirrorBox grey = paned(glm::vec3(tint[c]));
        const RadiositySolution twin = solveRadiosityCpu(grey.scene, grey.mesh, settings);
        ASSERT_TRUE(twin.result.converged) << twin.result.message;
        double worst = 0.0, top = 0.0;
        for (uint32_t i = 0; i < 6 * 36; ++i) {
            worst = std::max(worst, std::abs(tinted.result.radiosity[i][c] - twin.result.radiosity[i][c]));
            top = std::max(top, twin.result.radiosity[i][c]);
        }
        std::printf("glass, channel %d (tint %.2f): largest difference %.2e\n", c, double(tint[c]), worst / top);
        EXPECT_LT(worst / top, 1e-4) << "channel " << c;
    }
}

}  // namespace
}  // namespace luz
