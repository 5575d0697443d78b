// Speed of the tangent methods on a 1M-triangle indexed mesh (a 1000 x 500 torus grid, 501,501 vertices),
// one thread, each beside a memcpy of its own input and output bytes measured in the same run (vertex_io for the
// per-vertex methods, corner_io for mikktspace's per-corner frames).
//   cmake -S . -B build-bench -DCMAKE_BUILD_TYPE=Release -DTSPACE_BUILD_BENCH=ON && cmake --build build-bench
//   build-bench/bench/tspace_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
// Counters: ns_per_tri (time / triangles) and x_memcpy (time / memcpy time of this run's same bytes: BM_memcpy's
// when the filter kept it, else ten copies timed on first use), so every ratio comes from one process.
// x_memcpy_paired: the method's time over the memcpy's with the two run in turn, call by call, after the
// timed loop; on a shared VM memcpy alone drifts (2.1-4.2 ns/tri within an hour on one), and a paired ratio
// sees both under the same conditions (each after the other has evicted its data: the colder figure).
#define DOCTEST_CONFIG_DISABLE
#include "../tests/heap_counting.hpp"  // scratch accounting: the peak heap during one call with a fresh
                                       // workspace is the scratch a method needs (outputs are allocated before)
#include "../tests/support.hpp"

#include <benchmark/benchmark.h>

#include <chrono>
#include <map>
#include <cstdlib>
#include <cstring>

namespace {

const test::Mesh& mesh() {
    static const test::Mesh m = test::torus(1000, 500, 0.0);
    return m;
}

// The same torus scaled by 2^120: no float prescale can bring it into range, so fast's every triangle takes
// the double path. The difference to fast_area is the cost of the safety net when it is needed everywhere.
const test::Mesh& huge_mesh() {
    static const test::Mesh m = [] {
        test::Mesh h = mesh();
        for (glm::vec3& p : h.positions) p *= std::ldexp(1.0f, 120);
        return h;
    }();
    return m;
}

// The torus with its UVs run back (u -> -u) where x < 0, as a symmetric character's mirrored half: w = -1 on
// half the triangles and two seams of split vertices. The difference to fast_area is the cost of mirroring.
const test::Mesh& mirrored_mesh() {
    static const test::Mesh m = test::mirrored_where_x_negative(mesh());
    return m;
}

// The torus with a bit-equal copy of vertex 0 appended and used by one corner: mikktspace's weld then merges a
// vertex, so it keeps a welded id per corner instead of reading the indices as those ids (its scratch maximum).
const test::Mesh& duplicated_vertex_mesh() {
    static const test::Mesh m = test::with_first_corner_duplicated(mesh());
    return m;
}

// Bytes a tangent generator must at least read and write: positions, normals, UVs and indices in; a vec4
// tangent per vertex and the rewritten index buffer out.
std::size_t vertex_io_bytes() {
    const test::Mesh& m = mesh();
    return m.positions.size() * (12 + 12 + 8 + 16) + m.indices.size() * 4 * 2;
}

// MikkTSpace's own input and output bytes (issue 3 measures it against them): the same inputs, and a vec4 frame
// per corner out, the reference's output form; 76 MB against vertex_io_bytes' 48 MB on the torus.
std::size_t corner_io_bytes() {
    const test::Mesh& m = mesh();
    return m.positions.size() * (12 + 12 + 8) + m.indices.size() * (4 + 16);
}

std::size_t triangles() { return mesh().indices.size() / 3; }

void copy_io_bytes(std::vector<char>& dst, const std::vector<char>& src) {
    std::memcpy(dst.data(), src.data(), src.size());
    benchmark::DoNotOptimize(dst.data());
    benchmark::ClobberMemory();
}

// The memcpy's ns per triangle in this process, per byte count: BM_memcpy/vertex_io's or /corner_io's mean when
// it ran, else (a filter left it out) the mean of ten copies measured on first use. x_memcpy divides by it.
std::map<std::size_t, double> g_memcpy_ns_per_tri;

double memcpy_ns_per_tri(std::size_t bytes) {
    double& ns = g_memcpy_ns_per_tri[bytes];
    if (ns == 0) {
        std::vector<char> src(bytes, 1), dst(bytes);
        copy_io_bytes(dst, src);  // first touch of dst outside the timing
        const auto start = std::chrono::steady_clock::now();
        for (int i = 0; i < 10; ++i) copy_io_bytes(dst, src);
        const std::chrono::duration<double, std::nano> elapsed = std::chrono::steady_clock::now() - start;
        ns = elapsed.count() / 10 / double(triangles());
    }
    return ns;
}

// ns per triangle of the loop just run (wall clock: the two-thread benchmark's figure), set as ns_per_tri.
double set_ns_per_tri(benchmark::State& state, std::chrono::steady_clock::time_point start, std::size_t tris = triangles()) {
    const std::chrono::duration<double, std::nano> elapsed = std::chrono::steady_clock::now() - start;
    const double ns_per_tri = elapsed.count() / double(state.iterations()) / double(tris);
    state.counters["ns_per_tri"] = ns_per_tri;
    return ns_per_tri;
}

// ns_per_tri, and x_memcpy beside it: over a memcpy of `bytes`.
void set_time_counters(benchmark::State& state, std::chrono::steady_clock::time_point start,
                       std::size_t bytes = vertex_io_bytes()) {
    state.counters["x_memcpy"] = set_ns_per_tri(state, start) / memcpy_ns_per_tri(bytes);
}

// x_memcpy_paired: `pairs` rounds of one memcpy of `bytes` and one call, each timed; the ratio of the sums.
template <class Call>
void set_paired_ratio(benchmark::State& state, Call&& call, std::size_t bytes = vertex_io_bytes(), int pairs = 10) {
    std::vector<char> src(bytes, 1), dst(bytes);
    copy_io_bytes(dst, src);
    std::chrono::steady_clock::duration copies{}, calls{};
    for (int i = 0; i < pairs; ++i) {
        const auto t0 = std::chrono::steady_clock::now();
        copy_io_bytes(dst, src);
        const auto t1 = std::chrono::steady_clock::now();
        call();
        benchmark::ClobberMemory();
        copies += t1 - t0;
        calls += std::chrono::steady_clock::now() - t1;
    }
    state.counters["x_memcpy_paired"] = double(calls.count()) / double(copies.count());
}

void BM_memcpy(benchmark::State& state, std::size_t (*bytes)()) {
    const std::size_t n = bytes();
    std::vector<char> src(n, 1), dst(n);
    copy_io_bytes(dst, src);
    const auto start = std::chrono::steady_clock::now();
    for (auto _ : state) copy_io_bytes(dst, src);
    g_memcpy_ns_per_tri[n] = set_ns_per_tri(state, start);
    state.SetBytesProcessed(std::int64_t(state.iterations()) * std::int64_t(n));
}

// Peak heap bytes of one call, per triangle.
template <class Call>
double scratch_per_triangle(Call&& call) {
    return double(test::heap::peak_bytes_in(call)) / double(mesh().indices.size() / 3);
}

// A method's outputs at output_capacity: tangents, the rewritten indices and (`with_remap`) the remap.
struct VertexOutputs {
    std::vector<glm::vec4> tangents;
    std::vector<std::uint32_t> remap, indices;
    tspace::TangentOutput out;
    VertexOutputs(tspace::Method method, const tspace::MeshInput& in, bool with_remap)
        : tangents(tspace::output_capacity(method, in)), remap(with_remap ? tangents.size() : 0), indices(in.corner_count()) {
        out.tangents = &tangents[0].x;
        out.capacity = tangents.size();
        out.remap = with_remap ? remap.data() : nullptr;
        out.indices = indices.data();
    }
    VertexOutputs(const VertexOutputs&) = delete;  // (out points into the vectors)
};

void BM_method(benchmark::State& state, tspace::Method method, tspace::Weighting weighting,
               const test::Mesh& (*which)() = mesh) {
    const test::Mesh& m = which();
    const tspace::MeshInput in = m.view();
    VertexOutputs outputs(method, in, false);
    const tspace::TangentOutput& out = outputs.out;
    const double scratch = scratch_per_triangle([&] {
        tspace::Workspace fresh;
        tspace::generate_tangents(in, out, {method, weighting}, &fresh);
    });
    tspace::Workspace ws;  // reused: steady state, as an engine importing many meshes sees it
    tspace::generate_tangents(in, out, {method, weighting}, &ws);
    const auto start = std::chrono::steady_clock::now();
    for (auto _ : state) {
        const tspace::Report r = tspace::generate_tangents(in, out, {method, weighting}, &ws);
        benchmark::DoNotOptimize(r);
        benchmark::ClobberMemory();
    }
    set_time_counters(state, start);
    set_paired_ratio(state, [&] {
        const tspace::Report r = tspace::generate_tangents(in, out, {method, weighting}, &ws);
        benchmark::DoNotOptimize(r);
    });
    state.counters["scratch_B_per_tri"] = scratch;
}

// The data movement of fast's two passes with none of its arithmetic, in a reused Workspace's steady state
// (the sums start cleared; a mesh without mirrored UVs has no w = -1 sums): per triangle read the indices and
// each corner's position, normal and UV (16-, 16- and 8-byte loads, as fast's blocks do) and add them, as one
// 16-byte update, to three sums, a corner tag byte out; per vertex read the sum and normal, write a tangent and
// clear the sum; copy the index buffer. What fast costs above this is its arithmetic.
void BM_fast_data_movement_floor(benchmark::State& state) {
    const test::Mesh& m = mesh();
    const std::size_t nv = m.positions.size(), nt = m.indices.size() / 3;
    // One spare element, so the last vertex's 16-byte loads stay inside the copies.
    std::vector<glm::vec3> positions(m.positions), normals(m.normals);
    positions.emplace_back(0.0f);
    normals.emplace_back(0.0f);
    std::vector<float> sums(4 * nv);
    std::vector<std::uint8_t> tags(nt);
    std::vector<glm::vec4> tangents(nv);
    std::vector<std::uint32_t> indices(m.indices.size());
    auto one_pass = [&] {
        // Raw pointers and the tag bytes stored eight at a time: a byte store may alias anything, and after each
        // one the compiler would reload every pointer (fast's passes avoid the same way).
        const std::uint32_t* const index = m.indices.data();
        const float* const pos = &positions[0].x;
        const float* const nrm = &normals[0].x;
        const glm::vec2* const uv = m.uvs.data();
        float* const sum = sums.data();
        std::size_t t = 0;
        for (; t + 8 <= nt; t += 8) {
            for (std::size_t l = 0; l < 8; ++l) {
                const std::uint32_t* v = index + 3 * (t + l);
                for (int c = 0; c < 3; ++c) {
                    float* s = sum + 4 * std::size_t(v[c]);
#if TSPACE_HAVE_SSE2
                    const __m128 p = _mm_loadu_ps(pos + 3 * std::size_t(v[c])), n = _mm_loadu_ps(nrm + 3 * std::size_t(v[c]));
                    const __m128 w = _mm_castsi128_ps(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(uv + v[c])));
                    _mm_storeu_ps(s, _mm_add_ps(_mm_loadu_ps(s), _mm_add_ps(_mm_add_ps(p, n), w)));
#else
                    const float* p = pos + 3 * std::size_t(v[c]);
                    const float* n = nrm + 3 * std::size_t(v[c]);
                    s[0] += p[0] + n[0] + uv[v[c]].x; s[1] += p[1] + n[1] + uv[v[c]].y; s[2] += p[2] + n[2]; s[3] += 1.0f;
#endif
                }
            }
            const std::uint64_t eight = 0x0706050403020100ull + 0x0808080808080808ull * ((t / 8) & 0x1f);
            std::memcpy(tags.data() + t, &eight, 8);
        }
        for (; t < nt; ++t) tags[t] = std::uint8_t(t);
        for (std::size_t i = 0; i < nv; ++i) {  // each sum cleared once read, for the next call (as fast does)
#if TSPACE_HAVE_SSE2
            _mm_storeu_ps(&tangents[i].x, _mm_add_ps(_mm_loadu_ps(&sums[4 * i]), _mm_loadu_ps(&normals[i].x)));
            _mm_storeu_ps(&sums[4 * i], _mm_setzero_ps());
#else
            tangents[i] = glm::vec4(sums[4 * i], sums[4 * i + 1], sums[4 * i + 2], 1.0f) + glm::vec4(normals[i], 0.0f);
            sums[4 * i] = sums[4 * i + 1] = sums[4 * i + 2] = sums[4 * i + 3] = 0.0f;
#endif
        }
        std::memcpy(indices.data(), m.indices.data(), indices.size() * sizeof(std::uint32_t));
        benchmark::DoNotOptimize(tangents.data());
        benchmark::DoNotOptimize(tags.data());
        benchmark::DoNotOptimize(indices.data());
        benchmark::ClobberMemory();
    };
    const auto start = std::chrono::steady_clock::now();
    for (auto _ : state) one_pass();
    set_time_counters(state, start);
    set_paired_ratio(state, one_pass);
}

// The torus with a NaN in one normal of every 1,000 vertices: to the reference each corner of such a vertex is a
// vertex of its own, so mikktspace numbers vertices per corner (its scratch for NaN-laden input).
const test::Mesh& nan_vertex_mesh() {
    static const test::Mesh m = [] {
        test::Mesh h = mesh();
        for (std::size_t v = 0; v < h.normals.size(); v += 1000) h.normals[v].x = std::numeric_limits<float>::quiet_NaN();
        return h;
    }();
    return m;
}

// MikkTSpace per corner (the reference's own output form); the vertex API adds a weld on top.
void BM_mikktspace(benchmark::State& state, unsigned threads) {
    const test::Mesh& m = mesh();
    const tspace::MeshInput in = m.view();
    std::vector<glm::vec4> corners(in.corner_count());
    const double scratch = scratch_per_triangle([&] {
        tspace::Workspace fresh;
        tspace::generate_mikktspace_corners(in, corners.data(), {}, &fresh, threads);
    });
    const double scratch_welding = scratch_per_triangle([&] {
        tspace::Workspace fresh;
        tspace::generate_mikktspace_corners(duplicated_vertex_mesh().view(), corners.data(), {}, &fresh, threads);
    });
    const double scratch_nan = scratch_per_triangle([&] {
        tspace::Workspace fresh;
        tspace::generate_mikktspace_corners(nan_vertex_mesh().view(), corners.data(), {}, &fresh, threads);
    });
    tspace::Workspace ws;
    tspace::generate_mikktspace_corners(in, corners.data(), {}, &ws, threads);  // warm: the workspace has its size
    const auto start = std::chrono::steady_clock::now();
    for (auto _ : state) {
        const tspace::Report r = tspace::generate_mikktspace_corners(in, corners.data(), {}, &ws, threads);
        benchmark::DoNotOptimize(r);
        benchmark::ClobberMemory();
    }
    set_time_counters(state, start, corner_io_bytes());
    set_paired_ratio(state, [&] {
        const tspace::Report r = tspace::generate_mikktspace_corners(in, corners.data(), {}, &ws, threads);
        benchmark::DoNotOptimize(r);
    }, corner_io_bytes());
    state.counters["scratch_B_per_tri"] = scratch;
    state.counters["scratch_B_per_tri_welding"] = scratch_welding;  // the indexed path's maximum
    state.counters["scratch_B_per_tri_nan"] = scratch_nan;  // NaN vertices shared by corners
}

// One submesh of a shared vertex buffer: the torus's first tenth of triangles (its first 51,051 vertices) handed
// over with the whole buffer's streams, as an engine hands over one draw range; `compacted`: the same triangles
// on their own vertices. ms per call. With UnusedVertices::frame_from_normal the other 450,450 vertices each get
// a frame from their normal; with untouched they are left alone, and the call costs what the compacted one does.
void BM_submesh(benchmark::State& state, tspace::Method method, tspace::UnusedVertices unused, bool compacted) {
    static const test::Mesh tenth = [] {
        test::Mesh t = mesh();
        t.indices.resize(3 * (triangles() / 10));
        std::uint32_t last = 0;
        for (const std::uint32_t v : t.indices) last = std::max(last, v);
        t.positions.resize(last + 1);
        t.normals.resize(last + 1);
        t.uvs.resize(last + 1);
        return t;
    }();
    const test::Mesh& m = mesh();
    const tspace::MeshInput in = compacted ? tenth.view()
                                           : tspace::make_mesh(m.positions.data(), m.normals.data(), m.uvs.data(),
                                                               m.positions.size(), tenth.indices.data(), tenth.indices.size());
    VertexOutputs outputs(method, in, true);
    const tspace::TangentOutput& out = outputs.out;
    const tspace::Options options{method, tspace::Weighting::automatic, unused};
    tspace::Workspace ws;
    tspace::Report r = tspace::generate_tangents(in, out, options, &ws);  // warm
    for (auto _ : state) {
        r = tspace::generate_tangents(in, out, options, &ws);
        benchmark::DoNotOptimize(r);
        benchmark::ClobberMemory();
    }
    state.counters["vertices_written"] = double(r.vertex_count - r.unused_vertices);
}

// fast and mikktspace (corners, one thread) on a 100 x 50 torus: 10,000 triangles and 5,151 vertices, ~0.4 MB in
// and out, so every byte stays in the 1 MiB L2. ns_per_tri here beside the 1M torus's says how much of a method's
// time is arithmetic rather than memory traffic (session 33: fast's triangle pass costs 3.5 ns/tri here, 3.9 there).
void BM_in_cache(benchmark::State& state, tspace::Method method) {
    static const test::Mesh small = test::torus(100, 50, 0.0);
    const tspace::MeshInput in = small.view();
    const std::size_t tris = small.indices.size() / 3;
    tspace::Workspace ws;
    std::vector<glm::vec4> corners(in.corner_count());
    VertexOutputs outputs(method, in, false);
    const auto call = [&] {
        const tspace::Report r = method == tspace::Method::mikktspace
                                     ? tspace::generate_mikktspace_corners(in, corners.data(), {}, &ws, 1)
                                     : tspace::generate_tangents(in, outputs.out, {method, tspace::Weighting::area}, &ws);
        benchmark::DoNotOptimize(r);
        benchmark::ClobberMemory();
    };
    call();  // warm: the workspace has its size, the data is in cache
    const auto start = std::chrono::steady_clock::now();
    for (auto _ : state) call();
    set_ns_per_tri(state, start, tris);
}

}  // namespace

BENCHMARK_CAPTURE(BM_memcpy, vertex_io, vertex_io_bytes)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK_CAPTURE(BM_memcpy, corner_io, corner_io_bytes)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK_CAPTURE(BM_method, flat, tspace::Method::flat, tspace::Weighting::automatic)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_method, fast_area, tspace::Method::fast, tspace::Weighting::area)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_fast_data_movement_floor)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_method, fast_area_mirrored_half, tspace::Method::fast, tspace::Weighting::area, mirrored_mesh)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_method, fast_area_all_double_path, tspace::Method::fast, tspace::Weighting::area, huge_mesh)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_method, fast_none, tspace::Method::fast, tspace::Weighting::none)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_method, fast_angle, tspace::Method::fast, tspace::Weighting::angle)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_method, quality, tspace::Method::quality, tspace::Weighting::automatic)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_mikktspace, one_thread, 1u)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();
BENCHMARK_CAPTURE(BM_mikktspace, two_threads, 2u)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();
// The vertex API: the corners' frames welded into vertices, against the per-vertex methods' bytes.
BENCHMARK_CAPTURE(BM_method, mikktspace_vertices, tspace::Method::mikktspace, tspace::Weighting::automatic)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_in_cache, fast_area, tspace::Method::fast)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_in_cache, mikktspace, tspace::Method::mikktspace)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_submesh, fast_frame_from_normal, tspace::Method::fast, tspace::UnusedVertices::frame_from_normal, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_submesh, fast_untouched, tspace::Method::fast, tspace::UnusedVertices::untouched, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_submesh, fast_compacted, tspace::Method::fast, tspace::UnusedVertices::frame_from_normal, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_submesh, quality_frame_from_normal, tspace::Method::quality, tspace::UnusedVertices::frame_from_normal, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_submesh, quality_untouched, tspace::Method::quality, tspace::UnusedVertices::untouched, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_submesh, quality_compacted, tspace::Method::quality, tspace::UnusedVertices::frame_from_normal, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_submesh, mikktspace_frame_from_normal, tspace::Method::mikktspace, tspace::UnusedVertices::frame_from_normal, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_submesh, mikktspace_untouched, tspace::Method::mikktspace, tspace::UnusedVertices::untouched, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_submesh, mikktspace_compacted, tspace::Method::mikktspace, tspace::UnusedVertices::frame_from_normal, true)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
