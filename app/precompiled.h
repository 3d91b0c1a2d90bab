// The headers nearly every luz_core source parses, precompiled once per build tree
// (target_precompile_headers in app/CMakeLists.txt; LUZ_PCH=OFF builds without). Parsing the
// standard library, GLM and TBB was 60-90 % of each source's compile time (gcc -ftime-report,
// 2026-12-24), and the two builds of `setup.sh --test` are most of CI's time.
//
// Only headers that do not change: nothing of luz's own, so editing a luz header never rebuilds
// the precompiled one. Every source still includes what it uses (a build with LUZ_PCH=OFF checks).
#pragma once

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <memory>
#include <numbers>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <glm/glm.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <vulkan/vulkan.h>
