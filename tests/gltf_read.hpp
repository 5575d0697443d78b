// Reading back what tspace::write_gltf wrote (tinygltf), for test_gltf and fuzz_obj_cli.
#pragma once

#include <tiny_gltf.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace test {

// Accessor `index`'s elements (`components` values of T each), copied out of its buffer view.
template <class T>
std::vector<T> accessor_data(const tinygltf::Model& m, int index, int components) {
    const tinygltf::Accessor& a = m.accessors[std::size_t(index)];
    const tinygltf::BufferView& v = m.bufferViews[std::size_t(a.bufferView)];
    const unsigned char* p = m.buffers[std::size_t(v.buffer)].data.data() + v.byteOffset + a.byteOffset;
    std::vector<T> out(a.count * std::size_t(components));
    std::memcpy(out.data(), p, out.size() * sizeof(T));
    return out;
}

// The one primitive write_gltf writes, as flat arrays: 3, 3, 2 and 4 floats per vertex, and the triangle list.
struct GltfPrimitive {
    std::vector<float> positions, normals, uvs, tangents;
    std::vector<std::uint32_t> indices;
};

// The primitive of the file at `path` (.glb binary, else .gltf JSON); false where tinygltf cannot read it or it
// has no mesh.
inline bool load_gltf(const std::string& path, GltfPrimitive& out) {
    tinygltf::Model model;
    tinygltf::TinyGLTF loader;
    std::string err, warn;
    const bool binary = path.size() > 4 && path.compare(path.size() - 4, 4, ".glb") == 0;
    if (!(binary ? loader.LoadBinaryFromFile(&model, &err, &warn, path) : loader.LoadASCIIFromFile(&model, &err, &warn, path)) ||
        model.meshes.size() != 1 || model.meshes[0].primitives.size() != 1)
        return false;
    const tinygltf::Primitive& prim = model.meshes[0].primitives[0];
    out.positions = accessor_data<float>(model, prim.attributes.at("POSITION"), 3);
    out.normals = accessor_data<float>(model, prim.attributes.at("NORMAL"), 3);
    out.uvs = accessor_data<float>(model, prim.attributes.at("TEXCOORD_0"), 2);
    out.tangents = accessor_data<float>(model, prim.attributes.at("TANGENT"), 4);
    out.indices = accessor_data<std::uint32_t>(model, prim.indices, 1);
    return true;
}

}  // namespace test
