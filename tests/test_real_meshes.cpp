// Real meshes (data/spot.obj, tests/data/bob.obj, NormalTangentTest.obj): valid frames everywhere for every
// method, handedness identical to MikkTSpace on every corner, and quality close to MikkTSpace in direction.
#include "support.hpp"

#include <tspace/obj.hpp>

using tspace::Method;

namespace {
struct RealMesh { const char* obj; const char* ref; };
const RealMesh kMeshes[] = {
    {TSPACE_SOURCE_DIR "/data/spot.obj", TSPACE_SOURCE_DIR "/data/spot.mikk.txt"},
    {TSPACE_TEST_DATA "/bob.obj", TSPACE_TEST_DATA "/bob.mikk.txt"},
    {TSPACE_TEST_DATA "/NormalTangentTest.obj", TSPACE_TEST_DATA "/NormalTangentTest.mikk.txt"},
};
}  // namespace

TEST_CASE("real meshes: valid frames, MikkTSpace's handedness, directions close to MikkTSpace") {
    for (const RealMesh& rm : kMeshes) {
        CAPTURE(rm.obj);
        const tspace::ObjResult obj = tspace::load_obj(rm.obj);
        REQUIRE(obj.ok);
        const std::vector<glm::vec4> mikk = test::read_corner_tangents(rm.ref);
        REQUIRE(mikk.size() == obj.mesh.indices.size());
        for (Method method : {Method::flat, Method::fast, Method::quality}) {
            const std::string label = tspace::method_name(method);
            CAPTURE(label);
            const test::Result r = test::run(obj.mesh.view(), {method});
            REQUIRE(r.report.ok());
            CHECK(test::count_invalid_frames(obj.mesh.normals, r) == 0);
            std::size_t sign_mismatch = 0;
            double mean = 0;
            for (std::size_t c = 0; c < mikk.size(); ++c) {
                const glm::vec4 t = r.tangents[r.indices[c]];
                sign_mismatch += t.w != mikk[c].w;
                mean += test::angle_deg(glm::dvec3(glm::vec3(t)), glm::dvec3(glm::vec3(mikk[c])));
            }
            mean /= double(mikk.size());
            CAPTURE(mean);
            CHECK(sign_mismatch == 0);
            // Flat is per face; fast weights by area instead of angle; quality is MikkTSpace's estimator
            // plus seam sharing, so it stays within a tenth of a degree on average.
            CHECK(mean < (method == Method::flat ? 8.0 : method == Method::fast ? 1.5 : 0.1));
        }
    }
}
