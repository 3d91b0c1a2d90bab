// The host memory this process may still take (see host_memory.h).
#include "core/host_memory.h"

#include <sys/resource.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <string>
#include <thread>

namespace luz {
namespace {

// The first number in a file (0 when it is missing or holds "max").
uint64_t readNumber(const char* path) {
    std::ifstream in(path);
    uint64_t value = 0;
    return in >> value ? value : 0;
}

// "Key:   N kB" of a /proc file (meminfo, status), in bytes (0 when absent).
uint64_t procKib(const char* path, const std::string& key) {
    std::ifstream in(path);
    std::string line;
    while (std::getline(in, line))
        if (line.compare(0, key.size(), key) == 0) return std::strtoull(line.c_str() + key.size(), nullptr, 10) * 1024;
    return 0;
}

// limit - used, or 0 (no limit known) when the limit is absent or is the kernel's "unlimited"
// (v1 writes a page-rounded 2^63).
uint64_t headroom(uint64_t limit, uint64_t used) {
    if (limit == 0 || limit >= (uint64_t(1) << 62)) return 0;
    return limit > used ? limit - used : 1;  // 1: at the limit already (no image fits)
}

// Address space the worker threads will reserve but barely touch, which an address-space limit
// counts in full: glibc gives each thread that allocates its own malloc arena, reserving 64 MiB
// (HEAP_MAX_SIZE), and each stack takes 8 MiB; TBB starts a worker per hardware thread. (Measured
// under prlimit --as=256MiB on 2 cores: without this allowance the size named as fitting ran out of
// memory in the PNG encoder.)
uint64_t threadReservations() {
    return uint64_t(std::max(1u, std::thread::hardware_concurrency())) * (uint64_t(72) << 20);
}

}  // namespace

uint64_t availableHostBytes() {
    uint64_t least = 0;
    const auto take = [&](uint64_t bytes) {
        if (bytes > 0) least = least == 0 ? bytes : std::min(least, bytes);
    };
    take(procKib("/proc/meminfo", "MemAvailable:"));
    take(headroom(readNumber("/sys/fs/cgroup/memory.max"), readNumber("/sys/fs/cgroup/memory.current")));
    take(headroom(readNumber("/sys/fs/cgroup/memory/memory.limit_in_bytes"),
                  readNumber("/sys/fs/cgroup/memory/memory.usage_in_bytes")));
    rlimit as{};
    if (getrlimit(RLIMIT_AS, &as) == 0 && as.rlim_cur != RLIM_INFINITY)
        take(headroom(uint64_t(as.rlim_cur), procKib("/proc/self/status", "VmSize:") + threadReservations()));
    return least;
}

}  // namespace luz
