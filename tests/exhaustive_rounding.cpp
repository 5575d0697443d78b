// Every one of the 2^32 float bit patterns through the encoders' channel rounding (encode.hpp's unorm_code and
// snorm8_code, which round without a libm lround call) against the rule written with lround: the same code
// for every non-NaN float, and a NaN maps to a defined code. About 25 s of CPU at -O2, split over two threads,
// so tools/test.sh runs it once, built with optimisation, outside the CTest suites.
#include "rounding_reference.hpp"
#include "support.hpp"

#include <tspace/encode.hpp>

#include <atomic>
#include <thread>

TEST_CASE("channel rounding equals lround's for all 2^32 floats, NaN gives code 0 (UNORM) and -127 (SNORM)") {
    std::atomic<unsigned long long> floats{0}, mismatches{0}, nan_wrong{0};
    const auto range = [&](std::uint64_t begin, std::uint64_t end) {
        unsigned long long n = 0, bad = 0, nan_bad = 0;
        for (std::uint64_t b = begin; b < end; ++b) {
            const std::uint32_t bits = std::uint32_t(b);
            float x;
            std::memcpy(&x, &bits, sizeof x);
            const int u8 = tspace::detail::unorm_code<255>(x), u16 = tspace::detail::unorm_code<65535>(x);
            const int s8 = tspace::detail::snorm8_code(x);
            if (x != x) {
                nan_bad += u8 != 0 || u16 != 0 || s8 != -127;
                continue;
            }
            ++n;
            bad += u8 != test::unorm_code_lround<255>(x) || u16 != test::unorm_code_lround<65535>(x) || s8 != test::snorm8_code_lround(x);
        }
        floats += n;
        mismatches += bad;
        nan_wrong += nan_bad;
    };
    std::thread upper(range, std::uint64_t(1) << 31, std::uint64_t(1) << 32);  // the negative floats
    range(0, std::uint64_t(1) << 31);
    upper.join();
    CHECK(floats.load() == (1ull << 32) - 2 * ((1ull << 23) - 1));  // all but the 2 x (2^23 - 1) NaN patterns
    CHECK(mismatches.load() == 0);
    CHECK(nan_wrong.load() == 0);
}
