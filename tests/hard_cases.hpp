// Small meshes built to hit each special path of MikkTSpace (and of the other methods): their reference
// tangents come from the npm oracle (tools/make_fixtures.sh), so each case is checked against the reference.
#pragma once

#include "support.hpp"

#include <utility>

namespace test {

// A w x h grid in the z = 0 plane, UVs = positions / scale, normal +Z, two triangles per cell.
inline Mesh plane_grid(int w, int h) {
    Mesh m;
    for (int j = 0; j <= h; ++j)
        for (int i = 0; i <= w; ++i) {
            m.positions.push_back({float(i), float(j), 0.0f});
            m.uvs.push_back({float(i) / float(w), float(j) / float(h)});
            m.normals.push_back({0, 0, 1});
        }
    for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i) {
            const std::uint32_t a = std::uint32_t(j * (w + 1) + i), b = a + 1, c = a + std::uint32_t(w) + 2, d = a + std::uint32_t(w) + 1;
            m.indices.insert(m.indices.end(), {a, b, c, a, c, d});
        }
    return m;
}

inline std::vector<std::pair<std::string, Mesh>> hard_cases() {
    std::vector<std::pair<std::string, Mesh>> cases;
    {   // two corners of one triangle at the same position; its third vertex also shared with good triangles
        Mesh m = plane_grid(3, 2);
        m.positions.push_back(m.positions[5]);  // vertex 12: same position as 5, other UV
        m.uvs.push_back({0.9f, 0.1f});
        m.normals.push_back({0, 0, 1});
        m.indices.insert(m.indices.end(), {5, 12, 6});
        cases.emplace_back("hard_coincident_positions", m);
    }
    {   // zero UV area: all three UVs equal, and a triangle whose UVs are collinear
        Mesh m = plane_grid(3, 2);
        m.uvs[5] = m.uvs[6] = m.uvs[10];
        m.uvs[1] = {0.1f, 0.1f}; m.uvs[2] = {0.2f, 0.2f};
        cases.emplace_back("hard_zero_uv_area", m);
    }
    {   // collinear UVs along one row: every triangle touching it is degenerate in UV
        Mesh m = plane_grid(4, 1);
        for (int i = 0; i <= 4; ++i) m.uvs[std::size_t(i + 5)] = m.uvs[std::size_t(i)] = {float(i) / 4.0f, 0.0f};
        cases.emplace_back("hard_collinear_uvs", m);
    }
    {   // a duplicated triangle and a flipped (reversed winding) copy of another
        Mesh m = plane_grid(2, 2);
        m.indices.insert(m.indices.end(), {m.indices[0], m.indices[1], m.indices[2]});
        m.indices.insert(m.indices.end(), {m.indices[3], m.indices[5], m.indices[4]});
        cases.emplace_back("hard_duplicated_flipped", m);
    }
    {   // vertices used only by degenerate triangles (a sliver hanging off the grid at one position)
        Mesh m = plane_grid(2, 1);
        const std::uint32_t base = std::uint32_t(m.positions.size());
        for (int k = 0; k < 3; ++k) {
            m.positions.push_back({5.0f, 5.0f, 0.0f});
            m.uvs.push_back({0.1f * float(k), 0.3f});
            m.normals.push_back({0, 0, 1});
        }
        m.indices.insert(m.indices.end(), {base, base + 1, base + 2, base, base + 1, 0});
        cases.emplace_back("hard_only_degenerate", m);
    }
    {   // mirrored halves sharing UV space (u mirrored about the middle column, same UVs on both sides)
        Mesh m = plane_grid(4, 2);
        for (std::size_t v = 0; v < m.uvs.size(); ++v) m.uvs[v].x = 1.0f - std::abs(2.0f * m.uvs[v].x - 1.0f);
        cases.emplace_back("hard_mirrored_shared_uv", m);
    }
    {   // isolated vertices (never referenced) between used ones
        Mesh m = plane_grid(2, 1);
        for (int k = 0; k < 3; ++k) {
            m.positions.push_back({-3.0f, float(k), 1.0f});
            m.uvs.push_back({0.5f, 0.5f});
            m.normals.push_back({0, 1, 0});
        }
        m.indices.insert(m.indices.end(), {0, 1, 4});
        cases.emplace_back("hard_isolated_vertices", m);
    }
    {   // one vertex shared by many groups: a fan of 12 triangles around the centre whose UV orientation
        // alternates in blocks and two of which have zero UV area (they join whichever group reaches them)
        Mesh m;
        m.positions.push_back({0, 0, 0});
        m.normals.push_back({0, 0, 1});
        m.uvs.push_back({0.5f, 0.5f});
        const int n = 12;
        for (int k = 0; k < n; ++k) {
            const double a = 2 * kPi * k / n;
            m.positions.push_back({float(std::cos(a)), float(std::sin(a)), 0.0f});
            m.normals.push_back({0, 0, 1});
            const float flip = (k / 3) % 2 ? -1.0f : 1.0f;
            m.uvs.push_back({0.5f + 0.4f * flip * float(std::cos(a)), 0.5f + 0.4f * float(std::sin(a))});
        }
        for (int k = 0; k < n; ++k) m.indices.insert(m.indices.end(), {0, std::uint32_t(1 + k), std::uint32_t(1 + (k + 1) % n)});
        m.uvs[7] = m.uvs[8];  // triangle (0,7,8) has zero UV area
        cases.emplace_back("hard_many_groups", m);
    }
    {   // non-manifold edge: three triangles on one edge, and a bow-tie vertex
        Mesh m = plane_grid(1, 1);
        m.positions.push_back({0.5f, 0.5f, 1.0f});
        m.uvs.push_back({0.5f, 0.9f});
        m.normals.push_back({0, 0, 1});
        m.indices.insert(m.indices.end(), {0, 2, 4});
        m.positions.push_back({2.0f, 2.0f, 0.0f});
        m.positions.push_back({2.0f, 1.0f, 0.0f});
        m.uvs.push_back({0.9f, 0.9f});
        m.uvs.push_back({0.9f, 0.2f});
        m.normals.push_back({0, 0, 1});
        m.normals.push_back({0, 0, 1});
        m.indices.insert(m.indices.end(), {2, 6, 5});
        cases.emplace_back("hard_non_manifold", m);
    }
    {   // normals: zero, unnormalised, opposite to the face, and along the UV tangent
        Mesh m = plane_grid(3, 2);
        m.normals[1] = {0, 0, 0};
        m.normals[2] = {0, 0, 7.5f};
        m.normals[5] = {0, 0, -1};
        m.normals[6] = {1, 0, 0};
        cases.emplace_back("hard_normals", m);
    }
    {   // coordinates near float limits: naive float cross products and squared lengths overflow
        Mesh m = plane_grid(2, 2);
        for (glm::vec3& p : m.positions) p *= 1e30f;
        cases.emplace_back("hard_huge_coordinates", m);
    }
    {   // subnormal coordinates: squared lengths underflow to zero in float
        Mesh m = plane_grid(2, 2);
        for (glm::vec3& p : m.positions) p *= 1e-41f;
        cases.emplace_back("hard_subnormal_coordinates", m);
    }
    {   // UVs far from the origin with tiny cells (a UDIM tile near 1000): float spacing there is 6e-5
        Mesh m = plane_grid(3, 3);
        for (glm::vec2& t : m.uvs) t = glm::vec2(1000.0f) + t * 0.004f;
        cases.emplace_back("hard_far_uvs", m);
    }
    {   // positions far from the origin with small triangles, 16-bit quantised UVs
        Mesh m = plane_grid(3, 3);
        for (glm::vec3& p : m.positions) p = glm::vec3(65536.0f, -32768.0f, 4096.0f) + p * 0.125f;
        for (glm::vec2& t : m.uvs) t = glm::vec2(std::round(t.x * 65535.0f * 0.37f) / 65535.0f, std::round(t.y * 65535.0f * 0.41f) / 65535.0f);
        cases.emplace_back("hard_far_positions_quantised_uvs", m);
    }
    {   // a sliver: one triangle 1e-4 as wide as it is long, with matching UVs
        Mesh m;
        m.positions = {{0, 0, 0}, {1, 0, 0}, {0.5f, 1e-4f, 0}, {0.5f, -1e-4f, 0}};
        m.uvs = {{0, 0}, {1, 0}, {0.5f, 1e-4f}, {0.5f, -1e-4f}};
        m.normals.assign(4, glm::vec3(0, 0, 1));
        m.indices = {0, 1, 2, 1, 0, 3};
        cases.emplace_back("hard_sliver", m);
    }
    return cases;
}

}  // namespace test
