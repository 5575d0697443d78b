// glTF output: read back with tinygltf and checked against the per-corner text output (glTF conventions:
// v flipped, w negated, welded vertices), validated by the Khronos glTF validator (npm gltf-validator), and
// the weld step on its own.
#include "gltf_read.hpp"
#include "run_process.hpp"
#include "support.hpp"
#include "temp_dir.hpp"

#include <tspace/gltf.hpp>
#include <tspace/obj.hpp>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>

#include <sys/resource.h>

namespace {

// The process's file-size limit (RLIMIT_FSIZE, as ulimit -f sets it) lowered for a scope, with SIGXFSZ
// ignored so that a write past it fails with EFBIG instead of ending the test; both restored after.
class FileSizeLimit {
public:
    explicit FileSizeLimit(rlim_t bytes) : handler_(std::signal(SIGXFSZ, SIG_IGN)) {
        REQUIRE(getrlimit(RLIMIT_FSIZE, &saved_) == 0);
        rlimit lower = saved_;
        lower.rlim_cur = bytes;
        REQUIRE(setrlimit(RLIMIT_FSIZE, &lower) == 0);
    }
    ~FileSizeLimit() {
        setrlimit(RLIMIT_FSIZE, &saved_);
        std::signal(SIGXFSZ, handler_);
    }

private:
    void (*handler_)(int);
    rlimit saved_{};
};

void check_round_trip(const std::string& gltf_path, const std::string& txt_path, const tspace::ObjMesh& mesh) {
    CAPTURE(gltf_path);
    test::GltfPrimitive g;
    REQUIRE(test::load_gltf(gltf_path, g));  // (one mesh of one primitive)
    const std::vector<float> &pos = g.positions, &nrm = g.normals, &uv = g.uvs, &tan = g.tangents;
    const std::vector<std::uint32_t>& idx = g.indices;
    const std::vector<glm::vec4> corners = test::read_corner_tangents(txt_path);
    REQUIRE(idx.size() == mesh.indices.size());
    REQUIRE(corners.size() == idx.size());
    std::size_t bad = 0;
    for (std::size_t c = 0; c < idx.size(); ++c) {
        const std::size_t v = idx[c], src = mesh.indices[c];
        const glm::vec3 p(pos[3 * v], pos[3 * v + 1], pos[3 * v + 2]);
        const glm::vec2 t(uv[2 * v], uv[2 * v + 1]);
        const glm::vec4 g(tan[4 * v], tan[4 * v + 1], tan[4 * v + 2], tan[4 * v + 3]);
        const glm::vec3 n(nrm[3 * v], nrm[3 * v + 1], nrm[3 * v + 2]);
        bool ok = p == mesh.positions[src];
        ok = ok && t == glm::vec2(mesh.uvs[src].x, 1.0f - mesh.uvs[src].y);        // v_gltf = 1 - v
        ok = ok && g.w == -corners[c].w;                                            // w_gltf = -w
        ok = ok && glm::length(glm::vec3(g) - glm::vec3(corners[c])) < 1e-6f;
        ok = ok && glm::length(n - glm::normalize(mesh.normals[src])) < 1e-6f;
        bad += !ok;
    }
    CHECK(bad == 0);
    // Welded: fewer vertices than corners, and every vertex distinct.
    CHECK(pos.size() / 3 < idx.size());
}

}  // namespace

TEST_CASE("glTF: .glb and .gltf from the CLI read back as the per-corner frames, for every method") {
    test::TempDir dir;
    const tspace::ObjResult obj = tspace::load_obj(TSPACE_SOURCE_DIR "/data/spot.obj");
    REQUIRE(obj.ok);
    for (const char* method : {"mikktspace", "quality", "fast", "flat"}) {
        CAPTURE(method);
        const std::string base = dir / method, cli = std::string("'") + TSPACE_CLI + "' tangents '" TSPACE_SOURCE_DIR "/data/spot.obj' --method " + method + " -o '";
        REQUIRE(std::system((cli + base + ".txt'").c_str()) == 0);
        REQUIRE(std::system((cli + base + ".glb'").c_str()) == 0);
        REQUIRE(std::system((cli + base + ".gltf'").c_str()) == 0);
        check_round_trip(base + ".glb", base + ".txt", obj.mesh);
        check_round_trip(base + ".gltf", base + ".txt", obj.mesh);
        // The Khronos validator: no errors (tools/setup.sh installs it with the oracle).
        for (const char* ext : {".glb", ".gltf"}) {
            const std::string v = "node '" TSPACE_SOURCE_DIR "/tools/oracle/validate_gltf.mjs' '" + base + ext + "' >/dev/null";
            CHECK(std::system(v.c_str()) == 0);
        }
    }
}

TEST_CASE("glTF: --keep-quads writes each quad as the two triangles MikkTSpace split it into, with its corners' frames") {
    test::TempDir dir;
    const std::string obj_path = TSPACE_TEST_DATA "/spot_quadrangulated.obj", base = dir / "quads";
    const std::string cli = std::string("'") + TSPACE_CLI + "' tangents '" + obj_path + "' --method mikktspace --keep-quads -o '";
    REQUIRE(std::system((cli + base + ".txt'").c_str()) == 0);
    REQUIRE(std::system((cli + base + ".glb'").c_str()) == 0);
    tspace::ObjLoadOptions o;
    o.triangulate = false;
    const tspace::ObjResult quads = tspace::load_obj(obj_path, o);
    // The same quads split by tools/make_fixtures (triangles 0 1 2, 0 2 3 or 0 1 3, 1 2 3 of each quad).
    const tspace::ObjResult split = tspace::load_obj(TSPACE_TEST_DATA "/spot_quadrangulated_split.obj");
    REQUIRE(quads.ok);
    REQUIRE(split.ok);
    const std::size_t nq = quads.mesh.face_sizes.size();
    REQUIRE(split.mesh.indices.size() == 6 * nq);
    const std::vector<glm::vec4> frames = test::read_corner_tangents(base + ".txt");  // per quad corner
    REQUIRE(frames.size() == 4 * nq);

    test::GltfPrimitive g;
    REQUIRE(test::load_gltf(base + ".glb", g));
    const std::vector<float> &pos = g.positions, &uv = g.uvs, &tan = g.tangents;
    const std::vector<std::uint32_t>& idx = g.indices;
    REQUIRE(idx.size() == 6 * nq);
    std::size_t bad = 0;
    for (std::size_t c = 0; c < idx.size(); ++c) {
        // The split triangles' corner c: its position and UV, and the frame of the quad corner it is.
        const std::size_t f = c / 6, v = idx[c], s = split.mesh.indices[c];
        const glm::vec3 p = split.mesh.positions[s];
        const glm::vec2 t = split.mesh.uvs[s];
        int k = 0;
        while (k < 4 && !(quads.mesh.positions[quads.mesh.indices[4 * f + std::size_t(k)]] == p &&
                          quads.mesh.uvs[quads.mesh.indices[4 * f + std::size_t(k)]] == t))
            ++k;
        REQUIRE(k < 4);
        const glm::vec4 expected = frames[4 * f + std::size_t(k)];
        bool ok = glm::vec3(pos[3 * v], pos[3 * v + 1], pos[3 * v + 2]) == p;
        ok = ok && glm::vec2(uv[2 * v], uv[2 * v + 1]) == glm::vec2(t.x, 1.0f - t.y);
        ok = ok && tan[4 * v + 3] == -expected.w;
        ok = ok && glm::length(glm::vec3(tan[4 * v], tan[4 * v + 1], tan[4 * v + 2]) - glm::vec3(expected)) < 1e-6f;
        bad += !ok;
    }
    CHECK(bad == 0);
    const std::string v = "node '" TSPACE_SOURCE_DIR "/tools/oracle/validate_gltf.mjs' '" + base + ".glb' >/dev/null";
    CHECK(std::system(v.c_str()) == 0);
}

TEST_CASE("glTF: the extension is read without case: OUT.GLB is the binary container, OUT.GLTF JSON") {
    test::TempDir dir;
    const std::string cli = std::string("'") + TSPACE_CLI + "' tangents '" TSPACE_SOURCE_DIR "/data/spot.obj' --method mikktspace -o '";
    for (const char* name : {"lower.glb", "upper.GLB", "mixed.Glb", "lower.gltf", "upper.GLTF"})
        REQUIRE(std::system((cli + (dir / name) + "'").c_str()) == 0);
    const std::string glb = test::slurp(dir / "lower.glb"), gltf = test::slurp(dir / "lower.gltf");
    CHECK(glb.compare(0, 4, "glTF") == 0);  // the GLB header's magic
    CHECK(gltf.compare(0, 1, "{") == 0);
    CHECK(test::slurp(dir / "upper.GLB") == glb);
    CHECK(test::slurp(dir / "mixed.Glb") == glb);
    CHECK(test::slurp(dir / "upper.GLTF") == gltf);
}

TEST_CASE("glTF: a failed write leaves no file") {
    test::TempDir dir;
    const std::string target = dir / "missing_dir/out.glb";
    const std::string cmd = std::string("'") + TSPACE_CLI + "' tangents '" TSPACE_SOURCE_DIR "/data/spot.obj' -o '" + target + "' 2>/dev/null";
    CHECK(std::system(cmd.c_str()) != 0);
    CHECK_FALSE(std::filesystem::exists(target));
    CHECK_FALSE(std::filesystem::exists(dir / "missing_dir"));
    // Failing after the file is written (the rename onto a folder that is in the way): the temporary goes too.
    std::filesystem::create_directories(dir / "taken.glb/inside");
    const tspace::GltfWriteResult r = tspace::write_gltf(dir / "taken.glb", test::lab_quad().view(), std::vector<glm::vec4>(6, glm::vec4(1, 0, 0, 1)).data());
    CHECK_FALSE(r.ok);
    CHECK(r.error == (dir / "taken.glb") + ": cannot write (" + std::strerror(EISDIR) + ")");
    CHECK(dir.entries_starting("taken.glb") == 1);  // the folder alone
}

// tinygltf's own file writer checks no write: until session 28 a .glb cut short by a full disk or a file-size
// limit was renamed into place, and write_gltf returned ok.
TEST_CASE("glTF: a write that finds no room is refused with the reason, and leaves no file") {
    test::TempDir dir;
    const test::Mesh torus = test::torus(24, 12);  // 325 vertices: a 23 KB .glb
    const std::vector<glm::vec4> frames(torus.indices.size(), glm::vec4(1, 0, 0, 1));
    for (const char* name : {"out.glb", "out.gltf"}) {
        CAPTURE(name);
        const std::string path = dir / name;
        tspace::GltfWriteResult r;
        {
            const FileSizeLimit limit(4096);
            r = tspace::write_gltf(path, torus.view(), frames.data());
        }
        CHECK_FALSE(r.ok);
        CHECK(r.error == path + ": write failed (" + std::strerror(EFBIG) + ")");
        CHECK(dir.entries_starting("out") == 0);
        // Without the limit the same call writes the whole file, which reads back.
        REQUIRE(tspace::write_gltf(path, torus.view(), frames.data()).ok);
        CHECK(std::filesystem::file_size(path) > 4096);
        test::GltfPrimitive g;
        CHECK(test::load_gltf(path, g));
        CHECK(g.indices.size() == torus.indices.size());
        std::filesystem::remove(path);
    }
}

TEST_CASE("glTF: a mesh glTF cannot hold is refused with what and where, before any file is written") {
    test::TempDir dir;
    const std::string path = dir / "out.glb";
    auto refusal = [&](const test::Mesh& m, std::size_t corners) {
        const std::vector<glm::vec4> frames(std::max<std::size_t>(corners, 1), glm::vec4(1, 0, 0, 1));
        tspace::MeshInput in = m.view();
        in.indices.count = corners;
        const tspace::GltfWriteResult r = tspace::write_gltf(path, in, frames.data());
        CHECK_FALSE(r.ok);
        CHECK(dir.entries_starting("out.glb") == 0);  // neither the file nor a temporary of it
        return r.error;
    };
    const test::Mesh quad = test::lab_quad();  // triangles (0, 1, 2) and (0, 2, 3)
    test::Mesh nan_position = quad, inf_uv = quad, stray = quad;
    nan_position.positions[2].y = std::numeric_limits<float>::quiet_NaN();
    inf_uv.uvs[3].x = std::numeric_limits<float>::infinity();
    stray.indices[4] = 4;
    CHECK(refusal(nan_position, 6) == path + ": vertex 2 (triangle 0) has a non-finite position");
    CHECK(refusal(inf_uv, 6) == path + ": vertex 3 (triangle 1) has a non-finite UV");
    CHECK(refusal(stray, 6) == path + ": triangle 1 has a vertex index out of range");
    CHECK(refusal(quad, 5) == path + ": 5 corners are not whole triangles");
    CHECK(tspace::write_gltf(path, quad.view(), nullptr).error == path + ": no tangents given");
    CHECK(refusal(quad, 0) == path + ": the mesh has no triangles (a glTF accessor cannot be empty)");
    // As one quad (corners 0 1 2 0 2 3 as faces of 4 and 2 corners, then of 4 and 3): faces named.
    const std::vector<glm::vec4> six(6, glm::vec4(1, 0, 0, 1));
    const std::uint8_t bad_sizes[2] = {4, 2}, short_sizes[2] = {4, 3};
    CHECK(tspace::write_gltf(path, quad.view(), six.data(), {bad_sizes, 2}).error ==
          path + ": face 1 has 2 corners (glTF output takes triangles and quads)");
    CHECK(tspace::write_gltf(path, quad.view(), six.data(), {short_sizes, 2}).error == path + ": the face sizes add up to 7 corners, the mesh has 6");
    const std::uint8_t quad_and_pair[1] = {4};
    tspace::MeshInput four = nan_position.view();
    four.indices.count = 4;
    CHECK(tspace::write_gltf(path, four, six.data(), {quad_and_pair, 1}).error == path + ": vertex 2 (face 0) has a non-finite position");
    CHECK_FALSE(std::filesystem::exists(path));
    // The same quad whole is written: four vertices (one frame each).
    const tspace::GltfWriteResult ok = tspace::write_gltf(path, quad.view(), six.data());
    CHECK(ok.ok);
    CHECK(ok.vertex_count == 4);
    CHECK(std::filesystem::exists(path));
}

TEST_CASE("weld: unique (position, normal, uv, tangent) -> remap + indices, split exactly where frames differ") {
    test::Mesh m = test::lab_quad();
    // Unindexed corners of the quad, frames equal except one corner of vertex 0.
    const test::Mesh corners = test::unindexed(m);
    std::vector<glm::vec4> frames(6, glm::vec4(1, 0, 0, 1));
    frames[3] = glm::vec4(1, 0, 0, -1);  // the second triangle's copy of vertex 0 is mirrored
    const tspace::WeldedVertices w = tspace::weld_corners(corners.view(), frames.data());
    CHECK(w.remap == std::vector<std::uint32_t>{0, 1, 2, 3, 5});
    CHECK(w.indices == std::vector<std::uint32_t>{0, 1, 2, 3, 2, 4});
    CHECK(w.ok());
}

TEST_CASE("weld_corners refuses what it cannot read: an index past the vertices, a missing stream or no tangents") {
    test::Mesh m = test::lab_quad();
    const std::vector<glm::vec4> frames(6, glm::vec4(1, 0, 0, 1));
    m.indices[4] = 1000000;  // triangle 1's second corner
    const tspace::WeldedVertices far = tspace::weld_corners(m.view(), frames.data());
    CHECK(far.status == tspace::Status::index_out_of_range);
    CHECK(far.bad_corner == 4);
    CHECK(far.remap.empty());
    CHECK(far.indices.empty());
    m = test::lab_quad();
    tspace::MeshInput no_normals = m.view();
    no_normals.normals.data = nullptr;
    CHECK(tspace::weld_corners(no_normals, frames.data()).status == tspace::Status::invalid_argument);
    CHECK(tspace::weld_corners(m.view(), nullptr).status == tspace::Status::invalid_argument);
    // No corners: nothing to weld, and nothing wrong.
    tspace::MeshInput none = m.view();
    none.indices.count = 0;
    const tspace::WeldedVertices empty = tspace::weld_corners(none, nullptr);
    CHECK(empty.ok());
    CHECK(empty.remap.empty());
}
