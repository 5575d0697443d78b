// Encode and decode throughput per normal-map format (texels per second over 1M hemisphere normals), each
// beside its error against the exact normal (mean and max degrees on the same samples): one table.
//   build-bench/bench/tspace_bench_encode --benchmark_counters_tabular=true
#include <tspace/encode.hpp>

#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

namespace {

const std::vector<glm::vec3>& samples() {
    static const std::vector<glm::vec3> s = [] {
        std::vector<glm::vec3> v;
        const int n = 1 << 20;
        const double golden = 3.14159265358979323846 * (3.0 - std::sqrt(5.0));
        for (int i = 0; i < n; ++i) {
            const double z = 1.0 - (i + 0.5) / n, r = std::sqrt(1 - z * z), a = golden * i;
            v.push_back(glm::vec3(float(r * std::cos(a)), float(r * std::sin(a)), float(z)));
        }
        return v;
    }();
    return s;
}

template <class Code, class Enc, class Dec>
void BM_format(benchmark::State& state, Enc enc, Dec dec, bool decode) {
    const std::vector<glm::vec3>& s = samples();
    std::vector<Code> codes(s.size());
    for (std::size_t i = 0; i < s.size(); ++i) codes[i] = enc(s[i]);
    double sum = 0, worst = 0;
    for (std::size_t i = 0; i < s.size(); ++i) {
        const glm::dvec3 a(dec(codes[i])), b(s[i]);
        const double e = std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b)) * 180.0 / 3.14159265358979323846;
        sum += e;
        worst = std::max(worst, e);
    }
    std::vector<glm::vec3> normals(s.size());
    for (auto _ : state) {
        if (decode)
            for (std::size_t i = 0; i < s.size(); ++i) normals[i] = dec(codes[i]);
        else
            for (std::size_t i = 0; i < s.size(); ++i) codes[i] = enc(s[i]);
        benchmark::DoNotOptimize(codes.data());
        benchmark::DoNotOptimize(normals.data());
        benchmark::ClobberMemory();
    }
    state.counters["texels_per_s"] = benchmark::Counter(double(s.size()), benchmark::Counter::kIsIterationInvariantRate);
    state.counters["mean_deg"] = sum / double(s.size());
    state.counters["max_deg"] = worst;
}

using namespace tspace;
#define FORMAT(name, Code, enc, dec)                                                                     \
    void BM_##name(benchmark::State& state, bool decode) {                                               \
        BM_format<Code>(state, [](glm::vec3 n) { return enc; }, [](Code c) { return dec; }, decode);     \
    }                                                                                                    \
    BENCHMARK_CAPTURE(BM_##name, encode, false);                                                         \
    BENCHMARK_CAPTURE(BM_##name, decode, true);

FORMAT(unorm8, RGB8, encode_rgb8(n), decode_rgb8(c))
FORMAT(snorm8, SNORM8, encode_snorm8(n), decode_snorm8(c))
FORMAT(unorm16, RGB16, encode_rgb16(n), decode_rgb16(c))
FORMAT(rg8, RG8, encode_rg8(n), decode_rg8(c))
FORMAT(rg16, RG16, encode_rg16(n), decode_rg16(c))
FORMAT(oct8, RG8, encode_oct8(n), decode_oct8(c))
FORMAT(oct8_best, RG8, encode_oct8(n, true), decode_oct8(c))
FORMAT(oct16, RG16, encode_oct16(n), decode_oct16(c))
FORMAT(oct16_best, RG16, encode_oct16(n, true), decode_oct16(c))

}  // namespace

BENCHMARK_MAIN();
