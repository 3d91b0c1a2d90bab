// `luz render` run as a user runs it, with its image and its stats read back (tests that compare
// whole renders: devices, --direct, --spp).
#pragma once

#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "render/output/exr_io.h"
#include "support/test_support.h"

namespace luz::test {

struct Rendered {
    ImageRGB image;
    nlohmann::json stats;
};

// Renders `scene` with `args` into a fresh scratch directory named `scratchName`; an empty
// image (and a test failure) when luz exits non-zero.
inline Rendered renderWithStats(const std::string& scene, const std::string& scratchName, const std::string& args) {
    const auto dir = scratchDir(scratchName);
    const auto r = runLuz("render " + scene + " --quiet -o " + (dir / "i.exr").string() + " --stats " +
                          (dir / "s.json").string() + " " + args);
    EXPECT_EQ(r.exitCode, 0) << r.output;
    Rendered out;
    if (r.exitCode != 0) return out;
    out.image = readExr(dir / "i.exr");
    std::ifstream in(dir / "s.json");
    out.stats = nlohmann::json::parse(in);
    return out;
}

}  // namespace luz::test
