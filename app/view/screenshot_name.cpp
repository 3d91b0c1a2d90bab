// luz view's screenshot names (see screenshot_name.h).
#include "view/screenshot_name.h"

#include <ctime>

#include "core/error.h"
#include "core/strings.h"

namespace luz::view {

std::filesystem::path screenshotPath(const std::filesystem::path& dir, const std::string& sceneStem,
                                     std::chrono::system_clock::time_point when) {
    const std::time_t seconds = std::chrono::system_clock::to_time_t(when);
    const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(when.time_since_epoch()).count() % 1000;
    std::tm local{};
    localtime_r(&seconds, &local);
    char stamp[32];
    std::strftime(stamp, sizeof(stamp), "%Y%m%d-%H%M%S", &local);
    const std::string base = "luz_view_" + sceneStem + "_" + stamp + strf("-%03d", int(ms));
    std::error_code ec;
    auto taken = [&](const std::filesystem::path& png) {
        return std::filesystem::exists(png, ec) || std::filesystem::exists(std::filesystem::path(png).replace_extension(".exr"), ec);
    };
    std::filesystem::path png = dir / (base + ".png");
    for (int k = 2; taken(png); ++k) png = dir / (base + "_" + std::to_string(k) + ".png");
    return png;
}

void checkScreenshotDir(const std::filesystem::path& dir) {
    std::error_code ec;
    if (!std::filesystem::exists(dir, ec))
        throw UsageError("--screenshot-dir: " + dir.string() + " does not exist (create it, or give another)");
    if (!std::filesystem::is_directory(dir, ec)) throw UsageError("--screenshot-dir: " + dir.string() + " is not a directory");
}

}  // namespace luz::view
