// tspace: output files: the format a name asks for, and files written whole. Every writer (write_gltf, the
// CLI, the example) goes through write_whole: a temporary file beside the target, renamed into place only
// when everything succeeded, so a failure leaves no file and a reader never sees half of one (rename within
// a folder replaces the target in one step, POSIX rename()).
#pragma once

#include <atomic>
#include <cctype>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>

namespace tspace {

// Whether path ends in suffix (".glb"), letters compared without case: the name says the format, and
// OUT.GLB is a glTF binary as out.glb is.
inline bool has_extension(const std::string& path, const char* suffix) {
    const std::size_t n = std::strlen(suffix);
    if (path.size() < n) return false;
    for (std::size_t i = 0; i < n; ++i)
        if (std::tolower(static_cast<unsigned char>(path[path.size() - n + i])) != std::tolower(static_cast<unsigned char>(suffix[i])))
            return false;
    return true;
}

// A temporary name beside `path`, unique to this call ("OUT.glb.tmp-<random>-<n>"): with one fixed name two
// runs writing the same target at once would share the temporary, and one could rename the other's
// half-written file into place; and a user's own OUT.glb.tmp is never overwritten or removed.
inline std::string temp_path_beside(const std::string& path) {
    static std::atomic<unsigned> calls{0};
    std::random_device entropy;
    char suffix[48];
    std::snprintf(suffix, sizeof suffix, ".tmp-%08x%08x-%u", unsigned(entropy()), unsigned(entropy()), calls++);
    return path + suffix;
}

// Writes `path` whole: write(tmp) creates and fills a temporary beside it (temp_path_beside) and returns
// whether it succeeded; then the temporary is renamed over `path`. On any failure the temporary is removed
// and `path` is as it was. Returns false on failure (the caller names it: write may have said why).
template <class Write>
bool write_whole(const std::string& path, Write&& write) {
    const std::string tmp = temp_path_beside(path);
    if (write(tmp) && std::rename(tmp.c_str(), path.c_str()) == 0) return true;
    std::remove(tmp.c_str());
    return false;
}

}  // namespace tspace
