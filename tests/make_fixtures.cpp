// Writes the generated test meshes as OBJ into a folder (default tests/data); tools/make_fixtures.sh then
// runs the MikkTSpace oracle on each to produce NAME.mikk.txt beside it.
#define DOCTEST_CONFIG_DISABLE
#include "support.hpp"

#include <cstdio>

int main(int argc, char** argv) {
    const std::string dir = argc > 1 ? argv[1] : TSPACE_TEST_DATA;
    const std::pair<const char*, test::Mesh> meshes[] = {
        {"torus_32x16_jitter.obj", test::torus(32, 16, 0.3)},
        {"sphere_32x16_jitter.obj", test::sphere(32, 16, 0.3)},
    };
    for (const auto& [name, mesh] : meshes) {
        const std::string path = dir + "/" + name;
        if (!test::write_obj(mesh, path)) { std::fprintf(stderr, "cannot write %s\n", path.c_str()); return 1; }
        std::printf("%s\n", path.c_str());
    }
    return 0;
}
