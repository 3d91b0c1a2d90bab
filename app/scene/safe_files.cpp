// Folder-confined, size-capped file access: realpath-style resolution, regular files only.
#include "scene/safe_files.h"

#include <cctype>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "core/error.h"
#include "core/strings.h"

namespace luz {
namespace fs = std::filesystem;

namespace {

struct Fd {
    int fd = -1;
    ~Fd() {
        if (fd >= 0) ::close(fd);
    }
};

bool isInside(const fs::path& path, const fs::path& root) {
    auto p = path.begin();
    for (auto r = root.begin(); r != root.end(); ++r, ++p) {
        if (r->empty()) continue;  // a trailing separator
        if (p == path.end() || *p != *r) return false;
    }
    for (; p != path.end(); ++p)
        if (!p->empty()) return true;
    return false;  // the folder itself is not a file inside it
}

int hexValue(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

bool hasScheme(const std::string& uri) {
    size_t i = 0;
    if (uri.empty() || !std::isalpha(static_cast<unsigned char>(uri[0]))) return false;
    while (i < uri.size() && (std::isalnum(static_cast<unsigned char>(uri[i])) || uri[i] == '+' ||
                              uri[i] == '-' || uri[i] == '.'))
        ++i;
    return i < uri.size() && uri[i] == ':';
}

}  // namespace

std::vector<unsigned char> readFileCapped(const fs::path& file, uint64_t maxBytes) {
    Fd f;
    f.fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK | O_NOCTTY);
    if (f.fd < 0) throw Error(strf("cannot open: %s", std::strerror(errno)));
    struct stat st {};
    if (::fstat(f.fd, &st) != 0) throw Error(strf("cannot stat: %s", std::strerror(errno)));
    if (!S_ISREG(st.st_mode)) throw Error("not a regular file");
    const uint64_t size = uint64_t(st.st_size);
    if (size > maxBytes)
        throw Error(strf("file is %llu bytes, over the limit of %llu", (unsigned long long)size,
                         (unsigned long long)maxBytes));
    std::vector<unsigned char> data(size_t(size) + 1);  // one spare byte detects a growing file
    size_t done = 0;
    while (done < data.size()) {
        const ssize_t n = ::read(f.fd, data.data() + done, data.size() - done);
        if (n < 0) {
            if (errno == EINTR) continue;
            throw Error(strf("read error: %s", std::strerror(errno)));
        }
        if (n == 0) break;
        done += size_t(n);
    }
    if (done > size) throw Error("file changed size while being read");
    data.resize(done);
    return data;
}

std::string percentDecode(const std::string& uri) {
    std::string out;
    out.reserve(uri.size());
    for (size_t i = 0; i < uri.size(); ++i) {
        if (uri[i] == '%' && i + 2 < uri.size() && hexValue(uri[i + 1]) >= 0 && hexValue(uri[i + 2]) >= 0) {
            out += char(hexValue(uri[i + 1]) * 16 + hexValue(uri[i + 2]));
            i += 2;
        } else {
            out += uri[i];
        }
    }
    return out;
}

ConfinedFolder::ConfinedFolder(const fs::path& folder, uint64_t maxFileBytes) : maxFileBytes_(maxFileBytes) {
    std::error_code ec;
    root_ = fs::canonical(folder.empty() ? fs::path(".") : folder, ec);
    if (ec) throw Error(strf("cannot resolve the scene folder: %s", ec.message().c_str()));
}

std::optional<fs::path> ConfinedFolder::locate(const fs::path& path, std::string* why) const {
    auto fail = [&](const std::string& reason) -> std::optional<fs::path> {
        if (why) *why = reason;
        return std::nullopt;
    };
    if (path.native().find('\0') != std::string::npos) return fail("contains a NUL character");
    std::error_code ec;
    const fs::path absolute = path.is_absolute() ? path : fs::absolute(path, ec);
    if (ec) return fail("cannot be resolved: " + ec.message());
    const fs::path canonical = fs::weakly_canonical(absolute, ec);
    if (ec) return fail("cannot be resolved: " + ec.message());
    if (!isInside(canonical, root_)) return fail("resolves outside the scene folder");
    struct stat st {};
    if (::stat(canonical.c_str(), &st) != 0)
        return fail(errno == ENOENT ? std::string("not found") : strf("cannot stat: %s", std::strerror(errno)));
    if (!S_ISREG(st.st_mode)) return fail("is not a regular file");
    if (uint64_t(st.st_size) > maxFileBytes_)
        return fail(strf("is %llu bytes, over the limit of %llu", (unsigned long long)st.st_size,
                         (unsigned long long)maxFileBytes_));
    return canonical;
}

std::optional<fs::path> ConfinedFolder::locateUri(const std::string& decodedUri, std::string* why) const {
    auto fail = [&](const std::string& reason) -> std::optional<fs::path> {
        if (why) *why = reason;
        return std::nullopt;
    };
    if (decodedUri.empty()) return fail("is empty");
    if (decodedUri[0] == '/' || decodedUri[0] == '\\')
        return fail("is an absolute path, outside the scene folder");
    if (hasScheme(decodedUri)) return fail("has a URI scheme luz does not load (only relative paths and data:)");
    return locate(root_ / decodedUri, why);
}

std::vector<unsigned char> ConfinedFolder::read(const fs::path& path) const {
    std::string why;
    const auto where = locate(path, &why);
    if (!where) throw Error(why);
    return readFileCapped(*where, maxFileBytes_);
}

}  // namespace luz
