// Writing an output file through a temporary name and a rename.
#include "render/atomic_file.h"

#include <unistd.h>

#include "core/error.h"

namespace luz {

void writeAtomically(const std::filesystem::path& path, const std::function<void(const std::filesystem::path&)>& write) {
    auto tmp = path;
    tmp += ".tmp-" + std::to_string(::getpid());
    try {
        write(tmp);
        std::filesystem::rename(tmp, path);
    } catch (const std::exception& e) {
        std::error_code ignored;
        std::filesystem::remove(tmp, ignored);
        throw Error(path.string() + ": cannot write: " + e.what());
    }
}

void checkWritableDestination(const std::filesystem::path& path) {
    const auto dir = path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
    std::error_code ec;
    if (!std::filesystem::is_directory(dir, ec))
        throw Error(path.string() + ": output directory " + dir.string() + " does not exist");
    if (::access(dir.c_str(), W_OK) != 0)
        throw Error(path.string() + ": output directory " + dir.string() + " is not writable");
    if (std::filesystem::is_directory(path, ec)) throw Error(path.string() + ": is a directory");
}

}  // namespace luz
