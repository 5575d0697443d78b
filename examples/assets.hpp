// What the GL example and its CPU reference share: a scene object's mesh with only the streams its features
// read (tangents from tspace only when a normal map is lit through a TBN), the procedural brick normal map,
// and the camera, light and rotation at a given time.
#pragma once

#include "scene.hpp"

#include <tspace/encode.hpp>
#include <tspace/obj.hpp>
#include <tspace/tspace.hpp>

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace example {

// Only the streams the object's features read: uv with a normal map, tangents when its lighting uses them.
struct PreparedMesh {
    std::vector<glm::vec3> positions, normals;
    std::vector<glm::vec2> uvs;
    std::vector<glm::vec4> tangents;
    std::vector<std::uint32_t> indices;
};

struct PrepareStats {
    std::size_t tangent_generations = 0;  // calls into tspace::generate_tangents
};

// Keeps what the features read and computes tangents only if they are needed. tspace may split vertices at
// mirror seams; the other streams are then duplicated through its remap.
inline PreparedMesh prepare_mesh(std::vector<glm::vec3> positions, std::vector<glm::vec3> normals, std::vector<glm::vec2> uvs,
                                 std::vector<std::uint32_t> indices, const Features& f, PrepareStats& stats) {
    PreparedMesh m{std::move(positions), std::move(normals), {}, {}, std::move(indices)};
    if (!f.normal_map) return m;
    m.uvs = std::move(uvs);
    if (!f.needs_tangents()) return m;
    const tspace::MeshInput in =
        tspace::make_mesh(m.positions.data(), m.normals.data(), m.uvs.data(), m.positions.size(), m.indices.data(), m.indices.size());
    const std::size_t capacity = tspace::output_capacity(tspace::Method::quality, in);
    std::vector<glm::vec4> tangents(capacity);
    std::vector<std::uint32_t> remap(capacity), rewritten(m.indices.size());
    tspace::TangentOutput out;
    out.tangents = &tangents[0].x;
    out.capacity = capacity;
    out.remap = remap.data();
    out.indices = rewritten.data();
    const tspace::Report r = tspace::generate_tangents(in, out, {tspace::Method::quality});
    ++stats.tangent_generations;
    TSPACE_ASSERT(r.ok());  // the streams were validated when they were made
    tangents.resize(r.vertex_count);
    if (r.vertex_count != m.positions.size()) {
        PreparedMesh split{{}, {}, {}, std::move(tangents), std::move(rewritten)};
        for (std::size_t i = 0; i < r.vertex_count; ++i) {
            split.positions.push_back(m.positions[remap[i]]);
            split.normals.push_back(m.normals[remap[i]]);
            split.uvs.push_back(m.uvs[remap[i]]);
        }
        return split;
    }
    m.tangents = std::move(tangents);
    m.indices = std::move(rewritten);
    return m;
}

// The lab's plane: pos1(-1,1,0) pos2(-1,-1,0) pos3(1,-1,0) pos4(1,1,0), uv (0,1) (0,0) (1,0) (1,1), normal +Z.
inline PreparedMesh prepare_plane(const Features& f, PrepareStats& stats) {
    return prepare_mesh({{-1, 1, 0}, {-1, -1, 0}, {1, -1, 0}, {1, 1, 0}}, std::vector<glm::vec3>(4, glm::vec3(0, 0, 1)),
                        {{0, 1}, {0, 0}, {1, 0}, {1, 1}}, {0, 1, 2, 0, 2, 3}, f, stats);
}

// "plane", or an OBJ path relative to the scene file's folder, centred and scaled to fit the unit sphere
// (a uniform scale and a shift change no tangent). UVs are required only when a normal map will read them.
inline bool prepare_object(const SceneObject& o, const std::string& scene_dir, PrepareStats& stats, PreparedMesh& mesh,
                           std::string& error) {
    const Features f = features_of(o);
    if (o.mesh == "plane") {
        mesh = prepare_plane(f, stats);
        return true;
    }
    const std::string path = o.mesh.front() == '/' || scene_dir.empty() ? o.mesh : scene_dir + "/" + o.mesh;
    tspace::ObjLoadOptions options;
    options.require_uvs = f.normal_map;
    tspace::ObjResult obj = tspace::load_obj(path, options);
    if (!obj.ok) {
        error = obj.error;
        return false;
    }
    if (obj.mesh.indices.empty()) {
        error = path + ": no triangles";
        return false;
    }
    glm::vec3 lo(INFINITY), hi(-INFINITY);
    for (const glm::vec3& p : obj.mesh.positions) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    }
    const glm::vec3 centre = 0.5f * (lo + hi);
    float radius = 0;
    for (const glm::vec3& p : obj.mesh.positions) radius = std::max(radius, glm::length(p - centre));
    if (!(radius > 0)) radius = 1;
    for (glm::vec3& p : obj.mesh.positions) p = (p - centre) / radius;
    mesh = prepare_mesh(std::move(obj.mesh.positions), std::move(obj.mesh.normals), std::move(obj.mesh.uvs), std::move(obj.mesh.indices), f,
                        stats);
    return true;
}

inline SceneResult load_scene_file(const std::string& path) {
    std::ifstream in(path);
    if (!in) {
        SceneResult r;
        r.error = path + ": cannot open the scene file";
        return r;
    }
    std::stringstream text;
    text << in.rdbuf();
    return parse_scene(text.str(), path);
}

inline std::string folder_of(const std::string& path) {
    const std::size_t slash = path.find_last_of('/');
    return slash == std::string::npos ? std::string(".") : path.substr(0, slash);
}

// A brick wall as a height field (mortar grooves), turned into an RGB8 normal map with tspace's encoder.
struct NormalMap {
    int size = 0;
    std::vector<tspace::RGB8> texels;  // row 0 is the top of the image (v = 1)
    // Bilinear, repeat, texel centres at (i + 0.5) / size: what GL_LINEAR + GL_REPEAT sample.
    glm::vec3 sample(glm::vec2 uv) const {
        const float x = uv.x * float(size) - 0.5f, y = (1.0f - uv.y) * float(size) - 0.5f;
        const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
        const float fx = x - float(x0), fy = y - float(y0);
        auto at = [&](int i, int j) {
            i = ((i % size) + size) % size;
            j = ((j % size) + size) % size;
            const tspace::RGB8 c = texels[std::size_t(j) * std::size_t(size) + std::size_t(i)];
            return glm::vec3(c.r, c.g, c.b) / 255.0f;
        };
        const glm::vec3 rgb = glm::mix(glm::mix(at(x0, y0), at(x0 + 1, y0), fx), glm::mix(at(x0, y0 + 1), at(x0 + 1, y0 + 1), fx), fy);
        return glm::normalize(rgb * 2.0f - 1.0f);
    }
};

inline NormalMap brick_normal_map(int size = 128) {
    NormalMap map;
    map.size = size;
    auto height = [size](int x, int y) {
        const float u = float(x) / float(size) * 4.0f, v = float(y) / float(size) * 8.0f;  // 4 x 8 bricks
        const float row = std::floor(v);
        const float uu = u + (int(row) % 2 ? 0.5f : 0.0f);
        const float du = std::min(uu - std::floor(uu), std::ceil(uu) - uu), dv = std::min(v - row, row + 1.0f - v);
        return std::min(1.0f, std::min(du * 6.0f, dv * 3.0f) * 4.0f);  // mortar at the edges, flat brick inside
    };
    std::vector<glm::vec3> n(std::size_t(size) * std::size_t(size));
    tspace::height_to_normals(height, size, size, 2.0f, tspace::Edge::wrap, tspace::Slope::sobel, n.data());
    for (const glm::vec3& v : n) map.texels.push_back(tspace::encode_rgb8(v));
    return map;
}

// An RGB8 image, row 0 at the top.
struct Frame {
    int width = 0, height = 0;
    std::vector<std::uint8_t> rgb;
};

struct View {
    glm::mat4 model{1.0f}, view_proj{1.0f};
    glm::vec3 light_pos{0.5f, 1.0f, 2.0f}, view_pos{0.0f, 0.0f, 3.0f};
    glm::vec3 albedo{0.8f, 0.55f, 0.4f};
};

inline glm::mat4 default_view_proj(int width, int height) {
    return glm::perspective(glm::radians(45.0f), float(width) / float(height), 0.1f, 10.0f) *
           glm::lookAt(glm::vec3(0, 0, 3), glm::vec3(0), glm::vec3(0, 1, 0));
}

// The lab's rotation over time (LearnOpenGL's normal-mapping chapter, which the lab follows): -10 degrees per
// second about normalize(1, 0, 1). No rotation effect, no rotation.
inline glm::mat4 object_model(const SceneObject& o, float seconds) {
    if (!o.rotation) return glm::mat4(1.0f);
    return glm::rotate(glm::mat4(1.0f), glm::radians(seconds * -10.0f), glm::normalize(glm::vec3(1.0f, 0.0f, 1.0f)));
}

inline View object_view(const SceneObject& o, float seconds, int width, int height) {
    View v;
    v.model = object_model(o, seconds);
    v.view_proj = default_view_proj(width, height);
    return v;
}

// A scene ready to draw: each object's mesh with only its streams, and the brick map only if some material
// uses it (a scene without normal maps never builds one).
struct PreparedObject {
    SceneObject object;
    PreparedMesh mesh;
};
struct PreparedScene {
    std::vector<PreparedObject> objects;
    NormalMap normal_map;  // size 0: no material has a normal map
    PrepareStats stats;
    const NormalMap* map() const { return normal_map.size ? &normal_map : nullptr; }
};

inline bool prepare_scene(const Scene& scene, const std::string& scene_dir, PreparedScene& out, std::string& error) {
    out = PreparedScene{};
    for (const SceneObject& o : scene.objects) {
        PreparedObject p{o, {}};
        if (!prepare_object(o, scene_dir, out.stats, p.mesh, error)) return false;
        if (o.normal_map && !out.normal_map.size) out.normal_map = brick_normal_map();
        out.objects.push_back(std::move(p));
    }
    return true;
}

}  // namespace example
