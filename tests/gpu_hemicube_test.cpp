// Tests of the GPU hemicube form factors (radiosity/form_factors/gpu/hemicube_gpu.h) against the CPU reference at the
// same resolution and against Howell's closed forms, with the validation layer (synchronization
// validation included) on. Every test runs for each way the device rasterizes the faces: the
// fixed-function item buffer, the compute rasterizer with 64-bit atomics (where the device has
// them) and its two 32-bit passes.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "core/error.h"
#include "radiosity/form_factors/hemicube_cpu.h"
#include "radiosity/form_factors/gpu/hemicube_gpu.h"
#include "radiosity/mesh/mesher.h"
#include "scene/gltf_loader.h"
#include "support/cad_assembly.h"
#include "support/patch_builder.h"
#include "support/test_support.h"
#include "vk/context.h"

namespace luz {
namespace {

using test::MeshBuilder;

// Per-row L1 distance between two matrices: sum_j |a_ij - b_ij|.
struct RowDistance {
    std::vector<double> rows;
    double worst = 0.0, mean = 0.0, median = 0.0, p90 = 0.0, p99 = 0.0;
    size_t above = 0;  // rows above kRoundingOnly
};

// What the fixed-point (2^-31 per cell) and float rounding of a row leave when every cell went to
// the same patch as on the CPU: measured <= 3.5e-7 per row here, 7.8e-7 at 2000 patches, N = 128.
constexpr double kRoundingOnly = 1e-6;
// The GPU computes every cell's coverage and depth with the CPU's float operations, so on lavapipe
// (IEEE division, `precise` honoured) every cell goes to the same patch: measured 0 rows beyond
// rounding in all scenes here, and at 500 and 2000 patches (DISABLED_ benchmark). A driver whose
// division is not correctly rounded may decide a rare cell whose centre lies within rounding of an
// edge the other way, which costs 2 delta form factors, <= 2 (2/N)^2 / pi (6.2e-4 at N = 64). So:
// every row within the 1e-3 asked for, and at most 1 % of rows beyond rounding.
constexpr double kRowTolerance = 1e-3;

RowDistance rowDistance(const std::vector<float>& a, const std::vector<float>& b, size_t count) {
    RowDistance d;
    d.rows.resize(count);
    for (size_t i = 0; i < count; ++i) {
        double sum = 0.0;
        for (size_t j = 0; j < count; ++j) sum += std::abs(double(a[i * count + j]) - double(b[i * count + j]));
        d.rows[i] = sum;
        d.mean += sum / double(count);
        d.above += sum > kRoundingOnly ? 1 : 0;
    }
    std::vector<double> sorted = d.rows;
    std::sort(sorted.begin(), sorted.end());
    if (!sorted.empty()) {
        d.worst = sorted.back();
        d.median = sorted[sorted.size() / 2];
        d.p90 = sorted[std::min(sorted.size() - 1, sorted.size() * 9 / 10)];
        d.p99 = sorted[std::min(sorted.size() - 1, sorted.size() * 99 / 100)];
    }
    return d;
}

void printDistance(const char* name, uint32_t n, size_t patches, const RowDistance& d) {
    std::printf("%s (N=%u, %zu patches): per-row L1 |F_gpu - F_cpu|: mean %.2e median %.2e p90 %.2e p99 %.2e "
                "worst %.2e; %zu rows above %.0e\n",
                name, n, patches, d.mean, d.median, d.p90, d.p99, d.worst, d.above, kRoundingOnly);
}

// Checks the per-row agreement described above, printing the distribution (and, for a row beyond
// the tolerance, the entries that differ).
void expectAgreement(const char* name, uint32_t n, const std::vector<float>& gpu, const std::vector<float>& cpu,
                     size_t count) {
    const RowDistance d = rowDistance(gpu, cpu, count);
    printDistance(name, n, count, d);
    for (size_t i = 0; i < count; ++i) {
        EXPECT_LE(d.rows[i], kRowTolerance) << name << " row " << i;
        if (d.rows[i] <= kRowTolerance) continue;
        for (size_t j = 0; j < count; ++j)  // which entries differ
            if (std::abs(gpu[i * count + j] - cpu[i * count + j]) > 1e-4f)
                std::printf("  row %zu: F[%zu] gpu %.6f cpu %.6f\n", i, j, gpu[i * count + j], cpu[i * count + j]);
    }
    EXPECT_LE(d.above, count / 100) << name << ": rows beyond rounding";
}

// How the device rasterizes the hemicube faces (HemicubeSettings::raster, int64Atomics).
struct RasterMode {
    HemicubeRaster raster;
    bool int64Atomics;
    const char* name;
};
const RasterMode kRasterModes[] = {{HemicubeRaster::raster, true, "Raster"},
                                   {HemicubeRaster::compute, true, "ComputeInt64"},
                                   {HemicubeRaster::compute, false, "ComputeTwoPass"}};

class GpuHemicube : public ::testing::TestWithParam<RasterMode> {
protected:
    // Resolution n in this test's raster mode.
    static HemicubeSettings settingsFor(uint32_t n) {
        HemicubeSettings s;
        s.resolution = n;
        s.raster = GetParam().raster;
        s.int64Atomics = GetParam().int64Atomics;
        return s;
    }
    void SetUp() override {
        // The mode asked for is the mode run (64-bit atomics only where the device has them).
        MeshBuilder b;
        b.box(glm::vec3(0.0f), 1.0f, 1, true);
        const HemicubeGpu gpu(context(), b.mesh, settingsFor(8));
        EXPECT_EQ(gpu.raster(), GetParam().raster);
        EXPECT_EQ(gpu.int64Atomics(), GetParam().raster == HemicubeRaster::compute && GetParam().int64Atomics &&
                                          context().report().int64Atomics);
    }
    static void SetUpTestSuite() {
        vk::ContextOptions o = vk::ContextOptions::fromEnvironment();
        o.validation = true;
        context_ = std::make_unique<vk::Context>(o);
    }
    static void TearDownTestSuite() { context_.reset(); }
    void TearDown() override { EXPECT_EQ(context_->validationErrors(), 0u); }

    static vk::Context& context() { return *context_; }
    static inline std::unique_ptr<vk::Context> context_;
};

TEST_P(GpuHemicube, ClosedBoxMatchesCpu) {
    MeshBuilder b;
    b.box(glm::vec3(0.0f), 1.0f, 4, true);  // 96 patches; 2 submissions of <= 64 hemicubes
    const size_t count = b.mesh.size();
    const HemicubeSettings settings = settingsFor(64);
    HemicubeGpu gpu(context(), b.mesh, settings);
    const std::vector<float> g = gpu.formFactorMatrix();
    const std::vector<float> c = HemicubeCpu(b.mesh, settings).formFactorMatrix();
    EXPECT_GE(gpu.submissions(), 2u);
    expectAgreement("closed box", settings.resolution, g, c, count);
    bool diagonalZero = true;
    const double worstSum = test::worstRowSumError(g, count, &diagonalZero);
    EXPECT_TRUE(diagonalZero);
    // Every cell sees a wall from the front, and the fixed-point delta form factors add up to
    // exactly 1: only the float rounding of the ~80 entries remains.
    EXPECT_LT(worstSum, 1e-6);
}

TEST_P(GpuHemicube, OccludedBoxMatchesCpu) {
    // A box with a block inside (outward normals) and a one-sided plate whose back faces half the
    // room: occlusion, back faces that absorb, patches seen edge-on.
    MeshBuilder b;
    b.box(glm::vec3(0.0f), 1.0f, 4, true);
    b.box(glm::vec3(0.25f, 0.25f, 0.125f), 0.375f, 2, false);
    b.grid(glm::vec3(0.125f, 0.75f, 0.5f), glm::vec3(0.25f, 0, 0), glm::vec3(0, 0, 0.25f), 2);  // normal -y
    const size_t count = b.mesh.size();
    const HemicubeSettings settings = settingsFor(64);
    const std::vector<float> g = HemicubeGpu(context(), b.mesh, settings).formFactorMatrix();
    const std::vector<float> c = HemicubeCpu(b.mesh, settings).formFactorMatrix();
    expectAgreement("occluded box", settings.resolution, g, c, count);
    // The plate's back (seen from the y = 1 wall's patches) takes energy: rows there sum below 1.
    double lowest = 1.0;
    for (size_t i = 0; i < count; ++i) {
        double sum = 0.0;
        for (size_t j = 0; j < count; ++j) sum += g[i * count + j];
        lowest = std::min(lowest, sum);
        EXPECT_LE(sum, 1.0 + 1e-6);
    }
    EXPECT_LT(lowest, 0.99);
}

TEST_P(GpuHemicube, CornellBoxMatchesCpu) {
    const Scene scene = loadScene(test::scenePath("cornell_box.gltf"));
    MeshingOptions options;
    options.maxPatches = 300;
    const PatchMesh mesh = meshScene(scene, options);
    for (uint32_t n : {64u, 128u}) {
        const HemicubeSettings settings = settingsFor(n);
        const std::vector<float> g = HemicubeGpu(context(), mesh, settings).formFactorMatrix();
        const std::vector<float> c = HemicubeCpu(mesh, settings).formFactorMatrix();
        expectAgreement("cornell box", n, g, c, mesh.size());
    }
}

TEST_P(GpuHemicube, OddResolutionsMatchCpu) {
    // N not a multiple of the reduction's run (16) nor a power of two (2/N inexact), side faces
    // of odd height.
    MeshBuilder b;
    b.box(glm::vec3(0.0f), 1.0f, 3, true);
    b.box(glm::vec3(0.25f, 0.25f, 0.125f), 0.375f, 1, false);
    for (uint32_t n : {10u, 66u}) {
        const HemicubeSettings settings = settingsFor(n);
        const std::vector<float> g = HemicubeGpu(context(), b.mesh, settings).formFactorMatrix();
        const std::vector<float> c = HemicubeCpu(b.mesh, settings).formFactorMatrix();
        expectAgreement("box, odd N", n, g, c, b.mesh.size());
    }
}

TEST_P(GpuHemicube, ClutteredBoxMatchesCpu) {
    // 200 random one-sided triangles inside the box: they cross each other, pass close to eyes,
    // are seen edge-on and from behind.
    MeshBuilder b;
    b.box(glm::vec3(0.0f), 1.0f, 3, true);
    uint32_t state = 12345u;
    auto random = [&state] {
        state = state * 1664525u + 1013904223u;
        return float(state >> 8) / 16777216.0f;
    };
    for (int t = 0; t < 200; ++t) {
        const glm::vec3 c(0.1f + 0.8f * random(), 0.1f + 0.8f * random(), 0.1f + 0.8f * random());
        const uint32_t v0 = b.vertex(c);
        const uint32_t v1 = b.vertex(c + 0.2f * glm::vec3(random() - 0.5f, random() - 0.5f, random() - 0.5f));
        const uint32_t v2 = b.vertex(c + 0.2f * glm::vec3(random() - 0.5f, random() - 0.5f, random() - 0.5f));
        b.patch({v0, v1, v2});
        ++b.mesh.surfaceCount;
    }
    const size_t count = b.mesh.size();
    const HemicubeSettings settings = settingsFor(64);
    const std::vector<float> g = HemicubeGpu(context(), b.mesh, settings).formFactorMatrix();
    const std::vector<float> c = HemicubeCpu(b.mesh, settings).formFactorMatrix();
    expectAgreement("cluttered box", settings.resolution, g, c, count);
}

// A CAD-like assembly (tests/support/cad_assembly.h: parts pressed together, bolts sunk into
// blocks, clusters of small triangles across parts): some hemicube eyes lie within rounding of
// other polygons' planes (an eye 7.6 um off a bolt head's cluster, 3e-9 m from a tube facet's
// plane), where the front/back side is rounding noise. Both devices skip such planes
// (HemicubeCpu::planeEpsilon); drawn, they made two rows 0.81 apart (L1), 0.775 on the CPU and
// 0.520 on the device, and the device's Jacobi 19 % off on those patches.
TEST_P(GpuHemicube, CadAssemblyMatchesCpu) {
    MeshingOptions options;
    options.maxPatches = 300;
    const PatchMesh mesh = meshScene(test::cadScene(test::smallCadAssembly()), options);
    const HemicubeSettings settings = settingsFor(64);
    const std::vector<float> g = HemicubeGpu(context(), mesh, settings).formFactorMatrix();
    const std::vector<float> c = HemicubeCpu(mesh, settings).formFactorMatrix();
    expectAgreement("cad assembly", settings.resolution, g, c, mesh.size());
}

TEST_P(GpuHemicube, RowsMatchMatrixAndAreReproducible) {
    MeshBuilder b;
    b.box(glm::vec3(0.0f), 1.0f, 4, true);
    b.box(glm::vec3(0.25f, 0.25f, 0.125f), 0.375f, 2, false);
    const size_t count = b.mesh.size();
    HemicubeGpu gpu(context(), b.mesh, settingsFor(32));
    const std::vector<float> one = gpu.formFactorMatrix();
    const std::vector<float> two = gpu.formFactorMatrix();
    EXPECT_EQ(std::memcmp(one.data(), two.data(), one.size() * sizeof(float)), 0);  // integer sums
    std::vector<float> rows(7 * count);
    gpu.formFactorRows(61, 7, rows);  // straddles the first batch boundary
    EXPECT_EQ(std::memcmp(rows.data(), one.data() + 61 * count, rows.size() * sizeof(float)), 0);
}

TEST_P(GpuHemicube, RejectsBadArguments) {
    MeshBuilder b;
    b.box(glm::vec3(0.0f), 1.0f, 2, true);
    EXPECT_THROW(HemicubeGpu(context(), b.mesh, settingsFor(7)), Error);
    HemicubeGpu gpu(context(), b.mesh, settingsFor(16));
    std::vector<float> row(b.mesh.size());
    EXPECT_THROW(gpu.formFactorRows(uint32_t(b.mesh.size()), 1, row), Error);
    EXPECT_THROW(gpu.formFactorRows(0, 2, row), Error);
    gpu.formFactorRows(3, 1, row);
    EXPECT_EQ(row[3], 0.0f);
}

// Howell's catalogue C-11 (two parallel coaxial unit squares at distance 1, F = 0.1998249) and
// C-14 (perpendicular unit squares sharing an edge, F = 0.2000438), from 16 x 16 senders at
// N = 256: the surface factor is the senders' mean row sum over the receiver. 0.2 %, as in the
// CPU reference's test (hemicube_test.cpp): the midpoint rule over the senders is 0.06 % high
// for C-11 and 0.015 % low for C-14, the hemicube's own mean error at N = 256 is ~2e-5 and ~1.5e-4.
TEST_P(GpuHemicube, SquaresMatchHowell) {
    struct Case {
        const char* name;
        glm::vec3 origin, u, v;  // the receiver (4 x 4 patches)
        double exact;
    };
    const Case cases[] = {{"parallel squares", glm::vec3(0, 0, 1), glm::vec3(0, 1, 0), glm::vec3(1, 0, 0), 0.1998249},
                          {"perpendicular squares", glm::vec3(0.0f), glm::vec3(0, 1, 0), glm::vec3(0, 0, 1), 0.2000438}};
    for (const Case& c : cases) {
        MeshBuilder b;
        b.grid(glm::vec3(0.0f), glm::vec3(1, 0, 0), glm::vec3(0, 1, 0), 16);  // 256 senders, +z
        b.grid(c.origin, c.u, c.v, 4);                                        // 16 receivers
        const size_t count = b.mesh.size();
        const uint32_t senders = 256;
        ASSERT_EQ(count, senders + 16u);
        HemicubeGpu gpu(context(), b.mesh, settingsFor(256));
        std::vector<float> rows(senders * count);
        gpu.formFactorRows(0, senders, rows);
        double sum = 0.0;
        for (size_t i = 0; i < senders; ++i)
            for (size_t j = senders; j < count; ++j) sum += rows[i * count + j];
        const double surface = sum / senders;  // equal sender areas
        std::printf("%s (GPU, N=256): F %.7f exact %.7f\n", c.name, surface, c.exact);
        EXPECT_NEAR(surface, c.exact, 0.002 * c.exact) << c.name;
    }
}

INSTANTIATE_TEST_SUITE_P(Modes, GpuHemicube, ::testing::ValuesIn(kRasterModes),
                         [](const ::testing::TestParamInfo<RasterMode>& info) { return std::string(info.param.name); });

// Timing, not run in CI (--gtest_also_run_disabled_tests): its own context without validation,
// so the device time is not the layer's; the CPU reference runs in the same process after it.
TEST(GpuHemicubeBenchmark, DISABLED_CornellBox) {
    vk::ContextOptions o = vk::ContextOptions::fromEnvironment();
    o.validation = false;
    vk::Context context(o);
    const Scene scene = loadScene(test::scenePath("cornell_box.gltf"));
    for (uint32_t maxPatches : {500u, 2000u}) {
        MeshingOptions options;
        options.maxPatches = maxPatches;
        const PatchMesh mesh = meshScene(scene, options);
        for (uint32_t n : {64u, 128u}) {
            using Clock = std::chrono::steady_clock;
            const auto t0 = Clock::now();
            HemicubeGpu gpu(context, mesh, {n});
            const auto t1 = Clock::now();
            const std::vector<float> g = gpu.formFactorMatrix();
            const auto t2 = Clock::now();
            const std::vector<float> c = HemicubeCpu(mesh, {n}).formFactorMatrix();
            const auto t3 = Clock::now();
            const RowDistance d = rowDistance(g, c, mesh.size());
            const auto s = [](auto a, auto b) { return std::chrono::duration<double>(b - a).count(); };
            const HemicubeGpu::StageTimes& t = gpu.stageTimes();
            std::printf("cornell box %zu patches N=%u: GPU init %.3f s, matrix %.3f s (%u submissions of <= %u; "
                        "device setup %.2f raster %.2f reduce %.2f s); CPU matrix %.3f s; row L1 mean %.2e worst "
                        "%.2e, %zu rows above %.0e\n",
                        mesh.size(), n, s(t0, t1), s(t1, t2), gpu.submissions(), gpu.batchSize(), t.setupMs / 1e3,
                        t.rasterMs / 1e3, t.reduceMs / 1e3, s(t2, t3), d.mean, d.worst, d.above, kRoundingOnly);
        }
    }
}

}  // namespace
}  // namespace luz
