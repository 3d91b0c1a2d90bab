// Errors luz reports to users: each becomes one line on stderr and a documented exit status
// (CONVENTIONS.md: 1 for a scene or runtime error, 2 for bad arguments).
#pragma once

#include <stdexcept>
#include <string>

namespace luz {

// A scene, I/O or device problem. The message names the file (or stage) and what is wrong.
class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// A bad command line.
class UsageError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

constexpr int kExitOk = 0;
constexpr int kExitRuntime = 1;
constexpr int kExitUsage = 2;

}  // namespace luz
