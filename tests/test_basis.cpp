// Orthonormalisation against the normal, handedness and the fallback frame built from N.
#include "support.hpp"

#include <random>

TEST_CASE("Gram-Schmidt removes the normal component and keeps the sign") {
    const auto f = tspace::orthonormalize(glm::dvec3(1, 0, 1), glm::dvec3(0, 0, 2), -1.0);
    CHECK_FALSE(f.fallback);
    CHECK(f.tangent == glm::vec4(1, 0, 0, -1));
    const auto g = tspace::orthonormalize(glm::dvec3(3, 4, 0), glm::dvec3(0, 0, 1), 0.0);
    CHECK(g.tangent.x == doctest::Approx(0.6));
    CHECK(g.tangent.y == doctest::Approx(0.8));
    CHECK(g.tangent.w == 1.0f);  // sign 0 counts as +1
}

TEST_CASE("Duff et al. basis is orthonormal for every direction, including n = -Z and n = +Z") {
    std::mt19937 rng(7);
    std::normal_distribution<double> g;
    std::vector<glm::dvec3> dirs = {{0, 0, 1}, {0, 0, -1}, {1, 0, 0}, {0, -1, 0}, {1e-9, 0, -1}, {-1e-9, 1e-9, 1}};
    for (int i = 0; i < 20000; ++i) dirs.push_back({g(rng), g(rng), g(rng)});
    double worst = 0;
    for (glm::dvec3 n : dirs) {
        n = glm::normalize(n);
        glm::dvec3 b1, b2;
        tspace::orthonormal_basis(n, b1, b2);
        worst = std::max({worst, std::abs(glm::length(b1) - 1), std::abs(glm::length(b2) - 1), std::abs(glm::dot(b1, n)),
                          std::abs(glm::dot(b2, n)), std::abs(glm::dot(b1, b2)), glm::length(glm::cross(b1, b2) - n)});
    }
    CHECK(worst < 1e-12);
}

TEST_CASE("fallback: T zero, non-finite or parallel to N gives the basis vector b1 of N") {
    const glm::dvec3 n = glm::normalize(glm::dvec3(0.2, -0.3, 0.9));
    glm::dvec3 b1, b2;
    tspace::orthonormal_basis(n, b1, b2);
    for (glm::dvec3 t : {glm::dvec3(0.0), n * 5.0, glm::dvec3(NAN, 0, 0), glm::dvec3(INFINITY, 1, 0), n + 1e-9 * b2}) {
        const auto f = tspace::orthonormalize(t, n, 1.0);
        CHECK(f.fallback);
        CHECK_FALSE(f.invalid_normal);
        CHECK(glm::length(glm::dvec3(glm::vec3(f.tangent)) - b1) < 1e-7);
    }
}

TEST_CASE("invalid normals (zero, NaN, Inf) still give a finite unit tangent and are flagged") {
    for (glm::dvec3 n : {glm::dvec3(0.0), glm::dvec3(NAN, 0, 1), glm::dvec3(0, INFINITY, 0)}) {
        const auto f = tspace::orthonormalize(glm::dvec3(0, 2, 0), n, -1.0);
        CHECK(f.invalid_normal);
        CHECK(f.tangent == glm::vec4(0, 1, 0, -1));
        const auto g = tspace::orthonormalize(glm::dvec3(0.0), n, 1.0);
        CHECK(g.tangent == glm::vec4(1, 0, 0, 1));
    }
}

TEST_CASE("unit and orthogonal within 1e-6 for unnormalised, huge and tiny inputs") {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-1, 1);
    std::uniform_int_distribution<int> e(-120, 120);
    for (int i = 0; i < 20000; ++i) {
        const glm::vec3 n(float(u(rng)), float(u(rng)), float(u(rng))), t(float(u(rng)), float(u(rng)), float(u(rng)));
        const float sn = std::ldexp(1.0f, e(rng)), st = std::ldexp(1.0f, e(rng));
        const auto f = tspace::orthonormalize(t * st, n * sn, 1.0f);
        const glm::dvec3 T = glm::dvec3(glm::vec3(f.tangent)), N = glm::normalize(glm::dvec3(n));
        REQUIRE(std::abs(glm::length(T) - 1.0) <= 1e-6);
        if (!f.invalid_normal) REQUIRE(std::abs(glm::dot(T, N)) <= 1e-6);
    }
}

TEST_CASE("handedness: w = sign((N x T) . B)") {
    CHECK(tspace::handedness({0, 0, 1}, {1, 0, 0}, {0, 1, 0}) == 1.0f);
    CHECK(tspace::handedness({0, 0, 1}, {1, 0, 0}, {0, -1, 0}) == -1.0f);
    CHECK(tspace::handedness({0, 0, -1}, {1, 0, 0}, {0, 1, 0}) == -1.0f);
}
