// tspace: output files: the format a name asks for, and files written whole. Every writer (write_gltf, the
// CLI, the example) goes through write_whole: a temporary file beside the target, renamed into place only
// when everything succeeded, so a failure leaves no file and a reader never sees half of one (rename within
// a folder replaces the target in one step, POSIX rename()); a pipe or device is given the whole output after.
#pragma once

#include <atomic>
#include <cassert>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>

namespace tspace {

// The text form of one frame, "x y z w\n", each number as printf's "%.9g" writes it (9 significant digits: a
// float read back is the same float): the CLI's `tangents` lines. std::to_chars with the general format and a
// precision is specified as printf's conversion with them, needs no locale and takes under half of snprintf's
// time (tspace_bench_obj: 0.56 against 1.24 s for a 1M-triangle mesh's 3M lines). Writes at most
// kTangentLineChars characters at p and returns their end.
constexpr std::size_t kTangentLineChars = 4 * 16;  // "-1.23456789e-38" and a separator, four times
inline char* append_tangent_line(char* p, float x, float y, float z, float w) {
    const float v[4] = {x, y, z, w};
    for (int k = 0; k < 4; ++k) {
        const std::to_chars_result r = std::to_chars(p, p + 15, v[k], std::chars_format::general, 9);
        assert(r.ec == std::errc());  // (any float fits: at most 15 characters)
        p = r.ptr;
        *p++ = k == 3 ? '\n' : ' ';
    }
    return p;
}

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

// A file written through stdio with every write and the close checked, keeping the first failure's reason
// (strerror's text: "No space left on device", "File too large"). A full disk or a file-size limit shows only
// there: stdio buffers, and a write that finds no room fails in a later fwrite or in fclose. (tinygltf and stb
// check none of theirs, so they write through one of these: a short file passed for a written one.)
class CheckedFile {
public:
    CheckedFile(const std::string& path, const char* mode) : file_(std::fopen(path.c_str(), mode)) {
        if (!file_) fail();
    }
    CheckedFile(const CheckedFile&) = delete;
    CheckedFile& operator=(const CheckedFile&) = delete;
    ~CheckedFile() {
        if (file_) std::fclose(file_);
    }
    bool is_open() const { return file_ != nullptr; }
    // false once any write has failed (later ones are not tried)
    bool write(const void* data, std::size_t n) {
        if (file_ && error_.empty() && n && std::fwrite(data, 1, n, file_) != n) fail();
        return file_ && error_.empty();
    }
    // Closes the file: true when it opened and every write and the close succeeded.
    bool close() {
        if (!file_) return false;
        const int closed = std::fclose(file_);
        file_ = nullptr;
        if (closed != 0 && error_.empty()) fail();
        return error_.empty();
    }
    const std::string& error() const { return error_; }  // empty, or why the open, a write or the close failed
    // write() as a C library's write callback takes it (stb's stbi_write_func): `file` is the CheckedFile.
    static void write_callback(void* file, void* data, int n) { static_cast<CheckedFile*>(file)->write(data, std::size_t(n)); }

private:
    void fail() { error_ = std::strerror(errno ? errno : EIO); }
    std::FILE* file_;
    std::string error_;
};

namespace detail {
// Copies the file `from` into `to`, opened for writing as it is (truncated; a FIFO's reader gets the bytes),
// whole: "" when it did, else why not.
inline std::string copy_file_into(const std::string& from, const std::string& to) {
    std::FILE* in = std::fopen(from.c_str(), "rb");
    if (!in) return std::strerror(errno);
    CheckedFile out(to, "wb");
    char buffer[1 << 16];
    for (std::size_t n; out.is_open() && (n = std::fread(buffer, 1, sizeof buffer, in)) > 0;)
        if (!out.write(buffer, n)) break;
    const bool read_ok = !std::ferror(in);
    std::fclose(in);
    if (!out.close()) return out.error();
    return read_ok ? std::string() : std::string("reading the temporary failed");
}
}  // namespace detail

// Writes `path` whole: write(tmp) creates and fills a temporary (temp_path_beside) and returns whether it
// succeeded; then the temporary takes the target's place. On any failure the temporary is removed and `path`
// is as it was. Returns false on failure: write may have said why; a failure after it (the rename, or the copy
// below) is described in *why where given.
// Where `path` is a symbolic link to a file, the file it names is replaced and the link kept (a pipeline's
// linked output stays linked). Where it is no regular file at all (a FIFO, /dev/stdout, a shell's >(...)
// descriptor), renaming would replace the device or pipe with a file, so the temporary is written in the
// system's temporary folder and then copied into `path`: its reader still gets all of the output or none.
template <class Write>
bool write_whole(const std::string& path, Write&& write, std::string* why = nullptr) {
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::file_status target_status = fs::status(path, ec);  // (follows links)
    std::string target = path;
    // (A folder in the way is no stream: its rename fails, as it should.)
    bool through = fs::exists(target_status) && !fs::is_regular_file(target_status) && !fs::is_directory(target_status);
    if (fs::is_regular_file(target_status) && fs::is_symlink(fs::symlink_status(path, ec))) {
        const fs::path file = fs::canonical(path, ec);
        // /dev/stdout redirected to a file resolves to it through /proc: that file is the shell's descriptor,
        // opened already, so it is written through, not replaced.
        if (!ec) target = file.string();
        through = !ec && target.rfind("/proc/", 0) == 0;
    }
    if (through) {
        const fs::path folder = fs::temp_directory_path(ec);
        const std::string tmp = temp_path_beside((folder / fs::path(path).filename()).string());
        bool ok = write(tmp);
        if (ok) {
            const std::string copy_error = detail::copy_file_into(tmp, path);
            ok = copy_error.empty();
            if (!ok && why) *why = copy_error;
        }
        std::remove(tmp.c_str());
        return ok;
    }
    const std::string tmp = temp_path_beside(target);
    if (!write(tmp)) {
        std::remove(tmp.c_str());
        return false;
    }
    if (std::rename(tmp.c_str(), target.c_str()) == 0) return true;
    if (why) *why = std::strerror(errno);
    std::remove(tmp.c_str());
    return false;
}

// What write_file_whole did: ok, or the stage that failed and why (strerror's text, or "encoding failed" where
// fill produced no bytes).
struct FileWriteResult {
    enum class Failed { nothing, open, write, replace } failed = Failed::nothing;
    std::string reason;
    bool ok() const { return failed == Failed::nothing; }
    // "PATH: write failed (reason)" where the bytes could not be written, "PATH: cannot write (reason)" where
    // the file could not be made or put in place.
    std::string message(const std::string& path) const {
        return path + (failed == Failed::write ? ": write failed (" : ": cannot write (") + reason + ")";
    }
};

// write_whole with the temporary opened as a CheckedFile (exclusively: "wbx") and filled by fill(file), which
// returns false where it could not produce the bytes; every writer of the CLI, glTF and the example goes
// through this, so a full disk fails each of them the same way.
template <class Fill>
FileWriteResult write_file_whole(const std::string& path, Fill&& fill) {
    FileWriteResult r;
    std::string why;
    const bool ok = write_whole(path, [&](const std::string& tmp) {
        CheckedFile file(tmp, "wbx");
        if (!file.is_open()) {
            r = {FileWriteResult::Failed::open, file.error()};
            return false;
        }
        const bool filled = fill(file);
        if (file.close() && filled) return true;
        r = {FileWriteResult::Failed::write, file.error().empty() ? std::string("encoding failed") : file.error()};
        return false;
    }, &why);
    if (!ok && r.ok()) r = {FileWriteResult::Failed::replace, why};  // the rename, or the copy into a stream
    return r;
}

}  // namespace tspace
