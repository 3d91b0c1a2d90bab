// --device auto (cli/stage_plan.h, issue 17 item 4): every stage on a GPU; on a CPU implementation
// of Vulkan each stage where the device path was measured slower runs on the CPU; the
// measurements are the ones docs/gpu_cpu_table.md publishes; luz render says where each ran.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cli/stage_plan.h"
#include "support/test_support.h"

namespace luz {
namespace {

vk::DeviceReport report(VkPhysicalDeviceType type) {
    vk::DeviceReport r;
    r.name = "test device";
    r.type = type;
    return r;
}

TEST(StagePlan, EveryStageOnAGpu) {
    for (VkPhysicalDeviceType t : {VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU, VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU,
                                   VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU}) {
        const StagePlan p = planStages(Device::automatic, report(t), 5, 16);
        EXPECT_EQ(p.radiosity, Device::gpu);
        EXPECT_EQ(p.reflections, Device::gpu);
        ASSERT_FALSE(p.why.empty());
    }
}

TEST(StagePlan, OnACpuImplementationEachStageGoesWhereItWasMeasuredFaster) {
    const StagePlan p = planStages(Device::automatic, report(VK_PHYSICAL_DEVICE_TYPE_CPU), 5, 16);
    EXPECT_EQ(p.radiosity, lavapipeRadiosityMeasure().deviceOverCpu > 1.0 ? Device::cpu : Device::gpu);
    EXPECT_EQ(p.reflections, lavapipeRayPassMeasure().deviceOverCpu > 1.0 ? Device::cpu : Device::gpu);
    ASSERT_EQ(p.why.size(), 2u);
    EXPECT_NE(p.why[0].find("CPU implementation"), std::string::npos) << p.why[0];
    EXPECT_NE(p.why[0].find("docs/gpu_cpu_table.md"), std::string::npos) << p.why[0];
}

TEST(StagePlan, ExplicitDevicesForceOneSideAndDeepTreesTraceOnTheCpu) {
    for (Device d : {Device::gpu, Device::cpu}) {
        const StagePlan p = planStages(d, report(VK_PHYSICAL_DEVICE_TYPE_CPU), 5, 16);
        EXPECT_EQ(p.radiosity, d);
        EXPECT_EQ(p.reflections, d);
    }
    const StagePlan deep = planStages(Device::automatic, report(VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU), 17, 16);
    EXPECT_EQ(deep.radiosity, Device::gpu);
    EXPECT_EQ(deep.reflections, Device::cpu);
    EXPECT_NE(deep.why.back().find("--max-depth 17"), std::string::npos);
}

// The ratio in a row of docs/gpu_cpu_table.md's first table: "| <stage> | GPU | CPU | ratio |".
double publishedRatio(const std::string& rowStart) {
    std::ifstream in(std::string(LUZ_SOURCE_DIR) + "/docs/gpu_cpu_table.md");
    std::string line;
    while (std::getline(in, line))
        if (line.rfind(rowStart, 0) == 0) {
            std::stringstream cells(line);
            std::string cell, last;
            std::vector<std::string> parts;
            while (std::getline(cells, cell, '|')) parts.push_back(cell);
            // "", stage, GPU, CPU, ratio
            if (parts.size() >= 4) return std::stod(parts[2]) / std::stod(parts[3]);
        }
    return -1.0;
}

// The plan's numbers are the published ones: rerunning `luz bench table` and updating the document
// without the plan (or the other way round) fails here.
TEST(StagePlan, ItsMeasurementsAreTheOnesDocsPublish) {
    const double radiosity = publishedRatio("| progressive refinement (its hemicubes + shooting, as `luz render` runs it) |");
    const double rays = publishedRatio("| reflections (Whitted ray pass, mirror_glass.gltf) |");
    ASSERT_GT(radiosity, 0.0);
    ASSERT_GT(rays, 0.0);
    EXPECT_NEAR(lavapipeRadiosityMeasure().deviceOverCpu, radiosity, 1e-3 * radiosity);
    EXPECT_NEAR(lavapipeRayPassMeasure().deviceOverCpu, rays, 1e-3 * rays);
}

// luz render with no --device on this machine's Vulkan device: the log and the stats say where each
// stage ran, and on lavapipe (a CPU implementation) that is the CPU for radiosity.
TEST(StagePlan, RenderSaysWhereEachStageRan) {
    const auto dir = test::scratchDir("stage_plan_render");
    const auto run = test::runLuz("render " + test::scenePath("cornell_box.gltf").string() +
                                  " --width 32 --max-patches 60 --hemicube 32 -o " + (dir / "a.exr").string() +
                                  " --stats " + (dir / "a.json").string());
    ASSERT_EQ(run.exitCode, 0) << run.output;
    EXPECT_NE(run.output.find("--device auto: "), std::string::npos) << run.output;
    std::ifstream in(dir / "a.json");
    const auto stats = nlohmann::json::parse(in);
    const bool cpuDevice = run.output.find("CPU implementation") != std::string::npos;
    EXPECT_EQ(stats["stage_devices"]["form_factors"].get<std::string>() == "cpu", cpuDevice) << run.output;
    EXPECT_EQ(stats["stage_devices"]["solve"].get<std::string>() == "cpu", cpuDevice) << run.output;
}

}  // namespace
}  // namespace luz
