// Folder-confined, size-capped file access for scene loading: a URI only ever names a regular file
// inside the scene's own folder (after resolving "..", symlinks and percent-escapes).
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace luz {

// Reads a whole regular file of at most maxBytes. Throws luz::Error("<what is wrong>") (no path
// prefix: the caller names the scene file).
std::vector<unsigned char> readFileCapped(const std::filesystem::path& file, uint64_t maxBytes);

// Decodes %XX escapes (as glTF URIs use them); a malformed escape is kept as written.
std::string percentDecode(const std::string& uri);

class ConfinedFolder {
public:
    // folder must exist; it is resolved with realpath once here.
    ConfinedFolder(const std::filesystem::path& folder, uint64_t maxFileBytes);

    const std::filesystem::path& root() const { return root_; }
    uint64_t maxFileBytes() const { return maxFileBytes_; }

    // The canonical path of `path` (absolute, or relative to the current directory) if it names a
    // regular file inside the folder no larger than the cap; else nullopt and *why says why.
    std::optional<std::filesystem::path> locate(const std::filesystem::path& path, std::string* why) const;

    // Resolves a glTF URI (already percent-decoded) relative to the folder, with the same rules.
    // Absolute paths and URIs with a scheme ("http:", "file:") are refused.
    std::optional<std::filesystem::path> locateUri(const std::string& decodedUri, std::string* why) const;

    // locate() then read; throws luz::Error("<why>").
    std::vector<unsigned char> read(const std::filesystem::path& path) const;

private:
    std::filesystem::path root_;
    uint64_t maxFileBytes_;
};

}  // namespace luz
