// libFuzzer target: bytes -> a mesh in raw float bit patterns (NaN, Inf, subnormals and huge values all
// reachable) with random 16/32-bit indices or none, run through every method. Checks the invariants, not
// only "no crash": a status that is not ok writes nothing and is the input's fault (whole triangles, indices in
// range: the output is sized by output_capacity); an ok status gives w = +-1 and finite frames
// everywhere, unit frames for flat/fast/quality, orthogonal to N wherever N is a valid normal.
#include <tspace/tspace.hpp>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace {

struct Reader {
    const std::uint8_t* p;
    std::size_t n;
    template <class T>
    T get() {
        T v{};
        if (n >= sizeof(T)) {
            std::memcpy(&v, p, sizeof(T));
            p += sizeof(T);
            n -= sizeof(T);
        }
        return v;
    }
};

void check(bool ok) {
    if (!ok) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    Reader in{data, size};
    const std::uint8_t header = in.get<std::uint8_t>();
    const std::size_t nv = in.get<std::uint8_t>() % 48;
    const int index_mode = header % 3;  // none, u16, u32
    const std::size_t ni = index_mode ? 3 * (in.get<std::uint8_t>() % 32) + (header >> 7) : 0;  // sometimes not % 3
    std::vector<glm::vec3> pos(nv), nrm(nv);
    std::vector<glm::vec2> uv(nv);
    for (std::size_t v = 0; v < nv; ++v) {
        // Either raw bits (anything) or a small lattice value (so coincidences and degeneracies are common).
        auto value = [&](void) -> float {
            const std::uint8_t tag = in.get<std::uint8_t>();
            if (tag & 1) return in.get<float>();
            return float(int(tag >> 1) % 5 - 2) * ((tag & 0x80) ? 0.5f : 1.0f);
        };
        pos[v] = {value(), value(), value()};
        nrm[v] = {value(), value(), value()};
        uv[v] = {value(), value()};
    }
    std::vector<std::uint16_t> i16(ni);
    std::vector<std::uint32_t> i32(ni);
    for (std::size_t i = 0; i < ni; ++i) {
        const std::uint8_t b = in.get<std::uint8_t>();
        i32[i] = b == 255 ? in.get<std::uint32_t>() : std::uint32_t(b % (nv + 1));  // nv itself is out of range
        i16[i] = std::uint16_t(i32[i]);
    }
    tspace::MeshInput mesh = tspace::make_mesh(pos.data(), nrm.data(), uv.data(), nv);
    if (index_mode == 1) mesh.indices = {i16.data(), tspace::IndexType::u16, ni};
    if (index_mode == 2) mesh.indices = {i32.data(), tspace::IndexType::u32, ni};
    if (!index_mode) mesh.vertex_count = nv - nv % 3 + (header >> 7 ? nv % 3 : 0);

    // The same mesh interleaved (position, UV, normal and 0-3 floats of padding per vertex, in a buffer that ends
    // with the last vertex's last float, so ASan sees any read past it), with strided outputs: every method must
    // give the packed layout's bits (the vector paths read strided streams differently).
    const std::uint8_t layout = size ? data[size - 1] : 0;
    const std::size_t stride = 8 + (layout & 3);  // floats
    std::vector<float> interleaved(mesh.vertex_count * stride, -3.0f);
    for (std::size_t v = 0; v < mesh.vertex_count; ++v) {
        std::memcpy(&interleaved[v * stride], &pos[v], 12);
        std::memcpy(&interleaved[v * stride + 3], &uv[v], 8);
        std::memcpy(&interleaved[v * stride + 5], &nrm[v], 12);
    }
    tspace::MeshInput strided = mesh;
    const float* base = interleaved.empty() ? nullptr : interleaved.data();
    strided.positions = {base, stride * 4};
    strided.uvs = {base ? base + 3 : nullptr, stride * 4};
    strided.normals = {base ? base + 5 : nullptr, stride * 4};

    for (tspace::Method method : {tspace::Method::flat, tspace::Method::fast, tspace::Method::quality, tspace::Method::mikktspace}) {
        const std::size_t cap = tspace::output_capacity(method, mesh);
        std::vector<glm::vec4> t(cap + 1, glm::vec4(-7.0f));
        std::vector<glm::vec3> b(cap + 1, glm::vec3(-7.0f));
        std::vector<std::uint32_t> remap(cap + 1, 0xdeadbeef), idx(mesh.corner_count() + 1, 0xdeadbeef);
        tspace::TangentOutput out;
        out.tangents = &t[0].x;
        out.bitangents = (header & 8) ? &b[0].x : nullptr;
        out.capacity = cap;
        out.remap = remap.data();
        out.indices = idx.data();
        const tspace::Report r = tspace::generate_tangents(mesh, out, {method, tspace::Weighting(header >> 4 & 3)});
        if (!r.ok()) {
            for (const glm::vec4& x : t) check(x == glm::vec4(-7.0f));  // nothing half-written
            for (const std::uint32_t x : idx) check(x == 0xdeadbeef);
            // At output_capacity with an index buffer, only the input can fail a call: a corner count that is
            // not whole triangles or no vertex streams (no vertices: an empty vector has no storage), or an index
            // out of range, the first triangle with one named.
            const std::size_t nc = mesh.corner_count();
            if (nc % 3 != 0 || !pos.data() || !nrm.data() || !uv.data()) {
                check(r.status == tspace::Status::invalid_argument);
                continue;
            }
            std::size_t first_bad = SIZE_MAX;
            for (std::size_t c = 0; c < nc && first_bad == SIZE_MAX; ++c)
                if (mesh.corner_vertex(c) >= mesh.vertex_count) first_bad = c / 3;
            check(r.status == tspace::Status::index_out_of_range && r.bad_triangle == first_bad);
            continue;
        }
        check(r.vertex_count <= cap);
        check(t[cap] == glm::vec4(-7.0f));  // nothing past the capacity
        for (std::size_t v = 0; v < r.vertex_count; ++v) {
            const glm::vec4 x = t[v];
            check(std::isfinite(x.x) && std::isfinite(x.y) && std::isfinite(x.z) && (x.w == 1.0f || x.w == -1.0f));
            check(remap[v] < mesh.vertex_count);
            if (method == tspace::Method::mikktspace) continue;  // the reference's frames (zeros included)
            const glm::dvec3 T = glm::dvec3(glm::vec3(x));
            check(std::abs(glm::length(T) - 1.0) <= 1e-6);
            const glm::dvec3 n(nrm[remap[v]]);
            const double l = glm::length(n);
            if (std::isfinite(l) && l > 0.0) check(std::abs(glm::dot(T, n / l)) <= 1e-6);
            if (out.bitangents) {
                const glm::vec3 bb = b[v];
                check(std::isfinite(bb.x) && std::isfinite(bb.y) && std::isfinite(bb.z));
            }
        }
        for (std::size_t c = 0; c < mesh.corner_count(); ++c) check(idx[c] < r.vertex_count);

        // The interleaved layout, tangents 20 and bitangents 16 bytes apart: the same bits.
        std::vector<float> t2(5 * cap + 5, -7.0f), b2(4 * cap + 4, -7.0f);
        std::vector<std::uint32_t> remap2(cap + 1, 0xdeadbeef), idx2(mesh.corner_count() + 1, 0xdeadbeef);
        tspace::TangentOutput out2 = out;
        out2.tangents = t2.data();
        out2.tangent_stride = 20;
        out2.bitangents = out.bitangents ? b2.data() : nullptr;
        out2.bitangent_stride = 16;
        out2.remap = remap2.data();
        out2.indices = idx2.data();
        const tspace::Report r2 = tspace::generate_tangents(strided, out2, {method, tspace::Weighting(header >> 4 & 3)});
        check(r2.ok() && r2.vertex_count == r.vertex_count && r2.split_vertices == r.split_vertices &&
              r2.fallback_frames == r.fallback_frames && r2.mirrored == r.mirrored);
        for (std::size_t v = 0; v < r.vertex_count; ++v) {
            check(std::memcmp(&t2[5 * v], &t[v], 16) == 0);
            if (out.bitangents) check(std::memcmp(&b2[4 * v], &b[v], 12) == 0);
        }
        check(remap2 == remap && idx2 == idx);
    }
    return 0;
}
