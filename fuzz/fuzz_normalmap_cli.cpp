// libFuzzer target: bytes -> IN.png for `tspace normalmap`, run in-process: check (as rgb and as rg), convert
// (to oct, and in the same format with the green flipped) and from-height. Invariants: every run exits 0 or 1
// (the arguments are valid, so 2 would be a usage error from nowhere); a failure's message names IN and leaves
// no output file or temporary; a written map reads back as an RGB PNG of IN's size and bit depth, a
// same-format flip of a map of three or more channels is IN's codes with green = max - g, and every written
// map is the same bytes when the run is repeated with the heap filled otherwise (no memory nobody wrote
// reaches it).
//
// In the fuzz build stb_image's decoders are compiled into the target (stb_implementation.cpp), so ASan and
// UBSan see inside them, and every allocation stb makes is filled with tspace_stb_fill. The replay links
// Debian's libstb, where glibc's M_PERTURB fills the heap instead (under ASan it has no effect, and both runs
// see ASan's own fill). load_png hands stb PNG only (cli/normalmap.cpp says why).
#include "../cli/normalmap.hpp"

#include <stb_image.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <fcntl.h>
#include <malloc.h>
#include <unistd.h>
#include <vector>

// Defined where stb is compiled into the target (stb_implementation.cpp); absent in the replay.
extern unsigned char tspace_stb_fill __attribute__((weak));

namespace {
// The heap's fill for what is allocated next: stb's own allocations where stb is compiled in, glibc's
// M_PERTURB otherwise (an allocation starts as the complement of its argument).
void fill_heap(unsigned char byte) {
    if (&tspace_stb_fill)
        tspace_stb_fill = byte;
    else
        mallopt(M_PERTURB, byte ^ 0xff);
}

// An invariant broken: which one, then abort (libFuzzer's finding).
[[noreturn]] void broken(int line, const char* what) {
    std::fprintf(stderr, "fuzz_normalmap_cli.cpp:%d: invariant broken: %s\n", line, what);
    std::abort();
}
#define check(ok) ((ok) ? void() : broken(__LINE__, #ok))

struct Codes {
    int w = 0, h = 0, channels = 0;
    bool sixteen = false;
    std::vector<std::uint32_t> v;  // w x h x channels samples
};

// A PNG's samples as stored (stb, channels as in the file).
bool decode(const std::uint8_t* bytes, std::size_t size, Codes& c) {
    c.sixteen = stbi_is_16_bit_from_memory(bytes, int(size)) != 0;
    const auto take = [&](auto* samples) {
        std::unique_ptr<std::remove_pointer_t<decltype(samples)>, void (*)(void*)> owned(samples, stbi_image_free);
        if (!samples) return false;
        c.v.assign(samples, samples + std::size_t(c.w) * std::size_t(c.h) * std::size_t(c.channels));
        return true;
    };
    return c.sixteen ? take(stbi_load_16_from_memory(bytes, int(size), &c.w, &c.h, &c.channels, 0))
                     : take(stbi_load_from_memory(bytes, int(size), &c.w, &c.h, &c.channels, 0));
}

std::vector<char> read_bytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::vector<char>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

bool decode_file(const std::string& path, Codes& c) {
    const std::vector<char> bytes = read_bytes(path);
    return !bytes.empty() && decode(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size(), c);
}

std::size_t entries(const std::filesystem::path& dir) {
    std::size_t n = 0;
    for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++n;
    return n;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    // Inputs that declare more than 2^16 texels are left out: stb allocates the declared size before it finds
    // the data short (libFuzzer's 2 GB allocation limit would call a large one a finding), and a large map
    // makes each of the five runs slow while exercising no other code. The CLI's own limit (16384 x 16384) is
    // test_normalmap_cli's.
    if (size >= 24 && std::memcmp(data + 12, "IHDR", 4) == 0) {
        const auto be32 = [&](std::size_t at) {
            return std::uint32_t(data[at]) << 24 | std::uint32_t(data[at + 1]) << 16 | std::uint32_t(data[at + 2]) << 8 | data[at + 3];
        };
        if (std::uint64_t(be32(16)) * be32(20) > (std::uint64_t(1) << 16)) return 0;
    }
    static const std::filesystem::path dir = [] {
        const std::filesystem::path d = std::filesystem::temp_directory_path() / ("tspace_fuzz_normalmap_" + std::to_string(getpid()));
        std::filesystem::create_directories(d);
        return d;
    }();
    // Registered after dir is made, so it runs before dir's destructor.
    static const bool removed_at_exit = std::atexit([] { std::filesystem::remove_all(dir); }) == 0;
    (void)removed_at_exit;
    static const int null_output = open("/dev/null", O_WRONLY);  // for check's reports
    const std::string in = (dir / "in.png").string(), out = (dir / "out.png").string();
    {
        std::FILE* f = std::fopen(in.c_str(), "wb");
        if (!f) return 0;
        std::fwrite(data, 1, size, f);
        std::fclose(f);
    }
    // IN as stb decodes it, once the CLI has taken it (its checks come first: decoded here beforehand, a chunk
    // declaring 1.3 GB made stb allocate 2 GB, libFuzzer's limit).
    Codes input;
    int readable = -1;  // not decoded yet
    const std::vector<std::vector<std::string>> runs = {
        {"check", in},
        {"check", in, "--from", "rg"},
        {"convert", in, out, "--to", "oct"},
        {"convert", in, out, "--flip-green"},
        {"from-height", in, out},
    };
    for (const std::vector<std::string>& run : runs) {
        std::vector<std::string> words = {"tspace", "normalmap"};
        words.insert(words.end(), run.begin(), run.end());
        const auto invoke = [&](std::string& error) {
            std::vector<char*> argv;
            for (std::string& w : words) argv.push_back(w.data());
            std::fflush(stdout);
            const int saved_stdout = dup(1);
            dup2(null_output, 1);
            const int code = run_normalmap(int(argv.size()), argv.data(), &error);
            std::fflush(stdout);
            dup2(saved_stdout, 1);
            close(saved_stdout);
            return code;
        };
        std::string error;
        fill_heap(0x00);
        const int code = invoke(error);
        const bool writes = run[0] != "check";
        check(code == 0 || code == 1);
        if (code == 1) {
            check(error.rfind(in + ":", 0) == 0 && error.find('\n') == std::string::npos);
            check(entries(dir) == 1);  // IN alone: no output, no temporary
            continue;
        }
        if (readable < 0) readable = decode(data, size, input);
        check(readable == 1);  // the CLI read a map stb here could not
        if (!writes) continue;
        Codes written;
        check(decode_file(out, written));
        check(written.w == input.w && written.h == input.h && written.channels == 3 && written.sixteen == input.sixteen);
        if (run[0] == "convert" && run.back() == "--flip-green" && input.channels >= 3) {
            const std::uint32_t max = input.sixteen ? 65535 : 255;
            for (std::size_t t = 0; t < std::size_t(input.w) * std::size_t(input.h); ++t)
                for (std::size_t c = 0; c < 3; ++c) {
                    const std::uint32_t want = input.v[t * std::size_t(input.channels) + c];
                    check(written.v[3 * t + c] == (c == 1 ? max - want : want));
                }
        }
        const std::vector<char> bytes = read_bytes(out);
        std::filesystem::remove(out);
        std::string again_error;
        fill_heap(0xff);  // each run sets its own fill first
        check(invoke(again_error) == 0);
        check(read_bytes(out) == bytes);  // the same map whatever the heap held
        std::filesystem::remove(out);
    }
    return 0;
}
