// libFuzzer target: bytes -> a mesh in raw float bit patterns (NaN, Inf, subnormals and huge values all
// reachable) with random 16/32-bit indices or none, run through every method. Checks the invariants, not
// only "no crash": a status that is not ok writes nothing and is the input's fault (whole triangles, indices in
// range: the output is sized by output_capacity); an ok status gives w = +-1 and finite frames
// everywhere, unit frames for flat/fast/quality, orthogonal to N wherever N is a valid normal. flat and fast
// are also run with their scalar passes alone (the vector blocks must give their bits, report and all), and
// mikktspace's per-corner frames with its lanes and one-group shortcut against the scalar code walking every
// vertex's groups (also with quads, where the bytes ask), and indexed input against its corners unindexed (the
// same bits: the reference never trusts the index list). UnusedVertices::untouched must give, wherever a
// corner uses the vertex, the bytes of the default call on the used index range alone, and leave every other
// input vertex's outputs alone.
#define DOCTEST_CONFIG_DISABLE  // (support.hpp's helpers without a test runner, as in bench/)
#include "../tests/support.hpp"

#include <tspace/tspace.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace {

// The input's bytes in order; past the end zeros, or (`endless`) a splitmix64 stream seeded by the whole
// input, so that a short input still makes a whole mesh of varied values.
struct Reader {
    const std::uint8_t* p;
    std::size_t n;
    bool endless = false;
    std::uint64_t state = 0;
    void seed_from(const std::uint8_t* data, std::size_t size) {
        state = 1469598103934665603ull;  // FNV-1a
        for (std::size_t i = 0; i < size; ++i) state = (state ^ data[i]) * 1099511628211ull;
        endless = true;
    }
    template <class T>
    T get() {
        T v{};
        if (n >= sizeof(T)) {
            std::memcpy(&v, p, sizeof(T));
            p += sizeof(T);
            n -= sizeof(T);
        } else if (endless) {
            const std::uint64_t z = tspace::detail::mix64(state += 0x9E3779B97F4A7C15ull);  // splitmix64's step
            std::memcpy(&v, &z, sizeof(T));
        }
        return v;
    }
};

void check(bool ok) {
    if (!ok) std::abort();
}

// Outputs for one call, pre-filled with markers (so a test sees what was written), one past the capacity.
struct MarkedOutputs {
    std::vector<glm::vec4> tangents;
    std::vector<glm::vec3> bitangents;
    std::vector<std::uint32_t> remap, indices;
    tspace::TangentOutput out;
    MarkedOutputs(std::size_t capacity, std::size_t corners, bool with_bitangents)
        : tangents(capacity + 1, glm::vec4(-7.0f)), bitangents(capacity + 1, glm::vec3(-7.0f)),
          remap(capacity + 1, 0xdeadbeef), indices(corners + 1, 0xdeadbeef) {
        out.tangents = &tangents[0].x;
        out.bitangents = with_bitangents ? &bitangents[0].x : nullptr;
        out.capacity = capacity;
        out.remap = remap.data();
        out.indices = indices.data();
    }
    MarkedOutputs(const MarkedOutputs&) = delete;  // (out points into the vectors)
    bool same_bytes(const MarkedOutputs& o) const {
        return test::same_bytes(tangents, o.tangents) && test::same_bytes(bitangents, o.bitangents) && remap == o.remap &&
               indices == o.indices;
    }
};

// flat's or fast's scalar pass alone (kLanes 1).
tspace::Report scalar_pass(tspace::Method method, tspace::Weighting weighting, const tspace::MeshInput& m,
                           const tspace::TangentOutput& out) {
    tspace::Workspace ws;
    return method == tspace::Method::flat ? tspace::detail::flat_frames<1>(m, out) : tspace::detail::fast_frames<1>(m, out, weighting, ws);
}

// One Workspace kept from input to input, as an engine keeps one: every call through it must give what a fresh
// workspace gives, whatever the inputs before left in it. (A failure here may need those inputs too: replay the
// run's inputs in order, not the one input alone.)
tspace::Workspace& persistent_workspace() {
    static tspace::Workspace ws;
    return ws;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    Reader in{data, size};
    const std::uint8_t header = in.get<std::uint8_t>();
    if (header & 64) in.seed_from(data, size);
    const std::size_t nv = in.get<std::uint8_t>() % 48;
    const int index_mode = header % 3;  // none, u16, u32
    const std::size_t ni = index_mode ? 3 * (in.get<std::uint8_t>() % 32) + (header >> 7) : 0;  // sometimes not % 3
    std::vector<glm::vec3> pos(nv), nrm(nv);
    std::vector<glm::vec2> uv(nv);
    std::vector<std::uint16_t> i16(ni);
    std::vector<std::uint32_t> i32(ni);
    if (header & 64) {
        // A sheet: vertex v on a grid `width` columns wide, triangulated quad by quad (indices wrapping at nv),
        // positions and UVs the grid point jittered, normals near +z; now and then a mirrored UV, a flipped
        // normal, a stray index or raw float bits. So whole vector blocks of sound triangles, one-group fans
        // and mirror seams are common, and every hard case is still reachable. The input never runs out.
        const std::size_t width = 2 + in.get<std::uint8_t>() % 7;
        auto jitter = [&](float size) -> float {
            const std::uint8_t b = in.get<std::uint8_t>();
            return b == 255 ? in.get<float>() : float(int(b) - 127) / 254.0f * size;
        };
        for (std::size_t v = 0; v < nv; ++v) {
            const float col = float(v % width), row = float(v / width);
            const std::uint8_t quirks = in.get<std::uint8_t>();
            pos[v] = {col + jitter(0.5f), row + jitter(0.5f), jitter(2.0f)};
            uv[v] = {(quirks & 7) == 0 ? -col : col + jitter(0.25f), row + jitter(0.25f)};
            nrm[v] = {jitter(1.0f), jitter(1.0f), (quirks >> 3 & 15) == 0 ? -1.0f : 1.0f + jitter(0.5f)};
        }
        for (std::size_t i = 0; i < ni; ++i) {
            const std::size_t t = i / 3, quad = t / 2, c = i % 3, v = quad + quad / (width - 1);  // quad's lower left
            const std::size_t corner[2][3] = {{v, v + 1, v + width}, {v + 1, v + width + 1, v + width}};
            const std::uint16_t stray = in.get<std::uint16_t>();  // mostly the grid's corner, rarely anything
            i32[i] = stray == 0xFFFF   ? in.get<std::uint32_t>()
                     : stray >= 0xFF00 ? std::uint32_t(stray % (nv + 1))  // nv itself is out of range
                                       : std::uint32_t(nv ? corner[t % 2][c] % nv : 0);
            i16[i] = std::uint16_t(i32[i]);
        }
    } else {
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
        for (std::size_t i = 0; i < ni; ++i) {
            const std::uint8_t b = in.get<std::uint8_t>();
            i32[i] = b == 255 ? in.get<std::uint32_t>() : std::uint32_t(b % (nv + 1));  // nv itself is out of range
            i16[i] = std::uint16_t(i32[i]);
        }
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
        MarkedOutputs primary(cap, mesh.corner_count(), (header & 8) != 0);
        const tspace::TangentOutput& out = primary.out;
        const std::vector<glm::vec4>& t = primary.tangents;
        const std::vector<glm::vec3>& b = primary.bitangents;
        const std::vector<std::uint32_t>& remap = primary.remap;
        const std::vector<std::uint32_t>& idx = primary.indices;
        // Header bits 4-5 pick automatic, none, area or angle; automatic with layout bit 7 set is angle_area.
        const tspace::Weighting weighting =
            (header >> 4 & 3) == 0 && (layout & 128) ? tspace::Weighting::angle_area : tspace::Weighting(header >> 4 & 3);
        const tspace::Report r = tspace::generate_tangents(mesh, out, {method, weighting});
        {
            MarkedOutputs reused(cap, mesh.corner_count(), (header & 8) != 0);
            check(test::same_report(tspace::generate_tangents(mesh, reused.out, {method, weighting}, &persistent_workspace()), r) &&
                  reused.same_bytes(primary));
        }
        if (method == tspace::Method::flat || method == tspace::Method::fast) {
            // The scalar pass into a second set of outputs: the same report and the same bytes everywhere
            // (markers included, so it writes what the vector blocks write and nothing more).
            MarkedOutputs scalar(cap, mesh.corner_count(), (header & 8) != 0);
            check(test::same_report(scalar_pass(method, weighting, mesh, scalar.out), r) && scalar.same_bytes(primary));
        }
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
            if (out.bitangents) {  // every method (mikktspace's weld wrote NaN for a NaN normal until session 32)
                const glm::vec3 bb = b[v];
                check(std::isfinite(bb.x) && std::isfinite(bb.y) && std::isfinite(bb.z));
            }
            if (method == tspace::Method::mikktspace) continue;  // the reference's frames (zeros included)
            const glm::dvec3 T = glm::dvec3(glm::vec3(x));
            check(std::abs(glm::length(T) - 1.0) <= 1e-6);
            const glm::dvec3 n(nrm[remap[v]]);
            const double l = glm::length(n);
            if (std::isfinite(l) && l > 0.0) check(std::abs(glm::dot(T, n / l)) <= 1e-6);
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
        const tspace::Report r2 = tspace::generate_tangents(strided, out2, {method, weighting});
        check(r2.ok() && r2.vertex_count == r.vertex_count && r2.split_vertices == r.split_vertices &&
              r2.fallback_frames == r.fallback_frames && r2.mirrored == r.mirrored);
        for (std::size_t v = 0; v < r.vertex_count; ++v) {
            check(std::memcmp(&t2[5 * v], &t[v], 16) == 0);
            if (out.bitangents) check(std::memcmp(&b2[4 * v], &b[v], 12) == 0);
        }
        check(remap2 == remap && idx2 == idx);

        // UnusedVertices::untouched: at every vertex some corner uses, the bytes the used index range gets on
        // its own (vertices first .. end - 1, indices less first, the default call), its split copies after all
        // input vertices; markers at every other input vertex, each of which is counted. flat has no per-vertex
        // output: there the option changes nothing. (Unindexed, every vertex is used: the range is the mesh.)
        tspace::Options untouched{method, weighting, tspace::UnusedVertices::untouched};
        if (method == tspace::Method::flat) {
            MarkedOutputs skipping(cap, mesh.corner_count(), (header & 8) != 0);
            check(test::same_report(tspace::generate_tangents(mesh, skipping.out, untouched), r) && skipping.same_bytes(primary));
            continue;
        }
        const std::size_t nv_in = mesh.vertex_count, nc_in = mesh.corner_count();
        std::vector<bool> used(nv_in, !mesh.indexed());
        for (std::size_t c = 0; c < nc_in; ++c) used[mesh.corner_vertex(c)] = true;
        std::size_t first = nv_in, end = 0;
        for (std::size_t v = 0; v < nv_in; ++v)
            if (used[v]) { first = std::min(first, v); end = v + 1; }
        if (first > end) first = end = 0;
        const std::size_t span = end - first;
        tspace::MeshInput range = mesh;
        std::vector<std::uint32_t> range_indices;
        if (span != nv_in) {
            range = tspace::detail::vertex_range(mesh, {first, end});
            for (std::size_t c = 0; c < nc_in; ++c) range_indices.push_back(mesh.corner_vertex(c) - std::uint32_t(first));
            range.indices = {range_indices.empty() ? nullptr : range_indices.data(), tspace::IndexType::u32, nc_in};
        }
        MarkedOutputs own(tspace::output_capacity(method, range), nc_in, (header & 8) != 0);
        const tspace::Report ra = tspace::generate_tangents(range, own.out, {method, weighting});
        check(ra.ok());
        if (span == nv_in) check(test::same_report(ra, r) && own.same_bytes(primary));  // (the same call)
        const std::size_t splits = ra.split_vertices;
        MarkedOutputs skipping(std::max(cap, nv_in + splits), nc_in, (header & 8) != 0);
        const tspace::Report ru = tspace::generate_tangents(mesh, skipping.out, untouched);
        check(ru.ok() && ru.split_vertices == splits && ru.vertex_count == nv_in + splits);
        std::size_t unused = 0, unused_in_range = 0;
        const auto same_vertex = [&](std::size_t v, std::size_t w) {
            return std::memcmp(&skipping.tangents[v], &own.tangents[w], 16) == 0 &&
                   std::memcmp(&skipping.bitangents[v], &own.bitangents[w], 12) == 0 && skipping.remap[v] == own.remap[w] + first;
        };
        for (std::size_t v = 0; v < nv_in; ++v) {
            if (used[v]) {
                check(same_vertex(v, v - first));
                continue;
            }
            ++unused;
            unused_in_range += v >= first && v < end;
            check(skipping.tangents[v] == glm::vec4(-7.0f) && skipping.bitangents[v] == glm::vec3(-7.0f) && skipping.remap[v] == 0xdeadbeef);
        }
        for (std::size_t j = 0; j < splits; ++j) check(same_vertex(nv_in + j, span + j));
        check(skipping.tangents[nv_in + splits] == glm::vec4(-7.0f));
        for (std::size_t c = 0; c < nc_in; ++c) {
            const std::uint32_t o = own.indices[c];
            check(skipping.indices[c] == (o < span ? o + first : o - span + nv_in));
        }
        check(ru.unused_vertices == unused);
        // fast and quality count the default's frames for the range's unused vertices as fallbacks; mikktspace
        // counts zeros only.
        check(ru.fallback_frames + (method == tspace::Method::mikktspace ? 0 : unused_in_range) == ra.fallback_frames);
    }

    // mikktspace per corner, triangles or (layout bit 2) faces of 4 and 3 corners as layout's higher bits say.
    const std::size_t nc = mesh.corner_count();
    std::vector<std::uint8_t> sizes;
    if (layout & 4)
        for (std::size_t c = 0, bit = 3; c < nc; c += sizes.back(), bit = bit == 7 ? 3 : bit + 1)
            sizes.push_back(std::uint8_t(nc - c >= 4 && (layout >> bit & 1) ? 4 : 3));  // a last face may overrun
    const tspace::FaceSizes faces{sizes.empty() ? nullptr : sizes.data(), sizes.size()};
    std::vector<glm::vec4> lanes(nc + 1, glm::vec4(-7.0f)), walked(nc + 1, glm::vec4(-7.0f));
    tspace::Workspace ws_walked;
    tspace::detail::MikkShortcut scalar;
    scalar.enabled = false;
    scalar.lanes = false;
    // (The lanes through the persistent workspace, quads and all: the walk's fresh one is the comparison.)
    const tspace::Report rl = tspace::detail::mikktspace_frames(mesh, lanes.data(), faces, persistent_workspace());
    const tspace::Report rw = tspace::detail::mikktspace_frames(mesh, walked.data(), faces, ws_walked, 1, &scalar);
    check(test::same_report(rl, rw));
    for (std::size_t c = 0; c <= nc; ++c)
        for (int k = 0; k < 4; ++k)  // the same bits, or NaN in both (a NaN's sign is not the reference's output)
            check(std::memcmp(&lanes[c][k], &walked[c][k], 4) == 0 || (std::isnan(lanes[c][k]) && std::isnan(walked[c][k])));
    // The reference never trusts the index list: the same corners unindexed (every corner its own vertex, which
    // the weld must find again) give the same frames and report (NaN corners included: a NaN vertex's corners
    // are vertices of their own either way).
    if (rl.ok() && mesh.indexed()) {
        std::vector<glm::vec3> corner_pos(nc), corner_nrm(nc);
        std::vector<glm::vec2> corner_uv(nc);
        for (std::size_t c = 0; c < nc; ++c) {
            const std::uint32_t v = mesh.corner_vertex(c);
            corner_pos[c] = pos[v];
            corner_nrm[c] = nrm[v];
            corner_uv[c] = uv[v];
        }
        const tspace::MeshInput corners = tspace::make_mesh(corner_pos.data(), corner_nrm.data(), corner_uv.data(), nc);
        std::vector<glm::vec4> unindexed(nc + 1, glm::vec4(-7.0f));
        const tspace::Report ru = tspace::detail::mikktspace_frames(corners, unindexed.data(), faces, persistent_workspace());
        check(test::same_report(rl, ru));
        check(std::memcmp(lanes.data(), unindexed.data(), (nc + 1) * sizeof(glm::vec4)) == 0);
    }
    return 0;
}
