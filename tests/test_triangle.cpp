// The per-triangle solve: the lab's worked example, handedness, and scale-invariant degeneracy tests.
#include "support.hpp"

using tspace::solve_triangle;

TEST_CASE("lab worked example: triangle (1,2,3) and (1,3,4) give T = (1,0,0), B = (0,1,0)") {
    const test::Mesh q = test::lab_quad();
    for (int t = 0; t < 2; ++t) {
        const auto* i = &q.indices[3 * t];
        const tspace::TriangleTangent s = solve_triangle(q.positions[i[0]], q.positions[i[1]], q.positions[i[2]],
                                                         q.uvs[i[0]], q.uvs[i[1]], q.uvs[i[2]]);
        CHECK_FALSE(s.degenerate());
        // Hand-derived: E1 = (0,-2,0), E2 = (2,-2,0), dUV1 = (0,-1), dUV2 = (1,-1) -> det = 1,
        // dP/du = dV2 E1 - dV1 E2 = (2,0,0), dP/dv = -dU2 E1 + dU1 E2 = (0,2,0). The second triangle alike.
        CHECK(s.uv_determinant == doctest::Approx(1.0));
        CHECK(s.dpdu.x == doctest::Approx(2.0));
        CHECK(s.dpdu.y == doctest::Approx(0.0));
        CHECK(s.dpdv.y == doctest::Approx(2.0));
        CHECK(s.dpdv.x == doctest::Approx(0.0));
        CHECK(s.tangent() == glm::vec3(1, 0, 0));
        CHECK(s.bitangent() == glm::vec3(0, 1, 0));
        CHECK(s.handedness() == 1.0f);
        CHECK(s.face_normal.z > 0.0);  // counter-clockwise seen from +Z
    }
}

TEST_CASE("the solve reproduces both edges: E = dU T + dV B") {
    const glm::vec3 p0(0.3f, -1.2f, 2.0f), p1(1.7f, 0.4f, 2.5f), p2(-0.2f, 0.9f, 1.1f);
    const glm::vec2 t0(0.1f, 0.2f), t1(0.8f, 0.35f), t2(0.25f, 0.9f);
    const tspace::TriangleTangent s = solve_triangle(p0, p1, p2, t0, t1, t2);
    REQUIRE_FALSE(s.degenerate());
    const glm::dvec3 e1 = glm::dvec3(p1) - glm::dvec3(p0), e2 = glm::dvec3(p2) - glm::dvec3(p0);
    const glm::dvec2 d1 = glm::dvec2(t1) - glm::dvec2(t0), d2 = glm::dvec2(t2) - glm::dvec2(t0);
    const glm::dvec3 r1 = d1.x * s.dpdu + d1.y * s.dpdv - e1, r2 = d2.x * s.dpdu + d2.y * s.dpdv - e2;
    CHECK(glm::length(r1) < 1e-12);
    CHECK(glm::length(r2) < 1e-12);
}

TEST_CASE("mirrored UVs (u -> 1 - u) give a negative determinant and handedness -1") {
    const test::Mesh q = test::lab_quad();
    const auto s = solve_triangle(q.positions[0], q.positions[1], q.positions[2], {1, 1}, {1, 0}, {0, 0});
    CHECK(s.uv_determinant == doctest::Approx(-1.0));
    CHECK(s.handedness() == -1.0f);
    CHECK(s.tangent() == glm::vec3(-1, 0, 0));  // u now grows towards -x
    CHECK(s.bitangent() == glm::vec3(0, 1, 0));
}

TEST_CASE("degeneracy: coincident and collinear UVs or positions, judged relative to the triangle's scale") {
    const glm::vec3 p0(0, 0, 0), p1(1, 0, 0), p2(0, 1, 0);
    SUBCASE("coincident UVs") {
        const auto s = solve_triangle(p0, p1, p2, {0.5f, 0.5f}, {0.5f, 0.5f}, {0.5f, 0.5f});
        CHECK(s.uv_degenerate);
        CHECK(s.dpdu == glm::dvec3(0.0));
        CHECK(s.tangent() == glm::vec3(0.0f));
    }
    SUBCASE("collinear UVs") {
        const auto s = solve_triangle(p0, p1, p2, {0, 0}, {1, 1}, {2, 2});
        CHECK(s.uv_degenerate);
        CHECK_FALSE(s.position_degenerate);
    }
    SUBCASE("coincident positions") {
        const auto s = solve_triangle(p0, p0, p2, {0, 0}, {1, 0}, {0, 1});
        CHECK(s.position_degenerate);
        CHECK_FALSE(s.uv_degenerate);
        CHECK(s.tangent() == glm::vec3(0.0f));
    }
    SUBCASE("collinear positions") {
        const auto s = solve_triangle(p0, p1, {2, 0, 0}, {0, 0}, {1, 0}, {0, 1});
        CHECK(s.position_degenerate);
    }
    SUBCASE("a UV grid of 1e6 cells per unit is not degenerate (an absolute 1e-4 test would say it is)") {
        const float c = 1e-6f;
        const auto s = solve_triangle(p0, p1, p2, {0.25f, 0.25f}, {0.25f + c, 0.25f}, {0.25f, 0.25f + c});
        CHECK_FALSE(s.uv_degenerate);
        CHECK(glm::length(glm::dvec3(s.tangent()) - glm::dvec3(1, 0, 0)) < 0.05);
    }
    SUBCASE("a relative sine of 1e-12 is degenerate at any scale") {
        for (double scale : {1e-20, 1.0, 1e20}) {
            const double v = 1e-12 * scale;
            const auto s = solve_triangle(p0, p1, p2, {0, 0}, {float(scale), 0}, {float(scale), float(v)});
            CHECK(s.uv_degenerate);
        }
    }
    SUBCASE("non-finite input is flagged, never NaN") {
        const float nan = std::nanf("");
        const auto s = solve_triangle(p0, {nan, 0, 0}, p2, {0, 0}, {1, 0}, {0, 1});
        CHECK_FALSE(s.finite);
        CHECK(s.degenerate());
        CHECK(s.tangent() == glm::vec3(0.0f));
        const auto u = solve_triangle(p0, p1, p2, {0, 0}, {INFINITY, 0}, {0, 1});
        CHECK_FALSE(u.finite);
    }
}

TEST_CASE("coordinates near float limits: no overflow in the cross product (computed in double)") {
    const float big = 1e30f;
    const auto s = solve_triangle({0, 0, 0}, {big, 0, 0}, {0, big, 0}, {0, 0}, {1, 0}, {0, 1});
    CHECK_FALSE(s.degenerate());
    CHECK(s.tangent() == glm::vec3(1, 0, 0));
    CHECK(s.face_normal.z == doctest::Approx(1e60).epsilon(1e-6));
    const float tiny = 1e-40f;  // subnormal: its square underflows in float
    const auto t = solve_triangle({0, 0, 0}, {tiny, 0, 0}, {0, tiny, 0}, {0, 0}, {1, 0}, {0, 1});
    CHECK_FALSE(t.degenerate());
    CHECK(t.tangent() == glm::vec3(1, 0, 0));
}
