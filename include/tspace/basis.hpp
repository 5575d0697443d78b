// tspace: orthonormalisation of a tangent against a normal, handedness, and the fallback frame.
#pragma once

#include <tspace/config.hpp>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <cmath>

TSPACE_EXACT_FP_BEGIN

namespace tspace {

// Orthonormal basis (b1, b2) perpendicular to the unit vector n, branch-free and continuous except at the
// z = 0 sign flip: Duff, Burgess, Christensen, Hery, Kensler, Liani, Villemin 2017, "Building an Orthonormal
// Basis, Revisited", JCGT 6(1), Listing 3. Unlike Frisvad 2012 it stays accurate near n.z = -1.
inline void orthonormal_basis(const glm::dvec3& n, glm::dvec3& b1, glm::dvec3& b2) {
    const double sign = std::copysign(1.0, n.z);
    const double a = -1.0 / (sign + n.z);
    const double b = n.x * n.y * a;
    b1 = glm::dvec3(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x);
    b2 = glm::dvec3(b, sign + n.y * n.y * a, -n.y);
}

// A tangent is rejected (and the fallback used) when less than this fraction of it survives Gram-Schmidt.
inline constexpr double kParallelRatio = 1.0 / (1 << 20);

struct OrthonormalFrame {
    glm::vec4 tangent{1.0f, 0.0f, 0.0f, 1.0f};
    bool fallback = false;        // built from N alone: t vanished, was non-finite or parallel to N
    bool invalid_normal = false;  // n was zero or non-finite; the frame is unit and finite all the same
};

inline bool is_valid_normal(const glm::dvec3& n) {
    const double l2 = glm::dot(n, n);
    return std::isfinite(l2) && l2 > 0.0;
}

// Gram-Schmidt: T = normalize(t - (n.t) n) with n normalised, w = sign (+1 when sign is 0). Computed in double
// (float in, float out) so |1 - |T|| and |T.n| stay within float rounding (~1e-7) for any finite input.
inline OrthonormalFrame orthonormalize(const glm::dvec3& t, const glm::dvec3& n_in, double sign) {
    OrthonormalFrame f;
    const float w = sign < 0.0 ? -1.0f : 1.0f;
    const double t2 = glm::dot(t, t);
    const bool t_ok = std::isfinite(t2) && t2 > 0.0;
    if (!is_valid_normal(n_in)) {
        // No plane to project into: keep the tangent's own direction, or +X.
        f.invalid_normal = true;
        f.fallback = !t_ok;
        const glm::dvec3 d = t_ok ? t / detail::root(t2) : glm::dvec3(1.0, 0.0, 0.0);
        f.tangent = glm::vec4(glm::vec3(d), w);
        return f;
    }
    const glm::dvec3 n = n_in / detail::root(glm::dot(n_in, n_in));
    if (t_ok) {
        const glm::dvec3 p = t - glm::dot(n, t) * n;
        const double p2 = glm::dot(p, p);
        if (p2 > kParallelRatio * kParallelRatio * t2) {
            f.tangent = glm::vec4(glm::vec3(p / detail::root(p2)), w);
            return f;
        }
    }
    glm::dvec3 b1, b2;
    orthonormal_basis(n, b1, b2);
    f.fallback = true;
    f.tangent = glm::vec4(glm::vec3(b1), w);
    return f;
}

inline OrthonormalFrame orthonormalize(const glm::vec3& t, const glm::vec3& n, float sign) {
    return orthonormalize(glm::dvec3(t), glm::dvec3(n), double(sign));
}

// Handedness of an accumulated frame: w = sign((N x T) . B), +1 when the product is zero.
inline float handedness(const glm::vec3& n, const glm::vec3& t, const glm::vec3& b) {
    return glm::dot(glm::cross(glm::dvec3(n), glm::dvec3(t)), glm::dvec3(b)) < 0.0 ? -1.0f : 1.0f;
}

}  // namespace tspace

TSPACE_EXACT_FP_END
