// Invariants on seeded random meshes (1000 meshes, fixed seeds), for flat, fast and quality:
//   every frame finite, unit, orthogonal to N, w = +-1;
//   rotating positions and normals rotates the frames (<= 1e-5);
//   uniform scale by 2^k, k in [-40, 40], leaves the frames unchanged (<= 1e-6; in fact bit for bit);
//   triangle order, vertex numbering and the rotation of each triangle's corners do not change a corner's
//   frame (<= 1e-5).
// (MikkTSpace mode is held to the reference instead, test_mikktspace.cpp; the reference itself is not
// order-invariant.)
#include "support.hpp"

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <numeric>
#include <random>

using tspace::Method;

namespace {

// A jittered n x m patch of a random smooth height field with a random affine UV map (sometimes mirrored in
// one half, so splits happen), smooth normals from the analytic surface, all triangles well shaped.
test::Mesh random_patch(std::uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const int n = 3 + int(rng() % 6), m = 3 + int(rng() % 6);
    const double a = u(rng), b = u(rng), c = u(rng) * 0.5, d = u(rng) * 0.5;
    const double uvrot = u(rng) * 3.14159, uvscale = 0.2 + 0.8 * (u(rng) + 1.0);
    const bool mirror = rng() % 3 == 0;
    test::Mesh mesh;
    for (int j = 0; j <= m; ++j)
        for (int i = 0; i <= n; ++i) {
            const double x = i + 0.25 * u(rng) * (i > 0 && i < n), y = j + 0.25 * u(rng) * (j > 0 && j < m);
            const double sx = x / n, sy = y / m;
            const double z = a * sx * sx + b * sy * sy + c * sx * sy + d * sx;
            const glm::dvec3 dzdx(1.0, 0.0, (2 * a * sx + c * sy + d) / n), dzdy(0.0, 1.0, (2 * b * sy + c * sx) / m);
            mesh.positions.push_back(glm::vec3(float(x), float(y), float(z)));
            mesh.normals.push_back(glm::vec3(glm::normalize(glm::cross(dzdx, dzdy))));
            double uu = std::cos(uvrot) * sx - std::sin(uvrot) * sy, vv = std::sin(uvrot) * sx + std::cos(uvrot) * sy;
            if (mirror && i * 2 > n) uu = 2.0 * (std::cos(uvrot) * 0.5) - uu;  // reflected across a column
            mesh.uvs.push_back(glm::vec2(float(uu * uvscale), float(vv * uvscale)));
        }
    test::append_grid_indices(n, m, mesh.indices);
    return mesh;
}

std::vector<glm::vec4> corner_frames(const test::Mesh& m, const test::Result& r) {
    std::vector<glm::vec4> out;
    for (std::size_t c = 0; c < m.corner_count(); ++c) out.push_back(r.corner_tangent(m, c));
    return out;
}

double max_diff(const std::vector<glm::vec4>& a, const std::vector<glm::vec4>& b) {
    REQUIRE(a.size() == b.size());
    double d = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        if (a[i].w != b[i].w) return 1e9;
        d = std::max(d, double(glm::length(glm::vec3(a[i]) - glm::vec3(b[i]))));
    }
    return d;
}

}  // namespace

TEST_CASE("invariants on 1000 seeded random meshes: valid, rotation, power-of-two scale, order") {
    std::size_t meshes = 0, splits = 0;
    double worst_rotation = 0, worst_scale = 0, worst_order = 0;
    for (std::uint32_t seed = 1; seed <= 1000; ++seed) {
        const test::Mesh mesh = random_patch(seed);
        std::mt19937 rng(seed * 7919u);
        std::uniform_real_distribution<float> u(-1.0f, 1.0f);
        // Rotated copy.
        const glm::mat3 R(glm::rotate(glm::mat4(1.0f), u(rng) * 3.14159f, glm::normalize(glm::vec3(u(rng), u(rng), u(rng)) + glm::vec3(0.01f))));
        test::Mesh rotated = mesh;
        for (auto& p : rotated.positions) p = R * p;
        for (auto& n : rotated.normals) n = R * n;
        // Scaled copy: 2^k.
        const int k = int(rng() % 81) - 40;
        test::Mesh scaled = mesh;
        for (auto& p : scaled.positions) p *= std::ldexp(1.0f, k);
        // Reordered copy: shuffled triangles, renumbered vertices, rotated corners.
        const std::size_t nt = mesh.indices.size() / 3, nv = mesh.positions.size();
        std::vector<std::size_t> tri_order(nt);
        std::iota(tri_order.begin(), tri_order.end(), 0);
        std::shuffle(tri_order.begin(), tri_order.end(), rng);
        std::vector<std::uint32_t> renumber(nv);
        std::iota(renumber.begin(), renumber.end(), 0u);
        std::shuffle(renumber.begin(), renumber.end(), rng);
        test::Mesh reordered;
        reordered.positions.resize(nv);
        reordered.normals.resize(nv);
        reordered.uvs.resize(nv);
        for (std::size_t v = 0; v < nv; ++v) {
            reordered.positions[renumber[v]] = mesh.positions[v];
            reordered.normals[renumber[v]] = mesh.normals[v];
            reordered.uvs[renumber[v]] = mesh.uvs[v];
        }
        std::vector<std::size_t> corner_of;  // reordered corner -> original corner
        for (std::size_t t : tri_order) {
            const int rot = int(rng() % 3);
            for (int c = 0; c < 3; ++c) {
                const std::size_t orig = 3 * t + std::size_t((c + rot) % 3);
                corner_of.push_back(orig);
                reordered.indices.push_back(renumber[mesh.indices[orig]]);
            }
        }
        for (Method method : {Method::flat, Method::fast, Method::quality}) {
            const std::string name = std::string(tspace::method_name(method)) + " seed " + std::to_string(seed);
            CAPTURE(name);
            const test::Result base = test::run(mesh, {method});
            REQUIRE(base.report.ok());
            REQUIRE(base.report.fallback_frames == 0);  // the patches are healthy: every frame comes from data
            REQUIRE(test::count_invalid_frames(mesh.normals, base) == 0);
            splits += base.report.split_vertices;
            const std::vector<glm::vec4> f0 = corner_frames(mesh, base);

            const test::Result rr = test::run(rotated, {method});
            REQUIRE(rr.report.ok());
            REQUIRE(test::count_invalid_frames(rotated.normals, rr) == 0);
            std::vector<glm::vec4> expect_rot = f0;
            for (auto& t : expect_rot) t = glm::vec4(R * glm::vec3(t), t.w);
            const double dr = max_diff(corner_frames(rotated, rr), expect_rot);
            worst_rotation = std::max(worst_rotation, dr);
            CHECK(dr <= 1e-5);

            const test::Result rs = test::run(scaled, {method});
            REQUIRE(rs.report.ok());
            const double ds = max_diff(corner_frames(scaled, rs), f0);
            worst_scale = std::max(worst_scale, ds);
            CHECK(ds <= 1e-6);

            const test::Result ro = test::run(reordered, {method});
            REQUIRE(ro.report.ok());
            REQUIRE(test::count_invalid_frames(reordered.normals, ro) == 0);
            std::vector<glm::vec4> got = corner_frames(reordered, ro), expect(got.size());
            for (std::size_t c = 0; c < got.size(); ++c) expect[c] = f0[corner_of[c]];
            const double dord = max_diff(got, expect);
            worst_order = std::max(worst_order, dord);
            CHECK(dord <= 1e-5);
        }
        ++meshes;
    }
    CAPTURE(worst_rotation);
    CAPTURE(worst_scale);
    CAPTURE(worst_order);
    MESSAGE("worst rotation " << worst_rotation << ", scale " << worst_scale << ", order " << worst_order << ", splits " << splits);
    CHECK(meshes == 1000);
    CHECK(splits > 100);          // the mirrored patches exercised mirror splitting
    CHECK(worst_scale == 0.0);    // power-of-two scaling is exact: not one bit changes
}
