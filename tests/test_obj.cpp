// The OBJ adapter: unique (position, normal, uv) vertices, shapes in file order, generated normals, and bad
// input refused with the file and line named.
#include "support.hpp"
#include "fifo_feeder.hpp"
#include "run_process.hpp"
#include "temp_dir.hpp"

#include <tspace/obj.hpp>

#include <algorithm>
#include <clocale>
#include <cstdlib>
#include <random>
#include <sstream>
#include <streambuf>
#include <sys/stat.h>

namespace {
const char* kQuadObj =
    "# the lab's quad as two triangles sharing an edge\n"
    "v -1 1 0\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\n"
    "vt 0 1\nvt 0 0\nvt 1 0\nvt 1 1\n"
    "vn 0 0 1\n"
    "f 1/1/1 2/2/1 3/3/1\n"
    "f 1/1/1 3/3/1 4/4/1\n";

std::string load_error(const test::TempDir& dir, const std::string& text, bool require_uvs = true) {
    const std::string path = dir.file("bad.obj", text);
    tspace::ObjLoadOptions o;
    o.require_uvs = require_uvs;
    const tspace::ObjResult r = tspace::load_obj(path, o);
    CHECK_FALSE(r.ok);
    const std::string prefix = path + ":";
    CHECK(r.error.rfind(prefix, 0) == 0);  // every message starts with the file
    return r.error.substr(prefix.size());
}
}  // namespace

TEST_CASE("OBJ: the lab's quad loads as 4 unique vertices, 2 triangles, and gives T = (1,0,0)") {
    test::TempDir dir;
    const tspace::ObjResult r = tspace::load_obj(dir.file("quad.obj", kQuadObj));
    REQUIRE(r.ok);
    CHECK(r.mesh.positions.size() == 4);
    CHECK(r.mesh.triangle_count() == 2);
    CHECK(r.mesh.indices == std::vector<std::uint32_t>{0, 1, 2, 0, 2, 3});
    CHECK(r.mesh.face_lines == std::vector<std::uint32_t>{11, 12});
    CHECK(r.mesh.generated_normals == 0);
    const test::Result t = test::run(r.mesh.view(), {tspace::Method::fast});
    for (std::uint32_t v : t.indices) CHECK(t.tangents[v] == glm::vec4(1, 0, 0, 1));
}

TEST_CASE("OBJ: a position with two UVs becomes two vertices, shapes are concatenated in file order") {
    test::TempDir dir;
    const tspace::ObjResult r = tspace::load_obj(dir.file("two.obj",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nvt 0.5 0.5\nvn 0 0 1\n"
        "o first\nf 1/1/1 2/2/1 3/3/1\n"
        "o second\nf 1/4/1 3/3/1 2/2/1\n"));
    REQUIRE(r.ok);
    CHECK(r.mesh.shape_count == 2);
    CHECK(r.mesh.positions.size() == 4);  // vertex 1 appears with uv 1 and uv 4
    CHECK(r.mesh.indices == std::vector<std::uint32_t>{0, 1, 2, 3, 2, 1});
    CHECK(r.mesh.uvs[3] == glm::vec2(0.5f, 0.5f));
    CHECK(r.mesh.face_lines == std::vector<std::uint32_t>{10, 12});
}

TEST_CASE("OBJ: quads and polygons are triangulated (k corners -> k - 2 triangles) and keep their line") {
    test::TempDir dir;
    const tspace::ObjResult r = tspace::load_obj(dir.file("quad4.obj",
        "v -1 1 0\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nvt 0 1\nvt 0 0\nvt 1 0\nvt 1 1\nvn 0 0 1\n"
        "f 1/1/1 2/2/1 3/3/1 4/4/1\n"));
    REQUIRE(r.ok);
    CHECK(r.mesh.triangle_count() == 2);
    CHECK(r.mesh.face_lines == std::vector<std::uint32_t>{10, 10});
}

TEST_CASE("OBJ without triangulation: triangles and quads kept, a polygon of 5+ corners as the default load's triangles") {
    test::TempDir dir;
    // A triangle and a quad, then (group b) a convex pentagon, a convex hexagon and a quad, all in z = 0.
    const std::string path = dir.file("mixed.obj",
        "v 0 0 0\nv 1 0 0\nv 1.5 1 0\nv 0.5 1.6 0\nv -0.5 1 0\n"               // 1-5: the pentagon
        "v 3 0 0\nv 4 0 0\nv 4.5 1 0\nv 4 2 0\nv 3 2 0\nv 2.5 1 0\n"           // 6-11: the hexagon
        "v 6 0 0\nv 7 0 0\nv 7 1 0\nv 6 1 0\n"                                    // 12-15: quads, triangle
        "vt 0 0\nvn 0 0 1\n"
        "g a\nf 12/1/1 13/1/1 14/1/1\nf 12/1/1 13/1/1 14/1/1 15/1/1\n"
        "g b\nf 1/1/1 2/1/1 3/1/1 4/1/1 5/1/1\nf 6/1/1 7/1/1 8/1/1 9/1/1 10/1/1 11/1/1\nf 15/1/1 14/1/1 13/1/1 12/1/1\n");
    tspace::ObjLoadOptions keep;
    keep.triangulate = false;
    keep.require_uvs = false;
    const tspace::ObjResult kept = tspace::load_obj(path, keep);
    REQUIRE(kept.ok);
    const tspace::ObjMesh& m = kept.mesh;
    CHECK(m.face_sizes == std::vector<std::uint8_t>{3, 4, 3, 3, 3, 3, 3, 3, 3, 4});
    CHECK(m.face_lines == std::vector<std::uint32_t>{19, 20, 22, 22, 22, 23, 23, 23, 23, 24});
    CHECK(m.triangulated_polygons == 2);
    CHECK(m.indices.size() == 3 + 4 + 3 * 3 + 4 * 3 + 4);
    auto position = [&](const tspace::ObjMesh& mesh, std::size_t corner) { return mesh.positions[mesh.indices[corner]]; };
    // Triangles and quads keep the file's corners in the file's order.
    const std::vector<glm::vec3> quad = {{6, 0, 0}, {7, 0, 0}, {7, 1, 0}, {6, 1, 0}};
    for (std::size_t k = 0; k < 4; ++k) {
        CHECK(position(m, 3 + k) == quad[k]);
        CHECK(position(m, 28 + k) == quad[3 - k]);
    }
    // Each polygon's triangles are the ones the triangulating load gives it (its triangles 3-5 and 6-9, after
    // the triangle and the quad's two), corner for corner.
    tspace::ObjLoadOptions split_options;
    split_options.require_uvs = false;
    const tspace::ObjResult split = tspace::load_obj(path, split_options);
    REQUIRE(split.ok);
    REQUIRE(split.mesh.triangle_count() == 1 + 2 + 3 + 4 + 2);
    for (std::size_t c = 0; c < 21; ++c) CHECK(position(m, 7 + c) == position(split.mesh, 9 + c));
    // And they tile the polygon: the corners are its own, each triangle turns as the polygon does (counter-
    // clockwise), and their areas sum to its area (shoelace: pentagon 2.1, hexagon 3).
    auto area = [&](std::size_t c0) {
        const glm::vec3 a = position(m, c0), b = position(m, c0 + 1), c = position(m, c0 + 2);
        return 0.5 * (double(b.x - a.x) * double(c.y - a.y) - double(b.y - a.y) * double(c.x - a.x));
    };
    const std::vector<glm::vec3> pentagon_corners = {{0, 0, 0}, {1, 0, 0}, {1.5f, 1, 0}, {0.5f, 1.6f, 0}, {-0.5f, 1, 0}};
    double pentagon = 0.0, hexagon = 0.0;
    for (std::size_t t = 0; t < 3; ++t) {
        CHECK(area(7 + 3 * t) > 0.0);
        pentagon += area(7 + 3 * t);
        for (std::size_t k = 0; k < 3; ++k) {
            const glm::vec3 p = position(m, 7 + 3 * t + k);
            CHECK(std::find(pentagon_corners.begin(), pentagon_corners.end(), p) != pentagon_corners.end());
        }
    }
    for (std::size_t t = 0; t < 4; ++t) {
        CHECK(area(16 + 3 * t) > 0.0);
        hexagon += area(16 + 3 * t);
    }
    CHECK(pentagon == doctest::Approx(2.1).epsilon(1e-6));
    CHECK(hexagon == doctest::Approx(3.0).epsilon(1e-6));

    // tinyobjloader triangulates a group's faces where the group ends (here the 'o' at line 5), with the
    // positions read so far: it drops a quad using a later one (and reads a polygon's as 0). Such a face is
    // refused, at its line, wherever the file is triangulated; a kept quad needs no positions to be kept, unless
    // the file also has a polygon (its triangles come from the triangulating load, which must hold every face).
    const std::string late = dir.file("late.obj", "v 0 0 0\nv 1 0 0\nvt 0 0\nf 1/1 2/1 3/1 4/1\no b\nv 1 1 0\nv 0 1 0\nv 0.5 2 0\nf 1/1 2/1 3/1\n");
    const std::string late_message = late + ":4: face of 4 corners uses vertex 4, defined after the 'o' at line 5 ends its group, where "
                                            "tinyobjloader triangulates it (define vertices before the faces that use them)";
    CHECK(tspace::load_obj(late).error == late_message);
    const tspace::ObjResult late_kept = tspace::load_obj(late, keep);
    REQUIRE(late_kept.ok);
    CHECK(late_kept.mesh.face_sizes == std::vector<std::uint8_t>{4, 3});
    const std::string late_and_polygon = dir.file("late_and_5.obj", "v 0 0 0\nv 1 0 0\nvt 0 0\nf 1/1 2/1 3/1 4/1\no b\nv 1 1 0\nv 0 1 0\n"
                                                                   "v 0.5 2 0\nf 1/1 2/1 3/1 4/1 5/1\n");
    CHECK(tspace::load_obj(late_and_polygon, keep).error == late_and_polygon + late_message.substr(late.size()));
    const std::string late_pentagon = dir.file("late5.obj", "v 0 0 0\nv 1 0 0\nvt 0 0\nf 1/1 2/1 3/1 4/1 5/1\ng x\nv 1 1 0\nv 0 1 0\nv 0.5 2 0\n");
    CHECK(tspace::load_obj(late_pentagon, keep).error == late_pentagon + ":4: face of 5 corners uses vertex 5, defined after the 'g' at "
                                                                          "line 5 ends its group, where tinyobjloader triangulates it (define "
                                                                          "vertices before the faces that use them)");
    // A usemtl ends no group: no materials are read, so the material never changes, and tinyobjloader
    // triangulates at the end of the file, with every vertex read. (Until session 29 the scan ended a group at
    // every usemtl and refused this file.)
    const std::string usemtl_pentagon = dir.file("usemtl5.obj", "v 0 0 0\nv 1 0 0\nvt 0 0\nf 1/1 2/1 3/1 4/1 5/1\nusemtl x\nusemtl y\n"
                                                                 "v 1 1 0\nv 0.5 2 0\nv 0 1 0\n");
    const tspace::ObjResult through_usemtl = tspace::load_obj(usemtl_pentagon);
    REQUIRE(through_usemtl.ok);
    REQUIRE(through_usemtl.mesh.triangle_count() == 3);
    // Its triangles cover the convex pentagon (0,0) (1,0) (1,1) (0.5,2) (0,1): area 1 + 0.5. Read as 0, the
    // late positions would give less.
    float covered = 0.0f;
    for (std::size_t c = 0; c < 9; c += 3) {
        const glm::vec3 a = position(through_usemtl.mesh, c), b = position(through_usemtl.mesh, c + 1), d = position(through_usemtl.mesh, c + 2);
        covered += 0.5f * glm::length(glm::cross(b - a, d - a));
    }
    CHECK(covered == 1.5f);

    // A polygon tinyobjloader cannot split is refused here too, at its line.
    const std::string bad = dir.file("bad.obj", "v 1 1 202\nv 1 2 530\nv 2 0 0\nv 1 1 2\nv 5 0 0\nf 1 2 3\nf 1 2 3 4 5\n");
    const tspace::ObjResult refused = tspace::load_obj(bad, keep);
    CHECK_FALSE(refused.ok);
    CHECK(refused.error.rfind(bad + ":7: tinyobjloader triangulated 1 of 4 triangles", 0) == 0);
}

TEST_CASE("OBJ: missing normals are generated (area-weighted, per position) and counted") {
    test::TempDir dir;
    // A tent: two triangles meeting at the ridge x = 0 with slopes +-45 degrees.
    const tspace::ObjResult r = tspace::load_obj(dir.file("tent.obj",
        "v -1 0 0\nv 0 0 1\nv 0 1 1\nv 1 0 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
        "f 1/1 2/2 3/3\nf 2/2 4/4 3/3\n"));
    REQUIRE(r.ok);
    CHECK(r.mesh.generated_normals == 4);
    // Ridge vertices average the two faces' normals (-1,0,1)/sqrt2 and (1,0,1)/sqrt2 -> (0,0,1).
    CHECK(glm::length(r.mesh.normals[1] - glm::vec3(0, 0, 1)) < 1e-6f);
    CHECK(glm::length(r.mesh.normals[0] - glm::normalize(glm::vec3(-1, 0, 1))) < 1e-6f);
}

// What the scan's strtod said of a number (in the C locale, the program's own until it calls setlocale): the
// reference check_obj_number replaced, for every token it should read the same.
namespace {
tspace::detail::ObjNumber strtod_says(const std::string& token) {
    char* end = nullptr;
    const double x = std::strtod(token.c_str(), &end);
    if (token.empty() || end != token.c_str() + token.size()) return tspace::detail::ObjNumber::not_a_number;
    return std::isfinite(x) && std::fabs(x) <= 3.4028234663852886e38 ? tspace::detail::ObjNumber::ok : tspace::detail::ObjNumber::non_finite;
}
tspace::detail::ObjNumber check(const std::string& token) { return tspace::detail::check_obj_number(token.data(), token.data() + token.size()); }
}  // namespace

TEST_CASE("OBJ numbers: read as strtod reads decimals, without a locale, and hexadecimal floats refused") {
    using tspace::detail::ObjNumber;
    REQUIRE(std::strtod("1.5", nullptr) == 1.5);  // (the C locale: this test compares against it)
    // Random tokens of up to 8 characters from digits, signs, point and exponent letters (seeded): 200,000 of them,
    // each taken as strtod took it, finite, non-finite (beyond float's range) or not a number.
    std::mt19937 rng(27);
    const std::string alphabet = "0123456789+-.eE00119";  // (digits twice as likely)
    std::size_t numbers = 0;
    for (int i = 0; i < 200000; ++i) {
        std::string token(1 + rng() % 8, ' ');
        for (char& c : token) c = alphabet[rng() % alphabet.size()];
        const ObjNumber expected = strtod_says(token);
        numbers += expected != ObjNumber::not_a_number;
        if (check(token) != expected) FAIL_CHECK("token '" << token << "'");
    }
    CHECK(numbers > 20000);  // (the alphabet makes numbers often enough to test both sides)
    for (const char* token : {"1", "-1", "+1", "1.", ".5", "-.5", "+.5", "1e5", "1E-5", "1e+5", "007", "1e-400", "-1e-400", "4.9e-324",
                              "1e-99999999999999999999", "340282346638528859811704183484516925440", "3.4028234663852886e38",
                              "0e999", "1e", "e5", ".", "-", "+", "+-1", "--1", "1..2", "1.2.3", "1e5.5", "1,5", "inf", "-inf", "+inf",
                              "INF", "Infinity", "nan", "-nan", "NaN", "nan(7)", "1e999", "-1e999", "1e39", "3.4028235e38",
                              "1e99999999999999999999", "123456789012345678901234567890123456789012"})
        CHECK_MESSAGE(check(token) == strtod_says(token), "token '" << token << "'");
    // Where the two part: strtod reads C99's hexadecimal floats, which tinyobjloader reads as the 0 before the x.
    CHECK(strtod_says("0x10") == ObjNumber::ok);
    CHECK(check("0x10") == ObjNumber::not_a_number);
    CHECK(check("0x1p3") == ObjNumber::not_a_number);
    test::TempDir dir;
    CHECK(load_error(dir, "v 0 0 0\nv 0x10 0 0\n") == "2: vertex position: not a number '0x10'");
    CHECK(load_error(dir, "v 0 0 0\nvt 1,5 0\n") == "2: texture coordinate: not a number '1,5'");
}

// Face indices as strtol read them: a sign, digits, LONG_MAX or LONG_MIN beyond long's range.
TEST_CASE("OBJ: face indices with a sign and beyond long's range, and indices that point forward") {
    test::TempDir dir;
    const tspace::ObjResult plus = tspace::load_obj(dir.file("plus.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf +1/+1 +2/1 -1/-1\n"));
    REQUIRE(plus.ok);
    CHECK(plus.mesh.positions == std::vector<glm::vec3>{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
    CHECK(load_error(dir, "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 99999999999999999999/1\n") ==
          "5: face: vertex index 9223372036854775807 out of range (3 vertices)");
    CHECK(load_error(dir, "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 -99999999999999999999/1\n") ==
          "5: face: relative index -9223372036854775808 before the first element");
    CHECK(load_error(dir, "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 +-3/1\n") == "5: face: bad index in corner '+-3/1'");
    // A face may use vertices defined after it; only the file's end says whether an index is out of range, and
    // the first such corner in the file is named, whatever came in range later.
    const tspace::ObjResult forward = tspace::load_obj(dir.file("forward.obj", "vt 0 0\nvt 1 0\nf 1/1 2/2 3/1\nv 0 0 0\nv 1 0 0\nv 0 1 0\n"));
    REQUIRE(forward.ok);
    CHECK(forward.mesh.positions == std::vector<glm::vec3>{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
    CHECK(forward.mesh.face_lines == std::vector<std::uint32_t>{3});
    CHECK(load_error(dir, "vt 0 0\nf 1/1 2/1 3/2\nf 1/1 2/1 4/1\nvt 1 1\nv 0 0 0\nv 1 0 0\nv 0 1 0\n") ==
          "3: face: vertex index 4 out of range (3 vertices)");
    CHECK(load_error(dir, "vt 0 0\nf 1/1 2/1 3/3\nf 1/1 2/1 4/1\nv 0 0 0\nv 1 0 0\nv 0 1 0\n") ==
          "2: face: texture coordinate index 3 out of range (1 defined)");
}

// A program that has called setlocale (a Qt application does, with the user's locale) must read the same
// file: under a locale whose decimal point is a comma, strtod reads "1.5" as 1 and stops at the point, so the
// scan refused every file with a decimal in it as "not a number '1.5'". de_DE is compiled here with localedef
// (from Debian's locales package, which tools/setup.sh installs) into the test's own folder, named by LOCPATH.
TEST_CASE("OBJ: a file reads the same under a locale whose decimal point is a comma") {
    test::TempDir dir;
    const test::Run made = test::run_process(dir, "localedef", "-i de_DE -f UTF-8 '" + (dir / "de_DE.UTF-8") + "'");
    REQUIRE_MESSAGE(made.exit_code == 0, made.err);
    const char* const old_path = std::getenv("LOCPATH");
    const std::string saved_path = old_path ? old_path : "";
    ::setenv("LOCPATH", dir.path.c_str(), 1);
    REQUIRE(std::setlocale(LC_ALL, "de_DE.UTF-8") != nullptr);
    const double strtod_reads = std::strtod("1.5", nullptr);
    const tspace::ObjResult r = tspace::load_obj(dir.file("decimals.obj", "v 0 0 0\nv 1.5 0 0\nv 0 1.25 0\nvt 0 0\nvt 0.5 0\nvt 0 0.75\n"
                                                                           "vn 0 0 1\nf 1/1/1 2/2/1 3/3/1\n"));
    std::setlocale(LC_ALL, "C");
    if (old_path) ::setenv("LOCPATH", saved_path.c_str(), 1); else ::unsetenv("LOCPATH");
    CHECK(strtod_reads == 1.0);  // (the locale was in force: strtod stopped at the point)
    REQUIRE_MESSAGE(r.ok, r.error);
    CHECK(r.mesh.positions == std::vector<glm::vec3>{{0, 0, 0}, {1.5f, 0, 0}, {0, 1.25f, 0}});
    CHECK(r.mesh.uvs == std::vector<glm::vec2>{{0, 0}, {0.5f, 0}, {0, 0.75f}});
}

// The unique-triple table grows from 1024 slots as it fills: a 40 x 40 grid of quads (1681 triples, each used by
// up to six corners) takes it through two doublings.
TEST_CASE("OBJ: a grid's 1681 unique vertices in first-use order, each corner on its own") {
    std::string text;
    for (int j = 0; j <= 40; ++j)
        for (int i = 0; i <= 40; ++i) text += "v " + std::to_string(i) + " " + std::to_string(j) + " " + std::to_string(i * j) + "\n";
    for (int j = 0; j <= 40; ++j)
        for (int i = 0; i <= 40; ++i) text += "vt " + std::to_string(i) + " " + std::to_string(j) + "\n";
    text += "vn 0 0 1\n";
    std::vector<int> corner_position;  // per triangle corner: the OBJ position (0-based)
    for (int j = 0; j < 40; ++j)
        for (int i = 0; i < 40; ++i) {
            const int a = j * 41 + i, b = a + 1, c = a + 42, d = a + 41;
            for (int v : {a, b, c, a, c, d}) corner_position.push_back(v);
            const auto corner = [](int v) { return std::to_string(v + 1) + "/" + std::to_string(v + 1) + "/1"; };
            text += "f " + corner(a) + " " + corner(b) + " " + corner(c) + "\nf " + corner(a) + " " + corner(c) + " " + corner(d) + "\n";
        }
    test::TempDir dir;
    const tspace::ObjResult r = tspace::load_obj(dir.file("grid.obj", text));
    REQUIRE(r.ok);
    CHECK(r.mesh.positions.size() == 1681);
    REQUIRE(r.mesh.indices.size() == corner_position.size());
    std::uint32_t next = 0;  // first-use order: each new vertex is the next rank
    bool all_match = true, first_use = true;
    for (std::size_t c = 0; c < corner_position.size(); ++c) {
        const int v = corner_position[c];
        const std::uint32_t got = r.mesh.indices[c];
        all_match = all_match && r.mesh.positions[got] == glm::vec3(v % 41, v / 41, (v % 41) * (v / 41)) &&
                    r.mesh.uvs[got] == glm::vec2(v % 41, v / 41);
        first_use = first_use && got <= next;
        next += got == next;
    }
    CHECK(all_match);
    CHECK(first_use);
    CHECK(next == 1681);
}

TEST_CASE("OBJ: bad input is refused with the file and the line") {
    test::TempDir dir;
    CHECK(tspace::load_obj(dir / "does_not_exist.obj").error == (dir / "does_not_exist.obj") + ": cannot open file");
    // A directory opens as a stream that reads nothing; it must not pass for an empty mesh ("no faces").
    CHECK(tspace::load_obj(dir.path.string()).error == dir.path.string() + ": is a directory, not an OBJ file");
    CHECK(load_error(dir, "v 0 0 0\nv nan 0 0\n") == "2: vertex position: non-finite number 'nan'");
    CHECK(load_error(dir, "v 0 0 0\nv 1e999 0 0\n") == "2: vertex position: non-finite number '1e999'");
    CHECK(load_error(dir, "v 0 0 0\nvt inf 0\n") == "2: texture coordinate: non-finite number 'inf'");
    CHECK(load_error(dir, "v 0 0\n") == "1: vertex position: missing coordinate");
    CHECK(load_error(dir, "v 0 0 x\n") == "1: vertex position: not a number 'x'");
    CHECK(load_error(dir, "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 4/1\n") == "5: face: vertex index 4 out of range (3 vertices)");
    CHECK(load_error(dir, "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/2 3/1\n") == "5: face: texture coordinate index 2 out of range (1 defined)");
    CHECK(load_error(dir, "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\nf 1/1/1 2/1/2 3/1/1\n") == "6: face: normal index 2 out of range (1 defined)");
    CHECK(load_error(dir, "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 0/1 2/1 3/1\n") == "5: face: index 0 (OBJ indices start at 1)");
    CHECK(load_error(dir, "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf -4/1 2/1 3/1\n") == "5: face: relative index -4 before the first element");
    CHECK(load_error(dir, "v 0 0 0\nv 1 0 0\nvt 0 0\nf 1/1 2/1\n") == "4: face with 2 corners (at least 3 needed)");
    CHECK(load_error(dir, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n") == "4: face without texture coordinates (tangents need UVs)");
    CHECK(load_error(dir, "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/x 3/1\n") == "5: face: bad index in corner '2/x'");
    // Found by fuzzing (fuzz/regressions/obj_cli): a corner "2/ 1" that tinyobjloader reads differently.
    CHECK(load_error(dir, "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/ 1 3/1\n") == "5: face: bad index in corner '2/'");
    // A backslash continuing a face on the next line (some exporters write one) is named as that.
    CHECK(load_error(dir, "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 \\\n3/1\n") ==
          "5: face: bad index in corner '\\' (a line continuation: write each face on one line)");
    // Found by fuzzing (fuzz/regressions/obj_cli/lone_cr_face.obj): a lone CR ends a line for tinyobjloader,
    // so the face after it must be checked too; CRLF files keep their line numbers.
    CHECK(load_error(dir, "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/1\rf 1/1 2/1 9/1\n") == "6: face: vertex index 9 out of range (3 vertices)");
    CHECK(load_error(dir, "v 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nvt 0 0\r\nf 1/1 2/1 4/1\r\n") == "5: face: vertex index 4 out of range (3 vertices)");
    // Found by fuzzing (fuzz/regressions/obj_cli/zero_e530.obj): tinyobjloader reads "0e530", which is 0 and
    // passes the scan's strtod, as NaN (0 x 5^530 = 0 x Inf); its values are checked too, named by their line.
    const std::string nan_read = ": tinyobjloader reads one of its numbers as NaN or Inf (as it does 0e530, which is 0)";
    CHECK(load_error(dir, "v 0 0 0\nv 1 0 0\nv 0 1 0e530\nvt 0 0\nf 1/1 2/1 3/1\n") == "3: vertex position" + nan_read);
    CHECK(load_error(dir, "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 0e999 1\nf 1/1 2/2 3/1\n") == "5: texture coordinate" + nan_read);
    CHECK(load_error(dir, "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\nvn 0e530 0 1\nf 1/1/1 2/1/1 3/1/1\n") == "6: vertex normal" + nan_read);
    // A non-planar pentagon tinyobjloader cannot triangulate (it would drop it silently).
    const std::string pent = load_error(dir, "v 1 1 202\nv 1 2 530\nv 2 0 0\nv 1 1 2\nv 5 0 0\nf 1 2 3 4 5\n", false);
    CHECK(pent.rfind("6: tinyobjloader triangulated 0 of 3 triangles", 0) == 0);
    const tspace::ObjResult empty = tspace::load_obj(dir.file("empty.obj", "# nothing\nv 0 0 0\n"));
    CHECK(empty.error == (dir / "empty.obj") + ": no faces");
}

TEST_CASE("OBJ: a UTF-8 byte-order mark is skipped: the same mesh, the same line numbers") {
    test::TempDir dir;
    const std::string bom = "\xEF\xBB\xBF";
    const tspace::ObjResult plain = tspace::load_obj(dir.file("plain.obj", kQuadObj));
    const tspace::ObjResult marked = tspace::load_obj(dir.file("marked.obj", bom + kQuadObj));
    REQUIRE(plain.ok);
    REQUIRE(marked.ok);
    CHECK(marked.mesh.positions == plain.mesh.positions);
    CHECK(marked.mesh.uvs == plain.mesh.uvs);
    CHECK(marked.mesh.normals == plain.mesh.normals);
    CHECK(marked.mesh.indices == plain.mesh.indices);
    // The comment, 4 v, 4 vt and a vn line come first: the faces are lines 11 and 12 either way.
    CHECK(marked.mesh.face_lines == std::vector<std::uint32_t>{11, 12});
    CHECK(plain.mesh.face_lines == marked.mesh.face_lines);
    // The mark before a first line that is a vertex (it used to hide that vertex: "index 3 out of range").
    CHECK(tspace::load_obj(dir.file("first.obj", bom + "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/1\n")).ok);
    CHECK(load_error(dir, bom + "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 4/1\n") == "5: face: vertex index 4 out of range (3 vertices)");
    // Only a whole mark at the very start is one: two bytes of it are an unknown statement, as before.
    CHECK(load_error(dir, "\xEF\xBBv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/1\n") == "5: face: vertex index 3 out of range (2 vertices)");
}

namespace {
// A file rewritten in place while it is read (an exporter saving over it as a watcher starts tspace on it),
// as a stream: read to its end, it holds `before`; a reader that then seeks back reads `after`, as a second
// read of the rewritten file would.
class RewrittenBetweenReads : public std::streambuf {
public:
    RewrittenBetweenReads(std::string before, std::string after) : text_{std::move(before), std::move(after)} { show(0); }
    int reads_to_end() const { return reads_to_end_; }

protected:
    int_type underflow() override {
        if (gptr() < egptr()) return traits_type::to_int_type(*gptr());
        if (!at_end_) ++reads_to_end_;
        at_end_ = true;
        return traits_type::eof();
    }
    pos_type seekoff(off_type off, std::ios_base::seekdir dir, std::ios_base::openmode) override {
        const off_type at = dir == std::ios_base::beg ? off : dir == std::ios_base::cur ? gptr() - eback() + off : egptr() - eback() + off;
        if (at_end_) current_ = 1;  // the file was rewritten before this reader came back
        if (at < 0 || at > off_type(text_[current_].size())) return pos_type(off_type(-1));
        at_end_ = false;
        show(at);
        return pos_type(at);
    }
    pos_type seekpos(pos_type pos, std::ios_base::openmode which) override { return seekoff(off_type(pos), std::ios_base::beg, which); }

private:
    void show(off_type at) {
        char* const p = text_[current_].data();
        setg(p, p + at, p + text_[current_].size());
    }
    std::string text_[2];
    int current_ = 0, reads_to_end_ = 0;
    bool at_end_ = false;
};
}  // namespace

// Until session 28 the scan read the file, then tinyobjloader read it again: a file rewritten in between reached
// tinyobjloader unchecked (other numbers than the scan had checked; indices past its arrays, which the mesh
// then read: ASan's heap-buffer-overflow). Now its bytes are read once, and both read those.
TEST_CASE("OBJ: the scan and tinyobjloader read one copy of the bytes, even of a file rewritten between two reads") {
    const std::string before = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n";
    {  // the stream does what it says: read twice, it gives `before`, then `after`
        RewrittenBetweenReads buf(before, "v 5 5 5\n");
        std::istream in(&buf);
        std::stringstream first, second;
        first << in.rdbuf();
        in.clear();
        in.seekg(0);
        second << in.rdbuf();
        CHECK(first.str() == before);
        CHECK(second.str() == "v 5 5 5\n");
        CHECK(buf.reads_to_end() == 2);
    }
    const std::string moved = "v 0 0 0\nv 2 0 0\nv 0 2 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n";  // other numbers
    const std::string stray = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 9/3\n";  // past its 3 vertices
    const std::string nan = "v 0 0 0\nv nan 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n";
    for (const std::string& after : {moved, stray, nan}) {
        CAPTURE(after);
        RewrittenBetweenReads buf(before, after);
        std::istream in(&buf);
        const tspace::ObjResult r = tspace::load_obj(in, "rewritten.obj");
        REQUIRE(r.ok);
        CHECK(r.mesh.positions == std::vector<glm::vec3>{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
        CHECK(r.mesh.uvs == std::vector<glm::vec2>{{0, 0}, {1, 0}, {0, 1}});
        CHECK(r.mesh.indices == std::vector<std::uint32_t>{0, 1, 2});
        CHECK(buf.reads_to_end() == 1);
    }
}

TEST_CASE("OBJ: a pipe (a FIFO, /dev/stdin) loads as the file does, though it cannot be read twice") {
    test::TempDir dir;
    const tspace::ObjResult from_file = tspace::load_obj(dir.file("quad.obj", kQuadObj));
    REQUIRE(from_file.ok);
    const std::string fifo = dir / "quad_pipe.obj";
    tspace::ObjResult from_pipe;
    {
        test::FifoFeeder feeder(fifo, std::string("\xEF\xBB\xBF") + kQuadObj);  // with a byte-order mark, as a pipe may carry
        REQUIRE(feeder.made());
        from_pipe = tspace::load_obj(fifo);
    }
    REQUIRE(from_pipe.ok);  // (it said "no faces": the second reader found the pipe drained)
    CHECK(from_pipe.mesh.positions == from_file.mesh.positions);
    CHECK(from_pipe.mesh.normals == from_file.mesh.normals);
    CHECK(from_pipe.mesh.uvs == from_file.mesh.uvs);
    CHECK(from_pipe.mesh.indices == from_file.mesh.indices);
    CHECK(from_pipe.mesh.face_lines == from_file.mesh.face_lines);
    // Any std::istream, from where it stands: here past a header of the caller's own.
    std::istringstream memory(std::string("not OBJ\n") + kQuadObj);
    memory.seekg(8);
    const tspace::ObjResult from_memory = tspace::load_obj(memory, "memory.obj");
    REQUIRE(from_memory.ok);
    CHECK(from_memory.mesh.indices == from_file.mesh.indices);
    CHECK(from_memory.mesh.positions == from_file.mesh.positions);
    CHECK(from_memory.mesh.face_lines == from_file.mesh.face_lines);  // lines counted from there
    // Errors name the pipe and the line as they would a file's.
    {
        test::FifoFeeder feeder(dir / "bad_pipe.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 9/1\n");
        REQUIRE(feeder.made());
        CHECK(tspace::load_obj(dir / "bad_pipe.obj").error == (dir / "bad_pipe.obj") + ":5: face: vertex index 9 out of range (3 vertices)");
    }
    {
        test::FifoFeeder feeder(dir / "empty_pipe.obj", "");
        REQUIRE(feeder.made());
        CHECK(tspace::load_obj(dir / "empty_pipe.obj").error == (dir / "empty_pipe.obj") + ": no faces");
    }
}

TEST_CASE("OBJ: no material file is read: an mtllib naming a FIFO no one writes, a device or a folder loads at once") {
    // Tangents need no materials, and an mtllib line names any file at all. Until session 29 tinyobjloader's
    // material reader opened it: `mtllib /dev/zero` was read until memory ran out (a std::bad_alloc under a
    // 1 GB limit), and a FIFO with no writer blocked the load for good.
    test::TempDir dir;
    REQUIRE(::mkfifo((dir / "materials.mtl").c_str(), 0600) == 0);
    std::filesystem::create_directory(dir / "folder.mtl");
    const std::string body = std::string(kQuadObj) + "usemtl brick\n";
    const tspace::ObjResult plain = tspace::load_obj(dir.file("plain.obj", body));
    REQUIRE(plain.ok);
    for (const char* line : {"mtllib materials.mtl", "mtllib folder.mtl", "mtllib missing.mtl", "mtllib a.mtl materials.mtl"}) {
        CAPTURE(line);
        const tspace::ObjResult r = tspace::load_obj(dir.file("m.obj", std::string(line) + "\n" + body));
        REQUIRE(r.ok);
        CHECK(r.mesh.positions == plain.mesh.positions);
        CHECK(r.mesh.indices == plain.mesh.indices);
        CHECK(r.mesh.face_lines[0] == plain.mesh.face_lines[0] + 1);
    }
}

TEST_CASE("OBJ: faces without UVs are accepted when UVs are not required, and counted") {
    test::TempDir dir;
    tspace::ObjLoadOptions o;
    o.require_uvs = false;
    const tspace::ObjResult r = tspace::load_obj(dir.file("nouv.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"), o);
    REQUIRE(r.ok);
    CHECK(r.mesh.corners_without_uvs == 3);
    CHECK(r.mesh.uvs[0] == glm::vec2(0.0f));
}

TEST_CASE("OBJ: negative (relative) indices resolve against what was read so far") {
    test::TempDir dir;
    const tspace::ObjResult r = tspace::load_obj(dir.file("rel.obj",
        "v -1 1 0\nv -1 -1 0\nv 1 -1 0\nvt 0 1\nvt 0 0\nvt 1 0\nvn 0 0 1\nf -3/-3/-1 -2/-2/-1 -1/-1/-1\n"));
    REQUIRE(r.ok);
    CHECK(r.mesh.positions[2] == glm::vec3(1, -1, 0));
    CHECK(r.mesh.uvs[1] == glm::vec2(0, 0));
}
