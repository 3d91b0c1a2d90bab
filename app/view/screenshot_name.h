// Where luz view's F12 writes: DIR/luz_view_<scene>_<YYYYMMDD-HHMMSS-mmm>.png (and .exr beside it),
// DIR from --screenshot-dir (default the current directory). The local time keeps names from two
// runs apart and in order; a name already taken (two shots in one millisecond, a clock set back)
// gets _2, _3... so no shot ever replaces another.
#pragma once

#include <chrono>
#include <filesystem>
#include <string>

namespace luz::view {

std::filesystem::path screenshotPath(const std::filesystem::path& dir, const std::string& sceneStem,
                                     std::chrono::system_clock::time_point when);

// Fails before any work when DIR does not exist or is not a directory (luz::UsageError).
void checkScreenshotDir(const std::filesystem::path& dir);

}  // namespace luz::view
