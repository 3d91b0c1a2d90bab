// Writing an output file safely: into a temporary name beside it, renamed over the target only
// when the whole write succeeded (CONVENTIONS.md: a failed run leaves no partial output).
#pragma once

#include <filesystem>
#include <functional>
#include <vector>

namespace luz {

// Calls write(tmpPath); on success renames tmpPath to path, on any failure removes tmpPath and
// throws luz::Error naming `path`.
void writeAtomically(const std::filesystem::path& path, const std::function<void(const std::filesystem::path&)>& write);

// Throws luz::Error before any work starts if `path`'s directory is missing or not writable.
void checkWritableDestination(const std::filesystem::path& path);

// Throws luz::UsageError before any work when two of `files` (what each is, its path) are the same
// file: `--stats a.exr -o a.exr` wrote the stats over the image, and `--stats scene.gltf` would
// write them over the scene. Compared after resolving `.`, `..` and symbolic links.
struct NamedFile {
    const char* what;  // "-o", "the PNG beside -o", "--stats", "the scene" ...
    std::filesystem::path path;
};
void checkDistinctFiles(const std::vector<NamedFile>& files);

}  // namespace luz
