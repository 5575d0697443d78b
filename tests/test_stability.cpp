// The stability suite: every hard case users hit, through every method, with the exact expectation written
// next to it. docs/robustness.md is the same list as a table. (MikkTSpace mode is held to the reference
// instead: the same cases are oracle fixtures in tests/hard_cases.hpp, checked in test_mikktspace.cpp.)
#include "hard_cases.hpp"
#include "support.hpp"

#include <algorithm>
#include <cstring>
#include <initializer_list>

using tspace::Method;

namespace {

const Method kVertexMethods[] = {Method::flat, Method::fast, Method::quality};
const Method kAllMethods[] = {Method::flat, Method::fast, Method::quality, Method::mikktspace};

std::string label(Method m) { return tspace::method_name(m); }

// The Duff et al. basis vector b1 of a normal: what every fallback frame is.
glm::vec3 fallback_of(const glm::vec3& n) {
    glm::dvec3 b1, b2;
    tspace::orthonormal_basis(glm::normalize(glm::dvec3(n)), b1, b2);
    return glm::vec3(b1);
}

// Every output frame finite and unit with w = +-1, and orthogonal to its normal where the normal is valid.
void check_valid(const test::Mesh& m, const test::Result& r, Method method) {
    if (method == Method::mikktspace) return;  // held to the reference instead
    CHECK(test::count_invalid_frames(m.normals, r) == 0);
}

bool near(const glm::vec4& a, const glm::vec4& b, float eps = 1e-6f) {
    return glm::length(glm::vec3(a) - glm::vec3(b)) <= eps && a.w == b.w;
}

// Runs the named hard cases (tests/hard_cases.hpp) through flat, fast and quality, requires an ok report and
// valid frames, and hands each result to `check`.
template <class Check>
void for_hard_cases(std::initializer_list<std::string> names, Check check) {
    std::size_t seen = 0;
    for (const auto& [name, mesh] : test::hard_cases()) {
        if (std::find(names.begin(), names.end(), name) == names.end()) continue;
        ++seen;
        for (Method method : kVertexMethods) {
            const std::string what = name + "/" + label(method);
            CAPTURE(what);
            const test::Result r = test::run(mesh, {method});
            REQUIRE(r.report.ok());
            check_valid(mesh, r, method);
            check(name, mesh, r);
        }
    }
    CHECK(seen == names.size());
}

}  // namespace

TEST_CASE("stability: zero-area triangles (coincident and collinear positions) add nothing and get a fallback") {
    for (const bool collinear : {false, true}) {
        test::Mesh m = test::lab_quad();
        m.positions.push_back(collinear ? glm::vec3(2, 1, 0) : glm::vec3(-1, 1, 0));  // 4: on the line 0-3 / on 0
        m.normals.push_back({0, 0, 1});
        m.uvs.push_back({0.5f, 0.5f});
        m.indices.insert(m.indices.end(), {0, 3, 4});
        for (Method method : kVertexMethods) {
            const std::string name = label(method) + (collinear ? " collinear" : " coincident");
            CAPTURE(name);
            const test::Result r = test::run(m, {method});
            REQUIRE(r.report.ok());
            CHECK(r.report.position_degenerate == 1);
            check_valid(m, r, method);
            for (std::size_t c = 0; c < 6; ++c) CHECK(r.corner_tangent(m, c) == glm::vec4(1, 0, 0, 1));
            // Vertex 4 is used by the degenerate triangle only: the fallback built from +Z is (1, 0, 0) too.
            CHECK(r.corner_tangent(m, 8) == glm::vec4(fallback_of({0, 0, 1}), 1));
        }
    }
}

TEST_CASE("stability: zero UV area (coincident, collinear, 1e-12 relative) is degenerate at any scale") {
    for (float scale : {1e-30f, 1.0f, 1e30f}) {
        for (int kind = 0; kind < 3; ++kind) {
            test::Mesh m = test::lab_quad();
            m.positions.push_back({0, 2, 0});
            m.normals.push_back({0, 0, 1});
            // kind 0: all UVs equal; 1: collinear; 2: collinear up to a relative 1e-12 (double: exact).
            const glm::vec2 uv4 = kind == 0 ? m.uvs[0] : kind == 1 ? glm::vec2(0.5f, 1.0f) : glm::vec2(0.5f, 1.0f + 1e-12f);
            m.uvs.push_back(uv4);
            if (kind == 0) m.uvs[3] = m.uvs[0];
            m.indices.insert(m.indices.end(), {0, 3, 4});
            for (glm::vec2& t : m.uvs) t *= scale;
            for (Method method : kVertexMethods) {
                const std::string name = label(method) + " kind " + std::to_string(kind) + " scale " + std::to_string(scale);
                CAPTURE(name);
                const test::Result r = test::run(m, {method});
                REQUIRE(r.report.ok());
                CHECK(r.report.uv_degenerate >= 1);
                check_valid(m, r, method);
                CHECK(r.corner_tangent(m, 8) == glm::vec4(fallback_of({0, 0, 1}), 1));  // vertex 4: nothing usable
            }
        }
    }
}

TEST_CASE("stability: slivers, duplicated and flipped triangles, non-manifold edges keep the plane's frame") {
    for_hard_cases({"hard_sliver", "hard_duplicated_flipped", "hard_non_manifold"},
                   [](const std::string& name, const test::Mesh& mesh, const test::Result& r) {
        CHECK(r.report.split_vertices == 0);  // a flipped copy flips det and the face normal: same w
        // Every corner of the z = 0 plane part (UV = position / size) has T = +x, w = +1, except where a
        // non-manifold vertex also averages in the tent triangle leaning out of the plane (0 and 2).
        for (std::size_t c = 0; c < mesh.corner_count(); ++c) {
            const std::uint32_t v = mesh.corner_vertex(c);
            const bool shared_with_tent = name == "hard_non_manifold" && v != 1 && v != 3;
            if (mesh.positions[v].z == 0.0f && !shared_with_tent) CHECK(near(r.corner_tangent(mesh, c), {1, 0, 0, 1}));
        }
    });
}

TEST_CASE("stability: isolated vertices and an empty mesh") {
    test::Mesh m = test::lab_quad();
    m.positions.push_back({3, 3, 3});
    m.normals.push_back(glm::normalize(glm::vec3(0, 1, 1)));
    m.uvs.push_back({0, 0});
    for (Method method : kAllMethods) {
        CAPTURE(label(method));
        const test::Result r = test::run(m, {method});
        REQUIRE(r.report.ok());
        if (method != Method::flat) {  // flat outputs one vertex per corner: vertex 4 has none
            CHECK(r.remap[4] == 4u);
            CHECK(r.tangents[4] == glm::vec4(fallback_of(m.normals[4]), 1));
        }
        check_valid(m, r, method);
        // Asked for, its bitangent is w cross(N, T) like every other vertex's. N = (0, 1, 1) / sqrt 2 gives
        // Duff et al.'s b1 = (1, 0, 0), so B = (0, 1, -1) / sqrt 2. (MikkTSpace's weld left it unwritten until
        // session 31.)
        if (method != Method::flat) {
            const test::Result rb = test::run(m, {method}, true);
            REQUIRE(rb.report.ok());
            CHECK(rb.tangents[4] == r.tangents[4]);
            const float h = 0.70710678f;
            CHECK(glm::length(rb.bitangents[4] - glm::vec3(0.0f, h, -h)) <= 1e-6f);
        }
    }
    for (Method method : kAllMethods) {
        const tspace::MeshInput in = tspace::make_mesh(nullptr, nullptr, nullptr, 0);
        std::vector<glm::vec4> t(1, glm::vec4(-7.0f));
        tspace::TangentOutput out;
        out.tangents = &t[0].x;
        out.capacity = 1;
        const tspace::Report r = tspace::generate_tangents(in, out, {method});
        CAPTURE(label(method));
        CHECK(r.ok());  // nothing to read and nothing to write, whatever the pointers
        CHECK(r.vertex_count == 0);
        CHECK(t[0] == glm::vec4(-7.0f));
        // Vertices but no streams is an error, and nothing is written.
        tspace::MeshInput no_streams = in;
        no_streams.vertex_count = 3;
        CHECK(tspace::generate_tangents(no_streams, out, {method}).status == tspace::Status::invalid_argument);
        CHECK(t[0] == glm::vec4(-7.0f));
    }
}

TEST_CASE("stability: normals zero, unnormalised, opposite, along the tangent, NaN and Inf") {
    const float inf = INFINITY, nan = NAN;
    struct Case { glm::vec3 n; glm::vec4 expect; std::size_t invalid, fallback; };
    const Case cases[] = {
        {{0, 0, 0}, {1, 0, 0, 1}, 1, 0},          // no plane to project into: T keeps its own direction
        {{0, 0, 7.5f}, {1, 0, 0, 1}, 0, 0},       // unnormalised: normalised first
        {{0, 0, -1}, {1, 0, 0, -1}, 0, 0},        // opposite to the face: w = sign(N . (T x B)) flips
        {{1, 0, 0}, {0, 0, -1, 1}, 0, 1},         // along T: Gram-Schmidt leaves nothing -> Duff b1 of +X
        {{nan, 0, 1}, {1, 0, 0, 1}, 1, 0},
        {{0, inf, 0}, {1, 0, 0, 1}, 1, 0},
    };
    for (const Case& k : cases) {
        test::Mesh m = test::lab_quad();
        m.normals[0] = k.n;
        for (Method method : {Method::fast, Method::quality}) {
            CAPTURE(label(method));
            CAPTURE(k.n.x);
            CAPTURE(k.n.y);
            CAPTURE(k.n.z);
            const test::Result r = test::run(m, {method});
            REQUIRE(r.report.ok());
            CHECK(near(r.tangents[0], k.expect));
            CHECK(r.report.invalid_normals == k.invalid);
            CHECK(r.report.fallback_frames == k.fallback);
            CHECK(test::count_invalid_frames(m.normals, r) == 0);
            for (std::size_t v = 1; v < 4; ++v) CHECK(r.tangents[v] == glm::vec4(1, 0, 0, 1));
        }
        const test::Result f = test::run(m, {Method::flat});
        CHECK(near(f.tangents[0], k.expect));
    }
}

TEST_CASE("stability: far UVs with tiny cells, far positions, quantised UVs, huge and subnormal coordinates") {
    for_hard_cases({"hard_far_uvs", "hard_far_positions_quantised_uvs", "hard_huge_coordinates", "hard_subnormal_coordinates"},
                   [](const std::string&, const test::Mesh& mesh, const test::Result& r) {
        // The exact answer for the stored floats: each triangle's double solve, here all +x (the grids keep
        // u along x; quantisation and far offsets change only the magnitudes, not the direction).
        for (std::size_t c = 0; c < mesh.corner_count(); ++c) CHECK(near(r.corner_tangent(mesh, c), {1, 0, 0, 1}, 2e-6f));
    });
}

// fast and flat take their float prescale from a sample of the vertices (kPrescaleSampleFrom or more): here
// the sampled ones (the first four of every 256) belong to unit triangles and the others to triangles scaled
// by 2^-120 .. 2^120, which the sample never sees. Triangle i is the right triangle with legs s (cos a, sin a, 0)
// and s (-sin a, cos a, 0), a = 0.37 i, UVs (0,0) (1,0) (0,1) and normal +z: its frame is (cos a, sin a, 0, +1)
// at any scale s; float cannot take the extreme ones (their products overflow or underflow) and the double
// path does.
TEST_CASE("stability: scales 2^-120 .. 2^120 in one mesh beyond the prescale's sample, fast, flat and quality") {
    constexpr int kTriangles = 1400;  // 4200 vertices: the prescale samples
    const int kScales[] = {-120, -90, -60, -30, -8, 0, 8, 30, 60, 90, 120};
    test::Mesh m;
    std::vector<glm::vec4> expect;
    for (int i = 0; i < kTriangles; ++i) {
        const std::size_t v0 = m.positions.size();
        const bool sampled = v0 % 256 < 4 || (v0 + 1) % 256 < 4 || (v0 + 2) % 256 < 4;
        const float s = std::ldexp(1.0f, sampled ? 0 : kScales[i % 11]);
        const double a = 0.37 * i;
        const glm::vec3 du(float(std::cos(a)), float(std::sin(a)), 0.0f), dv(-du.y, du.x, 0.0f);
        m.positions.insert(m.positions.end(), {glm::vec3(0.0f), du * s, dv * s});
        m.uvs.insert(m.uvs.end(), {glm::vec2(0, 0), glm::vec2(1, 0), glm::vec2(0, 1)});
        m.normals.insert(m.normals.end(), 3, glm::vec3(0, 0, 1));
        for (int k = 0; k < 3; ++k) {
            m.indices.push_back(std::uint32_t(v0 + std::size_t(k)));
            expect.push_back(glm::vec4(du, 1.0f));
        }
    }
    const tspace::MeshInput in = m.view();
    REQUIRE(in.vertex_count >= tspace::detail::kPrescaleSampleFrom);
    // The sample's largest coordinate is 1 (triangle 0's leg along x: prescale 2^-1); all of them would give
    // 2^-121, beyond float, and every triangle would take the double path.
    const tspace::detail::Prescale pre = tspace::detail::prescale_of(in);
    CHECK(pre.float_ok);
    CHECK(pre.ps == 0.5f);
    CHECK(tspace::detail::area_weight_scale(in) == std::ldexp(1.0, -242));
    for (Method method : kVertexMethods) {
        CAPTURE(label(method));
        const test::Result r = test::run(m, {method});
        REQUIRE(r.report.ok());
        check_valid(m, r, method);
        CHECK(r.report.fallback_frames == 0);
        std::size_t off = 0;
        for (std::size_t c = 0; c < m.corner_count(); ++c) off += !near(r.corner_tangent(m, c), expect[c], 2e-6f);
        CHECK(off == 0);
    }
    // Power-of-two scaling still changes no bit of fast's frames (the sample scales with the mesh). Up, so that
    // the scaling is exact: some 2^-120 legs have subnormal coordinates, which halving would round.
    test::Mesh larger = m;
    for (glm::vec3& p : larger.positions) p *= 4.0f;
    CHECK(test::same_bytes(test::run(larger, {Method::fast}).tangents, test::run(m, {Method::fast}).tangents));
}

// What lets the prescale come from a sample: any power of two gives the same frames where float neither
// overflows nor underflows. A jittered torus with a mirrored half (4941 vertices, both handedness groups and
// split vertices) and one unused vertex 1024 times farther out than any other, once at index 0 (in the sample:
// the full scan's prescale) and once at index 5 (outside it: a prescale 2^10 larger): every corner's frame is
// the same bits, fast with area weights and with none.
TEST_CASE("stability: fast's frames do not depend on whether the prescale's sample sees the largest coordinate") {
    const test::Mesh torus = test::mirrored_where_x_negative(test::torus(80, 60, 0.2));
    const auto with_far_vertex = [&](std::uint32_t at) {
        test::Mesh m = torus;
        m.positions.insert(m.positions.begin() + at, glm::vec3(1024.0f * 1.35f, 0.0f, 0.0f));
        m.normals.insert(m.normals.begin() + at, glm::vec3(0, 0, 1));
        m.uvs.insert(m.uvs.begin() + at, glm::vec2(0.0f));
        for (std::uint32_t& i : m.indices) i += i >= at ? 1u : 0u;
        return m;
    };
    const test::Mesh seen = with_far_vertex(0), missed = with_far_vertex(5);
    REQUIRE(seen.positions.size() >= tspace::detail::kPrescaleSampleFrom);
    CHECK(tspace::detail::prescale_of(seen.view()).ps == std::ldexp(1.0f, -11));   // 1382.4 = 0.675 2^11
    CHECK(tspace::detail::prescale_of(missed.view()).ps == std::ldexp(1.0f, -1));  // the torus: at most 1.35 + jitter
    for (tspace::Weighting weighting : {tspace::Weighting::area, tspace::Weighting::none}) {
        CAPTURE(int(weighting));
        const test::Result a = test::run(seen, {Method::fast, weighting}), b = test::run(missed, {Method::fast, weighting});
        REQUIRE(a.report.ok());
        REQUIRE(b.report.ok());
        CHECK(a.report.split_vertices > 0);
        CHECK(a.report.split_vertices == b.report.split_vertices);
        CHECK(a.report.fallback_frames == b.report.fallback_frames);
        std::size_t differ = 0;
        for (std::size_t c = 0; c < torus.indices.size(); ++c) {
            const glm::vec4 ta = a.corner_tangent(seen, c), tb = b.corner_tangent(missed, c);
            differ += std::memcmp(&ta, &tb, sizeof ta) != 0;
        }
        CHECK(differ == 0);
    }
}

TEST_CASE("stability: out-of-range indices and a corner count not a multiple of three, for every method") {
    for (Method method : kAllMethods) {
        CAPTURE(label(method));
        test::Mesh m = test::lab_quad();
        m.indices[5] = 4;
        test::Result r = test::run(m, {method});
        CHECK(r.report.status == tspace::Status::index_out_of_range);
        CHECK(r.report.bad_triangle == 1);
        m.indices.pop_back();
        r = test::run(m, {method});
        CHECK(r.report.status == tspace::Status::invalid_argument);
        std::vector<std::uint16_t> i16 = {0, 1, 2, 0, 2, 0xffff};
        const test::Mesh quad = test::lab_quad();
        tspace::MeshInput in = quad.view();
        in.indices = {i16.data(), tspace::IndexType::u16, i16.size()};
        CHECK(test::run(in, {method}).report.status == tspace::Status::index_out_of_range);
        // 32-bit indices are checked 16 at a time: the first bad one is found anywhere in a block, in the
        // tail, with one index just out of range (= vertex count) or at the top of the unsigned range.
        const test::Mesh grid = test::plane_grid(10, 10);  // 600 corners, 121 vertices
        for (const auto& bad_index : {std::pair<std::size_t, std::uint32_t>{17, 121}, {300, 0xFFFFFFFFu}, {591, 0x80000000u},
                                      {599, 121}, {0, 122}}) {
            const std::size_t corner = bad_index.first;
            CAPTURE(corner);
            test::Mesh bad = grid;
            bad.indices[corner] = bad_index.second;
            bad.indices[598] = 1000;  // a later bad one is not the one reported
            const test::Result rb = test::run(bad, {method});
            CHECK(rb.report.status == tspace::Status::index_out_of_range);
            CHECK(rb.report.bad_triangle == std::min<std::size_t>(corner, 598) / 3);
        }
        CHECK(test::run(grid, {method}).report.status == tspace::Status::ok);
    }
}

TEST_CASE("stability: mirrored UVs sharing UV space split at the mirror line (fast, quality)") {
    // MikkTSpace mode reproduces the reference here (oracle fixture hard_mirrored_shared_uv), which at the
    // top of the mirror line keeps one mirrored corner in the unmirrored group: its unsorted last edge run
    // (docs/mikktspace.md) leaves that vertex's edges unpaired.
    for (const auto& [name, mesh] : test::hard_cases()) {
        if (name != "hard_mirrored_shared_uv") continue;
        for (Method method : {Method::fast, Method::quality}) {
            CAPTURE(label(method));
            const test::Result r = test::run(mesh, {method});
            REQUIRE(r.report.ok());
            CHECK(r.report.split_vertices == 3);  // the middle column of the 4 x 2 grid
            for (std::size_t c = 0; c < mesh.corner_count(); ++c) {
                const float x = (mesh.positions[mesh.indices[c - c % 3]].x + mesh.positions[mesh.indices[c - c % 3 + 1]].x +
                                 mesh.positions[mesh.indices[c - c % 3 + 2]].x) / 3.0f;
                CAPTURE(c);
                CHECK(near(r.corner_tangent(mesh, c), x < 2.0f ? glm::vec4(1, 0, 0, 1) : glm::vec4(-1, 0, 0, -1)));
            }
        }
    }
}

TEST_CASE("stability: NaN and Inf positions or UVs never reach the output, in any method") {
    for (int which = 0; which < 4; ++which) {
        test::Mesh m = test::lab_quad();
        const float bad = which % 2 ? INFINITY : NAN;
        if (which < 2) m.positions[2].y = bad;
        else m.uvs[2].x = bad;
        for (Method method : kAllMethods) {
            CAPTURE(label(method));
            CAPTURE(which);
            const test::Result r = test::run(m, {method});
            REQUIRE(r.report.ok());
            for (const glm::vec4& t : r.tangents) {
                CHECK(std::isfinite(t.x));
                CHECK(std::isfinite(t.y));
                CHECK(std::isfinite(t.z));
                CHECK((t.w == 1.0f || t.w == -1.0f));
            }
            // Vertex 1 is only in triangle (0,1,2), which is skipped: it gets the fallback frame from +Z.
            // (MikkTSpace mode: whatever the reference computes there, with NaN replaced by zero.)
            if (method != Method::mikktspace) CHECK(r.corner_tangent(m, 1) == glm::vec4(fallback_of({0, 0, 1}), 1));
            if (method != Method::mikktspace) CHECK(r.report.non_finite_triangles == 2);  // both use vertex 2
        }
    }
}
