// tspace: the flat method: every corner gets its own triangle's tangent, orthonormalised against the corner's
// normal. Output vertex k is corner k (remap[k] = its input vertex, indices[k] = k). fast's float solve and
// float Gram-Schmidt (accumulate.hpp) where float can judge the triangle, the double ones elsewhere; sixteen
// triangles at a time with AVX-512, eight with AVX2 or four with SSE2, the same operations lane by lane
// (tests/test_simd.cpp).
#pragma once

#include <tspace/accumulate.hpp>
#include <tspace/simd.hpp>

#include <algorithm>
#include <cstring>
#include <type_traits>

TSPACE_EXACT_FP_BEGIN

namespace tspace {
namespace detail {

// Triangle t with vertices v (range-checked by validate): its three corners' frames, remap and indices.
TSPACE_INLINE void flat_triangle(const MeshInput& m, const TangentOutput& out, const Prescale& pre, std::size_t t,
                                 const std::uint32_t v[3], Report& r) {
    const FloatFrameWriter write{out};
    const glm::vec3 q0 = m.positions[v[0]], q1 = m.positions[v[1]], q2 = m.positions[v[2]];
    const glm::vec2 t0 = m.uvs[v[0]], t1 = m.uvs[v[1]], t2 = m.uvs[v[2]];
    const FloatSolve fs = float_solve(pre.float_ok, q0 * pre.ps, q1 * pre.ps, q2 * pre.ps, t0, t1, t2);
    glm::vec3 dir = fs.dir, face = fs.fn;
    bool usable = true, mirrored = fs.det < 0.0f;
    if (!fs.ok) {
        const TriangleTangent s = solve_triangle(q0, q1, q2, t0, t1, t2);
        r.non_finite_triangles += !s.finite;
        r.uv_degenerate += s.finite && s.uv_degenerate;
        r.position_degenerate += s.finite && s.position_degenerate;
        usable = s.finite && !s.degenerate();
        dir = usable ? glm::vec3(glm::normalize(s.dpdu)) : glm::vec3(0.0f);
        face = usable ? glm::vec3(s.face_normal / glm::length(s.face_normal)) : glm::vec3(0.0f);
        mirrored = s.uv_determinant < 0.0;
    }
    r.mirrored += usable && mirrored;
    for (int c = 0; c < 3; ++c) {
        const std::size_t k = 3 * t + std::size_t(c);
        const glm::vec3 normal = m.normals[v[c]];
        const bool negative = usable && (mirrored != (dot_exact(normal, face) < 0.0f));
        const unsigned f = write(k, dir, normal, negative ? -1.0f : 1.0f);  // a zero dir: N's fallback frame
        r.fallback_frames += f & 1;
        r.invalid_normals += f >> 1;
        if (out.remap) out.remap[k] = v[c];
        if (out.indices) out.indices[k] = static_cast<std::uint32_t>(k);
    }
}

template <class Corners>
TSPACE_NOINLINE void flat_triangle_out_of_line(const MeshInput& m, const TangentOutput& out, const Prescale& pre,
                                               std::size_t t, const Corners& corners, Report& r) {
    const std::uint32_t v[3] = {corners(3 * t), corners(3 * t + 1), corners(3 * t + 2)};
    flat_triangle(m, out, pre, t, v, r);
}

#if TSPACE_HAVE_SSE2
// Corner `slot` of a block lane: its frame row stored where float Gram-Schmidt held (good), else
// FloatFrameWriter on the lane's dir (*dx, *dy, *dz: read only then) by its double path; nothing for a lane
// float could not judge (ok false), which flat_triangle then takes whole.
TSPACE_INLINE void flat_corner(const MeshInput& m, const FloatFrameWriter& write, char* base, std::size_t step, std::size_t slot,
                               __m128 frame, bool ok, bool good, bool negative, const float* dx, const float* dy,
                               const float* dz, std::uint32_t vertex, Report& r) {
    if (!ok) return;
    if (good) {
        _mm_storeu_ps(reinterpret_cast<float*>(base + slot * step), frame);
        return;
    }
    const unsigned f = write(slot, glm::vec3(*dx, *dy, *dz), m.normals[vertex], negative ? -1.0f : 1.0f);
    r.fallback_frames += f & 1;
    r.invalid_normals += f >> 1;
}
#endif

#if TSPACE_HAVE_SSE2
// Triangles t .. t + 3: lanes float judged get their corners' frames written four at a time; a corner whose
// float Gram-Schmidt does not hold goes through FloatFrameWriter (its double path), a lane float did not
// judge through flat_triangle.
template <class Corners, class Steps>
TSPACE_INLINE void flat_block4(const MeshInput& m, const TangentOutput& out, const Prescale& pre,
                               const BlockStreams<Steps>& streams, const Corners& corners, std::size_t t, Report& r) {
    std::uint32_t v[12];
    for (int c = 0; c < 12; ++c) v[c] = corners(3 * t + std::size_t(c));
    std::uint32_t max_index = v[0];
    for (int c = 1; c < 12; ++c) max_index = std::max(max_index, v[c]);
    const bool overread = max_index + 1 < m.vertex_count;
    const __m128 ps = _mm_set1_ps(pre.ps);
    Sse3 p[3], nrm[3];
    __m128 u[3], w[3];
    for (int c = 0; c < 3; ++c) gather_corner(streams, v, c, overread, ps, p[c], nrm[c], u[c], w[c]);
    const Solve4 S = solve4(p[0], p[1], p[2], u[0], u[1], u[2], w[0], w[1], w[2], pre.float_ok);
    const unsigned mirrored_ok = unsigned(_mm_movemask_ps(S.mirrored) & S.ok_bits);
    r.mirrored += (mirrored_ok & 1) + (mirrored_ok >> 1 & 1) + (mirrored_ok >> 2 & 1) + (mirrored_ok >> 3);
    const std::size_t step = out.tangent_stride ? out.tangent_stride : 16;
    char* const base = reinterpret_cast<char*>(out.tangents);
    const FloatFrameWriter write{out};
    for (int c = 0; c < 3; ++c) {
        Sse3 T;
        const int good = _mm_movemask_ps(gram_schmidt4(S.dir, nrm[c], T)) & S.ok_bits;
        const __m128 negative = _mm_xor_ps(S.mirrored, _mm_cmplt_ps(dot3(nrm[c], S.fn), _mm_setzero_ps()));
        __m128 x = T.x, y = T.y, z = T.z, sign = _mm_or_ps(_mm_set1_ps(1.0f), _mm_and_ps(negative, _mm_set1_ps(-0.0f)));
        _MM_TRANSPOSE4_PS(x, y, z, sign);
        const __m128 frame[4] = {x, y, z, sign};
        const unsigned negative_bits = unsigned(_mm_movemask_ps(negative));
        float dx[4], dy[4], dz[4];  // dir by lane, for corners float Gram-Schmidt cannot take
        if (good != S.ok_bits) {
            _mm_storeu_ps(dx, S.dir.x);
            _mm_storeu_ps(dy, S.dir.y);
            _mm_storeu_ps(dz, S.dir.z);
        }
        for (int k = 0; k < 4; ++k)
            flat_corner(m, write, base, step, 3 * (t + std::size_t(k)) + std::size_t(c), frame[k], S.ok_bits >> k & 1, good >> k & 1,
                        negative_bits >> k & 1, dx + k, dy + k, dz + k, v[3 * k + c], r);
    }
    for (int k = 0; k < 4; ++k)
        if (!(S.ok_bits >> k & 1)) flat_triangle_out_of_line(m, out, pre, t + std::size_t(k), corners, r);
    if (out.remap) std::memcpy(out.remap + 3 * t, v, sizeof v);
    if (out.indices)
        for (int c = 0; c < 12; ++c) out.indices[3 * t + std::size_t(c)] = std::uint32_t(3 * t + std::size_t(c));
}
#endif

#if TSPACE_HAVE_AVX2_DISPATCH
// flat_block4 with eight triangles t .. t + 7 (vertices v[3k + c], in range) in AVX2 lanes: the same operations
// lane by lane (solve8, gram_schmidt8), so the same bits. Called only where cpu_has_avx2().
template <class Corners, class Steps>
TSPACE_TARGET_AVX2 TSPACE_INLINE void flat_block8(const MeshInput& m, const TangentOutput& out, const Prescale& pre,
                                                  const BlockStreams<Steps>& s, const Corners& corners, const std::uint32_t* v,
                                                  bool overread, std::size_t t, Report& r) {
    const __m256 ps = _mm256_set1_ps(pre.ps);
    Avx3 p[3], nrm[3];
    __m256 u[3], w[3];
    for (int c = 0; c < 3; ++c) gather8_corner(s, v, c, overread, ps, p[c], nrm[c], u[c], w[c]);
    const Solve8 S = solve8(p[0], p[1], p[2], u[0], u[1], u[2], w[0], w[1], w[2], pre.float_ok);
    const unsigned ok_bits = unsigned(S.ok_bits);
    const unsigned mirrored_ok = unsigned(_mm256_movemask_ps(S.mirrored)) & ok_bits;
    for (int k = 0; k < 8; ++k) r.mirrored += mirrored_ok >> k & 1;
    const std::size_t step = out.tangent_stride ? out.tangent_stride : 16;
    char* const base = reinterpret_cast<char*>(out.tangents);
    const FloatFrameWriter write{out};
    for (int c = 0; c < 3; ++c) {
        Avx3 T;
        const unsigned good = unsigned(_mm256_movemask_ps(gram_schmidt8(S.dir, nrm[c], T))) & ok_bits;
        const __m256 negative = _mm256_xor_ps(S.mirrored, lt(dot3(nrm[c], S.fn), _mm256_setzero_ps()));
        const unsigned negative_bits = unsigned(_mm256_movemask_ps(negative));
        // Lane k's frame x y z w, row k of the transpose.
        __m256 r0, r1, r2, r3;
        transpose_halves(T.x, T.y, T.z, _mm256_or_ps(_mm256_set1_ps(1.0f), _mm256_and_ps(negative, _mm256_set1_ps(-0.0f))), r0, r1, r2, r3);
        alignas(32) float dx[8], dy[8], dz[8];  // dir by lane, for corners float Gram-Schmidt cannot take
        if (good != ok_bits) {
            _mm256_store_ps(dx, S.dir.x);
            _mm256_store_ps(dy, S.dir.y);
            _mm256_store_ps(dz, S.dir.z);
        }
        for_each_row8(r0, r1, r2, r3, [&](int k, __m128 frame) TSPACE_LAMBDA_INLINE {
            flat_corner(m, write, base, step, 3 * (t + std::size_t(k)) + std::size_t(c), frame, ok_bits >> k & 1, good >> k & 1,
                        negative_bits >> k & 1, dx + k, dy + k, dz + k, v[3 * k + c], r);
        });
    }
    for (int k = 0; k < 8; ++k)
        if (!(ok_bits >> k & 1)) flat_triangle_out_of_line(m, out, pre, t + std::size_t(k), corners, r);
    if (out.remap) std::memcpy(out.remap + 3 * t, v, 24 * sizeof(std::uint32_t));
    if (out.indices)
        for (int c = 0; c < 24; ++c) out.indices[3 * t + std::size_t(c)] = std::uint32_t(3 * t + std::size_t(c));
}

// The 8-wide blocks over all whole groups of eight from t on (indices validated); returns where they stop.
template <class Corners, class Steps>
TSPACE_TARGET_AVX2 std::size_t flat_blocks8(const MeshInput& m, const TangentOutput& out, const Prescale& pre,
                                            const BlockStreams<Steps> s, const Corners corners, std::size_t t, Report& r) {
    const std::size_t nt = m.triangle_count();
    for (; t + 8 <= nt; t += 8) {
        std::uint32_t v[24];
        for (int c = 0; c < 24; ++c) v[c] = corners(3 * t + std::size_t(c));
        std::uint32_t max_index = v[0];
        for (int c = 1; c < 24; ++c) max_index = std::max(max_index, v[c]);
        flat_block8(m, out, pre, s, corners, v, max_index + 1 < m.vertex_count, t, r);
    }
    return t;
}

TSPACE_AVX512_REGION_BEGIN
// flat_block4 with sixteen triangles t .. t + 15 (vertices v[3k + c], in range, none the last) in AVX-512 lanes: the same
// operations lane by lane (solve16, gram_schmidt16), so the same bits. Called only where cpu_has_avx512().
template <class Corners, class Steps>
TSPACE_TARGET_AVX512 TSPACE_INLINE void flat_block16(const MeshInput& m, const TangentOutput& out, const Prescale& pre,
                                                     const BlockStreams<Steps>& s, const Corners& corners, const std::uint32_t* v,
                                                     std::size_t t, Report& r) {
    const Solve16 S = solve16(s, v, v, pre.ps, pre.float_ok);
    const unsigned ok_bits = S.ok_bits;
    r.mirrored += popcount16(unsigned(S.mirrored) & ok_bits);
    const std::size_t step = out.tangent_stride ? out.tangent_stride : 16;
    char* const base = reinterpret_cast<char*>(out.tangents);
    const FloatFrameWriter write{out};
    const __m512 one = _mm512_set1_ps(1.0f), minus_one = _mm512_set1_ps(-1.0f);
    for (int c = 0; c < 3; ++c) {
        const Avx16x3 nrm = gather16_float3(s.nrm, s.step.nrm, v + c);
        Avx16x3 T;
        const unsigned good = gram_schmidt16(S.dir, nrm, T) & ok_bits;
        const unsigned negative = S.mirrored ^ lt16(dot16(nrm, S.fn), _mm512_setzero_ps());
        // Lane k's frame x y z w, row k of the transpose.
        __m512 r0, r1, r2, r3;
        transpose_quarters(T.x, T.y, T.z, _mm512_mask_blend_ps(__mmask16(negative), one, minus_one), r0, r1, r2, r3);
        alignas(64) float dx[16], dy[16], dz[16];  // dir by lane, for corners float Gram-Schmidt cannot take
        if (good != ok_bits) {
            _mm512_store_ps(dx, S.dir.x);
            _mm512_store_ps(dy, S.dir.y);
            _mm512_store_ps(dz, S.dir.z);
        }
        for_each_row16(r0, r1, r2, r3, [&](int k, __m128 frame) TSPACE_LAMBDA_INLINE {
            flat_corner(m, write, base, step, 3 * (t + std::size_t(k)) + std::size_t(c), frame, ok_bits >> k & 1, good >> k & 1,
                        negative >> k & 1, dx + k, dy + k, dz + k, v[3 * k + c], r);
        });
    }
    for (int k = 0; k < 16; ++k)
        if (!(ok_bits >> k & 1)) flat_triangle_out_of_line(m, out, pre, t + std::size_t(k), corners, r);
    if (out.remap) std::memcpy(out.remap + 3 * t, v, 48 * sizeof(std::uint32_t));
    if (out.indices) {  // corner k is output vertex k
        const __m512i first = _mm512_add_epi32(_mm512_set1_epi32(int(3 * t)), _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15));
        for (int q = 0; q < 3; ++q)
            _mm512_storeu_si512(out.indices + 3 * t + std::size_t(16 * q), _mm512_add_epi32(first, _mm512_set1_epi32(16 * q)));
    }
}

// Sixteen triangles as two 8-wide blocks (the block holding the last vertex, once per mesh at most). Out of line,
// as fast_two_blocks8 is: two inlined copies of flat_block8 inside the 16-wide loop leave that loop's register
// allocation to whatever else the translation unit holds.
template <class Corners, class Steps>
TSPACE_NOINLINE TSPACE_TARGET_AVX2 void flat_two_blocks8(const MeshInput& m, const TangentOutput& out, const Prescale& pre,
                                                         const BlockStreams<Steps>& s, const Corners& corners,
                                                         const std::uint32_t* v, std::size_t t, Report& r) {
    flat_block8(m, out, pre, s, corners, v, false, t, r);
    flat_block8(m, out, pre, s, corners, v + 24, false, t + 8, r);
}

// The 16-wide blocks over all whole groups of sixteen from t on (indices validated); returns where they stop.
template <class Corners, class Steps>
TSPACE_TARGET_AVX512 std::size_t flat_blocks16(const MeshInput& m, const TangentOutput& out, const Prescale& pre,
                                               const BlockStreams<Steps> s, const Corners corners, std::size_t t, Report& r) {
    const std::size_t nt = m.triangle_count();
    for (; t + 16 <= nt; t += 16) {
        std::uint32_t local[48], max_index;
        const std::uint32_t* v = block16_vertices(corners, t, local, max_index);
        if (max_index + 1 < m.vertex_count) {
            flat_block16(m, out, pre, s, corners, v, t, r);
        } else {  // the last vertex, whose 16-byte loads would read past the streams: two 8-wide blocks
            flat_two_blocks8(m, out, pre, s, corners, v, t, r);
        }
    }
    return t;
}
TSPACE_AVX512_REGION_END
#endif

template <int kLanes, class Corners>
void flat_pass(const MeshInput& m, const TangentOutput& out, const Prescale& pre, const Corners corners, Report& r) {
    const std::size_t nt = m.triangle_count();
    std::size_t t = 0;
#if TSPACE_HAVE_SSE2
    if constexpr (kLanes > 1) {
        const std::size_t ps = m.positions.step(), ns = m.normals.step(), us = m.uvs.step();
        const char* pos = static_cast<const char*>(m.positions.data);
        const char* nrm = static_cast<const char*>(m.normals.data);
        const char* uv = static_cast<const char*>(m.uvs.data);
        // Blocks only where they can help: a float prescale exists, no bitangent stream, 12-byte elements.
        if (pre.float_ok && !out.bitangents && ps >= 12 && ns >= 12) {
            const auto blocks = [&](const auto& s) {
#if TSPACE_HAVE_AVX2_DISPATCH
                if (kLanes >= 16 && cpu_has_avx512()) t = flat_blocks16(m, out, pre, s, corners, t, r);
                if (kLanes >= 8 && cpu_has_avx2()) t = flat_blocks8(m, out, pre, s, corners, t, r);
#endif
                for (; t + 4 <= nt; t += 4) flat_block4(m, out, pre, s, corners, t, r);
            };
            if (ps == 12 && ns == 12 && us == 8)
                blocks(BlockStreams<PackedSteps>{pos, nrm, uv, {}, m.vertex_count});
            else
                blocks(BlockStreams<RuntimeSteps>{pos, nrm, uv, {ps, ns, us}, m.vertex_count});
        }
    }
#endif
    for (; t < nt; ++t) {
        const std::uint32_t v[3] = {corners(3 * t), corners(3 * t + 1), corners(3 * t + 2)};
        flat_triangle(m, out, pre, t, v, r);
    }
}

// kLanes: 1 the scalar pass alone, 4 SSE2 blocks where available, 8 AVX2 ones too where the CPU has them, 16
// (the default) AVX-512 ones too where it has those.
template <int kLanes = 16>
Report flat_frames(const MeshInput& m, const TangentOutput& out) {
    Report r = validate(m, out);  // indices in range from here on
    if (!r.ok()) return r;
    const std::size_t nc = 3 * m.triangle_count();
    r.vertex_count = m.indexed() ? nc : m.vertex_count;
    if (out.capacity < r.vertex_count) { Report e = fail(Status::capacity_too_small); e.vertex_count = r.vertex_count; return e; }
    if (m.indexed() && !out.indices) return fail(Status::needs_index_output);
    const Prescale pre = prescale_of(m);
    if (m.indices.type == IndexType::u32)
        flat_pass<kLanes>(m, out, pre, U32Corners{static_cast<const std::uint32_t*>(m.indices.data)}, r);
    else if (m.indices.type == IndexType::u16)
        flat_pass<kLanes>(m, out, pre, U16Corners{static_cast<const std::uint16_t*>(m.indices.data)}, r);
    else
        flat_pass<kLanes>(m, out, pre, NoIndexCorners{}, r);
    return r;
}

}  // namespace detail
}  // namespace tspace

TSPACE_EXACT_FP_END
