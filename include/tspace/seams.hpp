// tspace: finding wrap-around seams, where one smooth surface was cut open to lay it flat in UV.
//
// Across such a seam the UV chart continues by a translation (u = 0 and u = 1 on a cylinder): both copies of a
// seam vertex lie on one surface with one tangent, yet per-vertex accumulation sees only half of the fan at
// each copy, which costs about half a segment's angle (DESIGN.md §4). Two edges that join the same two
// positions from opposite sides prove the translation when their UV offsets agree at both ends; such vertex
// copies (same position, same normal, same handedness) are put into one class and share one accumulator.
// Everything here is O(vertices + corners) with open-addressing tables in a Workspace (SeamScratch).
#pragma once

#include <tspace/mesh.hpp>
#include <tspace/triangle.hpp>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <utility>
#include <vector>

TSPACE_EXACT_FP_BEGIN

namespace tspace {
namespace detail {

// Vertices [first, end): the range a submesh's corners use (used_index_range, accumulate.hpp), or all of them.
struct IndexRange {
    std::size_t first = 0, end = 0;
};

inline std::uint32_t float_bits(float f) {
    if (f == 0.0f) f = 0.0f;  // +0 and -0 are the same position
    std::uint32_t u;
    std::memcpy(&u, &f, sizeof u);
    return u;
}

// splitmix64's finaliser (Steele, Lea, Flood 2014): shifts and multipliers, named once so that vector forms
// (mikktspace.hpp's weld_hash_block8) compute the same function.
inline constexpr unsigned kMix64Shift[3] = {30, 27, 31};
inline constexpr std::uint64_t kMix64Mul[2] = {0xbf58476d1ce4e5b9ull, 0x94d049bb133111ebull};

inline std::uint64_t mix64(std::uint64_t x) {  // a cheap, well-spread hash
    x ^= x >> kMix64Shift[0]; x *= kMix64Mul[0];
    x ^= x >> kMix64Shift[1]; x *= kMix64Mul[1];
    return x ^ (x >> kMix64Shift[2]);
}

inline std::size_t table_size_for(std::size_t n) {
    std::size_t s = 16;
    while (s < 2 * n) s <<= 1;
    return s;
}

// Ranks of keys in first-use order, the keys given one at a time (the OBJ adapter's unique index triples, glTF's
// unique vertices): an open-addressing table (linear probing, at most half full, doubled as it fills) whose slots
// hold a rank and the high half of its key's hash, the keys themselves kept once, in rank order. hash(key): 64
// well-mixed bits. (std::unordered_map, a node allocated per key, took a third of loading a large OBJ.)
template <class Key, class Hash>
class FirstUseRanks {
public:
    explicit FirstUseRanks(Hash hash) : hash_(hash) {}
    // key's rank, and whether it is new (its rank then the count of keys before it).
    std::pair<std::uint32_t, bool> insert(const Key& key) {
        if (2 * (keys_.size() + 1) > slots_.size()) grow();
        const std::uint64_t h = hash_(key);
        const std::uint32_t tag = std::uint32_t(h >> 32);
        for (std::size_t i = std::size_t(h) & (slots_.size() - 1);; i = (i + 1) & (slots_.size() - 1)) {
            Slot& slot = slots_[i];
            if (slot.rank == kEmpty) {
                slot = {tag, std::uint32_t(keys_.size())};
                keys_.push_back(key);
                return {slot.rank, true};
            }
            if (slot.tag == tag && keys_[slot.rank] == key) return {slot.rank, false};
        }
    }

private:
    struct Slot { std::uint32_t tag, rank; };
    static constexpr std::uint32_t kEmpty = 0xFFFFFFFFu;
    void grow() {  // the ranks placed again by their keys' hashes
        slots_.assign(std::max<std::size_t>(1024, 2 * slots_.size()), Slot{0, kEmpty});
        for (std::uint32_t rank = 0; rank < keys_.size(); ++rank) {
            const std::uint64_t h = hash_(keys_[rank]);
            std::size_t i = std::size_t(h) & (slots_.size() - 1);
            while (slots_[i].rank != kEmpty) i = (i + 1) & (slots_.size() - 1);
            slots_[i] = {std::uint32_t(h >> 32), rank};
        }
    }
    Hash hash_;
    std::vector<Slot> slots_;
    std::vector<Key> keys_;
};

// Union-find over n elements in the caller's storage (a Workspace's, kept from call to call).
struct UnionFind {
    std::vector<std::uint32_t>& parent;
    UnionFind(std::size_t n, std::vector<std::uint32_t>& storage) : parent(storage) {
        parent.resize(n);
        for (std::size_t i = 0; i < n; ++i) parent[i] = static_cast<std::uint32_t>(i);
    }
    std::uint32_t find(std::uint32_t x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];  // path halving
        return x;
    }
    // The smaller index becomes the root, so classes do not depend on the order edges were seen in.
    bool unite(std::uint32_t a, std::uint32_t b) {
        a = find(a); b = find(b);
        if (a == b) return false;
        if (b < a) std::swap(a, b);
        parent[b] = a;
        return true;
    }
};

// The tables of wrap_seam_classes, kept in a Workspace so that repeated calls allocate nothing.
struct SeamScratch {
    std::vector<std::uint32_t> rep, table, parent, first_corner;
    std::vector<std::int8_t> tri_sign;
    std::vector<std::uint8_t> shared;
    std::vector<std::uint64_t> keys;
    std::size_t bytes() const {
        return (rep.capacity() + table.capacity() + parent.capacity() + first_corner.capacity()) * 4 + tri_sign.capacity() +
               shared.capacity() + keys.capacity() * 8;
    }
};

// For every vertex v of [first, first + n), rep[v - first]: the smallest-numbered vertex of that range with a
// bit-equal position, less first. table: the open-addressing table's storage.
inline void position_representatives(const MeshInput& m, std::size_t first, std::size_t n, std::vector<std::uint32_t>& rep,
                                     std::vector<std::uint32_t>& table) {
    rep.resize(n);
    const std::size_t size = table_size_for(n);
    table.assign(size, UINT32_MAX);
    for (std::size_t v = 0; v < n; ++v) {
        const glm::vec3 p = m.positions[first + v];
        const std::uint32_t k[3] = {float_bits(p.x), float_bits(p.y), float_bits(p.z)};
        std::size_t h = mix64((std::uint64_t(k[0]) << 32 | k[1]) ^ mix64(k[2])) & (size - 1);
        for (;; h = (h + 1) & (size - 1)) {
            const std::uint32_t other = table[h];
            if (other == UINT32_MAX) { table[h] = static_cast<std::uint32_t>(v); rep[v] = static_cast<std::uint32_t>(v); break; }
            const glm::vec3 q = m.positions[first + other];
            if (float_bits(q.x) == k[0] && float_bits(q.y) == k[1] && float_bits(q.z) == k[2]) { rep[v] = other; break; }
        }
    }
}

// Seam classes: class_of[v - first] is the representative vertex (less first) whose accumulator v shares, for
// the vertices [first, end) that hold every corner's vertex: all of them, or a submesh's used index range (a
// vertex no corner uses joins no class, so leaving it out changes no class: see shared[] below). Returns the
// number of vertices that joined another vertex's class. Triangles must already be range-checked.
inline std::size_t wrap_seam_classes(const MeshInput& m, std::vector<std::uint32_t>& class_of, IndexRange range,
                                     SeamScratch& scratch) {
    const std::size_t first = range.first, n = range.end - range.first, nt = m.triangle_count();  // (the range's vertices)
    position_representatives(m, first, n, scratch.rep, scratch.table);
    const std::vector<std::uint32_t>& rep = scratch.rep;
    const auto vertex = [&](std::size_t corner) { return m.corner_vertex(corner) - static_cast<std::uint32_t>(first); };

    // Per triangle: orientation sign, or 0 when it cannot vouch for a seam (degenerate or non-finite).
    std::vector<std::int8_t>& tri_sign = scratch.tri_sign;
    tri_sign.resize(nt);  // (every entry is written below)
    for (std::size_t t = 0; t < nt; ++t) {
        const std::uint32_t a = m.corner_vertex(3 * t), b = m.corner_vertex(3 * t + 1), c = m.corner_vertex(3 * t + 2);
        const TriangleTangent s = solve_triangle(m.positions[a], m.positions[b], m.positions[c], m.uvs[a], m.uvs[b], m.uvs[c]);
        tri_sign[t] = s.degenerate() ? 0 : (s.uv_determinant < 0 ? -1 : 1);
    }

    // Only an edge with an endpoint whose position other vertices share can be half of a seam: between two
    // unshared positions every other edge uses the same two vertices (an ordinary or a flipped edge, neither
    // joins anything). Whether an edge qualifies depends on its key alone, so dropping the others drops
    // whole keys and leaves every kept key's first edge as it was; the table shrinks from all 3 nt edges
    // (96 MB for a million triangles, cleared on every call) to the seam's.
    std::vector<std::uint8_t>& shared = scratch.shared;
    shared.assign(n, 0);
    for (std::size_t v = 0; v < n; ++v)
        if (rep[v] != v) shared[rep[v]] = 1;
    std::size_t candidates = 0;
    for (std::size_t corner = 0; corner < 3 * nt; ++corner) {
        const std::size_t t = corner / 3, next = 3 * t + (corner % 3 + 1) % 3;
        candidates += tri_sign[t] != 0 && (shared[rep[vertex(corner)]] | shared[rep[vertex(next)]]);
    }

    UnionFind uf(n, scratch.parent);
    const std::size_t size = table_size_for(candidates);
    std::vector<std::uint64_t>& keys = scratch.keys;
    keys.assign(size, UINT64_MAX);
    std::vector<std::uint32_t>& first_corner = scratch.first_corner;
    first_corner.resize(size);  // (read only where keys[] was set, which writes it)
    std::size_t merged = 0;
    auto normals_agree = [&](std::uint32_t a, std::uint32_t b) {
        const glm::dvec3 na(m.normals[a]), nb(m.normals[b]);
        const double la = glm::dot(na, na), lb = glm::dot(nb, nb);
        if (!(std::isfinite(la) && std::isfinite(lb) && la > 0 && lb > 0)) return false;
        return glm::dot(na, nb) >= (1.0 - 1e-6) * std::sqrt(la * lb);
    };
    for (std::size_t corner = 0; corner < 3 * nt; ++corner) {
        const std::size_t t = corner / 3;
        if (tri_sign[t] == 0) continue;
        const std::size_t next = 3 * t + (corner % 3 + 1) % 3;
        const std::uint32_t a = m.corner_vertex(corner), b = m.corner_vertex(next);  // (rep, uf: less first)
        const std::uint32_t ga = rep[a - first], gb = rep[b - first];
        if (ga == gb || !(shared[ga] | shared[gb])) continue;
        const std::uint64_t key = std::uint64_t(std::min(ga, gb)) << 32 | std::max(ga, gb);
        std::size_t h = mix64(key) & (size - 1);
        while (keys[h] != UINT64_MAX && keys[h] != key) h = (h + 1) & (size - 1);
        if (keys[h] == UINT64_MAX) { keys[h] = key; first_corner[h] = static_cast<std::uint32_t>(corner); continue; }

        // Second edge between the same two positions: the first ran a -> b, this one must run back b' -> a'.
        const std::size_t c0 = first_corner[h], t0 = c0 / 3;
        if (t0 == t || tri_sign[t0] != tri_sign[t]) continue;
        const std::uint32_t a0 = m.corner_vertex(c0), b0 = m.corner_vertex(3 * t0 + (c0 % 3 + 1) % 3);
        if (rep[a0 - first] != gb || rep[b0 - first] != ga) continue;  // same direction: the surface flips orientation here
        if (a0 == b && b0 == a) continue;              // an ordinary shared edge, nothing to join
        const glm::dvec2 shift_a = glm::dvec2(m.uvs[a]) - glm::dvec2(m.uvs[b0]);
        const glm::dvec2 shift_b = glm::dvec2(m.uvs[b]) - glm::dvec2(m.uvs[a0]);
        const glm::dvec2 edge = glm::dvec2(m.uvs[b]) - glm::dvec2(m.uvs[a]);
        // Equal offsets at both ends mean a pure translation; allow float rounding of UVs of that magnitude.
        const double magnitude = std::max({std::abs(m.uvs[a].x), std::abs(m.uvs[a].y), std::abs(m.uvs[b].x),
                                           std::abs(m.uvs[b].y), std::abs(m.uvs[a0].x), std::abs(m.uvs[a0].y)});
        const double tol = 1e-3 * std::sqrt(glm::dot(edge, edge)) + 8.0 * magnitude * 1.2e-7;
        const glm::dvec2 diff = shift_a - shift_b;
        if (glm::dot(diff, diff) > tol * tol) continue;
        if (!normals_agree(a, b0) || !normals_agree(b, a0)) continue;
        merged += uf.unite(std::uint32_t(a - first), std::uint32_t(b0 - first));
        merged += uf.unite(std::uint32_t(b - first), std::uint32_t(a0 - first));
    }
    class_of.resize(n);
    for (std::size_t v = 0; v < n; ++v) class_of[v] = uf.find(static_cast<std::uint32_t>(v));
    return merged;
}

}  // namespace detail
}  // namespace tspace

TSPACE_EXACT_FP_END
