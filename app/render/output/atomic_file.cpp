// Writing an output file through a temporary name and a rename.
#include "render/output/atomic_file.h"

#include <csignal>
#include <cstring>
#include <mutex>
#include <unistd.h>

#include "core/error.h"

namespace luz {
namespace {

// The temporary file being written, so SIGINT/SIGTERM/SIGHUP remove it before the process dies
// (SIGKILL cannot be caught: then a *.tmp-PID file may stay, never a partial file under the name).
char gPending[4096];
volatile std::sig_atomic_t gHasPending = 0;

extern "C" void removePendingAndDie(int sig) {
    if (gHasPending) ::unlink(gPending);
    std::signal(sig, SIG_DFL);
    std::raise(sig);
}

void setPending(const std::filesystem::path& tmp) {
    static std::once_flag installed;
    std::call_once(installed, [] {
        for (int sig : {SIGINT, SIGTERM, SIGHUP}) std::signal(sig, removePendingAndDie);
    });
    gHasPending = 0;
    std::strncpy(gPending, tmp.c_str(), sizeof(gPending) - 1);
    gHasPending = tmp.native().size() < sizeof(gPending);
}

}  // namespace

void writeAtomically(const std::filesystem::path& path, const std::function<void(const std::filesystem::path&)>& write) {
    auto tmp = path;
    tmp += ".tmp-" + std::to_string(::getpid());
    setPending(tmp);
    try {
        write(tmp);
        std::filesystem::rename(tmp, path);
        gHasPending = 0;
    } catch (const std::exception& e) {
        gHasPending = 0;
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

void checkDistinctFiles(const std::vector<NamedFile>& files) {
    std::vector<std::filesystem::path> resolved;
    for (const NamedFile& f : files) {
        std::error_code ec;
        const auto p = std::filesystem::weakly_canonical(f.path, ec);
        resolved.push_back(ec ? std::filesystem::absolute(f.path).lexically_normal() : p);
    }
    for (size_t i = 0; i < files.size(); ++i)
        for (size_t j = i + 1; j < files.size(); ++j)
            if (!files[i].path.empty() && !files[j].path.empty() && resolved[i] == resolved[j])
                throw UsageError(std::string(files[j].what) + " and " + files[i].what + " name the same file, " +
                                 files[j].path.string() + ": nothing written");
}

}  // namespace luz
