// Progress and warnings on stderr.
#include "core/log.h"

#include <cstdio>
#include <mutex>
#include <set>

namespace luz::log {
namespace {
std::mutex gMutex;
bool gQuiet = false;
int gWarnings = 0;
std::set<std::string, std::less<>> gWarnedKeys;
}  // namespace

void setQuiet(bool quiet) { gQuiet = quiet; }
bool quiet() { return gQuiet; }

void info(std::string_view message) {
    std::scoped_lock lock(gMutex);
    if (!gQuiet) std::fprintf(stderr, "luz: %.*s\n", int(message.size()), message.data());
}

void warn(std::string_view message) {
    std::scoped_lock lock(gMutex);
    ++gWarnings;
    std::fprintf(stderr, "luz: warning: %.*s\n", int(message.size()), message.data());
}

void warnOnce(std::string_view key, std::string_view message) {
    {
        std::scoped_lock lock(gMutex);
        if (gWarnedKeys.contains(key)) return;
        gWarnedKeys.emplace(key);
    }
    warn(message);
}

int warningCount() {
    std::scoped_lock lock(gMutex);
    return gWarnings;
}

}  // namespace luz::log
