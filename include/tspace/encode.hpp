// tspace: normals in textures. Unit normal <-> texel codes (UNORM8/16 RGB, SNORM8, two-channel RG with z
// reconstruction, octahedral 2x8 / 2x16), the green-channel convention, detail-normal blending and height
// maps to normal maps. Per texel (inline, shader-like) and over whole images (pointer + size + row stride).
// GLM only. Every decode renormalises and returns a finite unit vector for every code.
//
// Error of each encoding against the exact normal (dense hemisphere samples; tests/test_encode.cpp asserts
// these, bench/bench_encode.cpp times them):
//   UNORM8 mean 0.17 max 0.38 deg | UNORM16 max 0.0015 | RG8 max 5.8 (grazing) | oct 2x16 max 0.0037
#pragma once

#include <tspace/config.hpp>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>

namespace tspace {

struct RGB8 { std::uint8_t r, g, b; };
struct RGB16 { std::uint16_t r, g, b; };
struct SNORM8 { std::int8_t x, y, z; };
struct RG8 { std::uint8_t r, g; };
struct RG16 { std::uint16_t r, g; };
inline bool operator==(RGB8 a, RGB8 b) { return a.r == b.r && a.g == b.g && a.b == b.b; }
inline bool operator==(RGB16 a, RGB16 b) { return a.r == b.r && a.g == b.g && a.b == b.b; }
inline bool operator==(SNORM8 a, SNORM8 b) { return a.x == b.x && a.y == b.y && a.z == b.z; }
inline bool operator==(RG8 a, RG8 b) { return a.r == b.r && a.g == b.g; }
inline bool operator==(RG16 a, RG16 b) { return a.r == b.r && a.g == b.g; }

// Which way the map's green channel points: OpenGL / glTF maps store +Y (bitangent up), DirectX maps -Y.
enum class Green : std::uint8_t { opengl, directx };

namespace detail {
// A unit vector from any decoded value: renormalised, and +Z when the value vanished (only reachable from
// codes that cannot come out of an encoder, such as RG codes far outside the unit disc).
inline glm::vec3 unit_or_z(const glm::vec3& v) {
    const float l2 = glm::dot(v, v);
    if (!(l2 > 0.0f) || !std::isfinite(l2)) return glm::vec3(0.0f, 0.0f, 1.0f);
    return v * (1.0f / std::sqrt(l2));
}
// The nearest code, round((x/2 + 1/2) * Max) clamped to [0, Max]. In double: (x/2 + 1/2) in float would round
// before the code is rounded and miss the nearest code. Rounded as floor(y + 1/2), not by a libm lround call
// (about half of an encoder's time); for every non-NaN float both give the same code (tests/exhaustive_rounding
// checks all 2^32 bit patterns). The clamp is written so a NaN gives 0: no input reaches an undefined conversion.
template <int Max>
inline int unorm_code(float x) {
    double u = double(x) * 0.5 + 0.5;
    u = u > 0.0 ? u : 0.0;
    u = u < 1.0 ? u : 1.0;
    return int(u * Max + 0.5);
}
// round(x * 127) half away from zero, x clamped to [-1, 1] (NaN -> -1): the same rule as above.
inline int snorm8_code(float x) {
    float c = x > -1.0f ? x : -1.0f;
    c = c < 1.0f ? c : 1.0f;
    const double y = double(c) * 127.0;
    return int(y + (y < 0.0 ? -0.5 : 0.5));
}
template <int Max>
inline float unorm_value(int code) { return float(double(code) * (2.0 / Max) - 1.0); }
inline float flip(float y, Green g) { return g == Green::directx ? -y : y; }
// What an encoder stores for a value that is no direction: +Z (the flat code) for the zero vector or a NaN
// component, the signs of the infinite components for an infinity. So every code comes from a finite value (in
// octahedral a NaN would reach a float-to-int conversion, whose result is undefined), and a normal lost upstream
// shows as flat, not as the 54.7-degree tilt code (128, 128, 128) decodes to. The rare cases live out of line, so
// the common one costs the encoders' loops one sum and two compares.
TSPACE_NOINLINE inline glm::vec3 encodable_rare(const glm::vec3& n) {
    if (!(n.x == n.x && n.y == n.y && n.z == n.z) || (n.x == 0.0f && n.y == 0.0f && n.z == 0.0f)) return {0.0f, 0.0f, 1.0f};
    if (!std::isinf(n.x) && !std::isinf(n.y) && !std::isinf(n.z)) return n;  // finite, only the L1 sum overflowed
    const auto sign_if_inf = [](float x) { return std::isinf(x) ? std::copysign(1.0f, x) : 0.0f; };
    return {sign_if_inf(n.x), sign_if_inf(n.y), sign_if_inf(n.z)};
}
// l1 = |x| + |y| + |z| is in (0, FLT_MAX] exactly when n is finite, not zero and its sum does not overflow:
// a NaN fails both compares, zero the first, an infinity the second.
inline bool plainly_encodable(float l1) { return l1 > 0.0f && l1 <= std::numeric_limits<float>::max(); }
inline float l1_norm(const glm::vec3& n) { return std::fabs(n.x) + std::fabs(n.y) + std::fabs(n.z); }
inline glm::vec3 encodable(const glm::vec3& n) { return plainly_encodable(l1_norm(n)) ? n : encodable_rare(n); }
}  // namespace detail

// --- RGB: n * 1/2 + 1/2 per channel ----------------------------------------------------------------------
// UNORM8 has no exact zero (127.5): the "flat" code (128, 128, 255) decodes 0.318 degrees off +Z.
inline RGB8 encode_rgb8(const glm::vec3& normal, Green g = Green::opengl) {
    const glm::vec3 n = detail::encodable(normal);
    return {std::uint8_t(detail::unorm_code<255>(n.x)), std::uint8_t(detail::unorm_code<255>(detail::flip(n.y, g))),
            std::uint8_t(detail::unorm_code<255>(n.z))};
}
inline glm::vec3 decode_rgb8(RGB8 c, Green g = Green::opengl) {
    return detail::unit_or_z({detail::unorm_value<255>(c.r), detail::flip(detail::unorm_value<255>(c.g), g), detail::unorm_value<255>(c.b)});
}
inline RGB16 encode_rgb16(const glm::vec3& normal, Green g = Green::opengl) {
    const glm::vec3 n = detail::encodable(normal);
    return {std::uint16_t(detail::unorm_code<65535>(n.x)), std::uint16_t(detail::unorm_code<65535>(detail::flip(n.y, g))),
            std::uint16_t(detail::unorm_code<65535>(n.z))};
}
inline glm::vec3 decode_rgb16(RGB16 c, Green g = Green::opengl) {
    return detail::unit_or_z({detail::unorm_value<65535>(c.r), detail::flip(detail::unorm_value<65535>(c.g), g), detail::unorm_value<65535>(c.b)});
}

// --- SNORM8: round(n * 127), -128 decodes as -127 (D3D/GL rule) -----------------------------------------
inline SNORM8 encode_snorm8(const glm::vec3& normal, Green g = Green::opengl) {
    const glm::vec3 n = detail::encodable(normal);
    return {std::int8_t(detail::snorm8_code(n.x)), std::int8_t(detail::snorm8_code(detail::flip(n.y, g))), std::int8_t(detail::snorm8_code(n.z))};
}
inline glm::vec3 decode_snorm8(SNORM8 c, Green g = Green::opengl) {
    auto v = [](std::int8_t x) { return std::max(float(x) / 127.0f, -1.0f); };
    return detail::unit_or_z({v(c.x), detail::flip(v(c.y), g), v(c.z)});
}

// --- Two channels (BC5-style): x and y stored, z = sqrt(max(0, 1 - x^2 - y^2)) (tangent space: z >= 0) ---
inline RG8 encode_rg8(const glm::vec3& normal, Green g = Green::opengl) {
    const glm::vec3 n = detail::encodable(normal);
    return {std::uint8_t(detail::unorm_code<255>(n.x)), std::uint8_t(detail::unorm_code<255>(detail::flip(n.y, g)))};
}
inline glm::vec3 reconstruct_z(float x, float y) { return detail::unit_or_z({x, y, std::sqrt(std::max(0.0f, 1.0f - x * x - y * y))}); }
inline glm::vec3 decode_rg8(RG8 c, Green g = Green::opengl) {
    return reconstruct_z(detail::unorm_value<255>(c.r), detail::flip(detail::unorm_value<255>(c.g), g));
}
inline RG16 encode_rg16(const glm::vec3& normal, Green g = Green::opengl) {
    const glm::vec3 n = detail::encodable(normal);
    return {std::uint16_t(detail::unorm_code<65535>(n.x)), std::uint16_t(detail::unorm_code<65535>(detail::flip(n.y, g)))};
}
inline glm::vec3 decode_rg16(RG16 c, Green g = Green::opengl) {
    return reconstruct_z(detail::unorm_value<65535>(c.r), detail::flip(detail::unorm_value<65535>(c.g), g));
}

// --- Octahedral (Cigolle, Donow, Evangelakos, Mara, McGuire, Meyer 2014, "A Survey of Efficient
// Representations for Independent Unit Vectors", JCGT 3(2)): project onto the octahedron |x|+|y|+|z| = 1,
// fold the lower half over the diagonals, store the square [-1,1]^2 as UNORM codes. ---------------------------
namespace detail {
inline float sign_not_zero(float v) { return v < 0.0f ? -1.0f : 1.0f; }
}  // namespace detail
inline glm::vec2 octahedral_project(const glm::vec3& normal) {
    glm::vec3 n = normal;
    float l1 = detail::l1_norm(n);
    if (!detail::plainly_encodable(l1)) {
        n = detail::encodable_rare(n);
        l1 = detail::l1_norm(n);
        if (std::isinf(l1)) {  // finite components whose sum overflows: a quarter of them has the same direction
            n *= 0.25f;
            l1 = detail::l1_norm(n);
        }
    }
    glm::vec2 p = glm::vec2(n.x, n.y) / l1;  // l1 > 0: encodable values are never zero
    if (n.z < 0.0f)
        p = glm::vec2((1.0f - std::fabs(p.y)) * detail::sign_not_zero(p.x), (1.0f - std::fabs(p.x)) * detail::sign_not_zero(p.y));
    return p;
}
inline glm::vec3 octahedral_unproject(const glm::vec2& p) {
    glm::vec3 n(p.x, p.y, 1.0f - std::fabs(p.x) - std::fabs(p.y));
    if (n.z < 0.0f)
        n = glm::vec3((1.0f - std::fabs(p.y)) * detail::sign_not_zero(p.x), (1.0f - std::fabs(p.x)) * detail::sign_not_zero(p.y), n.z);
    return detail::unit_or_z(n);
}

template <int Max>
struct OctCode { std::uint32_t u, v; };

// Nearest-code rounding; with best_of_rounding the four floor/ceil neighbours are decoded and the one
// closest to n kept (Cigolle et al. §3.2: the nearest code in the square is not always the nearest normal).
template <int Max>
inline OctCode<Max> encode_octahedral(const glm::vec3& n, bool best_of_rounding = false) {
    const glm::vec2 p = octahedral_project(n);
    if (!best_of_rounding) return {std::uint32_t(detail::unorm_code<Max>(p.x)), std::uint32_t(detail::unorm_code<Max>(p.y))};
    // p is finite with |p.x|, |p.y| <= 1 (up to rounding), so fu, fv lie in about [0, Max]: truncation is the
    // floor there and after the clamp (a libm floor call costs more than the rest of the setup).
    const double fu = (double(p.x) * 0.5 + 0.5) * Max, fv = (double(p.y) * 0.5 + 0.5) * Max;
    const int u0 = std::min(std::max(int(fu), 0), Max), v0 = std::min(std::max(int(fv), 0), Max);
    OctCode<Max> best{std::uint32_t(u0), std::uint32_t(v0)};
    // Scored in double: at 16 bits the candidates' cosines differ by less than a float's resolution. The target
    // needs no normalising: a positive scale of every score keeps their order.
    const glm::dvec3 target = glm::dvec3(detail::encodable(n));
    double best_dot = -2.0;
    for (int du = 0; du <= 1; ++du)
        for (int dv = 0; dv <= 1; ++dv) {
            const int u = std::min(u0 + du, Max), v = std::min(v0 + dv, Max);
            const double px = double(u) * (2.0 / Max) - 1.0, py = double(v) * (2.0 / Max) - 1.0;
            glm::dvec3 c(px, py, 1.0 - std::fabs(px) - std::fabs(py));
            if (c.z < 0.0) c = glm::dvec3((1.0 - std::fabs(py)) * (px < 0 ? -1.0 : 1.0), (1.0 - std::fabs(px)) * (py < 0 ? -1.0 : 1.0), c.z);
            const double d = glm::dot(glm::normalize(c), target);
            if (d > best_dot) { best_dot = d; best = {std::uint32_t(u), std::uint32_t(v)}; }
        }
    return best;
}
template <int Max>
inline glm::vec3 decode_octahedral(OctCode<Max> c) {
    return octahedral_unproject({detail::unorm_value<Max>(int(c.u)), detail::unorm_value<Max>(int(c.v))});
}
inline RG8 encode_oct8(const glm::vec3& n, bool best = false) { const auto c = encode_octahedral<255>(n, best); return {std::uint8_t(c.u), std::uint8_t(c.v)}; }
inline glm::vec3 decode_oct8(RG8 c) { return decode_octahedral<255>({c.r, c.g}); }
inline RG16 encode_oct16(const glm::vec3& n, bool best = false) { const auto c = encode_octahedral<65535>(n, best); return {std::uint16_t(c.u), std::uint16_t(c.v)}; }
inline glm::vec3 decode_oct16(RG16 c) { return decode_octahedral<65535>({c.r, c.g}); }

// --- Detail blending (Barre-Brisebois & Hill 2012, "Blending in Detail"): base n1, detail n2, both unit,
// tangent space. -------------------------------------------------------------------------------------------
// Reoriented normal mapping: rotates the detail map by the rotation taking +Z to the base normal.
inline glm::vec3 blend_rnm(const glm::vec3& n1, const glm::vec3& n2) {
    const glm::vec3 t = n1 + glm::vec3(0.0f, 0.0f, 1.0f);
    const glm::vec3 u = n2 * glm::vec3(-1.0f, -1.0f, 1.0f);
    return detail::unit_or_z(t * glm::dot(t, u) - u * t.z);
}
inline glm::vec3 blend_whiteout(const glm::vec3& n1, const glm::vec3& n2) {
    return detail::unit_or_z({n1.x + n2.x, n1.y + n2.y, n1.z * n2.z});
}
inline glm::vec3 blend_udn(const glm::vec3& n1, const glm::vec3& n2) {
    return detail::unit_or_z({n1.x + n2.x, n1.y + n2.y, n1.z});
}

// --- Whole images ------------------------------------------------------------------------------------------
// Interleaved channels of type T, rows `row_stride` bytes apart (0 = tightly packed).
template <class T>
struct Image {
    T* data = nullptr;
    int width = 0, height = 0, channels = 0;
    std::size_t row_stride = 0;
    std::size_t stride() const { return row_stride ? row_stride : std::size_t(width) * std::size_t(channels) * sizeof(T); }
    T* texel(int x, int y) const { return reinterpret_cast<T*>(reinterpret_cast<char*>(data) + std::size_t(y) * stride()) + std::size_t(x) * std::size_t(channels); }
    // The whole-image functions' precondition (TSPACE_ASSERT): at least `min_channels` per texel, rows that do not
    // overlap, and data wherever there are texels. With fewer channels, flip_green or an RGB write would
    // reach into the next texel.
    bool holds(int min_channels) const {
        if (width < 0 || height < 0 || channels < min_channels) return false;
        if (width == 0 || height == 0) return true;
        return data && stride() >= std::size_t(width) * std::size_t(channels) * sizeof(T);
    }
};

// DirectX <-> OpenGL: g' = max - g on every texel (an involution: twice is the identity).
template <class T>
inline void flip_green(const Image<T>& img, T max_value) {
    TSPACE_ASSERT(img.holds(2));
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
            T* t = img.texel(x, y);
            t[1] = T(max_value - t[1]);
        }
}

// Whole-image encode / decode for the RGB formats: `normals` is width x height unit normals, row-major and
// tightly packed; the image has at least 3 channels (extra channels are left as they are).
namespace detail {
template <class T, class Encode>
void encode_rgb_image(const glm::vec3* normals, const Image<T>& img, Encode encode) {
    TSPACE_ASSERT(img.holds(3) && (normals || img.width == 0 || img.height == 0));
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
            const auto c = encode(normals[std::size_t(y) * std::size_t(img.width) + std::size_t(x)]);
            T* t = img.texel(x, y);
            t[0] = c.r; t[1] = c.g; t[2] = c.b;
        }
}
template <class Code, class T, class Decode>
void decode_rgb_image(const Image<T>& img, glm::vec3* normals, Decode decode) {
    TSPACE_ASSERT(img.holds(3) && (normals || img.width == 0 || img.height == 0));
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
            const T* t = img.texel(x, y);
            normals[std::size_t(y) * std::size_t(img.width) + std::size_t(x)] = decode(Code{t[0], t[1], t[2]});
        }
}
}  // namespace detail
inline void encode_rgb8_image(const glm::vec3* normals, const Image<std::uint8_t>& img, Green g = Green::opengl) {
    detail::encode_rgb_image(normals, img, [g](const glm::vec3& n) { return encode_rgb8(n, g); });
}
inline void decode_rgb8_image(const Image<std::uint8_t>& img, glm::vec3* normals, Green g = Green::opengl) {
    detail::decode_rgb_image<RGB8>(img, normals, [g](RGB8 c) { return decode_rgb8(c, g); });
}
inline void encode_rgb16_image(const glm::vec3* normals, const Image<std::uint16_t>& img, Green g = Green::opengl) {
    detail::encode_rgb_image(normals, img, [g](const glm::vec3& n) { return encode_rgb16(n, g); });
}
inline void decode_rgb16_image(const Image<std::uint16_t>& img, glm::vec3* normals, Green g = Green::opengl) {
    detail::decode_rgb_image<RGB16>(img, normals, [g](RGB16 c) { return decode_rgb16(c, g); });
}

enum class Edge : std::uint8_t { clamp, wrap };
enum class Slope : std::uint8_t { central, sobel };

// Height (in [0,1] per texel) -> unit normals: n = normalize(-s dh/dx, -s dh/dy, 1), x right, y up in the
// OpenGL convention (image rows run down, so dh/dy = h(row - 1) - h(row + 1) over two texels). Derivatives
// per texel: central differences, or Sobel (its 3x3 weights sum to 8 per direction, divided out so a linear
// ramp gives the same slope both ways). `strength` scales heights in texels of height per unit.
template <class Height>
inline void height_to_normals(const Height& height_at, int width, int height, float strength, Edge edge, Slope slope,
                              glm::vec3* out) {
    auto h = [&](int x, int y) -> float {
        if (edge == Edge::wrap) {
            x = ((x % width) + width) % width;
            y = ((y % height) + height) % height;
        } else {
            x = std::min(std::max(x, 0), width - 1);
            y = std::min(std::max(y, 0), height - 1);
        }
        return height_at(x, y);
    };
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            float dx, dy;
            if (slope == Slope::central) {
                dx = (h(x + 1, y) - h(x - 1, y)) * 0.5f;
                dy = (h(x, y - 1) - h(x, y + 1)) * 0.5f;
            } else {
                dx = ((h(x + 1, y - 1) + 2 * h(x + 1, y) + h(x + 1, y + 1)) - (h(x - 1, y - 1) + 2 * h(x - 1, y) + h(x - 1, y + 1))) / 8.0f;
                dy = ((h(x - 1, y - 1) + 2 * h(x, y - 1) + h(x + 1, y - 1)) - (h(x - 1, y + 1) + 2 * h(x, y + 1) + h(x + 1, y + 1))) / 8.0f;
            }
            out[std::size_t(y) * std::size_t(width) + std::size_t(x)] = detail::unit_or_z({-strength * dx, -strength * dy, 1.0f});
        }
}

}  // namespace tspace
