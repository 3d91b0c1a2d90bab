// `luz bench tradeoff --quick`: the trade study's smoke run. The CSV has its columns and one row
// per configuration, every error is finite, the error against the path-traced reference falls as
// the mesh is refined and as the direct light is taken per pixel, and the Pareto front is not empty.
#include <cmath>
#include <fstream>
#include <map>

#include <gtest/gtest.h>

#include "support/test_support.h"

namespace luz {
namespace {

// One CSV line (RFC 4180 quoting: the device name has a comma).
std::vector<std::string> split(const std::string& line) {
    std::vector<std::string> out(1);
    bool quoted = false;
    for (size_t i = 0; i < line.size(); ++i) {
        const char c = line[i];
        if (quoted && c == '"' && i + 1 < line.size() && line[i + 1] == '"') out.back() += '"', ++i;
        else if (c == '"') quoted = !quoted;
        else if (c == ',' && !quoted) out.emplace_back();
        else out.back() += c;
    }
    return out;
}

TEST(Tradeoff, QuickRunWritesTheStudy) {
    const auto dir = test::scratchDir("tradeoff_quick");
    std::filesystem::remove_all(dir / "cache");  // the first run path traces the reference, the second reads it
    const auto r = test::runLuz("bench tradeoff --quick --csv " + (dir / "t.csv").string() + " --cache " +
                                (dir / "cache").string());
    ASSERT_EQ(r.exitCode, 0) << r.output;
    const auto again = test::runLuz("bench tradeoff --quick --csv " + (dir / "t2.csv").string() + " --cache " +
                                    (dir / "cache").string());
    ASSERT_EQ(again.exitCode, 0) << again.output;
    std::ifstream in(dir / "t.csv");
    std::string line;
    ASSERT_TRUE(std::getline(in, line));
    const std::vector<std::string> header = split(line);
    std::map<std::string, size_t> column;
    for (size_t i = 0; i < header.size(); ++i) column[header[i]] = i;
    for (const char* name : {"scene", "group", "device", "solver", "precision", "patches", "hemicube", "tolerance",
                             "seconds", "mre", "rel_rmse", "rel_rmse_corrected", "ref_noise_rel_rmse", "mean_ratio",
                             "pareto", "direct", "light_samples", "spp", "refine_spp"})
        ASSERT_TRUE(column.count(name)) << name;
    std::vector<std::vector<std::string>> rows;
    while (std::getline(in, line)) {
        rows.push_back(split(line));
        ASSERT_EQ(rows.back().size(), header.size()) << line;
    }
    // 2 x 2 grid, an adaptive row, a Jacobi row, a tolerance row, a GPU row, three --direct pixel rows
    // (the last with --refine-spp 8)
    ASSERT_EQ(rows.size(), 11u);
    // A cached reference is reused: a second run finds it (and is quicker, not checked).
    EXPECT_TRUE(std::filesystem::exists(dir / "cache" / "cornell_box_32x32_64spp_area.exr"));
    auto value = [&](const std::vector<std::string>& row, const char* name) { return std::stod(row[column[name]]); };
    size_t onFront = 0;
    double coarse = -1.0, fine = -1.0, coarsePixel = -1.0, coarsePatch = -1.0;
    size_t directRows = 0, refinedRows = 0;
    for (const auto& row : rows) {
        for (const char* name : {"seconds", "mre", "rel_rmse", "rel_rmse_corrected"}) {
            EXPECT_TRUE(std::isfinite(value(row, name))) << name;
            EXPECT_GE(value(row, name), 0.0) << name;
        }
        onFront += row[column["pareto"]] == "1";
        // Adaptive subdivision: the elements outnumber the patches they refine.
        if (row[column["group"]] == "adaptive") EXPECT_GT(value(row, "elements"), value(row, "patches"));
        else EXPECT_EQ(value(row, "elements"), value(row, "patches"));
        // --direct pixel rows are exactly the direct group's (luz render's image); the rest --direct patch.
        const bool pixel = row[column["direct"]] == "pixel";
        EXPECT_EQ(pixel, row[column["group"]] == "direct");
        if (pixel) {
            ++directRows;
            EXPECT_EQ(row[column["light_samples"]], "4");
            if (row[column["spp"]] == "1") coarsePixel = value(row, "rel_rmse_corrected");
            refinedRows += row[column["refine_spp"]] == "8";
        } else {
            EXPECT_EQ(row[column["refine_spp"]], "0");
        }
        if (row[column["group"]] == "grid" && row[column["hemicube"]] == "16" && row[column["max_patches"]] == "60")
            coarsePatch = value(row, "rel_rmse_corrected");
        if (row[column["group"]] == "grid" && row[column["hemicube"]] == "32") {
            if (row[column["max_patches"]] == "60") coarse = value(row, "rel_rmse_corrected");
            if (row[column["max_patches"]] == "240") fine = value(row, "rel_rmse_corrected");
        }
    }
    EXPECT_GE(onFront, 1u);
    ASSERT_GE(coarse, 0.0);
    ASSERT_GE(fine, 0.0);
    // 60 -> 240 patches halves the patch edge; measured 0.43 -> 0.23 against this 64-sample reference.
    EXPECT_LT(fine, 0.8 * coarse);
    // The direct light by shadow rays on the same 60 patches and hemicube 16: no longer smeared over
    // the coarse patches; measured 0.53 -> 0.29.
    EXPECT_EQ(directRows, 3u);
    EXPECT_EQ(refinedRows, 1u);
    ASSERT_GE(coarsePixel, 0.0);
    ASSERT_GE(coarsePatch, 0.0);
    EXPECT_LT(coarsePixel, 0.8 * coarsePatch);
    // The cached reference scores every row as the fresh one did (the same emitter pixels left
    // out): the error columns of the two runs are equal.
    std::ifstream in2(dir / "t2.csv");
    ASSERT_TRUE(std::getline(in2, line));
    for (const auto& row : rows) {
        ASSERT_TRUE(std::getline(in2, line));
        const std::vector<std::string> second = split(line);
        for (const char* name : {"mre", "rel_rmse", "rel_rmse_corrected", "mean_ratio"})
            EXPECT_EQ(second[column[name]], row[column[name]]) << name << " of " << row[column["group"]];
    }
}

}  // namespace
}  // namespace luz
