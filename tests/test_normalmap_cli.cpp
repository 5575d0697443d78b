// tspace normalmap: convert (green flip, formats), from-height (8- and 16-bit), check (report and green
// guess), and failures that leave no file behind.
#include "support.hpp"
#include "run_process.hpp"

#include <tspace/encode.hpp>

#include <stb_image.h>
#include <stb_image_write.h>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <type_traits>
#include <vector>

namespace {

using test::Run;

Run nm(const test::TempDir& dir, const std::string& args) { return test::run_process(dir, TSPACE_CLI, "normalmap " + args); }

// A PNG's RGB codes, as 8 (Code = std::uint8_t) or 16 bits (std::uint16_t: the file must hold 16), read by
// stb_image.
template <class Code>
struct Png {
    using Texel = std::conditional_t<sizeof(Code) == 1, tspace::RGB8, tspace::RGB16>;
    int w = 0, h = 0, c = 0;
    std::vector<Code> px;
    Texel at(int x, int y) const { const Code* p = &px[(std::size_t(y) * std::size_t(w) + std::size_t(x)) * 3]; return {p[0], p[1], p[2]}; }
};

template <class Code = std::uint8_t>
Png<Code> read_png(const std::string& path) {
    Png<Code> p;
    Code* d = nullptr;
    if constexpr (sizeof(Code) == 2) {
        REQUIRE(stbi_is_16_bit(path.c_str()));
        d = stbi_load_16(path.c_str(), &p.w, &p.h, &p.c, 3);
    } else {
        d = stbi_load(path.c_str(), &p.w, &p.h, &p.c, 3);
    }
    REQUIRE(d != nullptr);
    p.px.assign(d, d + std::size_t(p.w) * std::size_t(p.h) * 3);
    stbi_image_free(d);
    return p;
}
using Png8 = Png<std::uint8_t>;
using Png16 = Png<std::uint16_t>;
Png16 read_png16(const std::string& path) { return read_png<std::uint16_t>(path); }

const std::string kHelmet = TSPACE_TEST_DATA "/flight_helmet_leather_normal.png";
const std::string kBumps16 = TSPACE_TEST_DATA "/normal_bumps16.png";  // 24 x 16 RGB16 (tools/make_png_fixtures.py)

// The "mean normal: x y z" line of a check report.
glm::vec3 reported_mean(const std::string& out) {
    const std::size_t at = out.find("mean normal: ");
    REQUIRE(at != std::string::npos);
    glm::vec3 m(0.0f);
    REQUIRE(std::sscanf(out.c_str() + at, "mean normal: %f %f %f", &m.x, &m.y, &m.z) == 3);
    return m;
}

// A PNG's bytes: the signature, IHDR (width, height, bit depth, colour type), PLTE if a palette is given
// (3 bytes a colour), an IDAT chunk for each of `image_data` (together a zlib stream), IEND; every chunk's CRC
// by zlib (PNG specification, 5.3 and 11.2).
std::string png_chunks(std::uint32_t width, std::uint32_t height, int bits, int colour, const std::vector<std::string>& image_data,
                       const std::string& palette = "") {
    const auto be32 = [](std::uint32_t v) {
        return std::string{char(v >> 24), char(v >> 16 & 0xff), char(v >> 8 & 0xff), char(v & 0xff)};
    };
    const auto chunk = [&](const std::string& type, const std::string& data) {
        const std::string body = type + data;
        return be32(std::uint32_t(data.size())) + body +
               be32(std::uint32_t(crc32(0, reinterpret_cast<const Bytef*>(body.data()), uInt(body.size()))));
    };
    std::string png = std::string("\x89PNG\r\n\x1a\n", 8) + chunk("IHDR", be32(width) + be32(height) + std::string{char(bits), char(colour), 0, 0, 0}) +
                      (palette.empty() ? "" : chunk("PLTE", palette));
    for (const std::string& data : image_data) png += chunk("IDAT", data);
    return png + chunk("IEND", "");
}

// `bytes` as a zlib stream (zlib's compress).
std::string zlib_stream(const std::string& bytes) {
    uLongf packed_size = compressBound(uLong(bytes.size()));
    std::string packed(packed_size, '\0');
    REQUIRE(compress(reinterpret_cast<Bytef*>(&packed[0]), &packed_size, reinterpret_cast<const Bytef*>(bytes.data()), uLong(bytes.size())) == Z_OK);
    packed.resize(packed_size);
    return packed;
}

// The PNG of `rows` (each row led by its filter byte), deflated into one IDAT.
std::string png_bytes(std::uint32_t width, std::uint32_t height, int bits, int colour, const std::string& rows,
                      const std::string& palette = "") {
    return png_chunks(width, height, bits, colour, {zlib_stream(rows)}, palette);
}

}  // namespace

TEST_CASE("normalmap check: texel count, mean normal, shares, and the green convention with its evidence") {
    test::TempDir dir;
    const Run r = nm(dir, "check '" + kHelmet + "'");
    REQUIRE(r.exit_code == 0);
    CHECK(r.out.find("texels: 262144\n") != std::string::npos);
    CHECK(r.out.find("size: 512 x 512, 3 channels, 8-bit\n") != std::string::npos);
    CHECK(r.out.find("pointing below the surface (z < 0): 0.00% (0 texels)\n") != std::string::npos);
    CHECK(r.out.find("green convention: OpenGL / glTF (+Y)") != std::string::npos);  // a glTF sample's map
    REQUIRE(nm(dir, "convert '" + kHelmet + "' '" + (dir / "dx.png") + "' --flip-green").exit_code == 0);
    const Run d = nm(dir, "check '" + (dir / "dx.png") + "'");
    CHECK(d.out.find("green convention: DirectX (-Y)") != std::string::npos);
}

TEST_CASE("normalmap check --from rg / oct: two-channel maps decoded as they are stored") {
    test::TempDir dir;
    // A 2 x 2 RG map: three normals' codes and one (255, 255) whose xy (1, 1) lies outside the unit disc.
    const std::uint8_t codes[4][3] = {{128, 128, 0}, {200, 90, 0}, {40, 170, 0}, {255, 255, 0}};
    const std::string small = dir / "rg2x2.png";
    REQUIRE(stbi_write_png(small.c_str(), 2, 2, 3, codes, 6) != 0);
    glm::vec3 expected_mean(0.0f);
    for (const auto& c : codes) expected_mean += tspace::reconstruct_z(2 * (c[0] / 255.0f) - 1, 2 * (c[1] / 255.0f) - 1) / 4.0f;
    const Run r = nm(dir, "check '" + small + "' --from rg");
    REQUIRE(r.exit_code == 0);
    CHECK(r.out.find("read as: rg (xy in RG, z reconstructed)\n") != std::string::npos);
    CHECK(r.out.find("xy longer than 1.1 (no z): 25.00% (1 texels)\n") != std::string::npos);
    CHECK(r.out.find("pointing below the surface (z < 0): 0.00% (0 texels)\n") != std::string::npos);
    CHECK(r.out.find("note:") == std::string::npos);
    const glm::vec3 mean = reported_mean(r.out);
    for (int c = 0; c < 3; ++c) CHECK(std::abs(mean[c] - expected_mean[c]) <= 1e-4f);  // printed to 4 decimals
    // Read as RGB (blue 0: every texel points into the surface) the report says so and suggests --from.
    const Run as_rgb = nm(dir, "check '" + small + "'");
    REQUIRE(as_rgb.exit_code == 0);
    CHECK(as_rgb.out.find("read as: rgb (xyz in RGB)\n") != std::string::npos);
    CHECK(as_rgb.out.find("pointing below the surface (z < 0): 100.00% (4 texels)\n") != std::string::npos);
    CHECK(as_rgb.out.find("note: blue is below 0.5 in every texel; if this is a two-channel map, check it with --from rg or --from oct\n") != std::string::npos);

    // The helmet's map stored as RG and as octahedral reads back as the RGB map does: the same mean normal
    // within two 8-bit quantisations, the same green convention, and no note.
    const Run ref = nm(dir, "check '" + kHelmet + "'");
    REQUIRE(ref.exit_code == 0);
    CHECK(ref.out.find("note:") == std::string::npos);
    const glm::vec3 ref_mean = reported_mean(ref.out);
    for (const char* format : {"rg", "oct"}) {
        CAPTURE(format);
        const std::string two = dir / (std::string(format) + ".png");
        REQUIRE(nm(dir, "convert '" + kHelmet + "' '" + two + "' --to " + format).exit_code == 0);
        const Run c = nm(dir, "check '" + two + "' --from " + format);
        REQUIRE(c.exit_code == 0);
        CHECK(glm::length(reported_mean(c.out) - ref_mean) < 0.01f);
        CHECK(c.out.find("green convention: OpenGL / glTF (+Y)") != std::string::npos);
        CHECK(c.out.find("note:") == std::string::npos);
        CHECK(nm(dir, "check '" + two + "'").out.find("note: blue is below 0.5") != std::string::npos);
    }
    CHECK(nm(dir, "check '" + small + "' --from bc5").err == "tspace: unknown format 'bc5' (rgb, rg, oct)\n");
    CHECK(nm(dir, "check '" + small + "' --from").err == "tspace: --from needs a value\n");
    CHECK(nm(dir, "check '" + small + "' '" + small + "'").err == "tspace: unexpected argument '" + small + "'\n");
}

TEST_CASE("normalmap convert: --flip-green negates y texel by texel, and twice is the identity") {
    test::TempDir dir;
    const std::string a = dir / "a.png", b = dir / "b.png", c = dir / "c.png";
    REQUIRE(nm(dir, "convert '" + kHelmet + "' '" + a + "'").exit_code == 0);            // RGB -> RGB: the same codes
    REQUIRE(nm(dir, "convert '" + a + "' '" + b + "' --flip-green").exit_code == 0);
    REQUIRE(nm(dir, "convert '" + b + "' '" + c + "' --flip-green").exit_code == 0);
    const Png8 pa = read_png(a), pb = read_png(b), pc = read_png(c);
    std::size_t not_mirrored = 0;
    for (int y = 0; y < pa.h; ++y)
        for (int x = 0; x < pa.w; ++x) {
            const tspace::RGB8 ca = pa.at(x, y), cb = pb.at(x, y);
            not_mirrored += !(cb.r == ca.r && cb.b == ca.b && int(cb.g) + int(ca.g) == 255);
        }
    CHECK(not_mirrored == 0);
    CHECK(pa.px == pc.px);
    CHECK_FALSE(stbi_is_16_bit(b.c_str()));  // an 8-bit map stays 8-bit
    int w = 0, h = 0, ch = 0;
    stbi_uc* orig = stbi_load(kHelmet.c_str(), &w, &h, &ch, 3);
    REQUIRE(orig != nullptr);
    CHECK(std::equal(pa.px.begin(), pa.px.end(), orig));  // lossless when nothing changes format
    stbi_image_free(orig);
}

TEST_CASE("normalmap convert --to rg / oct: the stored channels decode back to the map's normals") {
    test::TempDir dir;
    const std::string rgb = dir / "n.png", rg = dir / "rg.png", oct = dir / "oct.png";
    REQUIRE(nm(dir, "convert '" + kHelmet + "' '" + rgb + "'").exit_code == 0);
    REQUIRE(nm(dir, "convert '" + rgb + "' '" + rg + "' --to rg").exit_code == 0);
    REQUIRE(nm(dir, "convert '" + rgb + "' '" + oct + "' --to oct").exit_code == 0);
    const Png8 n = read_png(rgb), r = read_png(rg), o = read_png(oct);
    double worst_rg = 0, worst_oct = 0;
    for (int y = 0; y < n.h; y += 3)
        for (int x = 0; x < n.w; x += 3) {
            const glm::vec3 ref = tspace::decode_rgb8(n.at(x, y));
            const tspace::RGB8 cr = r.at(x, y), co = o.at(x, y);
            worst_rg = std::max(worst_rg, double(glm::length(tspace::decode_rg8({cr.r, cr.g}) - ref)));
            worst_oct = std::max(worst_oct, double(glm::length(tspace::decode_oct8({co.r, co.g}) - ref)));
            CHECK(cr.b == 0);
        }
    CHECK(worst_rg < 0.02);   // two 8-bit quantisations (RGB then RG) away
    CHECK(worst_oct < 0.02);
    // And back: --from rg / --from oct give an RGB map again, within three quantisations of the original.
    for (const std::string& two : {rg, oct}) {
        CAPTURE(two);
        REQUIRE(nm(dir, "convert '" + two + "' '" + (dir / "back.png") + "' --from " + (two == rg ? "rg" : "oct")).exit_code == 0);
        const Png8 back = read_png(dir / "back.png");
        double worst_back = 0;
        for (int y = 0; y < n.h; y += 3)
            for (int x = 0; x < n.w; x += 3)
                worst_back = std::max(worst_back, double(glm::length(tspace::decode_rgb8(back.at(x, y)) - tspace::decode_rgb8(n.at(x, y)))));
        CHECK(worst_back < 0.03);
    }
}

// Until session 28 convert wrote every map as 8 bits (stb writes no other PNG): a 16-bit map lost the low
// byte of every channel, and --flip-green was lossless on 8-bit maps only.
TEST_CASE("normalmap convert keeps a 16-bit map's 16 bits: --flip-green exact, rg and oct within 16-bit steps") {
    test::TempDir dir;
    const Png16 orig = read_png16(kBumps16);
    std::size_t eight_bit_codes = 0;  // c = 257 k: a code an 8-bit map holds too
    for (std::uint16_t c : orig.px) eight_bit_codes += c % 257 == 0;
    REQUIRE(eight_bit_codes * 10 < orig.px.size());
    const std::string same = dir / "same.png", flipped = dir / "flipped.png", back = dir / "back.png";
    REQUIRE(nm(dir, "convert '" + kBumps16 + "' '" + same + "'").exit_code == 0);
    REQUIRE(nm(dir, "convert '" + kBumps16 + "' '" + flipped + "' --flip-green").exit_code == 0);
    REQUIRE(nm(dir, "convert '" + flipped + "' '" + back + "' --flip-green").exit_code == 0);
    const Png16 s = read_png16(same), f = read_png16(flipped), b = read_png16(back);
    CHECK(s.px == orig.px);  // the same codes
    CHECK(b.px == orig.px);  // flipped twice: the identity
    REQUIRE(f.px.size() == orig.px.size());
    std::size_t not_mirrored = 0;
    for (std::size_t i = 0; i < orig.px.size(); i += 3)
        not_mirrored += !(f.px[i] == orig.px[i] && f.px[i + 2] == orig.px[i + 2] && int(f.px[i + 1]) + int(orig.px[i + 1]) == 65535);
    CHECK(not_mirrored == 0);
    // Two channels at 16 bits: within a few 16-bit steps of the map's normals (8 bits would be ~100x off).
    const std::string rg = dir / "rg.png", oct = dir / "oct.png";
    REQUIRE(nm(dir, "convert '" + kBumps16 + "' '" + rg + "' --to rg").exit_code == 0);
    REQUIRE(nm(dir, "convert '" + kBumps16 + "' '" + oct + "' --to oct").exit_code == 0);
    const Png16 r = read_png16(rg), o = read_png16(oct);
    double worst_rg = 0, worst_oct = 0;
    for (int y = 0; y < orig.h; ++y)
        for (int x = 0; x < orig.w; ++x) {
            const glm::vec3 ref = tspace::decode_rgb16(orig.at(x, y));
            const tspace::RGB16 cr = r.at(x, y), co = o.at(x, y);
            worst_rg = std::max(worst_rg, double(glm::length(tspace::decode_rg16({cr.r, cr.g}) - ref)));
            worst_oct = std::max(worst_oct, double(glm::length(tspace::decode_oct16({co.r, co.g}) - ref)));
            CHECK(cr.b == 0);
            CHECK(co.b == 0);
        }
    CHECK(worst_rg < 1e-4);
    CHECK(worst_oct < 1e-4);
    REQUIRE(nm(dir, "convert '" + rg + "' '" + back + "' --from rg").exit_code == 0);
    const Png16 from_rg = read_png16(back);
    double worst_back = 0;
    for (int y = 0; y < orig.h; ++y)
        for (int x = 0; x < orig.w; ++x)
            worst_back = std::max(worst_back, double(glm::length(tspace::decode_rgb16(from_rg.at(x, y)) - tspace::decode_rgb16(orig.at(x, y)))));
    CHECK(worst_back < 1e-4);
}

TEST_CASE("normalmap from-height: 16-bit ramp right -> -x tilt at 16 bits, 8-bit ramp down -> +y tilt at 8 (OpenGL, y up)") {
    test::TempDir dir;
    REQUIRE(nm(dir, "from-height '" TSPACE_TEST_DATA "/height_ramp16.png' '" + (dir / "n16.png") + "' --strength 10").exit_code == 0);
    // Slope 1000/65535 per texel, strength 10: n = normalize(-0.15259, 0, 1) in the interior, written at the
    // heights' 16 bits (until session 29 as RGB8: 8 of its bits lost).
    const Png16 a = read_png16(dir / "n16.png");
    CHECK(a.at(5, 4) == tspace::encode_rgb16(glm::normalize(glm::vec3(-10.0f * 1000.0f / 65535.0f, 0.0f, 1.0f))));
    REQUIRE(nm(dir, "from-height '" TSPACE_TEST_DATA "/height_ramp16.png' '" + (dir / "n16s.png") + "' --strength 0.013").exit_code == 0);
    // A gentle slope: n.x = -0.013 * 1000 / 65535 = -1.98367e-4, so red = (1 + n.x) / 2 * 65535 = 32760.99997
    // -> 32761, which decodes to within 2e-8 of it. As an 8-bit code (127.47 -> 127) it would decode to
    // -3.92e-3, twenty times the slope.
    const Png16 gentle = read_png16(dir / "n16s.png");
    CHECK(gentle.at(5, 4).r == 32761);
    CHECK(std::abs(float(gentle.at(5, 4).r) / 32767.5f - 1.0f - -1.98367e-4f) < 1e-7f);
    REQUIRE(nm(dir, "from-height '" TSPACE_TEST_DATA "/height_ramp8.png' '" + (dir / "n8.png") + "' --strength 4 --sobel").exit_code == 0);
    const Png8 b = read_png(dir / "n8.png");
    // Heights grow by 10/255 per row downwards, so towards +y (up) they fall: the normal leans to +y.
    CHECK(b.at(7, 3) == tspace::encode_rgb8(glm::normalize(glm::vec3(0.0f, 4.0f * 10.0f / 255.0f, 1.0f))));
    REQUIRE(nm(dir, "from-height '" TSPACE_TEST_DATA "/height_ramp8.png' '" + (dir / "w.png") + "' --wrap").exit_code == 0);
    const Png8 w = read_png(dir / "w.png");
    CHECK(w.at(0, 0).g < 128);  // wrapped: row 0's upper neighbour is the last (highest) row
}

TEST_CASE("normalmap failures: one line on stderr, non-zero exit, no output file") {
    test::TempDir dir;
    const std::string out = dir / "out.png";
    const std::string not_png = dir.file("x.png", "this is not a png");
    const std::string cases[] = {
        "check '" + (dir / "missing.png") + "'",
        "convert '" + not_png + "' '" + out + "'",
        "convert '" + kHelmet + "' '" + out + "' --to bc7",
        "from-height '" + kHelmet + "' '" + out + "'",                       // RGB is not a height map
        "from-height '" TSPACE_TEST_DATA "/height_ramp8.png' '" + out + "' --strength lots",
        "from-height '" TSPACE_TEST_DATA "/height_ramp8.png' '" + (dir / "no/dir/out.png") + "'",
        "convert '" + kHelmet + "'",
        "frobnicate",
        "",
    };
    for (const std::string& c : cases) {
        CAPTURE(c);
        const Run r = nm(dir, c);
        CHECK(r.exit_code != 0);
        CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
        CHECK(r.err.rfind("tspace: ", 0) == 0);
        CHECK(dir.entries_starting("out.png") == 0);  // neither the output nor a temporary of it
    }
    CHECK(nm(dir, "check '" + (dir / "missing.png") + "'").err == "tspace: " + (dir / "missing.png") + ": cannot open file\n");
    // An empty name is refused, not skipped (OUT would have become IN).
    CHECK(nm(dir, "convert '' '" + kHelmet + "' '" + out + "'").err == "tspace: an empty argument (a file name that came out empty?)\n");
    // A write that finds no room (a file-size limit: EFBIG past it): the reason, and no file. stb's own file
    // writer checks no write: until session 28 the PNG cut short was renamed into place and the run exited 0.
    const Run limited =
        test::run_process(dir, "/bin/sh", "-c \"ulimit -f 8; exec '" TSPACE_CLI "' normalmap convert '" + kHelmet + "' '" + out + "'\"");
    CHECK(limited.exit_code == 1);
    CHECK(limited.err == "tspace: " + out + ": cannot write PNG (" + std::strerror(EFBIG) + ")\n");
    CHECK(dir.entries_starting("out.png") == 0);
    CHECK(nm(dir, "convert '" + kHelmet + "' '" + out + "'").exit_code == 0);  // without the limit: written
    CHECK(std::filesystem::file_size(out) > 8192);
    std::filesystem::remove(out);
    // A value option given twice is refused, not the last one taken.
    CHECK(nm(dir, "convert '" + kHelmet + "' '" + out + "' --to rg --to oct").err == "tspace: --to given twice ('rg', then 'oct')\n");
    CHECK(nm(dir, "from-height '" TSPACE_TEST_DATA "/height_ramp8.png' '" + out + "' --strength 2 --strength 3").err ==
          "tspace: --strength given twice ('2', then '3')\n");
    CHECK(nm(dir, "check '" + kHelmet + "' --from rgb --from oct").err == "tspace: --from given twice ('rgb', then 'oct')\n");
    CHECK(dir.entries_starting("out.png") == 0);
}

TEST_CASE("normalmap output paths: named .png, not a directory, and from-height never over its input") {
    test::TempDir dir;
    struct Case { std::string args, message; };
    const std::string heights = dir / "heights.png";
    std::filesystem::copy_file(TSPACE_TEST_DATA "/height_ramp8.png", heights);
    const std::string before = test::slurp(heights);
    const Case cases[] = {
        // stb writes PNG bytes whatever the name: a .jpg holding them would mislead the next tool.
        {"convert '" + kHelmet + "' '" + (dir / "out.jpg") + "'", "tspace: " + (dir / "out.jpg") + ": the output is written as PNG; name it .png\n"},
        {"from-height '" + heights + "' '" + (dir / "out.tga") + "'", "tspace: " + (dir / "out.tga") + ": the output is written as PNG; name it .png\n"},
        {"from-height '" + heights + "' '" + heights + "'", "tspace: " + heights + ": is the input file and would be overwritten\n"},
        {"convert '" + kHelmet + "' '" + (dir / "sub.png") + "'", "tspace: " + (dir / "sub.png") + ": is a directory (give a file name)\n"},
        {"check '" + dir.path.string() + "'", "tspace: " + dir.path.string() + ": is a directory, not a PNG\n"},
    };
    std::filesystem::create_directory(dir / "sub.png");
    for (const Case& c : cases) {
        CAPTURE(c.args);
        const Run r = nm(dir, c.args);
        CHECK(r.exit_code != 0);
        CHECK(r.err == c.message);
    }
    CHECK_FALSE(std::filesystem::exists(dir / "out.jpg"));
    CHECK_FALSE(std::filesystem::exists(dir / "out.tga"));
    CHECK(test::slurp(heights) == before);
    CHECK(std::filesystem::is_empty(dir / "sub.png"));
    // A conversion may run in place (a temporary file renamed over it) and gives what it gives elsewhere;
    // the extension is read without case.
    const std::string map = dir / "map.PNG";
    std::filesystem::copy_file(kHelmet, map);
    REQUIRE(nm(dir, "convert '" + kHelmet + "' '" + (dir / "flipped.png") + "' --flip-green").exit_code == 0);
    REQUIRE(nm(dir, "convert '" + map + "' '" + map + "' --flip-green").exit_code == 0);
    CHECK(test::slurp(map) == test::slurp(dir / "flipped.png"));
    const Png8 original = read_png(kHelmet), flipped = read_png(map);
    CHECK(flipped.at(100, 200).g == 255 - original.at(100, 200).g);
}

TEST_CASE("normalmap reads PNG only, by its signature, whatever the name: other formats never reach stb") {
    // stb_image guesses the format from the bytes, and its other decoders are not safe on untrusted files: in
    // Debian's libstb0 (git 2022-09-08) a JPEG whose Huffman table declares 272 codes makes
    // stbi__build_huffman write past its 257-entry array (UBSan; fuzz/regressions/normalmap_cli holds it).
    // Until session 29 this file, named .png, went to that decoder.
    test::TempDir dir;
    std::string dht = std::string("\xff\xd8\xff\xc4\x01\x23\x00", 7) + std::string(16, '\x11');
    for (int code = 0; code < 272; ++code) dht += char(code & 0xff);
    dht += "\xff\xd9";
    struct Case { std::string name, bytes, why; };
    const Case cases[] = {
        {"huffman.png", dht, "not a PNG file (it starts as a JPEG does); normalmap reads PNG only"},
        {"anim.png", "GIF89a\x01\x00\x01\x00\x80\x00\x00", "not a PNG file (it starts as a GIF does); normalmap reads PNG only"},
        {"bitmap.png", "BM\x3a\x00\x00\x00\x00\x00", "not a PNG file (it starts as a BMP does); normalmap reads PNG only"},
        {"layers.png", "8BPS\x00\x01\x00\x00\x00\x00", "not a PNG file (it starts as a Photoshop file does); normalmap reads PNG only"},
        {"sky.png", "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n", "not a PNG file (it starts as a Radiance HDR does); normalmap reads PNG only"},
        {"tiff.png", std::string("II*\0\x08\0\0\0", 8), "not a PNG file (it starts as a TIFF does); normalmap reads PNG only"},
        {"tiff_be.png", std::string("MM\0*\0\0\0\x08", 8), "not a PNG file (it starts as a TIFF does); normalmap reads PNG only"},
        {"exr.png", std::string("\x76\x2f\x31\x01\x02\0\0\0", 8), "not a PNG file (it starts as an OpenEXR does); normalmap reads PNG only"},
        {"webp.png", std::string("RIFF\x24\0\0\0WEBPVP8 ", 16), "not a PNG file (it starts as a WebP does); normalmap reads PNG only"},
        {"rgbe.png", "#?RGBE\n", "not a PNG file (it starts as a Radiance HDR does); normalmap reads PNG only"},
        {"targa.png", std::string("\x00\x00\x02\x00\x00\x00\x00\x00\x00\x00\x00\x00\x02\x00\x02\x00\x18\x00", 18) + std::string(12, '\x7f'),
         "not a PNG file (no PNG signature); normalmap reads PNG only"},
        {"short.png", "\x89PNG", "not a PNG file (shorter than a PNG signature); normalmap reads PNG only"},
        {"empty.png", "", "not a PNG file (shorter than a PNG signature); normalmap reads PNG only"},
        {"headless.png", std::string("\x89PNG\r\n\x1a\n\x00\x00\x00\x00IEND\xae\x42\x60\x82", 20), "not a readable PNG (no IHDR chunk first)"},
        {"signature.png", std::string("\x89PNG\r\n\x1a\n", 8), "not a readable PNG (no IHDR chunk first)"},
    };
    // stb names an unknown critical chunk by its four bytes, which the file chooses: shown escaped, one line.
    std::string chunked = png_bytes(1, 1, 8, 0, std::string(2, '\0'));
    chunked.insert(33, std::string("\0\0\0\0A\nB\x01\0\0\0\0", 12));
    const std::string out = dir / "out.png";
    const Run odd_chunk = nm(dir, "check '" + dir.file("chunk.png", chunked) + "'");
    CHECK(odd_chunk.err == "tspace: " + (dir / "chunk.png") + ": not a readable PNG (A\\x0aB\\x01 PNG chunk not known)\n");
    for (const Case& c : cases) {
        CAPTURE(c.name);
        const std::string in = dir.file(c.name, c.bytes);
        for (const std::string& args : {"check '" + in + "'", "convert '" + in + "' '" + out + "'", "from-height '" + in + "' '" + out + "'"}) {
            const Run r = nm(dir, args);
            CHECK(r.exit_code == 1);
            CHECK(r.err == "tspace: " + in + ": " + c.why + "\n");
            CHECK(dir.entries_starting("out.png") == 0);
        }
    }
    // Bytes that are a PNG are read whatever the name says.
    std::filesystem::copy_file(TSPACE_TEST_DATA "/height_ramp8.png", dir / "ramp.jpg");
    CHECK(nm(dir, "from-height '" + (dir / "ramp.jpg") + "' '" + out + "'").exit_code == 0);
    CHECK(read_png(out).w == 16);
}

TEST_CASE("normalmap refuses a map larger than 16384 x 16384 texels before decoding it, from its IHDR") {
    // A few hundred bytes of PNG can declare any size; stb would try to allocate what they declare.
    test::TempDir dir;
    const std::string row(1, '\0');
    const std::string bomb = dir.file("bomb.png", png_bytes(40000, 40000, 8, 2, row));
    const std::string tall = dir.file("tall.png", png_bytes(1, 16384u * 16384u + 1u, 8, 0, row));
    const std::string wide = dir.file("wide.png", png_bytes(4294967295u, 4294967295u, 16, 6, row));
    CHECK(nm(dir, "check '" + bomb + "'").err == "tspace: " + bomb + ": 40000 x 40000 texels, more than normalmap reads (16384 x 16384)\n");
    CHECK(nm(dir, "convert '" + tall + "' '" + (dir / "out.png") + "'").err ==
          "tspace: " + tall + ": 1 x 268435457 texels, more than normalmap reads (16384 x 16384)\n");
    CHECK(nm(dir, "from-height '" + wide + "' '" + (dir / "out.png") + "'").err ==
          "tspace: " + wide + ": 4294967295 x 4294967295 texels, more than normalmap reads (16384 x 16384)\n");
    // At the limit the map goes to the decoder, which finds one row where 16384 were declared; and files cut
    // off inside the IHDR and inside the image data.
    const std::string full = dir.file("full.png", png_bytes(16384, 16384, 8, 0, row));
    CHECK(nm(dir, "from-height '" + full + "' '" + (dir / "out.png") + "'").err ==
          "tspace: " + full + ": not a readable PNG (not enough pixels)\n");
    const std::string ramp8 = test::slurp(TSPACE_TEST_DATA "/height_ramp8.png");
    const std::string in_ihdr = dir.file("in_ihdr.png", ramp8.substr(0, 30)), in_idat = dir.file("in_idat.png", ramp8.substr(0, 50));
    CHECK(nm(dir, "check '" + in_ihdr + "'").err == "tspace: " + in_ihdr + ": not a readable PNG (cut off inside its IHDR chunk)\n");
    CHECK(nm(dir, "check '" + in_idat + "'").err ==
          "tspace: " + in_idat + ": not a readable PNG (cut off: its IDAT chunk at byte 33 declares 36 bytes, past the end of the file)\n");
    // A chunk that declares more than the file holds is refused before stb grows a buffer to its length (an
    // IDAT of 829320992 bytes in 123 made the fuzz target allocate it); a file without IEND, which stb refused
    // with an empty reason, is named as cut off; a chunk whose name starts with a 0 byte still leaves stb's
    // reason empty.
    std::string huge_idat = ramp8.substr(0, ramp8.size() - 12) + std::string("\x31\x6e\x6f\x20IDAT\0\0\0\0", 12);
    const std::string claims = dir.file("claims.png", huge_idat);
    CHECK(nm(dir, "check '" + claims + "'").err == "tspace: " + claims + ": not a readable PNG (cut off: its IDAT chunk at byte " +
                                                       std::to_string(ramp8.size() - 12) + " declares 829320992 bytes, past the end of the file)\n");
    const std::string no_end = dir.file("no_end.png", ramp8.substr(0, ramp8.size() - 12));
    CHECK(nm(dir, "check '" + no_end + "'").err == "tspace: " + no_end + ": not a readable PNG (cut off: the file ends before its IEND chunk)\n");
    std::string nul_chunk = png_bytes(1, 1, 8, 0, std::string(2, '\0'));
    nul_chunk.insert(33, std::string("\0\0\0\0\0ABC\0\0\0\0", 12));
    const std::string nul = dir.file("nul.png", nul_chunk);
    CHECK(nm(dir, "check '" + nul + "'").err == "tspace: " + nul + ": not a readable PNG (truncated, corrupt, or a kind of PNG stb does not decode)\n");
    CHECK(dir.entries_starting("out.png") == 0);
    // A real PNG built by png_bytes reads as what it holds: a 2 x 1 grey ramp 0, 255 leans -x.
    const std::string ramp = dir.file("ramp.png", png_bytes(2, 1, 8, 0, std::string("\0\0\xff", 3)));
    REQUIRE(nm(dir, "from-height '" + ramp + "' '" + (dir / "out.png") + "'").exit_code == 0);
    const Png8 n = read_png(dir / "out.png");
    CHECK(n.w == 2);
    CHECK(n.at(0, 0).r < 128);
}

TEST_CASE("normalmap: a palette map reads its colours, and an index past its palette is refused, not read") {
    // stb reads an index past the PLTE from an uninitialised stack array (stbi__parse_png_file's
    // palette[1024]): until session 29 the process's memory went into the converted map (fuzz_normalmap_cli's
    // finding). The map is now decoded with the palette filled out twice, and texels that differ are refused.
    test::TempDir dir;
    const std::string palette("\x0a\x14\x1e\xc8\x64\x32", 6);  // (10, 20, 30), (200, 100, 50)
    const std::string good = dir.file("good.png", png_bytes(3, 1, 8, 3, std::string("\0\0\1\0", 4), palette));
    const std::string bad = dir.file("bad.png", png_bytes(3, 1, 8, 3, std::string("\0\0\1\5", 4), palette));
    const std::string packed = dir.file("packed.png", png_bytes(3, 1, 2, 3, std::string("\0\x1c", 2), palette));  // 2-bit 0, 1, 3
    const std::string out = dir / "out.png";
    REQUIRE(nm(dir, "convert '" + good + "' '" + out + "' --flip-green").exit_code == 0);
    const Png8 flipped = read_png(out);
    CHECK(flipped.at(0, 0) == tspace::RGB8{10, 235, 30});
    CHECK(flipped.at(1, 0) == tspace::RGB8{200, 155, 50});
    CHECK(flipped.at(2, 0) == tspace::RGB8{10, 235, 30});
    std::filesystem::remove(out);
    for (const auto& [map, where] : {std::pair{bad, "(2, 0)"}, std::pair{packed, "(2, 0)"}})
        for (const std::string& args : {"check '" + map + "'", "convert '" + map + "' '" + out + "'"}) {
            CAPTURE(args);
            const Run r = nm(dir, args);
            CHECK(r.exit_code == 1);
            CHECK(r.err == "tspace: " + map + ": texel " + where + " indexes past the palette's 2 colours\n");
            CHECK(dir.entries_starting("out.png") == 0);
        }
}

TEST_CASE("normalmap reads every bit depth PNG allows with each colour type, and refuses the combinations it forbids") {
    // PNG specification 11.2.2, Table 11.1. stb takes RGB, grey + alpha and RGBA at 1, 2 and 4 bits as well,
    // and leaves part of its output uninitialised for them: a 90 x 1 RGB map at 2 bits (fuzz_normalmap_cli's
    // finding, fuzz/regressions/normalmap_cli) converted to other bytes under another MALLOC_PERTURB_.
    test::TempDir dir;
    const std::string out = dir / "out.png";
    struct Kind {
        int colour, channels;  // the file's channels; a palette decodes to RGB
        std::vector<int> allowed;
        std::string phrase;
    };
    const std::vector<Kind> kinds = {
        {0, 1, {1, 2, 4, 8, 16}, "grey is 1, 2, 4, 8 or 16 bits"},
        {2, 3, {8, 16}, "RGB is 8 or 16 bits"},
        {3, 1, {1, 2, 4, 8}, "a palette is 1, 2, 4 or 8 bits"},
        {4, 2, {8, 16}, "grey + alpha is 8 or 16 bits"},
        {6, 4, {8, 16}, "RGBA is 8 or 16 bits"},
    };
    const std::string palette(3 * 256, '\x80');
    for (const Kind& k : kinds)
        for (int bits : {1, 2, 4, 8, 16, 0, 3, 32}) {
            CAPTURE(k.colour);
            CAPTURE(bits);
            // 5 x 2 texels of zero samples, each row led by filter byte 0.
            const std::size_t row_bytes = (std::size_t(5 * k.channels * bits) + 7) / 8;
            const std::string rows = std::string(2 * (row_bytes + 1), '\0');
            const std::string in = dir.file("kind.png", png_bytes(5, 2, bits, k.colour, rows, k.colour == 3 ? palette.substr(0, 3u << std::min(bits, 8)) : ""));
            const bool allowed = std::find(k.allowed.begin(), k.allowed.end(), bits) != k.allowed.end();
            const int decoded = k.colour == 3 ? 3 : k.channels;
            const Run r = nm(dir, "check '" + in + "'" + (decoded == 2 ? " --from rg" : ""));
            if (allowed && decoded == 1) {
                CHECK(r.err == "tspace: " + in + ": check reads RGB normal maps (this one has 1 channel; a two-channel map: --from rg or oct)\n");
            } else if (allowed) {
                CHECK(r.exit_code == 0);
                CHECK(r.out.find("size: 5 x 2, " + std::to_string(decoded) + " channels, " + (bits == 16 ? "16" : "8") + "-bit\n") !=
                      std::string::npos);
            }
            if (allowed && decoded <= 2) {  // a height map: its normals at its depth
                REQUIRE(nm(dir, "from-height '" + in + "' '" + out + "'").exit_code == 0);
                int w = 0, h = 0, n = 0;
                CHECK(stbi_info(out.c_str(), &w, &h, &n) == 1);
                CHECK(w == 5);
                CHECK(h == 2);
                CHECK(n == 3);
                CHECK(stbi_is_16_bit(out.c_str()) == (bits == 16));
                std::filesystem::remove(out);
            }
            if (!allowed) {
                CHECK(r.exit_code == 1);
                CHECK(r.err == "tspace: " + in + ": not a readable PNG (bit depth " + std::to_string(bits) + " with colour type " +
                                   std::to_string(k.colour) + ", which PNG does not allow: " + k.phrase + ")\n");
                for (const std::string& args : {"convert '" + in + "' '" + out + "' --flip-green", "from-height '" + in + "' '" + out + "'"})
                    CHECK(nm(dir, args).err == r.err);
                CHECK(dir.entries_starting("out.png") == 0);
            }
        }
    // Colour types PNG does not define, whatever the depth.
    for (int colour : {1, 5, 7, 255}) {
        CAPTURE(colour);
        const std::string in = dir.file("kind.png", png_bytes(5, 2, 8, colour, std::string(2 * 6, '\0')));
        CHECK(nm(dir, "check '" + in + "'").err ==
              "tspace: " + in + ": not a readable PNG (colour type " + std::to_string(colour) + ", which PNG does not define)\n");
    }
    // The fuzz finding itself: 90 x 1 RGB at 2 bits.
    const std::string found = TSPACE_SOURCE_DIR "/fuzz/regressions/normalmap_cli/rgb_depth_2.png";
    const Run r = nm(dir, "convert '" + found + "' '" + out + "' --flip-green");
    CHECK(r.err == "tspace: " + found + ": not a readable PNG (bit depth 2 with colour type 2, which PNG does not allow: RGB is 8 or 16 bits)\n");
    CHECK(dir.entries_starting("out.png") == 0);
}

TEST_CASE("normalmap refuses image data zlib cannot inflate, where stb would copy bytes it never wrote into the map") {
    // stb decodes deflate's undefined distance codes 30 and 31 as a distance of 0 and copies its own unwritten
    // output (fuzz_normalmap_cli, session 30). A hand-made stream for a 2 x 1 grey map: a fixed-Huffman block
    // (RFC 1951, 3.2.6) of literal 0 (the filter byte), a match of length 3 at distance code 30, end of block.
    std::string stream = "\x78\x01";  // zlib header: deflate, 32K window, no dictionary (RFC 1950)
    std::uint32_t bits = 0;
    int count = 0;
    const auto put = [&](std::uint32_t value, int n, bool huffman) {  // Huffman codes go most significant bit first
        for (int i = 0; i < n; ++i) {
            const std::uint32_t bit = huffman ? value >> (n - 1 - i) & 1 : value >> i & 1;
            bits |= bit << count;
            if (++count == 8) stream += char(bits), bits = 0, count = 0;
        }
    };
    put(1, 1, false);        // BFINAL
    put(1, 2, false);        // BTYPE 01: fixed Huffman codes
    put(0x30, 8, true);      // literal 0: 00110000
    put(0x01, 7, true);      // length code 257 (length 3): 0000001
    put(30, 5, true);        // distance code 30: 11110
    put(0x00, 7, true);      // end of block, 256: 0000000
    put(0, 8 - count, false);
    stream += std::string(4, '\0');  // an Adler-32 zlib never reaches
    test::TempDir dir;
    const std::string out = dir / "out.png";
    const std::string rows = std::string("\0\x40\xc0", 3), whole = zlib_stream(rows);
    struct Case {
        std::string name, stream, why;
    };
    const std::string no_header = "its image data does not start with a zlib header for deflate (RFC 1950)";
    const std::vector<Case> cases = {
        {"distance30.png", stream, "its image data is not deflate data zlib can read: invalid distance code"},
        {"short.png", whole.substr(0, whole.size() - 6), "its image data ends inside its deflate stream"},
        {"check_bits.png", "\x78\x02" + whole.substr(2), no_header},  // 0x7802 is not a multiple of 31
        {"dictionary.png", "\x78\x20" + whole.substr(2), no_header},  // a preset dictionary: 0x7820 = 31 * 992
        {"method.png", "\x79\x18" + whole.substr(2), no_header},      // compression method 9: 0x7918 = 31 * 1000
        {"window.png", "\x88\x1c" + whole.substr(2), no_header},      // a 64 KiB window: 0x881c = 31 * 1124
        {"one_byte.png", "\x78", no_header},
    };
    for (const Case& c : cases) {
        CAPTURE(c.name);
        const std::string in = dir.file(c.name, png_chunks(2, 1, 8, 0, {c.stream}));
        for (const std::string& args : {"check '" + in + "' --from rg", "from-height '" + in + "' '" + out + "'"}) {
            const Run r = nm(dir, args);
            CHECK(r.exit_code == 1);
            CHECK(r.err == "tspace: " + in + ": not a readable PNG (" + c.why + ")\n");
            CHECK(dir.entries_starting("out.png") == 0);
        }
    }
    // One stream split over IDAT chunks anywhere, down to a byte each and with empty ones between, is one
    // stream. The 2 x 1 ramp 64 -> 192: central differences clamped at the edge give the slope
    // (192 - 64) / 255 / 2 = 0.251 at both texels, n = (-0.251, 0, 1) / 1.031 = (-0.2434, 0, 0.9699), codes
    // round((n + 1) / 2 * 255) = (96, 128, 251).
    std::vector<std::string> bytewise;
    for (char b : whole) bytewise.push_back(std::string(1, b)), bytewise.push_back("");
    const std::string split = dir.file("split.png", png_chunks(2, 1, 8, 0, bytewise));
    REQUIRE(nm(dir, "from-height '" + split + "' '" + out + "'").exit_code == 0);
    const Png8 normals = read_png(out);
    CHECK(normals.at(0, 0) == tspace::RGB8{96, 128, 251});
    CHECK(normals.at(1, 0) == tspace::RGB8{96, 128, 251});
    // A wrong Adler-32, or one cut off, is read past, as stb reads past it and every chunk CRC: the same map.
    std::string bad_check = whole;
    bad_check.back() = char(bad_check.back() ^ 1);
    for (const std::string& data : {bad_check, whole.substr(0, whole.size() - 2), whole.substr(0, whole.size() - 4)}) {
        std::filesystem::remove(out);
        REQUIRE(nm(dir, "from-height '" + dir.file("check.png", png_chunks(2, 1, 8, 0, {data})) + "' '" + out + "'").exit_code == 0);
        CHECK(read_png(out).at(1, 0) == tspace::RGB8{96, 128, 251});
    }
}
