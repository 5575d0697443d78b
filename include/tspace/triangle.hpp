// tspace: the per-triangle tangent solve (the lab's equations) and its degeneracy tests.
//
// Each triangle's edges are a linear image of its UV edges:
//   E1 = dU1 * T + dV1 * B,   E2 = dU2 * T + dV2 * B
// so with f = 1 / (dU1 dV2 - dU2 dV1) (the inverse of the 2x2 UV matrix):
//   T = f (dV2 E1 - dV1 E2),  B = f (-dU2 E1 + dU1 E2)
// T = dP/du and B = dP/dv are the exact derivatives of the triangle's linear parametrisation.
#pragma once

#include <tspace/config.hpp>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <cmath>

TSPACE_EXACT_FP_BEGIN

namespace tspace {

// Relative threshold of the degeneracy tests: a triangle is degenerate when the sine of the angle between its
// two edges is at most this, in UV (|det| <= eps |dUV1| |dUV2|) or in position (|E1 x E2| <= eps |E1| |E2|).
// Scale-invariant by construction: a 1000x1000 UV grid and a 1x1 grid are judged alike (DESIGN.md §4), while
// float input (relative precision 6e-8) cannot give a direction more precisely than about this anyway.
inline constexpr double kDegenerateSine = 1.0 / (1 << 20);

struct TriangleTangent {
    glm::dvec3 dpdu{0.0};          // exact solution T = dP/du (zero when degenerate)
    glm::dvec3 dpdv{0.0};          // exact solution B = dP/dv (zero when degenerate)
    glm::dvec3 face_normal{0.0};   // E1 x E2 (twice the area, oriented by the winding)
    double uv_determinant = 0.0;   // dU1 dV2 - dU2 dV1: twice the signed UV area; < 0 means mirrored UVs
    bool finite = false;           // every coordinate finite (otherwise everything else is zero/degenerate)
    bool uv_degenerate = true;
    bool position_degenerate = true;

    bool degenerate() const { return uv_degenerate || position_degenerate; }
    // The unit tangent and bitangent directions (zero vectors when degenerate), as the lab normalises them.
    glm::vec3 tangent() const { return degenerate() ? glm::vec3(0.0f) : glm::vec3(glm::normalize(dpdu)); }
    glm::vec3 bitangent() const { return degenerate() ? glm::vec3(0.0f) : glm::vec3(glm::normalize(dpdv)); }
    // +1 when (T, B, face normal) is right-handed, i.e. the UVs are not mirrored; -1 when mirrored.
    float handedness() const { return uv_determinant < 0.0 ? -1.0f : 1.0f; }
};

namespace detail {
// Float dot and cross for the scalar passes that have vector twins (accumulate.hpp, fast.hpp, flat.hpp), in
// glm's operation order. Written here, not called from glm: Clang fixes an expression's contraction where
// the expression is parsed, so glm's would fuse into FMA under -mfma whatever TSPACE_EXACT_FP_BEGIN asks.
TSPACE_INLINE float dot_exact(const glm::vec3& a, const glm::vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
TSPACE_INLINE float dot_exact(const glm::vec2& a, const glm::vec2& b) { return a.x * b.x + a.y * b.y; }
TSPACE_INLINE glm::vec3 cross_exact(const glm::vec3& a, const glm::vec3& b) {
    return {a.y * b.z - b.y * a.z, a.z * b.x - b.z * a.x, a.x * b.y - b.x * a.y};
}
inline bool finite3(const glm::dvec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
inline bool finite2(const glm::dvec2& v) { return std::isfinite(v.x) && std::isfinite(v.y); }
}  // namespace detail

// Solves the triangle (p0, p1, p2) with texture coordinates (uv0, uv1, uv2). Works in double, so float input
// anywhere in range (1e30, subnormals) neither overflows nor underflows; non-finite input gives a degenerate
// result, never NaN.
inline TriangleTangent solve_triangle(const glm::vec3& p0, const glm::vec3& p1, const glm::vec3& p2,
                                      const glm::vec2& uv0, const glm::vec2& uv1, const glm::vec2& uv2) {
    TriangleTangent r;
    const glm::dvec3 e1 = glm::dvec3(p1) - glm::dvec3(p0);
    const glm::dvec3 e2 = glm::dvec3(p2) - glm::dvec3(p0);
    const glm::dvec2 d1 = glm::dvec2(uv1) - glm::dvec2(uv0);
    const glm::dvec2 d2 = glm::dvec2(uv2) - glm::dvec2(uv0);
    if (!detail::finite3(e1) || !detail::finite3(e2) || !detail::finite2(d1) || !detail::finite2(d2)) return r;

    r.finite = true;
    const double det = d1.x * d2.y - d2.x * d1.y;
    const glm::dvec3 n = glm::cross(e1, e2);
    const double eps2 = kDegenerateSine * kDegenerateSine;
    r.face_normal = n;
    r.uv_determinant = det;
    r.uv_degenerate = !(det * det > eps2 * glm::dot(d1, d1) * glm::dot(d2, d2));
    r.position_degenerate = !(glm::dot(n, n) > eps2 * glm::dot(e1, e1) * glm::dot(e2, e2));
    if (r.uv_degenerate) return r;
    const double f = 1.0 / det;
    r.dpdu = f * (d2.y * e1 - d1.y * e2);
    r.dpdv = f * (-d2.x * e1 + d1.x * e2);
    if (r.position_degenerate) r.dpdu = r.dpdv = glm::dvec3(0.0);
    return r;
}

}  // namespace tspace

TSPACE_EXACT_FP_END
