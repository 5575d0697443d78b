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

// Three floats, the storage of mikktspace.hpp's per-triangle derivatives.
struct detail_mikk_v3 {
    float x, y, z;
};

// Scratch memory of the generators, kept between calls when the caller passes one: repeated calls then
// allocate nothing (and touch no fresh pages). Sizes are O(vertices + triangles); see Report for what it holds.
struct Workspace {
    std::vector<float> sums_float;
    std::vector<double> sums_double;
    std::vector<std::uint8_t> used, own_used, corner_tag;
    std::vector<std::uint32_t> split_slot, class_of;
    std::vector<std::uint32_t> mikk_weld, mikk_table;        // mikktspace: weld classes, weld hash / fill
    std::vector<detail_mikk_v3> mikk_derivatives;            // mikktspace: per triangle os, ot

    std::size_t bytes() const {
        return sums_float.capacity() * sizeof(float) + sums_double.capacity() * sizeof(double) + used.capacity() +
               own_used.capacity() + corner_tag.capacity() +
               (split_slot.capacity() + class_of.capacity() + mikk_weld.capacity() + mikk_table.capacity()) * 4 +
               mikk_derivatives.capacity() * sizeof(detail_mikk_v3);
    }
};

namespace detail {

inline Report fail(Status s, std::size_t bad_triangle = SIZE_MAX) {
    Report r;
    r.status = s;
    r.bad_triangle = bad_triangle;
    return r;
}

inline bool empty_mesh(const MeshInput& m) { return m.vertex_count == 0 && m.corner_count() == 0; }

// The streams every generator reads are present, an index count comes with index data, vertices fit 32 bits.
inline bool streams_present(const MeshInput& m) {
    return m.positions.data && m.normals.data && m.uvs.data && !(m.indexed() && !m.indices.data && m.indices.count) &&
           m.vertex_count <= UINT32_MAX - 1;
}

// The first corner whose index is not a vertex, or SIZE_MAX.
inline std::size_t first_bad_corner(const MeshInput& m) {
    if (m.indexed())
        for (std::size_t c = 0; c < m.indices.count; ++c)
            if (m.indices[c] >= m.vertex_count) return c;
    return SIZE_MAX;
}

// Checks what must hold before anything is read: streams present, whole triangles, indices in range.
inline Report validate(const MeshInput& m, const TangentOutput& out) {
    Report r;
    if (empty_mesh(m)) return r;  // nothing to read, nothing to write: fine with any pointers
    if (!streams_present(m) || !out.tangents || m.corner_count() % 3 != 0) return fail(Status::invalid_argument);
    const std::size_t bad = first_bad_corner(m);
    if (bad != SIZE_MAX) return fail(Status::index_out_of_range, bad / 3);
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
    std::vector<Real>& sum;            // [vertex][handedness +, -][xyz]
    std::vector<std::uint8_t>& used;   // bit 0: a w = +1 corner contributed, bit 1: a w = -1 corner
    VertexSums(std::size_t n, std::vector<Real>& sum_storage, std::vector<std::uint8_t>& used_storage)
        : sum(sum_storage), used(used_storage) {
        sum.assign(6 * n, Real(0));
        used.assign(n, 0);
    }
    template <class Vec>
    TSPACE_INLINE void add(std::size_t v, int group, const Vec& d) {
        Real* s = &sum[6 * v + 3 * group];
        s[0] += Real(d.x); s[1] += Real(d.y); s[2] += Real(d.z);
        used[v] |= std::uint8_t(1u << group);
    }
    TSPACE_INLINE glm::vec<3, Real> get(std::size_t v, int group) const {
        const Real* s = &sum[6 * v + 3 * group];
        return glm::vec<3, Real>(s[0], s[1], s[2]);
    }
    TSPACE_INLINE std::uint8_t groups(std::size_t v) const { return used[v]; }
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

// The input's corner -> vertex map as 32-bit indices (a plain copy when nothing was split).
inline void copy_indices(const MeshInput& m, std::uint32_t* dst) {
    const std::size_t n = m.corner_count();
    if (m.indices.type == IndexType::u32) {
        if (n) std::memcpy(dst, m.indices.data, n * sizeof(std::uint32_t));  // memcpy(_, nullptr, 0) is UB
    } else if (m.indices.type == IndexType::u16) {
        const auto* src = static_cast<const std::uint16_t*>(m.indices.data);
        for (std::size_t c = 0; c < n; ++c) dst[c] = src[c];
    } else {
        for (std::size_t c = 0; c < n; ++c) dst[c] = static_cast<std::uint32_t>(c);
    }
}

// The second half shared by fast and quality: every input vertex gets the frame of its handedness group(s);
// a vertex both groups reached is split (the w = -1 copy appended); the index buffer is rewritten.
// `sum_slot(v)` names the sum a vertex reads (its seam class in quality), `used[v]` the groups of its own
// corners, `corner_tag[t]` bit c = corner c has w = -1 (bit 3: the triangle added nothing). `block(i)` may
// write vertices i .. i + 3 at once when none of them splits or falls back (true), or leave them (false).
struct NoBlock {
    bool operator()(std::size_t) const { return false; }
};
template <class Sums, class OwnGroups, class SumSlot, class WriteFrame, class Block = NoBlock>
Report emit_vertices(const MeshInput& m, const TangentOutput& out, Report r, const Sums& sums, OwnGroups used,
                     const std::vector<std::uint8_t>& corner_tag, std::vector<std::uint32_t>& split_slot,
                     SumSlot sum_slot, WriteFrame write, Block block) {
    const std::size_t nv = m.vertex_count, nt = m.triangle_count();
    // Only indexed vertices can split (an unindexed vertex has one corner). Where the output has room for
    // every vertex to split and an index buffer, nothing can fail, so the splits are counted while writing;
    // otherwise they are counted first, so that a failing call writes nothing.
    const bool cannot_fail = !m.indexed() ? out.capacity >= nv : (out.indices && out.capacity >= 2 * nv);
    if (!cannot_fail) {
        std::size_t splits = 0;
        for (std::size_t i = 0; i < nv; ++i) splits += used(i) == 3;
        if (out.capacity < nv + splits) { Report e = fail(Status::capacity_too_small); e.vertex_count = nv + splits; return e; }
        if (splits && !out.indices) return fail(Status::needs_index_output);
    }

    std::size_t next_slot = nv;
    const auto emit_one = [&](std::size_t i) {
        const std::uint32_t vi = static_cast<std::uint32_t>(i);
        const glm::vec3 normal = m.normals[i];
        const std::size_t slot = sum_slot(vi);
        std::uint8_t groups = used(i);
        if (groups == 0) {  // only degenerate corners: the class's frame
            const std::uint8_t class_groups = sums.groups(slot);
            groups = (class_groups & 1) ? 1 : (class_groups & 2);
        }
        if (out.remap) out.remap[i] = vi;
        // Slot i is written exactly once per input vertex: count its normal there.
        if (groups == 0) {
            const unsigned f = write(i, sums.get(slot, 0), normal, 1.0f);
            r.fallback_frames += f & 1;
            r.invalid_normals += f >> 1;
            return;
        }
        if (groups & 1) {
            const unsigned f = write(i, sums.get(slot, 0), normal, 1.0f);
            r.fallback_frames += f & 1;
            r.invalid_normals += f >> 1;
        }
        if (groups & 2) {
            std::size_t target = i;
            if (groups == 3) {
                if (split_slot.size() < nv) split_slot.resize(nv);  // read only for split vertices
                target = next_slot++;
                split_slot[i] = static_cast<std::uint32_t>(target);
                if (out.remap) out.remap[target] = vi;
            }
            const unsigned f = write(target, sums.get(slot, 1), normal, -1.0f);
            r.fallback_frames += f & 1;
            if (groups == 2) r.invalid_normals += f >> 1;
        }
    };
    std::size_t i = 0;
    for (; i + 4 <= nv; i += 4)
        if (!block(i))
            for (std::size_t k = i; k < i + 4; ++k) emit_one(k);
    for (; i < nv; ++i) emit_one(i);
    const std::size_t splits = next_slot - nv;
    r.split_vertices = splits;
    r.vertex_count = nv + splits;

    if (out.indices) {
        if (!splits) {
            copy_indices(m, out.indices);
        } else {
            for (std::size_t t = 0; t < nt; ++t) {
                const std::uint8_t tag = corner_tag[t];
                for (int c = 0; c < 3; ++c) {
                    const std::uint32_t vi = m.corner_vertex(3 * t + c);
                    const bool to_split = !(tag & 8) && (tag >> c & 1) && used(vi) == 3;
                    out.indices[3 * t + c] = to_split ? split_slot[vi] : vi;
                }
            }
        }
    }
    return r;
}

// Frame writer for sums kept in double (quality): always the double Gram-Schmidt of basis.hpp.
inline auto double_frame_writer(const TangentOutput& out) {
    return [&out](std::size_t slot, const glm::dvec3& t, const glm::vec3& normal, float sign) -> unsigned {
        const OrthonormalFrame f = write_frame(out, slot, t, normal, sign);
        return unsigned(f.fallback) | unsigned(f.invalid_normal) << 1;
    };
}

// quality: double sums of projected, angle-weighted unit tangents, shared across wrap-around seams.
inline Report quality_frames(const MeshInput& m, const TangentOutput& out, Weighting weighting, Workspace& ws) {
    Report r = validate(m, out);
    if (!r.ok()) return r;
    if (weighting == Weighting::automatic) weighting = Weighting::angle;
    const bool by_area = weighting == Weighting::area || weighting == Weighting::angle_area;
    const bool by_angle = weighting == Weighting::angle || weighting == Weighting::angle_area;
    const std::size_t nv = m.vertex_count, nt = m.triangle_count();

    std::vector<std::uint32_t>& class_of = ws.class_of;
    r.seam_merged_vertices = wrap_seam_classes(m, class_of);
    const double area_scale = by_area ? area_weight_scale(m) : 1.0;
    VertexSums<double> sums(nv, ws.sums_double, ws.used);  // per seam class
    std::vector<std::uint8_t>& own_used = ws.own_used;      // groups of a vertex's own corners
    own_used.assign(nv, 0);
    std::vector<std::uint8_t>& corner_tag = ws.corner_tag;
    corner_tag.assign(nt, 0);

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
        const double weight = by_area ? glm::length(s.face_normal) * area_scale : 1.0;
        const glm::dvec3 dp[3] = {glm::dvec3(p[0]), glm::dvec3(p[1]), glm::dvec3(p[2])};
        std::uint8_t tag = 0;
        for (int c = 0; c < 3; ++c) {
            const glm::dvec3 n(m.normals[v[c]]);
            // Corner handedness against the vertex normal: w = sign(N . (T x B)) = sign(det) sign(N . E1xE2).
            const int group = (s.uv_determinant < 0.0) != (glm::dot(n, s.face_normal) < 0.0) ? 1 : 0;
            tag |= std::uint8_t(group << c);
            double w = by_angle ? weight * corner_angle(dp, c) : weight;
            glm::dvec3 d = dir;
            if (is_valid_normal(n)) {
                // Project first (MikkTSpace does too): what survives Gram-Schmidt is what should be averaged.
                const glm::dvec3 nn = glm::normalize(n);
                d = dir - glm::dot(nn, dir) * nn;
                const double l = glm::length(d);
                if (l > kParallelRatio) d /= l; else w = 0.0;
            }
            sums.add(class_of[v[c]], group, d * w);
            own_used[v[c]] |= std::uint8_t(1u << group);
        }
        corner_tag[t] = tag;
    }
    return emit_vertices(m, out, r, sums, [&](std::size_t v) { return own_used[v]; }, corner_tag, ws.split_slot,
                         [&](std::uint32_t v) { return std::size_t(class_of[v]); }, double_frame_writer(out), NoBlock{});
}

// fast: float sums, one pass over the triangles in float with a power-of-two prescale of the positions (so
// neither 1e30 nor tiny meshes overflow or underflow, and scaling the mesh by 2^k changes no bit), falling
// back to the double solve for any triangle the float path cannot judge with certainty.
// Float Gram-Schmidt where it is exact enough (T at least 30 degrees away from N, magnitudes in range):
// |T.N| then stays below ~4e-7 in float. Anything else goes through the double version of basis.hpp.
struct FloatFrameWriter {
    const TangentOutput& out;
    TSPACE_INLINE unsigned operator()(std::size_t slot, const glm::vec3& t, const glm::vec3& normal, float sign) const {
        const float n2 = glm::dot(normal, normal), t2 = glm::dot(t, t);
        if (n2 >= 1e-20f && n2 <= 1e20f && t2 >= 1e-30f && t2 <= 1e30f) {
            const glm::vec3 n = normal * (1.0f / root(n2));
            const glm::vec3 p = t - glm::dot(n, t) * n;
            const float p2 = glm::dot(p, p);
            if (p2 > 0.25f * t2) {
                const glm::vec3 T = p * (1.0f / root(p2));
                out.write_tangent(slot, glm::vec4(T, sign));
                if (out.bitangents) out.write_bitangent(slot, sign * glm::cross(n, T));
                return 0;
            }
        }
        const OrthonormalFrame f = write_frame(out, slot, glm::dvec3(t), normal, sign);
        return unsigned(f.fallback) | unsigned(f.invalid_normal) << 1;
    }
};

// Corner -> vertex readers, one per index type, so the triangle loop has no per-corner type switch.
struct U32Corners { const std::uint32_t* p; TSPACE_INLINE std::uint32_t operator()(std::size_t c) const { return p[c]; } };
struct U16Corners { const std::uint16_t* p; TSPACE_INLINE std::uint32_t operator()(std::size_t c) const { return p[c]; } };
struct NoIndexCorners { TSPACE_INLINE std::uint32_t operator()(std::size_t c) const { return std::uint32_t(c); } };

// The float solve of fast and flat, on positions prescaled by a power of two (so neither 1e30 nor tiny
// meshes overflow or underflow). `ok` when float_ok (the prescale exists) and float can judge the triangle: then dir = dP/du
// times |det| (the direction without a division) and fn = E1 x E2. Otherwise the caller takes the double
// solve: degenerate within a 4x margin of kDegenerateSine, NaN (fails every comparison) or Inf (fails the
// upper bounds).
struct FloatSolve {
    glm::vec3 e1, e2, fn, dir;
    float det, fn2, dir2;
    bool ok;
};
TSPACE_INLINE FloatSolve float_solve(bool float_ok, const glm::vec3& p0, const glm::vec3& p1, const glm::vec3& p2,
                                     const glm::vec2& t0, const glm::vec2& t1, const glm::vec2& t2) {
    constexpr float eps2 = float(4.0 * kDegenerateSine * kDegenerateSine);
    constexpr float kHuge = 3.0e38f;
    FloatSolve f;
    f.e1 = p1 - p0;
    f.e2 = p2 - p0;
    const glm::vec2 d1 = t1 - t0, d2 = t2 - t0;
    f.det = d1.x * d2.y - d2.x * d1.y;
    f.fn = glm::cross(f.e1, f.e2);
    const float sign = f.det < 0.0f ? -1.0f : 1.0f;
    f.dir = (f.e1 * d2.y - f.e2 * d1.y) * sign;
    const float det2 = f.det * f.det;
    f.fn2 = glm::dot(f.fn, f.fn);
    f.dir2 = glm::dot(f.dir, f.dir);
    const float uvq = eps2 * glm::dot(d1, d1) * glm::dot(d2, d2), pq = eps2 * glm::dot(f.e1, f.e1) * glm::dot(f.e2, f.e2);
    f.ok = float_ok && uvq < det2 && det2 < kHuge && pq < f.fn2 && f.fn2 < kHuge && 0.0f < f.dir2 && f.dir2 < kHuge;
    return f;
}

// The prescale 2^-e with max |coordinate| = f 2^e, f in [0.5, 1): scaled coordinates lie within [-1, 1].
// float_ok is false where 2^-e is no float (then every triangle takes the double path).
struct Prescale {
    double area_scale;  // 2^-2e
    float ps;
    bool float_ok;
};
inline Prescale prescale_of(const MeshInput& m) {
    Prescale p;
    p.area_scale = area_weight_scale(m);
    int e = 0;
    std::frexp(std::sqrt(1.0 / p.area_scale), &e);
    p.float_ok = e > -100 && e < 100;
    p.ps = p.float_ok ? float(std::sqrt(p.area_scale)) : 1.0f;
    return p;
}

// fast's sums: [vertex][group +, -][x y z count], 8 floats per vertex. The count lane says which groups a
// vertex's corners reached (no separate byte array to read-modify-write), and a corner's whole update is one
// 4-float add, which the 4-wide triangle block below does as one vector load, add and store.
struct FastSums {
    float* sum;
    TSPACE_INLINE glm::vec3 get(std::size_t v, int group) const {
        const float* s = sum + 8 * v + 4 * group;
        return glm::vec3(s[0], s[1], s[2]);
    }
    TSPACE_INLINE std::uint8_t groups(std::size_t v) const {
        return std::uint8_t((sum[8 * v + 3] != 0.0f ? 1u : 0u) | (sum[8 * v + 7] != 0.0f ? 2u : 0u));
    }
    TSPACE_INLINE void add(std::uint32_t v, int group, const glm::vec3& d) const {
        float* s = sum + 8 * std::size_t(v) + 4 * group;
        s[0] += d.x; s[1] += d.y; s[2] += d.z; s[3] += 1.0f;
    }
};

struct FastLoopArgs {
    float ps;            // power-of-two prescale of the positions
    bool float_ok;       // false: every triangle takes the double path
    double area_scale;   // ps^2, for areas computed in double
    FastSums sums;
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
        weight = by_area ? float(std::min(area, 1e30)) : 1.0f;
        face = glm::vec3(s.face_normal / glm::length(s.face_normal));
        mirrored = s.uv_determinant < 0.0;
    }
    n.mirrored += mirrored;
    std::uint8_t tag = 0;
    for (int c = 0; c < 3; ++c) {
        // Corner handedness against the vertex normal: w = sign(N . (T x B)) = sign(det) sign(N . E1xE2).
        const int group = mirrored != (glm::dot(m.normals[v[c]], face) < 0.0f) ? 1 : 0;
        tag |= std::uint8_t(group << c);
        float w = weight;
        if (by_angle) {
            const glm::vec3 ea = (c == 0 ? fs.e1 : c == 1 ? p2 - p1 : p0 - p2), eb = (c == 0 ? fs.e2 : c == 1 ? p0 - p1 : p1 - p2);
            w *= std::atan2(glm::length(glm::cross(ea, eb)), glm::dot(ea, eb));
        }
        a.sums.add(v[c], group, dir * w);
    }
    a.tags[t] = tag;
}

#if TSPACE_HAVE_SSE2
// Four triangles of the fast pass at once (weightings none and area), SSE2 on every x86-64. The same IEEE
// operations in the same order as fast_triangle (lane-wise mul, sub, add, div, sqrt), so every sum is
// bit-identical to the scalar pass; a lane that float cannot judge goes through fast_triangle in its turn.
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

// The streams the triangle blocks read. Byte steps are compile-time for separate packed arrays (the common
// layout: index scaling folds into address arithmetic instead of three multiplies per vertex).
struct PackedSteps {
    static constexpr std::size_t pos = 12, nrm = 12, uv = 8;
};
struct RuntimeSteps {
    std::size_t pos, nrm, uv;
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

// Bit k of a 4-bit lane mask moved to bit 0 of byte k: four corner tags assembled in one word.
inline constexpr std::uint32_t kSpreadLanes[16] = {
    0x00000000, 0x00000001, 0x00000100, 0x00000101, 0x00010000, 0x00010001, 0x00010100, 0x00010101,
    0x01000000, 0x01000001, 0x01000100, 0x01000101, 0x01010000, 0x01010001, 0x01010100, 0x01010101};

// A lane float cannot judge: the scalar triangle, kept out of line (it is rare and large).
template <Weighting W>
TSPACE_NOINLINE void fast_triangle_out_of_line(const MeshInput& m, const std::uint32_t v[3], std::size_t t,
                                               const FastLoopArgs& a, FastCounts& n) {
    fast_triangle<W>(m, v, t, a, n);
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
    // float_solve, lane-wise.
    const Sse3 e1 = sub3(p1, p0), e2 = sub3(p2, p0);
    const __m128 d1u = _mm_sub_ps(u1, u0), d1v = _mm_sub_ps(w1, w0);
    const __m128 d2u = _mm_sub_ps(u2, u0), d2v = _mm_sub_ps(w2, w0);
    const __m128 det = _mm_sub_ps(_mm_mul_ps(d1u, d2v), _mm_mul_ps(d2u, d1v));
    const Sse3 fn = {_mm_sub_ps(_mm_mul_ps(e1.y, e2.z), _mm_mul_ps(e2.y, e1.z)),
                     _mm_sub_ps(_mm_mul_ps(e1.z, e2.x), _mm_mul_ps(e2.z, e1.x)),
                     _mm_sub_ps(_mm_mul_ps(e1.x, e2.y), _mm_mul_ps(e2.x, e1.y))};
    const __m128 zero = _mm_setzero_ps();
    const __m128 mirrored = _mm_cmplt_ps(det, zero);
    const __m128 flip = _mm_and_ps(mirrored, _mm_set1_ps(-0.0f));  // x * -1 is x with its sign bit flipped
    const Sse3 dir = {_mm_xor_ps(_mm_sub_ps(_mm_mul_ps(e1.x, d2v), _mm_mul_ps(e2.x, d1v)), flip),
                      _mm_xor_ps(_mm_sub_ps(_mm_mul_ps(e1.y, d2v), _mm_mul_ps(e2.y, d1v)), flip),
                      _mm_xor_ps(_mm_sub_ps(_mm_mul_ps(e1.z, d2v), _mm_mul_ps(e2.z, d1v)), flip)};
    const __m128 det2 = _mm_mul_ps(det, det), fn2 = dot3(fn, fn), dir2 = dot3(dir, dir);
    const __m128 eps2 = _mm_set1_ps(float(4.0 * kDegenerateSine * kDegenerateSine)), huge = _mm_set1_ps(3.0e38f);
    const __m128 duv1 = _mm_add_ps(_mm_mul_ps(d1u, d1u), _mm_mul_ps(d1v, d1v));
    const __m128 duv2 = _mm_add_ps(_mm_mul_ps(d2u, d2u), _mm_mul_ps(d2v, d2v));
    const __m128 uvq = _mm_mul_ps(_mm_mul_ps(eps2, duv1), duv2);
    const __m128 pq = _mm_mul_ps(_mm_mul_ps(eps2, dot3(e1, e1)), dot3(e2, e2));
    const __m128 ok = _mm_and_ps(
        _mm_and_ps(_mm_and_ps(_mm_cmplt_ps(uvq, det2), _mm_cmplt_ps(det2, huge)), _mm_and_ps(_mm_cmplt_ps(pq, fn2), _mm_cmplt_ps(fn2, huge))),
        _mm_and_ps(_mm_cmplt_ps(zero, dir2), _mm_cmplt_ps(dir2, huge)));
    const int ok_bits = a.float_ok ? _mm_movemask_ps(ok) : 0;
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
    float* const sums = a.sums.sum;
    // Lane k: its three corners' sums (group g at float offset 4g), in triangle order.
    const auto lane = [&](int k, __m128 update) TSPACE_LAMBDA_INLINE {
        if (!(ok_bits >> k & 1)) {
            fast_triangle_out_of_line<W>(m, v + 3 * k, t + std::size_t(k), a, n);
            return;
        }
        float* const s0 = sums + 8 * std::size_t(v[3 * k]) + 4 * (g0 >> k & 1);
        _mm_storeu_ps(s0, _mm_add_ps(_mm_loadu_ps(s0), update));
        float* const s1 = sums + 8 * std::size_t(v[3 * k + 1]) + 4 * (g1 >> k & 1);
        _mm_storeu_ps(s1, _mm_add_ps(_mm_loadu_ps(s1), update));
        float* const s2 = sums + 8 * std::size_t(v[3 * k + 2]) + 4 * (g2 >> k & 1);
        _mm_storeu_ps(s2, _mm_add_ps(_mm_loadu_ps(s2), update));
    };
    lane(0, d0);
    lane(1, d1);
    lane(2, d2);
    lane(3, d3);
}
// Vertices i .. i + 3 of fast's emit at once, when each has w = +1 corners only and FloatFrameWriter's float
// Gram-Schmidt holds for all four (then with its operations, lane-wise, so the frames are bit-identical).
// Returns false, writing nothing, otherwise.
TSPACE_INLINE bool fast_emit_block4(const MeshInput& m, const TangentOutput& out, const FastSums& sums, std::size_t i) {
    const float* s = sums.sum + 8 * i;
    if (s[7] != 0.0f || s[15] != 0.0f || s[23] != 0.0f || s[31] != 0.0f) return false;  // a w = -1 group
    __m128 tx = _mm_loadu_ps(s), ty = _mm_loadu_ps(s + 8), tz = _mm_loadu_ps(s + 16), count = _mm_loadu_ps(s + 24);
    _MM_TRANSPOSE4_PS(tx, ty, tz, count);
    const Sse3 t{tx, ty, tz};
    const std::uint32_t v[4] = {std::uint32_t(i), std::uint32_t(i + 1), std::uint32_t(i + 2), std::uint32_t(i + 3)};
    const Sse3 normal = gather_float3(static_cast<const char*>(m.normals.data), m.normals.step(), m.vertex_count, v,
                                      i + 4 < m.vertex_count);
    const __m128 n2 = dot3(normal, normal), t2 = dot3(t, t);
    const __m128 in_range =
        _mm_and_ps(_mm_and_ps(_mm_cmpge_ps(n2, _mm_set1_ps(1e-20f)), _mm_cmple_ps(n2, _mm_set1_ps(1e20f))),
                   _mm_and_ps(_mm_cmpge_ps(t2, _mm_set1_ps(1e-30f)), _mm_cmple_ps(t2, _mm_set1_ps(1e30f))));
    const __m128 one = _mm_set1_ps(1.0f);
    const Sse3 n = scale3(normal, _mm_div_ps(one, _mm_sqrt_ps(n2)));
    const __m128 d = dot3(n, t);
    const Sse3 p = sub3(t, scale3(n, d));
    const __m128 p2 = dot3(p, p);
    const __m128 good = _mm_and_ps(_mm_and_ps(in_range, _mm_cmpneq_ps(count, _mm_setzero_ps())),
                                   _mm_cmpgt_ps(p2, _mm_mul_ps(_mm_set1_ps(0.25f), t2)));
    if (_mm_movemask_ps(good) != 15) return false;
    const Sse3 T = scale3(p, _mm_div_ps(one, _mm_sqrt_ps(p2)));
    __m128 f0 = T.x, f1 = T.y, f2 = T.z, f3 = one;  // w = +1
    _MM_TRANSPOSE4_PS(f0, f1, f2, f3);
    const std::size_t step = out.tangent_stride ? out.tangent_stride : 16;
    char* dst = reinterpret_cast<char*>(out.tangents) + i * step;
    _mm_storeu_ps(reinterpret_cast<float*>(dst), f0);
    _mm_storeu_ps(reinterpret_cast<float*>(dst + step), f1);
    _mm_storeu_ps(reinterpret_cast<float*>(dst + 2 * step), f2);
    _mm_storeu_ps(reinterpret_cast<float*>(dst + 3 * step), f3);
    if (out.remap)
        for (int k = 0; k < 4; ++k) out.remap[i + std::size_t(k)] = v[k];
    return true;
}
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

// The fast method's triangle pass. The mesh comes by value and the outputs as raw pointers: byte stores
// (tags) may alias anything, so with references the compiler would reload every stream's pointer and stride
// after each one. Returns the first triangle with an out-of-range index, or SIZE_MAX. kSimd false: the
// scalar pass alone (the tests hold the 4-wide blocks to it, bit for bit).
template <Weighting W, bool kSimd, class Corners>
std::size_t fast_triangle_loop(const MeshInput m, const Corners corners, const FastLoopArgs a, Report& report) {
    const std::size_t nv = m.vertex_count, nt = m.triangle_count();
    FastCounts n;
    std::size_t t = 0;
#if TSPACE_HAVE_SSE2
    // 16-byte loads of a vec3 read into the next element: only where elements are at least 12 bytes apart.
    if constexpr (kSimd && (W == Weighting::none || W == Weighting::area)) {
        const std::size_t ps = m.positions.step(), ns = m.normals.step(), us = m.uvs.step();
        const char* pos = static_cast<const char*>(m.positions.data);
        const char* nrm = static_cast<const char*>(m.normals.data);
        const char* uv = static_cast<const char*>(m.uvs.data);
        if (ps == 12 && ns == 12 && us == 8)
            t = fast_blocks<W>(m, corners, BlockStreams<PackedSteps>{pos, nrm, uv, {}, nv}, t, a, n);
        else if (ps >= 12 && ns >= 12)
            t = fast_blocks<W>(m, corners, BlockStreams<RuntimeSteps>{pos, nrm, uv, {ps, ns, us}, nv}, t, a, n);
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

template <Weighting W, bool kSimd = true>
Report fast_frames(const MeshInput& m, const TangentOutput& out, Workspace& ws) {
    Report r;
    if (empty_mesh(m)) return r;
    // Indices are range-checked inside the triangle loop, which reads them anyway.
    if (!streams_present(m) || !out.tangents || m.corner_count() % 3 != 0) return fail(Status::invalid_argument);
    const std::size_t nv = m.vertex_count, nt = m.triangle_count();
    r.triangle_count = nt;

    const Prescale pre = prescale_of(m);
    ws.sums_float.resize(8 * nv);
    std::memset(ws.sums_float.data(), 0, 8 * nv * sizeof(float));  // vector::assign fills float by float
    const FastSums sums{ws.sums_float.data()};
    std::vector<std::uint8_t>& corner_tag = ws.corner_tag;
    corner_tag.resize(nt);  // every entry is written below
    const FastLoopArgs args{pre.ps, pre.float_ok, pre.area_scale, sums, corner_tag.data()};
    std::size_t bad = SIZE_MAX;
    if (m.indices.type == IndexType::u32)
        bad = fast_triangle_loop<W, kSimd>(m, U32Corners{static_cast<const std::uint32_t*>(m.indices.data)}, args, r);
    else if (m.indices.type == IndexType::u16)
        bad = fast_triangle_loop<W, kSimd>(m, U16Corners{static_cast<const std::uint16_t*>(m.indices.data)}, args, r);
    else
        bad = fast_triangle_loop<W, kSimd>(m, NoIndexCorners{}, args, r);
    if (bad != SIZE_MAX) return fail(Status::index_out_of_range, bad);

    const FloatFrameWriter write{out};
    const auto own_groups = [&sums](std::size_t v) { return sums.groups(v); };
    const auto same_slot = [](std::uint32_t v) { return std::size_t(v); };
#if TSPACE_HAVE_SSE2
    if (kSimd && !out.bitangents && m.normals.step() >= 12)
        return emit_vertices(m, out, r, sums, own_groups, corner_tag, ws.split_slot, same_slot, write,
                             [&](std::size_t i) { return fast_emit_block4(m, out, sums, i); });
#endif
    return emit_vertices(m, out, r, sums, own_groups, corner_tag, ws.split_slot, same_slot, write, NoBlock{});
}

inline Report fast_frames(const MeshInput& m, const TangentOutput& out, Weighting weighting, Workspace& ws) {
    switch (weighting) {
        case Weighting::none: return fast_frames<Weighting::none>(m, out, ws);
        case Weighting::angle: return fast_frames<Weighting::angle>(m, out, ws);
        case Weighting::angle_area: return fast_frames<Weighting::angle_area>(m, out, ws);
        case Weighting::automatic:
        case Weighting::area: break;
    }
    return fast_frames<Weighting::area>(m, out, ws);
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
    // fast's float solve and float Gram-Schmidt where float can judge the triangle, the double ones elsewhere.
    const Prescale pre = prescale_of(m);
    const FloatFrameWriter write{out};
    for (std::size_t t = 0; t < nt; ++t) {
        const std::uint32_t v[3] = {m.corner_vertex(3 * t), m.corner_vertex(3 * t + 1), m.corner_vertex(3 * t + 2)};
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
            const bool negative = usable && (mirrored != (glm::dot(normal, face) < 0.0f));
            const unsigned f = write(k, dir, normal, negative ? -1.0f : 1.0f);  // a zero dir: N's fallback frame
            r.fallback_frames += f & 1;
            r.invalid_normals += f >> 1;
            if (out.remap) out.remap[k] = v[c];
            if (out.indices) out.indices[k] = static_cast<std::uint32_t>(k);
        }
    }
    return r;
}

}  // namespace detail
}  // namespace tspace
