// The tspace command-line tool, run as a process: output format and order, --time, inspect, and failures
// that exit non-zero with one line on stderr and leave no output file.
#include "support.hpp"
#include "run_process.hpp"

#include <filesystem>

namespace {

using test::Run;
using test::slurp;

Run cli(const test::TempDir& dir, const std::string& args) { return test::run_process(dir, TSPACE_CLI, args); }

std::size_t count_lines(const std::string& s) { return std::size_t(std::count(s.begin(), s.end(), '\n')); }

const char* kMirroredStrip =
    "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 1 0\nv 1 1 0\nv 2 1 0\n"
    "vt 0 0\nvt 1 0\nvt 0 1\nvt 1 1\nvn 0 0 1\n"
    "f 1/1/1 2/2/1 5/4/1\nf 1/1/1 5/4/1 4/3/1\nf 2/2/1 3/1/1 6/3/1\nf 2/2/1 6/3/1 5/4/1\n";

}  // namespace

TEST_CASE("cli tangents: one 'x y z w' line per corner in OBJ face order, signs as MikkTSpace") {
    test::TempDir dir;
    const std::string out = dir / "spot.txt";
    for (const char* method : {"flat", "fast", "quality"}) {
        CAPTURE(method);
        const Run r = cli(dir, std::string("tangents '" TSPACE_SOURCE_DIR "/data/spot.obj' -o '") + out + "' --method " + method);
        REQUIRE(r.exit_code == 0);
        CHECK(r.err.empty());
        const std::vector<glm::vec4> ours = test::read_corner_tangents(out);
        const std::vector<glm::vec4> mikk = test::read_corner_tangents(TSPACE_SOURCE_DIR "/data/spot.mikk.txt");
        REQUIRE(ours.size() == 17568);  // 5856 triangles
        REQUIRE(mikk.size() == ours.size());
        std::size_t mismatched = 0;
        for (std::size_t c = 0; c < ours.size(); ++c) mismatched += ours[c].w != mikk[c].w;
        CHECK(mismatched == 0);
    }
    // 9 significant digits: every value reads back as the float it was.
    const Run r = cli(dir, std::string("tangents '" TSPACE_SOURCE_DIR "/data/spot.obj' -o '") + out + "'");
    REQUIRE(r.exit_code == 0);
    const std::string first = slurp(out).substr(0, slurp(out).find('\n'));
    CHECK(first == "0.14263162 0.176211804 -0.973963857 1");
}

TEST_CASE("cli tangents: mirrored UVs give w = -1 on the mirrored half") {
    test::TempDir dir;
    const std::string in = dir.file("strip.obj", kMirroredStrip), out = dir / "strip.txt";
    REQUIRE(cli(dir, "tangents '" + in + "' -o '" + out + "' --method fast").exit_code == 0);
    const std::vector<glm::vec4> t = test::read_corner_tangents(out);
    REQUIRE(t.size() == 12);
    for (std::size_t c = 0; c < 6; ++c) CHECK(t[c] == glm::vec4(1, 0, 0, 1));
    for (std::size_t c = 6; c < 12; ++c) CHECK(t[c] == glm::vec4(-1, 0, 0, -1));
}

TEST_CASE("cli tangents --time: one 'time: <ms> ms' line on stderr") {
    test::TempDir dir;
    const Run r = cli(dir, "tangents '" TSPACE_SOURCE_DIR "/data/spot.obj' -o '" + (dir / "t.txt") + "' --time --method fast");
    REQUIRE(r.exit_code == 0);
    CHECK(count_lines(r.err) == 1);
    CHECK(r.err.rfind("time: ", 0) == 0);
    CHECK(r.err.find(" ms\n") != std::string::npos);
    CHECK(std::stod(r.err.substr(6)) > 0.0);
}

TEST_CASE("cli inspect: the mesh report") {
    test::TempDir dir;
    const Run r = cli(dir, "inspect '" + dir.file("strip.obj", kMirroredStrip) + "' --method fast");
    REQUIRE(r.exit_code == 0);
    CHECK(r.out.find("vertices: 6 (unique position/normal/uv)\n") != std::string::npos);
    CHECK(r.out.find("triangles: 4\n") != std::string::npos);
    CHECK(r.out.find("uv-degenerate triangles: 0\n") != std::string::npos);
    CHECK(r.out.find("position-degenerate triangles: 0\n") != std::string::npos);
    CHECK(r.out.find("mirrored triangles: 2 (negative UV area)\n") != std::string::npos);
    CHECK(r.out.find("vertices split at mirror seams: 2\n") != std::string::npos);
    CHECK(r.out.find("fallback frames: 0\n") != std::string::npos);
    CHECK(r.out.find("normals: from the file\n") != std::string::npos);

    const Run s = cli(dir, "inspect '" TSPACE_SOURCE_DIR "/data/spot.obj'");
    REQUIRE(s.exit_code == 0);
    CHECK(s.out.find("triangles: 5856\n") != std::string::npos);
    CHECK(s.out.find("vertices: 3225 ") != std::string::npos);

    const Run g = cli(dir, "inspect '" + dir.file("deg.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n"
                                                             "f 1/1 2/2 3/3\nf 2/2 4/2 3/2\nf 1/1 1/2 2/3\n") + "'");
    REQUIRE(g.exit_code == 0);
    CHECK(g.out.find("uv-degenerate triangles: 1\n") != std::string::npos);
    CHECK(g.out.find("position-degenerate triangles: 1\n") != std::string::npos);
    CHECK(g.out.find("normals: generated for 7 vertices") != std::string::npos);
}

TEST_CASE("cli failures: non-zero exit, one clear line on stderr, no output file") {
    test::TempDir dir;
    const std::string out = dir / "out.txt";
    struct Case { std::string args, message; };
    const std::string bad = dir.file("bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 9/1\n");
    const std::string nouv = dir.file("nouv.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    const Case cases[] = {
        {"tangents '" + (dir / "missing.obj") + "' -o '" + out + "'", "tspace: " + (dir / "missing.obj") + ": cannot open file\n"},
        {"tangents '" + bad + "' -o '" + out + "'", "tspace: " + bad + ":5: face: vertex index 9 out of range (3 vertices)\n"},
        {"tangents '" + nouv + "' -o '" + out + "'", "tspace: " + nouv + ":4: face without texture coordinates (tangents need UVs)\n"},
        {"tangents '" + bad + "'", "tspace: tangents: missing -o OUT.txt\n"},
        {"tangents '" + bad + "' -o '" + out + "' --method best", "tspace: unknown method 'best' (flat, fast, quality, mikktspace)\n"},
        {"tangents '" + bad + "' -o '" + out + "' --frobnicate", "tspace: unknown option '--frobnicate'\n"},
        {"tangents '" TSPACE_SOURCE_DIR "/data/spot.obj' -o '" + (dir / "no/such/dir/out.txt") + "'", ""},
        {"", "tspace: missing command (tangents, inspect or normalmap); see tspace --help\n"},
        {"frobnicate x", "tspace: unknown command 'frobnicate'; see tspace --help\n"},
    };
    for (const Case& c : cases) {
        CAPTURE(c.args);
        const Run r = cli(dir, c.args);
        CHECK(r.exit_code != 0);
        CHECK(count_lines(r.err) == 1);
        if (!c.message.empty()) CHECK(r.err == c.message);
        CHECK_FALSE(std::filesystem::exists(out));
        CHECK_FALSE(std::filesystem::exists(out + ".tmp"));
    }
}

TEST_CASE("cli tangents on every hard case: valid frames for flat/fast/quality, the reference's bits for mikktspace") {
    test::TempDir dir;
    std::size_t cases = 0;
    for (const auto& entry : std::filesystem::directory_iterator(TSPACE_TEST_DATA)) {
        const std::string path = entry.path().string();
        if (entry.path().extension() != ".obj" || entry.path().filename().string().rfind("hard_", 0) != 0) continue;
        ++cases;
        CAPTURE(path);
        const std::vector<glm::vec4> ref = test::read_corner_tangents(path.substr(0, path.size() - 4) + ".mikk.txt");
        for (const char* method : {"flat", "fast", "quality", "mikktspace"}) {
            CAPTURE(method);
            const std::string out = dir / "out.txt";
            const Run r = cli(dir, "tangents '" + path + "' -o '" + out + "' --method " + method);
            REQUIRE(r.exit_code == 0);
            const std::vector<glm::vec4> t = test::read_corner_tangents(out);
            REQUIRE(t.size() == ref.size());
            for (std::size_t c = 0; c < t.size(); ++c) {
                if (std::string(method) == "mikktspace") {
                    CHECK(t[c] == ref[c]);  // 9 significant digits: the exact floats
                    continue;
                }
                CHECK(std::abs(glm::length(glm::dvec3(glm::vec3(t[c]))) - 1.0) <= 2e-6);  // printed to 9 digits
                CHECK((t[c].w == 1.0f || t[c].w == -1.0f));
            }
        }
    }
    CHECK(cases >= 15);
}

TEST_CASE("cli --help and --version") {
    test::TempDir dir;
    const Run h = cli(dir, "--help");
    CHECK(h.exit_code == 0);
    CHECK(h.out.find("tspace tangents IN.obj -o OUT.txt") != std::string::npos);
    const Run v = cli(dir, "--version");
    CHECK(v.exit_code == 0);
    CHECK(v.out == "tspace 0.1.0\n");
}
