// Per-vertex accumulation: weightings, mirror-seam splitting with remap and rewritten indices, input layouts
// (16/32-bit, unindexed, interleaved), the optional bitangent stream and the report's error statuses.
#include "support.hpp"

#include <algorithm>
#include <cstring>
#include <utility>

using tspace::Method;
using tspace::Weighting;

namespace {
double angle_of(const glm::vec4& t) { return std::atan2(double(t.y), double(t.x)) * 180.0 / test::kPi; }
}  // namespace

TEST_CASE("weightings give the hand-derived blend of two triangle tangents") {
    // Vertex 0 shared; triangle A: T = +x, area 2, angle 90. Triangle B (0,3,4): positions (0,0)(-1,0)(-1,-1),
    // UVs (0,0)(0,-1)(1,-1) -> u grows along -y... choose UVs so that T_B = +y exactly: u = y, v = -x.
    test::Mesh m;
    m.positions = {{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {-1, 0, 0}, {-1, -1, 0}};
    m.normals.assign(5, glm::vec3(0, 0, 1));
    m.uvs = {{0, 0}, {2, 0}, {0, 2}, {0, 1}, {-1, 1}};  // A: u = x, v = y. B: u = y, v = -x.
    m.indices = {0, 1, 2, 0, 3, 4};
    const tspace::TriangleTangent b = tspace::solve_triangle(m.positions[0], m.positions[3], m.positions[4], m.uvs[0], m.uvs[3], m.uvs[4]);
    REQUIRE(b.tangent() == glm::vec3(0, 1, 0));
    REQUIRE(b.uv_determinant > 0);
    struct Case { Weighting w; double wa, wb; };
    // areas: A = 2, B = 0.5; angles at vertex 0: A = 90 deg, B = 45 deg.
    for (const Case& c : {Case{Weighting::none, 1, 1}, Case{Weighting::area, 2, 0.5}, Case{Weighting::angle, 90, 45},
                          Case{Weighting::angle_area, 180, 22.5}}) {
        for (Method method : {Method::fast, Method::quality}) {
            const std::string weighting = tspace::weighting_name(c.w);
            CAPTURE(weighting);
            const std::string method_label = tspace::method_name(method);
            CAPTURE(method_label);
            const test::Result r = test::run(m, {method, c.w});
            REQUIRE(r.report.ok());
            const double expected = std::atan2(c.wb, c.wa) * 180.0 / test::kPi;  // sum wa*(1,0) + wb*(0,1)
            CHECK(angle_of(r.tangents[0]) == doctest::Approx(expected).epsilon(1e-5));
            CHECK(r.tangents[0].w == 1.0f);
        }
    }
}

TEST_CASE("mirror seam: a vertex shared by opposite-handed triangles is split, never averaged") {
    // A strip of two quads sharing the middle column; the right quad's UVs are mirrored (u runs back).
    test::Mesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 1, 0}, {1, 1, 0}, {2, 1, 0}};
    m.normals.assign(6, glm::vec3(0, 0, 1));
    m.uvs = {{0, 0}, {1, 0}, {0, 0}, {0, 1}, {1, 1}, {0, 1}};  // mirrored about the middle column
    m.indices = {0, 1, 4, 0, 4, 3, 1, 2, 5, 1, 5, 4};
    for (Method method : {Method::fast, Method::quality}) {
        const std::string method_label = tspace::method_name(method);
            CAPTURE(method_label);
        const test::Result r = test::run(m, {method});
        REQUIRE(r.report.ok());
        CHECK(r.report.mirrored == 2);
        CHECK(r.report.split_vertices == 2);  // vertices 1 and 4
        CHECK(r.report.vertex_count == 8);
        CHECK(r.remap[6] == 1);
        CHECK(r.remap[7] == 4);
        for (std::size_t v = 0; v < 6; ++v) CHECK(r.remap[v] == v);
        // Left quad: T = +x, w = +1 at every corner; right quad: T = -x, w = -1 (B still +y).
        for (std::size_t c = 0; c < 6; ++c) CHECK(r.corner_tangent(m, c) == glm::vec4(1, 0, 0, 1));
        for (std::size_t c = 6; c < 12; ++c) CHECK(r.corner_tangent(m, c) == glm::vec4(-1, 0, 0, -1));
        const std::vector<std::uint32_t> expected = {0, 1, 4, 0, 4, 3, 6, 2, 5, 6, 5, 7};
        CHECK(r.indices == expected);
        for (std::size_t c = 0; c < 12; ++c) {
            const glm::vec4 t = r.corner_tangent(m, c);
            CHECK(tspace::bitangent(m.normals[m.indices[c]], t) == glm::vec3(0, 1, 0));
        }
    }
}

TEST_CASE("many mirror seams: every corner names a copy of its own vertex with its own handedness") {
    // A torus whose UVs run back (u -> -u) in six of twelve sectors around its axis: twelve seams, runs of
    // ~10 w = +1 and w = -1 triangles between them, so the rewrite's tag words (eight triangles at a time)
    // are all +1, all -1 and mixed, and a word of +1 can end just before a moved corner. Eight phases of the
    // sectors, half a cell apart, move the runs' ends across the words. Expected w per corner:
    // sign(det dUV) * sign(N . (E1 x E2)).
    for (int phase = 0; phase < 8; ++phase)
    for (Method method : {Method::fast, Method::quality}) {
        test::Mesh m = test::torus(60, 10);
        for (std::size_t v = 0; v < m.uvs.size(); ++v) {
            const double angle = std::atan2(double(m.positions[v].y), double(m.positions[v].x)) + test::kPi + phase * test::kPi / 60;
            if (int(std::floor(angle / (test::kPi / 6))) % 2 == 1) m.uvs[v].x = -m.uvs[v].x;
        }
        const std::string method_label = tspace::method_name(method);
        CAPTURE(method_label);
        CAPTURE(phase);
        const test::Result r = test::run(m, {method});
        REQUIRE(r.report.ok());
        CHECK(r.report.split_vertices > 0);
        std::size_t minus_corners = 0, moved = 0;
        for (std::size_t c = 0; c < m.indices.size(); ++c) {
            const std::size_t t = c / 3;
            const std::uint32_t v = m.indices[c], v0 = m.indices[3 * t], v1 = m.indices[3 * t + 1], v2 = m.indices[3 * t + 2];
            const glm::dvec2 d1 = glm::dvec2(m.uvs[v1]) - glm::dvec2(m.uvs[v0]), d2 = glm::dvec2(m.uvs[v2]) - glm::dvec2(m.uvs[v0]);
            const glm::dvec3 face = glm::cross(glm::dvec3(m.positions[v1]) - glm::dvec3(m.positions[v0]),
                                               glm::dvec3(m.positions[v2]) - glm::dvec3(m.positions[v0]));
            const double det = d1.x * d2.y - d2.x * d1.y, facing = glm::dot(glm::dvec3(m.normals[v]), face);
            REQUIRE(std::abs(det) > 1e-9);
            const float w = (det < 0) != (facing < 0) ? -1.0f : 1.0f;
            CAPTURE(c);
            REQUIRE(r.indices[c] < r.report.vertex_count);
            CHECK(r.remap[r.indices[c]] == v);
            CHECK(r.tangents[r.indices[c]].w == w);
            minus_corners += w < 0;
            moved += r.indices[c] != v;
            if (w > 0) CHECK(r.indices[c] == v);  // w = +1 corners keep their vertex; the copies are for w = -1
        }
        CHECK(minus_corners > m.indices.size() / 4);
        CHECK(moved > 0);
    }
}

TEST_CASE("normals opposite to the face flip w: w = sign(N . (T x B))") {
    test::Mesh m = test::lab_quad();
    m.normals.assign(4, glm::vec3(0, 0, -1));
    const test::Result r = test::run(m, {Method::fast});
    for (std::size_t v = 0; v < 4; ++v) CHECK(r.tangents[v] == glm::vec4(1, 0, 0, -1));
    // B = w cross(N, T) = -cross(-Z, X) = +Y: the UV bitangent is still reproduced.
    CHECK(tspace::bitangent(m.normals[0], r.tangents[0]) == glm::vec3(0, 1, 0));
}

TEST_CASE("input layouts: 16-bit, 32-bit, unindexed and interleaved give the same frames") {
    const test::Mesh m = test::torus(12, 8, 0.3);
    const test::Result ref = test::run(m, {Method::fast});
    REQUIRE(ref.report.ok());

    std::vector<std::uint16_t> i16(m.indices.begin(), m.indices.end());
    tspace::MeshInput in16 = m.view();
    in16.indices = {i16.data(), tspace::IndexType::u16, i16.size()};
    const test::Result r16 = test::run(in16, {Method::fast});
    CHECK(r16.tangents == ref.tangents);

    struct Vertex { float pad; glm::vec3 p; glm::vec2 uv; glm::vec3 n; };  // 36-byte interleaved, offset 4
    std::vector<Vertex> inter;
    for (std::size_t v = 0; v < m.positions.size(); ++v) inter.push_back({0.f, m.positions[v], m.uvs[v], m.normals[v]});
    tspace::MeshInput ii = m.view();
    ii.positions = {&inter[0].p, sizeof(Vertex)};
    ii.normals = {&inter[0].n, sizeof(Vertex)};
    ii.uvs = {&inter[0].uv, sizeof(Vertex)};
    CHECK(test::run(ii, {Method::fast}).tangents == ref.tangents);

    // Unindexed: every corner its own vertex, so per-vertex accumulation reduces to the face frame.
    const test::Mesh flat = test::unindexed(m);
    const test::Result ru = test::run(flat, {Method::fast});
    const test::Result rf = test::run(m, {Method::flat});
    REQUIRE(ru.report.ok());
    CHECK(ru.report.vertex_count == m.indices.size());
    for (std::size_t c = 0; c < m.indices.size(); ++c)
        CHECK(glm::length(glm::vec3(ru.tangents[c]) - glm::vec3(rf.corner_tangent(m, c))) < 1e-6f);
}

// The engine's layout: one interleaved vertex array holding the inputs and, in the same rows, the tangent
// (and bitangent) outputs. No method may use its output rows as scratch it reads back through an input
// stream, or write beyond its 16 (12) bytes a row: the frames must be the bits of separate buffers, with
// seams split (split rows appended past the input rows).
TEST_CASE("frames written into the input's own interleaved vertex rows: the bits of separate buffers, every method") {
    struct Vertex { glm::vec3 p; glm::vec4 t; glm::vec2 uv; glm::vec3 b; glm::vec3 n; };
    for (const bool mirrored : {false, true}) {
        test::Mesh m = test::torus(24, 12, 0.2);
        if (mirrored)  // the +x half runs its u backwards: w = -1 there and two seams of split vertices
            for (std::size_t v = 0; v < m.uvs.size(); ++v)
                if (m.positions[v].x > 0.0f) m.uvs[v].x = -m.uvs[v].x;
        for (const Method method : {Method::flat, Method::fast, Method::quality, Method::mikktspace}) {
            CAPTURE(mirrored);
            CAPTURE(tspace::method_name(method));
            const test::Result ref = test::run(m, {method}, true);
            REQUIRE(ref.report.ok());
            const std::size_t cap = tspace::output_capacity(method, m.view());
            std::vector<Vertex> rows(cap, Vertex{glm::vec3(0), glm::vec4(-7.0f), glm::vec2(0), glm::vec3(-7.0f), glm::vec3(0)});
            for (std::size_t v = 0; v < m.positions.size(); ++v) {
                rows[v].p = m.positions[v];
                rows[v].n = m.normals[v];
                rows[v].uv = m.uvs[v];
            }
            tspace::MeshInput in = m.view();
            in.positions = {&rows[0].p, sizeof(Vertex)};
            in.normals = {&rows[0].n, sizeof(Vertex)};
            in.uvs = {&rows[0].uv, sizeof(Vertex)};
            std::vector<std::uint32_t> remap(cap), indices(m.indices.size());
            tspace::TangentOutput out;
            out.tangents = &rows[0].t.x;
            out.tangent_stride = sizeof(Vertex);
            out.bitangents = &rows[0].b.x;
            out.bitangent_stride = sizeof(Vertex);
            out.capacity = cap;
            out.remap = remap.data();
            out.indices = indices.data();
            const tspace::Report r = tspace::generate_tangents(in, out, {method});
            REQUIRE(r.ok());
            REQUIRE(r.vertex_count == ref.report.vertex_count);
            CHECK(r.split_vertices == ref.report.split_vertices);
            CHECK(indices == ref.indices);
            std::size_t differing = 0;
            for (std::size_t v = 0; v < r.vertex_count; ++v) {
                differing += std::memcmp(&rows[v].t, &ref.tangents[v], 16) != 0 || std::memcmp(&rows[v].b, &ref.bitangents[v], 12) != 0 ||
                             remap[v] != ref.remap[v];
                if (v < m.positions.size())  // the inputs are as they were
                    differing += rows[v].p != m.positions[v] || rows[v].n != m.normals[v] || rows[v].uv != m.uvs[v];
            }
            CHECK(differing == 0);
            if (mirrored && method != Method::flat) CHECK(r.split_vertices > 0);
        }
    }
}

TEST_CASE("the bitangent stream is written only when asked, and equals w cross(N, T)") {
    const test::Mesh m = test::torus(10, 6);
    const test::Result with = test::run(m, {Method::quality}, true);
    REQUIRE(with.bitangents.size() == with.tangents.size());
    for (std::size_t v = 0; v < with.tangents.size(); ++v) {
        const glm::vec3 expect = tspace::bitangent(glm::normalize(m.normals[with.remap[v]]), with.tangents[v]);
        CHECK(glm::length(with.bitangents[v] - expect) < 1e-6f);
    }
    const test::Result without = test::run(m, {Method::quality}, false);
    CHECK(without.bitangents.empty());
    CHECK(without.tangents == with.tangents);
}

TEST_CASE("errors are reported and nothing is written") {
    test::Mesh m = test::lab_quad();
    SUBCASE("index out of range names the triangle") {
        m.indices[4] = 9;
        const test::Result r = test::run(m, {Method::fast});
        CHECK(r.report.status == tspace::Status::index_out_of_range);
        CHECK(r.report.bad_triangle == 1);
        CHECK(r.tangents[0] == glm::vec4(-7.0f));
        CHECK(r.indices[0] == 0xdeadbeefu);
    }
    SUBCASE("index count not a multiple of three") {
        m.indices.pop_back();
        CHECK(test::run(m, {Method::quality}).report.status == tspace::Status::invalid_argument);
    }
    SUBCASE("capacity too small says how much is needed") {
        std::vector<glm::vec4> t(3);
        std::vector<std::uint32_t> idx(6);
        tspace::TangentOutput out;
        out.tangents = &t[0].x;
        out.capacity = 3;
        out.indices = idx.data();
        const tspace::Report r = tspace::generate_tangents(m.view(), out, {Method::fast});
        CHECK(r.status == tspace::Status::capacity_too_small);
        CHECK(r.vertex_count == 4);
    }
    SUBCASE("output strides below a frame's size are refused (the elements would overlap and overrun)") {
        for (const Method method : {Method::flat, Method::fast, Method::quality, Method::mikktspace}) {
            CAPTURE(tspace::method_name(method));
            using Strides = std::pair<std::size_t, std::size_t>;
            for (const Strides& strides : {Strides{12, 0}, Strides{1, 0}, Strides{16, 8}, Strides{0, 4}}) {
                const std::size_t tangent_stride = strides.first, bitangent_stride = strides.second;
                CAPTURE(tangent_stride);
                CAPTURE(bitangent_stride);
                std::vector<float> t(64, -7.0f), b(64, -7.0f);
                std::vector<std::uint32_t> idx(6, 0xdeadbeefu);
                tspace::TangentOutput out;
                out.tangents = t.data();
                out.tangent_stride = tangent_stride;
                out.bitangents = b.data();
                out.bitangent_stride = bitangent_stride;
                out.capacity = 6;
                out.indices = idx.data();
                const tspace::Report r = tspace::generate_tangents(m.view(), out, {method});
                CHECK(r.status == tspace::Status::invalid_argument);
                CHECK(std::count(t.begin(), t.end(), -7.0f) == 64);
                CHECK(std::count(b.begin(), b.end(), -7.0f) == 64);
                CHECK(std::count(idx.begin(), idx.end(), 0xdeadbeefu) == 6);
            }
            // The smallest strides that do not overlap are fine.
            std::vector<float> t(64), b(64);
            std::vector<std::uint32_t> idx(6);
            tspace::TangentOutput out;
            out.tangents = t.data();
            out.tangent_stride = 16;
            out.bitangents = b.data();
            out.bitangent_stride = 12;
            out.capacity = 6;
            out.indices = idx.data();
            CHECK(tspace::generate_tangents(m.view(), out, {method}).ok());
        }
    }
    SUBCASE("a split without an index output is refused") {
        m.uvs[3] = {-1, 1};  // triangle (0,2,3) now mirrored: vertices 0 and 2 need splitting
        std::vector<glm::vec4> t(8);
        tspace::TangentOutput out;
        out.tangents = &t[0].x;
        out.capacity = 8;
        const tspace::Report r = tspace::generate_tangents(m.view(), out, {Method::fast});
        CHECK(r.status == tspace::Status::needs_index_output);
    }
}

TEST_CASE("degenerate and isolated vertices get the fallback frame, degenerate triangles join a neighbour") {
    test::Mesh m = test::lab_quad();
    m.positions.push_back({5, 5, 5});  // vertex 4: isolated
    m.normals.push_back(glm::normalize(glm::vec3(1, 1, 1)));
    m.uvs.push_back({0, 0});
    m.positions.push_back({1, 1, 0});  // vertex 5: only in a zero-UV-area triangle with vertices 0 and 3
    m.normals.push_back({0, 0, 1});
    m.uvs.push_back({1, 1});
    m.indices.insert(m.indices.end(), {0, 3, 5});
    m.uvs[5] = m.uvs[3];
    m.positions[5] = {0, 1.5f, 0};
    m.uvs[0] = {0, 1};
    m.uvs[5] = {0.5f, 1};  // collinear with uv0 (0,1) and uv3 (1,1): zero UV area
    for (Method method : {Method::fast, Method::quality}) {
        const test::Result r = test::run(m, {method});
        REQUIRE(r.report.ok());
        CHECK(r.report.uv_degenerate == 1);
        CHECK(r.report.fallback_frames == 2);  // the isolated vertex and vertex 5
        CHECK(r.tangents[0] == glm::vec4(1, 0, 0, 1));  // degenerate triangle added nothing at vertex 0
        glm::dvec3 b1, b2;
        tspace::orthonormal_basis(glm::dvec3(m.normals[4]), b1, b2);
        CHECK(glm::length(glm::dvec3(glm::vec3(r.tangents[4])) - b1) < 1e-6);
        CHECK(test::count_invalid_frames(m.normals, r) == 0);
    }
}
