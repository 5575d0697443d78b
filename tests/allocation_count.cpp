// Workspace's promise (accumulate.hpp): a call that reuses a Workspace allocates nothing on one thread, so an
// engine importing mesh after mesh touches no fresh heap. Global operator new is replaced in this executable
// (heap_counting.hpp) to count the heap allocations made inside each call (and the peak of the live heap bytes,
// for the scratch bounds), so it is its own executable (and not in the sanitizer build).
#include "hard_cases.hpp"
#include "heap_counting.hpp"
#include "support.hpp"

#include <cstring>

using test::heap::allocations_in;
using test::heap::peak_bytes_in;
using tspace::IndexType;
using tspace::Method;
using tspace::UnusedVertices;
using tspace::Weighting;

namespace {

// The jittered torus with a mirrored half: w = -1 corners, split vertices, MikkTSpace groups that are no
// one-group shortcut (make_group's path).
test::Mesh mirrored_torus(int su, int sv) { return test::mirrored_where_x_negative(test::torus(su, sv, 0.1)); }

// Outputs made before the counted call (capacity for every method), filled by it.
struct Outputs {
    std::vector<glm::vec4> tangents;
    std::vector<glm::vec3> bitangents;
    std::vector<std::uint32_t> remap, indices;
    tspace::TangentOutput out;
    Outputs(const tspace::MeshInput& in, bool with_bitangents)
        : tangents(tspace::output_capacity(Method::mikktspace, in) + tspace::output_capacity(Method::flat, in)),
          bitangents(with_bitangents ? tangents.size() : 0), remap(tangents.size()), indices(in.corner_count()) {
        out.tangents = &tangents[0].x;
        out.bitangents = with_bitangents ? &bitangents[0].x : nullptr;
        out.capacity = tangents.size();
        out.remap = remap.data();
        out.indices = indices.data();
    }
};

using Case = test::MeshAs;

std::vector<Case> cases() {
    std::vector<Case> list;
    list.emplace_back("torus 40 x 24", test::torus(40, 24, 0.2));
    list.emplace_back("mirrored torus", mirrored_torus(40, 24));
    list.emplace_back("mirrored torus, 16-bit indices", mirrored_torus(30, 16), IndexType::u16);
    list.emplace_back("mirrored torus, unindexed", mirrored_torus(20, 12), IndexType::none);
    list.emplace_back("sphere", test::sphere(33, 17, 0.1));
    for (auto& [name, m] : test::hard_cases()) list.emplace_back(name, m);
    return list;
}

const std::vector<tspace::Options>& kMethods = test::every_method_and_weighting();

}  // namespace

TEST_CASE("a reused Workspace: the second identical call allocates nothing, every method, index type and output") {
    std::vector<Case> list = cases();
    std::size_t calls = 0, splits = 0;
    for (Case& item : list) {
        const tspace::MeshInput in = item.view();
        for (tspace::Options opt : kMethods)
            for (const UnusedVertices unused : {UnusedVertices::frame_from_normal, UnusedVertices::untouched})
                for (const bool bitangents : {false, true}) {
                    CAPTURE(item.label);
                    CAPTURE(tspace::method_name(opt.method));
                    CAPTURE(int(opt.weighting));
                    CAPTURE(int(unused));
                    CAPTURE(bitangents);
                    opt.unused_vertices = unused;
                    tspace::Workspace ws;
                    Outputs first(in, bitangents), second(in, bitangents);
                    const tspace::Report a = tspace::generate_tangents(in, first.out, opt, &ws);
                    REQUIRE(a.ok());
                    tspace::Report b;
                    CHECK(allocations_in([&] { b = tspace::generate_tangents(in, second.out, opt, &ws); }) == 0);
                    // ... and the same result (test_workspace.cpp holds reuse to fresh workspaces' bits at length).
                    test::check_same_report(a, b);
                    CHECK(test::same_bytes(first.tangents, second.tangents));
                    ++calls;
                    splits += a.split_vertices;
                }
    }
    CHECK(calls == list.size() * kMethods.size() * 4);
    CHECK(splits > 0);
}

TEST_CASE("a reused Workspace: a smaller mesh after a larger one allocates nothing") {
    for (const tspace::Options& opt : kMethods) {
        CAPTURE(tspace::method_name(opt.method));
        CAPTURE(int(opt.weighting));
        const test::Mesh large = mirrored_torus(60, 30), small = mirrored_torus(40, 20);
        tspace::Workspace ws;
        Outputs large_out(large.view(), false), small_out(small.view(), false);
        REQUIRE(tspace::generate_tangents(large.view(), large_out.out, opt, &ws).ok());
        tspace::Report r;
        CHECK(allocations_in([&] { r = tspace::generate_tangents(small.view(), small_out.out, opt, &ws); }) == 0);
        CHECK(r.ok());
        CHECK(r.triangle_count == small.indices.size() / 3);
    }
}

TEST_CASE("a reused Workspace: MikkTSpace corners of quads and triangles allocate nothing on the second call") {
    // A 6 x 4 grid of quads with its right half's UVs mirrored (two handedness groups along the middle), one
    // quad folded to a triangle's worth of area (a degenerate half), and a triangle face among the quads.
    test::Mesh m = test::plane_grid(6, 4);
    for (std::size_t v = 0; v < m.uvs.size(); ++v)
        if (m.positions[v].x > 3.0f) m.uvs[v].x = 1.0f - m.uvs[v].x;
    std::vector<std::uint32_t> corners;
    std::vector<std::uint8_t> sizes;
    for (std::size_t t = 0; t + 1 < m.indices.size() / 3; t += 2) {  // plane_grid's cells: (a b c) (a c d)
        const std::uint32_t* q = &m.indices[3 * t];
        corners.insert(corners.end(), {q[0], q[1], q[2], q[5]});
        sizes.push_back(4);
    }
    corners[4 * 5 + 3] = corners[4 * 5 + 2];  // cell 5: its fourth corner on its third, one degenerate half
    corners.insert(corners.end(), {0, 1, 8});
    sizes.push_back(3);
    m.indices = corners;
    const tspace::MeshInput in = m.view();
    const tspace::FaceSizes faces{sizes.data(), sizes.size()};
    tspace::Workspace ws;
    std::vector<glm::vec4> first(in.corner_count()), second(in.corner_count());
    const tspace::Report a = tspace::generate_mikktspace_corners(in, first.data(), faces, &ws);
    REQUIRE(a.ok());
    tspace::Report b;
    CHECK(allocations_in([&] { b = tspace::generate_mikktspace_corners(in, second.data(), faces, &ws); }) == 0);
    test::check_same_report(a, b);
    CHECK(test::same_bytes(first, second));
    CHECK(a.position_degenerate == 1);
    // A triangle mesh after the quads finds none of their layout left in the workspace.
    const test::Mesh torus = test::torus(20, 10);
    std::vector<glm::vec4> fresh(torus.indices.size()), plain(torus.indices.size());
    REQUIRE(tspace::generate_mikktspace_corners(torus.view(), fresh.data(), {}, nullptr).ok());
    CHECK(tspace::generate_mikktspace_corners(torus.view(), plain.data(), {}, &ws).ok());
    CHECK(test::same_bytes(plain, fresh));
}

TEST_CASE("a reused Workspace: MikkTSpace on an indexed mesh with NaN vertices allocates nothing on the second call") {
    // Each corner of a NaN vertex is a vertex of its own to the reference, so such a call numbers vertices per
    // corner (nan_corner_ids), in the workspace. The frames equal the unindexed mesh's, where every corner is its
    // own vertex already (2 of the 10,800 corners differed before session 36). 16-bit indices too, after the
    // 32-bit call (the same storage).
    const test::Mesh m = test::torus_with_nan_vertices();
    const std::vector<std::uint16_t> idx16(m.indices.begin(), m.indices.end());
    tspace::MeshInput in16 = m.view();
    in16.indices = {idx16.data(), IndexType::u16, idx16.size()};
    const test::Mesh flat = test::unindexed(m);
    std::vector<glm::vec4> reference(flat.positions.size());
    REQUIRE(tspace::generate_mikktspace_corners(flat.view(), reference.data()).ok());
    tspace::Workspace ws;
    for (const tspace::MeshInput& in : {m.view(), in16}) {
        std::vector<glm::vec4> first(in.corner_count()), second(in.corner_count());
        const tspace::Report a = tspace::generate_mikktspace_corners(in, first.data(), {}, &ws);
        REQUIRE(a.ok());
        tspace::Report b;
        CHECK(allocations_in([&] { b = tspace::generate_mikktspace_corners(in, second.data(), {}, &ws); }) == 0);
        test::check_same_report(a, b);
        CHECK(test::same_bytes(first, second));
        CHECK(test::same_bytes(first, reference));
    }
}

TEST_CASE("a reused Workspace: MikkTSpace on two threads allocates only its helper threads' state") {
    // Large enough for every parallel step (the weld's hashing above 65,536 vertices, the triangle pass above
    // two shares of kMikkTrianglesPerThread, the vertex pass where no triangle groups with anything), and mirrored, so
    // make_group runs in both workers. Each helper std::thread allocates its own state (one operator new in
    // libstdc++); the call starts three helpers, one for the weld and one for each pass, and the per-worker
    // tallies, counts and the helper list itself are the workspace's.
    const test::Mesh m = mirrored_torus(300, 250);
    REQUIRE(m.positions.size() >= 65536);
    REQUIRE(m.indices.size() / 3 >= 2 * tspace::kMikkTrianglesPerThread);
    const tspace::MeshInput in = m.view();
    std::vector<glm::vec4> serial(in.corner_count()), first(in.corner_count()), second(in.corner_count());
    REQUIRE(tspace::generate_mikktspace_corners(in, serial.data(), {}, nullptr, 1).ok());
    tspace::Workspace ws;
    const tspace::Report a = tspace::generate_mikktspace_corners(in, first.data(), {}, &ws, 2);
    REQUIRE(a.ok());
    tspace::Report b;
    CHECK(allocations_in([&] { b = tspace::generate_mikktspace_corners(in, second.data(), {}, &ws, 2); }) == 3);
    test::check_same_report(a, b);
    CHECK(test::same_bytes(first, second));
    CHECK(test::same_bytes(first, serial));
}

TEST_CASE("a reused Workspace: weld_corner_frames allocates nothing on the second call") {
    // An engine's own per-corner frames welded mesh by mesh: the mirrored torus splits vertices along its seam.
    // Without the workspace the same call allocates the weld's tables each time (29 allocations here).
    const test::Mesh m = mirrored_torus(40, 24);
    const tspace::MeshInput in = m.view();
    std::vector<glm::vec4> corners(in.corner_count());
    REQUIRE(tspace::generate_mikktspace_corners(in, corners.data()).ok());
    Outputs fresh(in, false), first(in, false), second(in, false);
    const tspace::Report expected = tspace::weld_corner_frames(in, corners.data(), fresh.out, {});
    REQUIRE(expected.ok());
    CHECK(expected.split_vertices > 0);
    tspace::Workspace ws;
    test::check_same_report(tspace::weld_corner_frames(in, corners.data(), first.out, {}, &ws), expected);
    tspace::Report b;
    CHECK(allocations_in([&] { b = tspace::weld_corner_frames(in, corners.data(), second.out, {}, &ws); }) == 0);
    test::check_same_report(b, expected);
    CHECK(test::same_bytes(second.tangents, fresh.tangents));
    CHECK(test::same_bytes(second.remap, fresh.remap));
    CHECK(test::same_bytes(second.indices, fresh.indices));
}

TEST_CASE("MikkTSpace's scratch on an indexed mesh with NaN vertices is no more than where its weld merges vertices") {
    // Issue 3's bound is 48 bytes a triangle. The 200 x 100 torus (40,000 triangles, jittered) with NaN vertices
    // needs the per-corner vertex numbers that a mesh with a merged duplicate vertex needs (37.4 bytes a triangle
    // on the 1M torus, the benchmark's scratch_B_per_tri_welding), and no more: session 36's copy of the streams
    // and indices took 72 (84 with a merged vertex too).
    test::Mesh nan_mesh = test::torus(200, 100, 0.3);
    const test::Mesh welding = test::with_first_corner_duplicated(nan_mesh);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (std::size_t v = 50; v < nan_mesh.positions.size(); v += 997) nan_mesh.normals[v].x = nan;
    nan_mesh.positions[3000].y = nan;
    nan_mesh.uvs[9000].x = nan;
    const std::size_t nt = nan_mesh.indices.size() / 3;
    std::vector<glm::vec4> corners(3 * nt);
    auto scratch = [&](const test::Mesh& m) {
        tspace::Report r;
        const std::size_t bytes = peak_bytes_in([&] {
            tspace::Workspace fresh;
            r = tspace::generate_mikktspace_corners(m.view(), corners.data(), {}, &fresh);
        });
        REQUIRE(r.ok());
        return bytes;
    };
    const std::size_t merged = scratch(welding), with_nan = scratch(nan_mesh);
    CAPTURE(merged);
    CAPTURE(with_nan);
    CHECK(with_nan <= merged);
    CHECK(with_nan <= 48 * nt);
}
