// tspace: glTF 2.0 output (.glb or .gltf with the buffer embedded) through tinygltf (Debian's shared
// libtinygltf; link tspace::gltf). glTF is where MikkTSpace tangents are required, so this writes the welded
// vertex buffer with POSITION, NORMAL, TEXCOORD_0 and TANGENT in glTF's conventions:
//   - UV origin top-left: v_gltf = 1 - v (tspace and OBJ use bottom-left);
//   - flipping v reverses dP/dv, so the handedness is negated: w_gltf = -w (what the MikkTSpace npm README
//     prescribes for glTF), and bitangent = w_gltf * cross(N, T) holds for the glTF UVs;
//   - normals and tangents unit length, w exactly +-1 (the validator requires both).
// Vertices are the unique (position, normal, uv, tangent) values of the corners, in first-use order; quads
// (FaceSizes) become the two triangles MikkTSpace split them into.
#pragma once

#include <tspace/accumulate.hpp>
#include <tspace/basis.hpp>
#include <tspace/mesh.hpp>
#include <tspace/mikktspace.hpp>
#include <tspace/output_file.hpp>
#include <tspace/seams.hpp>

#include <tiny_gltf.h>

#include <algorithm>
#include <array>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <ostream>
#include <streambuf>
#include <string>
#include <vector>

namespace tspace {

struct WeldedVertices {
    std::vector<std::uint32_t> remap;    // per output vertex: the corner it was first seen at
    std::vector<std::uint32_t> indices;  // per corner: its output vertex
    // invalid_argument (a stream or the tangents missing) or index_out_of_range (bad_corner: the first corner
    // whose index is past the vertices); remap and indices are then empty.
    Status status = Status::ok;
    std::size_t bad_corner = SIZE_MAX;
    bool ok() const { return status == Status::ok; }
};

namespace detail {
// weld_corners on input already checked (write_gltf's gltf_input_error checks more than weld_corners does).
inline WeldedVertices weld_checked_corners(const MeshInput& mesh, const glm::vec4* corner_tangents) {
    WeldedVertices w;
    const std::size_t nc = mesh.corner_count();
    w.indices.resize(nc);
    struct Key {
        float f[12];
        bool operator==(const Key& o) const { return std::memcmp(f, o.f, sizeof f) == 0; }
    };
    const auto hash = [](const Key& k) {
        std::uint64_t h = 0x243F6A8885A308D3ull;
        for (float x : k.f) h = detail::mix64(h ^ detail::float_bits(x));
        return h;
    };
    detail::FirstUseRanks<Key, decltype(hash)> seen(hash);
    for (std::size_t c = 0; c < nc; ++c) {
        const std::uint32_t v = mesh.corner_vertex(c);
        const glm::vec3 p = mesh.positions[v], n = mesh.normals[v];
        const glm::vec2 t = mesh.uvs[v];
        const glm::vec4 g = corner_tangents[c];
        Key k{{p.x, p.y, p.z, n.x, n.y, n.z, t.x, t.y, g.x, g.y, g.z, g.w}};
        for (float& x : k.f)
            if (x == 0.0f) x = 0.0f;  // +0 and -0 weld
        const auto [rank, inserted] = seen.insert(k);
        if (inserted) w.remap.push_back(std::uint32_t(c));
        w.indices[c] = rank;
    }
    return w;
}
}  // namespace detail

// Unique (position, normal, uv, tangent) values over the corners: the indexed vertex buffer an engine
// wants from per-corner frames (split exactly where frames differ), ranked in first-use order. The streams
// and indices are checked first (a public entry point: an index past the vertices would read outside them).
inline WeldedVertices weld_corners(const MeshInput& mesh, const glm::vec4* corner_tangents) {
    WeldedVertices w;
    if (mesh.corner_count() == 0) return w;
    if (!detail::streams_present(mesh) || !corner_tangents) {
        w.status = Status::invalid_argument;
        return w;
    }
    if (const std::size_t bad = detail::first_bad_corner(mesh); bad != SIZE_MAX) {
        w.status = Status::index_out_of_range;
        w.bad_corner = bad;
        return w;
    }
    return detail::weld_checked_corners(mesh, corner_tangents);
}

struct GltfWriteResult {
    bool ok = false;
    std::string error;
    std::size_t vertex_count = 0;
    std::size_t replaced_tangents = 0;  // zero tangents (MikkTSpace gives some) replaced by a frame from N
};

// Why `mesh` cannot be written as glTF ("" when it can): streams, whole triangles and indices as
// generate_tangents needs them, and finite positions and UVs at every corner (glTF has no NaN or Inf;
// invalid normals and zero or non-finite tangents are replaced, see write_gltf).
inline std::string gltf_input_error(const MeshInput& mesh, const glm::vec4* corner_tangents, FaceSizes faces = {}) {
    const std::size_t nc = mesh.corner_count();
    if (nc == 0) return "the mesh has no triangles (a glTF accessor cannot be empty)";
    if (!detail::streams_present(mesh)) return "the mesh has no position, normal or UV stream, or no index buffer";
    if (!corner_tangents) return "no tangents given";
    if (!faces.sizes && nc % 3 != 0) return std::to_string(nc) + " corners are not whole triangles";
    if (faces.sizes) {
        std::size_t corners = 0;
        for (std::size_t f = 0; f < faces.count; ++f) {
            if (faces.sizes[f] != 3 && faces.sizes[f] != 4)
                return "face " + std::to_string(f) + " has " + std::to_string(faces.sizes[f]) + " corners (glTF output takes triangles and quads)";
            corners += faces.sizes[f];
        }
        if (corners != nc) return "the face sizes add up to " + std::to_string(corners) + " corners, the mesh has " + std::to_string(nc);
    }
    // The face or triangle holding corner c, for a message (the faces are walked only when one is needed).
    auto where = [&](std::size_t c) {
        if (!faces.sizes) return "triangle " + std::to_string(c / 3);
        std::size_t f = 0;
        for (std::size_t first = 0; first + faces.sizes[f] <= c; first += faces.sizes[f++]) {}
        return "face " + std::to_string(f);
    };
    const std::size_t bad = detail::first_bad_corner(mesh);
    if (bad != SIZE_MAX) return where(bad) + " has a vertex index out of range";
    for (std::size_t c = 0; c < nc; ++c) {
        const std::uint32_t v = mesh.corner_vertex(c);
        const glm::vec3 p = mesh.positions[v];
        const glm::vec2 uv = mesh.uvs[v];
        if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)))
            return "vertex " + std::to_string(v) + " (" + where(c) + ") has a non-finite position";
        if (!(std::isfinite(uv.x) && std::isfinite(uv.y)))
            return "vertex " + std::to_string(v) + " (" + where(c) + ") has a non-finite UV";
    }
    return "";
}

namespace detail {
// A std::streambuf writing straight into a CheckedFile (which buffers, through stdio), for tinygltf's stream
// writer; a failed write fails the stream.
class CheckedFileBuf : public std::streambuf {
public:
    explicit CheckedFileBuf(CheckedFile& file) : file_(file) {}

protected:
    int_type overflow(int_type c) override {
        if (traits_type::eq_int_type(c, traits_type::eof())) return traits_type::not_eof(c);
        const char ch = traits_type::to_char_type(c);
        return file_.write(&ch, 1) ? c : traits_type::eof();
    }
    std::streamsize xsputn(const char* s, std::streamsize n) override { return file_.write(s, std::size_t(n)) ? n : 0; }

private:
    CheckedFile& file_;
};
}  // namespace detail

// Writes path (.glb in any case: binary; anything else: .gltf JSON with the buffer embedded). Written to a
// temporary beside it first (write_whole) and renamed, so a failure leaves no file behind; a mesh glTF
// cannot hold (gltf_input_error) is refused before anything is written. `faces` (as for
// generate_mikktspace_corners): quads are written as the two triangles MikkTSpace split them into, each
// corner with its quad corner's frame.
inline GltfWriteResult write_gltf(const std::string& path, const MeshInput& mesh, const glm::vec4* corner_tangents,
                                  FaceSizes faces = {}) {
    GltfWriteResult res;
    const std::string input_error = gltf_input_error(mesh, corner_tangents, faces);
    if (!input_error.empty()) {
        res.error = path + ": " + input_error;
        return res;
    }
    const WeldedVertices w = detail::weld_checked_corners(mesh, corner_tangents);  // (checked just above)
    const std::size_t nv = w.remap.size();
    res.vertex_count = nv;
    // The triangle list: the corners' vertices, or each face's triangles.
    std::vector<std::uint32_t> triangles;
    if (faces.sizes) {
        for (std::size_t f = 0, c = 0; f < faces.count; c += faces.sizes[f++]) {
            const std::array<std::uint8_t, 6> split =
                faces.sizes[f] == 3 ? std::array<std::uint8_t, 6>{0, 1, 2} : detail::mikk::quad_split(mesh, c);
            for (int k = 0; k < 3 * (faces.sizes[f] - 2); ++k) triangles.push_back(w.indices[c + split[std::size_t(k)]]);
        }
    }
    const std::vector<std::uint32_t>& tri_indices = faces.sizes ? triangles : w.indices;
    const std::size_t nc = tri_indices.size();

    std::vector<float> pos(3 * nv), nrm(3 * nv), uv(2 * nv), tan(4 * nv);
    float lo[3] = {FLT_MAX, FLT_MAX, FLT_MAX}, hi[3] = {-FLT_MAX, -FLT_MAX, -FLT_MAX};
    for (std::size_t i = 0; i < nv; ++i) {
        const std::uint32_t c = w.remap[i], v = mesh.corner_vertex(c);
        const glm::vec3 p = mesh.positions[v];
        glm::dvec3 n(mesh.normals[v]);
        n = is_valid_normal(n) ? n / std::sqrt(glm::dot(n, n)) : glm::dvec3(0, 0, 1);
        glm::vec4 t = corner_tangents[c];
        if (!(glm::dot(glm::vec3(t), glm::vec3(t)) > 0.0f)) {
            t = orthonormalize(glm::dvec3(0.0), n, double(t.w)).tangent;
            ++res.replaced_tangents;
        }
        const glm::dvec3 tu = glm::normalize(glm::dvec3(glm::vec3(t)));
        for (int k = 0; k < 3; ++k) {
            pos[3 * i + k] = p[k];
            lo[k] = std::min(lo[k], p[k]);
            hi[k] = std::max(hi[k], p[k]);
            nrm[3 * i + k] = float(n[k]);
            tan[4 * i + k] = float(tu[k]);
        }
        tan[4 * i + 3] = t.w < 0.0f ? 1.0f : -1.0f;  // w_gltf = -w
        const glm::vec2 t2 = mesh.uvs[v];
        uv[2 * i] = t2.x;
        uv[2 * i + 1] = 1.0f - t2.y;  // v_gltf = 1 - v
    }

    tinygltf::Model model;
    model.asset.version = "2.0";
    model.asset.generator = "tspace";
    tinygltf::Buffer buffer;
    auto append = [&buffer](const void* data, std::size_t bytes) {
        const std::size_t offset = buffer.data.size();
        buffer.data.resize(offset + bytes);
        std::memcpy(buffer.data.data() + offset, data, bytes);
        return offset;
    };
    auto add_view = [&](const void* data, std::size_t bytes, int target) {
        tinygltf::BufferView view;
        view.buffer = 0;
        view.byteOffset = append(data, bytes);
        view.byteLength = bytes;
        view.target = target;
        model.bufferViews.push_back(view);
        return int(model.bufferViews.size() - 1);
    };
    auto add_accessor = [&](int view, int component, int type, std::size_t count) {
        tinygltf::Accessor a;
        a.bufferView = view;
        a.componentType = component;
        a.type = type;
        a.count = count;
        model.accessors.push_back(a);
        return int(model.accessors.size() - 1);
    };
    tinygltf::Primitive prim;
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    const int ap = add_accessor(add_view(pos.data(), pos.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER), TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, nv);
    model.accessors[std::size_t(ap)].minValues = {lo[0], lo[1], lo[2]};
    model.accessors[std::size_t(ap)].maxValues = {hi[0], hi[1], hi[2]};
    prim.attributes["POSITION"] = ap;
    prim.attributes["NORMAL"] = add_accessor(add_view(nrm.data(), nrm.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER), TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, nv);
    prim.attributes["TEXCOORD_0"] = add_accessor(add_view(uv.data(), uv.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER), TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2, nv);
    prim.attributes["TANGENT"] = add_accessor(add_view(tan.data(), tan.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER), TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4, nv);
    prim.indices = add_accessor(add_view(tri_indices.data(), nc * 4, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER), TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, nc);
    model.buffers.push_back(std::move(buffer));
    tinygltf::Mesh gm;
    gm.name = "tspace";
    gm.primitives.push_back(prim);
    model.meshes.push_back(gm);
    tinygltf::Node node;
    node.mesh = 0;
    model.nodes.push_back(node);
    tinygltf::Scene scene;
    scene.nodes.push_back(0);
    model.scenes.push_back(scene);
    model.defaultScene = 0;

    const bool binary = has_extension(path, ".glb");  // in any case: OUT.GLB too
    // Through a stream on a checked file: tinygltf's own file writer checks no write, so a full disk left a
    // short .glb and a success.
    const FileWriteResult written = write_file_whole(path, [&](CheckedFile& file) {
        detail::CheckedFileBuf buf(file);
        std::ostream stream(&buf);
        return tinygltf::TinyGLTF().WriteGltfSceneToStream(&model, stream, !binary, binary);
    });
    res.ok = written.ok();
    if (!res.ok) res.error = written.message(path);
    return res;
}

}  // namespace tspace
