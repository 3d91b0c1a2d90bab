// `luz bench cpu`: the CPU reference radiosity stages timed on the Cornell box at several patch
// counts and hemicube resolutions (form factors once per configuration, then every solver on the
// same matrix), printed as a Markdown table and written as CSV.
#pragma once

#include <filesystem>
#include <vector>

namespace luz {

struct CpuBenchOptions {
    std::filesystem::path scene;
    std::vector<uint32_t> patchCounts{500, 2000, 8000};
    std::vector<uint32_t> hemicubes{64, 128, 256};
    std::filesystem::path csv;  // empty: none
    double tolerance = 1e-3;
};

int runCpuBench(const CpuBenchOptions& options);

}  // namespace luz
