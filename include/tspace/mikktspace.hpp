// tspace: MikkTSpace-identical tangents (Mikkelsen 2008, "Simulation of wrinkled surfaces revisited"), the
// basis bakers use, so normal maps render as they were baked.
//
// Implemented from the algorithm, step by step as the reference defines its output:
//   1. corners are welded where position, normal and UV are equal (the caller's indexing is not trusted);
//   2. triangles with two equal positions are set aside (degenerate); quads are split along the shorter UV
//      diagonal (tie: the shorter position diagonal) and both halves get the orientation of the larger one;
//   3. per triangle, the normalised first-order derivatives (eq. 18/19) and an orientation flag; a triangle
//      with zero UV area or a vanishing derivative "groups with anything";
//   4. per welded vertex, triangles are grouped by walking across shared edges around the vertex, never
//      across a change of orientation (so mirror seams split);
//   5. per group, each triangle's derivatives are projected into the vertex normal's plane, normalised and
//      averaged weighted by the corner angle between the projected edges;
//   6. degenerate triangles copy the frame of the first good corner with the same welded vertex.
// Every float operation is the reference's, in its order, so the output is bit-identical wherever the
// maths library's acos agrees (DESIGN.md §3). The data structures are tspace's own: a weld hash over
// vertices, a corner-incidence list per welded vertex from which each vertex's edge pairing is derived
// locally, a flag byte per triangle and a welded id per corner (quads: derivatives per triangle instead) —
// scratch stays below 48 bytes per triangle.
// Most vertices need no fan at all: where every triangle has one orientation, the edge links form one path
// or cycle and the subgroup test provably passes, the group is the whole incidence list (one_group_vertex),
// from per-corner data the triangle pass leaves in each corner's output slot (corner_data). The triangle
// pass runs sixteen triangles at a time in AVX-512, eight in AVX2 (where the CPU has them) or four in SSE2,
// each lane the scalar operations in the scalar order.
//
// Float contraction (FMA) would change bits: this header, like every numeric one, turns it off
// (TSPACE_EXACT_FP_BEGIN, config.hpp).
#pragma once

#include <tspace/accumulate.hpp>
#include <tspace/basis.hpp>
#include <tspace/mesh.hpp>
#include <tspace/seams.hpp>
#include <tspace/simd.hpp>

#include <algorithm>
#include <array>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <system_error>
#include <thread>
#include <vector>

TSPACE_EXACT_FP_BEGIN
namespace tspace {

// Faces for MikkTSpace: with sizes == nullptr the corners are triangles; otherwise face f has sizes[f] corners
// (3 or 4), consecutive in the corner stream (quads are split as the reference splits them).
struct FaceSizes {
    const std::uint8_t* sizes = nullptr;
    std::size_t count = 0;
};

namespace detail {
namespace mikk {

// f(args...) on a new std::thread, or here and now where the system refuses one (std::system_error); the
// thread is joined by join() or, if the caller throws first, by the destructor (a joinable std::thread's
// destructor would end the program).
class HelperThread {
public:
    template <class F, class... Args>
    explicit HelperThread(F&& f, Args&&... args) {
        try {
            thread_ = std::thread(f, args...);
        } catch (const std::system_error&) {
            f(args...);
        }
    }
    HelperThread(HelperThread&&) = default;  // (for a vector of them; assigning over a running one is not allowed)
    HelperThread& operator=(HelperThread&&) = delete;
    ~HelperThread() { join(); }
    void join() {
        if (thread_.joinable()) thread_.join();
    }

private:
    std::thread thread_;
};

// The reference's own vector arithmetic, one rounding per operation, left to right.
using V3 = detail_mikk_v3;
inline V3 v3(const glm::vec3& v) { return {v.x, v.y, v.z}; }
inline V3 add(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline V3 sub(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline V3 scale(float s, V3 v) { return {s * v.x, s * v.y, s * v.z}; }
inline float dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline float length(V3 v) { return detail::root(dot(v, v)); }
inline V3 normalize(V3 v) { return scale(1.0f / length(v), v); }
inline bool not_zero(float f) { return std::fabs(f) > FLT_MIN; }
inline bool not_zero(V3 v) { return not_zero(v.x) || not_zero(v.y) || not_zero(v.z); }
inline bool equal(V3 a, V3 b) { return a.x == b.x && a.y == b.y && a.z == b.z; }
// The two triangles the reference splits the quad at corners c .. c + 3 into (corner offsets, three each):
// along the shorter UV diagonal, on a tie the shorter position diagonal, on a tie of both 0-2.
inline std::array<std::uint8_t, 6> quad_split(const MeshInput& in, std::size_t c) {
    auto uv3 = [&](std::size_t i) { const glm::vec2 t = in.uvs[in.corner_vertex(c + i)]; return V3{t.x, t.y, 1.0f}; };
    auto p3 = [&](std::size_t i) { return v3(in.positions[in.corner_vertex(c + i)]); };
    const V3 d02 = sub(uv3(2), uv3(0)), d13 = sub(uv3(3), uv3(1));
    const float uv02 = dot(d02, d02), uv13 = dot(d13, d13);
    bool diagonal02 = uv02 < uv13;
    if (!(uv02 < uv13) && !(uv13 < uv02)) {
        const V3 e02 = sub(p3(2), p3(0)), e13 = sub(p3(3), p3(1));
        diagonal02 = !(dot(e13, e13) < dot(e02, e02));
    }
    return diagonal02 ? std::array<std::uint8_t, 6>{0, 1, 2, 0, 2, 3} : std::array<std::uint8_t, 6>{0, 1, 3, 1, 2, 3};
}

inline V3 project(V3 v, V3 n) {  // v - (n.v) n, normalised when not zero
    V3 p = sub(v, scale(dot(n, v), n));
    return not_zero(p) ? normalize(p) : p;
}

enum : std::uint8_t {
    kDegenerate = 1,      // two equal positions
    kQuadOneDegen = 2,    // the other half of its quad is degenerate
    kGroupWithAny = 4,    // zero UV area or a vanishing derivative: joins any group
    kOrientPreserving = 8,
    kAssigned0 = 16,      // corner k's frame is made by make_group or the one-group shortcut: kAssigned0 << k (refuse_vertex)
};

struct TriDerivatives {
    V3 os{0, 0, 0}, ot{0, 0, 0};
    float mag_s = 0, mag_t = 0;
    bool orient = false, any = true;
};

struct TSpace {
    V3 os{1, 0, 0};
    float mag_s = 1;
    V3 ot{0, 1, 0};
    float mag_t = 1;
    int counter = 0;
    bool orient = false;
};

// The mesh seen as the reference sees it: triangles (quads split), corners welded into vertex classes.
struct Mesh {  // (the vectors are a Workspace's: Scratch below, and Workspace::mikk_weld, ::mikk_derivatives)
    const MeshInput& in;
    std::vector<std::uint32_t>& tri_corner;   // quads only: 3 stream corners per triangle
    std::vector<std::uint32_t>& tri_face;     // quads only: the face of each triangle
    std::vector<std::uint8_t>& tri_vert;      // quads only: 3 corner numbers within the face (0..3)
    std::vector<std::uint32_t>& face_first;   // quads only: first stream corner of each face
    std::vector<std::uint32_t>& weld;         // per vertex: welded class (first equal vertex)
    std::vector<V3>& derivative;              // quads only: per triangle os, ot (eq. 18/19, normalised, oriented)
    std::size_t triangles = 0;
    // Indexed meshes with NaN vertices only: the welded vertex of each stream corner (nan_corner_ids), read
    // instead of weld[].
    const std::uint32_t* corner_ids = nullptr;

    bool has_quads() const { return !tri_corner.empty(); }
    std::uint32_t corner(std::size_t t, int k) const {
        return has_quads() ? tri_corner[3 * t + k] : std::uint32_t(3 * t + k);
    }
    std::uint32_t face(std::size_t t) const { return has_quads() ? tri_face[t] : std::uint32_t(t); }
    std::uint32_t vertex(std::size_t t, int k) const { return in.corner_vertex(corner(t, k)); }
    // Where triangle t's corner k is vertex u32_vertices()[3 t + k] (no quads, 32-bit indices), else null.
    const std::uint32_t* u32_vertices() const {
        return !has_quads() && in.indices.type == IndexType::u32 ? static_cast<const std::uint32_t*>(in.indices.data) : nullptr;
    }
    std::uint32_t id(std::size_t t, int k) const { return corner_ids ? corner_ids[corner(t, k)] : weld[vertex(t, k)]; }
    V3 pos(std::size_t t, int k) const { return v3(in.positions[vertex(t, k)]); }
    V3 nrm(std::size_t t, int k) const { return v3(in.normals[vertex(t, k)]); }
    glm::vec2 uv(std::size_t t, int k) const { return in.uvs[vertex(t, k)]; }
};

// The weld's hash of vertex v (weld_vertices): its eight floats as four 64-bit words (position x y, z and normal
// x, normal y z, UV), -0 as +0; kWeldHasNan where any float is NaN, which no other hash takes.
inline constexpr std::uint32_t kWeldHasNan = UINT32_MAX;
inline constexpr std::uint64_t kWeldMul[4] = {0x9E3779B97F4A7C15ull, 0xC2B2AE3D27D4EB4Full, 0x165667B19E3779F9ull, 0xD6E8FEB86659FD93ull};
inline std::uint32_t weld_hash(const char* pos, const char* nrm, const char* uv, std::size_t ps, std::size_t ns, std::size_t us,
                               std::size_t v) {
    // Integer tests in registers (an array of the eight floats would be reloaded as 64-bit words, a
    // store-forwarding stall): NaN has all exponent bits and a mantissa bit; -0 hashes as +0.
    bool has_nan = false;
    auto bits = [&](const char* base, std::size_t step, int i) {
        std::uint32_t u;
        std::memcpy(&u, base + v * step + 4 * std::size_t(i), sizeof u);
        has_nan |= (u & 0x7FFFFFFFu) > 0x7F800000u;
        return std::uint64_t((u << 1) ? u : 0u);
    };
    const std::uint64_t w0 = bits(pos, ps, 0) | bits(pos, ps, 1) << 32, w1 = bits(pos, ps, 2) | bits(nrm, ns, 0) << 32;
    const std::uint64_t w2 = bits(nrm, ns, 1) | bits(nrm, ns, 2) << 32, w3 = bits(uv, us, 0) | bits(uv, us, 1) << 32;
    // Four independent odd multipliers (a bijection each), one splitmix finaliser to spread the bits.
    const std::uint64_t h = mix64(w0 * kWeldMul[0] + w1 * kWeldMul[1] + w2 * kWeldMul[2] + w3 * kWeldMul[3]);
    const std::uint32_t h32 = std::uint32_t(h >> 32);
    return has_nan ? kWeldHasNan : h32 == kWeldHasNan ? kWeldHasNan - 1 : h32;
}

#if TSPACE_HAVE_AVX2_DISPATCH
TSPACE_AVX512_REGION_BEGIN
TSPACE_TARGET_AVX512 TSPACE_INLINE __mmask16 weld_nan16(__m512i u) {
    return _mm512_cmpgt_epi32_mask(_mm512_and_si512(u, _mm512_set1_epi32(0x7FFFFFFF)), _mm512_set1_epi32(0x7F800000));
}
TSPACE_TARGET_AVX512 TSPACE_INLINE __m512i weld_plus_zero16(__m512i u) {  // -0 as +0
    return _mm512_maskz_mov_epi32(_mm512_test_epi32_mask(u, _mm512_set1_epi32(0x7FFFFFFF)), u);
}
TSPACE_TARGET_AVX512 TSPACE_INLINE __m512i weld_mul64(__m512i w, std::uint64_t k) {
    return _mm512_mullo_epi64(w, _mm512_set1_epi64(static_cast<long long>(k)));
}

// weld_hash8's block: vertices v .. v + 7.
TSPACE_TARGET_AVX512 TSPACE_INLINE void weld_hash_block8(const char* pos, const char* nrm, const char* uv, std::size_t v, std::uint32_t* out) {
    const __m512i p0 = _mm512_loadu_si512(pos + 12 * v), n0 = _mm512_loadu_si512(nrm + 12 * v), w3 = _mm512_loadu_si512(uv + 8 * v);
    const __m512i p1 = _mm512_zextsi256_si512(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(pos + 12 * v + 64)));
    const __m512i n1 = _mm512_zextsi256_si512(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(nrm + 12 * v + 64)));
    // Float 3 i + c of the eight vertices is dword 3 i + c of (p0, p1); lane i takes dwords 2 i, 2 i + 1.
    const __m512i w0 = _mm512_permutex2var_epi32(p0, _mm512_setr_epi32(0, 1, 3, 4, 6, 7, 9, 10, 12, 13, 15, 16, 18, 19, 21, 22), p1);
    const __m512i w1 = _mm512_mask_blend_epi32(
        0xAAAA, _mm512_permutex2var_epi32(p0, _mm512_setr_epi32(2, 2, 5, 5, 8, 8, 11, 11, 14, 14, 17, 17, 20, 20, 23, 23), p1),
        _mm512_permutex2var_epi32(n0, _mm512_setr_epi32(0, 0, 3, 3, 6, 6, 9, 9, 12, 12, 15, 15, 18, 18, 21, 21), n1));
    const __m512i w2 = _mm512_permutex2var_epi32(n0, _mm512_setr_epi32(1, 2, 4, 5, 7, 8, 10, 11, 13, 14, 16, 17, 19, 20, 22, 23), n1);
    const __m512i nan_dwords = _mm512_movm_epi32(__mmask16(weld_nan16(w0) | weld_nan16(w1) | weld_nan16(w2) | weld_nan16(w3)));
    const __mmask8 has_nan = _mm512_test_epi64_mask(nan_dwords, nan_dwords);
    __m512i h = _mm512_add_epi64(_mm512_add_epi64(weld_mul64(weld_plus_zero16(w0), kWeldMul[0]), weld_mul64(weld_plus_zero16(w1), kWeldMul[1])),
                                 _mm512_add_epi64(weld_mul64(weld_plus_zero16(w2), kWeldMul[2]), weld_mul64(weld_plus_zero16(w3), kWeldMul[3])));
    // mix64, lane by lane
    h = weld_mul64(_mm512_xor_si512(h, _mm512_srli_epi64(h, kMix64Shift[0])), kMix64Mul[0]);
    h = weld_mul64(_mm512_xor_si512(h, _mm512_srli_epi64(h, kMix64Shift[1])), kMix64Mul[1]);
    h = _mm512_xor_si512(h, _mm512_srli_epi64(h, kMix64Shift[2]));
    __m256i h32 = _mm512_cvtepi64_epi32(_mm512_srli_epi64(h, 32));
    const __m256i has_nan_value = _mm256_set1_epi32(static_cast<int>(kWeldHasNan));
    h32 = _mm256_mask_mov_epi32(h32, _mm256_cmpeq_epi32_mask(h32, has_nan_value), _mm256_set1_epi32(static_cast<int>(kWeldHasNan - 1)));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + v), _mm256_mask_mov_epi32(h32, has_nan, has_nan_value));
}

// weld_hash of vertices v0 .. v1 eight at a time in AVX-512 lanes (F, DQ, VL), one 64-bit lane per vertex, for
// packed streams (positions and normals 12 bytes apart, UVs 8): the four words come from two-table permutes of
// the 96, 96 and 64 bytes eight vertices span, then the same products and finaliser, so the same hashes (the
// scalar hash is ~40 instructions a vertex). Returns the first vertex left for weld_hash (fewer than eight
// remain). Out of line, so that the diagnostics above hold where it is compiled (-march=native would inline it).
// Called only where cpu_has_avx512().
TSPACE_NOINLINE TSPACE_TARGET_AVX512 inline std::size_t weld_hash8(const char* pos, const char* nrm, const char* uv, std::size_t v0,
                                                                   std::size_t v1, std::uint32_t* out) {
    std::size_t v = v0;
    for (; v + 8 <= v1; v += 8) weld_hash_block8(pos, nrm, uv, v, out);
    return v;
}
TSPACE_AVX512_REGION_END
#endif

// Position, normal and UV equal as floats (so +0 == -0 and NaN equals nothing): one class per value, named
// by its lowest vertex (whatever the hash, linear probing finds the class's first vertex, so the hash only
// decides speed). Two passes: each vertex's 32-bit hash is written into weld[] first (a streaming pass, eight
// vertices at a time in AVX-512 where the streams are packed), then the table is cleared (after the hashes: the
// newest data in cache) and the probes run with the table line of a vertex 48 ahead prefetched, since each
// probe is a cache miss (at 16 ahead a third of the weld waited on them). A slot holds (vertex, hash): its
// home slot is the hash's low bits, and a probe reads the slot vertex's attributes (up to three more cache
// misses) only where the whole hash matches, almost only for a true duplicate.
// With threads > 1 (and many vertices) a second thread hashes half the vertices while the table is cleared.
// Returns how many vertices joined a lower one's class (0: the weld is the identity) and how many hold a NaN.
// mark_nan: a NaN vertex's entry is kWeldHasNan instead of its own number, for nan_corner_ids.
struct WeldCounts {
    std::size_t merged = 0, nan_vertices = 0;
};
inline WeldCounts weld_vertices(const MeshInput& m, std::vector<std::uint32_t>& weld, std::vector<std::uint32_t>& table,
                                unsigned threads = 1, bool mark_nan = false) {
    const std::size_t n = m.vertex_count;
    weld.resize(n);
    const std::size_t size = table_size_for(n), mask = size - 1;  // n < 2^30: slots fit below UINT32_MAX
    const char* pos = static_cast<const char*>(m.positions.data);
    const char* nrm = static_cast<const char*>(m.normals.data);
    const char* uv = static_cast<const char*>(m.uvs.data);
    const std::size_t ps = m.positions.step(), ns = m.normals.step(), us = m.uvs.step();
#if TSPACE_HAVE_AVX2_DISPATCH
    const bool lanes8 = ps == 12 && ns == 12 && us == 8 && cpu_has_avx512();
#endif
    auto hash_range = [&](std::size_t v0, std::size_t v1) {
        std::size_t v = v0;
#if TSPACE_HAVE_AVX2_DISPATCH
        if (lanes8) v = weld_hash8(pos, nrm, uv, v0, v1, weld.data());
#endif
        for (; v < v1; ++v) weld[v] = weld_hash(pos, nrm, uv, ps, ns, us, v);
    };
    // table[2 s]: the vertex in slot s (UINT32_MAX: empty), table[2 s + 1]: its hash. Cleared by memset (every
    // byte 0xFF): vector::assign fills it element by element at -O2, ~1.7x the time (perf).
    const auto clear_table = [&] {
        table.resize(2 * size);
        std::memset(table.data(), 0xFF, table.size() * sizeof(std::uint32_t));
    };
    if (threads > 1 && n >= 65536) {
        HelperThread helper(hash_range, n / 2, n);
        clear_table();
        hash_range(0, n / 2);
        helper.join();
    } else {
        hash_range(0, n);
        clear_table();
    }
    auto values_equal = [&](std::size_t a, std::size_t b) {
        return m.positions[a] == m.positions[b] && m.normals[a] == m.normals[b] && m.uvs[a] == m.uvs[b];
    };
    constexpr std::size_t kAhead = 48;
    WeldCounts counts;
    for (std::size_t v = 0; v < n; ++v) {
#if defined(__GNUC__) || defined(__clang__)
        if (v + kAhead < n && weld[v + kAhead] != kWeldHasNan) __builtin_prefetch(&table[2 * (weld[v + kAhead] & mask)], 1);
#endif
        const std::uint32_t hash = weld[v];
        weld[v] = static_cast<std::uint32_t>(v);
        if (hash == kWeldHasNan) {  // never equal to anything, itself included
            ++counts.nan_vertices;
            if (mark_nan) weld[v] = kWeldHasNan;
            continue;
        }
        for (std::size_t i = hash & mask;; i = (i + 1) & mask) {
            const std::uint32_t there = table[2 * i];
            if (there == UINT32_MAX) {
                table[2 * i] = static_cast<std::uint32_t>(v);
                table[2 * i + 1] = hash;
                break;
            }
            if (table[2 * i + 1] == hash && values_equal(there, v)) {
                weld[v] = weld[there];
                ++counts.merged;
                break;
            }
        }
    }
    return counts;
}

// Eq. 18/19 of the paper and the reference's flags, for triangle t (never stored: recomputed when needed).
inline TriDerivatives derivatives(const Mesh& m, std::size_t t) {
    TriDerivatives d;
    const V3 v1 = m.pos(t, 0), v2 = m.pos(t, 1), v3_ = m.pos(t, 2);
    const glm::vec2 t1 = m.uv(t, 0), t2 = m.uv(t, 1), t3 = m.uv(t, 2);
    const float t21x = t2.x - t1.x, t21y = t2.y - t1.y, t31x = t3.x - t1.x, t31y = t3.y - t1.y;
    const V3 d1 = sub(v2, v1), d2 = sub(v3_, v1);
    const float area = t21x * t31y - t21y * t31x;  // twice the signed UV area
    V3 os = sub(scale(t31y, d1), scale(t21y, d2));
    V3 ot = add(scale(-t31x, d1), scale(t21x, d2));
    d.orient = area > 0;
    if (not_zero(area)) {
        const float abs_area = std::fabs(area), len_os = length(os), len_ot = length(ot);
        const float s = d.orient ? 1.0f : -1.0f;
        if (not_zero(len_os)) d.os = scale(s / len_os, os);
        if (not_zero(len_ot)) d.ot = scale(s / len_ot, ot);
        d.mag_s = len_os / abs_area;
        d.mag_t = len_ot / abs_area;
        d.any = !(not_zero(d.mag_s) && not_zero(d.mag_t));
    }
    return d;
}

// A triangle's derivatives for make_group: stored for quads, recomputed for triangle meshes (whose common
// vertices never need them again after the triangle pass).
inline TriDerivatives tri_derivatives(const Mesh& m, std::size_t t) {
    if (m.has_quads()) {
        TriDerivatives d;
        d.os = m.derivative[2 * t];
        d.ot = m.derivative[2 * t + 1];
        return d;
    }
    return derivatives(m, t);
}

inline float uv_area_abs(const Mesh& m, std::size_t t) {
    const glm::vec2 t1 = m.uv(t, 0), t2 = m.uv(t, 1), t3 = m.uv(t, 2);
    const float t21x = t2.x - t1.x, t21y = t2.y - t1.y, t31x = t3.x - t1.x, t31y = t3.y - t1.y;
    const float a = t21x * t31y - t21y * t31x;
    return a < 0 ? -a : a;
}

// The cosine of corner k's angle between its edges projected into the normal's plane, clamped to [-1, 1]
// (NaN stays NaN) for acos.
inline float corner_cosine(const Mesh& m, std::uint32_t f, int k) {
    const V3 n = m.nrm(f, k);
    const V3 p0 = m.pos(f, (k + 2) % 3), p1 = m.pos(f, k), p2 = m.pos(f, (k + 1) % 3);
    const V3 e1 = project(sub(p0, p1), n), e2 = project(sub(p2, p1), n);
    const float c = dot(e1, e2);
    return c > 1 ? 1 : (c < -1 ? -1 : c);
}

// The angle-weighted sum of a subgroup's frame, member by member: the corner angle between the projected
// edges weights the projected derivatives (and the magnitudes, which reach the output only through the quad
// average's equality test).
struct FrameSum {
    TSpace res;
    float angle_sum = 0;
    FrameSum() {
        res.os = res.ot = V3{0, 0, 0};
        res.mag_s = res.mag_t = 0;
    }
    void member(const Mesh& m, std::uint32_t f, int k, V3 os, V3 ot) {
        const float angle = float(std::acos(double(corner_cosine(m, f, k))));
        res.os = add(res.os, scale(angle, os));
        res.ot = add(res.ot, scale(angle, ot));
        if (m.has_quads()) {
            const TriDerivatives d = derivatives(m, f);
            res.mag_s += angle * d.mag_s;
            res.mag_t += angle * d.mag_t;
        }
        angle_sum += angle;
    }
    TSpace finish() {
        if (not_zero(res.os)) res.os = normalize(res.os);
        if (not_zero(res.ot)) res.ot = normalize(res.ot);
        if (angle_sum > 0) {
            res.mag_s /= angle_sum;
            res.mag_t /= angle_sum;
        }
        return res;
    }
};

// The frame of one subgroup at vertex class v, summed over the members in ascending triangle order (the
// reference's order; float sums are not associative).
inline TSpace eval_tspace(const Mesh& m, const std::uint8_t* flags, const std::uint32_t* members,
                          std::size_t count, std::uint32_t v) {
    FrameSum sum;
    for (std::size_t i = 0; i < count; ++i) {
        const std::uint32_t f = members[i];
        if (__atomic_load_n(&flags[f], __ATOMIC_RELAXED) & kGroupWithAny) continue;
        int k = 0;
        while (m.id(f, k) != v) ++k;
        const V3 n = m.nrm(f, k);
        const TriDerivatives d = tri_derivatives(m, f);
        sum.member(m, f, k, project(d.os, n), project(d.ot, n));
    }
    return sum.finish();
}

// eval_tspace for a whole group at once: members[order[i]] ascending, each with its corner k at v and its
// projected derivatives already computed (with the same normal, so the same bits).
inline TSpace eval_group(const Mesh& m, const std::uint8_t* flags, const std::uint32_t* members, const std::uint8_t* member_k,
                         const std::uint32_t* order, const V3* proj_os, const V3* proj_ot, std::size_t count) {
    FrameSum sum;
    for (std::size_t i = 0; i < count; ++i) {
        const std::uint32_t a = order[i], f = members[a];
        if (__atomic_load_n(&flags[f], __ATOMIC_RELAXED) & kGroupWithAny) continue;
        sum.member(m, f, member_k[a], proj_os[a], proj_ot[a]);
    }
    return sum.finish();
}

// Two halves of a quad meeting at one corner: the reference's average (unchanged when both are equal).
inline TSpace average(const TSpace& a, const TSpace& b) {
    TSpace r;
    if (a.mag_s == b.mag_s && a.mag_t == b.mag_t && equal(a.os, b.os) && equal(a.ot, b.ot)) {
        r = a;
    } else {
        r.mag_s = 0.5f * (a.mag_s + b.mag_s);
        r.mag_t = 0.5f * (a.mag_t + b.mag_t);
        r.os = add(a.os, b.os);
        r.ot = add(a.ot, b.ot);
        if (not_zero(r.os)) r.os = normalize(r.os);
        if (not_zero(r.ot)) r.ot = normalize(r.ot);
    }
    return r;
}

// Where frames are stored until output: per stream corner. Triangle meshes write straight into the caller's
// vec4 output (each corner is written once); quads keep full frames, since their shared corners average.
// A triangle mesh's corners are counted as they are written, so no pass over the whole output is needed after:
// zero frames (Report::fallback_frames) and whether any was non-finite (then, rarely, one pass zeroes those).
struct FrameTally {
    std::size_t zeros = 0;
    bool non_finite = false;
    void add(const V3& t, std::size_t corners) {
        zeros += t.x == 0.0f && t.y == 0.0f && t.z == 0.0f ? corners : 0;
        non_finite |= !(std::isfinite(t.x) && std::isfinite(t.y) && std::isfinite(t.z));
    }
};

struct Slots {
    glm::vec4* out;
    std::vector<TSpace>& full;  // quads only (empty for a triangle mesh)
    // tally: of triangle meshes' writes (quads are counted when they are converted at the end)
    void put(std::size_t slot, const TSpace& ts, FrameTally& tally) {
        if (full.empty()) {
            out[slot] = glm::vec4(ts.os.x, ts.os.y, ts.os.z, ts.orient ? 1.0f : -1.0f);
            tally.add(ts.os, 1);
            return;
        }
        TSpace& s = full[slot];
        const bool orient = ts.orient;
        if (s.counter == 1) {
            s = average(s, ts);
            s.counter = 2;
        } else {
            s = ts;
            s.counter = 1;
        }
        s.orient = orient;
    }
    void copy(std::size_t dst, std::size_t src, FrameTally& tally) {
        if (full.empty()) {
            out[dst] = out[src];
            tally.add(V3{out[dst].x, out[dst].y, out[dst].z}, 1);
        } else {
            full[dst] = full[src];
        }
    }
};

// One vertex's triangles and their edges at the vertex, paired as the reference pairs them: per edge key,
// entries in ascending triangle order; an unpaired entry takes the first later opposite-direction one.
struct LocalFan {
    struct Entry {
        std::uint32_t tri;
        int k;                      // the vertex's corner in tri
        std::int32_t nb_out = -1;   // entry of the neighbour across edge k (vertex -> next)
        std::int32_t nb_in = -1;    // entry of the neighbour across edge k-1 (previous -> vertex)
    };
    std::vector<Entry> entries;     // ascending tri
    struct EdgeRef { std::uint32_t other; std::uint32_t entry; bool out; };
    std::vector<EdgeRef> edges;

    void build(const Mesh& m, const std::uint32_t* tri_corners, std::size_t count) {
        entries.clear();
        edges.clear();
        for (std::size_t i = 0; i < count; ++i) {
            const std::uint32_t tk = tri_corners[i];
            entries.push_back({tk / 3, int(tk % 3)});
        }
        for (std::uint32_t e = 0; e < entries.size(); ++e) {
            const Entry& en = entries[e];
            edges.push_back({m.id(en.tri, (en.k + 1) % 3), e, true});
            edges.push_back({m.id(en.tri, (en.k + 2) % 3), e, false});
        }
        // Stable insertion sort by the other end (fans are small): entries of one key stay in ascending
        // triangle order, and nothing is allocated.
        if (edges.size() > 32) {  // a big fan: keep it n log n
            std::stable_sort(edges.begin(), edges.end(), [](const EdgeRef& a, const EdgeRef& b) { return a.other < b.other; });
        } else for (std::size_t i = 1; i < edges.size(); ++i) {
            const EdgeRef e = edges[i];
            std::size_t j = i;
            while (j > 0 && edges[j - 1].other > e.other) { edges[j] = edges[j - 1]; --j; }
            edges[j] = e;
        }

        for (std::size_t a = 0; a < edges.size();) {
            std::size_t b = a;
            while (b < edges.size() && edges[b].other == edges[a].other) ++b;
            for (std::size_t i = a; i < b; ++i) {
                Entry& ei = entries[edges[i].entry];
                std::int32_t& nbi = edges[i].out ? ei.nb_out : ei.nb_in;
                if (nbi != -1) continue;
                for (std::size_t j = i + 1; j < b; ++j) {
                    if (edges[j].out == edges[i].out) continue;
                    Entry& ej = entries[edges[j].entry];
                    std::int32_t& nbj = edges[j].out ? ej.nb_out : ej.nb_in;
                    if (nbj != -1) continue;
                    nbi = std::int32_t(edges[j].entry);
                    nbj = std::int32_t(edges[i].entry);
                    break;
                }
            }
            a = b;
        }
    }
    const Entry* find(std::uint32_t tri) const {
        auto it = std::lower_bound(entries.begin(), entries.end(), tri, [](const Entry& e, std::uint32_t t) { return e.tri < t; });
        return it != entries.end() && it->tri == tri ? &*it : nullptr;
    }
};

// One worker's scratch (one per thread): a group's construction, and what the worker counts.
struct GroupScratch {
    LocalFan fan;
    std::vector<std::uint32_t> members, stack, sub, sub_all, order;
    std::vector<std::uint8_t> member_k;  // each member's corner at the group's vertex
    std::vector<V3> proj_os, proj_ot;
    struct Subgroup { std::size_t first, count; TSpace ts; };
    std::vector<Subgroup> subgroups;
    FrameTally tally;  // of this thread's writes
    Report counts;                     // the parallel triangle pass's counts of this worker's share
    std::size_t shortcut_vertices = 0;  // the parallel vertex pass: this worker's one-group vertices
    std::size_t bytes() const {
        return fan.entries.capacity() * sizeof(LocalFan::Entry) + fan.edges.capacity() * sizeof(LocalFan::EdgeRef) +
               (members.capacity() + stack.capacity() + sub.capacity() + sub_all.capacity() + order.capacity()) * 4 +
               member_k.capacity() + (proj_os.capacity() + proj_ot.capacity()) * sizeof(V3) + subgroups.capacity() * sizeof(Subgroup);
    }
};

// What a call keeps in its Workspace (Workspace::mikk) besides the flat arrays there, so that repeated calls
// allocate nothing: the quad layout (Mesh), the quads' full frames (Slots), a GroupScratch per worker
// (groups[0] the serial path's) and the parallel path's list of helper threads (empty between calls; each
// std::thread still allocates its own state).
struct Scratch {
    std::vector<std::uint32_t> tri_corner, tri_face, face_first;
    std::vector<std::uint8_t> tri_vert;
    std::vector<TSpace> full;
    std::vector<GroupScratch> groups;
    std::vector<HelperThread> helpers;
    std::size_t bytes() const {
        std::size_t b = (tri_corner.capacity() + tri_face.capacity() + face_first.capacity()) * 4 + tri_vert.capacity() +
                        full.capacity() * sizeof(TSpace) + groups.capacity() * sizeof(GroupScratch) +
                        helpers.capacity() * sizeof(HelperThread);
        for (const GroupScratch& g : groups) b += g.bytes();
        return b;
    }
};

// Flag bytes are shared by the three corners of a triangle, which the parallel path hands to different
// threads: reads, bit-sets and bit-clears are atomic (relaxed: each bit has one writer).
// A relaxed load is a plain load; the atomic OR is a locked instruction (~20 cycles, a full fence on x86),
// so the serial path (kShared = false) sets and clears its bits with plain operations.
inline std::uint8_t load(const std::uint8_t& b) { return __atomic_load_n(&b, __ATOMIC_RELAXED); }
template <bool kShared>
inline void set_bits(std::uint8_t& b, std::uint8_t bits) {
    if (kShared) __atomic_fetch_or(&b, bits, __ATOMIC_RELAXED);
    else b = std::uint8_t(b | bits);
}
template <bool kShared>
inline void clear_bits(std::uint8_t& b, std::uint8_t bits) {
    if (kShared) __atomic_fetch_and(&b, std::uint8_t(~bits), __ATOMIC_RELAXED);
    else b = std::uint8_t(b & ~bits);
}

// A linear-time proof that no pair of a group fails the subgroup test (dot > thres_cos for both
// derivatives): if every vector has |u|^2 within 1e-4 of 1 and lies more than 0.01 |S| along the sum S, it
// is less than acos(0.01 / 1.00005) = pi/2 - 0.009999 from S, so any two are at most pi - 0.02 apart and
// their dot is at least -1.0001 cos(0.02) = -0.99990 (its float rounding error is ~1e-6): above a threshold
// of at most -0.99995, such as the default cos(180 deg) = -1. False means "test the pairs", not "a pair fails".
inline bool surely_all_pass(const V3* os, const V3* ot, std::size_t g, float thres_cos) {
    if (!(thres_cos <= -0.99995f)) return false;
    V3 sum_os{0, 0, 0}, sum_ot{0, 0, 0};
    for (std::size_t a = 0; a < g; ++a) {
        sum_os = add(sum_os, os[a]);
        sum_ot = add(sum_ot, ot[a]);
    }
    const float lim_os = 0.01f * length(sum_os), lim_ot = 0.01f * length(sum_ot);
    for (std::size_t a = 0; a < g; ++a) {
        const float ls = dot(os[a], os[a]), lt = dot(ot[a], ot[a]);  // unit, or zero when the projection vanished
        if (!(ls > 0.9999f && ls < 1.0001f && lt > 0.9999f && lt < 1.0001f && dot(os[a], sum_os) > lim_os && dot(ot[a], sum_ot) > lim_ot))
            return false;
    }
    return true;
}

// Creates the group of triangle f's corner i: grows it by a depth-first walk across paired edges at its
// vertex (the reference's order: left neighbour first, then right), splits it into subgroups and writes every
// member corner's frame.
template <bool kShared, class SlotOf>
void make_group(const Mesh& m, std::uint8_t* flags, const std::uint32_t* incident, const std::uint32_t* start, const std::uint32_t* end,
                std::size_t f, int i,
                float thres_cos, GroupScratch& gs, Slots& slots, SlotOf slot_of) {
    LocalFan& fan = gs.fan;
    std::vector<std::uint32_t>&members = gs.members, &stack = gs.stack, &sub = gs.sub, &sub_all = gs.sub_all, &order = gs.order;
    std::vector<std::uint8_t>& member_k = gs.member_k;
    std::vector<V3>&proj_os = gs.proj_os, &proj_ot = gs.proj_ot;
    using Subgroup = GroupScratch::Subgroup;
    std::vector<Subgroup>& subgroups = gs.subgroups;
    const std::uint32_t v = m.id(f, i);
    const bool orient = load(flags[f]) & kOrientPreserving;
    fan.build(m, incident + start[v], end[v] - start[v]);
    members.clear();
    member_k.clear();
    stack.clear();
    members.push_back(std::uint32_t(f));
    member_k.push_back(std::uint8_t(i));
    set_bits<kShared>(flags[f], std::uint8_t(kAssigned0 << i));
    {  // the stack holds fan entries: neighbours are entries of the same fan, no search needed
        const LocalFan::Entry* e = fan.find(std::uint32_t(f));
        if (e->nb_in >= 0) stack.push_back(std::uint32_t(e->nb_in));    // right, visited second
        if (e->nb_out >= 0) stack.push_back(std::uint32_t(e->nb_out));  // left, visited first
    }
    while (!stack.empty()) {
        const LocalFan::Entry* e = &fan.entries[stack.back()];
        stack.pop_back();
        const std::uint32_t t = e->tri;
        const std::uint8_t bit = std::uint8_t(kAssigned0 << e->k);
        const std::uint8_t ft = load(flags[t]);
        if (ft & bit) continue;
        if ((ft & kGroupWithAny) && !(ft & (7 * kAssigned0)))  // serial path only (see below)
            flags[t] = std::uint8_t((ft & ~kOrientPreserving) | (orient ? kOrientPreserving : 0));
        if (bool(load(flags[t]) & kOrientPreserving) != orient) continue;
        members.push_back(t);
        member_k.push_back(std::uint8_t(e->k));
        set_bits<kShared>(flags[t], bit);
        if (e->nb_in >= 0) stack.push_back(std::uint32_t(e->nb_in));
        if (e->nb_out >= 0) stack.push_back(std::uint32_t(e->nb_out));
    }

    // Subgroups: with the default 180-degree threshold a member is left out only when its projected
    // derivative points exactly opposite (cos <= -1); quads' halves and group-with-anything always join.
    const std::size_t g = members.size();
    proj_os.resize(g);
    proj_ot.resize(g);
    // Each member's derivatives projected with its own corner's normal (welded corners have equal normals;
    // this keeps even the signs of zeros what eval_tspace computes).
    for (std::size_t a = 0; a < g; ++a) {
        const V3 n = m.nrm(members[a], member_k[a]);
        const TriDerivatives d = tri_derivatives(m, members[a]);
        proj_os[a] = project(d.os, n);
        proj_ot[a] = project(d.ot, n);
    }
    subgroups.clear();
    sub_all.clear();
    // Does any pair fail the threshold test? (With 180 degrees only exactly opposite projected
    // derivatives do.) Usually none: then every member's subgroup is the whole group, evaluated once.
    bool all_pass = true;
    if (!surely_all_pass(proj_os.data(), proj_ot.data(), g, thres_cos)) {
        for (std::size_t a = 0; a < g && all_pass; ++a)
            for (std::size_t b = a + 1; b < g; ++b) {
                const std::uint32_t fa = members[a], fb = members[b];
                if (((load(flags[fa]) | load(flags[fb])) & kGroupWithAny) || m.face(fa) == m.face(fb)) continue;
                // (float products commute, so the test is symmetric in a and b)
                if (!(dot(proj_os[a], proj_os[b]) > thres_cos && dot(proj_ot[a], proj_ot[b]) > thres_cos)) {
                    all_pass = false;
                    break;
                }
            }
    }
    if (all_pass) {
        // The reference sums in ascending triangle order: members sorted through an index (small: insertion).
        order.resize(g);
        if (g > 32) {
            for (std::uint32_t a = 0; a < g; ++a) order[a] = a;
            std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return members[a] < members[b]; });
        } else {
            for (std::uint32_t a = 0; a < g; ++a) {
                std::uint32_t j = a;
                while (j > 0 && members[order[j - 1]] > members[a]) { order[j] = order[j - 1]; --j; }
                order[j] = a;
            }
        }
        TSpace ts = eval_group(m, flags, members.data(), member_k.data(), order.data(), proj_os.data(), proj_ot.data(), g);
        ts.orient = orient;
        for (std::size_t a = 0; a < g; ++a) slots.put(slot_of(members[a], member_k[a]), ts, gs.tally);
        return;
    }
    for (std::size_t a = 0; a < g; ++a) {
        const std::uint32_t fa = members[a];
        sub.clear();
        for (std::size_t b = 0; b < g; ++b) {
            const std::uint32_t fb = members[b];
            const bool any = (load(flags[fa]) | load(flags[fb])) & kGroupWithAny;
            if (any || m.face(fa) == m.face(fb) ||
                (dot(proj_os[a], proj_os[b]) > thres_cos && dot(proj_ot[a], proj_ot[b]) > thres_cos))
                sub.push_back(fb);
        }
        std::sort(sub.begin(), sub.end());
        const Subgroup* found = nullptr;
        for (const Subgroup& sg : subgroups)
            if (sg.count == sub.size() && std::equal(sub.begin(), sub.end(), sub_all.begin() + std::ptrdiff_t(sg.first))) { found = &sg; break; }
        if (!found) {
            subgroups.push_back({sub_all.size(), sub.size(), eval_tspace(m, flags, sub.data(), sub.size(), v)});
            sub_all.insert(sub_all.end(), sub.begin(), sub.end());
            found = &subgroups.back();
        }
        TSpace ts = found->ts;
        ts.orient = orient;
        slots.put(slot_of(fa, member_k[a]), ts, gs.tally);
    }
}

// What one_group_vertex needs of a corner, computed in the triangle pass and kept in the corner's own output
// slot until its vertex overwrites it with the frame: the tangent derivative projected with the corner's
// normal (xyz), and in w the corner angle (the weight FrameSum gives it), its sign bit set when the bitangent
// derivative lies on the negative side of N x os, or NaN when the corner fails corner_fits below.
//
// Why that suffices for one_group_vertex's proof that the subgroup test passes for every pair (thres_cos
// <= -0.99995): a corner fits when its projected os and its (unprojected, unit) ot are unit (|u|^2 within 1e-4
// of 1), |os . N| <= 0.0317 |N| (os within 1.82 degrees of N's plane: true to rounding whenever N is unit) and
// the projected ot lies within 40 degrees of +-(N x os). That last test reads the unprojected ot, with g the
// reference's own float N . ot: its projection P ot = ot - g N (normalised after) has P ot . r = ot . r, r =
// N x os (N . r = 0), and |P ot|^2 = |ot|^2 + g^2 (|N|^2 - 2); so where that is above 0.01 (P ot at least 0.1
// long: its rounding, ~1e-7 of |ot|^2 + g^2 |N|^2, is far below, and its normalised form is unit to rounding),
// (ot . r)^2 > cos^2(40 deg) |r|^2 |P ot|^2 is the test on the normalised P ot, to rounding. (It saves the
// projection's square root and division per corner: ~2.5 % of the call on the 1M torus.)
// If every member of a vertex fits, all have the same side, and every os is within 45 degrees of
// member 0's (dot > 0.7072), then the os in-plane parts are within 45 + 2 * 1.82 degrees of member 0's, so are
// their 90-degree turns N x os, and every ot is within 40 + 48.7 = 88.7 degrees of one direction: any two are
// at most 177.3 degrees apart, their dot at least -0.9990 (units within 1e-4), above the threshold; any two os
// are within 90 degrees. The float error of these tests (~1e-6) is far inside the margins.
// so: os projected; ot: the unit (or zero) bitangent derivative as derivatives() leaves it, unprojected.
inline bool corner_fits(V3 so, V3 ot, V3 n, bool& positive_side) {
    const float lso = dot(so, so), lot = dot(ot, ot), n2 = dot(n, n), h = dot(so, n), g = dot(ot, n);
    const V3 r{n.y * so.z - n.z * so.y, n.z * so.x - n.x * so.z, n.x * so.y - n.y * so.x};  // N x os
    const float r2 = dot(r, r), rs = dot(ot, r);
    const float projected = lot + g * g * (n2 - 2.0f);  // |P ot|^2
    positive_side = rs > 0.0f;
    return lso > 0.9999f && lso < 1.0001f && lot > 0.9999f && lot < 1.0001f && n2 > 1e-30f && n2 < 1e30f &&
           h * h <= 0.001f * n2 && projected > 0.01f && rs * rs > 0.5869f * (r2 * projected);  // cos^2(40 deg) = 0.58682
}

// The corner angle weight as FrameSum::member computes it.
inline float corner_angle(float cosine) { return float(std::acos(double(cosine))); }

// corner_fits' w: the angle, its sign bit the side, or NaN.
inline float corner_weight(float angle, bool fits, bool positive_side) {
    return fits ? (positive_side ? angle : -angle) : std::numeric_limits<float>::quiet_NaN();
}

// Corner k of good triangle t (derivatives d), in scalar operations (the build without SSE, the tail of the
// lanes, and what the lanes are tested against).
inline glm::vec4 corner_data(const Mesh& m, std::size_t t, int k, const TriDerivatives& d) {
    const V3 n = m.nrm(t, k);
    const V3 so = project(d.os, n);
    bool positive = false;
    const bool fits = corner_fits(so, d.ot, n, positive);
    return glm::vec4(so.x, so.y, so.z, corner_weight(corner_angle(corner_cosine(m, std::uint32_t(t), k)), fits, positive));
}

// A triangle's flag byte from its degenerate test and derivatives(), counted in the report (every width of
// the triangle pass sets its flags through this but the 16-lane one, which sets the same bytes in lanes).
// A good triangle's corners start out assigned (refuse_vertex says why).
inline std::uint8_t triangle_flags(bool degenerate, bool orient, bool any, Report& r) {
    if (degenerate) {
        ++r.position_degenerate;
        return kDegenerate;
    }
    r.uv_degenerate += any;
    return std::uint8_t(7 * kAssigned0 | (orient ? kOrientPreserving : 0) | (any ? kGroupWithAny : 0));
}

#if TSPACE_HAVE_SSE2
// not_zero() in four lanes: |x| > FLT_MIN.
TSPACE_INLINE __m128 not_zero4(__m128 x) {
    return _mm_cmpgt_ps(_mm_and_ps(x, _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff))), _mm_set1_ps(FLT_MIN));
}

// project() in four lanes: the same operations per lane, so the same bits (no FMA: SSE has none).
TSPACE_INLINE Sse3 project4(const Sse3& v, const Sse3& n) {
    const Sse3 p = sub3(v, scale3(n, dot3(n, v)));
    const __m128 nonzero = _mm_or_ps(_mm_or_ps(not_zero4(p.x), not_zero4(p.y)), not_zero4(p.z));
    const Sse3 q = scale3(p, _mm_div_ps(_mm_set1_ps(1.0f), _mm_sqrt_ps(dot3(p, p))));
    return {select4(nonzero, q.x, p.x), select4(nonzero, q.y, p.y), select4(nonzero, q.z, p.z)};
}

// Triangles t .. t + 3 in SSE lanes: the degenerate test and derivatives() lane by lane, the same operations
// (so the same bits), with lane masks for its branches. Unused derivatives are +0 vectors, as derivatives()
// leaves them.
struct Derivatives4 {
    std::uint32_t v[3][4];  // [corner][lane] input vertex
    Sse3 p[3];              // [corner] positions
    Sse3 os, ot;
    int degenerate, orient, any;  // lane bits
};
TSPACE_INLINE Derivatives4 derivatives4(const Mesh& m, std::size_t t) {
    Derivatives4 D;
    const char* pos = static_cast<const char*>(m.in.positions.data);
    const char* uv = static_cast<const char*>(m.in.uvs.data);
    const std::size_t ps = m.in.positions.step(), us = m.in.uvs.step(), nv = m.in.vertex_count;
    __m128 u[3], w[3];
    for (int k = 0; k < 3; ++k) {
        for (int l = 0; l < 4; ++l) D.v[k][l] = m.vertex(t + std::size_t(l), k);
        D.p[k] = gather_float3(pos, ps, nv, D.v[k], false);
        gather_float2(uv, us, D.v[k], u[k], w[k]);
    }
    const Sse3* p = D.p;
    auto same = [](const Sse3& a, const Sse3& b) {
        return _mm_and_ps(_mm_and_ps(_mm_cmpeq_ps(a.x, b.x), _mm_cmpeq_ps(a.y, b.y)), _mm_cmpeq_ps(a.z, b.z));
    };
    D.degenerate = _mm_movemask_ps(_mm_or_ps(_mm_or_ps(same(p[0], p[1]), same(p[0], p[2])), same(p[1], p[2])));
    const __m128 t21x = _mm_sub_ps(u[1], u[0]), t21y = _mm_sub_ps(w[1], w[0]);
    const __m128 t31x = _mm_sub_ps(u[2], u[0]), t31y = _mm_sub_ps(w[2], w[0]);
    const Sse3 d1 = sub3(p[1], p[0]), d2 = sub3(p[2], p[0]);
    const __m128 area = _mm_sub_ps(_mm_mul_ps(t21x, t31y), _mm_mul_ps(t21y, t31x));
    const Sse3 os = sub3(scale3(d1, t31y), scale3(d2, t21y));
    const __m128 minus_t31x = _mm_xor_ps(t31x, _mm_set1_ps(-0.0f));
    const Sse3 ot = {_mm_add_ps(_mm_mul_ps(minus_t31x, d1.x), _mm_mul_ps(t21x, d2.x)),
                     _mm_add_ps(_mm_mul_ps(minus_t31x, d1.y), _mm_mul_ps(t21x, d2.y)),
                     _mm_add_ps(_mm_mul_ps(minus_t31x, d1.z), _mm_mul_ps(t21x, d2.z))};
    const __m128 orient = _mm_cmpgt_ps(area, _mm_setzero_ps());
    const __m128 has_area = not_zero4(area), abs_area = _mm_andnot_ps(_mm_set1_ps(-0.0f), area);
    const __m128 len_os = _mm_sqrt_ps(dot3(os, os)), len_ot = _mm_sqrt_ps(dot3(ot, ot));
    const __m128 sign = _mm_or_ps(_mm_set1_ps(1.0f), _mm_andnot_ps(orient, _mm_set1_ps(-0.0f)));
    const __m128 use_os = _mm_and_ps(has_area, not_zero4(len_os)), use_ot = _mm_and_ps(has_area, not_zero4(len_ot));
    const Sse3 os_unit = scale3(os, _mm_div_ps(sign, len_os)), ot_unit = scale3(ot, _mm_div_ps(sign, len_ot));
    D.os = {_mm_and_ps(use_os, os_unit.x), _mm_and_ps(use_os, os_unit.y), _mm_and_ps(use_os, os_unit.z)};
    D.ot = {_mm_and_ps(use_ot, ot_unit.x), _mm_and_ps(use_ot, ot_unit.y), _mm_and_ps(use_ot, ot_unit.z)};
    const __m128 good_mags = _mm_and_ps(not_zero4(_mm_div_ps(len_os, abs_area)), not_zero4(_mm_div_ps(len_ot, abs_area)));
    D.any = ~_mm_movemask_ps(_mm_and_ps(has_area, good_mags)) & 0xF;
    D.orient = _mm_movemask_ps(orient);
    return D;
}

inline std::uint8_t triangle_flags(const Derivatives4& D, int l, Report& r) {
    return triangle_flags(D.degenerate >> l & 1, D.orient >> l & 1, D.any >> l & 1, r);
}

// Quads: the derivatives of triangles t .. t + 3 stored, for make_group.
inline void store_derivatives4(Mesh& m, std::size_t t, std::uint8_t* flags, Report& r) {
    const Derivatives4 D = derivatives4(m, t);
    alignas(16) float lanes[6][4];
    _mm_store_ps(lanes[0], D.os.x); _mm_store_ps(lanes[1], D.os.y); _mm_store_ps(lanes[2], D.os.z);
    _mm_store_ps(lanes[3], D.ot.x); _mm_store_ps(lanes[4], D.ot.y); _mm_store_ps(lanes[5], D.ot.z);
    for (int l = 0; l < 4; ++l) {
        const std::size_t tl = t + std::size_t(l);
        flags[tl] = triangle_flags(D, l, r);
        m.derivative[2 * tl] = V3{lanes[0][l], lanes[1][l], lanes[2][l]};
        m.derivative[2 * tl + 1] = V3{lanes[3][l], lanes[4][l], lanes[5][l]};
    }
}

// Triangles t .. t + 3 of a triangle mesh: flags and each corner's corner_data() in
// lanes, the scalar operations lane by lane. Degenerate lanes write don't-care slots (their corners are
// written again after the groups, as copies or the default frame).
inline void triangles4(const Mesh& m, std::size_t t, std::uint8_t* flags, glm::vec4* out, Report& r) {
    const Derivatives4 D = derivatives4(m, t);
    for (int l = 0; l < 4; ++l) flags[t + std::size_t(l)] = triangle_flags(D, l, r);
    const char* nrm = static_cast<const char*>(m.in.normals.data);
    const std::size_t ns = m.in.normals.step(), nv = m.in.vertex_count;
    const __m128 one = _mm_set1_ps(1.0f), minus_one = _mm_set1_ps(-1.0f);
    auto unit = [](__m128 l2) { return _mm_and_ps(_mm_cmpgt_ps(l2, _mm_set1_ps(0.9999f)), _mm_cmplt_ps(l2, _mm_set1_ps(1.0001f))); };
    const __m128 lot = dot3(D.ot, D.ot);  // corner_fits' |ot|^2, the same for the three corners
    for (int k = 0; k < 3; ++k) {
        const Sse3 n = gather_float3(nrm, ns, nv, D.v[k], false);
        const Sse3 so = project4(D.os, n);
        // corner_cosine: the edges to the corners before and after, projected; clamped, NaN kept
        const Sse3 e1 = project4(sub3(D.p[k == 0 ? 2 : k - 1], D.p[k]), n), e2 = project4(sub3(D.p[k == 2 ? 0 : k + 1], D.p[k]), n);
        __m128 c = dot3(e1, e2);
        c = select4(_mm_cmpgt_ps(c, one), one, c);
        c = select4(_mm_cmplt_ps(c, minus_one), minus_one, c);
        alignas(16) float cosine[4], angle[4];
        _mm_store_ps(cosine, c);
        for (int l = 0; l < 4; ++l) angle[l] = corner_angle(cosine[l]);
        // corner_fits
        const __m128 lso = dot3(so, so), n2 = dot3(n, n), h = dot3(so, n), g = dot3(D.ot, n);
        const Sse3 rr = {_mm_sub_ps(_mm_mul_ps(n.y, so.z), _mm_mul_ps(n.z, so.y)), _mm_sub_ps(_mm_mul_ps(n.z, so.x), _mm_mul_ps(n.x, so.z)),
                         _mm_sub_ps(_mm_mul_ps(n.x, so.y), _mm_mul_ps(n.y, so.x))};
        const __m128 r2 = dot3(rr, rr), rs = dot3(D.ot, rr);
        const __m128 projected = _mm_add_ps(lot, _mm_mul_ps(_mm_mul_ps(g, g), _mm_sub_ps(n2, _mm_set1_ps(2.0f))));
        const __m128 fits = _mm_and_ps(
            _mm_and_ps(_mm_and_ps(unit(lso), unit(lot)), _mm_and_ps(_mm_cmpgt_ps(n2, _mm_set1_ps(1e-30f)), _mm_cmplt_ps(n2, _mm_set1_ps(1e30f)))),
            _mm_and_ps(_mm_and_ps(_mm_cmple_ps(_mm_mul_ps(h, h), _mm_mul_ps(_mm_set1_ps(0.001f), n2)), _mm_cmpgt_ps(projected, _mm_set1_ps(0.01f))),
                       _mm_cmpgt_ps(_mm_mul_ps(rs, rs), _mm_mul_ps(_mm_set1_ps(0.5869f), _mm_mul_ps(r2, projected)))));
        const __m128 negative_side = _mm_andnot_ps(_mm_cmpgt_ps(rs, _mm_setzero_ps()), _mm_set1_ps(-0.0f));
        __m128 x = so.x, y = so.y, z = so.z;
        __m128 w = select4(fits, _mm_xor_ps(_mm_load_ps(angle), negative_side), _mm_set1_ps(std::numeric_limits<float>::quiet_NaN()));
        _MM_TRANSPOSE4_PS(x, y, z, w);
        const __m128 lane[4] = {x, y, z, w};
        for (int l = 0; l < 4; ++l) _mm_storeu_ps(&out[3 * (t + std::size_t(l)) + std::size_t(k)].x, lane[l]);
    }
}
#endif

#if TSPACE_HAVE_AVX2_DISPATCH
// not_zero4, select4 and project4 in eight AVX2 lanes (the same operations).
TSPACE_TARGET_AVX2 TSPACE_INLINE __m256 not_zero8(__m256 x) {
    return _mm256_cmp_ps(_mm256_and_ps(x, _mm256_castsi256_ps(_mm256_set1_epi32(0x7fffffff))), _mm256_set1_ps(FLT_MIN), _CMP_GT_OQ);
}
TSPACE_TARGET_AVX2 TSPACE_INLINE __m256 select8(__m256 mask, __m256 a, __m256 b) {
    return _mm256_or_ps(_mm256_and_ps(mask, a), _mm256_andnot_ps(mask, b));
}
// (Lambdas would not inherit the AVX2 target: these are functions.)
TSPACE_TARGET_AVX2 TSPACE_INLINE __m256 same8(const Avx3& a, const Avx3& b) {  // all three coordinates equal
    return _mm256_and_ps(_mm256_and_ps(_mm256_cmp_ps(a.x, b.x, _CMP_EQ_OQ), _mm256_cmp_ps(a.y, b.y, _CMP_EQ_OQ)),
                         _mm256_cmp_ps(a.z, b.z, _CMP_EQ_OQ));
}
TSPACE_TARGET_AVX2 TSPACE_INLINE __m256 unit8(__m256 l2) {  // corner_fits' |u|^2 within 1e-4 of 1
    return _mm256_and_ps(_mm256_cmp_ps(l2, _mm256_set1_ps(0.9999f), _CMP_GT_OQ), lt(l2, _mm256_set1_ps(1.0001f)));
}
TSPACE_TARGET_AVX2 TSPACE_INLINE Avx3 project8(const Avx3& v, const Avx3& n) {
    const Avx3 p = sub3(v, scale3(n, dot3(n, v)));
    const __m256 nonzero = _mm256_or_ps(_mm256_or_ps(not_zero8(p.x), not_zero8(p.y)), not_zero8(p.z));
    const Avx3 q = scale3(p, _mm256_div_ps(_mm256_set1_ps(1.0f), _mm256_sqrt_ps(dot3(p, p))));
    return {select8(nonzero, q.x, p.x), select8(nonzero, q.y, p.y), select8(nonzero, q.z, p.z)};
}

// P of asin(y) = y + y z P(z) (see acos4d), shared by acos4d and acos8d.
inline constexpr double kAcosP[] = {0.1666666666666695,   0.07499999999726302,  0.044642857578717755, 0.030381917485400308,
                                    0.022373010066676288, 0.017337192543712077, 0.014140941807431192, 0.0102896411236249,
                                    0.01544513333681931,  -0.006822043980671267, 0.027871289137110147};

// acos of four doubles in [-1, 1], to ~1e-15 relative (NaN stays NaN). |x| <= 1/2: acos x = pi/2 - asin x;
// above, acos |x| = 2 asin sqrt((1 - |x|) / 2) (for float x, 1 - |x| and the halving are exact), and
// acos -|x| = pi - acos |x|. asin y = y + y z P(z), z = y^2 <= 1/4, P the degree-10 interpolant at the
// Chebyshev nodes of the asin series (tools/fit_acos.py; relative error of asin 8.7e-16).
TSPACE_TARGET_AVX2 TSPACE_INLINE __m256d acos4d(__m256d x) {
    const __m256d sign = _mm256_set1_pd(-0.0), half = _mm256_set1_pd(0.5);
    const __m256d a = _mm256_andnot_pd(sign, x);
    const __m256d big = _mm256_cmp_pd(a, half, _CMP_GT_OQ);
    const __m256d z_big = _mm256_mul_pd(_mm256_sub_pd(_mm256_set1_pd(1.0), a), half);
    const __m256d z = _mm256_blendv_pd(_mm256_mul_pd(a, a), z_big, big);
    const __m256d y = _mm256_blendv_pd(a, _mm256_sqrt_pd(z_big), big);
    __m256d p = _mm256_set1_pd(kAcosP[10]);
    for (int i = 9; i >= 0; --i) p = _mm256_add_pd(_mm256_mul_pd(p, z), _mm256_set1_pd(kAcosP[i]));
    const __m256d asin_y = _mm256_add_pd(y, _mm256_mul_pd(_mm256_mul_pd(y, z), p));
    const __m256d small_r = _mm256_sub_pd(_mm256_set1_pd(1.5707963267948966), _mm256_xor_pd(asin_y, _mm256_and_pd(sign, x)));
    const __m256d twice = _mm256_add_pd(asin_y, asin_y);
    const __m256d big_r = _mm256_blendv_pd(twice, _mm256_sub_pd(_mm256_set1_pd(3.141592653589793), twice),
                                           _mm256_cmp_pd(x, _mm256_setzero_pd(), _CMP_LT_OQ));
    return _mm256_blendv_pd(small_r, big_r, big);
}

// The lanes the rounding guard could not settle (bit l of `sure` clear) take corner_angle itself.
inline void settle_angles(const float* cosine, float* angle, unsigned sure, int lanes) {
    for (int l = 0; l < lanes; ++l)
        if (!(sure >> l & 1)) angle[l] = corner_angle(cosine[l]);
}

// The rounding guard of the acos lanes: the double result r is within 1e-14 r of the true acos, as the C
// library's is within an ulp, so where everything within 2^-40 r of r rounds to one float, both round to it.
// Tested on r's bits: the 29 low mantissa bits a conversion to float drops are more than 2^13 (r 2^-40 is at
// most 2^13 of r's ulps) from the halfway pattern 2^28. Far from halfway no value that near can round
// differently (across a power of two the float is that power either side). Four integer operations instead of
// converting r (1 - 2^-40) and r (1 + 2^-40) too. NaN is never sure.
inline constexpr long long kDroppedMask = (1ll << 29) - 1, kDroppedHalf = 1ll << 28, kGuardUlps = 1ll << 13;

// The guard on four doubles: bit l set where lane l is sure.
TSPACE_TARGET_AVX2 TSPACE_INLINE int rounding_sure4(__m256d r) {
    const __m256i dropped = _mm256_and_si256(_mm256_castpd_si256(r), _mm256_set1_epi64x(kDroppedMask));
    const __m256i far = _mm256_or_si256(_mm256_cmpgt_epi64(_mm256_set1_epi64x(kDroppedHalf - kGuardUlps), dropped),
                                        _mm256_cmpgt_epi64(dropped, _mm256_set1_epi64x(kDroppedHalf + kGuardUlps)));
    return _mm256_movemask_pd(_mm256_and_pd(_mm256_castsi256_pd(far), _mm256_cmp_pd(r, r, _CMP_ORD_Q)));
}

// corner_angle (float(std::acos(double(c)))) of eight lanes, the same floats: acos4d, then the guard above;
// lanes it cannot settle take corner_angle itself.
TSPACE_TARGET_AVX2 TSPACE_INLINE __m256 corner_angle8(__m256 c) {
    const __m256d r0 = acos4d(_mm256_cvtps_pd(_mm256_castps256_ps128(c))), r1 = acos4d(_mm256_cvtps_pd(_mm256_extractf128_ps(c, 1)));
    const __m256 r = _mm256_insertf128_ps(_mm256_castps128_ps256(_mm256_cvtpd_ps(r0)), _mm256_cvtpd_ps(r1), 1);
    const int sure = rounding_sure4(r0) | rounding_sure4(r1) << 4;
    if (sure == 0xFF) return r;
    alignas(32) float lanes[8], in[8];
    _mm256_store_ps(lanes, r);
    _mm256_store_ps(in, c);
    settle_angles(in, lanes, unsigned(sure), 8);
    return _mm256_load_ps(lanes);
}

// corner_angle8 from and to memory (for tests: an __m256 cannot cross into code built without AVX2).
TSPACE_TARGET_AVX2 inline void store_corner_angle8(const float* cosine, float* angle) {
    _mm256_storeu_ps(angle, corner_angle8(_mm256_loadu_ps(cosine)));
}

// triangles4 with triangles t .. t + 7 in AVX2 lanes: derivatives4, triangle_flags and the corner data, the same
// operations lane by lane (no FMA is targeted), so the same bits. Called only where cpu_has_avx2().
TSPACE_TARGET_AVX2 inline void triangles8(const Mesh& m, std::size_t t, std::uint8_t* flags, glm::vec4* out, Report& r) {
    std::uint32_t v[24];  // v[3 l + k]: corner k of triangle t + l, as gather8_float3 reads a corner
    for (int l = 0; l < 8; ++l)
        for (int k = 0; k < 3; ++k) v[3 * l + k] = m.vertex(t + std::size_t(l), k);
    const char* pos = static_cast<const char*>(m.in.positions.data);
    const char* uv = static_cast<const char*>(m.in.uvs.data);
    const char* nrm = static_cast<const char*>(m.in.normals.data);
    const std::size_t ps = m.in.positions.step(), us = m.in.uvs.step(), ns = m.in.normals.step(), nv = m.in.vertex_count;
    Avx3 p[3];
    __m256 u[3], w[3];
    for (int k = 0; k < 3; ++k) {
        p[k] = gather8_float3(pos, ps, nv, v + k, false);
        gather8_float2(uv, us, v + k, u[k], w[k]);
    }
    const int degenerate = _mm256_movemask_ps(_mm256_or_ps(_mm256_or_ps(same8(p[0], p[1]), same8(p[0], p[2])), same8(p[1], p[2])));
    const __m256 t21x = _mm256_sub_ps(u[1], u[0]), t21y = _mm256_sub_ps(w[1], w[0]);
    const __m256 t31x = _mm256_sub_ps(u[2], u[0]), t31y = _mm256_sub_ps(w[2], w[0]);
    const Avx3 d1 = sub3(p[1], p[0]), d2 = sub3(p[2], p[0]);
    const __m256 area = _mm256_sub_ps(_mm256_mul_ps(t21x, t31y), _mm256_mul_ps(t21y, t31x));
    const Avx3 os = sub3(scale3(d1, t31y), scale3(d2, t21y));
    const __m256 minus_t31x = _mm256_xor_ps(t31x, _mm256_set1_ps(-0.0f));
    const Avx3 ot = {_mm256_add_ps(_mm256_mul_ps(minus_t31x, d1.x), _mm256_mul_ps(t21x, d2.x)),
                     _mm256_add_ps(_mm256_mul_ps(minus_t31x, d1.y), _mm256_mul_ps(t21x, d2.y)),
                     _mm256_add_ps(_mm256_mul_ps(minus_t31x, d1.z), _mm256_mul_ps(t21x, d2.z))};
    const __m256 zero = _mm256_setzero_ps();
    const __m256 orient = _mm256_cmp_ps(area, zero, _CMP_GT_OQ);
    const __m256 has_area = not_zero8(area), abs_area = _mm256_andnot_ps(_mm256_set1_ps(-0.0f), area);
    const __m256 len_os = _mm256_sqrt_ps(dot3(os, os)), len_ot = _mm256_sqrt_ps(dot3(ot, ot));
    const __m256 sign = _mm256_or_ps(_mm256_set1_ps(1.0f), _mm256_andnot_ps(orient, _mm256_set1_ps(-0.0f)));
    const __m256 use_os = _mm256_and_ps(has_area, not_zero8(len_os)), use_ot = _mm256_and_ps(has_area, not_zero8(len_ot));
    const Avx3 os_unit = scale3(os, _mm256_div_ps(sign, len_os)), ot_unit = scale3(ot, _mm256_div_ps(sign, len_ot));
    const Avx3 dos = {_mm256_and_ps(use_os, os_unit.x), _mm256_and_ps(use_os, os_unit.y), _mm256_and_ps(use_os, os_unit.z)};
    const Avx3 dot_ = {_mm256_and_ps(use_ot, ot_unit.x), _mm256_and_ps(use_ot, ot_unit.y), _mm256_and_ps(use_ot, ot_unit.z)};
    const __m256 good_mags = _mm256_and_ps(not_zero8(_mm256_div_ps(len_os, abs_area)), not_zero8(_mm256_div_ps(len_ot, abs_area)));
    const int any = ~_mm256_movemask_ps(_mm256_and_ps(has_area, good_mags)) & 0xFF;
    const int orient_bits = _mm256_movemask_ps(orient);
    for (int l = 0; l < 8; ++l) flags[t + std::size_t(l)] = triangle_flags(degenerate >> l & 1, orient_bits >> l & 1, any >> l & 1, r);
    const __m256 one = _mm256_set1_ps(1.0f), minus_one = _mm256_set1_ps(-1.0f);
    const __m256 lot = dot3(dot_, dot_);  // corner_fits' |ot|^2, the same for the three corners
    for (int k = 0; k < 3; ++k) {
        const Avx3 n = gather8_float3(nrm, ns, nv, v + k, false);
        const Avx3 so = project8(dos, n);
        const Avx3 e1 = project8(sub3(p[k == 0 ? 2 : k - 1], p[k]), n), e2 = project8(sub3(p[k == 2 ? 0 : k + 1], p[k]), n);
        __m256 c = dot3(e1, e2);
        c = select8(_mm256_cmp_ps(c, one, _CMP_GT_OQ), one, c);
        c = select8(lt(c, minus_one), minus_one, c);
        const __m256 angle = corner_angle8(c);
        const __m256 lso = dot3(so, so), n2 = dot3(n, n), h = dot3(so, n), g = dot3(dot_, n);
        const Avx3 rr = {_mm256_sub_ps(_mm256_mul_ps(n.y, so.z), _mm256_mul_ps(n.z, so.y)),
                         _mm256_sub_ps(_mm256_mul_ps(n.z, so.x), _mm256_mul_ps(n.x, so.z)),
                         _mm256_sub_ps(_mm256_mul_ps(n.x, so.y), _mm256_mul_ps(n.y, so.x))};
        const __m256 r2 = dot3(rr, rr), rs = dot3(dot_, rr);
        const __m256 projected = _mm256_add_ps(lot, _mm256_mul_ps(_mm256_mul_ps(g, g), _mm256_sub_ps(n2, _mm256_set1_ps(2.0f))));
        const __m256 fits = _mm256_and_ps(
            _mm256_and_ps(_mm256_and_ps(unit8(lso), unit8(lot)),
                          _mm256_and_ps(_mm256_cmp_ps(n2, _mm256_set1_ps(1e-30f), _CMP_GT_OQ), lt(n2, _mm256_set1_ps(1e30f)))),
            _mm256_and_ps(_mm256_and_ps(le(_mm256_mul_ps(h, h), _mm256_mul_ps(_mm256_set1_ps(0.001f), n2)),
                                        _mm256_cmp_ps(projected, _mm256_set1_ps(0.01f), _CMP_GT_OQ)),
                          _mm256_cmp_ps(_mm256_mul_ps(rs, rs), _mm256_mul_ps(_mm256_set1_ps(0.5869f), _mm256_mul_ps(r2, projected)), _CMP_GT_OQ)));
        const __m256 negative_side = _mm256_andnot_ps(_mm256_cmp_ps(rs, zero, _CMP_GT_OQ), _mm256_set1_ps(-0.0f));
        const __m256 wt = select8(fits, _mm256_xor_ps(angle, negative_side),
                                  _mm256_set1_ps(std::numeric_limits<float>::quiet_NaN()));
        // x y z w per lane: after the per-half transpose, register j holds lane j (low half) and j + 4 (high).
        __m256 q[4];
        transpose_halves(so.x, so.y, so.z, wt, q[0], q[1], q[2], q[3]);
        for (int j = 0; j < 4; ++j) {
            _mm_storeu_ps(&out[3 * (t + std::size_t(j)) + std::size_t(k)].x, _mm256_castps256_ps128(q[j]));
            _mm_storeu_ps(&out[3 * (t + std::size_t(j + 4)) + std::size_t(k)].x, _mm256_extractf128_ps(q[j], 1));
        }
    }
}

// triangles8 with triangles t .. t + 15 in AVX-512 lanes (F, DQ, CD, VL; no contraction, config.hpp): the same
// operations lane by lane, so the same bits. The loads and the stores run as two 8-lane halves, the corner
// angles in double lanes of eight (corner_angle16). Called only where cpu_has_avx512().
TSPACE_AVX512_REGION_BEGIN
TSPACE_TARGET_AVX512 TSPACE_INLINE __m512 join16(__m256 lo, __m256 hi) { return _mm512_insertf32x8(_mm512_castps256_ps512(lo), hi, 1); }
TSPACE_TARGET_AVX512 TSPACE_INLINE Avx16x3 join16(const Avx3& lo, const Avx3& hi) {
    return {join16(lo.x, hi.x), join16(lo.y, hi.y), join16(lo.z, hi.z)};
}
TSPACE_TARGET_AVX512 TSPACE_INLINE __m256 half16(__m512 v, int h) {
    return h ? _mm512_extractf32x8_ps(v, 1) : _mm512_castps512_ps256(v);
}
TSPACE_TARGET_AVX512 TSPACE_INLINE __mmask16 not_zero16(__m512 x) {
    return _mm512_cmp_ps_mask(_mm512_abs_ps(x), _mm512_set1_ps(FLT_MIN), _CMP_GT_OQ);
}
TSPACE_TARGET_AVX512 TSPACE_INLINE __mmask16 same16(const Avx16x3& a, const Avx16x3& b) {
    return _mm512_cmp_ps_mask(a.x, b.x, _CMP_EQ_OQ) & _mm512_cmp_ps_mask(a.y, b.y, _CMP_EQ_OQ) & _mm512_cmp_ps_mask(a.z, b.z, _CMP_EQ_OQ);
}
TSPACE_TARGET_AVX512 TSPACE_INLINE __mmask16 unit16(__m512 l2) {
    return _mm512_cmp_ps_mask(l2, _mm512_set1_ps(0.9999f), _CMP_GT_OQ) & _mm512_cmp_ps_mask(l2, _mm512_set1_ps(1.0001f), _CMP_LT_OQ);
}
TSPACE_TARGET_AVX512 TSPACE_INLINE Avx16x3 project16(const Avx16x3& v, const Avx16x3& n) {
    const Avx16x3 p = sub16(v, scale16(n, dot16(n, v)));
    const __mmask16 nonzero = not_zero16(p.x) | not_zero16(p.y) | not_zero16(p.z);
    const Avx16x3 q = scale16(p, _mm512_div_ps(_mm512_set1_ps(1.0f), _mm512_sqrt_ps(dot16(p, p))));
    return {_mm512_mask_blend_ps(nonzero, p.x, q.x), _mm512_mask_blend_ps(nonzero, p.y, q.y), _mm512_mask_blend_ps(nonzero, p.z, q.z)};
}

// acos4d in eight lanes with its Horner steps and the final y + y z P fused (AVX-512 F has FMA; the header's
// no-contraction rule keeps the compiler from fusing, not this): one rounding per step instead of two, so its
// error bound is no larger than acos4d's and the rounding guard's premise holds. The doubles may differ
// from acos4d's in their last bits; the floats the guard lets through cannot (the test over every float holds
// both to the C library's). About 2 % of a mikktspace call faster on Zen 5 than the unfused steps.
TSPACE_TARGET_AVX512 TSPACE_INLINE __m512d acos8d(__m512d x) {
    const __m512d half = _mm512_set1_pd(0.5);
    const __m512d a = _mm512_abs_pd(x);
    const __mmask8 big = _mm512_cmp_pd_mask(a, half, _CMP_GT_OQ);
    const __m512d z_big = _mm512_mul_pd(_mm512_sub_pd(_mm512_set1_pd(1.0), a), half);
    const __m512d z = _mm512_mask_blend_pd(big, _mm512_mul_pd(a, a), z_big);
    const __m512d y = _mm512_mask_blend_pd(big, a, _mm512_sqrt_pd(z_big));
    __m512d p = _mm512_set1_pd(kAcosP[10]);
    for (int i = 9; i >= 0; --i) p = _mm512_fmadd_pd(p, z, _mm512_set1_pd(kAcosP[i]));
    const __m512d asin_y = _mm512_fmadd_pd(_mm512_mul_pd(y, z), p, y);
    const __m512d small_r = _mm512_sub_pd(_mm512_set1_pd(1.5707963267948966), _mm512_xor_pd(asin_y, _mm512_and_pd(_mm512_set1_pd(-0.0), x)));
    const __m512d twice = _mm512_add_pd(asin_y, asin_y);
    const __m512d big_r = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(x, _mm512_setzero_pd(), _CMP_LT_OQ), twice,
                                               _mm512_sub_pd(_mm512_set1_pd(3.141592653589793), twice));
    return _mm512_mask_blend_pd(big, small_r, big_r);
}

// corner_angle8 in sixteen lanes (acos8d, the same rounding guard): the same floats.
TSPACE_TARGET_AVX512 TSPACE_INLINE __mmask16 rounding_sure8(__m512d r) {
    const __m512i dropped = _mm512_and_si512(_mm512_castpd_si512(r), _mm512_set1_epi64(kDroppedMask));
    const __m512i from_half = _mm512_abs_epi64(_mm512_sub_epi64(dropped, _mm512_set1_epi64(kDroppedHalf)));
    return __mmask16(_mm512_cmpgt_epi64_mask(from_half, _mm512_set1_epi64(kGuardUlps)) & _mm512_cmp_pd_mask(r, r, _CMP_ORD_Q));
}
TSPACE_TARGET_AVX512 TSPACE_INLINE __m512 corner_angle16(__m512 c) {
    const __m512d r0 = acos8d(_mm512_cvtps_pd(half16(c, 0))), r1 = acos8d(_mm512_cvtps_pd(half16(c, 1)));
    const __m512 r = join16(_mm512_cvtpd_ps(r0), _mm512_cvtpd_ps(r1));
    const __mmask16 sure = __mmask16(rounding_sure8(r0) | rounding_sure8(r1) << 8);
    if (sure == 0xFFFF) return r;
    alignas(64) float lanes[16], in[16];
    _mm512_store_ps(lanes, r);
    _mm512_store_ps(in, c);
    settle_angles(in, lanes, sure, 16);
    return _mm512_load_ps(lanes);
}

// corner_angle16 from and to memory (for tests).
TSPACE_TARGET_AVX512 inline void store_corner_angle16(const float* cosine, float* angle) {
    _mm512_storeu_ps(angle, corner_angle16(_mm512_loadu_ps(cosine)));
}

TSPACE_TARGET_AVX512 inline void triangles16(const Mesh& m, std::size_t t, std::uint8_t* flags, glm::vec4* out, Report& r) {
    alignas(64) std::uint32_t v[48];  // v[3 l + k]: corner k of triangle t + l; triangles t + 8 .. t + 15 from v + 24
    if (const std::uint32_t* u32 = m.u32_vertices())
        std::memcpy(v, u32 + 3 * t, sizeof v);  // (the common layout: no per-element index dispatch)
    else
        for (int l = 0; l < 16; ++l)
            for (int k = 0; k < 3; ++k) v[3 * l + k] = m.vertex(t + std::size_t(l), k);
    const char* pos = static_cast<const char*>(m.in.positions.data);
    const char* uv = static_cast<const char*>(m.in.uvs.data);
    const char* nrm = static_cast<const char*>(m.in.normals.data);
    const std::size_t ps = m.in.positions.step(), us = m.in.uvs.step(), ns = m.in.normals.step(), nv = m.in.vertex_count;
    // No vertex of the block is a stream's last (the common case): every float3 is one 16-byte load.
    const __m512i highest = _mm512_max_epu32(_mm512_max_epu32(_mm512_load_si512(v), _mm512_load_si512(v + 16)), _mm512_load_si512(v + 32));
    const bool overread = std::size_t(_mm512_reduce_max_epu32(highest)) + 1 < nv;
    Avx16x3 p[3];
    __m512 u[3], w[3];
    for (int k = 0; k < 3; ++k) {
        p[k] = join16(gather8_float3(pos, ps, nv, v + k, overread), gather8_float3(pos, ps, nv, v + 24 + k, overread));
        __m256 u0, w0, u1, w1;
        gather8_float2(uv, us, v + k, u0, w0);
        gather8_float2(uv, us, v + 24 + k, u1, w1);
        u[k] = join16(u0, u1);
        w[k] = join16(w0, w1);
    }
    const unsigned degenerate = same16(p[0], p[1]) | same16(p[0], p[2]) | same16(p[1], p[2]);
    const __m512 t21x = _mm512_sub_ps(u[1], u[0]), t21y = _mm512_sub_ps(w[1], w[0]);
    const __m512 t31x = _mm512_sub_ps(u[2], u[0]), t31y = _mm512_sub_ps(w[2], w[0]);
    const Avx16x3 d1 = sub16(p[1], p[0]), d2 = sub16(p[2], p[0]);
    const __m512 area = _mm512_sub_ps(_mm512_mul_ps(t21x, t31y), _mm512_mul_ps(t21y, t31x));
    const Avx16x3 os = sub16(scale16(d1, t31y), scale16(d2, t21y));
    const __m512 minus_t31x = _mm512_xor_ps(t31x, _mm512_set1_ps(-0.0f));
    const Avx16x3 ot = {_mm512_add_ps(_mm512_mul_ps(minus_t31x, d1.x), _mm512_mul_ps(t21x, d2.x)),
                        _mm512_add_ps(_mm512_mul_ps(minus_t31x, d1.y), _mm512_mul_ps(t21x, d2.y)),
                        _mm512_add_ps(_mm512_mul_ps(minus_t31x, d1.z), _mm512_mul_ps(t21x, d2.z))};
    const __mmask16 orient = _mm512_cmp_ps_mask(area, _mm512_setzero_ps(), _CMP_GT_OQ);
    const __mmask16 has_area = not_zero16(area);
    const __m512 abs_area = _mm512_abs_ps(area);
    const __m512 len_os = _mm512_sqrt_ps(dot16(os, os)), len_ot = _mm512_sqrt_ps(dot16(ot, ot));
    const __m512 sign = _mm512_mask_blend_ps(orient, _mm512_set1_ps(-1.0f), _mm512_set1_ps(1.0f));
    const __mmask16 use_os = has_area & not_zero16(len_os), use_ot = has_area & not_zero16(len_ot);
    const Avx16x3 os_unit = scale16(os, _mm512_div_ps(sign, len_os)), ot_unit = scale16(ot, _mm512_div_ps(sign, len_ot));
    const Avx16x3 dos = {_mm512_maskz_mov_ps(use_os, os_unit.x), _mm512_maskz_mov_ps(use_os, os_unit.y), _mm512_maskz_mov_ps(use_os, os_unit.z)};
    const Avx16x3 dot_ = {_mm512_maskz_mov_ps(use_ot, ot_unit.x), _mm512_maskz_mov_ps(use_ot, ot_unit.y), _mm512_maskz_mov_ps(use_ot, ot_unit.z)};
    const __mmask16 good_mags = not_zero16(_mm512_div_ps(len_os, abs_area)) & not_zero16(_mm512_div_ps(len_ot, abs_area));
    // triangle_flags for the 16 lanes at once: the same bytes and counts.
    const __mmask16 any = __mmask16(~(has_area & good_mags)), healthy = __mmask16(~degenerate);
    const __m512i flag_words = _mm512_or_epi32(
        _mm512_or_epi32(_mm512_maskz_mov_epi32(__mmask16(degenerate), _mm512_set1_epi32(kDegenerate)),
                        _mm512_maskz_mov_epi32(healthy & any, _mm512_set1_epi32(kGroupWithAny))),
        _mm512_or_epi32(_mm512_maskz_mov_epi32(healthy & orient, _mm512_set1_epi32(kOrientPreserving)),
                        _mm512_maskz_mov_epi32(healthy, _mm512_set1_epi32(7 * kAssigned0))));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(flags + t), _mm512_cvtepi32_epi8(flag_words));
    r.position_degenerate += std::size_t(__builtin_popcount(degenerate & 0xFFFF));
    r.uv_degenerate += std::size_t(__builtin_popcount(unsigned(healthy & any)));
    const __m512 one = _mm512_set1_ps(1.0f), minus_one = _mm512_set1_ps(-1.0f);
    const __m512 lot = dot16(dot_, dot_);  // corner_fits' |ot|^2, the same for the three corners
    for (int k = 0; k < 3; ++k) {
        const Avx16x3 n = join16(gather8_float3(nrm, ns, nv, v + k, overread), gather8_float3(nrm, ns, nv, v + 24 + k, overread));
        const Avx16x3 so = project16(dos, n);
        const Avx16x3 e1 = project16(sub16(p[k == 0 ? 2 : k - 1], p[k]), n), e2 = project16(sub16(p[k == 2 ? 0 : k + 1], p[k]), n);
        __m512 c = dot16(e1, e2);
        c = _mm512_mask_blend_ps(_mm512_cmp_ps_mask(c, one, _CMP_GT_OQ), c, one);
        c = _mm512_mask_blend_ps(_mm512_cmp_ps_mask(c, minus_one, _CMP_LT_OQ), c, minus_one);
        const __m512 angle = corner_angle16(c);
        const __m512 lso = dot16(so, so), n2 = dot16(n, n), h = dot16(so, n), g = dot16(dot_, n);
        const Avx16x3 rr = {_mm512_sub_ps(_mm512_mul_ps(n.y, so.z), _mm512_mul_ps(n.z, so.y)),
                            _mm512_sub_ps(_mm512_mul_ps(n.z, so.x), _mm512_mul_ps(n.x, so.z)),
                            _mm512_sub_ps(_mm512_mul_ps(n.x, so.y), _mm512_mul_ps(n.y, so.x))};
        const __m512 r2 = dot16(rr, rr), rs = dot16(dot_, rr);
        const __m512 projected = _mm512_add_ps(lot, _mm512_mul_ps(_mm512_mul_ps(g, g), _mm512_sub_ps(n2, _mm512_set1_ps(2.0f))));
        const __mmask16 fits =
            unit16(lso) & unit16(lot) & _mm512_cmp_ps_mask(n2, _mm512_set1_ps(1e-30f), _CMP_GT_OQ) &
            _mm512_cmp_ps_mask(n2, _mm512_set1_ps(1e30f), _CMP_LT_OQ) &
            _mm512_cmp_ps_mask(_mm512_mul_ps(h, h), _mm512_mul_ps(_mm512_set1_ps(0.001f), n2), _CMP_LE_OQ) &
            _mm512_cmp_ps_mask(projected, _mm512_set1_ps(0.01f), _CMP_GT_OQ) &
            _mm512_cmp_ps_mask(_mm512_mul_ps(rs, rs), _mm512_mul_ps(_mm512_set1_ps(0.5869f), _mm512_mul_ps(r2, projected)), _CMP_GT_OQ);
        const __mmask16 positive_side = _mm512_cmp_ps_mask(rs, _mm512_setzero_ps(), _CMP_GT_OQ);
        const __m512 signed_angle = _mm512_mask_xor_ps(angle, __mmask16(~positive_side), angle, _mm512_set1_ps(-0.0f));
        const __m512 wt = _mm512_mask_blend_ps(fits, _mm512_set1_ps(std::numeric_limits<float>::quiet_NaN()), signed_angle);
        for (int half = 0; half < 2; ++half) {  // x y z w per lane, as triangles8 stores them
            __m256 q[4];
            transpose_halves(half16(so.x, half), half16(so.y, half), half16(so.z, half), half16(wt, half), q[0], q[1], q[2], q[3]);
            const std::size_t tb = t + 8 * std::size_t(half);
            for (int j = 0; j < 4; ++j) {
                _mm_storeu_ps(&out[3 * (tb + std::size_t(j)) + std::size_t(k)].x, _mm256_castps256_ps128(q[j]));
                _mm_storeu_ps(&out[3 * (tb + std::size_t(j + 4)) + std::size_t(k)].x, _mm256_extractf128_ps(q[j], 1));
            }
        }
    }
}
TSPACE_AVX512_REGION_END
#endif

// The common vertex without a fan or a walk: when all its triangles have one orientation and none groups
// with anything, its edges at the vertex pair one to one (each neighbouring vertex is the far end of at most
// one outgoing and one incoming edge, so the reference's pairing has no choice to make) into a single cycle or
// path, and every member corner fits (corner_fits: then no pair can fail the subgroup test), make_group would
// gather every incident corner into one group with no subgroup split. Its frame is then the angle-weighted
// sum of the projected tangent derivatives in ascending triangle order, as FrameSum sums them; only the
// tangent reaches a triangle's output. Returns false, having written nothing, for any other vertex
// (make_group's). corners: the vertex's incidence list (3 t + k, ascending), n entries, whose output slots
// hold corner_data(); corner_id: welded vertex per corner. Triangle meshes only.
// Bit b set where prev[b] == x, b < n <= 16 (prev has 16 readable entries).
inline unsigned link_matches(std::uint32_t x, const std::uint32_t* prev, std::size_t n) {
    unsigned bits = 0;
#if TSPACE_HAVE_SSE2
    const __m128i k = _mm_set1_epi32(int(x));
    for (std::size_t b = 0; b < n; b += 4) {
        const __m128i eq = _mm_cmpeq_epi32(k, _mm_loadu_si128(reinterpret_cast<const __m128i*>(prev + b)));
        bits |= unsigned(_mm_movemask_ps(_mm_castsi128_ps(eq))) << b;
    }
    return bits & ((1u << n) - 1);
#else
    for (std::size_t b = 0; b < n; ++b) bits |= unsigned(prev[b] == x) << b;
    return bits;
#endif
}

// The writes of an accepted one-group vertex (one_group_vertex, one_group_vertex8, flush_one_groups): its
// frame in each entry's slot. (The triangle pass set its corners' assigned bits: see refuse_vertex.)
inline void write_one_group(const V3& tangent, const std::uint8_t* flags, const std::uint32_t* corners, std::size_t n, glm::vec4* out) {
    const glm::vec4 frame(tangent.x, tangent.y, tangent.z, load(flags[corners[0] / 3]) & kOrientPreserving ? 1.0f : -1.0f);
    for (std::size_t a = 0; a < n; ++a) out[corners[a]] = frame;
}

inline bool one_group_vertex(const std::uint8_t* flags, const std::uint32_t* corner_id, const std::uint32_t* corners, std::size_t n,
                             float thres_cos, glm::vec4* out, FrameTally& tally) {
    constexpr std::size_t kMax = 16;  // larger fans (rare) take make_group
    if (n == 0 || n > kMax || !(thres_cos <= -0.99995f)) return false;
    std::uint32_t next[kMax], prev[kMax] = {};  // (link_matches reads prev in blocks of four)
    const std::uint8_t f0 = load(flags[corners[0] / 3]);
    unsigned mixed = 0;  // any group-with-anything triangle or a change of orientation
    for (std::size_t a = 0; a < n; ++a) {
        const std::uint32_t c = corners[a], t = c / 3, k = c - 3 * t;
        const std::uint8_t f = load(flags[t]);
        mixed |= (f & kGroupWithAny) | ((f ^ f0) & kOrientPreserving);
        next[a] = corner_id[k == 2 ? c - 2 : c + 1];
        prev[a] = corner_id[k == 0 ? c + 2 : c - 1];
    }
    if (mixed) return false;
    // Pairing: entry a's outgoing edge meets entry b's incoming one when next[a] == prev[b]. The walk below
    // accepts only if these links, followed from the lowest entry without a predecessor (entry 0 if all have
    // one), visit all n entries once and then end (a path) or return to entry 0 (a cycle). Then no two
    // entries share a next vertex (they would share a successor) or a prev vertex (both would count as
    // having the predecessor, one of them falsely), so the reference's pairing had no choice to make.
    // succ: entry a's successor (the highest b with next[a] == prev[b], if bit a of has_succ) in bits 4 a ..
    // 4 a + 3, so the walk steps through registers, not memory.
    std::uint64_t succ = 0;
    unsigned has_pred = 0, has_succ = 0;
    for (std::size_t a = 0; a < n; ++a) {
        const unsigned matches = link_matches(next[a], prev, n);
        has_pred |= matches;
        has_succ |= unsigned(matches != 0) << a;
        succ |= std::uint64_t(matches ? 31 - __builtin_clz(matches) : 0) << (4 * a);
    }
    const unsigned starts = ((1u << n) - 1) & ~has_pred;
    std::size_t at = starts ? std::size_t(__builtin_ctz(starts)) : 0, visited = 0;
    do {
        ++visited;
        at = has_succ >> at & 1 ? std::size_t(succ >> (4 * at) & 15) : kMax;
    } while (at < n && visited < n && !(at == 0 && !starts));
    if (visited != n) return false;
    if (starts ? at < n : at != 0) return false;  // a path must end, a cycle must close after n steps

    // The weighted sum of the members' projected os (x y z of each slot, weight |w|) in entry order, each
    // coordinate the scalar sum's operations (SSE lanes are independent IEEE operations).
    const glm::vec4 first = out[corners[0]];
    const V3 os0{first.x, first.y, first.z};
    const bool negative = std::signbit(first.w);
    V3 sum_os{0, 0, 0};
#if TSPACE_HAVE_SSE2
    __m128 sum = _mm_setzero_ps();
    for (std::size_t a = 0; a < n; ++a) {
        const __m128 d = _mm_loadu_ps(&out[corners[a]].x);
        const float w = _mm_cvtss_f32(_mm_shuffle_ps(d, d, _MM_SHUFFLE(3, 3, 3, 3)));
        const __m128 m = _mm_mul_ps(d, _mm_setr_ps(os0.x, os0.y, os0.z, 0.0f));
        const float along = _mm_cvtss_f32(_mm_add_ss(_mm_add_ss(m, _mm_shuffle_ps(m, m, 1)), _mm_movehl_ps(m, m)));
        if (std::isnan(w) || std::signbit(w) != negative || !(along > 0.7072f)) return false;
        sum = _mm_add_ps(sum, _mm_mul_ps(_mm_set1_ps(std::fabs(w)), d));
    }
    alignas(16) float lanes[4];
    _mm_store_ps(lanes, sum);
    sum_os = {lanes[0], lanes[1], lanes[2]};
#else
    for (std::size_t a = 0; a < n; ++a) {
        const glm::vec4 d = out[corners[a]];
        const V3 os{d.x, d.y, d.z};
        if (std::isnan(d.w) || std::signbit(d.w) != negative || !(dot(os, os0) > 0.7072f)) return false;
        sum_os = add(sum_os, scale(std::fabs(d.w), os));
    }
#endif
    const V3 t = not_zero(sum_os) ? normalize(sum_os) : sum_os;
    write_one_group(t, flags, corners, n, out);
    tally.add(t, n);
    return true;
}

// A vertex the shortcut refused. The triangle pass sets each good triangle's three assigned bits (where the
// shortcut does not run, as for quads, they are cleared after it), and a refused vertex clears its corners'
// bits here, so the bits left clear are exactly the corners make_group has to group, and an accepted vertex
// writes no flag byte (its read-modify-writes of them were ~5 % of a call). kShared: atomically, as the
// parallel path's threads share triangles.
template <bool kShared>
inline void refuse_vertex(std::uint8_t* flags, const std::uint32_t* corners, std::size_t n) {
    for (std::size_t a = 0; a < n; ++a) {
        const std::uint32_t c = corners[a], t = c / 3;
        clear_bits<kShared>(flags[t], std::uint8_t(kAssigned0 << (c - 3 * t)));
    }
}

#if TSPACE_HAVE_AVX2_DISPATCH
// one_group_vertex for n <= 8 entries, one AVX-512 lane (F, DQ, CD, VL) per entry: the same acceptance and the
// same sum in the same order, so the same bits and the same vertices. Called only where cpu_has_avx512().
// The walk's acceptance as a set test: the walk accepts exactly when no two entries share a next vertex or a
// prev vertex and the links next[a] == prev[b] join all n entries into one path or one cycle (a shared next
// or prev vertex makes it revisit an entry, see a second start or stop early). vpconflictd over the 16 lanes
// (next, prev) finds the shared vertices and each entry's predecessor at once; pointer doubling (three
// rounds reach 2^3 = 8 entries back) then gives each entry the set of entries on its backward chain, and
// one component holds all n exactly when some entry's chain does.
TSPACE_AVX512_REGION_BEGIN
// Triangle t's three welded ids in dwords 0-2 (a masked load: it never reads past the last triangle's).
TSPACE_TARGET_AVX512 TSPACE_INLINE __m128i triangle_ids(const std::uint32_t* corner_id, std::uint32_t t) {
    return _mm_maskz_loadu_epi32(0x7, corner_id + 3 * std::size_t(t));
}
// one_group_sum8 is the test and the sum (x y z of `sum`); the frame is written by one_group_vertex8 at once,
// or by flush_one_groups for 16 vertices at a time.
TSPACE_TARGET_AVX512 TSPACE_INLINE bool one_group_sum8(const std::uint8_t* flags, const std::uint32_t* corner_id, const std::uint32_t* corners,
                                                       std::size_t n, const glm::vec4* out, __m128& sum) {
    assert(n >= 1 && n <= 8);
    const __mmask8 valid = __mmask8((1u << n) - 1);
    const __m256i one = _mm256_set1_epi32(1), two = _mm256_set1_epi32(2);
    // Lanes >= n repeat entry 0: a slot only this vertex writes (the parallel path's other thread writes others).
    const __m256i c = _mm256_mask_loadu_epi32(_mm256_set1_epi32(int(corners[0])), valid, corners);
    // t = c / 3 = (c * 0xAAAAAAAB) >> 33, from the 64-bit products of the even and the odd lanes.
    const __m256i magic = _mm256_set1_epi32(int(0xAAAAAAABu));
    const __m256i t_even = _mm256_srli_epi64(_mm256_mul_epu32(c, magic), 33);
    const __m256i t_odd = _mm256_srli_epi64(_mm256_mul_epu32(_mm256_srli_epi64(c, 32), magic), 33);
    const __m256i t = _mm256_or_si256(t_even, _mm256_slli_epi64(t_odd, 32));
    const __m256i k = _mm256_sub_epi32(c, _mm256_add_epi32(t, _mm256_add_epi32(t, t)));
    const __mmask8 k0 = _mm256_cmpeq_epi32_mask(k, _mm256_setzero_si256()), k2 = _mm256_cmpeq_epi32_mask(k, two);
    const __m256i next_c = _mm256_mask_sub_epi32(_mm256_add_epi32(c, one), k2, c, two);
    const __m256i prev_c = _mm256_mask_add_epi32(_mm256_sub_epi32(c, one), k0, c, two);
    alignas(32) std::uint32_t slot[8], tri[8];
    _mm256_store_si256(reinterpret_cast<__m256i*>(slot), c);
    _mm256_store_si256(reinterpret_cast<__m256i*>(tri), t);
    // The next and prev corners' welded ids from one masked load of each entry's triangle (ids 3t .. 3t + 2,
    // for the last triangle perhaps the end of the caller's index buffer), entry a's at dwords 4a .. 4a + 2 of
    // two registers, picked by one two-table permute: next in lanes 0-7, prev in 8-15. (Two 8-lane gathers of
    // the same ids took a quarter of this function's time.)
    // (Loads named one by one: as an array GCC stores them to the stack and reloads them.)
    // (No lambda: Clang gives lambdas no target attribute, and the masked load is AVX-512 VL.)
    const __m128i id0 = triangle_ids(corner_id, tri[0]), id1 = triangle_ids(corner_id, tri[1]), id2 = triangle_ids(corner_id, tri[2]);
    const __m128i id3 = triangle_ids(corner_id, tri[3]), id4 = triangle_ids(corner_id, tri[4]), id5 = triangle_ids(corner_id, tri[5]);
    const __m128i id6 = triangle_ids(corner_id, tri[6]), id7 = triangle_ids(corner_id, tri[7]);
    const __m512i table_lo = _mm512_inserti64x4(_mm512_castsi256_si512(_mm256_set_m128i(id1, id0)), _mm256_set_m128i(id3, id2), 1);
    const __m512i table_hi = _mm512_inserti64x4(_mm512_castsi256_si512(_mm256_set_m128i(id5, id4)), _mm256_set_m128i(id7, id6), 1);
    const __m256i first = _mm256_sub_epi32(c, k), entry_base = _mm256_setr_epi32(0, 4, 8, 12, 16, 20, 24, 28);
    const __m512i pick = _mm512_inserti64x4(_mm512_castsi256_si512(_mm256_add_epi32(entry_base, _mm256_sub_epi32(next_c, first))),
                                            _mm256_add_epi32(entry_base, _mm256_sub_epi32(prev_c, first)), 1);
    const __m512i next_prev = _mm512_permutex2var_epi32(table_lo, pick, table_hi);

    // Lane j of conflict() has bit i set where lane i < j holds the same value: bits 0-7 of a next lane are
    // earlier next lanes, of a prev lane b the entries a with next[a] == prev[b] (lanes >= n, which repeat
    // entry 0, masked off).
    const __m512i conflicts = _mm512_conflict_epi32(next_prev);
    const __m512i same_stream = _mm512_inserti64x4(_mm512_set1_epi32(0xFF), _mm256_set1_epi32(0xFF00), 1);
    const __mmask16 shared = _mm512_test_epi32_mask(conflicts, same_stream) & __mmask16(valid | valid << 8);
    const __m256i links = _mm256_and_si256(_mm512_extracti64x4_epi64(conflicts, 1), _mm256_set1_epi32(valid));
    const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
    const __mmask8 has_pred = _mm256_test_epi32_mask(links, links);
    __m256i pred = _mm256_mask_sub_epi32(lane, has_pred, _mm256_set1_epi32(31), _mm256_lzcnt_epi32(links));  // else itself
    __m256i chain = _mm256_sllv_epi32(one, lane);
    for (int round = 0; round < 3; ++round) {
        chain = _mm256_or_si256(chain, _mm256_permutexvar_epi32(pred, chain));
        pred = _mm256_permutexvar_epi32(pred, pred);
    }
    const bool one_component = (_mm256_cmpeq_epi32_mask(chain, _mm256_set1_epi32(valid)) & valid) != 0;

    // Flag bytes one per byte of a word (lanes >= n read entry 0's): any group-with-anything triangle or a
    // change of orientation refuses the vertex.
    // (Written out, as the loads below: GCC -O2 keeps an eight-step loop here.)
    const auto flag = [&](int a) { return std::uint64_t(load(flags[tri[a]])) << (8 * a); };
    const std::uint64_t f = flag(0) | flag(1) | flag(2) | flag(3) | flag(4) | flag(5) | flag(6) | flag(7);
    constexpr std::uint64_t kBytes = 0x0101010101010101ull;
    const std::uint64_t mixed = ((f & (kGroupWithAny * kBytes)) | ((f ^ (f & 0xFF) * kBytes) & (kOrientPreserving * kBytes))) &
                                (~std::uint64_t(0) >> (64 - 8 * n));

    // The slots (x y z w each) and their columns: every member fits, has member 0's side and os within 45
    // degrees of member 0's (one_group_vertex's tests, the same float operations).
    // (Named one by one: as an array indexed by a < n below, GCC kept them on the stack.)
    const auto slot_row = [&](int a) { return _mm_loadu_ps(&out[slot[a]].x); };
    const __m128 d0 = slot_row(0), d1 = slot_row(1), d2 = slot_row(2), d3 = slot_row(3);
    const __m128 d4 = slot_row(4), d5 = slot_row(5), d6 = slot_row(6), d7 = slot_row(7);
    __m256 x, y, z, w;
    transpose_halves(_mm256_set_m128(d4, d0), _mm256_set_m128(d5, d1), _mm256_set_m128(d6, d2), _mm256_set_m128(d7, d3), x, y, z, w);
    const __m256 along = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(x, _mm256_broadcastss_ps(_mm_set_ss(_mm_cvtss_f32(d0)))),
                                                     _mm256_mul_ps(y, _mm256_broadcastss_ps(_mm_shuffle_ps(d0, d0, 1)))),
                                       _mm256_mul_ps(z, _mm256_broadcastss_ps(_mm_movehl_ps(d0, d0))));
    const __m256i w_bits = _mm256_castps_si256(w);
    const __mmask8 refused = (_mm256_cmp_ps_mask(along, _mm256_set1_ps(0.7072f), _CMP_NGT_UQ) | _mm256_cmp_ps_mask(w, w, _CMP_UNORD_Q) |
                              _mm256_movepi32_mask(_mm256_xor_si256(w_bits, _mm256_broadcastd_epi32(_mm256_castsi256_si128(w_bits))))) &
                             valid;
    if (mixed || shared || !one_component || refused) return false;

    // The weighted sum in entry order, each coordinate the scalar sum's operations (SSE lanes are IEEE), over
    // all eight rows with weight 0 past n: a sum from +0 is never -0, and adding the +-0 of a zero weight times
    // a finite row (lanes >= n repeat entry 0's, which passed) leaves every other value as it is.
    alignas(32) float weight[8];
    _mm256_store_ps(weight, _mm256_maskz_mov_ps(valid, _mm256_andnot_ps(_mm256_set1_ps(-0.0f), w)));
    const auto term = [&](int a, __m128 row) { return _mm_mul_ps(_mm_set1_ps(weight[a]), row); };
    sum = _mm_add_ps(_mm_setzero_ps(), term(0, d0));
    sum = _mm_add_ps(sum, term(1, d1));
    sum = _mm_add_ps(sum, term(2, d2));
    sum = _mm_add_ps(sum, term(3, d3));
    sum = _mm_add_ps(sum, term(4, d4));
    sum = _mm_add_ps(sum, term(5, d5));
    sum = _mm_add_ps(sum, term(6, d6));
    sum = _mm_add_ps(sum, term(7, d7));
    return true;
}

TSPACE_TARGET_AVX512 inline bool one_group_vertex8(const std::uint8_t* flags, const std::uint32_t* corner_id, const std::uint32_t* corners,
                                                   std::size_t n, glm::vec4* out, FrameTally& tally) {
    __m128 sum;
    if (!one_group_sum8(flags, corner_id, corners, n, out, sum)) return false;
    alignas(16) float lanes[4];
    _mm_store_ps(lanes, sum);
    const V3 sum_os{lanes[0], lanes[1], lanes[2]};
    const V3 tangent = not_zero(sum_os) ? normalize(sum_os) : sum_os;
    write_one_group(tangent, flags, corners, n, out);
    tally.add(tangent, n);
    return true;
}

// One-group vertices accepted by one_group_sum8 whose frames are not written yet (one thread only): 16 sums
// normalised in lanes (normalize()'s operations, as project16 does them) take the latency of the square root
// and division off each vertex. Nothing reads a pending vertex's slots before the flush (they are its own).
struct OneGroupBatch {
    __m128 sum[16];
    const std::uint32_t* corners[16];
    std::uint32_t n[16];
    unsigned count = 0;
};
TSPACE_TARGET_AVX512 inline void flush_one_groups(OneGroupBatch& b, const std::uint8_t* flags, glm::vec4* out, FrameTally& tally) {
    for (unsigned i = b.count; i < 16; ++i) b.sum[i] = _mm_setzero_ps();
    // Rows j: sums j, 4 + j, 8 + j, 12 + j; the 4 x 4 transpose in each 128-bit lane gives lane i = sum i.
    __m512 r[4];
    for (int j = 0; j < 4; ++j)
        r[j] = _mm512_insertf32x4(_mm512_insertf32x4(_mm512_insertf32x4(_mm512_castps128_ps512(b.sum[j]), b.sum[4 + j], 1), b.sum[8 + j], 2),
                                  b.sum[12 + j], 3);
    const __m512 t0 = _mm512_unpacklo_ps(r[0], r[1]), t1 = _mm512_unpacklo_ps(r[2], r[3]);
    const __m512 t2 = _mm512_unpackhi_ps(r[0], r[1]), t3 = _mm512_unpackhi_ps(r[2], r[3]);
    const Avx16x3 s{_mm512_shuffle_ps(t0, t1, _MM_SHUFFLE(1, 0, 1, 0)), _mm512_shuffle_ps(t0, t1, _MM_SHUFFLE(3, 2, 3, 2)),
                    _mm512_shuffle_ps(t2, t3, _MM_SHUFFLE(1, 0, 1, 0))};
    const __mmask16 nonzero = not_zero16(s.x) | not_zero16(s.y) | not_zero16(s.z);
    const Avx16x3 q = scale16(s, _mm512_div_ps(_mm512_set1_ps(1.0f), _mm512_sqrt_ps(dot16(s, s))));
    alignas(64) float x[16], y[16], z[16];
    _mm512_store_ps(x, _mm512_mask_blend_ps(nonzero, s.x, q.x));
    _mm512_store_ps(y, _mm512_mask_blend_ps(nonzero, s.y, q.y));
    _mm512_store_ps(z, _mm512_mask_blend_ps(nonzero, s.z, q.z));
    for (unsigned i = 0; i < b.count; ++i) {
        const V3 tangent{x[i], y[i], z[i]};
        write_one_group(tangent, flags, b.corners[i], b.n[i], out);
        tally.add(tangent, b.n[i]);
    }
    b.count = 0;
}
TSPACE_AVX512_REGION_END
#endif

// Whether one_group_vertex8 takes a fan of n entries (1 to 8, under one_group_vertex's threshold condition).
inline bool fits_vertex_lanes(std::size_t n, float thres_cos) { return n - 1 < 8 && thres_cos <= -0.99995f; }

// one_group_vertex8 where the caller has checked the CPU (avx512) and the fan fits its lanes, else one_group_vertex;
// a vertex both refuse is handed to make_group (refuse_vertex).
template <bool kShared>
inline bool one_group_vertex_lanes(bool avx512, std::uint8_t* flags, const std::uint32_t* corner_id, const std::uint32_t* corners,
                                   std::size_t n, float thres_cos, glm::vec4* out, FrameTally& tally) {
#if TSPACE_HAVE_AVX2_DISPATCH
    const bool accepted = avx512 && fits_vertex_lanes(n, thres_cos) ? one_group_vertex8(flags, corner_id, corners, n, out, tally)
                                                                     : one_group_vertex(flags, corner_id, corners, n, thres_cos, out, tally);
#else
    (void)avx512;
    const bool accepted = one_group_vertex(flags, corner_id, corners, n, thres_cos, out, tally);
#endif
    if (!accepted) refuse_vertex<kShared>(flags, corners, n);
    return accepted;
}

#if TSPACE_HAVE_AVX2_DISPATCH
TSPACE_AVX512_REGION_BEGIN
// The one-thread chunk loop's completed vertices done[0 .. count - 1] in AVX-512 code, so that one_group_sum8
// inlines instead of being called per vertex: a fan that fits the lanes is tested and summed there and its
// frame queued in `pending` (refused: make_group's, refuse_vertex), others take one_group_vertex_lanes.
// Returns how many vertices it accepted. Called only where cpu_has_avx512().
TSPACE_TARGET_AVX512 inline std::size_t one_group_vertices8(const std::uint32_t* done, std::size_t count, const std::uint32_t* incident,
                                                            const std::uint32_t* start, const std::uint32_t* end, std::uint8_t* flags,
                                                            const std::uint32_t* corner_id, float thres_cos, glm::vec4* out,
                                                            OneGroupBatch& pending, FrameTally& tally) {
    std::size_t accepted = 0;
    for (std::size_t i = 0; i < count; ++i) {
        const std::uint32_t v = done[i];
        const std::uint32_t* const list = incident + start[v];
        const std::size_t n = end[v] - start[v];
        if (!fits_vertex_lanes(n, thres_cos)) {
            accepted += one_group_vertex_lanes<false>(true, flags, corner_id, list, n, thres_cos, out, tally);
        } else if (one_group_sum8(flags, corner_id, list, n, out, pending.sum[pending.count])) {
            pending.corners[pending.count] = list;
            pending.n[pending.count] = std::uint32_t(n);
            ++accepted;
            if (++pending.count == 16) flush_one_groups(pending, flags, out, tally);
        } else {
            refuse_vertex<false>(flags, list, n);
        }
    }
    return accepted;
}
TSPACE_AVX512_REGION_END
#endif

// work(w) for every w < workers, w = 0 on the calling thread and the others on std::threads, joined. The
// shares are independent, so one the system gives no thread for runs on the calling thread, same output.
// `pool` holds the helpers while they run (a Workspace's, so its capacity is kept from call to call).
template <class Work>
void on_workers(unsigned workers, std::vector<HelperThread>& pool, Work&& work) {
    pool.clear();
    pool.reserve(workers);
    for (unsigned w = 1; w < workers; ++w) pool.emplace_back([&work](unsigned k) { work(k); }, w);
    work(0u);
    for (HelperThread& t : pool) t.join();
    pool.clear();
}

}  // namespace mikk

// The shares a call asking for `threads` (0 meaning 1) splits its triangle pass and grouping into: one per
// kMikkTrianglesPerThread triangles at most, kMikkMaxThreads at most, one with quads (mesh.hpp says why).
inline unsigned mikk_shares(unsigned threads, std::size_t triangles, bool quads) {
    const std::size_t by_size = std::max<std::size_t>(1, triangles / kMikkTrianglesPerThread);
    return quads ? 1u : unsigned(std::min<std::size_t>({std::max(threads, 1u), kMikkMaxThreads, by_size}));
}

// For tests: one_group_vertex can be switched off (every vertex then takes make_group) and its vertices
// counted, and the SSE lanes (triangles4, store_derivatives4) swapped for the scalar code they reproduce.
struct MikkShortcut {
    bool enabled = true;
    bool lanes = true;
    bool avx2 = true;  // with lanes: 8-triangle AVX2 blocks where the CPU has AVX2 (else 4-triangle SSE2 ones)
    bool avx512 = true;  // with avx2: 16-triangle AVX-512 blocks, and one_group_vertex8 for fans of up to 8
                         // corners, where the CPU has AVX-512 F, DQ, CD and VL
    std::size_t vertices = 0;  // out: vertices whose frame one_group_vertex wrote
};

// The reference welds corners, not vertices, and a NaN equals nothing: two corners of one input vertex that
// holds a NaN are two vertices to it. For an indexed mesh with such vertices, each stream corner's welded vertex
// into ids (nc entries): weld[v] where v holds no NaN, v for the first corner of a NaN vertex v and a new vertex
// number from nv on for each corner after it. weld is weld_vertices' with mark_nan (kWeldHasNan at a NaN
// vertex); a NaN vertex's entry then marks its first use. Returns how many vertex numbers there are; m.id reads
// ids from then on.
inline std::size_t nan_corner_ids(const MeshInput& in, std::vector<std::uint32_t>& weld, std::uint32_t* ids) {
    constexpr std::uint32_t kUsed = mikk::kWeldHasNan - 1;  // (no vertex number: nv < 2^30)
    std::size_t next = in.vertex_count;
    for (std::size_t c = 0, nc = in.corner_count(); c < nc; ++c) {
        const std::uint32_t v = in.corner_vertex(c);
        std::uint32_t id = weld[v];
        if (id == mikk::kWeldHasNan) {
            id = v;
            weld[v] = kUsed;
        } else if (id == kUsed) {
            id = std::uint32_t(next++);
        }
        ids[c] = id;
    }
    return next;
}

// Per-corner MikkTSpace frames for any triangle (or triangle + quad) input.
inline Report mikktspace_frames(const MeshInput& in, glm::vec4* corner_out, FaceSizes faces, Workspace& ws, unsigned threads = 1,
                                MikkShortcut* shortcut = nullptr) {
    using namespace mikk;
    Report r;
    const std::size_t nc = in.corner_count();
    if (empty_mesh(in) && !faces.count) return r;
    if (!streams_present(in) || (!corner_out && nc) || nc >= (std::size_t(1) << 32) / 4 || (!faces.sizes && nc % 3 != 0))
        return fail(Status::invalid_argument);
    if (const std::size_t bad = first_bad_corner(in); bad != SIZE_MAX) return fail(Status::index_out_of_range, bad / 3);

    Scratch& scratch = ws.mikk.get();
    scratch.tri_corner.clear(); scratch.tri_face.clear(); scratch.tri_vert.clear(); scratch.face_first.clear();
    Mesh m{in, scratch.tri_corner, scratch.tri_face, scratch.tri_vert, scratch.face_first, ws.mikk_weld, ws.mikk_derivatives, 0};
    if (faces.sizes) {
        // Quads: split as the reference splits them (quad_split).
        std::size_t c = 0;
        for (std::size_t f = 0; f < faces.count; ++f) {
            const int n = faces.sizes[f];
            if ((n != 3 && n != 4) || c + n > nc) return fail(Status::invalid_argument);
            m.face_first.push_back(std::uint32_t(c));
            auto tri = [&](int a, int b, int d) {
                m.tri_corner.insert(m.tri_corner.end(), {std::uint32_t(c + a), std::uint32_t(c + b), std::uint32_t(c + d)});
                m.tri_vert.insert(m.tri_vert.end(), {std::uint8_t(a), std::uint8_t(b), std::uint8_t(d)});
                m.tri_face.push_back(std::uint32_t(f));
            };
            if (n == 3) {
                tri(0, 1, 2);
            } else {
                const std::array<std::uint8_t, 6> split = quad_split(in, c);
                tri(split[0], split[1], split[2]);
                tri(split[3], split[4], split[5]);
            }
            c += std::size_t(n);
        }
        if (c != nc) return fail(Status::invalid_argument);
        // A mesh of triangles only needs none of this: keep the fast layout then.
        if (std::all_of(faces.sizes, faces.sizes + faces.count, [](std::uint8_t s) { return s == 3; })) {
            m.tri_corner.clear(); m.tri_vert.clear(); m.tri_face.clear(); m.face_first.clear();
        }
    }
    m.triangles = faces.sizes ? (m.has_quads() ? m.tri_face.size() : faces.count) : nc / 3;
    const std::size_t nt = m.triangles;
    r.triangle_count = nt;
    r.vertex_count = nc;
    // The shares of the triangle pass (and of the grouping, where it can split): mesh.hpp says how many.
    const unsigned pass_workers = mikk_shares(threads, nt, m.has_quads());
    // One GroupScratch per share (never fewer than before: their capacity is what is kept).
    if (scratch.groups.size() < pass_workers) scratch.groups.resize(pass_workers);
    scratch.groups[0].tally = FrameTally{};

    // (The weld's hashing splits on its own measure, the vertex count: threads only says whether it may.)
    // An indexed mesh with NaN vertices: per-corner vertex numbers (nan_corner_ids), ids past the input vertices
    // for the corners that the reference takes as vertices of their own (rare input: 4 bytes a corner, the
    // Workspace's, as for a mesh whose weld merges vertices). The weld marks the NaN vertices it finds for it.
    const bool indexed = in.indices.type != IndexType::none;
    const WeldCounts welded = weld_vertices(in, m.weld, ws.mikk_table, threads, indexed);
    const bool nan_ids = welded.nan_vertices && indexed;
    const bool weld_identity = welded.merged == 0 && !nan_ids;

    // Flags: degenerate (two equal positions), orientation, group-with-anything; the triangle pass writes each.
    std::vector<std::uint8_t>& flags = ws.corner_tag;
    flags.resize(nt);
    // Quads store each triangle's derivatives for make_group. Triangle meshes instead keep, per corner, its
    // welded vertex and (in its output slot) what one_group_vertex needs; make_group recomputes derivatives.
    // Where the weld is the identity, a triangle mesh's 32-bit indices are those ids, read where they are.
    std::vector<std::uint32_t>& corner_id_storage = ws.mikk_corner_id;
    const std::uint32_t* const u32 = m.u32_vertices();
    const bool ids_are_indices = u32 && weld_identity;
    if (m.has_quads()) {
        m.derivative.resize(2 * nt);
        corner_id_storage.resize(nan_ids ? nc : 0);  // (per stream corner: m.id's)
    } else {
        m.derivative.clear();
        corner_id_storage.resize(ids_are_indices ? 0 : nc);
    }
    std::uint32_t* const welded_ids = corner_id_storage.data();  // written by the counting pass below
    std::size_t vertex_numbers = in.vertex_count;  // welded vertices are numbered below this
    if (nan_ids) {  // (a triangle's corners are its stream corners: the ids are welded_ids already)
        vertex_numbers = nan_corner_ids(in, m.weld, welded_ids);
        m.corner_ids = welded_ids;
        if (ws.mikk_table.size() < 2 * vertex_numbers) ws.mikk_table.resize(2 * vertex_numbers);  // end[], last[] below
    }
    const std::uint32_t* const corner_id = ids_are_indices ? u32 : welded_ids;  // (unused for quads)
    auto id_of = [&](std::size_t t, int k) { return m.has_quads() ? m.id(t, k) : corner_id[3 * t + std::size_t(k)]; };

    // Corner incidence per welded vertex, ascending by triangle: entry = 3 t + k. Vertex v has room for all its
    // corners, start[v] .. start[v + 1], and its list is the corners of good triangles, start[v] .. end[v].
    // last[v] is its highest corner: once that corner's triangle is appended, the list is complete.
    std::vector<std::uint32_t>& start = ws.split_slot;
    std::vector<std::uint32_t>& incident = ws.class_of;
    const std::size_t nv = vertex_numbers;
    start.assign(nv + 1, 0);
    std::uint32_t* const end = ws.mikk_table.data();  // the weld table (at least 4 nv entries) is no longer needed
    std::uint32_t* const last = end + nv;
    if (ids_are_indices) {  // (most indexed meshes: neither a dependent load of weld[] nor a store per corner)
        for (std::size_t c = 0; c < 3 * nt; ++c) {
            const std::uint32_t v = u32[c];
            ++start[v + 1];
            last[v] = std::uint32_t(c);
        }
    } else if (u32 && !nan_ids) {  // (the common layout: no per-corner index dispatch)
        const std::uint32_t* weld = m.weld.data();
        for (std::size_t c = 0; c < 3 * nt; ++c) {
            const std::uint32_t v = weld[u32[c]];
            welded_ids[c] = v;
            ++start[v + 1];
            last[v] = std::uint32_t(c);
        }
    } else {
        for (std::size_t t = 0; t < nt; ++t)
            for (int k = 0; k < 3; ++k) {
                const std::uint32_t v = m.id(t, k);
                if (!m.has_quads() && !nan_ids) welded_ids[3 * t + std::size_t(k)] = v;
                ++start[v + 1];
                last[v] = std::uint32_t(3 * t + std::size_t(k));
            }
    }
    for (std::size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
    incident.resize(start[nv]);
    std::copy(start.begin(), start.end() - 1, end);
    auto append = [&](std::size_t t) {
        if (!(flags[t] & kDegenerate))
            for (int k = 0; k < 3; ++k) incident[end[id_of(t, k)]++] = std::uint32_t(3 * t + std::size_t(k));
    };

    const bool lanes = !shortcut || shortcut->lanes;
    (void)lanes;  // (read only where SSE exists)
#if TSPACE_HAVE_AVX2_DISPATCH
    const bool use_avx2 = (!shortcut || shortcut->avx2) && cpu_has_avx2();
    const bool use_avx512 = use_avx2 && (!shortcut || shortcut->avx512) && cpu_has_avx512();
    const bool wide_vertices = lanes && use_avx512;  // one_group_vertex8 for fans of up to 8 corners
#else
    const bool wide_vertices = false;
#endif
    // Triangles t0 .. t1 (t0 a multiple of 16): each writes only its own flag and slots.
    auto triangle_pass = [&](std::size_t t0, std::size_t t1, Report& counts) {
        std::size_t t = t0;
#if TSPACE_HAVE_SSE2
        if (lanes) {
            if (m.has_quads())
                for (; t + 4 <= t1; t += 4) store_derivatives4(m, t, flags.data(), counts);
            else {
#if TSPACE_HAVE_AVX2_DISPATCH
                if (use_avx512)
                    for (; t + 16 <= t1; t += 16) triangles16(m, t, flags.data(), corner_out, counts);
                if (use_avx2)
                    for (; t + 8 <= t1; t += 8) triangles8(m, t, flags.data(), corner_out, counts);
#endif
                for (; t + 4 <= t1; t += 4) triangles4(m, t, flags.data(), corner_out, counts);
            }
        }
#endif
        for (; t < t1; ++t) {
            const V3 p0 = m.pos(t, 0), p1 = m.pos(t, 1), p2 = m.pos(t, 2);
            if (equal(p0, p1) || equal(p0, p2) || equal(p1, p2)) {
                flags[t] = triangle_flags(true, false, false, counts);
                continue;
            }
            const TriDerivatives d = derivatives(m, t);
            if (m.has_quads()) {
                m.derivative[2 * t] = d.os;
                m.derivative[2 * t + 1] = d.ot;
            } else {
                for (int k = 0; k < 3; ++k) corner_out[3 * t + std::size_t(k)] = corner_data(m, t, k, d);
            }
            flags[t] = triangle_flags(false, d.orient, d.any, counts);
        }
    };

    const float thres_cos = float(std::cos(double((180.0f * float(3.1415926535897932384626433832795)) / 180.0f)));
    const bool try_shortcut = !m.has_quads() && (!shortcut || shortcut->enabled);
    std::size_t shortcut_vertices = 0;
    GroupScratch& gs = scratch.groups[0];  // the serial path's
    // Triangles are independent here, so the parallel path splits them (in whole blocks) whatever the mesh's
    // groups need.
    if (pass_workers == 1) {
        // One thread: chunks of triangles, each followed by its incidence entries and the one-group vertices
        // it completes, so their corner slots are read back while still in cache. Such a vertex touches no
        // group-with-anything triangle, the only state groups at different vertices share, so taking it out
        // of the reference's triangle order (and before every make_group) changes no other group.
        constexpr std::size_t kChunk = 256;
        std::uint32_t done[3 * kChunk];  // the vertices a chunk completes
#if TSPACE_HAVE_AVX2_DISPATCH
        OneGroupBatch pending;
#endif
        for (std::size_t t0 = 0; t0 < nt; t0 += kChunk) {
            const std::size_t t1 = std::min(nt, t0 + kChunk);
            triangle_pass(t0, t1, r);
            // The chunk's entries first, then the vertices they complete (last[v] is their corner): a vector
            // load of a list right after its newest entry's store would wait for the store to retire.
            std::size_t completed = 0;
            if (!try_shortcut) {  // (quads keep no corner_id)
                for (std::size_t t = t0; t < t1; ++t) append(t);
            } else {
                // append() written out for a triangle mesh on raw pointers: through the lambda GCC tested for
                // quads and reloaded the list's pointer at every corner.
                const std::uint8_t* const flag = flags.data();
                const std::uint32_t* const ids = corner_id;
                std::uint32_t* const list = incident.data();
                for (std::size_t t = t0; t < t1; ++t) {
                    const std::uint32_t c = std::uint32_t(3 * t), v0 = ids[c], v1 = ids[c + 1], v2 = ids[c + 2];
                    if (!(flag[t] & kDegenerate)) {
                        list[end[v0]++] = c;
                        list[end[v1]++] = c + 1;
                        list[end[v2]++] = c + 2;
                    }
                    done[completed] = v0;
                    completed += last[v0] == c;
                    done[completed] = v1;
                    completed += last[v1] == c + 1;
                    done[completed] = v2;
                    completed += last[v2] == c + 2;
                }
            }
#if TSPACE_HAVE_AVX2_DISPATCH
            if (wide_vertices) {
                shortcut_vertices += one_group_vertices8(done, completed, incident.data(), start.data(), end, flags.data(), corner_id,
                                                         thres_cos, corner_out, pending, gs.tally);
                continue;
            }
#endif
            for (std::size_t i = 0; i < completed; ++i) {
                const std::uint32_t v = done[i];
                shortcut_vertices += one_group_vertex_lanes<false>(wide_vertices, flags.data(), corner_id, incident.data() + start[v],
                                                                   end[v] - start[v], thres_cos, corner_out, gs.tally);
            }
        }
#if TSPACE_HAVE_AVX2_DISPATCH
        if (pending.count) flush_one_groups(pending, flags.data(), corner_out, gs.tally);
#endif
    } else {
        auto bound = [&](unsigned w) { return w == pass_workers ? nt : nt * w / pass_workers / 16 * 16; };
        for (unsigned w = 0; w < pass_workers; ++w) scratch.groups[w].counts = Report{};
        on_workers(pass_workers, scratch.helpers, [&](unsigned w) { triangle_pass(bound(w), bound(w + 1), scratch.groups[w].counts); });
        for (unsigned w = 0; w < pass_workers; ++w) {
            r.position_degenerate += scratch.groups[w].counts.position_degenerate;
            r.uv_degenerate += scratch.groups[w].counts.uv_degenerate;
        }
        for (std::size_t t = 0; t < nt; ++t) append(t);
    }
    if (!try_shortcut)  // every corner is make_group's (see refuse_vertex)
        for (std::size_t t = 0; t < nt; ++t) clear_bits<false>(flags[t], std::uint8_t(7 * kAssigned0));
    if (m.has_quads()) {
        for (std::size_t t = 0; t + 1 < nt; ++t) {
            if (m.face(t) != m.face(t + 1)) continue;
            const bool da = flags[t] & kDegenerate, db = flags[t + 1] & kDegenerate;
            if (da != db) { flags[t] |= kQuadOneDegen; flags[t + 1] |= kQuadOneDegen; }
            if (!da && !db && ((flags[t] ^ flags[t + 1]) & kOrientPreserving)) {
                // Both halves take the orientation of the one with the larger UV area (or the healthy one).
                const bool first = (flags[t + 1] & kGroupWithAny) || uv_area_abs(m, t) >= uv_area_abs(m, t + 1);
                const std::size_t src = first ? t : t + 1, dst = first ? t + 1 : t;
                flags[dst] = std::uint8_t((flags[dst] & ~kOrientPreserving) | (flags[src] & kOrientPreserving));
            }
            ++t;
        }
    }
    {   // mirrored: flag bytes with none of kDegenerate (bit 0), kGroupWithAny (2), kOrientPreserving (3), 8 at a time
        static_assert(kDegenerate == 1 && kGroupWithAny == 4 && kOrientPreserving == 8, "the shifts below");
        constexpr std::uint64_t kLow = 0x0101010101010101ull;
        std::size_t t = 0;
        for (; t + 8 <= nt; t += 8) {
            std::uint64_t w;
            std::memcpy(&w, &flags[t], 8);
            const std::uint64_t m8 = w & ((kDegenerate | kGroupWithAny | kOrientPreserving) * kLow);
            // Bytes of 0 or 1, summed into the top byte by the multiply (at most 8: no carry); a popcount here is a
            // libgcc call in baseline x86-64 code.
            r.mirrored += std::size_t(((~(m8 | m8 >> 2 | m8 >> 3) & kLow) * kLow) >> 56);
        }
        for (; t < nt; ++t) r.mirrored += !(flags[t] & (kDegenerate | kOrientPreserving | kGroupWithAny));
    }

    Slots slots{corner_out, scratch.full};
    // Triangle meshes: every corner is written once, by its group or by the pass after the groups.
    if (m.has_quads()) slots.full.assign(nc, TSpace{});
    else slots.full.clear();
    auto slot_of = [&](std::size_t t, int k) -> std::size_t {
        return m.has_quads() ? m.face_first[m.tri_face[t]] + m.tri_vert[3 * t + k] : 3 * t + k;
    };

    // Groups, created in the reference's order (triangle, then corner). That order matters only for
    // group-with-anything triangles, which take the orientation of the first group reaching them; without
    // any (and without quads, whose corners average), every vertex's groups are independent of the others',
    // so the parallel path hands vertex ranges to threads and gives the same bits.
    const bool any_group_with_any = r.uv_degenerate != 0;  // (triangle_flags counts exactly the good ones)
    const unsigned workers = any_group_with_any ? 1u : pass_workers;
    r.threads_used = workers;
    FrameTally tally;
    if (workers == 1) {
        // One-group vertices first (the one-thread pass above took them already), as argued there.
        if (try_shortcut && pass_workers > 1)
            for (std::size_t v = 0; v < nv; ++v)
                shortcut_vertices += one_group_vertex_lanes<false>(wide_vertices, flags.data(), corner_id, incident.data() + start[v],
                                                                   end[v] - start[v], thres_cos, corner_out, gs.tally);
        for (std::size_t f = 0; f < nt; ++f) {
            // Eight flag bytes at a time past triangles with nothing to do (degenerate, group with anything, or
            // all three corners assigned, as the shortcut leaves most): bit 0 of each byte of `work` is set
            // where none of kDegenerate, kGroupWithAny is and an assigned bit is missing. (Bits are only ever
            // set, so a byte found done stays done.)
            if ((f & 7) == 0 && f + 8 <= nt) {
                std::uint64_t w;
                std::memcpy(&w, &flags[f], 8);
                constexpr std::uint64_t kLow = 0x0101010101010101ull;
                const std::uint64_t skip = w & ((kDegenerate | kGroupWithAny) * kLow), open = ~w & (7 * kAssigned0 * kLow);
                const std::uint64_t work = ~(skip | skip >> 2) & ((open >> 4) | (open >> 5) | (open >> 6)) & kLow;
                if (!work) {
                    f += 7;
                    continue;
                }
            }
            if (flags[f] & (kDegenerate | kGroupWithAny)) continue;
            for (int i = 0; i < 3; ++i)
                if (!(flags[f] & (kAssigned0 << i))) make_group<false>(m, flags.data(), incident.data(), start.data(), end, f, i, thres_cos, gs, slots, slot_of);
        }
        tally = gs.tally;
    } else {
        // Each vertex's groups in the order the serial loop would meet them: its corners ascending.
        auto run = [&](unsigned w, std::size_t v0, std::size_t v1) {
            GroupScratch& local = scratch.groups[w];  // (one per share, above)
            local.tally = FrameTally{};
            std::size_t count = 0;  // (a local: neighbouring counters of two threads would share a cache line)
            for (std::size_t v = v0; v < v1; ++v) {
                if (try_shortcut && one_group_vertex_lanes<true>(wide_vertices, flags.data(), corner_id, incident.data() + start[v],
                                                                 end[v] - start[v], thres_cos, corner_out, local.tally)) {
                    ++count;
                    continue;
                }
                for (std::uint32_t e = start[v]; e < end[v]; ++e) {
                    const std::uint32_t tk = incident[e];
                    const std::size_t f = tk / 3;
                    const int i = int(tk % 3);
                    if (!(load(flags[f]) & (kAssigned0 << i))) make_group<true>(m, flags.data(), incident.data(), start.data(), end, f, i, thres_cos, local, slots, slot_of);
                }
            }
            local.shortcut_vertices = count;
        };
        on_workers(workers, scratch.helpers, [&](unsigned w) { run(w, nv * w / workers, nv * (w + 1) / workers); });
        for (unsigned w = 0; w < workers; ++w) {
            const GroupScratch& done = scratch.groups[w];
            shortcut_vertices += done.shortcut_vertices;
            tally.zeros += done.tally.zeros;
            tally.non_finite |= done.tally.non_finite;
        }
    }
    if (shortcut) shortcut->vertices = shortcut_vertices;

    // A corner no group reached (of a group-with-anything triangle) keeps the reference's default frame.
    const glm::vec4 default_frame(1.0f, 0.0f, 0.0f, -1.0f);
    if (!m.has_quads() && any_group_with_any)  // (groups assign every corner of the other good triangles)
        for (std::size_t t = 0; t < nt; ++t)
            if (!(flags[t] & kDegenerate))
                for (int k = 0; k < 3; ++k)
                    if (!(flags[t] & (kAssigned0 << k))) corner_out[3 * t + std::size_t(k)] = default_frame;
    // Degenerate triangles copy the frame of the first good corner with the same welded vertex.
    for (std::size_t t = 0; t < nt && r.position_degenerate; ++t) {
        if (!(flags[t] & kDegenerate) || (flags[t] & kQuadOneDegen)) continue;
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t v = m.id(t, k);
            if (start[v] == end[v]) {  // used by degenerate triangles only: the default frame
                if (!m.has_quads()) corner_out[3 * t + std::size_t(k)] = default_frame;
                continue;
            }
            const std::uint32_t tk = incident[start[v]];
            slots.copy(slot_of(t, k), slot_of(tk / 3, int(tk % 3)), tally);
        }
    }
    // A quad with one degenerate half: its fourth corner copies the good half's corner at the same position.
    if (m.has_quads()) {
        for (std::size_t t = 0; t < nt; ++t) {
            if ((flags[t] & kDegenerate) || !(flags[t] & kQuadOneDegen)) continue;
            const std::uint8_t* vn = &m.tri_vert[3 * t];
            const int present = (1 << vn[0]) | (1 << vn[1]) | (1 << vn[2]);
            const int missing = !(present & 2) ? 1 : !(present & 4) ? 2 : !(present & 8) ? 3 : 0;
            const std::size_t first = m.face_first[m.tri_face[t]];
            const V3 target = v3(in.positions[in.corner_vertex(first + std::size_t(missing))]);
            for (int k = 0; k < 3; ++k)
                if (equal(v3(in.positions[in.corner_vertex(first + vn[k])]), target)) {
                    slots.copy(first + std::size_t(missing), first + vn[k], tally);
                    break;
                }
        }
        for (std::size_t c = 0; c < nc; ++c) {
            const TSpace& s = slots.full[c];
            corner_out[c] = glm::vec4(s.os.x, s.os.y, s.os.z, s.orient ? 1.0f : -1.0f);
        }
    }
    // NaN or Inf input makes the reference emit NaN; tspace never does: such corners get a zero tangent
    // (the reference's own "no frame" answer) and are counted. Triangle meshes counted their zero frames as
    // they wrote them and need this pass only when a frame was non-finite.
    if (m.has_quads() || tally.non_finite) {
        std::size_t zeros = 0;
        for (std::size_t c = 0; c < nc; ++c) {
            glm::vec4& t = corner_out[c];
            if (!(std::isfinite(t.x) && std::isfinite(t.y) && std::isfinite(t.z))) {
                t = glm::vec4(0.0f, 0.0f, 0.0f, t.w);
                ++r.non_finite_triangles;  // counted per corner here
            }
            zeros += t == glm::vec4(0, 0, 0, t.w);
        }
        r.fallback_frames = zeros;
    } else {
        r.fallback_frames = tally.zeros;
    }
    return r;
}

// weld_corner_frames (below): output vertex v is input vertex v with the frame of its first corner; each further
// distinct frame of v is an extra vertex, numbered after all inputs in vertex order, then first use. A corner's
// frame is compared with its vertex's first corner's (bit for bit): on a mesh whose vertices the reference gave
// one frame each, that is one 16-byte compare per corner, and only corners of split vertices keep a record.
// `range` holds every corner's vertex (the caller has checked the indices): all vertices, or with
// UnusedVertices::untouched the used index range, so that a submesh's weld visits its own vertices only.
inline Report weld_corner_frames(const MeshInput& mesh, const glm::vec4* corner_tangents, const TangentOutput& out,
                                 Report r, Workspace& ws, UnusedVertices unused, IndexRange range) {
    const std::size_t nv = mesh.vertex_count, nc = mesh.corner_count();
    TSPACE_ASSERT(range.first <= range.end && range.end <= nv);
    TSPACE_ASSERT(unused == UnusedVertices::untouched || (range.first == 0 && range.end == nv));
    if (!empty_mesh(mesh) && (!out.tangents || !output_strides_valid(out))) return fail(Status::invalid_argument);
    if (mesh.indexed() && !out.indices) return fail(Status::needs_index_output);
    constexpr std::uint32_t kNone = UINT32_MAX;
    const auto same = [corner_tangents](std::size_t a, std::size_t b) {
        return std::memcmp(&corner_tangents[a], &corner_tangents[b], sizeof(glm::vec4)) == 0;
    };
    // first[v - lo]: v's first corner. An extra frame k: its first corner and the next extra of its vertex;
    // extra_head[v - lo] (made with the first extra) starts v's list, and moved[] says which corners use an
    // extra, in corner order.
    const std::size_t lo = range.first, span = range.end - range.first;
    std::vector<std::uint32_t>& first = ws.mikk_weld_first;
    first.assign(span, kNone);
    std::vector<std::uint32_t>& extra_corner = ws.mikk_weld_extra_corner;
    std::vector<std::uint32_t>& extra_next = ws.mikk_weld_extra_next;
    std::vector<std::uint32_t>& extra_head = ws.mikk_weld_extra_head;
    std::vector<std::uint32_t>& moved = ws.mikk_weld_moved;  // pairs: corner, extra
    extra_corner.clear();
    extra_next.clear();
    extra_head.clear();
    moved.clear();
    for (std::size_t c = 0; c < nc; ++c) {
        const std::size_t v = mesh.corner_vertex(c) - lo;
        TSPACE_ASSERT(v < span);
        if (first[v] == kNone) { first[v] = std::uint32_t(c); continue; }
        if (same(c, first[v])) continue;
        if (extra_head.empty()) extra_head.assign(span, kNone);
        std::uint32_t prev = kNone, k = extra_head[v];
        while (k != kNone && !same(c, extra_corner[k])) { prev = k; k = extra_next[k]; }
        if (k == kNone) {
            k = std::uint32_t(extra_corner.size());
            extra_corner.push_back(std::uint32_t(c));
            extra_next.push_back(kNone);
            (prev == kNone ? extra_head[v] : extra_next[prev]) = k;
        }
        moved.push_back(std::uint32_t(c));
        moved.push_back(k);
    }
    const std::size_t total = nv + extra_corner.size();
    r.vertex_count = total;
    r.split_vertices = total - nv;
    if (out.capacity < total) { Report e = fail(Status::capacity_too_small); e.vertex_count = total; return e; }
    if (!mesh.indexed() && total != nv) return fail(Status::needs_index_output);

    const auto write = [&](std::size_t slot, std::uint32_t v, std::uint32_t corner) {
        const glm::vec4 t = corner_tangents[corner];
        out.write_tangent(slot, t);
        // (w cross(N, T) with N normalised, as fast and quality write it: unit, and finite for any normal. The
        // caller's N as given made |B| = |N|, and NaN from a NaN normal.)
        if (out.bitangents) write_bitangent_of(out, slot, t, mesh.normals[v]);
        if (out.remap) out.remap[slot] = v;
    };
    std::vector<std::uint32_t>& extra_slot = ws.mikk_weld_extra_slot;
    extra_slot.resize(extra_corner.size());
    std::size_t next_slot = nv;
    r.unused_vertices = nv - span;  // (0 unless untouched: then the vertices outside the range)
    for (std::size_t i = 0; i < span; ++i) {
        const std::uint32_t v = std::uint32_t(lo + i);
        if (first[i] == kNone && unused == UnusedVertices::untouched) {
            ++r.unused_vertices;
            continue;
        }
        if (first[i] == kNone) {  // unreferenced vertex: no reference frame exists; a valid one from N
            write_frame(out, v, glm::dvec3(0.0), mesh.normals[v], 1.0);  // (and its bitangent, if asked)
            if (out.remap) out.remap[v] = v;
            continue;
        }
        write(v, v, first[i]);
        if (!extra_head.empty())
            for (std::uint32_t k = extra_head[i]; k != kNone; k = extra_next[k]) {
                extra_slot[k] = std::uint32_t(next_slot);
                write(next_slot++, v, extra_corner[k]);
            }
    }
    if (out.indices) {
        copy_indices(mesh, out.indices);
        for (std::size_t j = 0; j < moved.size(); j += 2) out.indices[moved[j]] = extra_slot[moved[j + 1]];
    }
    return r;
}

}  // namespace detail

// MikkTSpace frames per corner of the input (corner_count() entries: xyz + sign, 1 or -1), identical to the
// reference genTangSpaceDefault. Where the reference gives a zero tangent, so does this (Report::fallback_frames
// counts them); a vertex used only by degenerate triangles gets the reference's default (1, 0, 0, -1).
// `faces` (optional) makes the corner stream a list of triangles and quads.
// `threads` > 1: the triangle pass and the per-vertex grouping run on up to that many std::threads, one per
// kMikkTrianglesPerThread (4,096) triangles at most; the grouping only when the mesh has no
// group-with-anything triangle and no quads (otherwise the reference's global order is needed and it runs on
// one). The output is bit-identical either way. 0 means 1, counts above 256 run as 256, and a thread the
// system refuses to start has its share run on the calling thread (Report::threads_used says how many shares
// the grouping ran in).
TSPACE_ENTRY_POINT Report generate_mikktspace_corners(const MeshInput& mesh, glm::vec4* corner_tangents,
                                                      FaceSizes faces = {}, Workspace* workspace = nullptr,
                                                      unsigned threads = 1);

// Per-corner frames into the vertex API of generate_tangents: output vertex i < vertex_count is input vertex
// i with the frame of its first corner; every further distinct frame of the vertex is a split vertex appended
// after them, with remap and the rewritten index buffer as for the other methods. A workspace passed again
// keeps the weld's tables (a repeated call that fits allocates nothing).
TSPACE_ENTRY_POINT Report weld_corner_frames(const MeshInput& mesh, const glm::vec4* corner_tangents,
                                             const TangentOutput& out, Report r, Workspace* workspace = nullptr);

// generate_tangents with Method::mikktspace: the corners' frames welded into vertices.
TSPACE_ENTRY_POINT Report generate_mikktspace(const MeshInput& mesh, const TangentOutput& out,
                                              Workspace* workspace = nullptr);

#if TSPACE_DEFINE_ENTRY_POINTS
TSPACE_ENTRY_POINT Report generate_mikktspace_corners(const MeshInput& mesh, glm::vec4* corner_tangents,
                                                      FaceSizes faces, Workspace* workspace, unsigned threads) {
    Workspace local;
    return detail::mikktspace_frames(mesh, corner_tangents, faces, workspace ? *workspace : local, threads);
}

TSPACE_ENTRY_POINT Report weld_corner_frames(const MeshInput& mesh, const glm::vec4* corner_tangents,
                                             const TangentOutput& out, Report r, Workspace* workspace) {
    // The indices are checked here (generate_tangents's path has the corner pass's check behind it).
    if (!detail::empty_mesh(mesh) && !detail::streams_present(mesh)) return detail::fail(Status::invalid_argument);
    if (const std::size_t bad = detail::first_bad_corner(mesh); bad != SIZE_MAX)
        return detail::fail(Status::index_out_of_range, bad / 3);
    Workspace local;
    return detail::weld_corner_frames(mesh, corner_tangents, out, r, workspace ? *workspace : local,
                                      UnusedVertices::frame_from_normal, {0, mesh.vertex_count});
}

namespace detail {
// The mesh as its used index range [first, end) alone: the streams from vertex first on, end - first vertices,
// and the indices less first (copied, as 32-bit, where first > 0). A submesh of a shared buffer then costs the
// corner pass (its weld, its incidence lists) its own vertices, not the buffer's. Its corners get the same
// bits: the reference knows no vertex numbers (it welds corners by their values), and two used vertices weld
// here exactly when they weld in the whole buffer. An index past the vertices stays past them (the pass
// refuses it, naming the same triangle).
inline MeshInput used_range_view(const MeshInput& mesh, IndexRange range, std::vector<std::uint32_t>& rebased) {
    if (!mesh.indexed() || range.first == range.end) return mesh;  // (no corner uses a vertex: the mesh's answer)
    MeshInput view = vertex_range(mesh, range);
    if (range.first == 0) return view;
    const std::size_t nc = mesh.corner_count();
    rebased.resize(nc);
    const auto rebase = [&](const auto* index) {
        for (std::size_t c = 0; c < nc; ++c) rebased[c] = std::uint32_t(index[c] - range.first);
    };
    if (mesh.indices.type == IndexType::u16) rebase(static_cast<const std::uint16_t*>(mesh.indices.data));
    else rebase(static_cast<const std::uint32_t*>(mesh.indices.data));
    view.indices = {rebased.data(), IndexType::u32, nc};
    return view;
}

// generate_mikktspace, and generate_tangents's mikktspace with its UnusedVertices choice.
inline Report mikktspace_vertices(const MeshInput& mesh, const TangentOutput& out, Workspace& ws, UnusedVertices unused) {
    if (empty_mesh(mesh)) return Report{};
    if (!out.tangents) return fail(Status::invalid_argument);
    // The corners' frames live in the workspace: a fresh 16 bytes per corner on every call cost more in page
    // faults and clearing than the frames themselves (1M-triangle torus: 199 ms against 38 for the corners).
    ws.mikk_corner_frames.resize(mesh.corner_count());  // every entry is written by the corner pass
    const bool submesh = unused == UnusedVertices::untouched && mesh.indexed() && mesh.indices.data;
    const IndexRange range = submesh ? used_index_range(mesh) : IndexRange{0, mesh.vertex_count};
    const MeshInput corners = submesh ? used_range_view(mesh, range, ws.range_indices) : mesh;
    const Report r = generate_mikktspace_corners(corners, ws.mikk_corner_frames.data(), {}, &ws);
    if (!r.ok()) return r;
    return weld_corner_frames(mesh, ws.mikk_corner_frames.data(), out, r, ws, unused, range);
}
}  // namespace detail

TSPACE_ENTRY_POINT Report generate_mikktspace(const MeshInput& mesh, const TangentOutput& out, Workspace* workspace) {
    Workspace local;
    return detail::mikktspace_vertices(mesh, out, workspace ? *workspace : local, UnusedVertices::frame_from_normal);
}
#endif

}  // namespace tspace
TSPACE_EXACT_FP_END
