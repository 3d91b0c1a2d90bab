// CPU time of the whole process (every thread: lavapipe's workers and TBB's included). On a machine
// shared with other jobs wall time grows with their load and this much less, so benchmarks report
// it beside the wall time to compare two builds by.
#pragma once

#include <sys/resource.h>

namespace luz {

inline double processCpuSeconds() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

}  // namespace luz
