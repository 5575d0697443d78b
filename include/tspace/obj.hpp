// tspace: OBJ files in, indexed meshes out, through tinyobjloader (the only tspace header that needs it; link
// tspace::obj). Vertices are the unique (position, normal, uv) triples of the file, shapes in file order, so
// triangle k is the k-th triangle of concatenating tinyobjloader's shapes[s].mesh.indices.
//
// tinyobjloader is lenient (it reads "nan" as 0, drops faces with bad indices with a warning, reports
// out-of-range indices only at the end of the file), so a light pre-scan checks what tinyobjloader would
// accept silently and names the line: non-finite or missing numbers, face indices out of range, faces with
// fewer than three corners, faces without UVs when tangents are asked for. tinyobjloader's numbers are checked
// again after it has read them, since it parses some differently (first_non_finite).
#pragma once

#include <tspace/mesh.hpp>
#include <tspace/seams.hpp>

#include <tiny_obj_loader.h>

#include <glm/geometric.hpp>

#if defined(__linux__)
#include <sys/mman.h>
#endif

#include <algorithm>
#include <array>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <istream>
#include <memory>
#include <streambuf>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

namespace tspace {

struct ObjMesh {
    std::vector<glm::vec3> positions, normals;
    std::vector<glm::vec2> uvs;
    std::vector<std::uint32_t> indices;      // three per triangle (or face_sizes[f] per face without triangulation)
    std::vector<std::uint8_t> face_sizes;    // only when loaded with triangulate = false: 3 or 4 per face
    std::vector<std::uint32_t> face_lines;   // per triangle (per face without triangulation): its OBJ line
    std::size_t shape_count = 0;
    std::size_t triangulated_polygons = 0;   // without triangulation: faces of 5 or more corners, split anyway
    std::size_t generated_normals = 0;       // vertices whose normal was generated (their faces gave none)
    std::size_t corners_without_uvs = 0;     // only when ObjLoadOptions::require_uvs is false: uv = (0, 0)

    std::size_t face_count() const { return face_sizes.empty() ? indices.size() / 3 : face_sizes.size(); }
    std::size_t triangle_count() const { return indices.size() / 3; }  // triangulated meshes
    MeshInput view() const {
        return make_mesh(positions.data(), normals.data(), uvs.data(), positions.size(), indices.data(), indices.size());
    }
};

struct ObjLoadOptions {
    bool require_uvs = true;   // refuse faces without texture coordinates (tangents need them)
    // false: keep triangles and quads as faces (MikkTSpace splits quads itself). A face of 5 or more corners
    // still becomes the triangles the triangulating load gives it, in its place (as Blender hands MikkTSpace
    // quads and the triangles of its n-gons).
    bool triangulate = true;
};

struct ObjResult {
    bool ok = false;
    std::string error;  // "FILE:LINE: what" (or "FILE: what" when no line applies)
    ObjMesh mesh;
};

namespace detail {

struct ObjScan {
    std::string error;
    std::vector<std::uint32_t> face_lines;    // per face
    std::vector<std::uint32_t> face_corners;  // per face
    std::vector<std::uint32_t> v_lines, vt_lines, vn_lines;  // per position, texture coordinate, normal: its line
    // tinyobjloader triangulates a face when its group ends (at the next g or o, or the end of the file; at a
    // usemtl only where the material changes, and no materials are read, so never), reading its positions as
    // they stand then: a quad using a position defined later is dropped, a polygon's is read as 0. The message
    // for the first such face of 4 or more corners.
    std::string late_face;
};

// One number of a v, vt or vn statement, [b, e): a decimal as OBJ writes one (optional sign, digits with an
// optional point, optional exponent), finite and within float's range. Read with std::from_chars, which no
// locale changes: strtod takes its decimal point from the program's locale (a program that has called
// setlocale(LC_ALL, "") in a German one would read "1.5" as "1" and refuse every file), and tinyobjloader reads
// numbers without one. strtod's hexadecimal floats are refused too: tinyobjloader reads "0x10" as 0.
enum class ObjNumber { ok, not_a_number, non_finite };
inline ObjNumber check_obj_number(const char* b, const char* e) {
    const char* digits = b;
    if (digits < e && *digits == '+') {  // (from_chars takes '-' only; "+-1" stays not a number)
        ++digits;
        if (digits == e || *digits == '-') return ObjNumber::not_a_number;
    }
    double x = 0.0;
    const std::from_chars_result r = std::from_chars(digits, e, x, std::chars_format::general);
    if (r.ptr != e || (r.ec != std::errc() && r.ec != std::errc::result_out_of_range)) return ObjNumber::not_a_number;
    if (r.ec == std::errc::result_out_of_range) {
        // Beyond double's range (x left unset): an overflow is non-finite, an underflow is (nearly) 0. Which is it:
        // the decimal exponent of the first non-zero digit (it is far from 0 either way, above 300 or below -300).
        const char* c = digits + (*digits == '-');
        long magnitude = 0;
        bool seen = false, point = false;
        for (; c < e && *c != 'e' && *c != 'E'; ++c) {
            if (*c == '.') { point = true; continue; }
            if (*c != '0') seen = true;
            if (!point && seen) ++magnitude;
            if (point && !seen) --magnitude;
        }
        long exponent = 0;
        if (c < e) {
            ++c;
            const bool negative = *c == '-';
            c += *c == '-' || *c == '+';
            for (; c < e && exponent < 100000; ++c) exponent = 10 * exponent + (*c - '0');
            if (negative) exponent = -exponent;
        }
        return magnitude + exponent > 0 ? ObjNumber::non_finite : ObjNumber::ok;
    }
    return std::isfinite(x) && std::fabs(x) <= 3.4028234663852886e38 ? ObjNumber::ok : ObjNumber::non_finite;
}

inline bool parse_obj_numbers(const char* s, int want, int need, std::string& bad) {
    for (int k = 0; k < want; ++k) {
        while (*s == ' ' || *s == '\t') ++s;
        if (*s == '\0' || *s == '\r' || *s == '#') {
            if (k < need) { bad = "missing coordinate"; return false; }
            return true;
        }
        const char* tok = s;
        while (*s && *s != ' ' && *s != '\t' && *s != '\r') ++s;
        const ObjNumber n = check_obj_number(tok, s);
        if (n == ObjNumber::not_a_number) { bad = "not a number '" + std::string(tok, s) + "'"; return false; }
        if (n == ObjNumber::non_finite) { bad = "non-finite number '" + std::string(tok, s) + "'"; return false; }
    }
    return true;
}

// The scan of an OBJ's text (past any byte-order mark), in memory.
inline ObjScan scan_obj(const std::string& path, std::string_view text, bool require_uvs) {
    ObjScan r;
    std::string line;
    std::uint32_t line_no = 0;
    // Corners with an index past the elements read so far, checked once the whole file is read (OBJ indices may
    // point forward); every other index is in range already, so a file that defines before it uses keeps none.
    struct FaceRef { long v, t, n; std::uint32_t line; };
    std::vector<FaceRef> refs;
    auto fail = [&](std::uint32_t ln, const std::string& what) {
        if (r.error.empty()) r.error = path + ":" + std::to_string(ln) + ": " + what;
    };
    // tinyobjloader ends a line at "\n", "\r\n" and a lone "\r": the scan must see the same lines, or a face
    // after a lone "\r" would reach the loader unchecked. Each line is copied into `line` (its buffer reused),
    // which the checks below read as a C string.
    const char* cursor = text.data();
    const char* const text_end = text.data() + text.size();
    auto next_line = [&]() -> bool {
        if (cursor == text_end) return false;
        const char* const newline = static_cast<const char*>(std::memchr(cursor, '\n', std::size_t(text_end - cursor)));
        const char* const stop = newline ? newline : text_end;
        const char* const cr = static_cast<const char*>(std::memchr(cursor, '\r', std::size_t(stop - cursor)));
        line.assign(cursor, cr ? cr : stop);
        cursor = cr ? (cr + 1 == newline ? newline + 1 : cr + 1) : (newline ? newline + 1 : text_end);
        return true;
    };
    // Faces of 4 or more corners in the group not yet ended that use a vertex not read yet (only those can be
    // late; at the end of the file one still missing is out of range, which the index check below reports).
    struct PendingFace { std::uint32_t line, corners; long highest_position; };
    std::vector<PendingFace> pending;
    auto end_group = [&](std::uint32_t ln, const char* statement) {
        for (const PendingFace& f : pending)
            if (r.late_face.empty() && f.highest_position > long(r.v_lines.size()))
                r.late_face = path + ":" + std::to_string(f.line) + ": face of " + std::to_string(f.corners) + " corners uses vertex " +
                              std::to_string(f.highest_position) + ", defined after " + statement + " at line " + std::to_string(ln) +
                              " ends its group, where tinyobjloader triangulates it (define vertices before the faces that use them)";
        pending.clear();
    };
    while (r.error.empty() && next_line()) {
        ++line_no;
        const char* s = line.c_str();
        while (*s == ' ' || *s == '\t') ++s;
        std::string bad;
        if ((s[0] == 'g' || s[0] == 'o') && (s[1] == ' ' || s[1] == '\t')) end_group(line_no, s[0] == 'g' ? "the 'g'" : "the 'o'");
        if (s[0] == 'v' && (s[1] == ' ' || s[1] == '\t')) {
            if (!parse_obj_numbers(s + 2, 3, 3, bad)) fail(line_no, "vertex position: " + bad);
            r.v_lines.push_back(line_no);
        } else if (s[0] == 'v' && s[1] == 't' && (s[2] == ' ' || s[2] == '\t')) {
            if (!parse_obj_numbers(s + 3, 2, 1, bad)) fail(line_no, "texture coordinate: " + bad);
            r.vt_lines.push_back(line_no);
        } else if (s[0] == 'v' && s[1] == 'n' && (s[2] == ' ' || s[2] == '\t')) {
            if (!parse_obj_numbers(s + 3, 3, 3, bad)) fail(line_no, "vertex normal: " + bad);
            r.vn_lines.push_back(line_no);
        } else if (s[0] == 'f' && (s[1] == ' ' || s[1] == '\t')) {
            ++s;
            std::uint32_t corners = 0;
            long highest_position = 0;
            while (true) {
                while (*s == ' ' || *s == '\t') ++s;
                if (*s == '\0' || *s == '\r' || *s == '#') break;
                long idx[3] = {0, 0, 0};
                const char* const corner = s;
                // The corner as written, for the message; a trailing backslash is the line continuation some
                // exporters write, which tinyobjloader does not join either.
                auto bad_index = [&] {
                    const std::string text(corner, std::strcspn(corner, " \t\r"));
                    fail(line_no, "face: bad index in corner '" + text + "'" +
                                      (text == "\\" ? " (a line continuation: write each face on one line)" : ""));
                };
                for (int k = 0; k < 3; ++k) {
                    if (k > 0) { if (*s != '/') break; ++s; }
                    if (k == 1 && *s == '/') continue;  // v//vn
                    if (!((*s >= '0' && *s <= '9') || *s == '-' || *s == '+')) { bad_index(); break; }
                    // strtol's reading (an optional sign, digits, LONG_MAX or LONG_MIN where they overflow) with
                    // from_chars, which takes no '+'.
                    const char* const digits = s + (*s == '+');
                    long x = 0;
                    const std::from_chars_result read = std::from_chars(digits, line.c_str() + line.size(), x, 10);
                    if (read.ptr == digits || (*s == '+' && *digits == '-')) { bad_index(); break; }
                    if (read.ec == std::errc::result_out_of_range) x = *digits == '-' ? LONG_MIN : LONG_MAX;
                    const char* const end = read.ptr;
                    if (x == 0) { fail(line_no, "face: index 0 (OBJ indices start at 1)"); break; }
                    const long count = long(k == 0 ? r.v_lines.size() : k == 1 ? r.vt_lines.size() : r.vn_lines.size());
                    idx[k] = x < 0 ? count + x + 1 : x;  // negative: relative to what was read so far
                    if (idx[k] <= 0) { fail(line_no, "face: relative index " + std::to_string(x) + " before the first element"); break; }
                    s = end;
                }
                if (!r.error.empty()) break;
                if (*s && *s != ' ' && *s != '\t' && *s != '\r') { fail(line_no, "face: bad corner"); break; }
                if (idx[1] == 0 && require_uvs) { fail(line_no, "face without texture coordinates (tangents need UVs)"); break; }
                if (idx[0] > long(r.v_lines.size()) || idx[1] > long(r.vt_lines.size()) || idx[2] > long(r.vn_lines.size()))
                    refs.push_back({idx[0], idx[1], idx[2], line_no});
                highest_position = std::max(highest_position, idx[0]);
                ++corners;
            }
            if (corners > 3 && highest_position > long(r.v_lines.size())) pending.push_back({line_no, corners, highest_position});
            if (r.error.empty() && corners < 3) fail(line_no, "face with " + std::to_string(corners) + " corners (at least 3 needed)");
            r.face_lines.push_back(line_no);
            r.face_corners.push_back(corners);
        }
    }
    if (!r.error.empty()) return r;
    const long nv = long(r.v_lines.size()), nt = long(r.vt_lines.size()), nn = long(r.vn_lines.size());
    for (const FaceRef& f : refs) {
        if (f.v > nv) { fail(f.line, "face: vertex index " + std::to_string(f.v) + " out of range (" + std::to_string(nv) + " vertices)"); break; }
        if (f.t > nt) { fail(f.line, "face: texture coordinate index " + std::to_string(f.t) + " out of range (" + std::to_string(nt) + " defined)"); break; }
        if (f.n > nn) { fail(f.line, "face: normal index " + std::to_string(f.n) + " out of range (" + std::to_string(nn) + " defined)"); break; }
    }
    if (r.error.empty() && r.face_lines.empty()) r.error = path + ": no faces";
    return r;
}

// Bytes read from a stream, in storage that is not first zeroed (a std::string or std::vector would write
// every byte once more before the read).
struct StreamBytes {
    std::unique_ptr<char[]> data;
    std::size_t size = 0;
};
// Asks for 2 MB pages (Linux, transparent huge pages in "madvise" mode) in the whole 4 KB pages of a large
// buffer about to be filled: with 4 KB pages, the faults of a fresh 100 MB buffer added 0.3 s to a 1.9 s
// `tspace inspect` of a 1M-triangle OBJ here, with 2 MB pages nothing measurable. Only advice: without it
// (other systems, THP off) the buffer is the same, only slower to fill.
inline void advise_huge_pages(char* p, std::size_t n) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    constexpr std::uintptr_t kPage = 4096;
    const std::uintptr_t first = (std::uintptr_t(p) + kPage - 1) & ~(kPage - 1), last = (std::uintptr_t(p) + n) & ~(kPage - 1);
    if (n >= (std::size_t(1) << 22) && last > first) madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
#else
    (void)p;
    (void)n;
#endif
}
// The rest of a stream, from where it stands, in memory: sized once where the stream can say how much is left,
// else grown by doubling; false on a read error.
inline bool read_rest(std::istream& in, StreamBytes& bytes) {
    in.clear();
    const std::streampos here = in.tellg();
    std::size_t capacity = std::size_t(1) << 16;
    if (here != std::streampos(-1) && in.seekg(0, std::ios_base::end)) {
        const std::streampos end = in.tellg();
        if (end != std::streampos(-1) && end > here) capacity = std::size_t(end - here) + 1;  // (+1: the read that finds the end)
    }
    in.clear();
    if (here != std::streampos(-1)) in.seekg(here);
    bytes.data.reset(new char[capacity]);
    advise_huge_pages(bytes.data.get(), capacity);
    bytes.size = 0;
    for (;;) {
        if (bytes.size == capacity) {  // grown as the stream goes on (a pipe, or a file still being written)
            std::unique_ptr<char[]> larger(new char[2 * capacity]);
            advise_huge_pages(larger.get(), 2 * capacity);
            std::memcpy(larger.get(), bytes.data.get(), bytes.size);
            bytes.data = std::move(larger);
            capacity *= 2;
        }
        in.read(bytes.data.get() + bytes.size, std::streamsize(capacity - bytes.size));
        bytes.size += std::size_t(in.gcount());
        if (!in) break;
    }
    return !in.bad();
}

// A read-only std::streambuf over bytes in memory, for tinyobjloader, which reads an OBJ from a stream (and
// never seeks).
class MemoryStreamBuf : public std::streambuf {
public:
    MemoryStreamBuf(const char* data, std::size_t size) {
        char* const p = const_cast<char*>(data);  // (a get area only: nothing is written through it)
        setg(p, p, p + size);
    }
};

// A UTF-8 byte-order mark (some Windows editors start a file with one) is no OBJ statement, and neither reader
// (the scan, then tinyobjloader) would see the first line's "v" behind it, so both start past it: its length,
// 3, or 0 without one.
inline std::size_t utf8_bom_length(const char* p, std::size_t n) {
    return n >= 3 && p[0] == '\xEF' && p[1] == '\xBB' && p[2] == '\xBF' ? 3 : 0;
}

// tinyobjloader parses numbers its own way, and not always as strtod does (it reads "0e530", zero, as NaN: 0
// times 5^530, an infinity, before scaling by 2^530), so its values are checked too: the first non-finite one,
// named by its line where the scan counted the same elements (else by the file alone).
inline std::string first_non_finite(const std::string& path, const tinyobj::attrib_t& a, const ObjScan& scan) {
    struct Stream { const std::vector<tinyobj::real_t>& values; std::size_t width; const std::vector<std::uint32_t>& lines; const char* what; };
    for (const Stream& st : {Stream{a.vertices, 3, scan.v_lines, "vertex position"}, Stream{a.texcoords, 2, scan.vt_lines, "texture coordinate"},
                             Stream{a.normals, 3, scan.vn_lines, "vertex normal"}}) {
        for (std::size_t i = 0; i < st.values.size(); ++i) {
            if (std::isfinite(st.values[i])) continue;
            const std::size_t element = i / st.width;
            const bool counted = st.values.size() == st.width * st.lines.size();
            return path + (counted ? ":" + std::to_string(st.lines[element]) : std::string()) + ": " + st.what +
                   ": tinyobjloader reads one of its numbers as NaN or Inf (as it does 0e530, which is 0)";
        }
    }
    return {};
}

// The corners of tinyobjloader's shapes in order, as if their index lists were one (shapes in file order).
struct ShapeCorners {
    const std::vector<tinyobj::shape_t>& shapes;
    std::size_t shape = 0, corner = 0;
    std::size_t size() const {
        std::size_t n = 0;
        for (const tinyobj::shape_t& s : shapes) n += s.mesh.indices.size();
        return n;
    }
    const tinyobj::index_t& next() {  // (no more than size() times)
        while (corner == shapes[shape].mesh.indices.size()) { ++shape; corner = 0; }
        return shapes[shape].mesh.indices[corner++];
    }
};

}  // namespace detail

// The OBJ read from a stream (std::cin for a pipe), from where the stream stands to its end: `path` names it
// in messages. Its bytes are read into memory once, and both
// readers (the scan, then tinyobjloader) read those: read from the file twice, a file rewritten between the two
// reads (an exporter saving in place while a watcher runs tspace) reached tinyobjloader unchecked, and indices
// the scan had never seen read past tinyobjloader's arrays. (A pipe could not be read twice either.)
inline ObjResult load_obj(std::istream& in, const std::string& path, const ObjLoadOptions& options = {}) {
    ObjResult result;
    detail::StreamBytes bytes;
    if (!detail::read_rest(in, bytes)) { result.error = path + ": read failed"; return result; }
    const std::size_t mark = detail::utf8_bom_length(bytes.data.get(), bytes.size);
    const std::string_view text(bytes.data.get() + mark, bytes.size - mark);
    detail::ObjScan scan = detail::scan_obj(path, text, options.require_uvs);
    if (!scan.error.empty()) { result.error = scan.error; return result; }
    const auto first_polygon = std::find_if(scan.face_corners.begin(), scan.face_corners.end(), [](std::uint32_t k) { return k > 4; });
    const bool has_polygons = first_polygon != scan.face_corners.end();
    // Whenever tinyobjloader triangulates the file (without triangulation: for its polygons, and the face-by-face
    // merge below needs every quad's two triangles there too). An index out of range was named by the scan.
    if ((options.triangulate || has_polygons) && !scan.late_face.empty()) { result.error = scan.late_face; return result; }

    // The same bytes as a stream. No material file is read (no MaterialReader): tangents need none, and an
    // `mtllib` line names any file at all. With tinyobjloader's reader, `mtllib /dev/zero` was read until
    // memory ran out, and a FIFO there waited for a writer (until session 29).
    auto parse = [&](tinyobj::attrib_t& attrib, std::vector<tinyobj::shape_t>& shapes, bool triangulate) {
        std::vector<tinyobj::material_t> materials;
        std::string warn, err;
        detail::MemoryStreamBuf memory(text.data(), text.size());
        std::istream file(&memory);
        if (tinyobj::LoadObj(&attrib, &shapes, &materials, &warn, &err, &file, nullptr, triangulate)) return true;
        const std::string first_line = err.substr(0, err.find('\n'));
        result.error = path + ": " + (first_line.empty() ? "tinyobjloader could not parse the file" : first_line);
        return false;
    };
    tinyobj::attrib_t attrib;
    std::vector<tinyobj::shape_t> shapes;
    if (!parse(attrib, shapes, options.triangulate)) return result;
    if (std::string bad = detail::first_non_finite(path, attrib, scan); !bad.empty()) {
        result.error = std::move(bad);
        return result;
    }
    // Without triangulation, the polygons of 5 or more corners are taken from a second, triangulating load of
    // the same file (only where there are any): an n-gon gets the triangles the default load gives it.
    tinyobj::attrib_t attrib_again;
    std::vector<tinyobj::shape_t> triangulated;
    if (!options.triangulate && has_polygons && !parse(attrib_again, triangulated, true)) return result;
    bytes.data.reset();  // read for the last time: freed before the mesh is built

    ObjMesh& m = result.mesh;
    m.shape_count = shapes.size();
    // The unique (position, normal, uv) index triples, ranked in first-use order: the output vertices.
    const auto triple_hash = [](const std::array<int, 3>& k) {
        return detail::mix64((std::uint64_t(std::uint32_t(k[0])) << 32 | std::uint32_t(k[1])) ^ detail::mix64(std::uint32_t(k[2])));
    };
    detail::FirstUseRanks<std::array<int, 3>, decltype(triple_hash)> unique(triple_hash);
    std::vector<int> position_of;  // per output vertex: the OBJ position index (for generated normals)
    std::vector<bool> needs_normal;  // per output vertex: the file gave no normal
    auto add_corner = [&](const tinyobj::index_t& idx) {
        const std::array<int, 3> key = {idx.vertex_index, idx.normal_index, idx.texcoord_index};
        const auto [rank, inserted] = unique.insert(key);
        if (inserted) {
            const float* p = &attrib.vertices[3 * std::size_t(idx.vertex_index)];
            m.positions.emplace_back(p[0], p[1], p[2]);
            if (idx.normal_index >= 0) {
                const float* n = &attrib.normals[3 * std::size_t(idx.normal_index)];
                m.normals.emplace_back(n[0], n[1], n[2]);
            } else {
                m.normals.emplace_back(0.0f);
            }
            needs_normal.push_back(idx.normal_index < 0);
            if (idx.texcoord_index >= 0) {
                const float* t = &attrib.texcoords[2 * std::size_t(idx.texcoord_index)];
                m.uvs.emplace_back(t[0], t[1]);
            } else {
                m.uvs.emplace_back(0.0f);
                ++m.corners_without_uvs;
            }
            position_of.push_back(idx.vertex_index);
        } else if (idx.texcoord_index < 0) {
            ++m.corners_without_uvs;
        }
        m.indices.push_back(rank);
    };
    // tinyobjloader drops polygons it cannot triangulate (non-planar ones with more than four corners)
    // without an error; a face of k corners must have become k - 2 triangles.
    std::size_t expected_triangles = 0;
    for (std::uint32_t k : scan.face_corners) expected_triangles += k - 2;
    auto refuse = [&](std::string what) {
        result.error = path + std::move(what);
        result.mesh = ObjMesh{};
        return result;
    };
    auto untriangulated = [&](std::size_t got) {
        const std::string line = has_polygons ? ":" + std::to_string(scan.face_lines[std::size_t(first_polygon - scan.face_corners.begin())]) : "";
        return refuse(line + ": tinyobjloader triangulated " + std::to_string(got) + " of " + std::to_string(expected_triangles) +
                      " triangles (a polygon it cannot split; triangulate it in your modeller)");
    };
    if (options.triangulate) {
        for (const tinyobj::shape_t& shape : shapes)
            for (const tinyobj::index_t& idx : shape.mesh.indices) add_corner(idx);
        if (expected_triangles != m.triangle_count()) return untriangulated(m.triangle_count());
        // Triangle -> OBJ line: a face of k corners became k - 2 triangles, in file order.
        for (std::size_t f = 0; f < scan.face_lines.size(); ++f)
            for (std::uint32_t k = 2; k < scan.face_corners[f]; ++k) m.face_lines.push_back(scan.face_lines[f]);
    } else {
        // Face by face in file order (shapes concatenated): triangles and quads from the untriangulated load,
        // each polygon's k - 2 triangles from the triangulated one, whose cursor passes every face's.
        detail::ShapeCorners kept{shapes}, split{triangulated};
        std::size_t corners = 0;
        for (std::uint32_t k : scan.face_corners) corners += k;
        if (kept.size() != corners)
            return refuse(": tinyobjloader read " + std::to_string(kept.size()) + " of " + std::to_string(corners) + " face corners");
        if (has_polygons && split.size() != 3 * expected_triangles) return untriangulated(split.size() / 3);
        for (std::size_t f = 0; f < scan.face_corners.size(); ++f) {
            const std::uint32_t k = scan.face_corners[f];
            if (k <= 4) {
                for (std::uint32_t c = 0; c < k; ++c) add_corner(kept.next());
                m.face_sizes.push_back(std::uint8_t(k));
                m.face_lines.push_back(scan.face_lines[f]);
            } else {
                for (std::uint32_t c = 0; c < k; ++c) kept.next();
                m.face_sizes.insert(m.face_sizes.end(), k - 2, std::uint8_t(3));
                m.face_lines.insert(m.face_lines.end(), k - 2, scan.face_lines[f]);
                ++m.triangulated_polygons;
            }
            if (has_polygons)  // (the triangulated load holds every face: k - 2 triangles each)
                for (std::uint32_t c = 0; c < 3 * (k - 2); ++c) {
                    const tinyobj::index_t& idx = split.next();
                    if (k > 4) add_corner(idx);
                }
        }
    }

    if (std::find(needs_normal.begin(), needs_normal.end(), true) != needs_normal.end()) {
        // Smooth normals per OBJ position: the area-weighted sum of the face normals around it.
        // Faces as fans (a quad's normal is the sum of its two halves').
        std::vector<glm::dvec3> sum(attrib.vertices.size() / 3, glm::dvec3(0.0));
        std::size_t first = 0;
        for (std::size_t f = 0; f < m.face_count(); ++f) {
            const std::size_t n = m.face_sizes.empty() ? 3 : m.face_sizes[f];
            const glm::dvec3 a(m.positions[m.indices[first]]);
            glm::dvec3 face(0.0);
            for (std::size_t k = 1; k + 1 < n; ++k)
                face += glm::cross(glm::dvec3(m.positions[m.indices[first + k]]) - a, glm::dvec3(m.positions[m.indices[first + k + 1]]) - a);
            for (std::size_t k = 0; k < n; ++k) sum[std::size_t(position_of[m.indices[first + k]])] += face;
            first += n;
        }
        for (std::size_t v = 0; v < m.positions.size(); ++v) {
            if (!needs_normal[v]) continue;
            const glm::dvec3 s = sum[std::size_t(position_of[v])];
            const double l = glm::length(s);
            m.normals[v] = l > 0.0 && std::isfinite(l) ? glm::vec3(s / l) : glm::vec3(0.0f, 0.0f, 1.0f);
            ++m.generated_normals;
        }
    }
    result.ok = true;
    return result;
}

// The OBJ file at `path` (a FIFO or a shell's <(...) too).
inline ObjResult load_obj(const std::string& path, const ObjLoadOptions& options = {}) {
    std::error_code fs_error;  // (an ifstream opens a directory and reads nothing: it would say "no faces")
    if (std::filesystem::is_directory(path, fs_error)) return {false, path + ": is a directory, not an OBJ file", {}};
    std::ifstream file(path);
    if (!file) return {false, path + ": cannot open file", {}};
    return load_obj(file, path, options);
}

}  // namespace tspace
