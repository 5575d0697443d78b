// libFuzzer target: bytes -> an OBJ file (loaded both triangulated and with quads kept, UVs required or not)
// and the same bytes as CLI arguments. Invariants: a load either fails with "FILE: ..." or gives a mesh whose
// indices are in range and whose numbers are finite; tangents of a loaded mesh are finite; its glTF file
// (what `tspace tangents IN.obj -o OUT.glb` writes) reads back with the faces' triangles, indices in range,
// unit normals and tangents and w = +-1; argument parsing either throws CliError with exit code 1 or 2 or
// returns a command it knows.
#include "../cli/args.hpp"
#include "../tests/gltf_read.hpp"

#include <tspace/gltf.hpp>
#include <tspace/obj.hpp>
#include <tspace/tspace.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <unistd.h>
#include <vector>

namespace {
void check(bool ok) {
    if (!ok) std::abort();
}

bool unit(const float* v, int n) {
    double l2 = 0;
    for (int k = 0; k < n; ++k) l2 += double(v[k]) * double(v[k]);
    return std::abs(std::sqrt(l2) - 1.0) <= 1e-6;
}

// write_gltf on a loaded mesh and its MikkTSpace frames, read back.
void check_gltf(const std::string& glb, const tspace::ObjMesh& m, const std::vector<glm::vec4>& corners, tspace::FaceSizes faces) {
    const tspace::GltfWriteResult w = tspace::write_gltf(glb, m.view(), corners.data(), faces);
    if (m.indices.empty()) {  // glTF has no empty accessors
        check(!w.ok);
        return;
    }
    check(w.ok);
    test::GltfPrimitive g;
    check(test::load_gltf(glb, g));
    std::remove(glb.c_str());
    const std::vector<float> &nrm = g.normals, &tan = g.tangents;
    const std::vector<std::uint32_t>& idx = g.indices;
    std::size_t triangles = m.indices.size() / 3;
    if (faces.sizes) {
        triangles = 0;
        for (std::size_t f = 0; f < faces.count; ++f) triangles += faces.sizes[f] - 2u;
    }
    check(idx.size() == 3 * triangles && nrm.size() == 3 * w.vertex_count && tan.size() == 4 * w.vertex_count);
    for (const std::uint32_t i : idx) check(i < w.vertex_count);
    for (std::size_t v = 0; v < w.vertex_count; ++v)
        check(unit(&nrm[3 * v], 3) && unit(&tan[4 * v], 3) && (tan[4 * v + 3] == 1.0f || tan[4 * v + 3] == -1.0f));
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    static const std::string path = (std::filesystem::temp_directory_path() / ("tspace_fuzz_" + std::to_string(getpid()) + ".obj")).string(),
                             glb = path + ".glb";
    // Registered after path is made, so it runs before path's destructor: a run leaves no file behind.
    static const bool removed_at_exit = std::atexit([] { std::remove(path.c_str()); std::remove(glb.c_str()); }) == 0;
    (void)removed_at_exit;
    {
        std::FILE* f = std::fopen(path.c_str(), "wb");
        if (!f) return 0;
        std::fwrite(data, 1, size, f);
        std::fclose(f);
    }
    // Per require_uvs: the triangulating load's triangles (0: refused, as it is where a quad uses a vertex
    // defined after its group, which the untriangulated load keeps).
    std::size_t triangles_loaded[2] = {0, 0};
    for (int mode = 0; mode < 4; ++mode) {
        tspace::ObjLoadOptions o;
        o.triangulate = mode < 2;
        o.require_uvs = mode % 2 == 0;
        const tspace::ObjResult r = tspace::load_obj(path, o);
        if (!r.ok) {
            check(r.error.rfind(path + ":", 0) == 0);
            continue;
        }
        const tspace::ObjMesh& m = r.mesh;
        if (o.triangulate) {
            triangles_loaded[mode % 2] = m.triangle_count();
        } else {
            // Quads kept, polygons as the triangulating load's triangles: as many triangles once quads split.
            std::size_t corners = 0, triangles = 0;
            for (std::uint8_t k : m.face_sizes) { check(k == 3 || k == 4); corners += k; triangles += k - 2u; }
            check(corners == m.indices.size() && m.face_lines.size() == m.face_sizes.size());
            check(triangles == triangles_loaded[mode % 2] || triangles_loaded[mode % 2] == 0);
        }
        for (std::uint32_t i : m.indices) check(i < m.positions.size());
        for (std::size_t v = 0; v < m.positions.size(); ++v)
            for (int k = 0; k < 3; ++k) check(std::isfinite(m.positions[v][k]) && std::isfinite(m.normals[v][k]));
        std::vector<glm::vec4> corners(m.indices.size() + 1);
        const tspace::FaceSizes faces{m.face_sizes.empty() ? nullptr : m.face_sizes.data(), m.face_sizes.size()};
        check(tspace::generate_mikktspace_corners(m.view(), corners.data(), faces).ok());
        for (std::size_t c = 0; c < m.indices.size(); ++c) check(std::isfinite(corners[c].x) && std::isfinite(corners[c].y) && std::isfinite(corners[c].z));
        check_gltf(glb, m, corners, faces);
        if (!m.face_sizes.empty()) continue;
        std::vector<glm::vec4> t(tspace::output_capacity(tspace::Method::fast, m.view()) + 1);
        std::vector<std::uint32_t> idx(m.indices.size() + 1);
        tspace::TangentOutput out;
        out.tangents = &t[0].x;
        out.capacity = t.size();
        out.indices = idx.data();
        const tspace::Report rep = tspace::generate_tangents(m.view(), out, {tspace::Method::fast});
        check(rep.ok());
        for (std::size_t v = 0; v < rep.vertex_count; ++v) check(std::isfinite(t[v].x) && std::abs(glm::length(glm::vec3(t[v])) - 1.0f) <= 1e-6f);
    }
    // The same bytes as an argument vector (split at NUL and newline).
    std::vector<std::string> words{"tspace"};
    std::string cur;
    for (std::size_t i = 0; i < size && words.size() < 16; ++i) {
        const char ch = char(data[i]);
        if (ch == '\0' || ch == '\n') { words.push_back(cur); cur.clear(); }
        else cur += ch;
    }
    if (!cur.empty()) words.push_back(cur);
    std::vector<const char*> argv;
    for (const std::string& w : words) argv.push_back(w.c_str());
    try {
        const tspace_cli::Args a = tspace_cli::parse_args(int(argv.size()), argv.data());
        check(a.command == "tangents" || a.command == "inspect");
        check(!a.input.empty());
        check(a.command != "tangents" || !a.output.empty());
        // Options a method would ignore are refused, never accepted silently.
        check(a.threads >= 1 && a.threads <= tspace::kMikkMaxThreads && (a.threads == 1 || a.options.method == tspace::Method::mikktspace));
        check(!a.keep_quads || a.options.method == tspace::Method::mikktspace);
        check(a.options.weighting == tspace::Weighting::automatic || a.options.method == tspace::Method::fast ||
              a.options.method == tspace::Method::quality);
    } catch (const tspace_cli::CliError& e) {
        check((e.code == 1 || e.code == 2) && !e.message.empty());
    }
    return 0;
}
