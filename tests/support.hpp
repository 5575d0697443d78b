// Shared helpers for the tests: small meshes built in code (the lab's quad, parametric surfaces with their
// analytic tangents), a runner over generate_tangents, and the frame invariants every method must keep.
#pragma once

#include <tspace/tspace.hpp>

#include <doctest/doctest.h>

#include <glm/geometric.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace test {

inline constexpr double kPi = 3.14159265358979323846;

struct Mesh {
    std::vector<glm::vec3> positions, normals;
    std::vector<glm::vec2> uvs;
    std::vector<std::uint32_t> indices;
    std::vector<glm::vec3> analytic_tangents;  // per vertex, where the surface has one (else empty)
    std::vector<bool> has_analytic;            // false where the parametrisation is singular (poles)

    tspace::MeshInput view() const {
        return tspace::make_mesh(positions.data(), normals.data(), uvs.data(), positions.size(),
                                 indices.empty() ? nullptr : indices.data(), indices.size());
    }
    std::size_t corner_count() const { return indices.empty() ? positions.size() : indices.size(); }
    std::uint32_t corner_vertex(std::size_t c) const { return indices.empty() ? std::uint32_t(c) : indices[c]; }
};

// The lab's worked example: pos1(-1,1,0) pos2(-1,-1,0) pos3(1,-1,0) pos4(1,1,0), uv1(0,1) uv2(0,0) uv3(1,0)
// uv4(1,1), normal +Z, triangles (1,2,3) and (1,3,4).
inline Mesh lab_quad() {
    Mesh m;
    m.positions = {{-1, 1, 0}, {-1, -1, 0}, {1, -1, 0}, {1, 1, 0}};
    m.uvs = {{0, 1}, {0, 0}, {1, 0}, {1, 1}};
    m.normals.assign(4, glm::vec3(0, 0, 1));
    m.indices = {0, 1, 2, 0, 2, 3};
    return m;
}

// m with its UVs run back (u -> -u) where x < 0, as a symmetric character's mirrored half: on a torus, w = -1 on
// half the triangles and two seams of split vertices.
inline Mesh mirrored_where_x_negative(Mesh m) {
    for (std::size_t v = 0; v < m.uvs.size(); ++v)
        if (m.positions[v].x < 0.0f) m.uvs[v].x = -m.uvs[v].x;
    return m;
}

// The same triangles unindexed: every corner its own vertex (analytic tangents are not carried over).
inline Mesh unindexed(const Mesh& m) {
    Mesh out;
    for (const std::uint32_t v : m.indices) {
        out.positions.push_back(m.positions[v]);
        out.normals.push_back(m.normals[v]);
        out.uvs.push_back(m.uvs[v]);
    }
    return out;
}

// m with one bit-equal copy of its first corner's vertex, used by that corner: a weld must merge it (the rest of
// the mesh as it was; m indexed).
inline Mesh with_first_corner_duplicated(Mesh m) {
    const std::uint32_t v = m.indices[0];
    m.positions.push_back(m.positions[v]);
    m.normals.push_back(m.normals[v]);
    m.uvs.push_back(m.uvs[v]);
    m.indices[0] = std::uint32_t(m.positions.size() - 1);
    return m;
}

// A mesh as a caller hands it over: its 32-bit indices, a 16-bit copy of them, or none (every corner its own
// vertex, as unindexed() makes it). view() points into this object.
struct MeshAs {
    std::string label;
    Mesh mesh;
    tspace::IndexType type = tspace::IndexType::u32;
    std::vector<std::uint16_t> indices16;
    MeshAs(std::string name, Mesh m, tspace::IndexType as = tspace::IndexType::u32)
        : label(std::move(name)), mesh(as == tspace::IndexType::none ? unindexed(m) : std::move(m)), type(as) {
        if (type == tspace::IndexType::u16) indices16.assign(mesh.indices.begin(), mesh.indices.end());
    }
    tspace::MeshInput view() const {
        tspace::MeshInput in = mesh.view();
        if (type == tspace::IndexType::u16) in.indices = {indices16.data(), tspace::IndexType::u16, indices16.size()};
        return in;
    }
};

// Every method with each weighting it offers (flat and mikktspace have none to choose), for tests that run
// them all.
inline const std::vector<tspace::Options>& every_method_and_weighting() {
    using tspace::Method;
    using tspace::Weighting;
    static const std::vector<tspace::Options> list = {
        {Method::flat, Weighting::automatic}, {Method::fast, Weighting::area},        {Method::fast, Weighting::none},
        {Method::fast, Weighting::angle},     {Method::fast, Weighting::angle_area},  {Method::quality, Weighting::automatic},
        {Method::quality, Weighting::area},   {Method::mikktspace, Weighting::automatic}};
    return list;
}

// A (su+1) x (sv+1) grid over (u, v) in [0,1]^2 with the seam column and row duplicated, split along the
// (i,j)-(i+1,j+1) diagonal, wound so the face normal points along dP/du x dP/dv. The surface is evaluated at
// i mod su (and j mod sv when wrap_v), so seam copies are bit-equal in position and normal, as in real files.
// jitter > 0 moves every grid point by up to jitter cells in u and v (a fixed hash of the wrapped grid point,
// the same for both seam copies), which breaks the grid's symmetry and makes slivers.
inline double grid_jitter(int i, int j, int axis) {
    std::uint32_t h = std::uint32_t(i) * 73856093u ^ std::uint32_t(j) * 19349663u ^ std::uint32_t(axis) * 83492791u;
    h ^= h >> 13; h *= 0x5bd1e995u; h ^= h >> 15;
    return double(h & 0xffffu) / 65535.0 * 2.0 - 1.0;
}

// Two triangles per cell of a (su + 1) x (sv + 1) vertex grid, row by row (vertex j (su + 1) + i).
inline void append_grid_indices(int su, int sv, std::vector<std::uint32_t>& indices) {
    auto id = [su](int i, int j) { return std::uint32_t(j * (su + 1) + i); };
    for (int j = 0; j < sv; ++j)
        for (int i = 0; i < su; ++i) {
            indices.insert(indices.end(), {id(i, j), id(i + 1, j), id(i + 1, j + 1)});
            indices.insert(indices.end(), {id(i, j), id(i + 1, j + 1), id(i, j + 1)});
        }
}

template <class Surface>
Mesh parametric_grid(int su, int sv, bool wrap_v, Surface&& surface, double jitter = 0.0) {
    Mesh m;
    for (int j = 0; j <= sv; ++j)
        for (int i = 0; i <= su; ++i) {
            const int wi = i % su, wj = wrap_v ? j % sv : j;
            const bool edge_row = !wrap_v && (j == 0 || j == sv);
            const double ju = jitter * grid_jitter(wi, wj, 0) / su;
            const double jv = edge_row ? 0.0 : jitter * grid_jitter(wi, wj, 1) / sv;
            const double u = double(i) / su + ju, v = double(j) / sv + jv;
            const double gu = double(wi) / su + ju, gv = (wrap_v ? double(wj) / sv : double(j) / sv) + jv;
            glm::dvec3 p, n, t;
            const bool analytic = surface(gu, gv, p, n, t);
            m.positions.push_back(glm::vec3(p));
            m.normals.push_back(glm::vec3(n));
            m.uvs.push_back(glm::vec2(float(u), float(v)));
            m.analytic_tangents.push_back(glm::vec3(t));
            m.has_analytic.push_back(analytic);
        }
    append_grid_indices(su, sv, m.indices);
    return m;
}

// Torus, major radius R, minor r: P = ((R + r cos th) cos ph, (R + r cos th) sin ph, r sin th), ph = 2 pi u,
// th = 2 pi v. Analytic T = dP/du / |dP/du| = (-sin ph, cos ph, 0); N outward; w = +1.
inline Mesh torus(int su, int sv, double jitter = 0.0, double R = 1.0, double r = 0.35) {
    return parametric_grid(su, sv, true, [&](double u, double v, glm::dvec3& p, glm::dvec3& n, glm::dvec3& t) {
        const double ph = 2 * kPi * u, th = 2 * kPi * v;
        p = {(R + r * std::cos(th)) * std::cos(ph), (R + r * std::cos(th)) * std::sin(ph), r * std::sin(th)};
        n = {std::cos(th) * std::cos(ph), std::cos(th) * std::sin(ph), std::sin(th)};
        t = {-std::sin(ph), std::cos(ph), 0.0};
        return true;
    }, jitter);
}

// The 60 x 30 jittered torus with a NaN in three vertices (a position, a normal and a UV coordinate), each shared
// by six corners: to MikkTSpace's reference each of those corners is a vertex of its own (a NaN equals nothing).
inline Mesh torus_with_nan_vertices() {
    Mesh m = torus(60, 30, 0.3);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    m.positions[100].x = nan;
    m.normals[700].y = nan;
    m.uvs[1300].x = nan;
    return m;
}

// Unit UV sphere, th = pi (1 - v) from the south pole up: P = (sin th cos ph, sin th sin ph, cos th).
// T = (-sin ph, cos ph, 0); at the poles dP/du = 0, so no tangent is analytic there.
inline Mesh sphere(int su, int sv, double jitter = 0.0) {
    return parametric_grid(su, sv, false, [&](double u, double v, glm::dvec3& p, glm::dvec3& n, glm::dvec3& t) {
        const double ph = 2 * kPi * u, th = kPi * (1.0 - v);
        const double st = (v == 0.0 || v == 1.0) ? 0.0 : std::sin(th);  // exact poles
        p = {st * std::cos(ph), st * std::sin(ph), v == 0.0 ? -1.0 : v == 1.0 ? 1.0 : std::cos(th)};
        n = p;
        t = {-std::sin(ph), std::cos(ph), 0.0};
        return v > 0.0 && v < 1.0;
    }, jitter);
}

struct Result {
    tspace::Report report;
    std::vector<glm::vec4> tangents;
    std::vector<glm::vec3> bitangents;
    std::vector<std::uint32_t> remap, indices;

    // The frame of input corner c (through the rewritten index buffer).
    glm::vec4 corner_tangent(const Mesh& m, std::size_t c) const {
        return tangents[indices.empty() ? m.corner_vertex(c) : indices[c]];
    }
};

inline Result run(const tspace::MeshInput& in, tspace::Options opt = {}, bool bitangents = false) {
    Result r;
    const std::size_t cap = tspace::output_capacity(opt.method, in);
    r.tangents.assign(cap, glm::vec4(-7.0f));  // poison: anything not written stands out
    r.remap.assign(cap, 0xdeadbeefu);
    r.indices.assign(in.corner_count(), 0xdeadbeefu);
    tspace::TangentOutput out;
    out.tangents = &r.tangents[0].x;
    out.capacity = cap;
    out.remap = r.remap.data();
    out.indices = r.indices.data();
    if (bitangents) {
        r.bitangents.assign(cap, glm::vec3(-7.0f));
        out.bitangents = &r.bitangents[0].x;
    }
    r.report = tspace::generate_tangents(in, out, opt);
    if (r.report.ok()) {
        r.tangents.resize(r.report.vertex_count);
        r.remap.resize(r.report.vertex_count);
        if (bitangents) r.bitangents.resize(r.report.vertex_count);
    }
    return r;
}

inline Result run(const Mesh& m, tspace::Options opt = {}, bool bitangents = false) {
    return run(m.view(), opt, bitangents);
}

inline double angle_deg(const glm::dvec3& a, const glm::dvec3& b) {
    const double c = glm::dot(a, b) / std::sqrt(glm::dot(a, a) * glm::dot(b, b));
    return std::acos(std::max(-1.0, std::min(1.0, c))) * 180.0 / kPi;
}

// Byte comparison: the outputs are NaN-free, but -0.0 against 0.0 or a last-bit difference must fail too.
template <class T>
bool same_bytes(const std::vector<T>& a, const std::vector<T>& b) {
    return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

// Every count of a Report, by name (status and threads_used are compared besides).
using ReportCount = std::size_t tspace::Report::*;
inline constexpr std::pair<const char*, ReportCount> kReportCounts[] = {
    {"bad_triangle", &tspace::Report::bad_triangle},
    {"vertex_count", &tspace::Report::vertex_count},
    {"triangle_count", &tspace::Report::triangle_count},
    {"uv_degenerate", &tspace::Report::uv_degenerate},
    {"position_degenerate", &tspace::Report::position_degenerate},
    {"non_finite_triangles", &tspace::Report::non_finite_triangles},
    {"mirrored", &tspace::Report::mirrored},
    {"split_vertices", &tspace::Report::split_vertices},
    {"fallback_frames", &tspace::Report::fallback_frames},
    {"invalid_normals", &tspace::Report::invalid_normals},
    {"seam_merged_vertices", &tspace::Report::seam_merged_vertices},
    {"unused_vertices", &tspace::Report::unused_vertices}};

// Two runs that must agree: every field of their reports, as one answer (for the fuzz targets) ...
inline bool same_report(const tspace::Report& a, const tspace::Report& b) {
    bool same = a.status == b.status && a.threads_used == b.threads_used;
    for (const auto& count : kReportCounts) same = same && a.*count.second == b.*count.second;
    return same;
}
// ... or field by field, each its own CHECK. (The parameters are unused where a tool includes this file with
// DOCTEST_CONFIG_DISABLE, which empties CHECK.)
inline void check_same_report([[maybe_unused]] const tspace::Report& a, [[maybe_unused]] const tspace::Report& b) {
    CHECK(a.status == b.status);
    CHECK(a.threads_used == b.threads_used);
    for ([[maybe_unused]] const auto& count : kReportCounts) {
        [[maybe_unused]] const std::string field = count.first;  // (doctest prints a char* as an address)
        CAPTURE(field);
        CHECK(a.*count.second == b.*count.second);
    }
}

// Every output frame: finite, unit (|1 - |T|| <= 1e-6), orthogonal to its normal (|T.N| <= 1e-6), w = +-1.
// Returns the number of frames that break one of these (reported by CHECK with the first offender).
inline std::size_t count_invalid_frames(const std::vector<glm::vec3>& input_normals, const Result& r) {
    std::size_t bad = 0;
    for (std::size_t i = 0; i < r.tangents.size(); ++i) {
        const glm::vec4 t = r.tangents[i];
        const glm::dvec3 T = glm::dvec3(glm::vec3(t));
        const glm::dvec3 n(input_normals[r.remap[i]]);
        const double nl = glm::length(n);
        bool ok = std::isfinite(t.x) && std::isfinite(t.y) && std::isfinite(t.z) && (t.w == 1.0f || t.w == -1.0f);
        ok = ok && std::abs(1.0 - glm::length(T)) <= 1e-6;
        if (ok && std::isfinite(nl) && nl > 0.0) ok = std::abs(glm::dot(T, n / nl)) <= 1e-6;
        if (!ok) {
            if (bad == 0) {
                INFO("first invalid frame: vertex " << i << " = (" << t.x << ", " << t.y << ", " << t.z << ", " << t.w << ")");
                CHECK(ok);
            }
            ++bad;
        }
    }
    return bad;
}

struct ErrorStats {
    double mean = 0, max = 0;
    std::size_t count = 0;
};

// Angular error of each corner's tangent against the analytic tangent of its vertex (singular points skipped).
inline ErrorStats analytic_error(const Mesh& m, const Result& r) {
    ErrorStats s;
    for (std::size_t c = 0; c < m.corner_count(); ++c) {
        const std::uint32_t v = m.corner_vertex(c);
        if (!m.has_analytic[v]) continue;
        const double e = angle_deg(glm::dvec3(glm::vec3(r.corner_tangent(m, c))), glm::dvec3(m.analytic_tangents[v]));
        s.mean += e;
        s.max = std::max(s.max, e);
        ++s.count;
    }
    if (s.count) s.mean /= double(s.count);
    return s;
}

}  // namespace test

#include <cstdio>
#include <fstream>
#include <sstream>

namespace test {

// Writes a triangle mesh as OBJ with v/vt/vn on every corner (9 significant digits: exact float32).
inline bool write_obj(const Mesh& m, const std::string& path) {
    std::FILE* f = std::fopen(path.c_str(), "w");
    if (!f) return false;
    std::fprintf(f, "# generated by tspace tools/make_fixtures\n");
    for (const auto& p : m.positions) std::fprintf(f, "v %.9g %.9g %.9g\n", p.x, p.y, p.z);
    for (const auto& t : m.uvs) std::fprintf(f, "vt %.9g %.9g\n", t.x, t.y);
    for (const auto& n : m.normals) std::fprintf(f, "vn %.9g %.9g %.9g\n", n.x, n.y, n.z);
    for (std::size_t c = 0; c + 2 < m.corner_count(); c += 3) {
        std::fprintf(f, "f");
        for (int k = 0; k < 3; ++k) {
            const unsigned v = m.corner_vertex(c + k) + 1;
            std::fprintf(f, " %u/%u/%u", v, v, v);
        }
        std::fprintf(f, "\n");
    }
    return std::fclose(f) == 0;
}

// Reads "x y z w" lines (the CLI's and the oracle's per-corner format).
inline std::vector<glm::vec4> read_corner_tangents(const std::string& path) {
    std::vector<glm::vec4> out;
    std::ifstream in(path);
    std::string line;
    while (std::getline(in, line)) {
        std::istringstream s(line);
        glm::vec4 t;
        if (s >> t.x >> t.y >> t.z >> t.w) out.push_back(t);
    }
    return out;
}

}  // namespace test
