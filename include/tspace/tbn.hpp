// tspace: the TBN matrix and moving frames between spaces (the lab's three ways to light).
//   world  = TBN * tangent_space          (method 1: bring the sampled normal to world space)
//   tangent = transpose(TBN) * world      (methods 2 and 3: bring light and view vectors to tangent space)
// transpose(TBN) is the inverse only while TBN is orthonormal, which every tspace frame is.
#pragma once

#include <tspace/basis.hpp>

#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <glm/matrix.hpp>

TSPACE_EXACT_FP_BEGIN

namespace tspace {

// B = w * cross(N, T): the bitangent a shader reconstructs from the vec4 tangent.
inline glm::vec3 bitangent(const glm::vec3& normal, const glm::vec4& tangent) {
    return tangent.w * glm::cross(normal, glm::vec3(tangent));
}

// mat3(T, B, N): columns are the tangent, the bitangent and the normal.
inline glm::mat3 tbn_matrix(const glm::vec3& normal, const glm::vec4& tangent) {
    return glm::mat3(glm::vec3(tangent), bitangent(normal, tangent), normal);
}

inline glm::vec3 tangent_to_world(const glm::mat3& tbn, const glm::vec3& v) { return tbn * v; }
inline glm::vec3 world_to_tangent(const glm::mat3& tbn, const glm::vec3& v) { return glm::transpose(tbn) * v; }

struct Frame {
    glm::vec3 normal{0.0f, 0.0f, 1.0f};
    glm::vec4 tangent{1.0f, 0.0f, 0.0f, 1.0f};
};

// The normal matrix: inverse transpose of the model matrix's upper 3x3 (normals are covectors). A singular
// model matrix (a scale of 0 on some axis) has none: the result is then Inf/NaN, which transform_frame
// detects (it keeps the frame's normal).
inline glm::mat3 normal_matrix(const glm::mat4& model) { return glm::inverse(glm::transpose(glm::mat3(model))); }

// Moves a frame by a model matrix: T by M, N by the normal matrix, both renormalised, T re-orthogonalised
// against N (the lab's "better result"), and w negated when det(M) < 0 because a mirroring matrix reverses
// cross(N, T) relative to M * B.
inline Frame transform_frame(const glm::mat4& model, const Frame& f) {
    const glm::dmat3 m{glm::mat3(model)};
    const glm::dmat3 nm = glm::inverse(glm::transpose(m));
    const glm::dvec3 n = nm * glm::dvec3(f.normal);
    const glm::dvec3 t = m * glm::dvec3(glm::vec3(f.tangent));
    const double w = glm::determinant(m) < 0.0 ? -double(f.tangent.w) : double(f.tangent.w);
    Frame out;
    out.normal = is_valid_normal(n) ? glm::vec3(glm::normalize(n)) : f.normal;
    out.tangent = orthonormalize(t, glm::dvec3(out.normal), w).tangent;
    return out;
}

}  // namespace tspace

TSPACE_EXACT_FP_END
