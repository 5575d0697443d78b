// Not a test: writes the generated test meshes as OBJ into a folder (default tests/data); tools/make_fixtures.sh then
// runs the MikkTSpace oracle on each to produce NAME.mikk.txt beside it.
#define DOCTEST_CONFIG_DISABLE
#include "../tests/hard_cases.hpp"

#include <tspace/obj.hpp>

#include <cstdio>

int main(int argc, char** argv) {
    const std::string dir = argc > 1 ? argv[1] : TSPACE_TEST_DATA;
    std::vector<std::pair<std::string, test::Mesh>> meshes = test::hard_cases();
    meshes.emplace_back("torus_32x16_jitter", test::torus(32, 16, 0.3));
    meshes.emplace_back("sphere_32x16_jitter", test::sphere(32, 16, 0.3));
    for (const auto& [name, mesh] : meshes) {
        const std::string path = dir + "/" + name + ".obj";
        if (!test::write_obj(mesh, path)) { std::fprintf(stderr, "cannot write %s\n", path.c_str()); return 1; }
        std::printf("%s\n", path.c_str());
    }
    // spot_quadrangulated split the way MikkTSpace splits quads (shorter UV diagonal; a tie takes the
    // shorter position diagonal, else 0-2), with the loader's generated normals written out: the oracle's
    // answer for these triangles is what the quad path must reproduce.
    tspace::ObjLoadOptions keep;
    keep.triangulate = false;
    const tspace::ObjResult quads = tspace::load_obj(dir + "/spot_quadrangulated.obj", keep);
    if (!quads.ok) { std::fprintf(stderr, "%s\n", quads.error.c_str()); return 1; }
    test::Mesh split;
    const tspace::ObjMesh& q = quads.mesh;
    auto d2 = [](glm::vec2 a, glm::vec2 b) { const glm::vec2 d = b - a; return d.x * d.x + d.y * d.y; };
    auto p2 = [](glm::vec3 a, glm::vec3 b) { const glm::vec3 d = b - a; return d.x * d.x + d.y * d.y + d.z * d.z; };
    for (std::size_t f = 0; f < q.face_sizes.size(); ++f) {
        const std::uint32_t* c = &q.indices[4 * f];
        const float uv02 = d2(q.uvs[c[0]], q.uvs[c[2]]), uv13 = d2(q.uvs[c[1]], q.uvs[c[3]]);
        const bool diag02 = uv02 < uv13 || (!(uv13 < uv02) && !(p2(q.positions[c[1]], q.positions[c[3]]) < p2(q.positions[c[0]], q.positions[c[2]])));
        const int order[2][6] = {{0, 1, 3, 1, 2, 3}, {0, 1, 2, 0, 2, 3}};
        for (int k : order[diag02]) {
            split.positions.push_back(q.positions[c[k]]);
            split.normals.push_back(q.normals[c[k]]);
            split.uvs.push_back(q.uvs[c[k]]);
        }
    }
    const std::string split_path = dir + "/spot_quadrangulated_split.obj";
    if (!test::write_obj(split, split_path)) return 1;
    std::printf("%s\n", split_path.c_str());
    return 0;
}
