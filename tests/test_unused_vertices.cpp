// UnusedVertices::untouched: a caller hands over one submesh of a vertex buffer several submeshes share (its
// indices, the whole buffer's streams). Only the vertices its corners use get frames; every other tangent,
// bitangent and remap entry keeps what it held, and those frames are the bits the submesh gets on its own.
#include "support.hpp"

#include <string>

using tspace::IndexType;
using tspace::Method;
using tspace::UnusedVertices;
using tspace::Weighting;

namespace {

const glm::vec4 kPoisonT(-7.0f);
const glm::vec3 kPoisonB(-9.0f);
constexpr std::uint32_t kPoisonR = 0xdeadbeefu;

// What one call wrote, every output entry pre-filled with poison.
struct Output {
    std::vector<glm::vec4> tangents;
    std::vector<glm::vec3> bitangents;
    std::vector<std::uint32_t> remap, indices;
    tspace::Report report;
};

Output call(const tspace::MeshInput& in, tspace::Options opt, std::size_t capacity = 0) {
    Output o;
    const std::size_t cap = capacity ? capacity : tspace::output_capacity(opt.method, in);
    o.tangents.assign(cap, kPoisonT);
    o.bitangents.assign(cap, kPoisonB);
    o.remap.assign(cap, kPoisonR);
    o.indices.assign(in.corner_count() + 1, kPoisonR);  // (+ 1: never a null pointer, and never written)
    tspace::TangentOutput out;
    out.tangents = &o.tangents[0].x;
    out.bitangents = &o.bitangents[0].x;
    out.capacity = cap;
    out.remap = o.remap.data();
    out.indices = o.indices.data();
    o.report = tspace::generate_tangents(in, out, opt);
    return o;
}

// The torus with u run back where x < 0 (w = -1 on half its triangles, split vertices at two seams).
test::Mesh mirrored_torus() { return test::mirrored_where_x_negative(test::torus(16, 8, 0.1)); }

// Appends from's vertex streams to to's (not its indices).
void append_vertices(test::Mesh& to, const test::Mesh& from) {
    to.positions.insert(to.positions.end(), from.positions.begin(), from.positions.end());
    to.normals.insert(to.normals.end(), from.normals.begin(), from.normals.end());
    to.uvs.insert(to.uvs.end(), from.uvs.begin(), from.uvs.end());
}

// A submesh's untouched output holds what it got alone (nb vertices), shifted: its vertices from `offset`, its
// split copies after all nv input vertices, remap and indices renumbered so.
void check_shifted_alone(const Output& sub, const Output& alone, std::size_t offset, std::size_t nb, std::size_t nv) {
    REQUIRE(sub.report.ok());
    REQUIRE(alone.report.ok());
    const std::size_t splits = alone.report.split_vertices;
    CHECK(sub.report.split_vertices == splits);
    CHECK(sub.report.vertex_count == nv + splits);
    for (std::size_t k = 0; k < nb; ++k) {
        CHECK(std::memcmp(&sub.tangents[offset + k], &alone.tangents[k], sizeof(glm::vec4)) == 0);
        CHECK(std::memcmp(&sub.bitangents[offset + k], &alone.bitangents[k], sizeof(glm::vec3)) == 0);
        CHECK(sub.remap[offset + k] == alone.remap[k] + offset);
    }
    for (std::size_t j = 0; j < splits; ++j) {
        CHECK(std::memcmp(&sub.tangents[nv + j], &alone.tangents[nb + j], sizeof(glm::vec4)) == 0);
        CHECK(std::memcmp(&sub.bitangents[nv + j], &alone.bitangents[nb + j], sizeof(glm::vec3)) == 0);
        CHECK(sub.remap[nv + j] == alone.remap[nb + j] + offset);
    }
    REQUIRE(sub.indices.size() == alone.indices.size());
    for (std::size_t c = 0; c + 1 < alone.indices.size(); ++c) {  // (the last entry is past the corners)
        const std::uint32_t a = alone.indices[c];
        CHECK(sub.indices[c] == (a < nb ? a + offset : a - nb + nv));
    }
    CHECK(sub.indices.back() == kPoisonR);
}

// One vertex buffer: submesh A (a sphere), an isolated vertex X, submesh B (the mirrored torus) and a vertex D
// that only B's last triangle (D, D, B's first vertex: coincident positions) uses. `b_alone` is B with D as it
// would be on its own: the same vertices from index 0.
struct SharedBuffer {
    test::Mesh all, b_alone;
    std::size_t a_vertices = 0, b_first = 0;  // B's (and D's) vertices are b_first .. all.positions.size() - 1
    std::vector<std::uint32_t> a_indices, b_indices;
};

SharedBuffer shared_buffer() {
    SharedBuffer s;
    const test::Mesh a = test::sphere(12, 8, 0.1);
    test::Mesh b = mirrored_torus();
    const std::uint32_t b0 = b.indices[0];
    b.positions.push_back(b.positions[b0] + glm::vec3(0.5f, 0.0f, 0.0f));  // D
    b.normals.push_back(glm::normalize(glm::vec3(1.0f, 2.0f, 3.0f)));
    b.uvs.push_back({0.25f, 0.75f});
    const std::uint32_t d = std::uint32_t(b.positions.size() - 1);
    b.indices.insert(b.indices.end(), {d, d, b0});
    s.b_alone = b;

    s.a_vertices = a.positions.size();
    s.all = a;
    s.all.positions.push_back({3.0f, 3.0f, 3.0f});  // X
    s.all.normals.push_back(glm::normalize(glm::vec3(0.0f, 1.0f, 1.0f)));
    s.all.uvs.push_back({0.0f, 0.0f});
    s.b_first = s.all.positions.size();
    append_vertices(s.all, b);
    s.a_indices = a.indices;
    for (const std::uint32_t v : b.indices) s.b_indices.push_back(v + std::uint32_t(s.b_first));
    s.all.indices = s.a_indices;
    s.all.indices.insert(s.all.indices.end(), s.b_indices.begin(), s.b_indices.end());
    return s;
}

tspace::MeshInput submesh(const test::Mesh& all, const std::vector<std::uint32_t>& indices) {
    return tspace::make_mesh(all.positions.data(), all.normals.data(), all.uvs.data(), all.positions.size(),
                             indices.data(), indices.size());
}

const tspace::Options kVertexMethods[] = {{Method::fast, Weighting::area},
                                          {Method::fast, Weighting::none},
                                          {Method::quality, Weighting::automatic},
                                          {Method::quality, Weighting::area},
                                          {Method::mikktspace, Weighting::automatic}};

std::string label(const tspace::Options& o) {
    return std::string(tspace::method_name(o.method)) + "/" + tspace::weighting_name(o.weighting);
}

tspace::Options untouched(tspace::Options o) {
    o.unused_vertices = UnusedVertices::untouched;
    return o;
}

}  // namespace

TEST_CASE("unused vertices: a submesh of a shared buffer writes its own vertices only, with the bits it gets alone") {
    const SharedBuffer s = shared_buffer();
    const std::size_t nv = s.all.positions.size(), nb = s.b_alone.positions.size();
    REQUIRE(nv == s.b_first + nb);
    for (const tspace::Options& base : kVertexMethods) {
        for (const IndexType type : {IndexType::u32, IndexType::u16}) {
            CAPTURE(label(base));
            CAPTURE(int(type));
            tspace::MeshInput in = submesh(s.all, s.b_indices);
            tspace::MeshInput alone_in = s.b_alone.view();
            std::vector<std::uint16_t> b16(s.b_indices.begin(), s.b_indices.end()), alone16(s.b_alone.indices.begin(), s.b_alone.indices.end());
            if (type == IndexType::u16) {
                in.indices = {b16.data(), IndexType::u16, b16.size()};
                alone_in.indices = {alone16.data(), IndexType::u16, alone16.size()};
            }
            const Output sub = call(in, untouched(base));
            const Output alone = call(alone_in, base);
            REQUIRE(sub.report.ok());
            REQUIRE(alone.report.ok());
            const std::size_t splits = alone.report.split_vertices;
            CHECK(splits > 0);  // the mirror seams
            CHECK(sub.report.unused_vertices == s.b_first);  // A's vertices and X
            CHECK(alone.report.unused_vertices == 0);
            CHECK(sub.report.fallback_frames == alone.report.fallback_frames);
            CHECK(sub.report.position_degenerate == 1);  // D's triangle ...
            CHECK(alone.report.position_degenerate == 1);
            CHECK(sub.report.mirrored == alone.report.mirrored);
            // A and X: untouched.
            for (std::size_t v = 0; v < s.b_first; ++v) {
                CHECK(sub.tangents[v] == kPoisonT);
                CHECK(sub.bitangents[v] == kPoisonB);
                CHECK(sub.remap[v] == kPoisonR);
            }
            // B and D (... whose vertex is used, so it gets a frame): alone's bits, shifted by b_first.
            check_shifted_alone(sub, alone, s.b_first, nb, nv);
            // Nothing past the output's vertices.
            for (std::size_t v = nv + splits; v < sub.tangents.size(); ++v) CHECK(sub.tangents[v] == kPoisonT);
        }
    }
}

TEST_CASE("unused vertices: bit-equal copies of a submesh's vertices outside its range change none of its bits") {
    // The buffer is [copy of B][B][copy of B] and the submesh is the middle B: every used vertex has a bit-equal
    // twin before and after its range. Seam classes (quality) and the weld (mikktspace) join equal vertices,
    // so a method that looked at the whole buffer could join a used vertex with an unused twin; untouched sees
    // the used range alone, and must give exactly what B alone gives, seam merges and splits included.
    const test::Mesh b = mirrored_torus();
    const std::size_t nb = b.positions.size();
    test::Mesh all;
    for (int copy = 0; copy < 3; ++copy) append_vertices(all, b);
    std::vector<std::uint32_t> middle;
    for (const std::uint32_t v : b.indices) middle.push_back(v + std::uint32_t(nb));
    const std::size_t nv = all.positions.size();
    for (const tspace::Options& base : kVertexMethods) {
        CAPTURE(label(base));
        const Output sub = call(submesh(all, middle), untouched(base));
        const Output alone = call(b.view(), base);
        check_shifted_alone(sub, alone, nb, nb, nv);
        CHECK(sub.report.unused_vertices == 2 * nb);
        CHECK(sub.report.seam_merged_vertices == alone.report.seam_merged_vertices);
        if (base.method == Method::quality) CHECK(alone.report.seam_merged_vertices > 0);  // the torus's wrap seams
        for (std::size_t k = 0; k < nb; ++k) {
            CHECK(sub.tangents[k] == kPoisonT);
            CHECK(sub.tangents[2 * nb + k] == kPoisonT);
        }
    }
}

TEST_CASE("unused vertices: a far vertex elsewhere in the buffer changes none of the submesh's bits") {
    // fast solves in float on positions prescaled by the largest coordinate it sees. Taken from the whole
    // buffer, a vertex at 1e10 shrank the torus's edges into float underflow, and every triangle into the
    // double path: other bits on all 153 vertices. untouched takes it from the used range.
    const test::Mesh b = mirrored_torus();
    const std::size_t nb = b.positions.size();
    for (const float far : {1e10f, -3e30f}) {
        CAPTURE(far);
        test::Mesh all;
        all.positions = {{far, 0.0f, 0.0f}};
        all.normals = {{0.0f, 0.0f, 1.0f}};
        all.uvs = {{0.0f, 0.0f}};
        append_vertices(all, b);
        all.positions.push_back({0.0f, far, far});
        all.normals.push_back({0.0f, 1.0f, 0.0f});
        all.uvs.push_back({1.0f, 1.0f});
        std::vector<std::uint32_t> indices;
        for (const std::uint32_t v : b.indices) indices.push_back(v + 1);
        for (const tspace::Options& base : kVertexMethods) {
            CAPTURE(label(base));
            const Output sub = call(submesh(all, indices), untouched(base));
            const Output alone = call(b.view(), base);
            check_shifted_alone(sub, alone, 1, nb, nb + 2);
            CHECK(sub.report.unused_vertices == 2);
        }
    }
}

TEST_CASE("unused vertices: by default each gets a frame from its normal, and untouched changes nothing else") {
    const SharedBuffer s = shared_buffer();
    const std::size_t nv = s.all.positions.size();
    for (const tspace::Options& base : kVertexMethods) {
        CAPTURE(label(base));
        // Submesh A with the default: B, D and X get frames built from their normals (counted as fallbacks).
        const Output def = call(submesh(s.all, s.a_indices), base);
        const Output unt = call(submesh(s.all, s.a_indices), untouched(base));
        REQUIRE(def.report.ok());
        REQUIRE(unt.report.ok());
        CHECK(def.report.unused_vertices == 0);
        CHECK(unt.report.unused_vertices == nv - s.a_vertices);
        // (fast and quality count those frames as fallbacks; mikktspace counts the reference's zero frames only)
        const std::size_t built = base.method == Method::mikktspace ? 0 : nv - s.a_vertices;
        CHECK(def.report.fallback_frames == unt.report.fallback_frames + built);
        for (std::size_t v = s.a_vertices; v < nv; ++v) {
            CHECK(def.remap[v] == v);
            CHECK(std::abs(glm::length(glm::vec3(def.tangents[v])) - 1.0f) <= 1e-6f);
            CHECK(std::abs(glm::dot(glm::vec3(def.tangents[v]), s.all.normals[v])) <= 1e-6f);
            CHECK(unt.tangents[v] == kPoisonT);
            CHECK(unt.remap[v] == kPoisonR);
        }
        // A's own vertices: the same bytes either way.
        CHECK(std::memcmp(def.tangents.data(), unt.tangents.data(), s.a_vertices * sizeof(glm::vec4)) == 0);
        CHECK(def.indices == unt.indices);
        // The whole buffer uses every vertex but X: the same bytes as the default there, X untouched.
        const Output whole_def = call(s.all.view(), base), whole_unt = call(s.all.view(), untouched(base));
        REQUIRE(whole_unt.report.ok());
        CHECK(whole_unt.report.unused_vertices == 1);
        CHECK(whole_unt.tangents[s.a_vertices] == kPoisonT);
        CHECK(whole_unt.report.vertex_count == whole_def.report.vertex_count);
        for (std::size_t v = 0; v < whole_def.report.vertex_count; ++v)
            if (v != s.a_vertices) CHECK(std::memcmp(&whole_def.tangents[v], &whole_unt.tangents[v], sizeof(glm::vec4)) == 0);
        CHECK(whole_def.indices == whole_unt.indices);
        // Unindexed, every vertex is a corner: nothing is unused, and the bytes are the default's.
        const test::Mesh corners = test::unindexed(s.b_alone);
        const Output cd = call(corners.view(), base), cu = call(corners.view(), untouched(base));
        CHECK(cu.report.unused_vertices == 0);
        CHECK(test::same_bytes(cd.tangents, cu.tangents));
        CHECK(test::same_bytes(cd.bitangents, cu.bitangents));
    }
    // No triangles at all: every vertex is unused, and nothing is written.
    for (const tspace::Options& base : kVertexMethods) {
        const std::vector<std::uint32_t> none;
        const std::uint32_t dummy = 0;
        tspace::MeshInput in = submesh(s.all, none);
        in.indices = {&dummy, IndexType::u32, 0};
        const Output o = call(in, untouched(base));
        CAPTURE(label(base));
        REQUIRE(o.report.ok());
        CHECK(o.report.unused_vertices == nv);
        CHECK(o.report.vertex_count == nv);
        for (const glm::vec4& t : o.tangents) CHECK(t == kPoisonT);
    }
    // flat writes one vertex per corner: there is nothing unused, and the option changes nothing.
    const Output fd = call(submesh(s.all, s.b_indices), {Method::flat});
    const Output fu = call(submesh(s.all, s.b_indices), untouched({Method::flat}));
    CHECK(fu.report.unused_vertices == 0);
    CHECK(test::same_bytes(fd.tangents, fu.tangents));
}

TEST_CASE("unused vertices: untouched refuses what the default refuses, and writes nothing") {
    const SharedBuffer s = shared_buffer();
    const std::size_t nv = s.all.positions.size();
    for (const tspace::Options& base : kVertexMethods) {
        CAPTURE(label(base));
        // An index past the buffer, in the submesh's tenth triangle.
        std::vector<std::uint32_t> bad = s.b_indices;
        bad[3 * 9 + 1] = std::uint32_t(nv);
        const Output o = call(submesh(s.all, bad), untouched(base));
        CHECK(o.report.status == tspace::Status::index_out_of_range);
        CHECK(o.report.bad_triangle == 9);
        // Too small an output for B's split copies (slots past nv).
        const Output small = call(submesh(s.all, s.b_indices), untouched(base), nv);
        CHECK(small.report.status == tspace::Status::capacity_too_small);
        CHECK(small.report.vertex_count > nv);
        for (const Output* f : {&o, &small}) {
            for (const glm::vec4& t : f->tangents) CHECK(t == kPoisonT);
            for (const std::uint32_t r : f->remap) CHECK(r == kPoisonR);
            for (const std::uint32_t i : f->indices) CHECK(i == kPoisonR);
        }
    }
}
