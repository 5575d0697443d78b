// Normal-map encodings: exhaustive over the finite code spaces, error bounds on dense hemisphere samples
// against DESIGN.md §5, the green convention, detail blending and height maps.
#include "rounding_reference.hpp"
#include "support.hpp"

#include <tspace/encode.hpp>

#include <limits>
#include <map>
#include <random>
#include <string>

using namespace tspace;

namespace {

// Uniform Fibonacci points on the upper hemisphere (tangent-space normals), n of them.
std::vector<glm::vec3> hemisphere(int n) {
    std::vector<glm::vec3> v;
    v.reserve(std::size_t(n));
    const double golden = test::kPi * (3.0 - std::sqrt(5.0));
    for (int i = 0; i < n; ++i) {
        const double z = 1.0 - (i + 0.5) / n, r = std::sqrt(1 - z * z), a = golden * i;
        v.push_back(glm::vec3(float(r * std::cos(a)), float(r * std::sin(a)), float(z)));
    }
    return v;
}

// Angle in degrees, computed in double with atan2 (acos of a float dot cannot resolve 0.001 degrees).
double angle(const glm::vec3& a, const glm::vec3& b) {
    const glm::dvec3 x(a), y(b);
    return std::atan2(glm::length(glm::cross(x, y)), glm::dot(x, y)) * 180.0 / test::kPi;
}

template <class RoundTrip>
std::pair<double, double> error_stats(const std::vector<glm::vec3>& samples, RoundTrip f) {
    double sum = 0, worst = 0;
    for (const glm::vec3& n : samples) {
        const double e = angle(f(n), n);
        sum += e;
        worst = std::max(worst, e);
    }
    return {sum / double(samples.size()), worst};
}

bool unit(const glm::vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z) && std::abs(glm::length(glm::dvec3(v)) - 1.0) <= 1e-6;
}

// Each format's round trip and its error on uniform upper-hemisphere normals, mean and max degrees: DESIGN.md §5
// for the seven plain formats, docs/encodings.md for best-of-rounding octahedral. upper_only: a two-channel
// format, which stores z >= 0 only.
struct Format {
    const char* name;
    double mean, max;
    glm::vec3 (*round_trip)(const glm::vec3&);
    bool upper_only;
};
const Format kFormats[] = {
    {"UNORM8", 0.170, 0.383, [](const glm::vec3& n) { return decode_rgb8(encode_rgb8(n)); }, false},
    {"SNORM8", 0.170, 0.387, [](const glm::vec3& n) { return decode_snorm8(encode_snorm8(n)); }, false},
    {"UNORM16", 0.00066, 0.0015, [](const glm::vec3& n) { return decode_rgb16(encode_rgb16(n)); }, false},
    {"RG8", 0.468, 5.79, [](const glm::vec3& n) { return decode_rg8(encode_rg8(n)); }, true},
    {"RG16", 0.0030, 0.357, [](const glm::vec3& n) { return decode_rg16(encode_rg16(n)); }, true},
    {"oct 8+8", 0.337, 0.952, [](const glm::vec3& n) { return decode_oct8(encode_oct8(n)); }, false},
    {"oct 16+16", 0.0013, 0.0037, [](const glm::vec3& n) { return decode_oct16(encode_oct16(n)); }, false},
    {"oct 8+8 best", 0.314, 0.634, [](const glm::vec3& n) { return decode_oct8(encode_oct8(n, true)); }, false},
    {"oct 16+16 best", 0.0012, 0.0025, [](const glm::vec3& n) { return decode_oct16(encode_oct16(n, true)); }, false},
};

}  // namespace

TEST_CASE("RGB8: every one of the 2^24 codes decodes to a finite unit vector, and encoding is exact nearest rounding") {
    std::size_t not_unit = 0, not_nearest = 0, fixed_points = 0, fixed_broken = 0;
    for (std::uint32_t code = 0; code < (1u << 24); ++code) {
        const RGB8 c{std::uint8_t(code >> 16), std::uint8_t(code >> 8), std::uint8_t(code)};
        const glm::vec3 n = decode_rgb8(c);
        not_unit += !unit(n);
        // The nearest code of n, in double: componentwise rounding is the nearest point of a cubic lattice.
        auto nearest = [](float x) { return std::uint8_t(test::unorm_code_lround<255>(x)); };
        const RGB8 best{nearest(n.x), nearest(n.y), nearest(n.z)};
        const RGB8 enc = encode_rgb8(n);
        not_nearest += !(enc == best);
        if (best == c) {  // c is the nearest code of its own decoded normal: it must come back
            ++fixed_points;
            fixed_broken += !(enc == c);
        }
    }
    CHECK(not_unit == 0);
    CHECK(not_nearest == 0);
    CHECK(fixed_broken == 0);
    CHECK(fixed_points > 100000);  // the codes near the unit sphere's shell (a few percent of the cube)
}

TEST_CASE("octahedral 2x8: every code decodes to a unit normal that encodes back to the same normal") {
    std::size_t not_unit = 0, normal_changed = 0, code_changed = 0, changed_inside = 0;
    for (std::uint32_t u = 0; u < 256; ++u)
        for (std::uint32_t v = 0; v < 256; ++v) {
            const RG8 c{std::uint8_t(u), std::uint8_t(v)};
            const glm::vec3 n = decode_oct8(c);
            not_unit += !unit(n);
            const RG8 back = encode_oct8(n);
            normal_changed += !(decode_oct8(back) == n);
            code_changed += !(back == c);
            changed_inside += !(back == c) && u != 0 && u != 255 && v != 0 && v != 255;
        }
    CHECK(not_unit == 0);
    CHECK(normal_changed == 0);
    // The square's border folds onto itself (the z < 0 fold maps (-1, p) and (-1, -p) to one normal): of
    // each such pair one code comes back, 4 x 128 pairs less the shared corner. Inside, every code is exact.
    CHECK(changed_inside == 0);
    CHECK(code_changed == 511);
}

TEST_CASE("error of each encoding on 2M hemisphere samples matches DESIGN.md §5 within 10 %") {
    const std::vector<glm::vec3> s = hemisphere(2000000);
    std::map<std::string, std::pair<double, double>> got;  // mean, max per format name
    for (const Format& f : kFormats) {
        const std::pair<double, double> e = got[f.name] = error_stats(s, f.round_trip);
        CAPTURE(f.name);
        CAPTURE(e.first);
        CAPTURE(e.second);
        CHECK(std::abs(e.first - f.mean) <= 0.1 * f.mean);
        CHECK(std::abs(e.second - f.max) <= 0.1 * f.max);
    }
    // Best-of-rounding octahedral: never worse than plain rounding, much better at the maximum.
    const auto plain8 = got.at("oct 8+8"), best8 = got.at("oct 8+8 best"), plain16 = got.at("oct 16+16"), best16 = got.at("oct 16+16 best");
    CHECK(best8.first < plain8.first);
    CHECK(best8.second < 0.7 * plain8.second);
    CHECK(best16.first <= plain16.first);
    CHECK(best16.second < plain16.second);
}

TEST_CASE("the flat UNORM8 code (128, 128, 255) is 0.318 degrees off +Z, SNORM8 and UNORM16 flat codes are closer") {
    const glm::vec3 flat = decode_rgb8({128, 128, 255});
    // Hand-derived: (1/255, 1/255, 1) -> atan(sqrt(2)/255) = 0.3178 degrees.
    CHECK(angle(flat, {0, 0, 1}) == doctest::Approx(std::atan(std::sqrt(2.0) / 255.0) * 180.0 / test::kPi).epsilon(1e-4));
    CHECK(angle(flat, {0, 0, 1}) == doctest::Approx(0.318).epsilon(0.002));
    CHECK(encode_rgb8({0, 0, 1}) == RGB8{128, 128, 255});  // 127.5 rounds half away from zero
    CHECK(decode_snorm8(encode_snorm8({0, 0, 1})) == glm::vec3(0, 0, 1));
    CHECK(angle(decode_rgb16(encode_rgb16({0, 0, 1})), {0, 0, 1}) < 0.002);
}

TEST_CASE("values that are no direction encode as the flat code (zero, NaN) or their infinities' signs (Inf)") {
    const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
    // Every encoder, as a tuple of its codes, so one comparison covers all seven.
    const auto codes = [](const glm::vec3& n) {
        const RGB8 a = encode_rgb8(n);
        const RGB16 b = encode_rgb16(n);
        const SNORM8 c = encode_snorm8(n);
        const RG8 d = encode_rg8(n), e = encode_oct8(n), f = encode_oct8(n, true);
        const RG16 g = encode_rg16(n), h = encode_oct16(n), i = encode_oct16(n, true);
        return std::vector<int>{a.r, a.g, a.b, b.r, b.g, b.b, c.x, c.y, c.z, d.r, d.g,
                                e.r, e.g, f.r, f.g, g.r, g.g, h.r, h.g, i.r, i.g};
    };
    const std::vector<int> flat = codes({0, 0, 1});
    CHECK(flat[0] == 128);  // (128, 128, 255): the flat UNORM8 code
    CHECK(flat[2] == 255);
    for (const glm::vec3& n : {glm::vec3(0.0f), glm::vec3(-0.0f, 0.0f, -0.0f), glm::vec3(nan, 0, 1), glm::vec3(0, nan, 0),
                               glm::vec3(0.3f, 0.4f, nan), glm::vec3(nan), glm::vec3(nan, inf, -inf)}) {
        CAPTURE(n);
        CHECK(codes(n) == flat);
    }
    CHECK(codes({inf, 0, 0}) == codes({1, 0, 0}));
    CHECK(codes({-inf, 5, 0}) == codes({-1, 0, 0}));
    CHECK(codes({-inf, inf, 0}) == codes({-1, 1, 0}));
    CHECK(codes({0, 0, -inf}) == codes({0, 0, -1}));
    // Finite components whose |x| + |y| + |z| overflows keep their direction in the octahedral map.
    CHECK(encode_oct16({3e38f, 3e38f, 3e38f}) == encode_oct16({1, 1, 1}));
    CHECK(encode_oct16({-3e38f, 3e38f, -3e38f}, true) == encode_oct16({-1, 1, -1}, true));
}

TEST_CASE("each channel rounds to the nearest code, ties away from zero, at every boundary between two codes") {
    // The reference is the rule written out with lround (rounding_reference.hpp; exact in double for these
    // products). The encoders round without lround; here the floats on and 4 ulps either side of every boundary
    // (k + 1/2) / Max * 2 - 1 (UNORM) and (k + 1/2) / 127 (SNORM) must give the reference's code.
    const auto unorm8_ref = test::unorm_code_lround<255>, unorm16_ref = test::unorm_code_lround<65535>;
    const auto snorm_ref = test::snorm8_code_lround;
    const auto around = [](double boundary, auto&& check) {
        float x = float(boundary);
        for (int i = 0; i < 4; ++i) x = std::nextafter(x, -2.0f);
        for (int i = 0; i <= 8; ++i, x = std::nextafter(x, 2.0f)) check(x);
    };
    std::size_t checked = 0, wrong8 = 0, wrong16 = 0, wrong_snorm = 0, wrong_rg = 0;
    for (int k = -1; k <= 255; ++k)
        around((k + 0.5) / 255.0 * 2.0 - 1.0, [&](float x) {
            ++checked;
            const RGB8 c = encode_rgb8({x, x, 1.0f});
            wrong8 += c.r != unorm8_ref(x) || c.g != unorm8_ref(x);
            wrong_rg += encode_rg8({x, 0.5f, 1.0f}).r != unorm8_ref(x);
        });
    for (int k = -1; k <= 65535; ++k)
        around((k + 0.5) / 65535.0 * 2.0 - 1.0, [&](float x) {
            ++checked;
            const RGB16 c = encode_rgb16({x, 1.0f, x});
            wrong16 += c.r != unorm16_ref(x) || c.b != unorm16_ref(x);
            wrong_rg += encode_rg16({0.5f, x, 1.0f}).g != unorm16_ref(x);
        });
    for (int k = -128; k <= 127; ++k)
        around((k + 0.5) / 127.0, [&](float x) {
            ++checked;
            wrong_snorm += encode_snorm8({x, 1.0f, x}).x != snorm_ref(x) || encode_snorm8({x, 1.0f, x}).z != snorm_ref(x);
        });
    CHECK(checked == 9 * (257 + 65537 + 256));
    CHECK(wrong8 == 0);
    CHECK(wrong16 == 0);
    CHECK(wrong_snorm == 0);
    CHECK(wrong_rg == 0);
    // The ties themselves: 0 is the UNORM tie 127.5 (and 32767.5), +-0.5 the SNORM ties +-63.5.
    CHECK(encode_rgb8({0.0f, -0.0f, 1.0f}) == RGB8{128, 128, 255});
    CHECK(encode_rgb16({0.0f, 0.0f, 1.0f}).r == 32768);
    CHECK(encode_snorm8({0.5f, -0.5f, 1.0f}).x == 64);
    CHECK(encode_snorm8({0.5f, -0.5f, 1.0f}).y == -64);
    // Clamped outside [-1, 1], and the largest finite values too.
    const float big = std::numeric_limits<float>::max();
    CHECK(encode_rgb8({1.5f, -1.5f, 1.0f}) == RGB8{255, 0, 255});
    CHECK(encode_rgb16({big, -big, big}).g == 0);
    CHECK(encode_rgb16({big, -big, big}).r == 65535);
    CHECK(encode_snorm8({big, -big, 2.0f}).y == -127);
}

TEST_CASE("any unit vector of the whole sphere stays within each format's hemisphere maximum error") {
    // Seeded Gaussian directions (uniform on the sphere): RGB and octahedral store the lower half too (the
    // octahedral fold maps it onto the square's corners), RG only z >= 0. The bounds are kFormats' maxima on the
    // upper hemisphere plus 5 %.
    std::mt19937 rng(2026);
    std::normal_distribution<double> gauss;
    std::vector<glm::vec3> sphere, upper;
    for (int i = 0; i < 300000; ++i) {
        sphere.push_back(glm::vec3(glm::normalize(glm::dvec3(gauss(rng), gauss(rng), gauss(rng)))));
        if (sphere.back().z >= 0.0f) upper.push_back(sphere.back());
    }
    CHECK(sphere.size() - upper.size() > 140000);  // the lower half
    for (const Format& f : kFormats) {
        const double worst = error_stats(f.upper_only ? upper : sphere, f.round_trip).second, bound = 1.05 * f.max;
        CAPTURE(f.name);
        CAPTURE(worst);
        CHECK(worst <= bound);
        CHECK(worst >= 0.5 * bound);  // (the samples reach the format's worst regions)
    }
}

TEST_CASE("random float bit patterns: every code is in range, NaN and Inf follow the rule, octahedral is scale-free") {
    // Components are raw 32-bit patterns (NaN, Inf, subnormal, huge) or one of the special values; under the
    // sanitizer build this also shows that no input reaches an undefined conversion.
    const float inf = std::numeric_limits<float>::infinity(), big = std::numeric_limits<float>::max();
    const float special[] = {0.0f, -0.0f, inf, -inf, std::numeric_limits<float>::quiet_NaN(), big, -big,
                             std::numeric_limits<float>::denorm_min(), 1.0f, -1.0f, 0.5f, 1e-30f};
    std::mt19937 rng(99);
    auto component = [&]() {
        const std::uint32_t r = rng();
        if (r % 4 == 0) return special[(r >> 2) % std::size(special)];
        std::uint32_t bits = rng();
        float x;
        std::memcpy(&x, &bits, sizeof x);
        return x;
    };
    const auto flat_rgb8 = encode_rgb8({0, 0, 1});
    const auto flat_oct16 = encode_oct16({0, 0, 1}, true);  // (best of rounding picks (32767, 32767) there)
    std::size_t snorm_out_of_range = 0, nan_not_flat = 0, inf_not_signs = 0, clamp_differs = 0, scale_differs = 0, scaled = 0;
    for (int i = 0; i < 200000; ++i) {
        const glm::vec3 v(component(), component(), component());
        const SNORM8 s = encode_snorm8(v);
        snorm_out_of_range += s.x < -127 || s.y < -127 || s.z < -127;
        const bool any_nan = std::isnan(v.x) || std::isnan(v.y) || std::isnan(v.z);
        const bool any_inf = std::isinf(v.x) || std::isinf(v.y) || std::isinf(v.z);
        if (any_nan) {
            nan_not_flat += !(encode_rgb8(v) == flat_rgb8) || !(encode_oct16(v, true) == flat_oct16);
            continue;
        }
        if (any_inf) {
            const auto sign_if_inf = [](float x) { return std::isinf(x) ? std::copysign(1.0f, x) : 0.0f; };
            const glm::vec3 signs(sign_if_inf(v.x), sign_if_inf(v.y), sign_if_inf(v.z));
            inf_not_signs += !(encode_rgb16(v) == encode_rgb16(signs)) || !(encode_oct8(v) == encode_oct8(signs));
            continue;
        }
        if (v == glm::vec3(0.0f)) continue;
        // The per-channel formats clamp each channel to [-1, 1] first.
        const glm::vec3 c = glm::clamp(v, glm::vec3(-1.0f), glm::vec3(1.0f));
        clamp_differs += !(encode_rgb8(v) == encode_rgb8(c)) || !(encode_rg16(v) == encode_rg16(c)) || !(encode_snorm8(v) == encode_snorm8(c));
        // Octahedral divides by |x| + |y| + |z|: a power-of-two scale that keeps every component normal and
        // the sum finite changes no code.
        const float l1 = std::fabs(v.x) + std::fabs(v.y) + std::fabs(v.z);
        const auto stays_normal = [](float x) { return x == 0.0f || std::fabs(x) >= 4.0f * std::numeric_limits<float>::min(); };
        const glm::vec3 w = v * 0.25f;
        if (std::isfinite(l1) && stays_normal(v.x) && stays_normal(v.y) && stays_normal(v.z)) {
            ++scaled;
            scale_differs += !(encode_oct16(v) == encode_oct16(w)) || !(encode_oct8(v, true) == encode_oct8(w, true));
        }
    }
    CHECK(snorm_out_of_range == 0);
    CHECK(nan_not_flat == 0);
    CHECK(inf_not_signs == 0);
    CHECK(clamp_differs == 0);
    CHECK(scale_differs == 0);
    CHECK(scaled > 50000);
}

TEST_CASE("SNORM8: -128 decodes as -127, all 2^24 codes give unit vectors") {
    CHECK(decode_snorm8({-128, 0, 0}) == decode_snorm8({-127, 0, 0}));
    std::size_t bad = 0;
    for (std::uint32_t code = 0; code < (1u << 24); ++code)
        bad += !unit(decode_snorm8({std::int8_t(code >> 16), std::int8_t(code >> 8), std::int8_t(code)}));
    CHECK(bad == 0);  // (0,0,0) decodes to +Z
}

TEST_CASE("RG: z is reconstructed, codes outside the unit disc still decode to unit vectors with z = 0") {
    CHECK(angle(decode_rg8(encode_rg8({0, 0, 1})), {0, 0, 1}) == doctest::Approx(0.318).epsilon(0.002));  // like UNORM8
    const glm::vec3 corner = decode_rg8({255, 255});
    CHECK(corner.z == 0.0f);
    CHECK(unit(corner));
    std::size_t bad = 0;
    for (int r = 0; r < 256; ++r)
        for (int g = 0; g < 256; ++g) bad += !unit(decode_rg8({std::uint8_t(r), std::uint8_t(g)}));
    CHECK(bad == 0);
}

TEST_CASE("green convention: DirectX is OpenGL with y negated, flipping a whole map twice is the identity") {
    const glm::vec3 n = glm::normalize(glm::vec3(0.3f, 0.5f, 0.8f));
    const RGB8 gl = encode_rgb8(n, Green::opengl), dx = encode_rgb8(n, Green::directx);
    CHECK(gl.r == dx.r);
    CHECK(int(gl.g) + int(dx.g) == 255);  // g' = 1 - g
    CHECK(decode_rgb8(dx, Green::directx) == decode_rgb8(gl, Green::opengl));
    std::vector<std::uint8_t> pixels(4 * 3 * 5);
    for (std::size_t i = 0; i < pixels.size(); ++i) pixels[i] = std::uint8_t(i * 37 + 11);
    const std::vector<std::uint8_t> original = pixels;
    const Image<std::uint8_t> img{pixels.data(), 4, 5, 3, 0};
    flip_green(img, std::uint8_t(255));
    CHECK(pixels != original);
    CHECK(pixels[1] == 255 - original[1]);
    CHECK(pixels[0] == original[0]);
    flip_green(img, std::uint8_t(255));
    CHECK(pixels == original);
}

TEST_CASE("detail blending: a flat detail returns the base, a flat base returns the detail (RNM)") {
    const glm::vec3 flat(0, 0, 1), base = glm::normalize(glm::vec3(0.4f, -0.2f, 0.9f)), det = glm::normalize(glm::vec3(-0.1f, 0.3f, 0.95f));
    CHECK(glm::length(blend_rnm(base, flat) - base) < 1e-6f);
    CHECK(glm::length(blend_rnm(flat, det) - det) < 1e-6f);
    CHECK(glm::length(blend_whiteout(base, flat) - base) < 1e-6f);
    CHECK(glm::length(blend_udn(base, flat) - base) < 1e-6f);
    // RNM rotates the detail by the rotation taking +Z to the base: angles to the base are preserved.
    CHECK(angle(blend_rnm(base, det), base) == doctest::Approx(angle(det, flat)).epsilon(1e-4));
}

TEST_CASE("height -> normal: flat, ramps (central and Sobel agree), edges clamped or wrapped") {
    const int w = 8, h = 6;
    std::vector<glm::vec3> out(std::size_t(w * h));
    SUBCASE("flat heights give +Z") {
        height_to_normals([](int, int) { return 0.5f; }, w, h, 3.0f, Edge::clamp, Slope::central, out.data());
        for (const glm::vec3& n : out) CHECK(n == glm::vec3(0, 0, 1));
    }
    SUBCASE("a ramp rising to the right tilts the normal to -x; rising downwards (rows) tilts it to +y") {
        for (Slope s : {Slope::central, Slope::sobel}) {
            height_to_normals([](int x, int) { return 0.1f * float(x); }, w, h, 2.0f, Edge::clamp, s, out.data());
            const glm::vec3 expect = glm::normalize(glm::vec3(-0.2f, 0.0f, 1.0f));  // -strength * slope
            CHECK(glm::length(out[std::size_t(2 * w + 3)] - expect) < 1e-6f);
            // Clamped border: the difference spans one texel instead of two (central: half the slope).
            if (s == Slope::central) CHECK(glm::length(out[std::size_t(2 * w)] - glm::normalize(glm::vec3(-0.1f, 0.0f, 1.0f))) < 1e-6f);
            height_to_normals([](int, int y) { return 0.1f * float(y); }, w, h, 2.0f, Edge::clamp, s, out.data());
            CHECK(glm::length(out[std::size_t(2 * w + 3)] - glm::normalize(glm::vec3(0.0f, 0.2f, 1.0f))) < 1e-6f);
        }
    }
    SUBCASE("wrap: a periodic height has no seam at the border") {
        auto wave = [](int x, int) { return std::sin(2.0f * float(test::kPi) * float(x) / 8.0f); };
        height_to_normals(wave, w, h, 1.0f, Edge::wrap, Slope::central, out.data());
        // x = 0 and x = 4 are the wave's zero crossings with opposite slopes: mirror-image normals.
        CHECK(glm::length(out[0] - glm::vec3(-out[4].x, out[4].y, out[4].z)) < 1e-6f);
        CHECK(out[0].x < 0.0f);
    }
}

TEST_CASE("whole images: encode and decode over a strided RGBA image equal the per-texel functions") {
    const int w = 7, h = 5;
    std::vector<glm::vec3> normals;
    for (const glm::vec3& n : hemisphere(w * h)) normals.push_back(n);
    // RGBA with 4 bytes of row padding: alpha and padding must survive.
    const std::size_t stride = std::size_t(w) * 4 + 4;
    std::vector<std::uint8_t> pixels(stride * std::size_t(h), 77);
    const Image<std::uint8_t> img{pixels.data(), w, h, 4, stride};
    encode_rgb8_image(normals.data(), img, Green::directx);
    std::vector<glm::vec3> back(normals.size());
    decode_rgb8_image(img, back.data(), Green::directx);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const std::size_t i = std::size_t(y * w + x);
            const std::uint8_t* t = img.texel(x, y);
            CHECK((RGB8{t[0], t[1], t[2]} == encode_rgb8(normals[i], Green::directx)));
            CHECK(t[3] == 77);
            CHECK(back[i] == decode_rgb8(encode_rgb8(normals[i], Green::directx), Green::directx));
        }
    CHECK(pixels[std::size_t(w) * 4] == 77);  // row padding untouched
    std::vector<std::uint16_t> p16(std::size_t(w * h) * 3);
    const Image<std::uint16_t> img16{p16.data(), w, h, 3, 0};
    encode_rgb16_image(normals.data(), img16);
    decode_rgb16_image(img16, back.data());
    for (std::size_t i = 0; i < normals.size(); ++i) CHECK(angle(back[i], normals[i]) < 0.0016);
}

TEST_CASE("whole images: the precondition the image functions assert (enough channels, rows apart, data)") {
    std::vector<std::uint8_t> pixels(64);
    const Image<std::uint8_t> rgb{pixels.data(), 4, 2, 3, 0}, rgba_padded{pixels.data(), 3, 2, 4, 16};
    CHECK(rgb.holds(3));
    CHECK(rgba_padded.holds(3));
    CHECK(rgb.holds(2));
    const Image<std::uint8_t> two_channels{pixels.data(), 4, 2, 2, 0};
    CHECK(two_channels.holds(2));      // flip_green needs only g
    CHECK_FALSE(two_channels.holds(3));  // an RGB write would reach the next texel's r
    const Image<std::uint8_t> overlapping_rows{pixels.data(), 4, 2, 3, 11};  // 12 bytes a row, 11 apart
    CHECK_FALSE(overlapping_rows.holds(3));
    const Image<std::uint8_t> no_data{nullptr, 4, 2, 3, 0};
    CHECK_FALSE(no_data.holds(3));
    const Image<std::uint8_t> empty{nullptr, 0, 2, 3, 0}, negative{pixels.data(), -1, 2, 3, 0};
    CHECK(empty.holds(3));  // no texels: nothing is read or written
    CHECK_FALSE(negative.holds(3));
}
