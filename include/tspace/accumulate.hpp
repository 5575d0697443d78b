// tspace: per-vertex tangent frames by accumulation (methods fast and quality) and per-face frames (flat).
//
// Per triangle the unit direction of dP/du (triangle.hpp) is added, weighted, to every corner's vertex; at the
// end each vertex's sum is Gram-Schmidt orthonormalised against its normal (basis.hpp). Mirror seams: each
// vertex keeps two sums, one per handedness w = sign(N . (T x B)) of the corner, so opposite-handed
// triangles are never averaged; a vertex reached by both is split, the w = -1 copy appended after the input
// vertices. Degenerate triangles add nothing and join whichever frame their vertex ends up with.
//
// fast:    float sums, weighting by area (default), one pass over the triangles, one over the vertices.
// quality: double sums, each triangle's tangent first projected into the corner normal's plane and
//          weighted by the corner angle (Thürmer & Wüthrich 1998 style, as MikkTSpace), and wrap-around seam
//          copies sharing one sum (seams.hpp), so the frame no longer jumps where the UV chart was cut.
#pragma once

#include <tspace/basis.hpp>
#include <tspace/mesh.hpp>
#include <tspace/seams.hpp>
#include <tspace/triangle.hpp>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace tspace {

// Upper bound of output vertices for a method: what TangentOutput::capacity must be to never fail.
inline std::size_t output_capacity(Method method, const MeshInput& mesh) {
    if (method == Method::flat || method == Method::mikktspace) return mesh.corner_count();
    return mesh.indexed() ? 2 * mesh.vertex_count : mesh.vertex_count;
}

namespace detail {

inline Report fail(Status s, std::size_t bad_triangle = SIZE_MAX) {
    Report r;
    r.status = s;
    r.bad_triangle = bad_triangle;
    return r;
}

// Checks what must hold before anything is read: streams present, whole triangles, indices in range.
inline Report validate(const MeshInput& m, const TangentOutput& out) {
    Report r;
    if (!m.positions.data || !m.normals.data || !m.uvs.data || !out.tangents || m.corner_count() % 3 != 0 ||
        (m.indexed() && !m.indices.data && m.indices.count) || m.vertex_count > UINT32_MAX - 1)
        return fail(Status::invalid_argument);
    if (m.indexed()) {
        const std::size_t n = m.indices.count;
        for (std::size_t i = 0; i < n; ++i)
            if (m.indices[i] >= m.vertex_count) return fail(Status::index_out_of_range, i / 3);
    }
    r.triangle_count = m.triangle_count();
    return r;
}

// Angle at corner c of the triangle (atan2 form: accurate for slivers, where acos of a dot product is not).
inline double corner_angle(const glm::dvec3 p[3], int c) {
    const glm::dvec3 a = p[(c + 1) % 3] - p[c], b = p[(c + 2) % 3] - p[c];
    return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
}

// 2^-2e where maxabs = f 2^e: a power of two, so area weights are exactly scale invariant and lie in [0, 4].
inline double area_weight_scale(const MeshInput& m) {
    float maxabs = 0.0f;
    for (std::size_t v = 0; v < m.vertex_count; ++v) {
        const glm::vec3 p = m.positions[v];
        for (int k = 0; k < 3; ++k) {
            const float a = std::fabs(p[k]);
            if (a > maxabs && a <= 3.4028235e38f) maxabs = a;  // skips NaN and Inf
        }
    }
    if (maxabs == 0.0f) return 1.0;
    int e = 0;
    std::frexp(double(maxabs), &e);
    return std::ldexp(1.0, -2 * e);
}

template <class Real>
struct VertexSums {
    std::vector<Real> sum;            // [vertex][handedness +, -][xyz]
    std::vector<std::uint8_t> used;   // bit 0: a w = +1 corner contributed, bit 1: a w = -1 corner
    explicit VertexSums(std::size_t n) : sum(6 * n, Real(0)), used(n, 0) {}
    void add(std::size_t v, int group, const glm::dvec3& d) {
        Real* s = &sum[6 * v + 3 * group];
        s[0] += Real(d.x); s[1] += Real(d.y); s[2] += Real(d.z);
        used[v] |= std::uint8_t(1u << group);
    }
    glm::dvec3 get(std::size_t v, int group) const {
        const Real* s = &sum[6 * v + 3 * group];
        return glm::dvec3(s[0], s[1], s[2]);
    }
};

// Writes one frame (and the bitangent when asked); returns it for the report.
inline OrthonormalFrame write_frame(const TangentOutput& out, std::size_t slot, const glm::dvec3& t,
                                    const glm::vec3& normal, double sign) {
    const OrthonormalFrame f = orthonormalize(t, glm::dvec3(normal), sign);
    out.write_tangent(slot, f.tangent);
    if (out.bitangents) {
        const glm::dvec3 T = glm::dvec3(glm::vec3(f.tangent));
        glm::dvec3 n(normal);
        if (f.invalid_normal) {  // no normal: any unit vector perpendicular to T keeps the stream finite
            glm::dvec3 b2;
            orthonormal_basis(T, n, b2);
        } else {
            n = glm::normalize(n);
        }
        out.write_bitangent(slot, glm::vec3(double(f.tangent.w) * glm::cross(n, T)));
    }
    return f;
}

template <bool Quality>
Report accumulate_frames(const MeshInput& m, const TangentOutput& out, Weighting weighting) {
    using Real = typename std::conditional<Quality, double, float>::type;
    Report r = validate(m, out);
    if (!r.ok()) return r;
    if (weighting == Weighting::automatic) weighting = Quality ? Weighting::angle : Weighting::area;
    const bool by_area = weighting == Weighting::area || weighting == Weighting::angle_area;
    const bool by_angle = weighting == Weighting::angle || weighting == Weighting::angle_area;
    const std::size_t nv = m.vertex_count, nt = m.triangle_count();

    std::vector<std::uint32_t> class_of;  // quality: seam class of each vertex
    if (Quality) r.seam_merged_vertices = wrap_seam_classes(m, class_of);
    auto sum_slot = [&](std::uint32_t v) -> std::size_t { return Quality ? class_of[v] : v; };

    const double area_scale = by_area ? area_weight_scale(m) : 1.0;
    VertexSums<Real> sums(nv);
    std::vector<std::uint8_t> own_used;       // quality: groups of a vertex's own corners (sums are per class)
    if (Quality) own_used.assign(nv, 0);
    std::vector<std::uint8_t> corner_tag(nt); // bits 0-2: corner c has w = -1; bit 3: triangle adds nothing

    for (std::size_t t = 0; t < nt; ++t) {
        const std::uint32_t v[3] = {m.corner_vertex(3 * t), m.corner_vertex(3 * t + 1), m.corner_vertex(3 * t + 2)};
        const glm::vec3 p[3] = {m.positions[v[0]], m.positions[v[1]], m.positions[v[2]]};
        const TriangleTangent s = solve_triangle(p[0], p[1], p[2], m.uvs[v[0]], m.uvs[v[1]], m.uvs[v[2]]);
        if (!s.finite || s.degenerate()) {
            r.non_finite_triangles += !s.finite;
            r.uv_degenerate += s.finite && s.uv_degenerate;
            r.position_degenerate += s.finite && s.position_degenerate;
            corner_tag[t] = 8;
            continue;
        }
        r.mirrored += s.uv_determinant < 0.0;
        const glm::dvec3 dir = glm::normalize(s.dpdu);
        double weight = 1.0;
        if (by_area) weight = glm::length(s.face_normal) * area_scale;
        const glm::dvec3 dp[3] = {glm::dvec3(p[0]), glm::dvec3(p[1]), glm::dvec3(p[2])};
        std::uint8_t tag = 0;
        for (int c = 0; c < 3; ++c) {
            const glm::dvec3 n(m.normals[v[c]]);
            // Corner handedness against the vertex normal: w = sign(N . (T x B)) = sign(det) sign(N . E1xE2).
            const bool negative = (s.uv_determinant < 0.0) != (glm::dot(n, s.face_normal) < 0.0);
            const int group = negative ? 1 : 0;
            tag |= std::uint8_t(group << c);
            double w = by_angle ? weight * corner_angle(dp, c) : weight;
            glm::dvec3 d = dir;
            if (Quality && is_valid_normal(n)) {
                // Project first (MikkTSpace does too): what survives Gram-Schmidt is what should be averaged.
                const glm::dvec3 nn = glm::normalize(n);
                d = dir - glm::dot(nn, dir) * nn;
                const double l = glm::length(d);
                if (l > kParallelRatio) d /= l; else w = 0.0;
            }
            const std::size_t slot = sum_slot(v[c]);
            sums.add(slot, group, d * w);
            if (Quality) own_used[v[c]] |= std::uint8_t(1u << group);
        }
        corner_tag[t] = tag;
    }
    const std::vector<std::uint8_t>& used = Quality ? own_used : sums.used;

    // Output vertices: every input vertex, then one more for each vertex both handedness groups reached.
    std::size_t splits = 0;
    for (std::size_t i = 0; i < nv; ++i) splits += used[i] == 3;
    r.split_vertices = splits;
    r.vertex_count = nv + splits;
    if (out.capacity < r.vertex_count) { Report e = fail(Status::capacity_too_small); e.vertex_count = r.vertex_count; return e; }
    if (splits && !out.indices) return fail(Status::needs_index_output);

    std::vector<std::uint32_t> split_slot;
    if (splits) split_slot.assign(nv, 0);
    std::size_t next_slot = nv;
    for (std::size_t i = 0; i < nv; ++i) {
        const std::uint32_t vi = static_cast<std::uint32_t>(i);
        const glm::vec3 normal = m.normals[i];
        const std::size_t slot = sum_slot(vi);
        std::uint8_t groups = used[i];
        r.invalid_normals += !is_valid_normal(glm::dvec3(normal));
        if (groups == 0) groups = sums.used[slot] & 1 ? 1 : sums.used[slot] & 2;  // only degenerate corners here
        if (groups == 0) {
            const OrthonormalFrame f = write_frame(out, i, glm::dvec3(0.0), normal, 1.0);
            r.fallback_frames += f.fallback;
            if (out.remap) out.remap[i] = vi;
            continue;
        }
        if (groups & 1) {
            r.fallback_frames += write_frame(out, i, sums.get(slot, 0), normal, 1.0).fallback;
        }
        if (groups & 2) {
            const std::size_t target = groups == 3 ? next_slot++ : i;
            if (groups == 3) {
                split_slot[i] = static_cast<std::uint32_t>(target);
                if (out.remap) out.remap[target] = vi;
            }
            r.fallback_frames += write_frame(out, target, sums.get(slot, 1), normal, -1.0).fallback;
        }
        if (out.remap) out.remap[i] = vi;
    }

    if (out.indices) {
        for (std::size_t t = 0; t < nt; ++t) {
            const std::uint8_t tag = corner_tag[t];
            for (int c = 0; c < 3; ++c) {
                const std::uint32_t vi = m.corner_vertex(3 * t + c);
                const bool to_split = !(tag & 8) && (tag >> c & 1) && used[vi] == 3;
                out.indices[3 * t + c] = to_split ? split_slot[vi] : vi;
            }
        }
    }
    return r;
}

// flat: every corner gets its own triangle's tangent, orthonormalised against the corner's normal. Output
// vertex k is corner k (remap[k] = its input vertex, indices[k] = k).
inline Report flat_frames(const MeshInput& m, const TangentOutput& out) {
    Report r = validate(m, out);
    if (!r.ok()) return r;
    const std::size_t nt = m.triangle_count(), nc = 3 * nt;
    r.vertex_count = m.indexed() ? nc : m.vertex_count;
    if (out.capacity < r.vertex_count) { Report e = fail(Status::capacity_too_small); e.vertex_count = r.vertex_count; return e; }
    if (m.indexed() && !out.indices) return fail(Status::needs_index_output);
    for (std::size_t t = 0; t < nt; ++t) {
        const std::uint32_t v[3] = {m.corner_vertex(3 * t), m.corner_vertex(3 * t + 1), m.corner_vertex(3 * t + 2)};
        const TriangleTangent s = solve_triangle(m.positions[v[0]], m.positions[v[1]], m.positions[v[2]],
                                                 m.uvs[v[0]], m.uvs[v[1]], m.uvs[v[2]]);
        r.non_finite_triangles += !s.finite;
        r.uv_degenerate += s.finite && s.uv_degenerate;
        r.position_degenerate += s.finite && s.position_degenerate;
        const bool usable = s.finite && !s.degenerate();
        r.mirrored += usable && s.uv_determinant < 0.0;
        for (int c = 0; c < 3; ++c) {
            const std::size_t k = 3 * t + c;
            const glm::vec3 normal = m.normals[v[c]];
            const bool negative = usable && ((s.uv_determinant < 0.0) != (glm::dot(glm::dvec3(normal), s.face_normal) < 0.0));
            const OrthonormalFrame f = write_frame(out, k, usable ? s.dpdu : glm::dvec3(0.0), normal, negative ? -1.0 : 1.0);
            r.fallback_frames += f.fallback;
            r.invalid_normals += f.invalid_normal;
            if (out.remap) out.remap[k] = v[c];
            if (out.indices) out.indices[k] = static_cast<std::uint32_t>(k);
        }
    }
    return r;
}

}  // namespace detail
}  // namespace tspace
