// `luz bench cpu [SCENE] [--patches 500,2000,8000] [--hemicubes 64,128,256] [--csv FILE]`.
#include <charconv>
#include <sstream>

#include "bench/cpu_radiosity_bench.h"
#include "bench/gpu_radiosity_bench.h"
#include "bench/hemicube_rate.h"
#include "bench/ray_pass_bench.h"
#include "bench/stage_table.h"
#include "bench/tradeoff_bench.h"
#include "cli/commands.h"
#include "core/error.h"

namespace luz {
namespace {

std::vector<uint32_t> parseList(const std::string& flag, const std::string& text) {
    std::vector<uint32_t> out;
    std::stringstream ss(text);
    std::string item;
    while (std::getline(ss, item, ',')) {
        uint32_t v = 0;
        auto [end, ec] = std::from_chars(item.data(), item.data() + item.size(), v);
        if (ec != std::errc() || end != item.data() + item.size() || v == 0)
            throw UsageError(flag + ": expected comma-separated positive integers, got '" + text + "'");
        out.push_back(v);
    }
    if (out.empty()) throw UsageError(flag + ": empty list");
    return out;
}

// The value after option args[i]; i moves onto it.
std::string nextValue(const std::vector<std::string>& args, size_t& i) {
    if (i + 1 >= args.size()) throw UsageError(args[i] + ": missing value");
    return args[++i];
}

uint32_t parseOne(const std::string& flag, const std::string& text) {
    const std::vector<uint32_t> v = parseList(flag, text);
    if (v.size() != 1) throw UsageError(flag + ": expected one positive integer, got '" + text + "'");
    return v[0];
}

int runGpuBenchFromArgs(const std::vector<std::string>& args) {
    GpuBenchOptions o;
    o.scene = std::filesystem::path(LUZ_SOURCE_DIR) / "scenes" / "cornell_box.gltf";
    for (size_t i = 1; i < args.size(); ++i) {
        auto value = [&] { return nextValue(args, i); };
        if (args[i] == "--patches") o.patchCounts = parseList("--patches", value());
        else if (args[i] == "--hemicubes") o.hemicubes = parseList("--hemicubes", value());
        else if (args[i] == "--markdown") o.markdown = value();
        else if (args[i] == "--no-cpu") o.cpu = false;
        else if (!args[i].empty() && args[i][0] == '-') throw UsageError("bench gpu: unknown option '" + args[i] + "'");
        else o.scene = args[i];
    }
    return runGpuBench(o);
}

int runHemicubeRateFromArgs(const std::vector<std::string>& args) {
    HemicubeRateOptions o;
    o.scene = std::filesystem::path(LUZ_SOURCE_DIR) / "scenes" / "cornell_box.gltf";
    for (size_t i = 1; i < args.size(); ++i) {
        auto value = [&] { return nextValue(args, i); };
        if (args[i] == "--patches") o.patches = parseOne("--patches", value());
        else if (args[i] == "--hemicube") {
            o.hemicube = parseOne("--hemicube", value());
            if (o.hemicube % 2 || o.hemicube < 8 || o.hemicube > 2048) throw UsageError("--hemicube: one even number, 8..2048");
        } else if (args[i] == "--runs") o.runs = parseOne("--runs", value());
        else if (args[i] == "--rows") o.rows = parseOne("--rows", value());
        else if (args[i] == "--markdown") o.markdown = value();
        else if (args[i] == "--no-cpu") o.cpu = false;
        else if (args[i] == "--hemicube-raster") {
            const std::string mode = value();
            if (mode != "compute" && mode != "raster") throw UsageError("--hemicube-raster: compute or raster, got '" + mode + "'");
            o.modes = {mode};
        } else if (!args[i].empty() && args[i][0] == '-') throw UsageError("bench hemicube: unknown option '" + args[i] + "'");
        else o.scene = args[i];
    }
    return runHemicubeRate(o);
}

int runRayBenchFromArgs(const std::vector<std::string>& args) {
    RayBenchOptions o;
    o.scene = std::filesystem::path(LUZ_SOURCE_DIR) / "scenes" / "mirror_glass.gltf";
    for (size_t i = 1; i < args.size(); ++i) {
        auto value = [&] { return nextValue(args, i); };
        if (args[i] == "--width") o.width = parseOne("--width", value());
        else if (args[i] == "--patches") o.maxPatches = parseOne("--patches", value());
        else if (args[i] == "--repeats") o.repeats = parseOne("--repeats", value());
        else if (args[i] == "--max-depth") o.maxDepth = parseOne("--max-depth", value());
        else if (args[i] == "--accel") {
            o.accels.clear();
            std::stringstream ss(value());
            std::string name;
            while (std::getline(ss, name, ',')) {
                const auto a = parseAccel(name);
                if (!a) throw UsageError("--accel: expected a list of bvh, grid, none, got '" + name + "'");
                o.accels.push_back(*a);
            }
        } else if (args[i] == "--no-cpu") o.cpu = false;
        else if (args[i] == "--no-gpu") o.gpu = false;
        else if (args[i] == "--direct") {
            const std::string mode = value();
            if (mode != "pixel" && mode != "patch")
                throw UsageError("bench rays: --direct: expected pixel or patch, got '" + mode + "'");
            o.directPixel = mode == "pixel";
        } else if (args[i] == "--markdown") o.markdown = value();
        else if (!args[i].empty() && args[i][0] == '-') throw UsageError("bench rays: unknown option '" + args[i] + "'");
        else o.scene = args[i];
    }
    return runRayBench(o);
}

int runTradeoffBenchFromArgs(const std::vector<std::string>& args) {
    TradeoffOptions o;
    for (size_t i = 1; i < args.size(); ++i) {
        auto value = [&] { return nextValue(args, i); };
        if (args[i] == "--quick") o.quick = true;
        else if (args[i] == "--csv") o.csv = value();
        else if (args[i] == "--cache") o.cacheDir = value();
        else if (args[i] == "--width") o.width = parseList("--width", value()).at(0);
        else if (args[i] == "--samples") o.referenceSamples = parseList("--samples", value()).at(0);
        else if (args[i] == "--no-gpu") o.gpu = false;
        else if (args[i] == "--dump") o.dumpDir = value();
        else if (args[i] == "--groups") {
            const std::string list = value();
            for (size_t at = 0; at <= list.size();) {
                const size_t comma = std::min(list.find(',', at), list.size());
                const std::string g = list.substr(at, comma - at);
                if (g != "grid" && g != "adaptive" && g != "solver" && g != "tolerance" && g != "precision" && g != "direct")
                    throw UsageError("bench tradeoff --groups: '" + g + "' is not grid, adaptive, solver, tolerance, precision or direct");
                o.groups.push_back(g);
                at = comma + 1;
            }
        } else if (!args[i].empty() && args[i][0] == '-') throw UsageError("bench tradeoff: unknown option '" + args[i] + "'");
        else o.scenes.push_back(args[i]);
    }
    return runTradeoffBench(o);
}

int runStageTableFromArgs(const std::vector<std::string>& args) {
    StageTableOptions o;
    o.scene = std::filesystem::path(LUZ_SOURCE_DIR) / "scenes" / "cornell_box.gltf";
    o.reflectionScene = std::filesystem::path(LUZ_SOURCE_DIR) / "scenes" / "mirror_glass.gltf";
    for (size_t i = 1; i < args.size(); ++i) {
        auto value = [&] { return nextValue(args, i); };
        if (args[i] == "--patches") {
            o.patchCounts = parseList("--patches", value());
            if (o.patchCounts.size() < 2) throw UsageError("--patches: at least two sizes to fit the scaling");
        } else if (args[i] == "--hemicube") {
            const auto h = parseList("--hemicube", value());
            if (h.size() != 1 || h[0] % 2 || h[0] < 8 || h[0] > 2048) throw UsageError("--hemicube: one even number, 8..2048");
            o.hemicube = h[0];
        } else if (args[i] == "--runs") o.runs = parseList("--runs", value()).at(0);
        else if (args[i] == "--markdown") o.markdown = value();
        else if (args[i] == "--reflection-scene") o.reflectionScene = value();
        else if (!args[i].empty() && args[i][0] == '-') throw UsageError("bench table: unknown option '" + args[i] + "'");
        else o.scene = args[i];
    }
    return runStageTable(o);
}

}  // namespace

int runBench(int argc, const char* const* argv) {
    std::vector<std::string> args(argv + 2, argv + argc);
    if (!args.empty() && args[0] == "view") return runViewBench(args);
    if (!args.empty() && args[0] == "rays") return runRayBenchFromArgs(args);
    if (!args.empty() && args[0] == "table") return runStageTableFromArgs(args);
    if (!args.empty() && args[0] == "hemicube") return runHemicubeRateFromArgs(args);
    if (!args.empty() && args[0] == "tradeoff") return runTradeoffBenchFromArgs(args);
    if (args.empty() || (args[0] != "cpu" && args[0] != "gpu"))
        throw UsageError("bench: expected 'luz bench cpu|gpu [SCENE] [--patches LIST] [--hemicubes LIST] [--csv FILE | "
                         "--markdown FILE]' or 'luz bench rays [SCENE] [--width W] [--patches N] [--repeats R] "
                         "[--accel LIST] [--max-depth D] [--direct pixel|patch] [--no-cpu] [--no-gpu] [--markdown FILE]' or 'luz bench view [SCENE] [--frames N] [--markdown FILE]' "
                         "or 'luz bench tradeoff [SCENE...] [--quick] [--csv FILE] [--cache DIR] [--width W] [--samples N] [--no-gpu] [--dump DIR] [--groups LIST]' or 'luz bench table [SCENE] [--patches LIST] [--hemicube N] [--runs N] [--markdown FILE]' or 'luz bench hemicube [SCENE] [--patches N] [--hemicube N] [--runs N] [--rows N] [--hemicube-raster compute|raster] [--no-cpu] [--markdown FILE]'");
    if (args[0] == "gpu") return runGpuBenchFromArgs(args);
    CpuBenchOptions o;
    o.scene = std::filesystem::path(LUZ_SOURCE_DIR) / "scenes" / "cornell_box.gltf";
    for (size_t i = 1; i < args.size(); ++i) {
        auto value = [&] { return nextValue(args, i); };
        if (args[i] == "--patches") o.patchCounts = parseList("--patches", value());
        else if (args[i] == "--hemicubes") {
            o.hemicubes = parseList("--hemicubes", value());
            for (uint32_t h : o.hemicubes)
                if (h % 2 || h < 8 || h > 2048) throw UsageError("--hemicubes: each must be even, 8..2048");
        } else if (args[i] == "--csv") o.csv = value();
        else if (!args[i].empty() && args[i][0] == '-') throw UsageError("bench: unknown option '" + args[i] + "'");
        else o.scene = args[i];
    }
    return runCpuBench(o);
}

}  // namespace luz
