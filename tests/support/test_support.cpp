// Helpers every test shares.
#include "support/test_support.h"

#include <array>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <sys/wait.h>

namespace luz::test {

std::filesystem::path scenePath(const std::string& name) { return std::filesystem::path(LUZ_SCENES_DIR) / name; }
std::filesystem::path dataPath(const std::string& name) { return std::filesystem::path(LUZ_TEST_DATA_DIR) / name; }

std::filesystem::path scratchDir(const std::string& testName) {
    auto dir = std::filesystem::path(LUZ_TEST_TMP_DIR) / testName;
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    return dir;
}

namespace {

RunResult runCommand(const std::string& command) {
    RunResult result;
    FILE* pipe = popen(command.c_str(), "r");
    if (!pipe) throw std::runtime_error("popen failed for: " + command);
    std::array<char, 4096> buffer{};
    size_t n;
    while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0) result.output.append(buffer.data(), n);
    int status = pclose(pipe);
    result.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    return result;
}

}  // namespace

RunResult runLuz(const std::string& args, int timeoutSeconds, const std::string& env) {
    return runCommand((env.empty() ? "" : "env " + env + " ") + "timeout " + std::to_string(timeoutSeconds) + " " +
                      LUZ_BINARY + " " + args + " 2>&1");
}

RunResult runLuzWithAddressSpace(const std::string& args, uint64_t bytes, int timeoutSeconds) {
    return runCommand("prlimit --as=" + std::to_string(bytes) + " -- timeout " + std::to_string(timeoutSeconds) + " " +
                      LUZ_BINARY + " " + args + " 2>&1");
}

void writeFile(const std::filesystem::path& path, const std::string& text) {
    std::filesystem::create_directories(path.parent_path());
    std::ofstream out(path, std::ios::binary);
    out << text;
    if (!out) throw std::runtime_error("cannot write " + path.string());
}

bool inCi() {
    const char* ci = std::getenv("CI");
    if (!ci) return false;
    const std::string v(ci);
    return v == "true" || v == "TRUE" || v == "True" || v == "1";
}

}  // namespace luz::test
