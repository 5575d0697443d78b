// Accuracy against analytic tangents of smooth parametric surfaces (sphere, torus; regular and jittered grids),
// per method, with the bounds each method guarantees, and quality against MikkTSpace's own error.
#include "support.hpp"

#include <tspace/obj.hpp>

using tspace::Method;

namespace {

// Analytic tangent of both surfaces from a position: the direction of increasing longitude.
glm::dvec3 longitude_tangent(const glm::vec3& p) {
    const double ph = std::atan2(double(p.y), double(p.x));
    return {-std::sin(ph), std::cos(ph), 0.0};
}

test::ErrorStats error_vs_longitude(const tspace::ObjMesh& m, const std::vector<glm::vec4>& per_corner) {
    test::ErrorStats s;
    for (std::size_t c = 0; c < m.indices.size(); ++c) {
        const glm::vec3 p = m.positions[m.indices[c]];
        if (std::hypot(p.x, p.y) < 1e-6) continue;  // sphere poles: dP/du = 0, no analytic tangent
        const double e = test::angle_deg(glm::dvec3(glm::vec3(per_corner[c])), longitude_tangent(p));
        s.mean += e;
        s.max = std::max(s.max, e);
        ++s.count;
    }
    s.mean /= double(s.count);
    return s;
}

}  // namespace

TEST_CASE("regular grids: stated bounds per method (48x24, a segment spans 7.5 degrees of longitude)") {
    struct Bound { bool sphere; Method method; double mean, max; };
    // flat: each face's chord direction, off by up to half a segment (3.75 deg) from the vertex's tangent.
    // fast: on the torus exact in the interior by symmetry, and at the u = 0 / u = 1 seam only half of the
    //   fan is seen (3.75); on the sphere area weighting also tilts towards the larger triangles below the
    //   equator-ward side (mean 0.29).
    // quality: seam copies share one frame, so the symmetric fan is whole everywhere: exact to float.
    const Bound bounds[] = {{false, Method::flat, 2.4, 3.76}, {false, Method::fast, 0.11, 3.76}, {false, Method::quality, 1e-4, 1e-3},
                            {true, Method::flat, 3.0, 3.76},  {true, Method::fast, 0.30, 3.76},  {true, Method::quality, 1e-4, 1e-3}};
    const test::Mesh torus = test::torus(48, 24), sphere = test::sphere(48, 24);
    for (const Bound& b : bounds) {
        const test::Mesh& m = b.sphere ? sphere : torus;
        {
            const std::string label = std::string(b.sphere ? "sphere/" : "torus/") + tspace::method_name(b.method);
            CAPTURE(label);
            const test::Result r = test::run(m, {b.method});
            REQUIRE(r.report.ok());
            test::Mesh judged = m;  // flat has no frame for the zero-area triangles at the poles: skip their corners
            if (b.method == Method::flat)
                for (std::size_t t = 0; t < m.indices.size() / 3; ++t) {
                    const std::uint32_t* i = &m.indices[3 * t];
                    if (tspace::solve_triangle(m.positions[i[0]], m.positions[i[1]], m.positions[i[2]], m.uvs[i[0]], m.uvs[i[1]], m.uvs[i[2]]).degenerate())
                        for (int k = 0; k < 3; ++k) judged.has_analytic[i[k]] = false;
                }
            const test::ErrorStats e = test::analytic_error(judged, r);
            CAPTURE(e.mean);
            CAPTURE(e.max);
            CHECK(e.mean <= b.mean);
            CHECK(e.max <= b.max);
            CHECK(test::count_invalid_frames(m.normals, r) == 0);
        }
    }
}

TEST_CASE("jittered grids (slivers, no symmetry): bounds per method and weighting") {
    // Measured on these exact meshes (torus_32x16_jitter, sphere_32x16_jitter generated in code here at
    // 48x24) and rounded up by about 10 %: the test fails if accuracy regresses.
    struct Bound { Method method; tspace::Weighting weighting; double mean, max; };
    const Bound bounds[] = {
        {Method::fast, tspace::Weighting::area, 0.92, 6.5},
        {Method::fast, tspace::Weighting::angle, 0.41, 6.2},
        {Method::quality, tspace::Weighting::angle, 0.37, 1.8},
        {Method::quality, tspace::Weighting::none, 0.56, 2.8},
    };
    for (const test::Mesh& m : {test::torus(48, 24, 0.3), test::sphere(48, 24, 0.3)}) {
        for (const Bound& b : bounds) {
            const std::string label = std::string(tspace::method_name(b.method)) + "/" + tspace::weighting_name(b.weighting);
            CAPTURE(label);
            const test::Result r = test::run(m, {b.method, b.weighting});
            REQUIRE(r.report.ok());
            const test::ErrorStats e = test::analytic_error(m, r);
            CAPTURE(e.mean);
            CAPTURE(e.max);
            CHECK(e.mean <= b.mean);
            CHECK(e.max <= b.max);
        }
    }
}

TEST_CASE("quality beats MikkTSpace against the analytic tangent, mean and max (oracle fixtures)") {
    for (const char* label : {"torus_32x16_jitter", "sphere_32x16_jitter"}) {
        const std::string name = label;
        CAPTURE(name);
        const tspace::ObjResult obj = tspace::load_obj(std::string(TSPACE_TEST_DATA) + "/" + name + ".obj");
        REQUIRE(obj.ok);
        const std::vector<glm::vec4> mikk = test::read_corner_tangents(std::string(TSPACE_TEST_DATA) + "/" + name + ".mikk.txt");
        REQUIRE(mikk.size() == obj.mesh.indices.size());
        const test::Result q = test::run(obj.mesh.view(), {Method::quality});
        REQUIRE(q.report.ok());
        CHECK(q.report.seam_merged_vertices > 0);
        std::vector<glm::vec4> ours;
        for (std::uint32_t v : q.indices) ours.push_back(q.tangents[v]);
        const test::ErrorStats eq = error_vs_longitude(obj.mesh, ours), em = error_vs_longitude(obj.mesh, mikk);
        CAPTURE(eq.mean);
        CAPTURE(eq.max);
        CAPTURE(em.mean);
        CAPTURE(em.max);
        CHECK(eq.mean < em.mean);
        CHECK(eq.max < 0.5 * em.max);  // the seam error is gone: at least a factor of two on the worst corner
        // Same handedness wherever a tangent exists (at the poles MikkTSpace's frame is a zero-area leftover).
        for (std::size_t c = 0; c < mikk.size(); ++c) {
            const glm::vec3 p = obj.mesh.positions[obj.mesh.indices[c]];
            if (std::hypot(p.x, p.y) >= 1e-6) REQUIRE(ours[c].w == mikk[c].w);
        }
    }
}
