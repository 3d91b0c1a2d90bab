// Helpers every test shares: paths to the shipped scenes and test data, a scratch directory,
// and running the luz binary as a user would (exit status and stderr).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

namespace luz::test {

std::filesystem::path scenePath(const std::string& name);      // scenes/<name>
std::filesystem::path dataPath(const std::string& name);       // tests/data/<name>
// A fresh, empty directory for one test (removed and recreated on each call).
std::filesystem::path scratchDir(const std::string& testName);

struct RunResult {
    int exitCode = -1;
    std::string output;  // stdout and stderr together
};
// Runs `luz <args>` through /bin/sh with a bounded wall time (timeout(1)).
// env: extra "NAME=value" assignments for this run only.
RunResult runLuz(const std::string& args, int timeoutSeconds = 300, const std::string& env = "");
// runLuz with the address space limited to `bytes` (prlimit --as, as `ulimit -v` sets it): a
// machine with less memory free than this one, for the image-size checks. Not under
// AddressSanitizer, whose shadow memory is a reservation of terabytes.
RunResult runLuzWithAddressSpace(const std::string& args, uint64_t bytes, int timeoutSeconds = 300);

// Writes text to a file (for test scenes made on the fly).
void writeFile(const std::filesystem::path& path, const std::string& text);

// True where the environment says this run is CI: CI=true (or 1), as .ci/run's callers set it.
// There the suite must run everything it has: a missing tool is a failure, not a skip.
bool inCi();

}  // namespace luz::test

// In a test body: when `available` is false, skip with `why` (naming what is missing) on a
// developer machine, fail with it in CI (test::inCi()).
#define LUZ_REQUIRE_TOOL(available, why)                                                      \
    do {                                                                                      \
        if (!(available)) {                                                                   \
            if (::luz::test::inCi()) FAIL() << (why) << " (CI=true: a missing tool fails the suite)"; \
            else GTEST_SKIP() << (why);                                                        \
        }                                                                                     \
    } while (0)
