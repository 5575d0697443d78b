// Reading back what tspace::write_gltf wrote (tinygltf), for test_gltf and fuzz_obj_cli.
#pragma once

#include <tiny_gltf.h>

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

// The model in `path` (.glb binary, else .gltf JSON); false where tinygltf cannot read it.
inline bool load_gltf(const std::string& path, tinygltf::Model& model) {
    tinygltf::TinyGLTF loader;
    std::string err, warn;
    const bool binary = path.size() > 4 && path.compare(path.size() - 4, 4, ".glb") == 0;
    return binary ? loader.LoadBinaryFromFile(&model, &err, &warn, path) : loader.LoadASCIIFromFile(&model, &err, &warn, path);
}

}  // namespace test
