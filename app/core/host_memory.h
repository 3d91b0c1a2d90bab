// How much more host memory this process may take, for the image-size checks made before any work
// (render/output/image_fit.h). MemAvailable alone is the whole machine's: in a container, a CI runner or
// a shell with `ulimit -v`, the limit that stops luz is a cgroup's or the address space's, and an
// image that passes a MemAvailable check there is killed (or gets std::bad_alloc) halfway through.
#pragma once

#include <cstdint>

namespace luz {

// The least of: /proc/meminfo's MemAvailable; the memory cgroup's limit less its usage (cgroup v2
// memory.max - memory.current, or v1 memory.limit_in_bytes - memory.usage_in_bytes); the
// address-space limit (RLIMIT_AS) less this process's address space (VmSize) and what its worker
// threads will reserve (72 MiB each). 0 when none of them can be read (no check then).
uint64_t availableHostBytes();

}  // namespace luz
