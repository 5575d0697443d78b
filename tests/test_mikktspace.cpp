// MikkTSpace mode: identical to the reference on the shipped reference tangents, on the generated hard cases
// (oracle fixtures), on hundreds of seeded random meshes run live through the npm oracle, for quads, and
// through the vertex API (welded output).
#include "hard_cases.hpp"
#include "support.hpp"
#include "temp_dir.hpp"

#include <tspace/obj.hpp>

#include <algorithm>
#include <array>
#include <cstring>
#include <iterator>
#include <map>
#include <cstdlib>
#include <limits>
#include <random>
#include <thread>
#include <tuple>

namespace {

struct Diff {
    double max_abs = 0;
    std::size_t sign_mismatches = 0, not_bit_identical = 0;
};

Diff compare(const std::vector<glm::vec4>& ours, const std::vector<glm::vec4>& ref) {
    REQUIRE(ours.size() == ref.size());
    Diff d;
    for (std::size_t c = 0; c < ours.size(); ++c) {
        for (int k = 0; k < 3; ++k) d.max_abs = std::max(d.max_abs, double(std::abs(ours[c][k] - ref[c][k])));
        d.sign_mismatches += ours[c].w != ref[c].w;
        d.not_bit_identical += std::memcmp(&ours[c], &ref[c], sizeof(glm::vec4)) != 0;
    }
    return d;
}

std::vector<glm::vec4> mikk_corners(const tspace::MeshInput& in, tspace::FaceSizes faces = {}) {
    std::vector<glm::vec4> out(in.corner_count(), glm::vec4(-7.0f));
    const tspace::Report r = tspace::generate_mikktspace_corners(in, out.data(), faces);
    REQUIRE(r.ok());
    return out;
}

void check_fixture(const std::string& obj_path, const std::string& ref_path) {
    CAPTURE(obj_path);
    const tspace::ObjResult obj = tspace::load_obj(obj_path);
    REQUIRE(obj.ok);
    const Diff d = compare(mikk_corners(obj.mesh.view()), test::read_corner_tangents(ref_path));
    CHECK(d.not_bit_identical == 0);
    CHECK(d.sign_mismatches == 0);
    CHECK(d.max_abs == 0.0);
}

// Seeded random mesh: a small pool of vertices on a coarse lattice (so positions, UVs and normals repeat),
// random triangles over it, some repeating a vertex (degenerate), some duplicated or flipped.
test::Mesh random_mesh(std::uint32_t seed) {
    std::mt19937 rng(seed);
    auto pick = [&](int n) { return int(rng() % std::uint32_t(n)); };
    const int pool = 4 + pick(40);
    std::vector<glm::vec3> P, N;
    std::vector<glm::vec2> U;
    for (int i = 0; i < pool; ++i) {
        P.push_back(glm::vec3(float(pick(5)), float(pick(5)), float(pick(3))) * (pick(4) == 0 ? 0.37f : 1.0f));
        const glm::vec3 dirs[] = {{0, 0, 1}, {0, 1, 0}, {1, 0, 0}, glm::normalize(glm::vec3(1, 1, 1)), {0, 0, -1}, {0, 0, 0}};
        N.push_back(dirs[pick(10) < 7 ? 0 : pick(6)]);
        U.push_back(glm::vec2(float(pick(6)) / 5.0f, float(pick(6)) / 5.0f));
    }
    test::Mesh m;
    const int tris = 1 + pick(60);
    for (int t = 0; t < tris; ++t) {
        int a = pick(pool), b = pick(pool), c = pick(pool);
        if (pick(8) == 0) b = a;                                   // degenerate by index
        for (int v : {a, b, c}) {
            m.positions.push_back(P[std::size_t(v)]);
            m.normals.push_back(N[std::size_t(v)]);
            m.uvs.push_back(pick(12) == 0 ? glm::vec2(0.5f) : U[std::size_t(v)]);
        }
        if (pick(10) == 0) {                                       // duplicated or flipped copy
            const std::size_t s = m.positions.size() - 3;
            const bool flip = pick(2);
            for (int k : {0, flip ? 2 : 1, flip ? 1 : 2}) {
                m.positions.push_back(m.positions[s + std::size_t(k)]);
                m.normals.push_back(m.normals[s + std::size_t(k)]);
                m.uvs.push_back(m.uvs[s + std::size_t(k)]);
            }
        }
    }
    return m;
}

// Seeded soup of continuous values: a pool of vertices at a random power-of-two scale (2^-20 .. 2^19), unit
// normals mostly (some not unit, some zero), UVs continuous with some on a coarse grid, random triangles over
// the pool, some repeating a vertex. Unlike random_mesh's lattice, no two derivatives are alike.
test::Mesh continuous_soup(std::uint32_t seed) {
    std::mt19937 rng(seed);
    auto pick = [&](int n) { return int(rng() % std::uint32_t(n)); };
    auto signed_unit = [&] { return float(rng() >> 8) * 0x1p-23f - 1.0f; };  // [-1, 1), 24 bits (portable)
    const float scale = std::ldexp(1.0f, pick(40) - 20);
    const int pool = 3 + pick(100);
    std::vector<glm::vec3> P, N;
    std::vector<glm::vec2> U;
    for (int i = 0; i < pool; ++i) {
        P.push_back(glm::vec3(signed_unit(), signed_unit(), signed_unit()) * scale);
        glm::vec3 n(signed_unit(), signed_unit(), signed_unit());
        const int kind = pick(20);
        N.push_back(kind == 0 ? glm::vec3(0.0f) : kind < 15 && n != glm::vec3(0.0f) ? glm::normalize(n) : n);
        U.push_back(pick(6) == 0 ? glm::vec2(float(pick(3)) * 0.5f, float(pick(3)) * 0.5f) : glm::vec2(signed_unit(), signed_unit()));
    }
    test::Mesh m;
    const int tris = 1 + pick(150);
    for (int t = 0; t < tris; ++t) {
        int a = pick(pool), b = pick(pool), c = pick(pool);
        if (pick(16) == 0) b = a;  // degenerate by index
        for (int v : {a, b, c}) {
            m.positions.push_back(P[std::size_t(v)]);
            m.normals.push_back(N[std::size_t(v)]);
            m.uvs.push_back(U[std::size_t(v)]);
        }
    }
    return m;
}

// True when every corner where ours and ref differ sits on one welded vertex X or on a vertex sharing a
// triangle edge with X (welded as the reference welds: equal position, normal and UV).
bool differences_around_one_vertex(const test::Mesh& m, const std::vector<glm::vec4>& ours, const std::vector<glm::vec4>& ref) {
    auto key = [&](std::size_t c) {
        return std::array<float, 8>{m.positions[c].x, m.positions[c].y, m.positions[c].z, m.normals[c].x,
                                    m.normals[c].y, m.normals[c].z, m.uvs[c].x, m.uvs[c].y};
    };
    std::vector<std::array<float, 8>> differing, candidates;
    for (std::size_t c = 0; c < ours.size(); ++c)
        if (std::memcmp(&ours[c], &ref[c], sizeof(glm::vec4)) != 0) differing.push_back(key(c));
    for (std::size_t c = 0; c < ours.size(); ++c) candidates.push_back(key(c));
    for (const auto& x : candidates) {
        bool all = true;
        for (const auto& d : differing) {
            bool near = d == x;
            for (std::size_t t = 0; t < ours.size() && !near; t += 3)
                for (int a = 0; a < 3 && !near; ++a)
                    for (int b = 0; b < 3 && !near; ++b)
                        near = a != b && key(t + std::size_t(a)) == x && key(t + std::size_t(b)) == d;
            if (!near) { all = false; break; }
        }
        if (all) return true;
    }
    return false;
}

// The npm oracle's frames for each mesh, its corners as they come (unindexed: three per triangle), from one
// node run (tools/oracle/mikk_batch.mjs; node and its node_modules come from tools/setup.sh). ok = false
// where the WebAssembly build trapped (its tangents are then zeros).
struct OracleFrames {
    bool ok = false;
    std::vector<glm::vec4> tangents;
};

std::vector<OracleFrames> run_oracle(const std::vector<test::Mesh>& meshes) {
    test::TempDir dir;
    std::string blob;
    auto put = [&blob](const void* p, std::size_t n) { blob.append(static_cast<const char*>(p), n); };
    for (const test::Mesh& m : meshes) {
        REQUIRE(m.indices.empty());
        const std::uint32_t n = std::uint32_t(m.positions.size());
        put(&n, 4);
        put(m.positions.data(), 12 * n);
        put(m.normals.data(), 12 * n);
        put(m.uvs.data(), 8 * n);
    }
    const std::string in = dir.file("meshes.bin", blob), out = dir / "tangents.bin";
    const std::string cmd = "node '" TSPACE_SOURCE_DIR "/tools/oracle/mikk_batch.mjs' '" + in + "' '" + out + "'";
    REQUIRE(std::system(cmd.c_str()) == 0);
    std::ifstream f(out, std::ios::binary);
    std::vector<OracleFrames> frames(meshes.size());
    for (std::size_t i = 0; i < meshes.size(); ++i) {
        std::uint32_t status = 0;
        f.read(reinterpret_cast<char*>(&status), 4);
        frames[i].ok = status != 0;
        frames[i].tangents.resize(meshes[i].positions.size());
        f.read(reinterpret_cast<char*>(frames[i].tangents.data()), std::streamsize(frames[i].tangents.size() * sizeof(glm::vec4)));
        REQUIRE(f.good());
    }
    REQUIRE(f.peek() == std::char_traits<char>::eof());  // one answer per mesh, nothing more
    return frames;
}

}  // namespace

TEST_CASE("mikktspace: bit-identical to the shipped reference tangents") {
    check_fixture(TSPACE_SOURCE_DIR "/data/spot.obj", TSPACE_SOURCE_DIR "/data/spot.mikk.txt");
    for (const char* name : {"bob", "NormalTangentTest", "torus_32x16_jitter", "sphere_32x16_jitter"})
        check_fixture(std::string(TSPACE_TEST_DATA) + "/" + name + ".obj", std::string(TSPACE_TEST_DATA) + "/" + name + ".mikk.txt");
}

TEST_CASE("mikktspace: bit-identical on every generated hard case (oracle fixtures)") {
    for (const auto& [name, mesh] : test::hard_cases()) {
        check_fixture(std::string(TSPACE_TEST_DATA) + "/" + name + ".obj", std::string(TSPACE_TEST_DATA) + "/" + name + ".mikk.txt");
        // The generated mesh itself (indexed as built, not as the OBJ loader welds it) gives the same: the
        // reference never trusts the index list, and neither does tspace.
        const Diff d = compare(mikk_corners(mesh.view()), test::read_corner_tangents(std::string(TSPACE_TEST_DATA) + "/" + name + ".mikk.txt"));
        CHECK(d.not_bit_identical == 0);
    }
}

TEST_CASE("mikktspace: the oracle stays live - 300 seeded random meshes through node, identical") {
    std::vector<test::Mesh> meshes;
    for (std::uint32_t seed = 1; seed <= 300; ++seed) meshes.push_back(random_mesh(seed));
    const std::vector<OracleFrames> refs = run_oracle(meshes);
    std::size_t total = 0, not_identical = 0, sign = 0, oracle_failed = 0, quirk_meshes = 0;
    double worst = 0;
    for (std::size_t i = 0; i < meshes.size(); ++i) {
        const std::vector<glm::vec4>& ref = refs[i].tangents;
        const std::vector<glm::vec4> ours = mikk_corners(meshes[i].view());
        if (!refs[i].ok) {
            // The WebAssembly build traps where every triangle is degenerate; the C reference then leaves
            // every corner at its default frame (1, 0, 0) with sign -1. Check exactly that.
            ++oracle_failed;
            const test::Mesh& m = meshes[i];
            for (std::size_t t = 0; t < m.positions.size(); t += 3)
                CHECK((m.positions[t] == m.positions[t + 1] || m.positions[t] == m.positions[t + 2] || m.positions[t + 1] == m.positions[t + 2]));
            for (const glm::vec4& c : ours) CHECK(c == glm::vec4(1, 0, 0, -1));
            continue;
        }
        const Diff d = compare(ours, ref);
        total += ref.size();
        if (d.not_bit_identical) {
            // The one known divergence (docs/mikktspace.md): the reference's neighbour search sorts every
            // run of its edge list but the last, so edges at its highest-numbered welded vertex X may stay
            // unpaired. Differences must then be confined to X and the vertices sharing an edge with X.
            ++quirk_meshes;
            CAPTURE(i);
            CHECK(differences_around_one_vertex(meshes[i], ours, ref));
            continue;
        }
        not_identical += d.not_bit_identical;
        sign += d.sign_mismatches;
        worst = std::max(worst, d.max_abs);
    }
    CAPTURE(total);
    CAPTURE(worst);
    CAPTURE(quirk_meshes);
    CHECK(oracle_failed < 30);   // the comparison covers at least 90 % of the meshes
    CHECK(quirk_meshes <= 12);   // measured: 7 of these 300
    CHECK(sign == 0);
    CHECK(not_identical == 0);
}

TEST_CASE("mikktspace: the oracle stays live - 150 seeded soups of continuous values, identical but at the reference's last edge run") {
    std::vector<test::Mesh> meshes;
    for (std::uint32_t seed = 1; seed <= 150; ++seed) meshes.push_back(continuous_soup(seed));
    const std::vector<OracleFrames> refs = run_oracle(meshes);
    std::size_t identical = 0, quirk_meshes = 0;
    for (std::size_t i = 0; i < meshes.size(); ++i) {
        CAPTURE(i);
        REQUIRE(refs[i].ok);  // every soup has good triangles: the oracle runs on each
        const std::vector<glm::vec4> ours = mikk_corners(meshes[i].view());
        const Diff d = compare(ours, refs[i].tangents);
        if (d.not_bit_identical == 0) {
            ++identical;
            continue;
        }
        // Soups are far from manifold, so the reference's unsorted last edge run (see the test above) changes
        // more of them than it does random_mesh's: the differences must still sit around one vertex.
        ++quirk_meshes;
        CHECK(differences_around_one_vertex(meshes[i], ours, refs[i].tangents));
    }
    CHECK(identical + quirk_meshes == meshes.size());
    CHECK(quirk_meshes <= 10);  // measured: 10 of these 150
}

TEST_CASE("mikktspace quads: split on the shorter UV diagonal, both halves take the larger half's handedness") {
    // One planar quad, corners 0..3 counter-clockwise; UV diagonal 1-3 shorter than 0-2.
    test::Mesh q;
    q.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    q.normals.assign(4, glm::vec3(0, 0, 1));
    q.uvs = {{0, 0}, {1, 0}, {1.2f, 1.2f}, {0, 1}};
    const std::uint8_t quad[1] = {4};
    const std::vector<glm::vec4> t = mikk_corners(q.view(), {quad, 1});
    // Split 0-1-3 / 1-2-3 (|uv2 - uv0|^2 = 2.88 > |uv3 - uv1|^2 = 2): the half (0,1,3) maps exactly, T = +x.
    CHECK(t[0] == glm::vec4(1, 0, 0, 1));
    for (const glm::vec4& c : t) CHECK(c.w == 1.0f);

    SUBCASE("a badly mapped quad: halves of opposite UV orientation both take the larger half's") {
        test::Mesh b = q;
        b.uvs = {{0, 0}, {1, 0}, {0.2f, 0.1f}, {0, 1}};  // half (1,2,3) is now mirrored and smaller
        const std::vector<glm::vec4> u = mikk_corners(b.view(), {quad, 1});
        for (const glm::vec4& c : u) CHECK(c.w == 1.0f);
    }
}

TEST_CASE("mikktspace quads: spot_quadrangulated matches the oracle on its split triangles, averaged at the diagonal") {
    tspace::ObjLoadOptions o;
    o.triangulate = false;
    const tspace::ObjResult obj = tspace::load_obj(std::string(TSPACE_TEST_DATA) + "/spot_quadrangulated.obj", o);
    REQUIRE(obj.ok);
    REQUIRE(obj.mesh.face_sizes.size() == 2928);
    const std::vector<glm::vec4> quads = mikk_corners(obj.mesh.view(), {obj.mesh.face_sizes.data(), obj.mesh.face_sizes.size()});
    // The oracle's answer for the same quads split as MikkTSpace splits them (tools/make_fixtures.sh wrote
    // spot_quadrangulated_split.obj, 2 triangles per quad, and its reference).
    const std::vector<glm::vec4> tri = test::read_corner_tangents(std::string(TSPACE_TEST_DATA) + "/spot_quadrangulated_split.mikk.txt");
    const tspace::ObjResult split = tspace::load_obj(std::string(TSPACE_TEST_DATA) + "/spot_quadrangulated_split.obj");
    REQUIRE(split.ok);
    REQUIRE(tri.size() == 6 * 2928);
    // The triangle oracle stands for the quad path where the quad rules change nothing: both halves of the
    // quad healthy with one UV orientation (no forcing), and the same for every quad around the corner's
    // position (so the grouping there is the same). The forcing itself is checked by hand above.
    auto uv_area = [&](std::size_t c0) {
        const glm::vec2 a = split.mesh.uvs[split.mesh.indices[c0]], b = split.mesh.uvs[split.mesh.indices[c0 + 1]],
                        c = split.mesh.uvs[split.mesh.indices[c0 + 2]];
        return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
    };
    std::vector<bool> regular(2928);
    for (std::size_t f = 0; f < 2928; ++f) {
        const float a0 = uv_area(6 * f), a1 = uv_area(6 * f + 3);
        regular[f] = a0 != 0 && a1 != 0 && (a0 > 0) == (a1 > 0);
    }
    std::map<std::array<float, 3>, bool> position_regular;
    for (std::size_t f = 0; f < 2928; ++f)
        for (int k = 0; k < 4; ++k) {
            const glm::vec3 p = obj.mesh.positions[obj.mesh.indices[4 * f + std::size_t(k)]];
            auto [it, inserted] = position_regular.emplace(std::array<float, 3>{p.x, p.y, p.z}, true);
            it->second = it->second && regular[f];
        }
    std::size_t checked = 0, sign = 0;
    double worst = 0;
    for (std::size_t f = 0; f < 2928; ++f) {
        for (int k = 0; k < 4; ++k) {
            const glm::vec3 p = obj.mesh.positions[obj.mesh.indices[4 * f + std::size_t(k)]];
            if (!position_regular[{p.x, p.y, p.z}]) continue;
            // Quad corner k appears in one or both split triangles; where both contain it the reference
            // averages their frames (the normalised sum when they differ).
            glm::vec3 sum(0.0f);
            int hits = 0;
            glm::vec4 only(0.0f);
            for (int c = 0; c < 6; ++c)
                if (split.mesh.positions[split.mesh.indices[6 * f + std::size_t(c)]] == p) {
                    only = tri[6 * f + std::size_t(c)];
                    sum += glm::vec3(only);
                    ++hits;
                }
            REQUIRE(hits >= 1);
            const glm::vec4 got = quads[4 * f + std::size_t(k)];
            const glm::vec3 expect = hits == 1 || glm::length(sum) == 0.0f ? glm::vec3(only) : glm::normalize(sum);
            worst = std::max(worst, double(glm::length(glm::vec3(got) - expect)));
            sign += got.w != only.w;
            ++checked;
        }
    }
    CAPTURE(checked);
    CHECK(checked >= 4 * 2928 * 95 / 100);
    CHECK(sign == 0);
    CHECK(worst <= 1e-6);
}

TEST_CASE("mikktspace through the vertex API: welded output reproduces every corner's frame") {
    const tspace::ObjResult obj = tspace::load_obj(TSPACE_SOURCE_DIR "/data/spot.obj");
    REQUIRE(obj.ok);
    const std::vector<glm::vec4> corners = mikk_corners(obj.mesh.view());
    const test::Result r = test::run(obj.mesh.view(), {tspace::Method::mikktspace});
    REQUIRE(r.report.ok());
    for (std::size_t c = 0; c < corners.size(); ++c) {
        REQUIRE(r.tangents[r.indices[c]] == corners[c]);
        REQUIRE(r.remap[r.indices[c]] == obj.mesh.indices[c]);
    }
    // Vertices whose corners disagree (mirror seams) were split; the rest keep their index.
    CHECK(r.report.vertex_count == obj.mesh.positions.size() + r.report.split_vertices);
    CHECK(r.report.split_vertices >= 3);
}

TEST_CASE("mikktspace through the vertex API: the bitangent stream is w cross(N / |N|, T), finite for any normal") {
    // The lab's quad (T = (1, 0, 0), w = +1) with a normal of length 2, a NaN normal, a zero normal and a unit
    // one. The weld wrote w cross(N, T) with N as given: |B| = 2 at vertex 0, NaN at vertex 1.
    test::Mesh m = test::lab_quad();
    REQUIRE(m.normals.size() == 4);
    m.normals = {{0.0f, 0.0f, 2.0f}, {std::nanf(""), 0.0f, 1.0f}, {0.0f, 0.0f, 0.0f}, {0.0f, 0.0f, 1.0f}};
    const test::Result r = test::run(m, {tspace::Method::mikktspace}, true);
    REQUIRE(r.report.ok());
    REQUIRE(r.report.vertex_count == 4);
    for (const std::size_t v : {std::size_t(0), std::size_t(3)}) {
        CHECK(glm::length(glm::vec3(r.tangents[v]) - glm::vec3(1, 0, 0)) <= 1e-6f);
        CHECK(glm::length(r.bitangents[v] - glm::vec3(0, 1, 0)) <= 1e-6f);  // cross((0, 0, 1), (1, 0, 0))
    }
    for (const std::size_t v : {std::size_t(1), std::size_t(2)}) {  // no valid normal
        const glm::vec3 b = r.bitangents[v], t = glm::vec3(r.tangents[v]);
        CHECK(std::isfinite(b.x));
        CHECK(std::isfinite(b.y));
        CHECK(std::isfinite(b.z));
        if (t == glm::vec3(0.0f)) {  // the reference's zero tangent: a zero bitangent
            CHECK(b == glm::vec3(0.0f));
        } else {  // unit, perpendicular to T
            CHECK(std::abs(glm::length(b) - 1.0f) <= 1e-6f);
            CHECK(std::abs(glm::dot(b, t)) <= 1e-6f);
        }
    }
}

TEST_CASE("mikktspace through the vertex API: output_capacity has room for unreferenced vertices") {
    // The lab quad (4 vertices, 6 corners) and 20 vertices no triangle uses: every input vertex keeps its index
    // (an unreferenced one gets a frame from its normal), so 24 output vertices, more than the 6 corners that
    // output_capacity used to allow (found by test_workspace's random soups: capacity_too_small).
    test::Mesh m = test::lab_quad();
    for (int k = 0; k < 20; ++k) {
        m.positions.push_back({float(k), 2.0f, 0.0f});
        m.normals.push_back({0.0f, 0.0f, 1.0f});
        m.uvs.push_back({0.0f, 0.0f});
    }
    const tspace::MeshInput in = m.view();
    CHECK(tspace::output_capacity(tspace::Method::mikktspace, in) == 24 + 6);
    const test::Result r = test::run(in, {tspace::Method::mikktspace});
    REQUIRE(r.report.ok());
    CHECK(r.report.vertex_count == 24);
    CHECK(r.report.split_vertices == 0);
    for (std::size_t c = 0; c < m.indices.size(); ++c) CHECK(r.indices[c] == m.indices[c]);
    for (std::size_t v = 0; v < 4; ++v) {  // the lab's T = (1, 0, 0), w = +1
        CHECK(glm::length(glm::vec3(r.tangents[v]) - glm::vec3(1, 0, 0)) <= 1e-6f);
        CHECK(r.tangents[v].w == 1.0f);
    }
    for (std::size_t v = 4; v < 24; ++v) {  // unit, in the normal's plane, each its own input vertex
        CHECK(std::abs(glm::length(glm::vec3(r.tangents[v])) - 1.0f) <= 1e-6f);
        CHECK(std::abs(r.tangents[v].z) <= 1e-6f);
        CHECK(r.remap[v] == v);
    }
    // weld_corner_frames on its own refuses what generate_tangents refuses: overlapping output strides.
    const std::vector<glm::vec4> corners = mikk_corners(in);
    std::vector<float> t(4 * 30, -7.0f);
    std::vector<std::uint32_t> idx(6);
    tspace::TangentOutput out;
    out.tangents = t.data();
    out.tangent_stride = 8;
    out.capacity = 30;
    out.indices = idx.data();
    CHECK(tspace::weld_corner_frames(in, corners.data(), out, {}).status == tspace::Status::invalid_argument);
    CHECK(std::count(t.begin(), t.end(), -7.0f) == 4 * 30);
    out.tangent_stride = 16;
    CHECK(tspace::weld_corner_frames(in, corners.data(), out, {}).vertex_count == 24);
}

namespace {

std::size_t zero_corners(const std::vector<glm::vec4>& corners) {
    return std::size_t(std::count_if(corners.begin(), corners.end(), [](const glm::vec4& t) { return glm::vec3(t) == glm::vec3(0.0f); }));
}

}  // namespace

#if TSPACE_HAVE_AVX2_DISPATCH
// The AVX2 triangle pass's corner angles (acos4d polynomial, rounding guard, library fallback) are the scalar
// path's float(std::acos(double(c))), checked on every float cosine there is.
TEST_CASE("mikktspace weld_corner_frames on its own: an index past the vertices or a missing stream is refused, nothing written") {
    // The public weld is handed a mesh the corner pass never checked: it used to index its per-vertex tables
    // with the bad index (an out-of-bounds write under ASan).
    test::Mesh m = test::lab_quad();
    const std::vector<glm::vec4> corners = mikk_corners(m.view());
    REQUIRE(m.indices.size() == 6);
    m.indices[4] = 1000000;  // triangle 1
    std::vector<float> t(4 * 8, -7.0f);
    std::vector<std::uint32_t> idx(6, 55), remap(8, 77);
    tspace::TangentOutput out;
    out.tangents = t.data();
    out.capacity = 8;
    out.indices = idx.data();
    out.remap = remap.data();
    const tspace::Report bad = tspace::weld_corner_frames(m.view(), corners.data(), out, {});
    CHECK(bad.status == tspace::Status::index_out_of_range);
    CHECK(bad.bad_triangle == 1);
    m.indices[4] = 2;
    tspace::MeshInput no_normals = m.view();
    no_normals.normals = {};
    CHECK(tspace::weld_corner_frames(no_normals, corners.data(), out, {}).status == tspace::Status::invalid_argument);
    CHECK(std::count(t.begin(), t.end(), -7.0f) == 4 * 8);
    CHECK(std::count(idx.begin(), idx.end(), 55u) == 6);
    CHECK(std::count(remap.begin(), remap.end(), 77u) == 8);
    // The mended mesh welds: the lab's T = (1, 0, 0), w = +1 at its four vertices.
    const tspace::Report ok = tspace::weld_corner_frames(m.view(), corners.data(), out, {});
    REQUIRE(ok.ok());
    CHECK(ok.vertex_count == 4);
    for (int v = 0; v < 4; ++v) {
        CHECK(glm::length(glm::vec3(t[4 * v], t[4 * v + 1], t[4 * v + 2]) - glm::vec3(1, 0, 0)) <= 1e-6f);
        CHECK(t[4 * v + 3] == 1.0f);
        CHECK(remap[std::size_t(v)] == std::uint32_t(v));
    }
}

TEST_CASE("mikktspace acos lanes: every float in [-1, 1] gets the C library's float(acos)") {
    using tspace::detail::mikk::store_corner_angle8;
    using tspace::detail::mikk::store_corner_angle16;
    if (!tspace::detail::cpu_has_avx2()) {
        MESSAGE("this CPU has no AVX2: the AVX2 corner angles never run here");
        return;
    }
    // Hand values: acos 1 = 0, acos -1 = pi, acos 0 = pi / 2, acos 1/2 = pi / 3, acos -1/2 = 2 pi / 3 (as
    // floats); NaN stays NaN.
    const std::array<float, 8> in{1.0f, -1.0f, 0.0f, 0.5f, -0.5f, NAN, 0.0f, 0.0f};
    std::array<float, 8> r{};
    store_corner_angle8(in.data(), r.data());
    CHECK(std::array<float, 5>{r[0], r[1], r[2], r[3], r[4]} == std::array<float, 5>{0.0f, 3.14159274f, 1.57079637f, 1.04719758f, 2.09439516f});
    CHECK(std::isnan(r[5]));
    // All 2 x 1,065,353,217 floats from +-0 to +-1 in optimised builds (two threads); every 61st in
    // unoptimised (sanitiser) builds.
#ifdef NDEBUG
    constexpr std::uint32_t step = 1;
#else
    constexpr std::uint32_t step = 61;
#endif
    constexpr std::uint32_t one = 0x3f800000u;  // the bits of 1.0f: bits 0 .. one are the floats 0 .. 1
    std::size_t mismatches[2] = {0, 0}, checked[2] = {0, 0}, wide_mismatches[2] = {0, 0};
    // corner_angle16 (AVX-512) against corner_angle8's checked floats, where the CPU has AVX-512.
    const bool wide = tspace::detail::cpu_has_avx512();
    if (wide) {
        const std::array<float, 16> in16{1.0f, -1.0f, 0.0f, 0.5f, -0.5f, NAN, 0.0f, 0.0f, -0.5f, 0.5f, 0.0f, -1.0f, 1.0f, 0, 0, 0};
        std::array<float, 16> r16{};
        store_corner_angle16(in16.data(), r16.data());
        CHECK(std::array<float, 5>{r16[0], r16[1], r16[2], r16[3], r16[4]} ==
              std::array<float, 5>{0.0f, 3.14159274f, 1.57079637f, 1.04719758f, 2.09439516f});
        CHECK(std::array<float, 5>{r16[12], r16[11], r16[10], r16[9], r16[8]} ==
              std::array<float, 5>{0.0f, 3.14159274f, 1.57079637f, 1.04719758f, 2.09439516f});
        CHECK(std::isnan(r16[5]));
    } else {
        MESSAGE("this CPU has no AVX-512: corner_angle16 never runs here");
    }
    auto run = [&](int half) {
        const std::uint32_t sign = half ? 0x80000000u : 0u;
        for (std::uint64_t b = 0; b <= one; b += 8 * step) {
            float x[8], angle[8];
            for (std::uint32_t l = 0; l < 8; ++l) {
                const std::uint32_t bits = std::uint32_t(std::min<std::uint64_t>(b + l * step, one)) | sign;
                std::memcpy(&x[l], &bits, 4);
            }
            store_corner_angle8(x, angle);
            for (int l = 0; l < 8; ++l) {
                const float expect = float(std::acos(double(x[l])));
                mismatches[half] += std::memcmp(&angle[l], &expect, 4) != 0;
            }
            checked[half] += 8;
            if (wide) {  // the same floats in the 16 lanes, each 8 of them in both halves
                float x16[16], angle16[16];
                std::memcpy(x16, x, sizeof x);
                std::memcpy(x16 + 8, x, sizeof x);
                std::reverse(x16 + 8, x16 + 16);
                store_corner_angle16(x16, angle16);
                std::reverse(angle16 + 8, angle16 + 16);
                wide_mismatches[half] += std::memcmp(angle16, angle, sizeof angle) != 0;
                wide_mismatches[half] += std::memcmp(angle16 + 8, angle, sizeof angle) != 0;
            }
        }
    };
    std::thread other(run, 1);
    run(0);
    other.join();
    CHECK(mismatches[0] == 0);
    CHECK(mismatches[1] == 0);
    CHECK(wide_mismatches[0] == 0);
    CHECK(wide_mismatches[1] == 0);
    CHECK(checked[0] >= (one + 1) / step);
    CHECK(checked[1] == checked[0]);
}
#endif

// The report's counts are taken as frames are written (no pass over the output unless one was non-finite).
TEST_CASE("mikktspace weld: one class per value as floats compare (+0 == -0, NaN equal to nothing), named by its lowest vertex") {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    test::Mesh m;
    auto add = [&](glm::vec3 p, glm::vec3 n, glm::vec2 t) { m.positions.push_back(p); m.normals.push_back(n); m.uvs.push_back(t); };
    const glm::vec3 p(0.0f, 1.0f, 2.0f), n(0.0f, 0.0f, 1.0f);
    const glm::vec2 t(0.0f, 0.5f);
    add(p, n, t);                                                      // 0
    add({-0.0f, 1.0f, 2.0f}, {-0.0f, 0.0f, 1.0f}, {-0.0f, 0.5f});      // 1: zeros of the other sign -> 0
    add(p, {nan, 0.0f, 1.0f}, t);                                      // 2: NaN -> itself
    add(p, {nan, 0.0f, 1.0f}, t);                                      // 3: the same bits, still itself
    add(p, n, {0.0f, std::nextafter(0.5f, 1.0f)});                     // 4: one ulp of v -> itself
    add(p, n, {0.0f, std::nextafter(0.5f, 1.0f)});                     // 5: -> 4
    add(p, n, t);                                                      // 6: -> 0
    add(p, n, {0.0f, 0.5f});                                           // 7: -> 0
    add({0.0f, 1.0f, 2.0f}, n, {0.0f, -0.5f});                         // 8: v negated -> itself
    std::vector<std::uint32_t> weld, table;
    const tspace::detail::mikk::WeldCounts counts = tspace::detail::mikk::weld_vertices(m.view(), weld, table);
    CHECK(counts.merged == 4);        // vertices 1, 5, 6 and 7 joined others
    CHECK(counts.nan_vertices == 2);  // 2 and 3
    CHECK(weld == std::vector<std::uint32_t>{0, 0, 2, 3, 4, 4, 0, 0, 8});
    // Marked for nan_corner_ids (indexed input): the NaN vertices' entries say so, the others are as above.
    constexpr std::uint32_t marked = tspace::detail::mikk::kWeldHasNan;
    const tspace::detail::mikk::WeldCounts marking = tspace::detail::mikk::weld_vertices(m.view(), weld, table, 1, true);
    CHECK(marking.merged == 4);
    CHECK(marking.nan_vertices == 2);
    CHECK(weld == std::vector<std::uint32_t>{0, 0, marked, marked, 4, 4, 0, 0, 8});

    // 4,000 vertices drawn from 40 values (signs of zero flipped at random, one in 20 with a NaN): each vertex's
    // class is the lowest vertex comparing equal, found by brute force.
    std::mt19937 rng(77);
    std::vector<std::array<float, 8>> palette(40);
    for (auto& v : palette)
        for (float& x : v) x = float(int(rng() % 3)) * 0.25f;  // many zeros, shared coordinates
    test::Mesh r;
    for (int i = 0; i < 4000; ++i) {
        std::array<float, 8> v = palette[rng() % palette.size()];
        for (float& x : v)
            if (x == 0.0f && rng() % 2) x = -0.0f;
        if (rng() % 20 == 0) v[rng() % 8] = nan;
        r.positions.push_back({v[0], v[1], v[2]});
        r.normals.push_back({v[3], v[4], v[5]});
        r.uvs.push_back({v[6], v[7]});
    }
    const tspace::detail::mikk::WeldCounts reported = tspace::detail::mikk::weld_vertices(r.view(), weld, table);
    std::size_t wrong = 0, merged = 0, with_nan = 0;
    for (std::size_t v = 0; v < r.positions.size(); ++v) {
        const std::array<float, 8> floats{r.positions[v].x, r.positions[v].y, r.positions[v].z, r.normals[v].x,
                                          r.normals[v].y,   r.normals[v].z,   r.uvs[v].x,       r.uvs[v].y};
        with_nan += std::any_of(floats.begin(), floats.end(), [](float x) { return std::isnan(x); });
        std::size_t lowest = v;
        for (std::size_t u = 0; u < v; ++u)
            if (r.positions[u] == r.positions[v] && r.normals[u] == r.normals[v] && r.uvs[u] == r.uvs[v]) { lowest = u; break; }
        wrong += weld[v] != lowest;
        merged += lowest != v;
    }
    CHECK(wrong == 0);
    CHECK(reported.merged == merged);
    CHECK(reported.nan_vertices == with_nan);
    CHECK(with_nan > 100);  // one in 20 of 4,000
    CHECK(merged > 3000);  // the case exercises merging (4,000 draws of 40 values), not only distinct vertices

    // Two threads hash halves of a mesh with at least 65,536 vertices: the same classes as one thread.
    test::Mesh big;
    for (int i = 0; i < 70000; ++i) {
        const std::size_t v = rng() % r.positions.size();
        big.positions.push_back(r.positions[v]);
        big.normals.push_back(r.normals[v]);
        big.uvs.push_back(i % 3 ? r.uvs[v] : glm::vec2(float(i), 0.5f));  // a third distinct, the rest from 4,000
    }
    std::vector<std::uint32_t> weld_two;
    const std::size_t reported_one = tspace::detail::mikk::weld_vertices(big.view(), weld, table, 1).merged;
    const std::size_t reported_two = tspace::detail::mikk::weld_vertices(big.view(), weld_two, table, 2).merged;
    CHECK(weld_two == weld);
    std::size_t big_merged = 0;
    for (std::size_t v = 0; v < weld.size(); ++v) big_merged += weld[v] != v;
    CHECK(big_merged > 40000);
    CHECK(reported_one == big_merged);
    CHECK(reported_two == big_merged);

#if TSPACE_HAVE_AVX2_DISPATCH
    // The AVX-512 hash (eight packed vertices at a time) gives the scalar hash's bits: on the mesh above (zeros of
    // both signs, NaN) and on random bit patterns with the specials mixed in (NaNs of both signs and any payload,
    // infinities, subnormals, -0).
    if (tspace::detail::cpu_has_avx512()) {
        using tspace::detail::mikk::kWeldHasNan;
        test::Mesh bits = r;
        const std::uint32_t specials[] = {0x7FC00000u, 0xFFC00000u, 0x7F800001u, 0xFF800001u, 0x7F800000u, 0xFF800000u,
                                          0x80000000u, 0x00000001u, 0x807FFFFFu, 0x7F7FFFFFu};
        auto bit_float = [&] {
            const std::uint32_t u = rng() % 4 ? std::uint32_t(rng()) : specials[rng() % std::size(specials)];
            float f;
            std::memcpy(&f, &u, 4);
            return f;
        };
        for (int i = 0; i < 4000; ++i) {
            bits.positions.push_back({bit_float(), bit_float(), bit_float()});
            bits.normals.push_back({bit_float(), bit_float(), bit_float()});
            bits.uvs.push_back({bit_float(), bit_float()});
        }
        const char* pos = reinterpret_cast<const char*>(bits.positions.data());
        const char* nrm = reinterpret_cast<const char*>(bits.normals.data());
        const char* uv = reinterpret_cast<const char*>(bits.uvs.data());
        std::vector<std::uint32_t> lanes(bits.positions.size());
        CHECK(tspace::detail::mikk::weld_hash8(pos, nrm, uv, 0, lanes.size(), lanes.data()) == lanes.size());
        std::size_t differ = 0, nan_hashes = 0;
        for (std::size_t v = 0; v < lanes.size(); ++v) {
            const std::uint32_t expect = tspace::detail::mikk::weld_hash(pos, nrm, uv, 12, 12, 8, v);
            differ += lanes[v] != expect;
            nan_hashes += expect == kWeldHasNan;
        }
        CHECK(lanes.size() % 8 == 0);
        CHECK(differ == 0);
        CHECK(nan_hashes > 1000);  // NaN in 1 of 20 mesh vertices, and most random ones hold a special NaN
        // -0 and +0 hash alike, and an all-zero vertex's hash is not the NaN marker.
        const float plus[8] = {0, 0, 0, 0, 0, 0, 0, 0}, minus[8] = {-0.0f, -0.0f, -0.0f, -0.0f, -0.0f, -0.0f, -0.0f, -0.0f};
        auto one = [](const float* f) {
            const char* c = reinterpret_cast<const char*>(f);
            return tspace::detail::mikk::weld_hash(c, c + 12, c + 24, 12, 12, 8, 0);
        };
        CHECK(one(plus) == one(minus));
        CHECK(one(plus) != kWeldHasNan);
    } else {
        MESSAGE("this CPU has no AVX-512: weld_hash8 never runs here");
    }
#endif
}

TEST_CASE("mikktspace report: zero frames and non-finite frames counted per corner, copies included") {
    // The lab quad with vertex 0's normal along its tangent (1, 0, 0): the projection leaves nothing, so both of
    // its corners get the reference's zero tangent; a degenerate triangle (0, 0, 3) copies vertex 0's zero
    // twice and vertex 3's frame once.
    test::Mesh m = test::lab_quad();
    m.normals[0] = {1, 0, 0};
    m.indices.insert(m.indices.end(), {0, 0, 3});
    std::vector<glm::vec4> out(m.corner_count(), glm::vec4(-7.0f));
    tspace::Report r = tspace::generate_mikktspace_corners(m.view(), out.data());
    REQUIRE(r.ok());
    const glm::vec4 zero(0, 0, 0, 1), x(1, 0, 0, 1);
    CHECK(out == std::vector<glm::vec4>{zero, x, x, zero, x, x, zero, zero, x});
    CHECK(r.fallback_frames == 4);
    CHECK(r.non_finite_triangles == 0);
    CHECK(r.position_degenerate == 1);
    // A NaN normal instead: the frames of vertex 0's corners in the quad are NaN to the reference, written as
    // zero here. A NaN equals nothing, so the degenerate triangle's two corners at vertex 0 weld with no good
    // corner and keep the reference's default frame (1, 0, 0) with sign -1: the npm oracle gives exactly these
    // nine frames (NaN for the zeros). Until session 36 the indexed call took them as vertex 0's and wrote zero.
    m.normals[0] = {NAN, 0, 1};
    std::fill(out.begin(), out.end(), glm::vec4(-7.0f));
    r = tspace::generate_mikktspace_corners(m.view(), out.data());
    REQUIRE(r.ok());
    const glm::vec4 unset(1, 0, 0, -1);
    CHECK(out == std::vector<glm::vec4>{zero, x, x, zero, x, x, unset, unset, x});
    CHECK(r.non_finite_triangles == 2);
    CHECK(r.fallback_frames == 2);
    // Mirrored triangles: a 7 x 3 grid (42 triangles: five 8-byte flag words and a tail) whose UVs are mirrored
    // in u on every quad column from x = 3 on (each column its own copy of the grid's vertices there), and a
    // degenerate and a zero-UV-area triangle that count as neither: the count is the triangles whose UV area
    // (computed here in double) is negative: 4 columns x 3 rows x 2.
    {
        test::Mesh g = test::plane_grid(7, 3);
        std::vector<std::uint32_t> idx;
        for (std::size_t c = 0; c < g.indices.size(); c += 3) {
            const std::uint32_t* tri = &g.indices[c];
            const bool right = g.positions[tri[0]].x + g.positions[tri[1]].x + g.positions[tri[2]].x > 9.0f;  // centroid x > 3
            for (int k = 0; k < 3; ++k) {
                std::uint32_t v = tri[k];
                if (right) {  // a mirrored copy of the vertex
                    g.positions.push_back(g.positions[v]);
                    g.normals.push_back(g.normals[v]);
                    g.uvs.push_back({1.0f - g.uvs[v].x, g.uvs[v].y});
                    v = std::uint32_t(g.positions.size() - 1);
                }
                idx.push_back(v);
            }
        }
        idx.insert(idx.end(), {0, 0, 1, 0, 1, 2});
        g.uvs[2] = g.uvs[1];  // (0, 1, 2) has zero UV area now, and so may (0, 1, 8) of the grid
        g.indices = idx;
        std::size_t negative = 0;
        for (std::size_t c = 0; c < g.indices.size(); c += 3) {
            const glm::dvec2 a(g.uvs[g.indices[c]]), b(g.uvs[g.indices[c + 1]]), d(g.uvs[g.indices[c + 2]]);
            const bool degenerate = g.positions[g.indices[c]] == g.positions[g.indices[c + 1]];
            negative += !degenerate && (b.x - a.x) * (d.y - a.y) - (b.y - a.y) * (d.x - a.x) < 0.0;
        }
        CHECK(negative == 24);
        std::vector<glm::vec4> t(g.corner_count());
        for (unsigned threads : {1u, 2u}) {
            const tspace::Report rg = tspace::generate_mikktspace_corners(g.view(), t.data(), {}, nullptr, threads);
            CHECK(rg.mirrored == negative);
            CHECK(rg.position_degenerate == 1);
        }
    }
    // Everywhere else: the count is the output's zero corners, none non-finite, on one thread and two.
    std::vector<std::pair<std::string, test::Mesh>> meshes = test::hard_cases();
    for (std::uint32_t seed = 1; seed <= 300; ++seed) meshes.emplace_back("random " + std::to_string(seed), random_mesh(seed));
    // A plane of 9,600 triangles (two shares of the parallel path) whose tangent is +X everywhere, with every 7th
    // vertex's normal along it: exactly those vertices' corners are zero, in both threads' vertex ranges.
    test::Mesh plane;
    const int su = 80, sv = 60;
    for (int j = 0; j <= sv; ++j)
        for (int i = 0; i <= su; ++i) {
            plane.positions.push_back({float(i), float(j), 0.0f});
            plane.uvs.push_back({float(i) / su, float(j) / sv});
            plane.normals.push_back(((j * (su + 1) + i) % 7 == 0) ? glm::vec3(1, 0, 0) : glm::vec3(0, 0, 1));
        }
    test::append_grid_indices(su, sv, plane.indices);
    std::size_t plane_zeros = 0;
    for (std::uint32_t v : plane.indices) plane_zeros += v % 7 == 0;
    meshes.emplace_back("plane", plane);
    std::size_t total_zeros = 0;
    for (const auto& named : meshes) {
        CAPTURE(named.first);
        for (unsigned threads : {1u, 2u}) {
            std::vector<glm::vec4> c(named.second.corner_count(), glm::vec4(-7.0f));
            const tspace::Report rep = tspace::generate_mikktspace_corners(named.second.view(), c.data(), {}, nullptr, threads);
            REQUIRE(rep.ok());
            CHECK(rep.fallback_frames == zero_corners(c));
            CHECK(rep.non_finite_triangles == 0);
            if (named.first == "plane") {
                CHECK(rep.fallback_frames == plane_zeros);
                CHECK(rep.threads_used == threads);
            }
            total_zeros += rep.fallback_frames;
        }
    }
    CHECK(total_zeros > 100);  // the meshes do have zero frames to count
}

TEST_CASE("mikktspace parallel path (2 threads): bit-identical, and taken only where the order cannot matter") {
    // (The 300 x 230 torus has 69,531 vertices: the weld hashes on both threads too.)
    std::vector<test::Mesh> meshes = {test::torus(200, 100, 0.3), test::torus(300, 230, 0.3), test::sphere(160, 80)};
    for (const char* path : {TSPACE_SOURCE_DIR "/data/spot.obj", TSPACE_TEST_DATA "/bob.obj", TSPACE_TEST_DATA "/NormalTangentTest.obj"}) {
        const tspace::ObjResult obj = tspace::load_obj(path);
        REQUIRE(obj.ok);
        test::Mesh m;
        m.positions = obj.mesh.positions;
        m.normals = obj.mesh.normals;
        m.uvs = obj.mesh.uvs;
        m.indices = obj.mesh.indices;
        meshes.push_back(m);
    }
    std::size_t parallel = 0, degenerate_seen = 0;
    for (const test::Mesh& m : meshes) {
        std::vector<glm::vec4> one(m.corner_count()), two(m.corner_count());
        const tspace::Report r1 = tspace::generate_mikktspace_corners(m.view(), one.data(), {}, nullptr, 1);
        const tspace::Report r2 = tspace::generate_mikktspace_corners(m.view(), two.data(), {}, nullptr, 2);
        REQUIRE(r1.ok());
        REQUIRE(r2.ok());
        CHECK(r1.threads_used == 1);
        parallel += r2.threads_used == 2;
        CHECK(std::memcmp(one.data(), two.data(), one.size() * sizeof(glm::vec4)) == 0);
        // The triangle pass runs on both threads even where the groups cannot: its counts merge.
        CHECK(r1.position_degenerate == r2.position_degenerate);
        CHECK(r1.uv_degenerate == r2.uv_degenerate);
        CHECK(r1.mirrored == r2.mirrored);
        CHECK(r1.fallback_frames == r2.fallback_frames);
        degenerate_seen += r2.position_degenerate + r2.uv_degenerate;
    }
    CHECK(degenerate_seen > 0);
    // spot (5,856 triangles) and NormalTangentTest (7,774) are under two shares of 4,096: one thread there.
    CHECK(parallel == 4);
    // A mesh with a group-with-anything triangle keeps the serial order.
    test::Mesh z = test::torus(100, 50);
    z.uvs[5] = z.uvs[6] = z.uvs[5 + 101];
    std::vector<glm::vec4> t(z.corner_count());
    CHECK(tspace::generate_mikktspace_corners(z.view(), t.data(), {}, nullptr, 2).threads_used == 1);
}

TEST_CASE("mikktspace thread counts: 0 runs as 1, at most one thread per 4,096 triangles and 256 in all, same bits") {
    using tspace::detail::mikk_shares;
    CHECK(tspace::kMikkTrianglesPerThread == 4096);
    CHECK(mikk_shares(0, 100000, false) == 1);
    CHECK(mikk_shares(1, 1000000, false) == 1);
    CHECK(mikk_shares(2, 8191, false) == 1);  // a helper would cost about what it saves (mesh.hpp)
    CHECK(mikk_shares(2, 8192, false) == 2);
    CHECK(mikk_shares(3, 9600, false) == 2);
    CHECK(mikk_shares(7, 40000, false) == 7);
    CHECK(mikk_shares(256, std::size_t(1) << 20, false) == 256);
    CHECK(mikk_shares(257, std::size_t(1) << 20, false) == 256);
    CHECK(mikk_shares(UINT32_MAX, std::size_t(1) << 30, false) == 256);
    CHECK(mikk_shares(8, 1000000, true) == 1);  // quads: one
    // Calls: 9,600 triangles take two shares at most, 32,000 seven; no group-with-anything triangle in either.
    using AskedUsed = std::pair<unsigned, unsigned>;
    const std::vector<std::pair<test::Mesh, std::vector<AskedUsed>>> runs = {
        {test::torus(80, 60, 0.2), {{0, 1}, {1, 1}, {2, 2}, {3, 2}, {257, 2}}},
        {test::torus(160, 100, 0.2), {{7, 7}, {8, 7}, {100000, 7}}}};
    for (const auto& run : runs) {
        const test::Mesh& m = run.first;
        std::vector<glm::vec4> one(m.corner_count());
        REQUIRE(tspace::generate_mikktspace_corners(m.view(), one.data(), {}, nullptr, 1).ok());
        for (const AskedUsed& au : run.second) {
            const unsigned asked = au.first, used = au.second;  // (not a structured binding: CAPTURE is a lambda)
            CAPTURE(m.indices.size() / 3);
            CAPTURE(asked);
            std::vector<glm::vec4> c(m.corner_count(), glm::vec4(-7.0f));
            const tspace::Report r = tspace::generate_mikktspace_corners(m.view(), c.data(), {}, nullptr, asked);
            REQUIRE(r.ok());
            CHECK(r.threads_used == used);
            CHECK(test::same_bytes(c, one));
        }
    }
}

namespace {

// A jittered grid sheet of 8,192 and more triangles (two shares of mikktspace's parallel path), its u reflected
// about a column on some seeds (mirrored halves sharing UV space, a seam of opposite handedness), and spoiled
// `rate` times per 4,096 vertices and triangles: a flipped normal, a UV copied from the left neighbour (zero
// UV area: group-with-anything triangles), a position copied (coincident: degenerate triangles), a whole
// vertex copied (the weld merges it), a NaN or huge coordinate; a triangle duplicated, flipped, with an index
// used twice, or with a corner moved to any vertex (bow ties, fans that are not discs).
test::Mesh spoiled_sheet(std::uint32_t seed, unsigned rate) {
    std::mt19937 rng(seed);
    auto below = [&](std::uint32_t n) { return std::uint32_t(rng() % n); };
    auto offset = [&](float size) { return (float(below(255)) / 254.0f - 0.5f) * size; };
    auto spoiled = [&] { return below(4096) < rate; };
    const std::uint32_t width = 33 + below(64), rows = 4096 / (width - 1) + 2 + below(8);
    const float mirror = float(below(2 * width));  // >= width: no mirrored half
    test::Mesh m;
    for (std::uint32_t v = 0; v < width * rows; ++v) {
        const float col = float(v % width), row = float(v / width);
        m.positions.push_back({col + offset(0.5f), row + offset(0.5f), offset(2.0f)});
        m.uvs.push_back({col > mirror ? 2.0f * mirror - col : col + offset(0.25f), row + offset(0.25f)});
        m.normals.push_back({offset(1.0f), offset(1.0f), 1.0f + offset(0.5f)});
        if (v == 0 || !spoiled()) continue;
        switch (below(5)) {
            case 0: m.normals[v] = -m.normals[v]; break;
            case 1: m.uvs[v] = m.uvs[v - 1]; break;
            case 2: m.positions[v] = m.positions[v - 1]; break;
            case 3: {
                m.positions[v] = m.positions[v - 1];
                m.normals[v] = m.normals[v - 1];
                m.uvs[v] = m.uvs[v - 1];
                break;
            }
            default: m.positions[v].z = below(2) ? std::numeric_limits<float>::quiet_NaN() : 3e38f; break;
        }
    }
    for (std::uint32_t quad = 0; quad < (width - 1) * (rows - 1); ++quad) {
        const std::uint32_t v = quad + quad / (width - 1);
        for (const std::array<std::uint32_t, 3>& corners : {std::array<std::uint32_t, 3>{v, v + 1, v + width}, {v + 1, v + width + 1, v + width}}) {
            std::array<std::uint32_t, 3> t = corners;
            if (spoiled()) switch (below(4)) {
                case 0: if (!m.indices.empty()) std::copy(m.indices.end() - 3, m.indices.end(), t.begin()); break;
                case 1: std::swap(t[1], t[2]); break;
                case 2: t[2] = t[0]; break;
                default: t[1] = below(std::uint32_t(m.positions.size())); break;
            }
            m.indices.insert(m.indices.end(), t.begin(), t.end());
        }
    }
    return m;
}

// Sheet `seed` of the 48 the tests run: spoiled at rate 0, 2, 8 or 32 as seed % 4.
test::Mesh seeded_spoiled_sheet(std::uint32_t seed) { return spoiled_sheet(seed, std::array<unsigned, 4>{0, 2, 8, 32}[seed % 4]); }

}  // namespace

TEST_CASE("mikktspace parallel path on 48 seeded spoiled sheets: one thread, two, and the group walk on each, the same bits") {
    // Every sheet as u32, and (a third each) also as u16 or unindexed (every corner its own vertex, which the
    // weld must find again). Two threads take the parallel path exactly where no triangle has zero UV area.
    tspace::detail::MikkShortcut walk;  // no one-group shortcut, no lanes: every vertex's groups walked
    walk.enabled = false;
    walk.lanes = false;
    std::size_t parallel = 0, serial = 0;
    tspace::Report seen;  // the spoils' counts summed over the sheets
    for (std::uint32_t seed = 0; seed < 48; ++seed) {
        const test::Mesh m = seeded_spoiled_sheet(seed);
        std::vector<std::uint16_t> i16(m.indices.begin(), m.indices.end());
        const test::Mesh unindexed = test::unindexed(m);
        tspace::MeshInput in = m.view();
        if (seed % 3 == 1) in.indices = {i16.data(), tspace::IndexType::u16, i16.size()};
        if (seed % 3 == 2) in = unindexed.view();
        CAPTURE(seed);
        const std::size_t nc = in.corner_count();
        REQUIRE(nc / 3 >= 2 * tspace::kMikkTrianglesPerThread);
        std::vector<glm::vec4> one(nc), two(nc), walked_one(nc), walked_two(nc);
        tspace::Workspace ws;
        const tspace::Report r1 = tspace::detail::mikktspace_frames(in, one.data(), {}, ws, 1);
        tspace::Report r2 = tspace::detail::mikktspace_frames(in, two.data(), {}, ws, 2);
        const tspace::Report rw1 = tspace::detail::mikktspace_frames(in, walked_one.data(), {}, ws, 1, &walk);
        tspace::Report rw2 = tspace::detail::mikktspace_frames(in, walked_two.data(), {}, ws, 2, &walk);
        REQUIRE(r1.ok());
        CHECK(r1.threads_used == 1);
        CHECK(r2.threads_used == (r1.uv_degenerate ? 1u : 2u));
        CHECK(rw2.threads_used == r2.threads_used);
        (r2.threads_used == 2 ? parallel : serial) += 1;
        r2.threads_used = rw2.threads_used = 1;
        test::check_same_report(r1, r2);
        test::check_same_report(r1, rw1);
        test::check_same_report(r1, rw2);
        CHECK(test::same_bytes(one, two));
        CHECK(test::same_bytes(one, walked_one));
        CHECK(test::same_bytes(one, walked_two));
        seen.position_degenerate += r1.position_degenerate;
        seen.uv_degenerate += r1.uv_degenerate;
        seen.mirrored += r1.mirrored;
        seen.fallback_frames += r1.fallback_frames;
        seen.non_finite_triangles += r1.non_finite_triangles;
    }
    // Both paths ran, on sheets with every kind of spoil.
    CHECK(parallel >= 12);
    CHECK(serial >= 12);
    CHECK(seen.position_degenerate > 0);
    CHECK(seen.uv_degenerate > 0);
    CHECK(seen.mirrored > 0);
    CHECK(seen.fallback_frames > 0);
    CHECK(seen.non_finite_triangles > 0);
}

namespace {

// detail::mikktspace_frames with the one-group shortcut on and off, and with its lanes (AVX-512 and AVX2 where
// the CPU has them) swapped for AVX2, SSE2 or the scalar code: the same bits; returns the shortcut's vertex count.
std::size_t shortcut_vertices_same_bits(const tspace::MeshInput& in, unsigned threads = 1) {
    tspace::Workspace ws;
    std::vector<tspace::Report> reports;
    auto frames = [&](tspace::detail::MikkShortcut& mode) {
        std::vector<glm::vec4> out(in.corner_count(), glm::vec4(-7.0f));
        reports.push_back(tspace::detail::mikktspace_frames(in, out.data(), {}, ws, threads, &mode));
        REQUIRE(reports.back().ok());
        return out;
    };
    tspace::detail::MikkShortcut on, avx2, sse, scalar, off;
    avx2.avx512 = false;
    sse.avx2 = false;
    scalar.lanes = false;
    off.enabled = false;
    const std::vector<glm::vec4> with = frames(on), with_avx2 = frames(avx2), with_sse = frames(sse), with_scalar = frames(scalar),
                                 without = frames(off);
    CHECK(off.vertices == 0);
    CHECK(scalar.vertices == on.vertices);
    CHECK(sse.vertices == on.vertices);
    CHECK(avx2.vertices == on.vertices);
    CHECK(std::memcmp(with.data(), without.data(), with.size() * sizeof(glm::vec4)) == 0);
    CHECK(std::memcmp(with.data(), with_scalar.data(), with.size() * sizeof(glm::vec4)) == 0);
    CHECK(std::memcmp(with.data(), with_sse.data(), with.size() * sizeof(glm::vec4)) == 0);
    CHECK(std::memcmp(with.data(), with_avx2.data(), with.size() * sizeof(glm::vec4)) == 0);
    for (const tspace::Report& r : reports) {  // and the same counts
        CHECK(r.position_degenerate == reports[0].position_degenerate);
        CHECK(r.uv_degenerate == reports[0].uv_degenerate);
        CHECK(r.mirrored == reports[0].mirrored);
        CHECK(r.fallback_frames == reports[0].fallback_frames);
    }
    return on.vertices;
}

// A disk: centre vertex 0 and n rim vertices, one triangle per rim edge (the centre's fan has n entries).
test::Mesh disk(int n) {
    test::Mesh m;
    m.positions.push_back({0, 0, 0});
    m.uvs.push_back({0.5f, 0.5f});
    for (int i = 0; i < n; ++i) {
        const float a = 6.2831853f * float(i) / float(n);
        m.positions.push_back({std::cos(a), std::sin(a), 0});
        m.uvs.push_back({0.5f + 0.5f * std::cos(a), 0.5f + 0.5f * std::sin(a)});
    }
    m.normals.assign(m.positions.size(), glm::vec3(0, 0, 1));
    for (int i = 0; i < n; ++i) m.indices.insert(m.indices.end(), {0u, std::uint32_t(1 + i), std::uint32_t(1 + (i + 1) % n)});
    return m;
}

// The mesh and a copy of it dz up: twice the triangles. eight_copies makes a 2-triangle case fill one 16-lane
// block (AVX-512), two 8-lane ones (AVX2) or four 4-lane ones (SSE2); fewer triangles take narrower blocks only.
test::Mesh twice(const test::Mesh& m, float dz = 100) {
    test::Mesh r = m;
    const std::uint32_t base = std::uint32_t(m.positions.size());
    for (std::size_t v = 0; v < m.positions.size(); ++v) {
        r.positions.push_back(m.positions[v] + glm::vec3(0, 0, dz));
        r.normals.push_back(m.normals[v]);
        r.uvs.push_back(m.uvs[v]);
    }
    for (std::uint32_t i : m.indices) r.indices.push_back(base + i);
    return r;
}
test::Mesh eight_copies(const test::Mesh& m) { return twice(twice(twice(m), 200), 400); }

}  // namespace

TEST_CASE("mikktspace: the oracle stays live - the 48 spoiled sheets, identical but where the reference's frame is NaN (zero here, counted)") {
    // Each sheet indexed as built, against the oracle on its corners in index order; every hard case of
    // spoiled_sheet at 8,192+ triangles a sheet. NaN coordinates make some of the reference's frames NaN:
    // tspace writes a zero tangent with the reference's sign there and counts each in non_finite_triangles.
    std::vector<test::Mesh> sheets, corners;
    for (std::uint32_t seed = 0; seed < 48; ++seed) {
        sheets.push_back(seeded_spoiled_sheet(seed));
        corners.push_back(test::unindexed(sheets.back()));
    }
    const std::vector<OracleFrames> refs = run_oracle(corners);
    std::size_t zeroed_in_all = 0;
    for (std::size_t i = 0; i < sheets.size(); ++i) {
        CAPTURE(i);
        REQUIRE(refs[i].ok);
        const std::vector<glm::vec4>& ref = refs[i].tangents;
        std::vector<glm::vec4> ours(ref.size(), glm::vec4(-7.0f));
        const tspace::Report r = tspace::generate_mikktspace_corners(sheets[i].view(), ours.data());
        REQUIRE(r.ok());
        std::size_t zeroed = 0, other = 0;
        for (std::size_t c = 0; c < ref.size(); ++c) {
            if (std::memcmp(&ours[c], &ref[c], sizeof(glm::vec4)) == 0) continue;
            const bool ref_non_finite = !(std::isfinite(ref[c].x) && std::isfinite(ref[c].y) && std::isfinite(ref[c].z));
            if (ref_non_finite && ours[c] == glm::vec4(0.0f, 0.0f, 0.0f, ref[c].w)) ++zeroed;
            else ++other;
        }
        CHECK(other == 0);
        CHECK(zeroed == r.non_finite_triangles);  // (counted per corner)
        zeroed_in_all += zeroed;
    }
    CHECK(zeroed_in_all == 1014);  // measured: the NaN coordinates reach 1,014 corners' frames
}

TEST_CASE("mikktspace one-group shortcut: the fan walk's bits (its SSE lanes the scalar code's), taken exactly at the vertices of one regular group") {
    // Every torus vertex (seam copies included: their half fans are paths) is one group of one orientation.
    const test::Mesh torus = test::torus(60, 30, 0.3);
    CHECK(shortcut_vertices_same_bits(torus.view()) == torus.positions.size());
    CHECK(shortcut_vertices_same_bits(torus.view(), 2) == torus.positions.size());
    // A degenerate triangle (two equal positions) takes no part in any list, and its vertices' lists
    // (complete only at the end of the pass) are still one group each.
    test::Mesh with_degenerate = torus;
    with_degenerate.indices.insert(with_degenerate.indices.begin() + 300, {7, 7, 8});
    CHECK(shortcut_vertices_same_bits(with_degenerate.view()) == torus.positions.size());
    CHECK(shortcut_vertices_same_bits(with_degenerate.view(), 2) == torus.positions.size());
    // A mirror seam: columns right of x = 4 mirror u, so the 5 vertices on the seam meet both orientations.
    test::Mesh mirrored = test::plane_grid(8, 4);
    for (std::size_t v = 0; v < mirrored.positions.size(); ++v)
        if (mirrored.positions[v].x > 4.0f) mirrored.uvs[v].x = 1.0f - mirrored.uvs[v].x;
    CHECK(shortcut_vertices_same_bits(mirrored.view()) == mirrored.positions.size() - 5);
    // A centre with 16 triangles is within the shortcut's fan size, 17 are not (its rim vertices still are).
    CHECK(shortcut_vertices_same_bits(disk(16).view()) == 17);
    CHECK(shortcut_vertices_same_bits(disk(17).view()) == 17);
    // A bow tie: two disks sharing their centre vertex are two fans at one vertex, so two groups.
    test::Mesh bowtie = disk(6);
    {
        const test::Mesh other = disk(5);
        const std::uint32_t base = std::uint32_t(bowtie.positions.size());
        for (std::size_t v = 1; v < other.positions.size(); ++v) {
            bowtie.positions.push_back(other.positions[v] + glm::vec3(0, 0, 1) * (other.positions[v].x + 2.0f));
            bowtie.normals.push_back({0, 0, 1});
            bowtie.uvs.push_back(other.uvs[v]);
        }
        for (std::size_t c = 0; c < other.indices.size(); ++c)
            bowtie.indices.push_back(other.indices[c] == 0 ? 0 : other.indices[c] - 1 + base);
    }
    CHECK(shortcut_vertices_same_bits(bowtie.view()) == bowtie.positions.size() - 1);
    // The shortcut's proof (corner_fits, one_group_vertex) refuses, and make_group decides:
    // - os more than 45 degrees from member 0's: a half fan whose 60-degree position sectors map to
    //   100-degree UV sectors turns os by 0, -74 and -83 degrees (every corner fits: ot within 38 degrees of
    //   N x os). The centre and rim vertex 1 (0 and -74) are refused, rim vertices 0, 2 (-74, -83) and 3 not.
    test::Mesh half_fan;
    half_fan.positions.push_back({0, 0, 0});
    half_fan.uvs.push_back({0.5f, 0.5f});
    for (int k = 0; k <= 3; ++k) {
        const double pa = 60.0 * k * 3.14159265358979 / 180.0, ua = 100.0 * k * 3.14159265358979 / 180.0;
        half_fan.positions.push_back({float(std::cos(pa)), float(std::sin(pa)), 0});
        half_fan.uvs.push_back({float(0.5 + 0.4 * std::cos(ua)), float(0.5 + 0.4 * std::sin(ua))});
    }
    half_fan.normals.assign(5, glm::vec3(0, 0, 1));
    half_fan.indices = {0, 1, 2, 0, 2, 3, 0, 3, 4};
    CHECK(shortcut_vertices_same_bits(half_fan.view()) == 3);
    // - members on both sides of N x os: a triangle folded back over its neighbour (positions wound the other
    //   way, UVs not: same orientation, ot = (0, -1) against (0, 1)). Those ot are opposite, so the reference
    //   splits the group; the shared edge's vertices (0 and 1) are refused, the other two are single corners
    //   (eight copies: every lane width sees it too).
    test::Mesh fold;
    fold.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.5f, 0.8f, 0}};
    fold.uvs = {{0, 0}, {1, 0}, {0, 1}, {0.5f, -0.8f}};
    fold.normals.assign(4, glm::vec3(0, 0, 1));
    fold.indices = {0, 1, 2, 0, 3, 1};
    CHECK(shortcut_vertices_same_bits(eight_copies(fold).view()) == 16);
    // - os projected out of N's plane: normals of length 10 tilted from the face leave every projected os
    //   nearly along N (|os . N| ~ |N|), so no corner fits.
    test::Mesh tilted = disk(6);
    tilted.normals.assign(tilted.positions.size(), 10.0f * glm::normalize(glm::vec3(0.3f, 0, 1)));
    CHECK(shortcut_vertices_same_bits(tilted.view()) == 0);
    // - ot tilted out of the plane of a normal longer than 1: corner_fits tests the unprojected ot, so it takes
    //   the projection's length as |ot|^2 + (N . ot)^2 (|N|^2 - 2). The disk has os = x, ot = y; normals
    //   2 (0, -sin a, cos a) keep os in N's plane, and the reference's P ot = ot - (N . ot) N is
    //   (0, 1 - 4 sin^2 a, 4 sin a cos a) against N x os = 2 (0, cos a, sin a): cos^2 of their angle is 0.935 at
    //   a = 5 degrees (every corner fits) and 0.543 at 17 (none does: below cos^2(40 deg) = 0.5869, although
    //   ot . (N x os) alone, over |ot| |N x os|, gives cos^2 = cos^2(17 deg) = 0.914). Eight copies: every lane width.
    for (const std::pair<float, std::size_t>& tilt : {std::pair{5.0f, std::size_t(8 * 7)}, std::pair{17.0f, std::size_t(0)}}) {
        const float degrees = tilt.first;
        const std::size_t fitting = tilt.second;
        CAPTURE(degrees);
        test::Mesh leaning = disk(6);
        const float a = degrees * 3.14159265f / 180.0f;
        leaning.normals.assign(leaning.positions.size(), 2.0f * glm::vec3(0, -std::sin(a), std::cos(a)));
        CHECK(shortcut_vertices_same_bits(eight_copies(leaning).view()) == fitting);
    }
    // - normals of length 1e16 (|N|^2 = 1e32, beyond corner_fits' 1e30, past which its products may overflow):
    //   no corner fits, in any lane width (eight copies).
    test::Mesh huge_normals = disk(6);
    huge_normals.normals.assign(huge_normals.positions.size(), glm::vec3(0, 0, 1e16f));
    CHECK(shortcut_vertices_same_bits(eight_copies(huge_normals).view()) == 0);
    // Zero UV area (group with anything) keeps its neighbours on the walk; the orders still agree.
    test::Mesh zero_area = test::plane_grid(4, 4);
    zero_area.uvs[6] = zero_area.uvs[7] = zero_area.uvs[12];
    CHECK(shortcut_vertices_same_bits(zero_area.view()) < zero_area.positions.size());
    // Corners whose projected unit edges have a float dot just above 1 or below -1 (edge pairs found by a
    // search over near-parallel and near-opposite vectors): acos needs the reference's clamp there. Each such
    // sliver shares an edge with a plain triangle at its corner vertex, the origin, where the sum is checked.
    // UV = (x, s y), s the sliver's winding, and the plain triangle turned the same way: both map to UV
    // by a similarity of one orientation, so every corner fits the shortcut (without the clamp, NaN would
    // send the origin to make_group). Eight copies: every lane width sees it too.
    for (const auto& [a, b, nz] : {std::tuple{glm::vec3(0.766612172f, 0.380409122f, 0), glm::vec3(1.30324101f, 0.646695435f, 0), 1.0f},
                                   std::tuple{glm::vec3(-0.165390372f, -0.0855903625f, 0), glm::vec3(0.215007588f, 0.11126741f, 0), -1.0f}}) {
        {   // the premise: in float these edges' normalised dot leaves [-1, 1]
            const glm::vec3 ua = a * (1.0f / std::sqrt(a.x * a.x + a.y * a.y)), ub = b * (1.0f / std::sqrt(b.x * b.x + b.y * b.y));
            const float c = ua.x * ub.x + ua.y * ub.y;
            REQUIRE((c > 1.0f || c < -1.0f));
        }
        const float s = b.x * a.y - b.y * a.x > 0 ? 1.0f : -1.0f;
        test::Mesh fan;
        fan.positions = {glm::vec3(0), b, a, s * glm::vec3(-a.y, a.x, 0)};
        for (const glm::vec3& p : fan.positions) fan.uvs.push_back({p.x, s * p.y});
        fan.normals.assign(4, glm::vec3(0, 0, nz));
        fan.indices = {0, 1, 2, 0, 2, 3};  // the sliver (origin, b, a), then (origin, a, c)
        CHECK(shortcut_vertices_same_bits(eight_copies(fan).view()) == 32);
        const std::vector<glm::vec4> t = mikk_corners(fan.view());
        CHECK(glm::length(glm::vec3(t[0])) == doctest::Approx(1.0));
    }
    // Everything else: same bits on every hard case, the real meshes and the 300 random meshes.
    for (const auto& named : test::hard_cases()) {
        CAPTURE(named.first);
        shortcut_vertices_same_bits(named.second.view());
    }
    for (const char* path : {TSPACE_SOURCE_DIR "/data/spot.obj", TSPACE_TEST_DATA "/bob.obj", TSPACE_TEST_DATA "/NormalTangentTest.obj"}) {
        const tspace::ObjResult obj = tspace::load_obj(path);
        REQUIRE(obj.ok);
        CHECK(shortcut_vertices_same_bits(obj.mesh.view()) > obj.mesh.positions.size() / 2);
    }
    for (std::uint32_t seed = 0; seed < 300; ++seed) {
        CAPTURE(seed);
        shortcut_vertices_same_bits(random_mesh(seed).view());
    }
}

#if TSPACE_HAVE_AVX2_DISPATCH
// one_group_vertex8 replaces one_group_vertex's walk by a set test (no shared next or prev vertex, one
// component): synthetic fans of 1-8 entries, most a cycle or a path around the vertex in shuffled entry
// order, then broken by a shared vertex, a second ring, a flipped or group-with-anything triangle, a NaN,
// flipped or turned slot. Both functions must agree on every case: the answer and every slot, and neither
// writes a flag byte; the dispatcher one_group_vertex_lanes clears the assigned bits of exactly the corners
// of a vertex both refuse (refuse_vertex), so that make_group takes them.
TEST_CASE("mikktspace one_group_vertex8: the walk's answer and slots on 20,000 synthetic fans, and the refused vertex's bits") {
    using namespace tspace::detail::mikk;
    if (!tspace::detail::cpu_has_avx512()) {
        MESSAGE("this CPU has no AVX-512 F/DQ/CD/VL: one_group_vertex8 is on no path it takes");
        return;
    }
    std::mt19937 rng(12345);
    auto chance = [&](double p) { return std::uniform_real_distribution<double>(0, 1)(rng) < p; };
    auto pick = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
    const float thres_cos = -1.0f;
    std::size_t accepted = 0, refused = 0, refused_topology = 0;
    for (int trial = 0; trial < 20000; ++trial) {
        const std::size_t n = std::size_t(pick(1, 8));
        const bool shared = trial % 2;
        // Triangles ascending (t_a = 2a or 2a + 1), corner k_a of each at the vertex (id 0).
        std::vector<std::uint32_t> corners(n), corner_id(3 * 18, 99);
        std::vector<std::uint32_t> next(n), prev(n);
        // A ring of ids 1..n (a cycle) or 1..n+1 (a path), entries in shuffled order; sometimes two rings.
        std::vector<std::size_t> order(n);
        for (std::size_t a = 0; a < n; ++a) order[a] = a;
        std::shuffle(order.begin(), order.end(), rng);
        const bool path = chance(0.4);
        const std::size_t split = chance(0.15) && n >= 2 ? std::size_t(pick(1, int(n) - 1)) : n;  // entries >= split: a second ring
        for (std::size_t a = 0; a < n; ++a) {
            const std::size_t p = order[a];
            const bool second = p >= split;
            const std::size_t len = second ? n - split : split, base = second ? split : 0, i = p - base;
            next[a] = std::uint32_t(1 + base + i + (second ? 20 : 0));
            prev[a] = std::uint32_t(1 + base + (path ? i + 1 : (i + 1) % len) + (second ? 20 : 0));
        }
        if (chance(0.35)) (chance(0.5) ? next : prev)[std::size_t(pick(0, int(n) - 1))] = std::uint32_t(pick(1, int(n) + 1));
        std::vector<std::uint8_t> flags(18, std::uint8_t(7 * kAssigned0));  // as appended where the shortcut runs
        const std::uint8_t orient = chance(0.5) ? kOrientPreserving : 0;
        std::vector<glm::vec4> out(3 * 18, glm::vec4(-7.0f));
        const float spread = std::array<float, 3>{0.05f, 0.4f, 1.2f}[std::size_t(pick(0, 2))];
        const glm::vec3 base_dir = glm::normalize(glm::vec3(std::normal_distribution<float>()(rng), std::normal_distribution<float>()(rng), 1.0f));
        const bool negative = chance(0.5);
        for (std::size_t a = 0; a < n; ++a) {
            const std::uint32_t t = std::uint32_t(2 * a + std::size_t(pick(0, 1))), k = std::uint32_t(pick(0, 2));
            corners[a] = 3 * t + k;
            corner_id[3 * t + k] = 0;
            corner_id[3 * t + (k + 1) % 3] = next[a];
            corner_id[3 * t + (k + 2) % 3] = prev[a];
            flags[t] = std::uint8_t(7 * kAssigned0) | std::uint8_t(orient ^ (chance(0.03) ? kOrientPreserving : 0)) |
                       (chance(0.02) ? kGroupWithAny : 0);
            glm::vec3 os = base_dir + spread * glm::vec3(std::normal_distribution<float>()(rng), std::normal_distribution<float>()(rng),
                                                         std::normal_distribution<float>()(rng));
            os = glm::normalize(os);
            float w = std::uniform_real_distribution<float>(0.01f, 3.1f)(rng);
            if (negative != chance(0.03)) w = -w;
            if (chance(0.02)) w = std::numeric_limits<float>::quiet_NaN();
            out[corners[a]] = glm::vec4(os, w);
        }
        std::vector<glm::vec4> out_walk = out, out_lanes = out, out_dispatch = out;
        std::vector<std::uint8_t> flags_dispatch = flags;
        FrameTally tally_walk, tally_lanes, tally_dispatch;
        const bool walk = one_group_vertex(flags.data(), corner_id.data(), corners.data(), n, thres_cos, out_walk.data(), tally_walk);
        const bool lanes = one_group_vertex8(flags.data(), corner_id.data(), corners.data(), n, out_lanes.data(), tally_lanes);
        const bool dispatch = shared ? one_group_vertex_lanes<true>(true, flags_dispatch.data(), corner_id.data(), corners.data(), n, thres_cos,
                                                                    out_dispatch.data(), tally_dispatch)
                                     : one_group_vertex_lanes<false>(true, flags_dispatch.data(), corner_id.data(), corners.data(), n, thres_cos,
                                                                     out_dispatch.data(), tally_dispatch);
        CAPTURE(trial);
        REQUIRE(walk == lanes);
        REQUIRE(std::memcmp(out_walk.data(), out_lanes.data(), out.size() * sizeof(glm::vec4)) == 0);
        CHECK(tally_walk.zeros == tally_lanes.zeros);
        CHECK(tally_walk.non_finite == tally_lanes.non_finite);
        REQUIRE(dispatch == walk);
        REQUIRE(std::memcmp(out_walk.data(), out_dispatch.data(), out.size() * sizeof(glm::vec4)) == 0);
        // Accepted: no flag byte written. Refused: the entries' corners lose their assigned bits, nothing else.
        std::vector<std::uint8_t> expected = flags;
        if (!walk)
            for (std::size_t a = 0; a < n; ++a) expected[corners[a] / 3] &= std::uint8_t(~(kAssigned0 << (corners[a] % 3)));
        REQUIRE(flags_dispatch == expected);
        accepted += walk;
        refused += !walk;
        // Refused although every slot and flag passes: the topology refused it.
        bool slots_pass = true;
        for (std::size_t a = 0; a < n; ++a) {
            const glm::vec4 d = out[corners[a]], d0 = out[corners[0]];
            slots_pass &= !std::isnan(d.w) && std::signbit(d.w) == std::signbit(d0.w) && glm::dot(glm::vec3(d), glm::vec3(d0)) > 0.71f &&
                          (flags[corners[a] / 3] & (kOrientPreserving | kGroupWithAny)) == orient;
        }
        refused_topology += !walk && slots_pass;
    }
    // Both answers and the topology's refusals are all well represented.
    CHECK(accepted > 4000);
    CHECK(refused > 4000);
    CHECK(refused_topology > 1000);
}
#endif

// The reference welds whatever indexing it is handed: 32-bit indices (the passes' fast path reads them
// directly), 16-bit ones and none (every corner its own vertex) give the same frames, bit for bit.
TEST_CASE("mikktspace input layouts: 32-bit, 16-bit and no indices give the same corners") {
    std::vector<std::pair<std::string, test::Mesh>> meshes = {{"torus", test::torus(60, 30, 0.3)}, {"random 7", random_mesh(7)},
                                                              {"random 8", random_mesh(8)}};
    for (const auto& named : test::hard_cases()) meshes.push_back(named);
    // Vertices holding a NaN, each shared by six corners: the reference welds corners and a NaN equals nothing,
    // so to it each of those corners is a vertex of its own (until session 36 tspace's indexed calls took the
    // index and gave other frames around them: 2 of these 10,800 corners differed).
    meshes.emplace_back("torus with NaN vertices", test::torus_with_nan_vertices());
    for (const auto& named : meshes) {
        CAPTURE(named.first);
        const test::Mesh& m = named.second;
        if (m.indices.empty() || m.positions.size() > 65535) continue;
        const std::vector<std::uint16_t> idx16(m.indices.begin(), m.indices.end());
        const test::Mesh flat = test::unindexed(m);
        for (unsigned threads : {1u, 2u}) {
            std::vector<glm::vec4> a(m.corner_count(), glm::vec4(-7.0f)), b = a, c = a;
            tspace::MeshInput in16 = m.view();
            in16.indices = {idx16.data(), tspace::IndexType::u16, idx16.size()};
            REQUIRE(tspace::generate_mikktspace_corners(m.view(), a.data(), {}, nullptr, threads).ok());
            REQUIRE(tspace::generate_mikktspace_corners(in16, b.data(), {}, nullptr, threads).ok());
            REQUIRE(tspace::generate_mikktspace_corners(flat.view(), c.data(), {}, nullptr, threads).ok());
            CHECK(std::memcmp(a.data(), b.data(), a.size() * sizeof(glm::vec4)) == 0);
            CHECK(std::memcmp(a.data(), c.data(), a.size() * sizeof(glm::vec4)) == 0);
        }
    }
}
