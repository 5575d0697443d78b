// tspace: lane helpers for the vectorised passes (fast.hpp, mikktspace.hpp): SSE2, on every x86-64, 4 lanes,
// AVX2, 8 lanes, and AVX-512, 16, chosen at run time where the compiler can target it per function (GCC,
// Clang). Element loads from the caller's strided streams, transposes to one register per coordinate, and
// lane-wise vector arithmetic. Nothing here contracts multiplies and adds (FMA is not targeted with AVX2 and
// is switched off for the AVX-512 forms), so a lane computes the same IEEE bits as the scalar code whose
// operations it repeats in the same order.
#pragma once

#include <tspace/config.hpp>
#include <tspace/triangle.hpp>

#include <cstddef>
#include <cstdint>
#include <cstring>

#if TSPACE_HAVE_SSE2
#if (defined(__GNUC__) || defined(__clang__)) && (defined(__x86_64__) || defined(__i386__))
#define TSPACE_HAVE_AVX2_DISPATCH 1
#define TSPACE_TARGET_AVX2 __attribute__((target("avx2")))
#define TSPACE_TARGET_AVX512 __attribute__((target("avx512f,avx512dq,avx512cd,avx512vl")))
#include <immintrin.h>
#else
#define TSPACE_HAVE_AVX2_DISPATCH 0
#endif

TSPACE_EXACT_FP_BEGIN
namespace tspace::detail {

struct Sse3 {
    __m128 x, y, z;
};

// The 3 floats at p as x y z (and a don't-care lane). 16 bytes are read where the stream goes on past them
// (any element but the last); the last element is read as 8 + 4 bytes, nothing beyond it.
TSPACE_INLINE __m128 load_float3(const char* p, bool not_last) {
    if (not_last) return _mm_loadu_ps(reinterpret_cast<const float*>(p));
    double xy;
    float z;
    std::memcpy(&xy, p, 8);
    std::memcpy(&z, p + 8, 4);
    return _mm_movelh_ps(_mm_castpd_ps(_mm_set_sd(xy)), _mm_set_ss(z));
}

// Four elements; `overread`: none of them is the stream's last, so each is one 16-byte load.
TSPACE_INLINE Sse3 gather_float3(const char* base, std::size_t step, std::size_t nv, const std::uint32_t v[4], bool overread) {
    __m128 r0, r1, r2, r3;
    if (overread) {
        r0 = _mm_loadu_ps(reinterpret_cast<const float*>(base + v[0] * step));
        r1 = _mm_loadu_ps(reinterpret_cast<const float*>(base + v[1] * step));
        r2 = _mm_loadu_ps(reinterpret_cast<const float*>(base + v[2] * step));
        r3 = _mm_loadu_ps(reinterpret_cast<const float*>(base + v[3] * step));
    } else {
        r0 = load_float3(base + v[0] * step, v[0] + 1 < nv);
        r1 = load_float3(base + v[1] * step, v[1] + 1 < nv);
        r2 = load_float3(base + v[2] * step, v[2] + 1 < nv);
        r3 = load_float3(base + v[3] * step, v[3] + 1 < nv);
    }
    _MM_TRANSPOSE4_PS(r0, r1, r2, r3);
    return {r0, r1, r2};
}

TSPACE_INLINE void gather_float2(const char* base, std::size_t step, const std::uint32_t v[4], __m128& u, __m128& w) {
    // movq loads straight into registers: 8-byte stores to a stack array read back as 16 bytes would stall
    // on store forwarding.
    const auto load2 = [&](int k) { return _mm_loadl_epi64(reinterpret_cast<const __m128i*>(base + v[k] * step)); };
    const __m128 lo = _mm_castsi128_ps(_mm_unpacklo_epi64(load2(0), load2(1)));
    const __m128 hi = _mm_castsi128_ps(_mm_unpacklo_epi64(load2(2), load2(3)));
    u = _mm_shuffle_ps(lo, hi, _MM_SHUFFLE(2, 0, 2, 0));
    w = _mm_shuffle_ps(lo, hi, _MM_SHUFFLE(3, 1, 3, 1));
}

TSPACE_INLINE __m128 dot3(const Sse3& a, const Sse3& b) {
    return _mm_add_ps(_mm_add_ps(_mm_mul_ps(a.x, b.x), _mm_mul_ps(a.y, b.y)), _mm_mul_ps(a.z, b.z));
}
TSPACE_INLINE Sse3 sub3(const Sse3& a, const Sse3& b) {
    return {_mm_sub_ps(a.x, b.x), _mm_sub_ps(a.y, b.y), _mm_sub_ps(a.z, b.z)};
}
TSPACE_INLINE Sse3 scale3(const Sse3& a, __m128 s) { return {_mm_mul_ps(a.x, s), _mm_mul_ps(a.y, s), _mm_mul_ps(a.z, s)}; }
// mask ? a : b, lane by lane (mask lanes all ones or all zeros, as comparisons give).
TSPACE_INLINE __m128 select4(__m128 mask, __m128 a, __m128 b) { return _mm_or_ps(_mm_and_ps(mask, a), _mm_andnot_ps(mask, b)); }

// The streams the triangle blocks read. Byte steps are compile-time for separate packed arrays (the common
// layout: index scaling folds into address arithmetic instead of three multiplies per vertex).
struct PackedSteps {
    static constexpr std::size_t pos = 12, nrm = 12, uv = 8;
};
struct RuntimeSteps {
    std::size_t pos, nrm, uv;
};
// Byte offsets in place of indices (fast's 16-wide blocks, BlockOffsets16 in fast.hpp): the entries are v times
// each stream's step already, so every address is one load and an addressing mode.
struct OffsetSteps {
    static constexpr std::size_t pos = 1, nrm = 1, uv = 1;
};
template <class Steps>
struct BlockStreams {
    const char *pos, *nrm, *uv;
    Steps step;
    std::size_t nv;
};

// Corner c of four triangles (vertices v[c], v[3 + c], v[6 + c], v[9 + c]), transposed to lanes.
template <class Steps>
TSPACE_INLINE void gather_corner(const BlockStreams<Steps>& s, const std::uint32_t* v, int c, bool overread, __m128 ps,
                                 Sse3& p, Sse3& n, __m128& u, __m128& w) {
    const std::uint32_t vc[4] = {v[c], v[3 + c], v[6 + c], v[9 + c]};
    p = scale3(gather_float3(s.pos, s.step.pos, s.nv, vc, overread), ps);
    n = gather_float3(s.nrm, s.step.nrm, s.nv, vc, overread);
    gather_float2(s.uv, s.step.uv, vc, u, w);
}

// float_solve (accumulate.hpp) in four lanes: dir = dP/du |det| (sign flipped where mirrored), fn = E1 x E2,
// and ok_bits (bit k: float judged triangle k; all clear without a prescale).
struct Solve4 {
    Sse3 fn, dir;
    __m128 mirrored, fn2, dir2;
    int ok_bits;
};
TSPACE_INLINE Solve4 solve4(const Sse3& p0, const Sse3& p1, const Sse3& p2, __m128 u0, __m128 u1, __m128 u2, __m128 w0,
                            __m128 w1, __m128 w2, bool float_ok) {
    Solve4 r;
    const Sse3 e1 = sub3(p1, p0), e2 = sub3(p2, p0);
    const __m128 d1u = _mm_sub_ps(u1, u0), d1v = _mm_sub_ps(w1, w0);
    const __m128 d2u = _mm_sub_ps(u2, u0), d2v = _mm_sub_ps(w2, w0);
    const __m128 det = _mm_sub_ps(_mm_mul_ps(d1u, d2v), _mm_mul_ps(d2u, d1v));
    r.fn = {_mm_sub_ps(_mm_mul_ps(e1.y, e2.z), _mm_mul_ps(e2.y, e1.z)), _mm_sub_ps(_mm_mul_ps(e1.z, e2.x), _mm_mul_ps(e2.z, e1.x)),
            _mm_sub_ps(_mm_mul_ps(e1.x, e2.y), _mm_mul_ps(e2.x, e1.y))};
    const __m128 zero = _mm_setzero_ps();
    r.mirrored = _mm_cmplt_ps(det, zero);
    const __m128 flip = _mm_and_ps(r.mirrored, _mm_set1_ps(-0.0f));  // x * -1 is x with its sign bit flipped
    r.dir = {_mm_xor_ps(_mm_sub_ps(_mm_mul_ps(e1.x, d2v), _mm_mul_ps(e2.x, d1v)), flip),
             _mm_xor_ps(_mm_sub_ps(_mm_mul_ps(e1.y, d2v), _mm_mul_ps(e2.y, d1v)), flip),
             _mm_xor_ps(_mm_sub_ps(_mm_mul_ps(e1.z, d2v), _mm_mul_ps(e2.z, d1v)), flip)};
    const __m128 det2 = _mm_mul_ps(det, det);
    r.fn2 = dot3(r.fn, r.fn);
    r.dir2 = dot3(r.dir, r.dir);
    const __m128 eps2 = _mm_set1_ps(float(4.0 * kDegenerateSine * kDegenerateSine)), huge = _mm_set1_ps(3.0e38f);
    const __m128 duv1 = _mm_add_ps(_mm_mul_ps(d1u, d1u), _mm_mul_ps(d1v, d1v));
    const __m128 duv2 = _mm_add_ps(_mm_mul_ps(d2u, d2u), _mm_mul_ps(d2v, d2v));
    const __m128 uvq = _mm_mul_ps(_mm_mul_ps(eps2, duv1), duv2);
    const __m128 pq = _mm_mul_ps(_mm_mul_ps(eps2, dot3(e1, e1)), dot3(e2, e2));
    const __m128 ok = _mm_and_ps(_mm_and_ps(_mm_and_ps(_mm_cmplt_ps(uvq, det2), _mm_cmplt_ps(det2, huge)),
                                            _mm_and_ps(_mm_cmplt_ps(pq, r.fn2), _mm_cmplt_ps(r.fn2, huge))),
                                 _mm_and_ps(_mm_and_ps(_mm_cmplt_ps(zero, r.dir2), _mm_cmplt_ps(r.dir2, huge)),
                                            _mm_cmplt_ps(r.fn2, _mm_mul_ps(huge, r.dir2))));
    r.ok_bits = float_ok ? _mm_movemask_ps(ok) : 0;
    return r;
}

// FloatFrameWriter's float Gram-Schmidt (accumulate.hpp) in four lanes: T = normalize(t - (n.t) n) with
// n = normal / |normal|; returns the lanes where it holds (magnitudes in range, T at least 30 degrees from N).
TSPACE_INLINE __m128 gram_schmidt4(const Sse3& t, const Sse3& normal, Sse3& T) {
    const __m128 n2 = dot3(normal, normal), t2 = dot3(t, t);
    const __m128 in_range =
        _mm_and_ps(_mm_and_ps(_mm_cmpge_ps(n2, _mm_set1_ps(1e-20f)), _mm_cmple_ps(n2, _mm_set1_ps(1e20f))),
                   _mm_and_ps(_mm_cmpge_ps(t2, _mm_set1_ps(1e-30f)), _mm_cmple_ps(t2, _mm_set1_ps(1e30f))));
    const __m128 one = _mm_set1_ps(1.0f);
    const Sse3 n = scale3(normal, _mm_div_ps(one, _mm_sqrt_ps(n2)));
    const Sse3 p = sub3(t, scale3(n, dot3(n, t)));
    const __m128 p2 = dot3(p, p);
    T = scale3(p, _mm_div_ps(one, _mm_sqrt_ps(p2)));
    return _mm_and_ps(in_range, _mm_cmpgt_ps(p2, _mm_mul_ps(_mm_set1_ps(0.25f), t2)));
}

// Bit k of a 4-bit lane mask moved to bit 0 of byte k: four corner tags assembled in one word.
inline constexpr std::uint32_t kSpreadLanes[16] = {
    0x00000000, 0x00000001, 0x00000100, 0x00000101, 0x00010000, 0x00010001, 0x00010100, 0x00010101,
    0x01000000, 0x01000001, 0x01000100, 0x01000101, 0x01010000, 0x01010001, 0x01010100, 0x01010101};

#if TSPACE_HAVE_AVX2_DISPATCH
// Whether this CPU (and OS) runs AVX2; asked once.
inline bool cpu_has_avx2() {
    static const bool has = [] {
        __builtin_cpu_init();
        return __builtin_cpu_supports("avx2") != 0;
    }();
    return has;
}

// Whether this CPU (and OS) runs AVX-512 F, DQ, CD and VL (every AVX-512 CPU but the Xeon Phi); asked once.
inline bool cpu_has_avx512() {
    static const bool has = [] {
        __builtin_cpu_init();
        return __builtin_cpu_supports("avx512f") != 0 && __builtin_cpu_supports("avx512dq") != 0 &&
               __builtin_cpu_supports("avx512cd") != 0 && __builtin_cpu_supports("avx512vl") != 0;
    }();
    return has;
}

struct Avx3 {
    __m256 x, y, z;
};

// _MM_TRANSPOSE4_PS of each 128-bit half: rows a b c d in, columns x y z w out.
TSPACE_TARGET_AVX2 TSPACE_INLINE void transpose_halves(__m256 a, __m256 b, __m256 c, __m256 d, __m256& x, __m256& y, __m256& z,
                                                       __m256& w) {
    const __m256 t0 = _mm256_unpacklo_ps(a, b), t1 = _mm256_unpacklo_ps(c, d);
    const __m256 t2 = _mm256_unpackhi_ps(a, b), t3 = _mm256_unpackhi_ps(c, d);
    x = _mm256_shuffle_ps(t0, t1, _MM_SHUFFLE(1, 0, 1, 0));
    y = _mm256_shuffle_ps(t0, t1, _MM_SHUFFLE(3, 2, 3, 2));
    z = _mm256_shuffle_ps(t2, t3, _MM_SHUFFLE(1, 0, 1, 0));
    w = _mm256_shuffle_ps(t2, t3, _MM_SHUFFLE(3, 2, 3, 2));
}

// Eight elements v[0], v[3], ..., v[21] (one corner of eight triangles) in lanes 0-7; `overread` as in
// gather_float3.
TSPACE_TARGET_AVX2 TSPACE_INLINE Avx3 gather8_float3(const char* base, std::size_t step, std::size_t nv,
                                                     const std::uint32_t* v, bool overread) {
    __m128 q0, q1, q2, q3, q4, q5, q6, q7;
    if (overread) {
        q0 = _mm_loadu_ps(reinterpret_cast<const float*>(base + v[0] * step));
        q1 = _mm_loadu_ps(reinterpret_cast<const float*>(base + v[3] * step));
        q2 = _mm_loadu_ps(reinterpret_cast<const float*>(base + v[6] * step));
        q3 = _mm_loadu_ps(reinterpret_cast<const float*>(base + v[9] * step));
        q4 = _mm_loadu_ps(reinterpret_cast<const float*>(base + v[12] * step));
        q5 = _mm_loadu_ps(reinterpret_cast<const float*>(base + v[15] * step));
        q6 = _mm_loadu_ps(reinterpret_cast<const float*>(base + v[18] * step));
        q7 = _mm_loadu_ps(reinterpret_cast<const float*>(base + v[21] * step));
    } else {
        q0 = load_float3(base + v[0] * step, v[0] + 1 < nv);
        q1 = load_float3(base + v[3] * step, v[3] + 1 < nv);
        q2 = load_float3(base + v[6] * step, v[6] + 1 < nv);
        q3 = load_float3(base + v[9] * step, v[9] + 1 < nv);
        q4 = load_float3(base + v[12] * step, v[12] + 1 < nv);
        q5 = load_float3(base + v[15] * step, v[15] + 1 < nv);
        q6 = load_float3(base + v[18] * step, v[18] + 1 < nv);
        q7 = load_float3(base + v[21] * step, v[21] + 1 < nv);
    }
    const __m256 r0 = _mm256_insertf128_ps(_mm256_castps128_ps256(q0), q4, 1);
    const __m256 r1 = _mm256_insertf128_ps(_mm256_castps128_ps256(q1), q5, 1);
    const __m256 r2 = _mm256_insertf128_ps(_mm256_castps128_ps256(q2), q6, 1);
    const __m256 r3 = _mm256_insertf128_ps(_mm256_castps128_ps256(q3), q7, 1);
    Avx3 out;
    __m256 unused;
    transpose_halves(r0, r1, r2, r3, out.x, out.y, out.z, unused);
    return out;
}

// The UVs of v[0], v[3], ..., v[21] as u and v lanes.
TSPACE_TARGET_AVX2 TSPACE_INLINE void gather8_float2(const char* base, std::size_t step, const std::uint32_t* v, __m256& u,
                                                     __m256& w) {
#define TSPACE_LOAD2(k) _mm_loadl_epi64(reinterpret_cast<const __m128i*>(base + v[3 * (k)] * step))
    const __m128i a = _mm_unpacklo_epi64(TSPACE_LOAD2(0), TSPACE_LOAD2(1)), b = _mm_unpacklo_epi64(TSPACE_LOAD2(2), TSPACE_LOAD2(3));
    const __m128i c = _mm_unpacklo_epi64(TSPACE_LOAD2(4), TSPACE_LOAD2(5)), d = _mm_unpacklo_epi64(TSPACE_LOAD2(6), TSPACE_LOAD2(7));
#undef TSPACE_LOAD2
    const __m256 lo = _mm256_castsi256_ps(_mm256_inserti128_si256(_mm256_castsi128_si256(a), c, 1));
    const __m256 hi = _mm256_castsi256_ps(_mm256_inserti128_si256(_mm256_castsi128_si256(b), d, 1));
    u = _mm256_shuffle_ps(lo, hi, _MM_SHUFFLE(2, 0, 2, 0));
    w = _mm256_shuffle_ps(lo, hi, _MM_SHUFFLE(3, 1, 3, 1));
}

TSPACE_TARGET_AVX2 TSPACE_INLINE __m256 dot3(const Avx3& a, const Avx3& b) {
    return _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(a.x, b.x), _mm256_mul_ps(a.y, b.y)), _mm256_mul_ps(a.z, b.z));
}
TSPACE_TARGET_AVX2 TSPACE_INLINE Avx3 sub3(const Avx3& a, const Avx3& b) {
    return {_mm256_sub_ps(a.x, b.x), _mm256_sub_ps(a.y, b.y), _mm256_sub_ps(a.z, b.z)};
}
TSPACE_TARGET_AVX2 TSPACE_INLINE Avx3 scale3(const Avx3& a, __m256 s) {
    return {_mm256_mul_ps(a.x, s), _mm256_mul_ps(a.y, s), _mm256_mul_ps(a.z, s)};
}
// The comparisons of the SSE2 forms: cmplt/cmpgt/cmple/cmpge are ordered (false with NaN), cmpneq unordered.
TSPACE_TARGET_AVX2 TSPACE_INLINE __m256 lt(__m256 a, __m256 b) { return _mm256_cmp_ps(a, b, _CMP_LT_OQ); }
TSPACE_TARGET_AVX2 TSPACE_INLINE __m256 le(__m256 a, __m256 b) { return _mm256_cmp_ps(a, b, _CMP_LE_OQ); }
TSPACE_TARGET_AVX2 TSPACE_INLINE __m256 ge(__m256 a, __m256 b) { return _mm256_cmp_ps(a, b, _CMP_GE_OQ); }
TSPACE_TARGET_AVX2 TSPACE_INLINE __m256 neq(__m256 a, __m256 b) { return _mm256_cmp_ps(a, b, _CMP_NEQ_UQ); }

// Corner c of eight triangles (vertices v[3k + c]), transposed to lanes.
template <class Steps>
TSPACE_TARGET_AVX2 TSPACE_INLINE void gather8_corner(const BlockStreams<Steps>& s, const std::uint32_t* v, int c, bool overread,
                                                     __m256 ps, Avx3& p, Avx3& n, __m256& u, __m256& w) {
    p = scale3(gather8_float3(s.pos, s.step.pos, s.nv, v + c, overread), ps);
    n = gather8_float3(s.nrm, s.step.nrm, s.nv, v + c, overread);
    gather8_float2(s.uv, s.step.uv, v + c, u, w);
}

// solve4 in eight AVX2 lanes, the same operations.
struct Solve8 {
    Avx3 fn, dir;
    __m256 mirrored, fn2, dir2;
    int ok_bits;
};
TSPACE_TARGET_AVX2 TSPACE_INLINE Solve8 solve8(const Avx3& p0, const Avx3& p1, const Avx3& p2, __m256 u0, __m256 u1, __m256 u2,
                                               __m256 w0, __m256 w1, __m256 w2, bool float_ok) {
    Solve8 r;
    const Avx3 e1 = sub3(p1, p0), e2 = sub3(p2, p0);
    const __m256 d1u = _mm256_sub_ps(u1, u0), d1v = _mm256_sub_ps(w1, w0);
    const __m256 d2u = _mm256_sub_ps(u2, u0), d2v = _mm256_sub_ps(w2, w0);
    const __m256 det = _mm256_sub_ps(_mm256_mul_ps(d1u, d2v), _mm256_mul_ps(d2u, d1v));
    r.fn = {_mm256_sub_ps(_mm256_mul_ps(e1.y, e2.z), _mm256_mul_ps(e2.y, e1.z)), _mm256_sub_ps(_mm256_mul_ps(e1.z, e2.x), _mm256_mul_ps(e2.z, e1.x)),
            _mm256_sub_ps(_mm256_mul_ps(e1.x, e2.y), _mm256_mul_ps(e2.x, e1.y))};
    const __m256 zero = _mm256_setzero_ps();
    r.mirrored = lt(det, zero);
    const __m256 flip = _mm256_and_ps(r.mirrored, _mm256_set1_ps(-0.0f));
    r.dir = {_mm256_xor_ps(_mm256_sub_ps(_mm256_mul_ps(e1.x, d2v), _mm256_mul_ps(e2.x, d1v)), flip),
             _mm256_xor_ps(_mm256_sub_ps(_mm256_mul_ps(e1.y, d2v), _mm256_mul_ps(e2.y, d1v)), flip),
             _mm256_xor_ps(_mm256_sub_ps(_mm256_mul_ps(e1.z, d2v), _mm256_mul_ps(e2.z, d1v)), flip)};
    const __m256 det2 = _mm256_mul_ps(det, det);
    r.fn2 = dot3(r.fn, r.fn);
    r.dir2 = dot3(r.dir, r.dir);
    const __m256 eps2 = _mm256_set1_ps(float(4.0 * kDegenerateSine * kDegenerateSine)), huge = _mm256_set1_ps(3.0e38f);
    const __m256 duv1 = _mm256_add_ps(_mm256_mul_ps(d1u, d1u), _mm256_mul_ps(d1v, d1v));
    const __m256 duv2 = _mm256_add_ps(_mm256_mul_ps(d2u, d2u), _mm256_mul_ps(d2v, d2v));
    const __m256 uvq = _mm256_mul_ps(_mm256_mul_ps(eps2, duv1), duv2);
    const __m256 pq = _mm256_mul_ps(_mm256_mul_ps(eps2, dot3(e1, e1)), dot3(e2, e2));
    const __m256 ok = _mm256_and_ps(_mm256_and_ps(_mm256_and_ps(lt(uvq, det2), lt(det2, huge)), _mm256_and_ps(lt(pq, r.fn2), lt(r.fn2, huge))),
                                    _mm256_and_ps(_mm256_and_ps(lt(zero, r.dir2), lt(r.dir2, huge)), lt(r.fn2, _mm256_mul_ps(huge, r.dir2))));
    r.ok_bits = float_ok ? _mm256_movemask_ps(ok) : 0;
    return r;
}

// gram_schmidt4 in eight AVX2 lanes, the same operations: returns the lanes where it holds.
TSPACE_TARGET_AVX2 TSPACE_INLINE __m256 gram_schmidt8(const Avx3& t, const Avx3& normal, Avx3& T) {
    const __m256 n2 = dot3(normal, normal), t2 = dot3(t, t);
    const __m256 in_range = _mm256_and_ps(_mm256_and_ps(ge(n2, _mm256_set1_ps(1e-20f)), le(n2, _mm256_set1_ps(1e20f))),
                                          _mm256_and_ps(ge(t2, _mm256_set1_ps(1e-30f)), le(t2, _mm256_set1_ps(1e30f))));
    const __m256 one = _mm256_set1_ps(1.0f);
    const Avx3 n = scale3(normal, _mm256_div_ps(one, _mm256_sqrt_ps(n2)));
    const Avx3 p = sub3(t, scale3(n, dot3(n, t)));
    const __m256 p2 = dot3(p, p);
    T = scale3(p, _mm256_div_ps(one, _mm256_sqrt_ps(p2)));
    return _mm256_and_ps(in_range, _mm256_cmp_ps(p2, _mm256_mul_ps(_mm256_set1_ps(0.25f), t2), _CMP_GT_OQ));
}

// f(k, row k) for k = 0 .. 7 in order, row k being half k / 4 of r[k % 4] (what transpose_halves of four
// lane registers leaves: lane k's x y z w).
template <class F>
TSPACE_TARGET_AVX2 TSPACE_INLINE void for_each_row8(__m256 r0, __m256 r1, __m256 r2, __m256 r3, F&& f) {
    f(0, _mm256_castps256_ps128(r0));
    f(1, _mm256_castps256_ps128(r1));
    f(2, _mm256_castps256_ps128(r2));
    f(3, _mm256_castps256_ps128(r3));
    f(4, _mm256_extractf128_ps(r0, 1));
    f(5, _mm256_extractf128_ps(r1, 1));
    f(6, _mm256_extractf128_ps(r2, 1));
    f(7, _mm256_extractf128_ps(r3, 1));
}

// 16-lane forms for AVX-512 code (mikktspace.hpp, fast.hpp). AVX-512 brings FMA, so only the header's
// TSPACE_EXACT_FP_BEGIN keeps a multiply and an add apart. Clang takes an intrinsic's contraction from where
// the intrinsic is defined (immintrin.h, outside that region), so the arithmetic of the AVX-512 passes is
// written with vector operators (a * b + c), which the region governs, not with _mm512_mul_ps and kin.
// (Clang's -ffp-contract=fast disregards every pragma: built so, no source can keep the lanes' bits.)
struct Avx16x3 {
    __m512 x, y, z;
};
TSPACE_TARGET_AVX512 TSPACE_INLINE __m512 dot16(const Avx16x3& a, const Avx16x3& b) {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
TSPACE_TARGET_AVX512 TSPACE_INLINE Avx16x3 sub16(const Avx16x3& a, const Avx16x3& b) {
    return {a.x - b.x, a.y - b.y, a.z - b.z};
}
TSPACE_TARGET_AVX512 TSPACE_INLINE Avx16x3 scale16(const Avx16x3& a, __m512 s) {
    return {a.x * s, a.y * s, a.z * s};
}

TSPACE_AVX512_REGION_BEGIN
// _MM_TRANSPOSE4_PS of each 128-bit quarter: rows a b c d in, columns x y z w out.
TSPACE_TARGET_AVX512 TSPACE_INLINE void transpose_quarters(__m512 a, __m512 b, __m512 c, __m512 d, __m512& x, __m512& y,
                                                           __m512& z, __m512& w) {
    const __m512 t0 = _mm512_unpacklo_ps(a, b), t1 = _mm512_unpacklo_ps(c, d);
    const __m512 t2 = _mm512_unpackhi_ps(a, b), t3 = _mm512_unpackhi_ps(c, d);
    x = _mm512_shuffle_ps(t0, t1, _MM_SHUFFLE(1, 0, 1, 0));
    y = _mm512_shuffle_ps(t0, t1, _MM_SHUFFLE(3, 2, 3, 2));
    z = _mm512_shuffle_ps(t2, t3, _MM_SHUFFLE(1, 0, 1, 0));
    w = _mm512_shuffle_ps(t2, t3, _MM_SHUFFLE(3, 2, 3, 2));
}

// f(k, row k) for k = 0 .. 15 in order, row k being quarter k / 4 of r[k % 4] (what transpose_quarters of
// four lane registers leaves: lane k's x y z w). f takes 128-bit values only (a lambda has no target).
template <class F>
TSPACE_TARGET_AVX512 TSPACE_INLINE void for_each_row16(__m512 r0, __m512 r1, __m512 r2, __m512 r3, F&& f) {
    f(0, _mm512_castps512_ps128(r0));
    f(1, _mm512_castps512_ps128(r1));
    f(2, _mm512_castps512_ps128(r2));
    f(3, _mm512_castps512_ps128(r3));
    f(4, _mm512_extractf32x4_ps(r0, 1));
    f(5, _mm512_extractf32x4_ps(r1, 1));
    f(6, _mm512_extractf32x4_ps(r2, 1));
    f(7, _mm512_extractf32x4_ps(r3, 1));
    f(8, _mm512_extractf32x4_ps(r0, 2));
    f(9, _mm512_extractf32x4_ps(r1, 2));
    f(10, _mm512_extractf32x4_ps(r2, 2));
    f(11, _mm512_extractf32x4_ps(r3, 2));
    f(12, _mm512_extractf32x4_ps(r0, 3));
    f(13, _mm512_extractf32x4_ps(r1, 3));
    f(14, _mm512_extractf32x4_ps(r2, 3));
    f(15, _mm512_extractf32x4_ps(r3, 3));
}

// Four 128-bit rows as the quarters of one register.
TSPACE_TARGET_AVX512 TSPACE_INLINE __m512 quarters16(__m128 a, __m128 b, __m128 c, __m128 d) {
    return _mm512_insertf32x4(_mm512_insertf32x4(_mm512_insertf32x4(_mm512_castps128_ps512(a), b, 1), c, 2), d, 3);
}
TSPACE_TARGET_AVX512 TSPACE_INLINE __mmask16 lt16(__m512 a, __m512 b) { return _mm512_cmp_ps_mask(a, b, _CMP_LT_OQ); }

// Elements v[0], v[3], ..., v[45] (one corner of sixteen triangles) in lanes 0-15, each read as 16 bytes: the
// 16-wide blocks never hold the stream's last element (their callers send such a block as two 8-wide ones, so
// the loads here have no per-element branch and fold into the inserts). Register i holds elements i, i + 4,
// i + 8, i + 12 in its quarters before the transpose.
TSPACE_TARGET_AVX512 TSPACE_INLINE Avx16x3 gather16_float3(const char* base, std::size_t step, const std::uint32_t* v) {
    const auto load = [&](int k) TSPACE_LAMBDA_INLINE { return _mm_loadu_ps(reinterpret_cast<const float*>(base + v[3 * k] * step)); };
    // (Written out: GCC -O2 keeps arrays of vectors written in loops in memory. No lambda here or below
    // handles 512-bit values: Clang gives lambdas no target attribute.)
    const __m512 r0 = quarters16(load(0), load(4), load(8), load(12)), r1 = quarters16(load(1), load(5), load(9), load(13));
    const __m512 r2 = quarters16(load(2), load(6), load(10), load(14)), r3 = quarters16(load(3), load(7), load(11), load(15));
    Avx16x3 out;
    __m512 unused;
    transpose_quarters(r0, r1, r2, r3, out.x, out.y, out.z, unused);
    return out;
}

// The UVs of v[0], v[3], ..., v[45] as u and v lanes.
TSPACE_TARGET_AVX512 TSPACE_INLINE void gather16_float2(const char* base, std::size_t step, const std::uint32_t* v, __m512& u,
                                                        __m512& w) {
    const auto pair = [&](int k) TSPACE_LAMBDA_INLINE {  // elements k and k + 1 as one 128-bit row (movq, movhps)
        const __m128 lo = _mm_castsi128_ps(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(base + v[3 * k] * step)));
        return _mm_loadh_pi(lo, reinterpret_cast<const __m64*>(base + v[3 * k + 3] * step));
    };
    // lo: pairs (0 1) (4 5) (8 9) (12 13), hi: (2 3) (6 7) (10 11) (14 15); the shuffle keeps quarter order.
    const __m512 lo = quarters16(pair(0), pair(4), pair(8), pair(12)), hi = quarters16(pair(2), pair(6), pair(10), pair(14));
    u = _mm512_shuffle_ps(lo, hi, _MM_SHUFFLE(2, 0, 2, 0));
    w = _mm512_shuffle_ps(lo, hi, _MM_SHUFFLE(3, 1, 3, 1));
}

// Set bits of a 16-bit lane mask (without the popcnt target, which AVX-512 F does not imply).
inline unsigned popcount16(unsigned x) {
    x = x - (x >> 1 & 0x5555u);
    x = (x & 0x3333u) + (x >> 2 & 0x3333u);
    x = (x + (x >> 4)) & 0x0f0fu;
    return (x & 0xffu) + (x >> 8);
}

// solve4 (and float_solve) for sixteen triangles t .. t + 15, vertices v[3k + c] (the positions' entries; vu
// the UVs', the same for index steps), their positions (times the prescale ps) and UVs loaded here: the face
// normal E1 x E2, dir = dP/du |det|, the mirrored lanes, and the lanes float can judge (ok_bits, none unless
// float_ok).
struct Solve16 {
    Avx16x3 fn, dir;
    __mmask16 mirrored;
    __m512 fn2, dir2;
    unsigned ok_bits;
};
template <class Steps>
TSPACE_TARGET_AVX512 TSPACE_INLINE Solve16 solve16(const BlockStreams<Steps>& s, const std::uint32_t* v, const std::uint32_t* vu,
                                                   float ps, bool float_ok) {
    Solve16 r;
    const __m512 ps16 = _mm512_set1_ps(ps);
    const Avx16x3 p0 = scale16(gather16_float3(s.pos, s.step.pos, v), ps16);
    const Avx16x3 p1 = scale16(gather16_float3(s.pos, s.step.pos, v + 1), ps16);
    const Avx16x3 p2 = scale16(gather16_float3(s.pos, s.step.pos, v + 2), ps16);
    __m512 u0, u1, u2, w0, w1, w2;
    gather16_float2(s.uv, s.step.uv, vu, u0, w0);
    gather16_float2(s.uv, s.step.uv, vu + 1, u1, w1);
    gather16_float2(s.uv, s.step.uv, vu + 2, u2, w2);
    // e1, e2, fn and dir as fast_block8 and solve4 form them, lane by lane.
    const Avx16x3 e1 = sub16(p1, p0), e2 = sub16(p2, p0);
    const __m512 d1u = u1 - u0, d1v = w1 - w0;
    const __m512 d2u = u2 - u0, d2v = w2 - w0;
    const __m512 det = d1u * d2v - d2u * d1v;
    r.fn = {e1.y * e2.z - e2.y * e1.z, e1.z * e2.x - e2.z * e1.x, e1.x * e2.y - e2.x * e1.y};
    const __m512 zero = _mm512_setzero_ps();
    r.mirrored = _mm512_cmp_ps_mask(det, zero, _CMP_LT_OQ);
    const __m512 flip = _mm512_maskz_mov_ps(r.mirrored, _mm512_set1_ps(-0.0f));
    r.dir = {_mm512_xor_ps(e1.x * d2v - e2.x * d1v, flip), _mm512_xor_ps(e1.y * d2v - e2.y * d1v, flip),
             _mm512_xor_ps(e1.z * d2v - e2.z * d1v, flip)};
    const __m512 det2 = det * det;
    r.fn2 = dot16(r.fn, r.fn);
    r.dir2 = dot16(r.dir, r.dir);
    const __m512 eps2 = _mm512_set1_ps(float(4.0 * kDegenerateSine * kDegenerateSine)), huge = _mm512_set1_ps(3.0e38f);
    const __m512 duv1 = d1u * d1u + d1v * d1v;
    const __m512 duv2 = d2u * d2u + d2v * d2v;
    const __m512 uvq = eps2 * duv1 * duv2;
    const __m512 pq = eps2 * dot16(e1, e1) * dot16(e2, e2);
    // The seven tests as seven independent compares joined by a tree of mask ANDs. Written as one `&` chain,
    // GCC made each compare a masked one on the previous result: seven compares in series (~4 cycles each) on
    // the path to the weight's division. The empty asm keeps each mask in a register of its own; the mask is
    // the same, so are the bits (triangle pass 3.90 -> 3.82 ms on the 1M torus, docs/benchmarks.md session 33).
    __mmask16 c0 = lt16(uvq, det2), c1 = lt16(det2, huge), c2 = lt16(pq, r.fn2), c3 = lt16(r.fn2, huge), c4 = lt16(zero, r.dir2),
              c5 = lt16(r.dir2, huge), c6 = lt16(r.fn2, huge * r.dir2);
    __asm__("" : "+k"(c0), "+k"(c1), "+k"(c2), "+k"(c3), "+k"(c4), "+k"(c5), "+k"(c6));
    const __mmask16 ok = _kand_mask16(_kand_mask16(_kand_mask16(c0, c1), _kand_mask16(c2, c3)), _kand_mask16(_kand_mask16(c4, c5), c6));
    r.ok_bits = float_ok ? unsigned(ok) : 0u;
    return r;
}

// gram_schmidt4 in sixteen lanes, the same operations: returns the lanes where it holds.
TSPACE_TARGET_AVX512 TSPACE_INLINE __mmask16 gram_schmidt16(const Avx16x3& t, const Avx16x3& normal, Avx16x3& T) {
    const __m512 n2 = dot16(normal, normal), t2 = dot16(t, t);
    const __mmask16 in_range =
        _mm512_cmp_ps_mask(n2, _mm512_set1_ps(1e-20f), _CMP_GE_OQ) & _mm512_cmp_ps_mask(n2, _mm512_set1_ps(1e20f), _CMP_LE_OQ) &
        _mm512_cmp_ps_mask(t2, _mm512_set1_ps(1e-30f), _CMP_GE_OQ) & _mm512_cmp_ps_mask(t2, _mm512_set1_ps(1e30f), _CMP_LE_OQ);
    const __m512 one = _mm512_set1_ps(1.0f);
    const Avx16x3 n = scale16(normal, one / _mm512_sqrt_ps(n2));
    const Avx16x3 p = sub16(t, scale16(n, dot16(n, t)));
    const __m512 p2 = dot16(p, p);
    T = scale16(p, one / _mm512_sqrt_ps(p2));
    return in_range & _mm512_cmp_ps_mask(p2, _mm512_set1_ps(0.25f) * t2, _CMP_GT_OQ);
}
TSPACE_AVX512_REGION_END
#endif

}  // namespace tspace::detail
TSPACE_EXACT_FP_END
#endif  // TSPACE_HAVE_SSE2
