// The vector passes (fast's 4-, 8- and 16-wide triangle and vertex blocks, flat's blocks) against the scalar
// passes they replace:
// the same IEEE operations in the same order, so every output byte and every report count must be equal, on
// meshes that take the vector path throughout (smooth tori) and on meshes that keep leaving it (NaN, huge
// and tiny scales, zero normals, mirrored halves, out-of-range indices, layouts and strides).
#include "hard_cases.hpp"
#include "support.hpp"

#include <cstring>
#include <random>
#if defined(__linux__)
#include <sys/mman.h>
#endif

using tspace::Method;
using tspace::Weighting;

#if !defined(TSPACE_NO_SIMD)  // (a build with TSPACE_NO_SIMD has only the scalar passes: nothing to compare)
namespace {

struct Output {
    tspace::Report report;
    std::vector<float> tangents, bitangents;
    std::vector<std::uint32_t> remap, indices;
};

// Runs fast (or flat) with kLanes-wide blocks (1: the scalar pass), into strided outputs pre-filled with a marker.
template <Weighting W, int kLanes, Method kMethod = Method::fast>
Output run_fast(const tspace::MeshInput& in, bool bitangents, std::size_t tangent_stride) {
    Output o;
    const std::size_t cap = tspace::output_capacity(kMethod, in);
    const std::size_t floats_per = tangent_stride / 4;
    o.tangents.assign(cap * floats_per + 4, -7.0f);
    if (bitangents) o.bitangents.assign(cap * 3, -7.0f);
    o.remap.assign(cap, 0xdeadbeef);
    o.indices.assign(in.corner_count(), 0xdeadbeef);
    tspace::TangentOutput out;
    out.tangents = o.tangents.data();
    out.tangent_stride = tangent_stride;
    out.bitangents = bitangents ? o.bitangents.data() : nullptr;
    out.capacity = cap;
    out.remap = o.remap.data();
    out.indices = o.indices.data();
    tspace::Workspace ws;
    if constexpr (kMethod == Method::flat)
        o.report = tspace::detail::flat_frames<kLanes>(in, out);
    else
        o.report = tspace::detail::fast_frames<W, kLanes>(in, out, ws);
    return o;
}

// Each of kWidths against the scalar pass, with and without a bitangent stream, packed and strided tangents.
template <Method kMethod, Weighting W, int... kWidths>
void check_widths_match_scalar(const tspace::MeshInput& in, const std::string& label) {
    CAPTURE(label);
    for (const bool bitangents : {false, true})
        for (const std::size_t stride : {std::size_t(16), std::size_t(20)}) {
            CAPTURE(bitangents);
            CAPTURE(stride);
            const Output ref = run_fast<W, 1, kMethod>(in, bitangents, stride);
            for (const Output& vec : {run_fast<W, kWidths, kMethod>(in, bitangents, stride)...}) {
                test::check_same_report(vec.report, ref.report);
                CHECK(test::same_bytes(vec.tangents, ref.tangents));
                CHECK(test::same_bytes(vec.bitangents, ref.bitangents));
                CHECK(vec.remap == ref.remap);
                CHECK(vec.indices == ref.indices);
            }
        }
}

// fast with both weightings the blocks serve, and flat.
void check_both_weightings(const tspace::MeshInput& in, const std::string& label) {
    check_widths_match_scalar<Method::fast, Weighting::area, 4, 8, 16>(in, label + " area");
    check_widths_match_scalar<Method::fast, Weighting::none, 4, 8, 16>(in, label + " none");
    check_widths_match_scalar<Method::flat, Weighting::automatic, 4, 8, 16>(in, label + " flat");
}

// Random soup: shared positions and UVs (degenerate triangles), random normals (both handedness groups
// everywhere), a random power-of-two scale from 2^-100 to 2^100, and NaN or Inf in some.
test::Mesh random_mesh(std::uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> U(-1, 1);
    test::Mesh m;
    const int nv = 3 + int(rng() % 200);
    const float scale = std::ldexp(1.0f, int(rng() % 200) - 100);
    for (int i = 0; i < nv; ++i) {
        glm::vec3 p(U(rng), U(rng), U(rng));
        if (rng() % 7 == 0 && i) p = m.positions[rng() % std::uint32_t(i)];
        m.positions.push_back(p * scale);
        glm::vec2 uv(U(rng), U(rng));
        if (rng() % 9 == 0 && i) uv = m.uvs[rng() % std::uint32_t(i)];
        m.uvs.push_back(uv);
        m.normals.push_back(rng() % 13 == 0 ? glm::vec3(0) : glm::vec3(U(rng), U(rng), U(rng)));
    }
    if (seed % 5 == 0) m.positions[rng() % std::uint32_t(nv)].y = NAN;
    if (seed % 7 == 0) m.uvs[rng() % std::uint32_t(nv)].x = INFINITY;
    const int nt = 1 + int(rng() % 300);
    for (int i = 0; i < 3 * nt; ++i) m.indices.push_back(std::uint32_t(rng() % std::uint32_t(nv)));
    return m;
}

}  // namespace

TEST_CASE("fast's and flat's vector blocks give the scalar passes' bits") {
#if defined(__x86_64__) || defined(_M_X64)
    REQUIRE(TSPACE_HAVE_SSE2 == 1);  // the comparison below is between two different code paths here
#endif
    SUBCASE("smooth meshes: every block on the vector path") {
        for (const auto& [name, m] : {std::pair<std::string, test::Mesh>{"torus", test::torus(40, 30)},
                                      {"jittered torus", test::torus(41, 29, 0.3)},
                                      {"sphere", test::sphere(33, 17, 0.1)},
                                      {"lab quad", test::lab_quad()}})
            check_both_weightings(m.view(), name);
    }
    SUBCASE("scales the float path cannot take: 2^120 and 2^-120") {
        for (const int e : {120, -120}) {
            test::Mesh m = test::torus(20, 10, 0.2);
            for (glm::vec3& p : m.positions) p *= std::ldexp(1.0f, e);
            check_both_weightings(m.view(), "scaled 2^" + std::to_string(e));
        }
    }
    SUBCASE("a direction only float overflows: the lane must leave for the double solve") {
        // UVs (0, 0), (1e-19, 0), (0, 1e19) on positions (-0.99, 0, 0), (0.99, 0, 0), (0, 0.99, 0) (the
        // prescale is 1): det = 1 and every UV and area test passes in float, but dP/du = E1 * 1e19 has
        // |.|^2 = 3.9e38 > FLT_MAX. Twenty such triangles among good ones, so that 16-, 8- and 4-wide
        // blocks each meet some. With the V sign flipped these are the only mirrored triangles: the first
        // w = -1 corner then comes from the scalar triangle inside a block, which must make fast's minus sums.
        for (const float v_sign : {1.0f, -1.0f}) {
            test::Mesh m = test::torus(8, 6, 0.1);
            for (glm::vec3& p : m.positions) p *= 0.25f;
            for (int k = 0; k < 20; ++k) {
                const std::uint32_t base = std::uint32_t(m.positions.size());
                m.positions.insert(m.positions.end(), {{-0.99f, 0.0f, 0.0f}, {0.99f, 0.0f, 0.0f}, {0.0f, 0.99f, 0.0f}});
                m.normals.insert(m.normals.end(), 3, {0.0f, 0.0f, 1.0f});
                m.uvs.insert(m.uvs.end(), {{0.0f, 0.0f}, {1e-19f, 0.0f}, {0.0f, v_sign * 1e19f}});
                const std::size_t at = 3 * std::size_t(5 * k % 48);  // spread between the torus triangles
                m.indices.insert(m.indices.begin() + std::ptrdiff_t(at), {base, base + 1, base + 2});
            }
            const Output scalar = run_fast<Weighting::area, 1>(m.view(), false, 16);
            CHECK(scalar.report.mirrored == (v_sign < 0.0f ? 20u : 0u));
            CHECK(scalar.report.non_finite_triangles == 0);
            check_both_weightings(m.view(), v_sign < 0.0f ? "direction overflow, mirrored" : "direction overflow");
        }
    }
    SUBCASE("mirrored halves: split vertices, w = -1 groups in the vertex blocks") {
        const test::Mesh m = test::mirrored_where_x_negative(test::torus(24, 12));
        check_both_weightings(m.view(), "mirrored torus");
    }
    SUBCASE("one corner's normal against its face: each corner position's group on its own") {
        // Every triangle has its own three vertices, so flipping corner c's normal in every fifth triangle
        // makes w = -1 corners at position c only (no triangle is mirrored): the blocks must send those to
        // the minus sums whichever of the three corner positions alone has them.
        const test::Mesh torus = test::torus(12, 8, 0.1);
        for (std::size_t c = 0; c < 3; ++c) {
            test::Mesh m;
            for (std::size_t i = 0; i < torus.indices.size(); ++i) {
                const std::uint32_t v = torus.indices[i];
                const bool flip = i % 3 == c && i / 3 % 5 == 1;
                m.positions.push_back(torus.positions[v]);
                m.normals.push_back(flip ? -torus.normals[v] : torus.normals[v]);
                m.uvs.push_back(torus.uvs[v]);
                m.indices.push_back(std::uint32_t(i));
            }
            const Output scalar = run_fast<Weighting::area, 1>(m.view(), false, 16);
            CHECK(scalar.report.mirrored == 0);
            std::size_t minus = 0;
            for (std::size_t k = 0; k < scalar.report.vertex_count; ++k) minus += scalar.tangents[4 * k + 3] < 0.0f;
            CHECK(minus == (torus.indices.size() / 3 + 3) / 5);  // one w = -1 vertex per flipped corner
            check_both_weightings(m.view(), "corner " + std::to_string(c) + " against its face");
        }
    }
    SUBCASE("hard cases and 300 random soups, 32- and 16-bit indices") {
        for (const auto& [name, m] : test::hard_cases()) check_both_weightings(m.view(), name);
        for (std::uint32_t seed = 0; seed < 300; ++seed) {
            const test::Mesh m = random_mesh(seed);
            tspace::MeshInput in = m.view();
            std::vector<std::uint16_t> i16(m.indices.begin(), m.indices.end());
            if (seed % 3 == 0) in.indices = {i16.data(), tspace::IndexType::u16, i16.size()};
            check_both_weightings(in, "random " + std::to_string(seed));
        }
    }
    SUBCASE("an index out of range inside a block names the same triangle") {
        test::Mesh m = test::torus(10, 6);
        for (const std::size_t corner : {std::size_t(0), std::size_t(13), std::size_t(3 * 41 + 2), m.indices.size() - 1}) {
            test::Mesh bad = m;
            bad.indices[corner] = std::uint32_t(bad.positions.size());
            for (const Output& vec : {run_fast<Weighting::area, 8>(bad.view(), false, 16), run_fast<Weighting::area, 16>(bad.view(), false, 16)}) {
                CHECK(vec.report.status == tspace::Status::index_out_of_range);
                CHECK(vec.report.bad_triangle == corner / 3);
                test::check_same_report(vec.report, run_fast<Weighting::area, 1>(bad.view(), false, 16).report);
            }
        }
    }
    SUBCASE("unindexed corners") {
        const test::Mesh m = test::unindexed(test::torus(20, 9, 0.2));
        tspace::MeshInput in = m.view();
        REQUIRE(!in.indexed());
        check_both_weightings(in, "unindexed");
    }
#if defined(__linux__)
    SUBCASE("vertices 2^27 bytes apart: byte offsets past 32 bits") {
        // fast's 16-wide blocks address by 32-bit byte offsets; with this stride an index above 31 is past
        // 2^32 bytes, so the blocks holding one must go as two 8-wide blocks (a wrapped offset would read
        // another vertex). 45 vertices in a 6 GB reservation of which only their pages are touched.
        const test::Mesh m = test::torus(8, 4, 0.1);
        REQUIRE(m.positions.size() > 32);
        const std::size_t step = std::size_t(1) << 27, bytes = step * m.positions.size();
        void* const mem = mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE, -1, 0);
        REQUIRE(mem != MAP_FAILED);
        char* const base = static_cast<char*>(mem);
        for (std::size_t v = 0; v < m.positions.size(); ++v) {
            std::memcpy(base + v * step, &m.positions[v], 12);
            std::memcpy(base + v * step + 12, &m.normals[v], 12);
            std::memcpy(base + v * step + 24, &m.uvs[v], 8);
        }
        tspace::MeshInput in = m.view();
        in.positions = {base, step};
        in.normals = {base + 12, step};
        in.uvs = {base + 24, step};
        check_both_weightings(in, "2^27-byte stride");
        // And the same frames as the packed mesh.
        const Output wide = run_fast<Weighting::area, 16>(in, false, 16), packed = run_fast<Weighting::area, 1>(m.view(), false, 16);
        CHECK(test::same_bytes(wide.tangents, packed.tangents));
        munmap(mem, bytes);
    }
#endif
    SUBCASE("interleaved streams, the last vertex at the very end of its buffer") {
        // 32-byte vertices with the position last: a 16-byte read of the last position would leave the
        // buffer (ASan fails the suite if it does).
        const test::Mesh m = test::torus(16, 8, 0.2);
        struct Vertex { glm::vec2 uv; glm::vec3 n; glm::vec3 p; };
        std::vector<Vertex> inter;
        for (std::size_t v = 0; v < m.positions.size(); ++v) inter.push_back({m.uvs[v], m.normals[v], m.positions[v]});
        tspace::MeshInput in = m.view();
        in.positions = {&inter[0].p, sizeof(Vertex)};
        in.normals = {&inter[0].n, sizeof(Vertex)};
        in.uvs = {&inter[0].uv, sizeof(Vertex)};
        check_both_weightings(in, "interleaved");
        // And packed separate arrays copied to exact-size heap blocks.
        std::vector<glm::vec3> p(m.positions), n(m.normals);
        p.shrink_to_fit();
        n.shrink_to_fit();
        in = m.view();
        in.positions = {p.data(), 12};
        in.normals = {n.data(), 12};
        check_both_weightings(in, "packed");
        // The default fast output equals the vector one.
        const test::Result r = test::run(m, {Method::fast});
        const Output vec = run_fast<Weighting::area, 8>(m.view(), false, 16);
        REQUIRE(r.tangents.size() * 4 <= vec.tangents.size());
        CHECK(std::memcmp(r.tangents.data(), vec.tangents.data(), r.tangents.size() * 16) == 0);
    }
}
#endif
