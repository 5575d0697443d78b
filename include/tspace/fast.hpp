// tspace: the fast method: float sums of area- (or un-) weighted unit tangents, one pass over the triangles
// and one over the vertices, mirror seams split (accumulate.hpp has the shared parts and the method's
// description). The triangle pass runs 16 triangles (AVX-512, where the CPU has it), 8 (AVX2) or 4 (SSE2) at a
// time and the vertex pass 8 or 4, with the scalar pass's operations lane by lane, so the output is the same
// bits whichever runs; tests/test_simd.cpp holds them to it.
#pragma once

#include <tspace/accumulate.hpp>
#include <tspace/simd.hpp>

#include <algorithm>
#include <cstring>
#include <type_traits>

TSPACE_EXACT_FP_BEGIN

namespace tspace {
namespace detail {

// fast's sums: [vertex][x y z count] per handedness group, group + in `plus` and group - in `minus`, which is
// made (zeroed) when the first w = -1 corner arrives. Most meshes have none, so the pass clears and the vertex
// pass reads 16 bytes per vertex instead of 32. The count lane says whether a group was reached (no separate
// byte array to read-modify-write), and a corner's whole update is one 4-float add, which the triangle blocks
// below do as one vector load, add and store.
struct FastSums {
    float* plus;
    float* minus;                        // nullptr until a w = -1 corner
    std::vector<float>* minus_storage;
    std::size_t vertex_count;
    TSPACE_NOINLINE void make_minus() {  // once per call at most, so out of line
        minus_storage->resize(4 * vertex_count);
        std::memset(minus_storage->data(), 0, 4 * vertex_count * sizeof(float));
        minus = minus_storage->data();
    }
    TSPACE_INLINE glm::vec3 get(std::size_t v, int group) const {
        assert(group == 0 || minus);
        const float* s = (group ? minus : plus) + 4 * v;
        return glm::vec3(s[0], s[1], s[2]);
    }
    TSPACE_INLINE std::uint8_t groups(std::size_t v) const {
        return std::uint8_t((plus[4 * v + 3] != 0.0f ? 1u : 0u) | (minus && minus[4 * v + 3] != 0.0f ? 2u : 0u));
    }
    TSPACE_INLINE void add(std::uint32_t v, int group, const glm::vec3& d) {
        if (group && !minus) make_minus();
        float* s = (group ? minus : plus) + 4 * std::size_t(v);
        s[0] += d.x; s[1] += d.y; s[2] += d.z; s[3] += 1.0f;
    }
    // After the vertex pass has read vertices v .. v + count - 1: their + sums cleared for the next call
    // (Workspace::sums_float_zero; the - sums are made per call).
    TSPACE_INLINE void emitted(std::size_t v, std::size_t count = 1) const { std::memset(plus + 4 * v, 0, 4 * count * sizeof(float)); }
};

struct FastLoopArgs {
    float ps;            // power-of-two prescale of the positions
    bool float_ok;       // false: every triangle takes the double path
    double area_scale;   // ps^2, for areas computed in double
    FastSums* sums;      // the call's (a block may make its minus sums)
    std::uint8_t* tags;  // [triangle] corner groups, 8 = added nothing
};

struct FastCounts {
    std::size_t mirrored = 0, uv_degenerate = 0, position_degenerate = 0, non_finite = 0;
};

// One triangle of the fast pass, vertices already range-checked: the float solve, the double solve where
// float cannot judge, then each corner's weighted unit tangent into the sum of its handedness group.
template <Weighting W>
TSPACE_INLINE void fast_triangle(const MeshInput& m, const std::uint32_t v[3], std::size_t t, const FastLoopArgs& a,
                                 FastCounts& n) {
    constexpr bool by_area = W == Weighting::area || W == Weighting::angle_area;
    constexpr bool by_angle = W == Weighting::angle || W == Weighting::angle_area;
    const float ps = a.ps;
    const glm::vec3 p0 = m.positions[v[0]] * ps, p1 = m.positions[v[1]] * ps, p2 = m.positions[v[2]] * ps;
    const glm::vec2 t0 = m.uvs[v[0]], t1 = m.uvs[v[1]], t2 = m.uvs[v[2]];
    const FloatSolve fs = float_solve(a.float_ok, p0, p1, p2, t0, t1, t2);
    glm::vec3 dir = fs.dir;
    float weight;
    glm::vec3 face = fs.fn;
    bool mirrored = fs.det < 0.0f;
    if (fs.ok) {
        weight = by_area ? root(fs.fn2 / fs.dir2) : 1.0f / root(fs.dir2);
    } else {
        // The double solve decides: degenerate, non-finite, or a triangle float could not judge.
        const TriangleTangent s = solve_triangle(m.positions[v[0]], m.positions[v[1]], m.positions[v[2]], t0, t1, t2);
        if (!s.finite || s.degenerate()) {
            n.non_finite += !s.finite;
            n.uv_degenerate += s.finite && s.uv_degenerate;
            n.position_degenerate += s.finite && s.position_degenerate;
            a.tags[t] = 8;
            return;
        }
        const double area = glm::length(s.face_normal) * a.area_scale;
        dir = glm::vec3(glm::normalize(s.dpdu));
        // Clamped into float's normal range: a weight that underflowed to 0 (a triangle tiny beside the
        // prescale) would leave its vertex with a zero sum and the fallback frame.
        weight = by_area ? float(std::min(std::max(area, 1e-30), 1e30)) : 1.0f;
        face = glm::vec3(s.face_normal / glm::length(s.face_normal));
        mirrored = s.uv_determinant < 0.0;
    }
    n.mirrored += mirrored;
    std::uint8_t tag = 0;
    for (int c = 0; c < 3; ++c) {
        // Corner handedness against the vertex normal: w = sign(N . (T x B)) = sign(det) sign(N . E1xE2).
        const int group = mirrored != (dot_exact(m.normals[v[c]], face) < 0.0f) ? 1 : 0;
        tag |= std::uint8_t(group << c);
        float w = weight;
        if (by_angle) {
            const glm::vec3 ea = (c == 0 ? fs.e1 : c == 1 ? p2 - p1 : p0 - p2), eb = (c == 0 ? fs.e2 : c == 1 ? p0 - p1 : p1 - p2);
            w *= std::atan2(glm::length(glm::cross(ea, eb)), glm::dot(ea, eb));
        }
        a.sums->add(v[c], group, dir * w);
    }
    a.tags[t] = tag;
}

#if TSPACE_HAVE_SSE2
// A lane float cannot judge: the scalar triangle, kept out of line (it is rare and large).
template <Weighting W>
TSPACE_NOINLINE void fast_triangle_out_of_line(const MeshInput& m, const std::uint32_t v[3], std::size_t t,
                                               const FastLoopArgs& a, FastCounts& n) {
    fast_triangle<W>(m, v, t, a, n);
}

// Before a block's lanes add: the minus sums exist if any lane that float judged has a w = -1 corner.
TSPACE_INLINE void need_minus(unsigned g0, unsigned g1, unsigned g2, unsigned ok_bits, const FastLoopArgs& a) {
    if (((g0 | g1 | g2) & ok_bits) && !a.sums->minus) a.sums->make_minus();
}

// A block lane whose triangle float judged: its update added to its three corners' sums, corner c's in the
// minus ones where bit 0 of gc is set. fast_lane passes the sums' pointers re-read per lane (its scalar triangle
// may make the minus sums mid-block); the blocks below pass them once, where no lane needs the scalar triangle.
// Written out: GCC -O2 keeps a three-corner loop here.
template <std::size_t kScale = 4>
TSPACE_INLINE void add_update3(float* plus, float* minus, const std::uint32_t* v, __m128 update, unsigned g0, unsigned g1,
                               unsigned g2) {
    float* const s0 = (g0 & 1 ? minus : plus) + kScale * std::size_t(v[0]);
    _mm_storeu_ps(s0, _mm_add_ps(_mm_loadu_ps(s0), update));
    float* const s1 = (g1 & 1 ? minus : plus) + kScale * std::size_t(v[1]);
    _mm_storeu_ps(s1, _mm_add_ps(_mm_loadu_ps(s1), update));
    float* const s2 = (g2 & 1 ? minus : plus) + kScale * std::size_t(v[2]);
    _mm_storeu_ps(s2, _mm_add_ps(_mm_loadu_ps(s2), update));
}
// ... and where every corner of the block is w = +1 (most blocks of most meshes): no selection at all.
// `into` is `plus` itself, named apart (fast_block16 says why).
template <std::size_t kScale = 4>
TSPACE_INLINE void add_update3(const float* plus, float* into, const std::uint32_t* v, __m128 update) {
    _mm_storeu_ps(into + kScale * std::size_t(v[0]), _mm_add_ps(_mm_loadu_ps(plus + kScale * std::size_t(v[0])), update));
    _mm_storeu_ps(into + kScale * std::size_t(v[1]), _mm_add_ps(_mm_loadu_ps(plus + kScale * std::size_t(v[1])), update));
    _mm_storeu_ps(into + kScale * std::size_t(v[2]), _mm_add_ps(_mm_loadu_ps(plus + kScale * std::size_t(v[2])), update));
}
template <std::size_t kScale = 4>
TSPACE_INLINE void add_update3(float* plus, const std::uint32_t* v, __m128 update) {
    add_update3<kScale>(plus, plus, v, update);
}

// Lane k of a 4-, 8- or 16-triangle block (vertices v[3k + c], update x y z 1): its three corners' sums (group
// - where bit k of gc is set, the block having made the minus sums), in triangle order; or the scalar triangle
// where float could not judge it.
template <Weighting W>
TSPACE_INLINE void fast_lane(const MeshInput& m, const std::uint32_t* v, int k, __m128 update, unsigned ok_bits, unsigned g0,
                             unsigned g1, unsigned g2, std::size_t t, const FastLoopArgs& a, FastCounts& n) {
    if (!(ok_bits >> k & 1)) {
        fast_triangle_out_of_line<W>(m, v + 3 * k, t + std::size_t(k), a, n);
        return;
    }
    add_update3(a.sums->plus, a.sums->minus, v + 3 * k, update, g0 >> k, g1 >> k, g2 >> k);
}

// Triangles t .. t + 3 with vertices v[3k + c] (all in range; `overread`: none is the last vertex); each
// corner's update x y z 1 added to its sum.
template <Weighting W, class Steps>
TSPACE_INLINE void fast_block4(const MeshInput& m, const BlockStreams<Steps>& streams, const std::uint32_t (&v)[12],
                               bool overread, std::size_t t, const FastLoopArgs& a, FastCounts& n) {
    static_assert(W == Weighting::none || W == Weighting::area, "angle weights take the scalar pass");
    const __m128 ps = _mm_set1_ps(a.ps);
    Sse3 p0, p1, p2, n0, n1, n2;
    __m128 u0, u1, u2, w0, w1, w2;
    gather_corner(streams, v, 0, overread, ps, p0, n0, u0, w0);
    gather_corner(streams, v, 1, overread, ps, p1, n1, u1, w1);
    gather_corner(streams, v, 2, overread, ps, p2, n2, u2, w2);
    const Solve4 S = solve4(p0, p1, p2, u0, u1, u2, w0, w1, w2, a.float_ok);
    const Sse3& fn = S.fn;
    const Sse3& dir = S.dir;
    const __m128 fn2 = S.fn2, dir2 = S.dir2, mirrored = S.mirrored, zero = _mm_setzero_ps();
    const int ok_bits = S.ok_bits;
    const __m128 weight = W == Weighting::area ? _mm_sqrt_ps(_mm_div_ps(fn2, dir2)) : _mm_div_ps(_mm_set1_ps(1.0f), _mm_sqrt_ps(dir2));
    // Corner groups: mirrored != (N . (E1 x E2) < 0), one 4-lane mask per corner; the four tags as one word
    // (a lane the scalar triangle takes overwrites its own).
    const int g0 = _mm_movemask_ps(_mm_xor_ps(mirrored, _mm_cmplt_ps(dot3(n0, fn), zero)));
    const int g1 = _mm_movemask_ps(_mm_xor_ps(mirrored, _mm_cmplt_ps(dot3(n1, fn), zero)));
    const int g2 = _mm_movemask_ps(_mm_xor_ps(mirrored, _mm_cmplt_ps(dot3(n2, fn), zero)));
    const std::uint32_t tags = kSpreadLanes[g0] | kSpreadLanes[g1] << 1 | kSpreadLanes[g2] << 2;
    std::memcpy(a.tags + t, &tags, 4);
    const unsigned mirrored_ok = unsigned(_mm_movemask_ps(mirrored) & ok_bits);
    n.mirrored += (mirrored_ok & 1) + (mirrored_ok >> 1 & 1) + (mirrored_ok >> 2 & 1) + (mirrored_ok >> 3);
    // Each lane's update x y z 1, as one register per triangle.
    __m128 d0 = _mm_mul_ps(dir.x, weight), d1 = _mm_mul_ps(dir.y, weight), d2 = _mm_mul_ps(dir.z, weight), d3 = _mm_set1_ps(1.0f);
    _MM_TRANSPOSE4_PS(d0, d1, d2, d3);
    need_minus(unsigned(g0), unsigned(g1), unsigned(g2), unsigned(ok_bits), a);
    float* const plus = a.sums->plus;
    if (ok_bits == 0xf && !(g0 | g1 | g2)) {
        add_update3(plus, v, d0);
        add_update3(plus, v + 3, d1);
        add_update3(plus, v + 6, d2);
        add_update3(plus, v + 9, d3);
    } else if (ok_bits == 0xf) {
        float* const minus = a.sums->minus;
        const unsigned h0 = unsigned(g0), h1 = unsigned(g1), h2 = unsigned(g2);
        add_update3(plus, minus, v, d0, h0, h1, h2);
        add_update3(plus, minus, v + 3, d1, h0 >> 1, h1 >> 1, h2 >> 1);
        add_update3(plus, minus, v + 6, d2, h0 >> 2, h1 >> 2, h2 >> 2);
        add_update3(plus, minus, v + 9, d3, h0 >> 3, h1 >> 3, h2 >> 3);
    } else {
        fast_lane<W>(m, v, 0, d0, ok_bits, g0, g1, g2, t, a, n);
        fast_lane<W>(m, v, 1, d1, ok_bits, g0, g1, g2, t, a, n);
        fast_lane<W>(m, v, 2, d2, ok_bits, g0, g1, g2, t, a, n);
        fast_lane<W>(m, v, 3, d3, ok_bits, g0, g1, g2, t, a, n);
    }
}
// Four vertices' sums x y z count (vertex i + k at s[4k .. 4k + 3]), lane k = vertex i + k.
TSPACE_INLINE void load_sums4(const float* s, Sse3& t, __m128& count) {
    __m128 x = _mm_loadu_ps(s), y = _mm_loadu_ps(s + 4), z = _mm_loadu_ps(s + 8), c = _mm_loadu_ps(s + 12);
    _MM_TRANSPOSE4_PS(x, y, z, c);
    t = {x, y, z};
    count = c;
}

// Vertices i .. i + 3 of fast's emit at once, when each has the corners of one handedness group only (either)
// and FloatFrameWriter's float Gram-Schmidt holds for all four (then with its operations, lane-wise, so the
// frames are bit-identical). Returns false, writing nothing, otherwise.
struct FastEmitBlock4 {
    const MeshInput& m;
    const TangentOutput& out;
    FastSums sums;
    static constexpr std::size_t width = 4;
    TSPACE_INLINE unsigned operator()(std::size_t i) const { return write(i) ? 0u : 0xfu; }
    TSPACE_INLINE bool write(std::size_t i) const;
};
TSPACE_INLINE bool FastEmitBlock4::write(std::size_t i) const {
    Sse3 t;
    __m128 count;
    load_sums4(sums.plus + 4 * i, t, count);
    const __m128 zero = _mm_setzero_ps(), one = _mm_set1_ps(1.0f);
    __m128 sign = one;
    if (sums.minus) {  // lanes with w = -1 corners take those sums and w = -1; a lane with both is a split
        Sse3 tm;
        __m128 count_minus;
        load_sums4(sums.minus + 4 * i, tm, count_minus);
        const __m128 minus = _mm_cmpneq_ps(count_minus, zero);
        if (_mm_movemask_ps(_mm_and_ps(_mm_cmpneq_ps(count, zero), minus))) return false;
        const auto pick = [minus](__m128 p, __m128 q) { return _mm_or_ps(_mm_andnot_ps(minus, p), _mm_and_ps(minus, q)); };
        t = {pick(t.x, tm.x), pick(t.y, tm.y), pick(t.z, tm.z)};
        count = pick(count, count_minus);
        sign = pick(one, _mm_set1_ps(-1.0f));
    }
    const std::uint32_t v[4] = {std::uint32_t(i), std::uint32_t(i + 1), std::uint32_t(i + 2), std::uint32_t(i + 3)};
    const Sse3 normal = gather_float3(static_cast<const char*>(m.normals.data), m.normals.step(), m.vertex_count, v,
                                      i + 4 < m.vertex_count);
    Sse3 T;
    const __m128 good = _mm_and_ps(gram_schmidt4(t, normal, T), _mm_cmpneq_ps(count, zero));
    if (_mm_movemask_ps(good) != 15) return false;
    __m128 f0 = T.x, f1 = T.y, f2 = T.z, f3 = sign;
    _MM_TRANSPOSE4_PS(f0, f1, f2, f3);
    const std::size_t step = out.tangent_stride ? out.tangent_stride : 16;
    char* dst = reinterpret_cast<char*>(out.tangents) + i * step;
    _mm_storeu_ps(reinterpret_cast<float*>(dst), f0);
    _mm_storeu_ps(reinterpret_cast<float*>(dst + step), f1);
    _mm_storeu_ps(reinterpret_cast<float*>(dst + 2 * step), f2);
    _mm_storeu_ps(reinterpret_cast<float*>(dst + 3 * step), f3);
    if (out.remap)
        for (int k = 0; k < 4; ++k) out.remap[i + std::size_t(k)] = v[k];
    sums.emitted(i, width);
    return true;
}

#if TSPACE_HAVE_AVX2_DISPATCH
// load_sums4 for eight vertices: the per-half transpose leaves vertex i + k in lane k.
TSPACE_TARGET_AVX2 TSPACE_INLINE void load_sums8(const float* s, Avx3& t, __m256& count) {
    __m256 x, y, z;
    transpose_halves(_mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(s)), _mm_loadu_ps(s + 16), 1),
                     _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(s + 4)), _mm_loadu_ps(s + 20), 1),
                     _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(s + 8)), _mm_loadu_ps(s + 24), 1),
                     _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(s + 12)), _mm_loadu_ps(s + 28), 1), x, y, z,
                     count);
    t = {x, y, z};
}

// FastEmitBlock4 with eight vertices in AVX2 lanes: the same operations.
struct FastEmitBlock8 {
    const MeshInput& m;
    const TangentOutput& out;
    FastSums sums;
    static constexpr std::size_t width = 8;
    unsigned operator()(std::size_t i) const { return write(i) ? 0u : 0xffu; }
    TSPACE_TARGET_AVX2 bool write(std::size_t i) const;
};
TSPACE_TARGET_AVX2 inline bool FastEmitBlock8::write(std::size_t i) const {
    Avx3 t3;
    __m256 count;
    load_sums8(sums.plus + 4 * i, t3, count);
    const __m256 zero = _mm256_setzero_ps(), one = _mm256_set1_ps(1.0f);
    __m256 sign = one;
    if (sums.minus) {  // as in FastEmitBlock4
        Avx3 tm;
        __m256 count_minus;
        load_sums8(sums.minus + 4 * i, tm, count_minus);
        const __m256 minus = neq(count_minus, zero);
        if (_mm256_movemask_ps(_mm256_and_ps(neq(count, zero), minus))) return false;
        t3 = {_mm256_blendv_ps(t3.x, tm.x, minus), _mm256_blendv_ps(t3.y, tm.y, minus), _mm256_blendv_ps(t3.z, tm.z, minus)};
        count = _mm256_blendv_ps(count, count_minus, minus);
        sign = _mm256_blendv_ps(one, _mm256_set1_ps(-1.0f), minus);
    }
    std::uint32_t v[24] = {};  // the vertices at stride 3, as gather8_float3 reads a triangle corner
    for (int k = 0; k < 8; ++k) v[3 * k] = std::uint32_t(i + std::size_t(k));
    const Avx3 normal = gather8_float3(static_cast<const char*>(m.normals.data), m.normals.step(), m.vertex_count, v,
                                       i + 8 < m.vertex_count);
    Avx3 T;
    const __m256 good = _mm256_and_ps(gram_schmidt8(t3, normal, T), neq(count, zero));
    if (_mm256_movemask_ps(good) != 255) return false;
    // x y z w per vertex: the per-half transpose leaves vertex k in register k % 4, half k / 4.
    __m256 r[4];
    transpose_halves(T.x, T.y, T.z, sign, r[0], r[1], r[2], r[3]);
    const std::size_t step = out.tangent_stride ? out.tangent_stride : 16;
    char* dst = reinterpret_cast<char*>(out.tangents) + i * step;
    for (int k = 0; k < 4; ++k) {
        _mm_storeu_ps(reinterpret_cast<float*>(dst + std::size_t(k) * step), _mm256_castps256_ps128(r[k]));
        _mm_storeu_ps(reinterpret_cast<float*>(dst + std::size_t(k + 4) * step), _mm256_extractf128_ps(r[k], 1));
    }
    if (out.remap)
        for (int k = 0; k < 8; ++k) out.remap[i + std::size_t(k)] = std::uint32_t(i + std::size_t(k));
    sums.emitted(i, width);
    return true;
}
#endif
#endif

#if TSPACE_HAVE_SSE2
// The triangle blocks over all whole groups of four from t on; stops (returning where) at a group with an
// index out of range, which the scalar pass then names.
template <Weighting W, class Corners, class Steps>
std::size_t fast_blocks(const MeshInput& m, const Corners corners, const BlockStreams<Steps> streams, std::size_t t,
                        const FastLoopArgs& a, FastCounts& n) {
    const std::size_t nt = m.triangle_count();
    const std::uint32_t nv = std::uint32_t(m.vertex_count);  // validated to fit
    for (; t + 4 <= nt; t += 4) {
        std::uint32_t v[12];
        for (int c = 0; c < 12; ++c) v[c] = corners(3 * t + std::size_t(c));
        std::uint32_t max_index = v[0];
        for (int c = 1; c < 12; ++c) max_index = std::max(max_index, v[c]);
        if (max_index >= nv) break;
        fast_block4<W>(m, streams, v, max_index + 1 < nv, t, a, n);
    }
    return t;
}
#endif

#if TSPACE_HAVE_AVX2_DISPATCH
// fast_block4 with eight triangles t .. t + 7 (vertices v[3k + c]) in AVX2 lanes: the same operations.
template <Weighting W, class Steps>
TSPACE_TARGET_AVX2 TSPACE_INLINE void fast_block8(const MeshInput& m, const BlockStreams<Steps>& s,
                                                  const std::uint32_t* v, bool overread, std::size_t t,
                                                  const FastLoopArgs& a, FastCounts& n) {
    static_assert(W == Weighting::none || W == Weighting::area, "angle weights take the scalar pass");
    const __m256 ps = _mm256_set1_ps(a.ps);
    Avx3 p[3], nor[3];
    __m256 u[3], w[3];
    for (int c = 0; c < 3; ++c) gather8_corner(s, v, c, overread, ps, p[c], nor[c], u[c], w[c]);
    const Solve8 S = solve8(p[0], p[1], p[2], u[0], u[1], u[2], w[0], w[1], w[2], a.float_ok);
    const Avx3& fn = S.fn;
    const Avx3& dir = S.dir;
    const __m256 mirrored = S.mirrored, fn2 = S.fn2, dir2 = S.dir2, zero = _mm256_setzero_ps();
    const int ok_bits = S.ok_bits;
    const __m256 weight = W == Weighting::area ? _mm256_sqrt_ps(_mm256_div_ps(fn2, dir2))
                                               : _mm256_div_ps(_mm256_set1_ps(1.0f), _mm256_sqrt_ps(dir2));
    const int g0 = _mm256_movemask_ps(_mm256_xor_ps(mirrored, lt(dot3(nor[0], fn), zero)));
    const int g1 = _mm256_movemask_ps(_mm256_xor_ps(mirrored, lt(dot3(nor[1], fn), zero)));
    const int g2 = _mm256_movemask_ps(_mm256_xor_ps(mirrored, lt(dot3(nor[2], fn), zero)));
    const std::uint32_t tags[2] = {kSpreadLanes[g0 & 15] | kSpreadLanes[g1 & 15] << 1 | kSpreadLanes[g2 & 15] << 2,
                                   kSpreadLanes[g0 >> 4] | kSpreadLanes[g1 >> 4] << 1 | kSpreadLanes[g2 >> 4] << 2};
    std::memcpy(a.tags + t, tags, 8);
    const unsigned mirrored_ok = unsigned(_mm256_movemask_ps(mirrored) & ok_bits);
    for (int k = 0; k < 8; ++k) n.mirrored += mirrored_ok >> k & 1;
    // Updates x y z 1: after the per-half transpose, register k holds triangle k (low half) and k + 4 (high).
    const __m256 d0 = _mm256_mul_ps(dir.x, weight), d1 = _mm256_mul_ps(dir.y, weight), d2 = _mm256_mul_ps(dir.z, weight);
    const __m256 d3 = _mm256_set1_ps(1.0f);
    __m256 r0, r1, r2, r3;
    transpose_halves(d0, d1, d2, d3, r0, r1, r2, r3);
    need_minus(unsigned(g0), unsigned(g1), unsigned(g2), unsigned(ok_bits), a);
    float* const plus = a.sums->plus;
    float* const minus = a.sums->minus;
    const unsigned h0 = unsigned(g0), h1 = unsigned(g1), h2 = unsigned(g2);
    if (ok_bits == 0xff && !(h0 | h1 | h2))
        for_each_row8(r0, r1, r2, r3, [&](int k, __m128 update) TSPACE_LAMBDA_INLINE { add_update3(plus, v + 3 * k, update); });
    else if (ok_bits == 0xff)
        for_each_row8(r0, r1, r2, r3, [&](int k, __m128 update) TSPACE_LAMBDA_INLINE {
            add_update3(plus, minus, v + 3 * k, update, h0 >> k, h1 >> k, h2 >> k);
        });
    else
        for_each_row8(r0, r1, r2, r3, [&](int k, __m128 update) TSPACE_LAMBDA_INLINE {
            fast_lane<W>(m, v, k, update, unsigned(ok_bits), h0, h1, h2, t, a, n);
        });
}

// fast_blocks with groups of eight, compiled for AVX2 (called only where cpu_has_avx2()).
template <Weighting W, class Corners, class Steps>
TSPACE_TARGET_AVX2 std::size_t fast_blocks8(const MeshInput& m, const Corners corners, const BlockStreams<Steps> streams,
                                            std::size_t t, const FastLoopArgs& a, FastCounts& n) {
    const std::size_t nt = m.triangle_count();
    const std::uint32_t nv = std::uint32_t(m.vertex_count);
    for (; t + 8 <= nt; t += 8) {
        std::uint32_t v[24], max_index;
        if constexpr (std::is_same_v<Corners, U32Corners>) {  // 24 indices as three vectors, their max in-lane
            const __m256i* src = reinterpret_cast<const __m256i*>(corners.p + 3 * t);
            const __m256i a0 = _mm256_loadu_si256(src), a1 = _mm256_loadu_si256(src + 1), a2 = _mm256_loadu_si256(src + 2);
            _mm256_storeu_si256(reinterpret_cast<__m256i*>(v), a0);
            _mm256_storeu_si256(reinterpret_cast<__m256i*>(v + 8), a1);
            _mm256_storeu_si256(reinterpret_cast<__m256i*>(v + 16), a2);
            const __m256i m8 = _mm256_max_epu32(_mm256_max_epu32(a0, a1), a2);
            __m128i m4 = _mm_max_epu32(_mm256_castsi256_si128(m8), _mm256_extracti128_si256(m8, 1));
            m4 = _mm_max_epu32(m4, _mm_shuffle_epi32(m4, _MM_SHUFFLE(1, 0, 3, 2)));
            m4 = _mm_max_epu32(m4, _mm_shuffle_epi32(m4, _MM_SHUFFLE(2, 3, 0, 1)));
            max_index = std::uint32_t(_mm_cvtsi128_si32(m4));
        } else {
            for (int c = 0; c < 24; ++c) v[c] = corners(3 * t + std::size_t(c));
            max_index = v[0];
            for (int c = 1; c < 24; ++c) max_index = std::max(max_index, v[c]);
        }
        if (max_index >= nv) break;
        fast_block8<W>(m, streams, v, max_index + 1 < nv, t, a, n);
    }
    return t;
}

TSPACE_AVX512_REGION_BEGIN
// The 16-wide blocks address their loads by byte offsets instead of indices (OffsetSteps): for triangles
// t .. t + 15, 12 v (or v times the stream's step) for the positions and again for the normals, 8 v for the UVs,
// 4 v for the sums (in floats), and for 16-bit or no indices the vertices v themselves, for the lanes the scalar
// triangle takes. One array per use, so that no load of one serves another: with indices, GCC kept each of the 48
// in a register from the positions to the sums and spilled most (index handling was a third of the block's
// instructions; now each address is one load).
struct BlockOffsets16 {
    alignas(64) std::uint32_t pos[48], nrm[48], uv[48], sum[48], index[48];
};
// Indices 16 q .. 16 q + 15 of triangles t .. t + 15 (q = 0, 1, 2).
template <class Corners>
TSPACE_TARGET_AVX512 TSPACE_INLINE __m512i load_indices16(const Corners& corners, std::size_t t, int q) {
    if constexpr (std::is_same_v<Corners, U32Corners>) {
        return _mm512_loadu_si512(corners.p + 3 * t + std::size_t(16 * q));
    } else if constexpr (std::is_same_v<Corners, U16Corners>) {
        return _mm512_cvtepu16_epi32(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(corners.p + 3 * t + std::size_t(16 * q))));
    } else {
        const __m512i lanes = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
        return _mm512_add_epi32(_mm512_set1_epi32(int(std::uint32_t(3 * t + std::size_t(16 * q)))), lanes);
    }
}
// v times a stream's step: shifts for the packed layout's 12 and 8, a multiply for a caller's stride.
TSPACE_TARGET_AVX512 TSPACE_INLINE __m512i times(__m512i v, std::integral_constant<std::size_t, 12>) {
    return _mm512_add_epi32(_mm512_slli_epi32(v, 3), _mm512_slli_epi32(v, 2));
}
TSPACE_TARGET_AVX512 TSPACE_INLINE __m512i times(__m512i v, std::integral_constant<std::size_t, 8>) { return _mm512_slli_epi32(v, 3); }
TSPACE_TARGET_AVX512 TSPACE_INLINE __m512i times(__m512i v, std::size_t step) {
    return _mm512_mullo_epi32(v, _mm512_set1_epi32(int(std::uint32_t(step))));
}
// Entries 16 q .. 16 q + 15 of o from their indices v.
template <bool kIndex, class Steps>
TSPACE_TARGET_AVX512 TSPACE_INLINE void store_offsets16(const Steps& step, __m512i v, int q, BlockOffsets16& o) {
    if (kIndex) _mm512_store_si512(o.index + 16 * q, v);
    _mm512_store_si512(o.sum + 16 * q, _mm512_slli_epi32(v, 2));
    if constexpr (std::is_same_v<Steps, PackedSteps>) {
        const __m512i p = times(v, std::integral_constant<std::size_t, 12>{});
        _mm512_store_si512(o.pos + 16 * q, p);
        _mm512_store_si512(o.nrm + 16 * q, p);
        _mm512_store_si512(o.uv + 16 * q, times(v, std::integral_constant<std::size_t, 8>{}));
    } else {
        _mm512_store_si512(o.pos + 16 * q, times(v, step.pos));
        _mm512_store_si512(o.nrm + 16 * q, times(v, step.nrm));
        _mm512_store_si512(o.uv + 16 * q, times(v, step.uv));
    }
}
// Writes o for triangles t .. t + 15 and returns their largest index. Offsets are 32-bit: a block whose largest
// index is above max_offset_index (its offsets would wrap) goes as two 8-wide blocks instead.
template <class Corners, class Steps>
TSPACE_TARGET_AVX512 TSPACE_INLINE std::uint32_t block16_offsets(const Corners& corners, std::size_t t, const Steps& step,
                                                                 BlockOffsets16& o) {
    // (Three named vectors: GCC -O2 keeps an array of vectors written in a loop in memory.)
    const __m512i v0 = load_indices16(corners, t, 0), v1 = load_indices16(corners, t, 1), v2 = load_indices16(corners, t, 2);
    constexpr bool kIndex = !std::is_same_v<Corners, U32Corners>;  // 32-bit indices are read where they are
    store_offsets16<kIndex>(step, v0, 0, o);
    store_offsets16<kIndex>(step, v1, 1, o);
    store_offsets16<kIndex>(step, v2, 2, o);
    return _mm512_reduce_max_epu32(_mm512_max_epu32(_mm512_max_epu32(v0, v1), v2));
}
// The largest index whose offsets fit in 32 bits: 16-byte loads at v times each step, the sums at 4 v floats.
template <class Steps>
inline std::uint32_t max_offset_index(const Steps& step) {
    constexpr std::size_t kMax = 0xFFFFFFFFu;
    const std::size_t widest = std::max({step.pos, step.nrm, step.uv});  // >= 12 where the blocks run
    return std::uint32_t(std::min((kMax - 16) / widest, kMax / 4));
}

// fast_block8 with sixteen triangles in AVX-512 lanes (F, DQ, CD, VL; no contraction, config.hpp): the same operations
// lane by lane, so the same bits. The corners' elements are 16-byte loads at the offsets o put together in quarters
// and transposed (vgatherdps, tried, was ~40 % slower per triangle on Zen 5); none is the last vertex
// (gather16_float3). v: the 48 vertices, for lanes the scalar triangle takes. Called only where cpu_has_avx512().
template <Weighting W>
TSPACE_TARGET_AVX512 TSPACE_INLINE void fast_block16(const MeshInput& m, const BlockStreams<OffsetSteps>& s, const BlockOffsets16& o,
                                                     const std::uint32_t* v, std::size_t t, const FastLoopArgs& a, FastCounts& n) {
    // (The arithmetic is written with vector operators: see simd.hpp on Clang and intrinsics.)
    static_assert(W == Weighting::none || W == Weighting::area, "angle weights take the scalar pass");
    const Solve16 S = solve16(s, o.pos, o.uv, a.ps, a.float_ok);
    const Avx16x3& fn = S.fn;
    const Avx16x3& dir = S.dir;
    const __mmask16 mirrored = S.mirrored;
    const __m512 zero = _mm512_setzero_ps();
    const unsigned ok_bits = S.ok_bits;
    const __m512 weight = W == Weighting::area ? _mm512_sqrt_ps(S.fn2 / S.dir2) : _mm512_set1_ps(1.0f) / _mm512_sqrt_ps(S.dir2);
    // Corner c's lanes in the w = -1 group: mirrored != (N . (E1 x E2) < 0).
    const unsigned g0 = mirrored ^ lt16(dot16(gather16_float3(s.nrm, s.step.nrm, o.nrm), fn), zero);
    const unsigned g1 = mirrored ^ lt16(dot16(gather16_float3(s.nrm, s.step.nrm, o.nrm + 1), fn), zero);
    const unsigned g2 = mirrored ^ lt16(dot16(gather16_float3(s.nrm, s.step.nrm, o.nrm + 2), fn), zero);
    // The sixteen tags, one byte per triangle (a lane the scalar triangle takes overwrites its own).
    const __m512i tag = _mm512_or_si512(_mm512_or_si512(_mm512_maskz_mov_epi32(__mmask16(g0), _mm512_set1_epi32(1)),
                                                        _mm512_maskz_mov_epi32(__mmask16(g1), _mm512_set1_epi32(2))),
                                        _mm512_maskz_mov_epi32(__mmask16(g2), _mm512_set1_epi32(4)));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(a.tags + t), _mm512_cvtepi32_epi8(tag));
    n.mirrored += popcount16(unsigned(mirrored) & ok_bits);
    // The updates x y z 1: after the per-quarter transpose, register j holds triangles j, j + 4, j + 8, j + 12.
    const __m512 d0 = dir.x * weight, d1 = dir.y * weight, d2 = dir.z * weight;
    const __m512 d3 = _mm512_set1_ps(1.0f);
    __m512 r0, r1, r2, r3;
    transpose_quarters(d0, d1, d2, d3, r0, r1, r2, r3);
    need_minus(g0, g1, g2, ok_bits, a);
    float* const plus = a.sums->plus;
    float* const minus = a.sums->minus;
    if (ok_bits == 0xffffu && !(g0 | g1 | g2)) {
        // The adds load through `plus` and store through a copy the compiler cannot see is `plus`: with one
        // pointer GCC computed each sum's address into a register for its load and store (a lea per corner,
        // 48 of the block's ~800 instructions); with two, each is an addressing mode. (They are the same
        // pointer, so the loads and stores keep their order.)
        float* into = plus;
        __asm__("" : "+r"(into));
        for_each_row16(r0, r1, r2, r3, [&](int k, __m128 update) TSPACE_LAMBDA_INLINE { add_update3<1>(plus, into, o.sum + 3 * k, update); });
    }
    else if (ok_bits == 0xffffu)
        for_each_row16(r0, r1, r2, r3, [&](int k, __m128 update) TSPACE_LAMBDA_INLINE {
            add_update3<1>(plus, minus, o.sum + 3 * k, update, g0 >> k, g1 >> k, g2 >> k);
        });
    else
        for_each_row16(r0, r1, r2, r3, [&](int k, __m128 update) TSPACE_LAMBDA_INLINE {
            fast_lane<W>(m, v, k, update, ok_bits, g0, g1, g2, t, a, n);
        });
}

// Sixteen triangles as two 8-wide blocks (the block holding the last vertex, once per mesh at most). Out of line:
// inlined, its two copies of fast_block8 made GCC's register allocation of the whole 16-wide loop depend on the
// translation unit (fast with no weighting ran at 8.5-8.9 instead of 6.0 ns/tri in accuracy_vs_time at -O3).
template <Weighting W, class Steps>
TSPACE_NOINLINE TSPACE_TARGET_AVX2 void fast_two_blocks8(const MeshInput& m, const BlockStreams<Steps>& s, const std::uint32_t* v,
                                                         std::size_t t, const FastLoopArgs& a, FastCounts& n) {
    fast_block8<W>(m, s, v, false, t, a, n);
    fast_block8<W>(m, s, v + 24, false, t + 8, a, n);
}

// fast_blocks8 with groups of sixteen (called only where cpu_has_avx512()). Each block's offsets are written one
// block ahead, so it reads them back long after they were stored (read at once, a 64-byte store does not forward
// to 4-byte loads).
template <Weighting W, class Corners, class Steps>
TSPACE_TARGET_AVX512 std::size_t fast_blocks16(const MeshInput& m, const Corners corners, const BlockStreams<Steps> streams,
                                               std::size_t t, const FastLoopArgs& a, FastCounts& n) {
    const std::size_t nt = m.triangle_count();
    if (t + 16 > nt) return t;
    const std::uint32_t nv = std::uint32_t(m.vertex_count);
    const std::uint32_t offset_limit = max_offset_index(streams.step);
    const BlockStreams<OffsetSteps> by_offset{streams.pos, streams.nrm, streams.uv, {}, streams.nv};
    BlockOffsets16 o[2];
    std::uint32_t next_max = block16_offsets(corners, t, streams.step, o[0]);
    for (int cur = 0; t + 16 <= nt; t += 16, cur ^= 1) {
        const std::uint32_t max_index = next_max;
        if (max_index >= nv) break;
        if (t + 32 <= nt) next_max = block16_offsets(corners, t + 16, streams.step, o[cur ^ 1]);
        const BlockOffsets16& b = o[cur];
        const std::uint32_t* v = b.index;
        if constexpr (std::is_same_v<Corners, U32Corners>) v = corners.p + 3 * t;
        if (max_index + 1 < nv && max_index <= offset_limit) {
            fast_block16<W>(m, by_offset, b, v, t, a, n);
        } else {  // the last vertex, whose 16-byte loads would read past the streams, or offsets past 32 bits
            fast_two_blocks8<W>(m, streams, v, t, a, n);
        }
    }
    return t;
}

// load_sums4 for sixteen vertices, as four 64-byte rows: lane 4q + j holds vertex 4j + q (the per-quarter
// transpose's order).
TSPACE_TARGET_AVX512 TSPACE_INLINE void load_sums16(const float* s, Avx16x3& t, __m512& count) {
    transpose_quarters(_mm512_loadu_ps(s), _mm512_loadu_ps(s + 16), _mm512_loadu_ps(s + 32), _mm512_loadu_ps(s + 48), t.x, t.y,
                       t.z, count);
}

// FastEmitBlock8 with sixteen vertices in AVX-512 lanes: the same operations, lane 4q + j holding vertex
// i + 4j + q, so the sums come in and the frames go out as 64-byte rows (transposed per quarter). Where the
// sixteen cannot go together it tries them as two eights. Called only where cpu_has_avx512().
struct FastEmitBlock16 {
    const MeshInput& m;
    const TangentOutput& out;
    FastSums sums;
    static constexpr std::size_t width = 16;
    unsigned operator()(std::size_t i) const {
        if (write(i)) return 0u;
        const FastEmitBlock8 half{m, out, sums};
        return (half.write(i) ? 0u : 0xffu) | (half.write(i + 8) ? 0u : 0xff00u);
    }
    TSPACE_TARGET_AVX512 bool write(std::size_t i) const;
};
TSPACE_TARGET_AVX512 inline bool FastEmitBlock16::write(std::size_t i) const {
    // 16-byte normal loads: not where the block holds the last vertex (the two eights take that one).
    if (i + 16 >= m.vertex_count) return false;
    Avx16x3 t;
    __m512 count;
    load_sums16(sums.plus + 4 * i, t, count);
    const __m512 zero = _mm512_setzero_ps(), one = _mm512_set1_ps(1.0f);
    __m512 sign = one;
    if (sums.minus) {  // as in FastEmitBlock4
        Avx16x3 tm;
        __m512 count_minus;
        load_sums16(sums.minus + 4 * i, tm, count_minus);
        const __mmask16 minus = _mm512_cmp_ps_mask(count_minus, zero, _CMP_NEQ_UQ);
        if (_mm512_cmp_ps_mask(count, zero, _CMP_NEQ_UQ) & minus) return false;
        t = {_mm512_mask_blend_ps(minus, t.x, tm.x), _mm512_mask_blend_ps(minus, t.y, tm.y), _mm512_mask_blend_ps(minus, t.z, tm.z)};
        count = _mm512_mask_blend_ps(minus, count, count_minus);
        sign = _mm512_mask_blend_ps(minus, one, _mm512_set1_ps(-1.0f));
    }
    // Register j's quarters: the normals of vertices i + 4j .. i + 4j + 3, so the transpose gives the sums' order.
    const char* const normals = static_cast<const char*>(m.normals.data);
    const std::size_t ns = m.normals.step();
    const auto load = [&](std::size_t k) TSPACE_LAMBDA_INLINE { return _mm_loadu_ps(reinterpret_cast<const float*>(normals + (i + k) * ns)); };
    Avx16x3 normal;
    __m512 unused;
    transpose_quarters(quarters16(load(0), load(1), load(2), load(3)), quarters16(load(4), load(5), load(6), load(7)),
                       quarters16(load(8), load(9), load(10), load(11)), quarters16(load(12), load(13), load(14), load(15)),
                       normal.x, normal.y, normal.z, unused);
    Avx16x3 T;
    const __mmask16 good = gram_schmidt16(t, normal, T) & _mm512_cmp_ps_mask(count, zero, _CMP_NEQ_UQ);
    if (good != 0xffff) return false;
    // Back to rows: register j is vertices i + 4j .. i + 4j + 3, x y z w each.
    __m512 r0, r1, r2, r3;
    transpose_quarters(T.x, T.y, T.z, sign, r0, r1, r2, r3);
    char* const dst = reinterpret_cast<char*>(out.tangents) + i * (out.tangent_stride ? out.tangent_stride : 16);
    if (out.tangent_stride == 0 || out.tangent_stride == 16) {
        _mm512_storeu_ps(dst, r0);
        _mm512_storeu_ps(dst + 64, r1);
        _mm512_storeu_ps(dst + 128, r2);
        _mm512_storeu_ps(dst + 192, r3);
    } else {
        const std::size_t step = out.tangent_stride;
        for_each_row16(r0, r1, r2, r3, [&](int k, __m128 frame) TSPACE_LAMBDA_INLINE {
            // row k = quarter k / 4 of register k % 4: vertex 4 (k % 4) + k / 4
            _mm_storeu_ps(reinterpret_cast<float*>(dst + std::size_t(4 * (k % 4) + k / 4) * step), frame);
        });
    }
    if (out.remap)
        for (int k = 0; k < 16; ++k) out.remap[i + std::size_t(k)] = std::uint32_t(i + std::size_t(k));
    sums.emitted(i, width);
    return true;
}
TSPACE_AVX512_REGION_END
#endif

// The fast method's triangle pass. The mesh comes by value and the outputs as raw pointers: byte stores
// (tags) may alias anything, so with references the compiler would reload every stream's pointer and stride
// after each one. Returns the first triangle with an out-of-range index, or SIZE_MAX. kLanes: 1 the scalar
// pass alone, 4 SSE2 blocks, 8 AVX2 blocks where the CPU has AVX2, 16 AVX-512 ones where it has that (the
// tests hold each to the scalar pass).
template <Weighting W, int kLanes, class Corners>
std::size_t fast_triangle_loop(const MeshInput m, const Corners corners, const FastLoopArgs a, Report& report) {
    const std::size_t nv = m.vertex_count, nt = m.triangle_count();
    FastCounts n;
    std::size_t t = 0;
#if TSPACE_HAVE_SSE2
    // 16-byte loads of a vec3 read into the next element: only where elements are at least 12 bytes apart.
    // Without a float prescale every triangle takes the double solve: the blocks would only add work.
    if constexpr (kLanes > 1 && (W == Weighting::none || W == Weighting::area)) {
        const std::size_t ps = m.positions.step(), ns = m.normals.step(), us = m.uvs.step();
        const char* pos = static_cast<const char*>(m.positions.data);
        const char* nrm = static_cast<const char*>(m.normals.data);
        const char* uv = static_cast<const char*>(m.uvs.data);
        const auto blocks = [&](const auto& streams) {
#if TSPACE_HAVE_AVX2_DISPATCH
            if (kLanes >= 16 && cpu_has_avx512()) t = fast_blocks16<W>(m, corners, streams, t, a, n);
            if (kLanes >= 8 && cpu_has_avx2()) t = fast_blocks8<W>(m, corners, streams, t, a, n);
#endif
            t = fast_blocks<W>(m, corners, streams, t, a, n);  // a last group of four, or all without AVX2
        };
        if (a.float_ok && ps == 12 && ns == 12 && us == 8)
            blocks(BlockStreams<PackedSteps>{pos, nrm, uv, {}, nv});
        else if (a.float_ok && ps >= 12 && ns >= 12)
            blocks(BlockStreams<RuntimeSteps>{pos, nrm, uv, {ps, ns, us}, nv});
    }
#endif
    for (; t < nt; ++t) {
        const std::uint32_t v[3] = {corners(3 * t), corners(3 * t + 1), corners(3 * t + 2)};
        if (v[0] >= nv || v[1] >= nv || v[2] >= nv) return t;
        fast_triangle<W>(m, v, t, a, n);
    }
    report.mirrored += n.mirrored;
    report.uv_degenerate += n.uv_degenerate;
    report.position_degenerate += n.position_degenerate;
    report.non_finite_triangles += n.non_finite;
    return SIZE_MAX;
}

template <Weighting W, int kLanes = 16>
Report fast_frames(const MeshInput& m, const TangentOutput& out, Workspace& ws,
                   UnusedVertices unused = UnusedVertices::frame_from_normal) {
    Report r;
    if (empty_mesh(m)) return r;
    // Indices are range-checked inside the triangle loop, which reads them anyway.
    if (!streams_present(m) || !out.tangents || m.corner_count() % 3 != 0) return fail(Status::invalid_argument);
    const std::size_t nv = m.vertex_count, nt = m.triangle_count();
    r.triangle_count = nt;

    // With UnusedVertices::untouched, the vertex pass covers the used index range, and the prescale comes from
    // that range's positions: the submesh's frames are then the bits it gets on its own (vertices first ..
    // end - 1), however large the rest of the buffer (a far vertex would otherwise shrink its float solve into
    // underflow, and its triangles into the double path).
    const UsedVertices in_use = used_vertices(m, unused, ws.corner_used);
    const Prescale pre = prescale_of(in_use.all ? m : vertex_range(m, in_use.range()));
    // The + sums start at zero: left so by the last successful call (its vertex pass cleared each one it read,
    // and resize() zeroes the entries it adds), or cleared here (vector::assign would fill float by float).
    ws.sums_float.resize(4 * nv);
    if (!ws.sums_float_zero) std::memset(ws.sums_float.data(), 0, ws.sums_float.size() * sizeof(float));
    ws.sums_float_zero = false;  // until this call's vertex pass has cleared them again
    FastSums sums{ws.sums_float.data(), nullptr, &ws.sums_float_minus, nv};
    std::vector<std::uint8_t>& corner_tag = ws.corner_tag;
    corner_tag.resize(nt);  // every entry is written below
    const FastLoopArgs args{pre.ps, pre.float_ok, pre.area_scale, &sums, corner_tag.data()};
    std::size_t bad = SIZE_MAX;
    if (m.indices.type == IndexType::u32)
        bad = fast_triangle_loop<W, kLanes>(m, U32Corners{static_cast<const std::uint32_t*>(m.indices.data)}, args, r);
    else if (m.indices.type == IndexType::u16)
        bad = fast_triangle_loop<W, kLanes>(m, U16Corners{static_cast<const std::uint16_t*>(m.indices.data)}, args, r);
    else
        bad = fast_triangle_loop<W, kLanes>(m, NoIndexCorners{}, args, r);
    if (bad != SIZE_MAX) return fail(Status::index_out_of_range, bad);

    const FloatFrameWriter write{out};
    const auto own_groups = [&sums](std::size_t v) { return sums.groups(v); };
    const auto same_slot = [](std::uint32_t v) { return std::size_t(v); };
    // The vertex pass reads (and clears) every + sum it visits, or fails before reading any (output too small);
    // with UnusedVertices::untouched it visits the used index range, and no corner added to a sum outside it.
    const auto emit = [&](const auto& block) {
        const Report done = emit_vertices(m, out, r, sums, own_groups, corner_tag, ws.split_slot, same_slot, write, block, in_use);
        ws.sums_float_zero = done.ok();
        return done;
    };
#if TSPACE_HAVE_SSE2
    if (kLanes > 1 && !out.bitangents && m.normals.step() >= 12) {
#if TSPACE_HAVE_AVX2_DISPATCH
        if (kLanes >= 16 && cpu_has_avx512()) return emit(FastEmitBlock16{m, out, sums});
        if (kLanes >= 8 && cpu_has_avx2()) return emit(FastEmitBlock8{m, out, sums});
#endif
        return emit(FastEmitBlock4{m, out, sums});
    }
#endif
    return emit(NoBlock{});
}

// The weighting chosen at run time; kLanes as above (tests and the fuzzer run kLanes = 1 beside the default).
template <int kLanes = 16>
Report fast_frames(const MeshInput& m, const TangentOutput& out, Weighting weighting, Workspace& ws,
                   UnusedVertices unused = UnusedVertices::frame_from_normal) {
    switch (weighting) {
        case Weighting::none: return fast_frames<Weighting::none, kLanes>(m, out, ws, unused);
        case Weighting::angle: return fast_frames<Weighting::angle, kLanes>(m, out, ws, unused);
        case Weighting::angle_area: return fast_frames<Weighting::angle_area, kLanes>(m, out, ws, unused);
        case Weighting::automatic:
        case Weighting::area: break;
    }
    return fast_frames<Weighting::area, kLanes>(m, out, ws, unused);
}

}  // namespace detail
}  // namespace tspace

TSPACE_EXACT_FP_END
