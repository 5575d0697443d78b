// The CPU reference of the example: the same scene, the same features, the same shading as the GL shaders
// (shaders.hpp), rasterised in software with tspace's own math, so a GL frame can be checked against it and
// the effects can be tested without a GPU.
#pragma once

#include "assets.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace example {

// The fragment shader of shaders.hpp, term by term; the view vector only for the specular term.
inline glm::vec3 shade(const Features& f, const NormalMap* map, const View& v, const glm::vec3& frag, const glm::vec3& normal,
                       const glm::vec2& uv, const glm::vec3& T, const glm::vec3& B) {
    glm::vec3 n, l;
    glm::mat3 to_tangent(1.0f);  // transpose(TBN), for the methods that light in tangent space
    const glm::vec3 N = glm::normalize(normal);
    if (!f.normal_map) {
        n = N;
        l = glm::normalize(v.light_pos - frag);
    } else {
        const glm::vec3 texel = map->sample(uv);
        const glm::mat3 tbn(glm::normalize(T), glm::normalize(B), N);
        to_tangent = glm::transpose(tbn);
        switch (f.lighting) {
            case Lighting::naive:
                n = texel;
                l = glm::normalize(v.light_pos - frag);
                break;
            case Lighting::world_normal:
                n = glm::normalize(tbn * texel);
                l = glm::normalize(v.light_pos - frag);
                break;
            case Lighting::tbn_in_fragment:
                n = texel;
                l = to_tangent * glm::normalize(v.light_pos - frag);
                break;
            case Lighting::tangent_vertex:  // per vertex then interpolated; on a flat frame the same values
                n = texel;
                l = glm::normalize(to_tangent * v.light_pos - to_tangent * frag);
                break;
        }
    }
    glm::vec3 color = 0.1f * v.albedo + std::max(glm::dot(n, l), 0.0f) * 0.8f * v.albedo;
    if (f.specular) {
        const bool tangent_space = f.normal_map && (f.lighting == Lighting::tbn_in_fragment || f.lighting == Lighting::tangent_vertex);
        glm::vec3 e = glm::normalize(v.view_pos - frag);
        if (tangent_space) {
            e = f.lighting == Lighting::tbn_in_fragment ? to_tangent * e : glm::normalize(to_tangent * v.view_pos - to_tangent * frag);
        }
        color += std::pow(std::max(glm::dot(n, glm::normalize(l + e)), 0.0f), 32.0f) * glm::vec3(0.5f);
    }
    return color;
}

// A frame being drawn: colour on a black background and its z-buffer (NDC depth).
struct CpuTarget {
    Frame frame;
    std::vector<float> depth;
    CpuTarget(int width, int height)
        : frame{width, height, std::vector<std::uint8_t>(std::size_t(width) * std::size_t(height) * 3, 0)},
          depth(std::size_t(width) * std::size_t(height), 2.0f) {}
};

// Rasterises the mesh into the target (pixel centres, perspective-correct interpolation, z-buffer).
inline void draw_cpu(CpuTarget& target, const PreparedMesh& m, const Features& f, const NormalMap* map, const View& v) {
    Frame& out = target.frame;
    std::vector<float>& depth = target.depth;
    const int width = out.width, height = out.height;
    const glm::mat3 normal_matrix = tspace::normal_matrix(v.model);
    for (std::size_t t = 0; t + 2 < m.indices.size(); t += 3) {
        glm::vec4 clip[3];
        glm::vec3 world[3], nrm[3], T[3], B[3];
        glm::vec2 uv[3];
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t i = m.indices[t + std::size_t(k)];
            world[k] = glm::vec3(v.model * glm::vec4(m.positions[i], 1.0f));
            clip[k] = v.view_proj * glm::vec4(world[k], 1.0f);
            nrm[k] = glm::normalize(normal_matrix * m.normals[i]);
            uv[k] = m.uvs.empty() ? glm::vec2(0.0f) : m.uvs[i];
            if (!m.tangents.empty()) {
                glm::vec3 tt = glm::normalize(glm::mat3(v.model) * glm::vec3(m.tangents[i]));
                tt = glm::normalize(tt - glm::dot(tt, nrm[k]) * nrm[k]);
                T[k] = tt;
                B[k] = m.tangents[i].w * glm::cross(nrm[k], tt);
            } else {
                T[k] = B[k] = glm::vec3(0.0f);
            }
        }
        glm::vec2 px[3];
        for (int k = 0; k < 3; ++k)
            px[k] = glm::vec2((clip[k].x / clip[k].w * 0.5f + 0.5f) * float(width), (0.5f - clip[k].y / clip[k].w * 0.5f) * float(height));
        const float area = (px[1].x - px[0].x) * (px[2].y - px[0].y) - (px[2].x - px[0].x) * (px[1].y - px[0].y);
        if (std::abs(area) < 1e-12f) continue;
        const int x0 = std::max(0, int(std::floor(std::min({px[0].x, px[1].x, px[2].x})))), x1 = std::min(width - 1, int(std::ceil(std::max({px[0].x, px[1].x, px[2].x}))));
        const int y0 = std::max(0, int(std::floor(std::min({px[0].y, px[1].y, px[2].y})))), y1 = std::min(height - 1, int(std::ceil(std::max({px[0].y, px[1].y, px[2].y}))));
        for (int y = y0; y <= y1; ++y)
            for (int x = x0; x <= x1; ++x) {
                const glm::vec2 p(float(x) + 0.5f, float(y) + 0.5f);
                float b[3];
                for (int k = 0; k < 3; ++k) {
                    const glm::vec2 a = px[(k + 1) % 3], c = px[(k + 2) % 3];
                    b[k] = ((c.x - a.x) * (p.y - a.y) - (p.x - a.x) * (c.y - a.y)) / area;
                }
                if (b[0] < 0 || b[1] < 0 || b[2] < 0) continue;
                // Perspective-correct weights (divide by clip w).
                float wsum = 0;
                float pw[3];
                for (int k = 0; k < 3; ++k) { pw[k] = b[k] / clip[k].w; wsum += pw[k]; }
                for (float& w : pw) w /= wsum;
                const float z = b[0] * clip[0].z / clip[0].w + b[1] * clip[1].z / clip[1].w + b[2] * clip[2].z / clip[2].w;
                float& d = depth[std::size_t(y) * std::size_t(width) + std::size_t(x)];
                if (z >= d) continue;
                d = z;
                auto mix3 = [&](const glm::vec3* a) { return pw[0] * a[0] + pw[1] * a[1] + pw[2] * a[2]; };
                const glm::vec2 tuv = pw[0] * uv[0] + pw[1] * uv[1] + pw[2] * uv[2];
                const glm::vec3 c = shade(f, map, v, mix3(world), mix3(nrm), tuv, mix3(T), mix3(B));
                std::uint8_t* o = &out.rgb[(std::size_t(y) * std::size_t(width) + std::size_t(x)) * 3];
                for (int k = 0; k < 3; ++k) o[k] = std::uint8_t(std::lround(std::min(std::max(c[k], 0.0f), 1.0f) * 255.0f));
            }
    }
}

inline Frame render_cpu(const PreparedMesh& m, const Features& f, const NormalMap* map, const View& v, int width, int height) {
    CpuTarget target(width, height);
    draw_cpu(target, m, f, map, v);
    return target.frame;
}

// The whole scene at a time, every object in one z-buffer: what the GL renderer draws.
inline Frame render_scene_cpu(const PreparedScene& scene, float seconds, int width, int height) {
    CpuTarget target(width, height);
    for (const PreparedObject& p : scene.objects)
        draw_cpu(target, p.mesh, features_of(p.object), scene.map(), object_view(p.object, seconds, width, height));
    return target.frame;
}

}  // namespace example
