// tspace normalmap: convert, from-height and check for PNG normal maps (stb from Debian's libstb-dev).
//   tspace normalmap convert IN.png OUT.png [--from rgb|rg|oct] [--to rgb|rg|oct] [--flip-green]
//   tspace normalmap from-height IN.png OUT.png [--strength S] [--wrap] [--sobel]   (OUT at IN's depth)
//   tspace normalmap check IN.png [--from rgb|rg|oct]
// Same discipline as the rest of the CLI: one line on stderr, non-zero exit, no partial output file.
#include "normalmap.hpp"

#include "args.hpp"

#include <tspace/encode.hpp>
#include <tspace/output_file.hpp>

#include <stb_image.h>
#include <stb_image_write.h>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <initializer_list>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace {

using tspace_cli::CliError;  // the CLI's one error type: exit code and the line for stderr

// A PNG as floats in [0, 1], channels as stored (1-4), 8- or 16-bit.
struct Picture {
    int width = 0, height = 0, channels = 0, bits = 8;
    std::vector<float> v;
    float at(int x, int y, int c) const { return v[(std::size_t(y) * std::size_t(width) + std::size_t(x)) * std::size_t(channels) + std::size_t(c)]; }
};

// What a file's first bytes say it is, for the message when it is not a PNG.
std::string image_kind(const unsigned char* b, std::size_t n) {
    const auto starts = [&](const char* magic, std::size_t len) { return n >= len && std::memcmp(b, magic, len) == 0; };
    if (starts("\xff\xd8\xff", 3)) return "it starts as a JPEG does";
    if (starts("GIF8", 4)) return "it starts as a GIF does";
    if (starts("BM", 2)) return "it starts as a BMP does";
    if (starts("8BPS", 4)) return "it starts as a Photoshop file does";
    if (starts("#?RADIANCE", 10) || starts("#?RGBE", 6)) return "it starts as a Radiance HDR does";
    if (starts("II*\0", 4) || starts("MM\0*", 4)) return "it starts as a TIFF does";
    if (starts("\x76\x2f\x31\x01", 4)) return "it starts as an OpenEXR does";
    if (n >= 12 && starts("RIFF", 4) && std::memcmp(b + 8, "WEBP", 4) == 0) return "it starts as a WebP does";
    return n < 8 ? "shorter than a PNG signature" : "no PNG signature";
}

// n bytes the file chose (a chunk's name, or stb's reason naming one), for a one-line message: outside
// printable ASCII each is written as \xNN.
std::string printable(const char* text, std::size_t n) {
    std::string shown;
    for (std::size_t i = 0; i < n; ++i) {
        const unsigned char b = static_cast<unsigned char>(text[i]);
        if (b >= 0x20 && b < 0x7f) {
            shown += text[i];
        } else {
            char hex[5];
            std::snprintf(hex, sizeof hex, "\\x%02x", b);
            shown += hex;
        }
    }
    return shown;
}

// Why stb refused a file, in its words; where it left none (it names an unknown chunk by its four bytes,
// "XXXX PNG chunk not known", and a first byte 0 leaves the string empty), what the refusal can be.
std::string stb_reason() {
    const char* reason = stbi_failure_reason();
    if (!reason || !*reason) return "truncated, corrupt, or a kind of PNG stb does not decode";
    return printable(reason, std::strlen(reason));
}

// PNG's bytes as the specification lays them out: the signature (5.2), numbers big-endian (7.1), a chunk as
// length, type, data and the CRC of type and data (5.3, zlib's crc32).
constexpr unsigned char kPngSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
std::uint32_t big_endian32(const std::vector<unsigned char>& b, std::size_t at) {
    return std::uint32_t(b[at]) << 24 | std::uint32_t(b[at + 1]) << 16 | std::uint32_t(b[at + 2]) << 8 | b[at + 3];
}
void put_big_endian32(std::vector<unsigned char>& to, std::uint32_t v) {
    for (int shift = 24; shift >= 0; shift -= 8) to.push_back(static_cast<unsigned char>(v >> shift));
}
void put_chunk(std::vector<unsigned char>& png, const char (&type)[5], const std::vector<unsigned char>& data) {
    put_big_endian32(png, std::uint32_t(data.size()));
    const std::size_t start = png.size();
    png.insert(png.end(), type, type + 4);
    png.insert(png.end(), data.begin(), data.end());
    put_big_endian32(png, std::uint32_t(crc32(0, png.data() + start, uInt(png.size() - start))));
}

// A file that is not a PNG stb reads, as the refusal says it.
CliError unreadable(const std::string& path, const std::string& why) { return CliError{1, path + ": not a readable PNG (" + why + ")"}; }

// "1 channel", "3 channels": for messages.
std::string channel_count(int n) { return std::to_string(n) + (n == 1 ? " channel" : " channels"); }

// The most texels a map may have: a float per channel of each is held (4 GiB for RGBA at the limit), and a
// few hundred bytes of PNG can declare far more than fits in memory.
constexpr std::uint64_t kMaxTexels = std::uint64_t(16384) * 16384;

// The PNG in `bytes` decoded by stb, each sample in [0, 1].
Picture decode_png(const std::string& path, const std::vector<unsigned char>& bytes) {
    Picture p;
    const unsigned char* const data = bytes.data();
    const int size = int(bytes.size());
    const auto decode = [&](auto* texels, float max) {
        std::unique_ptr<std::remove_pointer_t<decltype(texels)>, void (*)(void*)> owned(texels, stbi_image_free);
        if (!texels) throw unreadable(path, stb_reason());
        p.v.resize(std::size_t(p.width) * std::size_t(p.height) * std::size_t(p.channels));
        for (std::size_t i = 0; i < p.v.size(); ++i) p.v[i] = float(texels[i]) / max;
    };
    if (stbi_is_16_bit_from_memory(data, size)) {
        p.bits = 16;
        decode(stbi_load_16_from_memory(data, size, &p.width, &p.height, &p.channels, 0), 65535.0f);
    } else {
        decode(stbi_load_from_memory(data, size, &p.width, &p.height, &p.channels, 0), 255.0f);
    }
    return p;
}

// What load_png needs from the chunk list (PNG specification 5.3), read in one walk. `bytes` begin with a
// signature and a whole IHDR.
struct PngChunks {
    // Not empty where the file is cut off before its IEND chunk (5.6): a chunk whose declared length runs past
    // the end of the file, or no IEND. stb would first grow its buffer to what an IDAT declares (up to 2^31
    // bytes) before finding the data missing, and without IEND it says nothing.
    std::string cut_off;
    // Where a palette image's PLTE chunk starts (its length field; the last before the first IDAT, as stb
    // takes it), or 0: not a palette image, or one stb refuses anyway (no PLTE, a length not 3 per colour, a
    // tRNS before it or longer than it: filled out, the palette would let that tRNS through). 11.2.3, 11.3.2.1.
    std::size_t palette = 0;
    // Where each IDAT chunk's data starts and how long it is, in file order: stb inflates their concatenation.
    std::vector<std::pair<std::size_t, std::size_t>> image_data;
};
PngChunks walk_chunks(const std::vector<unsigned char>& bytes) {
    PngChunks r;
    bool indexed = bytes[25] == 3, before_idat = true;  // colour type 3: indexed
    for (std::size_t at = 8; at + 8 <= bytes.size();) {
        const std::uint32_t length = big_endian32(bytes, at);
        const char* type = reinterpret_cast<const char*>(&bytes[at + 4]);
        if (length > bytes.size() - at - 8 || bytes.size() - at - 8 - length < 4) {
            r.cut_off = "cut off: its " + printable(type, 4) + " chunk at byte " + std::to_string(at) + " declares " +
                        std::to_string(length) + " bytes, past the end of the file";
            return r;
        }
        if (std::memcmp(type, "IEND", 4) == 0) {
            if (!indexed || before_idat) r.palette = 0;
            return r;
        }
        if (std::memcmp(type, "IDAT", 4) == 0) {
            before_idat = false;
            r.image_data.emplace_back(at + 8, length);
        }
        if (indexed && before_idat && std::memcmp(type, "PLTE", 4) == 0) {
            if (length % 3)
                indexed = false;
            else
                r.palette = at;
        }
        if (indexed && before_idat && std::memcmp(type, "tRNS", 4) == 0 && (!r.palette || length > big_endian32(bytes, r.palette) / 3))
            indexed = false;
        at += 12 + std::size_t(length);
    }
    r.cut_off = "cut off: the file ends before its IEND chunk";
    return r;
}

// Empty if the IDAT chunks hold a zlib stream (RFC 1950) whose deflate data (RFC 1951) zlib inflates to its
// end, else why not. stb's inflater decodes a distance code of 30 or 31, which deflate does not define, as a
// distance of 0 and copies the output byte it has not yet written (stb_image.h, stbi__parse_huffman_block,
// with stbi__zdist_base's trailing zeros): the heap reached the map (fuzz_normalmap_cli, session 30). zlib,
// the inflater libpng uses, refuses such data and any other it cannot inflate. Each IDAT is
// inflated here into a scratch block that is then dropped. Like stb, this neither checks nor needs the
// stream's Adler-32 (nor the chunks' CRCs): a map whose checksums alone are wrong or cut off reads as before.
std::string zlib_problem(const std::vector<unsigned char>& bytes, const PngChunks& chunks) {
    // The two header bytes, wherever the chunks split them: deflate, a window of at most 32 KiB, no preset
    // dictionary, and a check that makes them a multiple of 31.
    unsigned char header[2];
    std::size_t got = 0;
    for (const auto& [at, length] : chunks.image_data)
        for (std::size_t i = 0; i < length && got < 2; ++i) header[got++] = bytes[at + i];
    if (got < 2 || (header[0] & 0x0f) != 8 || header[0] >> 4 > 7 || (header[1] & 0x20) || (header[0] * 256 + header[1]) % 31)
        return "its image data does not start with a zlib header for deflate (RFC 1950)";
    z_stream z{};
    if (inflateInit2(&z, -15) != Z_OK) return "zlib could not start";  // raw deflate: the header is read above
    unsigned char scratch[1 << 16];
    int status = Z_OK;
    std::size_t skip = 2;
    for (const auto& [at, length] : chunks.image_data) {
        const std::size_t skipped = std::min(skip, length);
        skip -= skipped;
        z.next_in = const_cast<Bytef*>(bytes.data() + at + skipped);
        z.avail_in = uInt(length - skipped);
        while (status == Z_OK && z.avail_in > 0) {
            z.next_out = scratch;
            z.avail_out = sizeof scratch;
            status = inflate(&z, Z_NO_FLUSH);
            if (status == Z_BUF_ERROR && z.avail_in == 0) status = Z_OK;  // no progress possible until the next chunk
        }
        if (status != Z_OK) break;
    }
    // The input is all given: what zlib still holds comes out, up to the final block's end or a stall.
    while (status == Z_OK) {
        z.next_out = scratch;
        z.avail_out = sizeof scratch;
        status = inflate(&z, Z_NO_FLUSH);
        if (status == Z_OK && z.avail_out == sizeof scratch) status = Z_BUF_ERROR;
    }
    const std::string why = status == Z_STREAM_END ? ""
                            : status == Z_BUF_ERROR ? "its image data ends inside its deflate stream"
                                                    : "its image data is not deflate data zlib can read: " +
                                                          std::string(z.msg ? z.msg : zError(status));
    inflateEnd(&z);
    return why;
}

// The PNG with the PLTE chunk at `palette` filled out to every index its bit depth can hold (1 << depth, at
// most 256), the new colours `fill` in each channel and the chunk's CRC recomputed; empty where there is
// nothing to fill.
std::vector<unsigned char> padded_palette(const std::vector<unsigned char>& bytes, std::size_t palette, unsigned char fill) {
    const unsigned depth = bytes[24];
    if (!palette || depth > 8) return {};
    const std::size_t length = big_endian32(bytes, palette), wanted = 3 * (std::size_t(1) << depth);
    if (length >= wanted) return {};
    std::vector<unsigned char> colours(bytes.begin() + std::ptrdiff_t(palette + 8), bytes.begin() + std::ptrdiff_t(palette + 8 + length));
    colours.resize(wanted, fill);
    std::vector<unsigned char> out(bytes.begin(), bytes.begin() + std::ptrdiff_t(palette));
    put_chunk(out, "PLTE", colours);
    out.insert(out.end(), bytes.begin() + std::ptrdiff_t(palette + 12 + length), bytes.end());
    return out;
}

// The bit depths PNG allows with each colour type (PNG specification, 11.2.2, Table 11.1): bit d of `depths`
// set where depth d is allowed, and the rule as a message says it; no rule for a colour type PNG does not
// define. stb checks less: it takes RGB, grey + alpha and RGBA at 1, 2 and 4 bits, and then leaves part of its
// output uninitialised (Debian's libstb0, session 30: a 90 x 1 RGB map at 2 bits converted to other bytes
// under another MALLOC_PERTURB_), so the heap would reach the map.
struct ColourType {
    std::uint32_t depths;
    const char* rule;
};
ColourType colour_type(unsigned type) {
    constexpr std::uint32_t low = 1u << 1 | 1u << 2 | 1u << 4, full = 1u << 8 | 1u << 16;
    switch (type) {
        case 0: return {low | full, "grey is 1, 2, 4, 8 or 16 bits"};
        case 2: return {full, "RGB is 8 or 16 bits"};
        case 3: return {low | 1u << 8, "a palette is 1, 2, 4 or 8 bits"};
        case 4: return {full, "grey + alpha is 8 or 16 bits"};
        case 6: return {full, "RGBA is 8 or 16 bits"};
        default: return {0, nullptr};
    }
}

// PNG only, checked by its signature before stb sees the bytes: stb_image guesses the format from the
// contents whatever the name, and its other decoders are not safe on untrusted files. Debian's libstb0
// (git 2022-09-08), fuzzed under ASan + UBSan in session 29: a crafted JPEG makes the Huffman table builder
// write past its 257-entry array (stb_image.h, stbi__build_huffman). fuzz_normalmap_cli fuzzes the PNG
// decoder through this function; what it found stb mishandles in PNGs is refused below, before stb sees it
// (bit depths PNG forbids, deflate data zlib refuses, a palette index past the PLTE).
Picture load_png(const std::string& path) {
    std::error_code fs_error;
    if (std::filesystem::is_directory(path, fs_error)) throw CliError{1, path + ": is a directory, not a PNG"};
    // The bytes read once, and every step below reads them: a file rewritten between the size check and the
    // decode cannot pass one and reach the other.
    std::vector<unsigned char> bytes;
    {
        std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"), std::fclose);
        if (!f) throw CliError{1, path + ": cannot open file"};
        unsigned char block[1 << 16];
        for (std::size_t got; (got = std::fread(block, 1, sizeof block, f.get())) > 0;) {
            if (bytes.size() + got > std::size_t(INT_MAX)) throw CliError{1, path + ": larger than 2 GiB, more than normalmap reads"};
            bytes.insert(bytes.end(), block, block + got);
        }
        if (std::ferror(f.get())) throw CliError{1, path + ": read failed (" + std::strerror(errno) + ")"};
    }
    if (bytes.size() < 8 || std::memcmp(bytes.data(), kPngSignature, 8) != 0)
        throw CliError{1, path + ": not a PNG file (" + image_kind(bytes.data(), bytes.size()) + "); normalmap reads PNG only"};
    // The size from the IHDR chunk, which must come first (PNG specification, 11.2.2): width and height
    // big-endian at bytes 16 and 20, checked before stb allocates what they declare.
    if (bytes.size() < 16 || std::memcmp(bytes.data() + 12, "IHDR", 4) != 0) throw unreadable(path, "no IHDR chunk first");
    if (bytes.size() < 33) throw unreadable(path, "cut off inside its IHDR chunk");
    const std::uint32_t width = big_endian32(bytes, 16), height = big_endian32(bytes, 20);
    const ColourType colour = colour_type(bytes[25]);
    if (!colour.rule) throw unreadable(path, "colour type " + std::to_string(bytes[25]) + ", which PNG does not define");
    if (bytes[24] > 16 || !(colour.depths >> bytes[24] & 1))
        throw unreadable(path, "bit depth " + std::to_string(bytes[24]) + " with colour type " + std::to_string(bytes[25]) +
                                   ", which PNG does not allow: " + colour.rule);
    if (std::uint64_t(width) * std::uint64_t(height) > kMaxTexels)
        throw CliError{1, path + ": " + std::to_string(width) + " x " + std::to_string(height) +
                              " texels, more than normalmap reads (16384 x 16384)"};
    const PngChunks chunks = walk_chunks(bytes);
    if (!chunks.cut_off.empty()) throw unreadable(path, chunks.cut_off);
    if (!chunks.image_data.empty())  // stb names a missing IDAT itself
        if (const std::string why = zlib_problem(bytes, chunks); !why.empty()) throw unreadable(path, why);
    const std::vector<unsigned char> padded_low = padded_palette(bytes, chunks.palette, 0x00);
    if (padded_low.empty()) return decode_png(path, bytes);
    // A palette shorter than its bit depth can index: stb reads an index past it from an uninitialised stack
    // array (stb_image.h, stbi__parse_png_file's palette[1024]), so the process's memory would end up in the
    // output map. Decoded twice, with the palette filled out by black and by white, texels that differ hold
    // such an index.
    Picture low = decode_png(path, padded_low);
    const Picture high = decode_png(path, padded_palette(bytes, chunks.palette, 0xff));
    for (std::size_t i = 0; i < low.v.size(); ++i)
        if (low.v[i] != high.v[i]) {
            const std::size_t texel = i / std::size_t(low.channels);
            throw CliError{1, path + ": texel (" + std::to_string(texel % std::size_t(low.width)) + ", " +
                                  std::to_string(texel / std::size_t(low.width)) + ") indexes past the palette's " +
                                  std::to_string(big_endian32(bytes, chunks.palette) / 3) + " colours"};
        }
    return low;
}

// An RGB PNG with 16-bit samples, as bytes (stb writes 8-bit PNGs only): samples big-endian, every row
// Paeth-filtered (PNG specification, section 9.4: normal maps are smooth, so the prediction compresses them
// well), one zlib stream in one IDAT chunk, each chunk's CRC by zlib's crc32. Empty if zlib fails.
std::vector<unsigned char> encode_png_rgb16(int width, int height, const std::vector<std::uint16_t>& rgb) {
    const std::size_t row_bytes = std::size_t(width) * 6;
    std::vector<unsigned char> filtered(std::size_t(height) * (row_bytes + 1)), previous(row_bytes, 0), row(row_bytes);
    for (std::size_t y = 0; y < std::size_t(height); ++y) {
        for (std::size_t i = 0; i < row_bytes / 2; ++i) {
            const std::uint16_t v = rgb[y * (row_bytes / 2) + i];
            row[2 * i] = static_cast<unsigned char>(v >> 8);
            row[2 * i + 1] = static_cast<unsigned char>(v & 0xff);
        }
        unsigned char* out = &filtered[y * (row_bytes + 1)];
        out[0] = 4;  // Paeth: each byte less the neighbour (left, up or up-left, 6 bytes = one pixel apart) nearest a + b - c
        for (std::size_t i = 0; i < row_bytes; ++i) {
            const int a = i >= 6 ? row[i - 6] : 0, b = previous[i], c = i >= 6 ? previous[i - 6] : 0;
            const int pa = std::abs(b - c), pb = std::abs(a - c), pc = std::abs(a + b - 2 * c);
            const int predicted = pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
            out[1 + i] = static_cast<unsigned char>(row[i] - predicted);
        }
        std::swap(previous, row);
    }
    uLongf packed_size = compressBound(uLong(filtered.size()));
    std::vector<unsigned char> packed(packed_size);
    if (compress2(packed.data(), &packed_size, filtered.data(), uLong(filtered.size()), Z_DEFAULT_COMPRESSION) != Z_OK) return {};
    packed.resize(packed_size);
    std::vector<unsigned char> png(kPngSignature, kPngSignature + 8), header;
    put_big_endian32(header, std::uint32_t(width));
    put_big_endian32(header, std::uint32_t(height));
    header.insert(header.end(), {16, 2, 0, 0, 0});  // 16 bits per sample, colour type 2 (RGB), deflate, adaptive filters, no interlace
    put_chunk(png, "IHDR", header);
    put_chunk(png, "IDAT", packed);
    put_chunk(png, "IEND", {});
    return png;
}

// An RGB PNG of 8- or 16-bit samples (rgb8 or rgb16 filled, width x height x 3), written to a temporary beside
// path and renamed: nothing half-written survives a failure. The bytes go through a CheckedFile (stb's own file
// writer checks no write: a full disk left a short PNG and exit 0).
void save_png(const std::string& path, int width, int height, const std::vector<std::uint8_t>& rgb8,
              const std::vector<std::uint16_t>& rgb16 = {}) {
    const tspace::FileWriteResult written = tspace::write_file_whole(path, [&](tspace::CheckedFile& file) {
        if (!rgb16.empty()) {
            const std::vector<unsigned char> png = encode_png_rgb16(width, height, rgb16);
            return !png.empty() && file.write(png.data(), png.size());
        }
        return stbi_write_png_to_func(tspace::CheckedFile::write_callback, &file, width, height, 3, rgb8.data(), width * 3) != 0;
    });
    if (!written.ok()) throw CliError{1, path + ": cannot write PNG (" + written.reason + ")"};
}

enum class Format { rgb, rg, oct };

Format parse_format(const std::string& s) {
    if (s == "rgb") return Format::rgb;
    if (s == "rg") return Format::rg;
    if (s == "oct") return Format::oct;
    throw CliError{2, "unknown format '" + s + "' (rgb, rg, oct)"};
}

// One texel's normal, read as `from` (channel values in [0, 1]).
glm::vec3 read_normal(const Picture& p, int x, int y, Format from) {
    const float r = p.at(x, y, 0), g = p.channels > 1 ? p.at(x, y, 1) : 0.5f, b = p.channels > 2 ? p.at(x, y, 2) : 1.0f;
    switch (from) {
        case Format::rg: return tspace::reconstruct_z(2 * r - 1, 2 * g - 1);
        case Format::oct: return tspace::octahedral_unproject({2 * r - 1, 2 * g - 1});
        case Format::rgb: break;
    }
    const glm::vec3 n(2 * r - 1, 2 * g - 1, 2 * b - 1);
    const float l = glm::length(n);
    return l > 0 ? n / l : glm::vec3(0, 0, 1);
}

void write_normal(std::uint8_t* out, const glm::vec3& n, Format to) {
    switch (to) {
        case Format::rgb: { const tspace::RGB8 c = tspace::encode_rgb8(n); out[0] = c.r; out[1] = c.g; out[2] = c.b; return; }
        case Format::rg: { const tspace::RG8 c = tspace::encode_rg8(n); out[0] = c.r; out[1] = c.g; out[2] = 0; return; }
        case Format::oct: { const tspace::RG8 c = tspace::encode_oct8(n, true); out[0] = c.r; out[1] = c.g; out[2] = 0; return; }
    }
}
void write_normal(std::uint16_t* out, const glm::vec3& n, Format to) {  // the same at 16 bits per channel
    switch (to) {
        case Format::rgb: { const tspace::RGB16 c = tspace::encode_rgb16(n); out[0] = c.r; out[1] = c.g; out[2] = c.b; return; }
        case Format::rg: { const tspace::RG16 c = tspace::encode_rg16(n); out[0] = c.r; out[1] = c.g; out[2] = 0; return; }
        case Format::oct: { const tspace::RG16 c = tspace::encode_oct16(n, true); out[0] = c.r; out[1] = c.g; out[2] = 0; return; }
    }
}

// A map of width x height RGB texels written at `bits` (8 or 16, the input's depth): fill(codes, max) puts
// the 3 x width x height codes into std::uint8_t or std::uint16_t storage (max 255 or 65535), then save_png.
template <class Fill>
void save_map(const std::string& path, int width, int height, int bits, Fill&& fill) {
    const std::size_t codes = 3 * std::size_t(width) * std::size_t(height);
    if (bits == 16) {
        std::vector<std::uint16_t> rgb16(codes);
        fill(rgb16.data(), 65535);
        save_png(path, width, height, {}, rgb16);
    } else {
        std::vector<std::uint8_t> rgb8(codes);
        fill(rgb8.data(), 255);
        save_png(path, width, height, rgb8);
    }
}

// The output checks of convert and from-height, before the input is read: stb writes PNG whatever the name,
// so OUT must say .png (out.jpg holding PNG bytes would mislead the next tool); check_output_path for the rest.
// A conversion may overwrite its input (a normal map stays a normal map, through a renamed temporary file);
// from-height may not (the height map would be lost).
void check_png_output(const std::string& in, const std::string& out, bool in_place) {
    if (!tspace::has_extension(out, ".png")) throw CliError{2, out + ": the output is written as PNG; name it .png"};
    tspace_cli::check_output_path(in, out, in_place);
}

// What an argument that is no known option means: the first of the command's paths still empty (IN, then OUT
// for convert and from-height; IN for check), else an error.
void take_path(const std::string& arg, std::initializer_list<std::string*> paths) {
    if (arg.rfind("--", 0) == 0) throw CliError{2, "unknown option '" + arg + "'"};
    if (arg.empty()) throw CliError{2, "an empty argument (a file name that came out empty?)"};
    for (std::string* p : paths)
        if (p->empty()) {
            *p = arg;
            return;
        }
    throw CliError{2, "unexpected argument '" + arg + "'"};
}

int convert(const std::vector<std::string>& args) {
    std::string in, out;
    Format from = Format::rgb, to = Format::rgb;
    bool flip = false;
    tspace_cli::OptionsGiven given;
    for (std::size_t i = 0; i < args.size(); ++i) {
        if (args[i] == "--flip-green") flip = true;
        else if (args[i] == "--from" || args[i] == "--to") {
            const std::string flag = args[i];
            (flag == "--from" ? from : to) = parse_format(given.value(args, i, flag));
        } else take_path(args[i], {&in, &out});
    }
    if (in.empty() || out.empty()) throw CliError{2, "normalmap convert: needs IN.png OUT.png"};
    check_png_output(in, out, true);
    const Picture p = load_png(in);
    if (p.channels < 2) throw CliError{1, in + ": a normal map needs at least 2 channels (this one has " + channel_count(p.channels) + ")"};
    // The output keeps the input's bit depth: a 16-bit map written as 8 bits would lose 8 bits of every
    // channel that no option asked to lose (until session 28 it did).
    const std::size_t texels = std::size_t(p.width) * std::size_t(p.height);
    save_map(out, p.width, p.height, p.bits, [&](auto* codes, int max) {
        using Code = std::remove_pointer_t<decltype(codes)>;
        if (from == Format::rgb && to == Format::rgb && p.channels >= 3) {
            // Same format: work on the codes (g' = max - g), lossless, instead of decoding and re-quantising.
            for (std::size_t i = 0; i < texels; ++i) {
                for (std::size_t c = 0; c < 3; ++c) codes[3 * i + c] = Code(std::lround(p.v[i * std::size_t(p.channels) + c] * float(max)));
                if (flip) codes[3 * i + 1] = Code(max - codes[3 * i + 1]);
            }
            return;
        }
        for (int y = 0; y < p.height; ++y)
            for (int x = 0; x < p.width; ++x) {
                glm::vec3 n = read_normal(p, x, y, from);
                if (flip) n.y = -n.y;  // DirectX <-> OpenGL
                write_normal(&codes[(std::size_t(y) * std::size_t(p.width) + std::size_t(x)) * 3], n, to);
            }
    });
    return 0;
}

int from_height(const std::vector<std::string>& args) {
    std::string in, out;
    float strength = 1.0f;
    tspace::Edge edge = tspace::Edge::clamp;
    tspace::Slope slope = tspace::Slope::central;
    tspace_cli::OptionsGiven given;
    for (std::size_t i = 0; i < args.size(); ++i) {
        if (args[i] == "--wrap") edge = tspace::Edge::wrap;
        else if (args[i] == "--sobel") slope = tspace::Slope::sobel;
        else if (args[i] == "--strength") {
            const std::string v = given.value(args, i, "--strength");
            char* end = nullptr;
            strength = std::strtof(v.c_str(), &end);
            if (end == v.c_str() || *end || !std::isfinite(strength)) throw CliError{2, "--strength: not a number '" + v + "'"};
        } else take_path(args[i], {&in, &out});
    }
    if (in.empty() || out.empty()) throw CliError{2, "normalmap from-height: needs IN.png OUT.png"};
    check_png_output(in, out, false);
    const Picture p = load_png(in);
    if (p.channels > 2) throw CliError{1, in + ": a height map must be grey (8- or 16-bit), this one has " + channel_count(p.channels)};
    // Heights in texels: a full-range step is 255 (8-bit) or 65535 (16-bit) levels; strength scales it,
    // 1 meaning one height unit of 1 = one texel.
    std::vector<glm::vec3> normals(std::size_t(p.width) * std::size_t(p.height));
    tspace::height_to_normals([&](int x, int y) { return p.at(x, y, 0); }, p.width, p.height, strength, edge, slope, normals.data());
    // The map has the height map's depth: 16-bit heights are made for slopes finer than 8-bit codes hold
    // (until session 29 every map was RGB8).
    save_map(out, p.width, p.height, p.bits, [&](auto* codes, int) {
        for (std::size_t i = 0; i < normals.size(); ++i) write_normal(&codes[3 * i], normals[i], Format::rgb);
    });
    return 0;
}

// The map read as `from`: RGB as stored (length checked, then normalised), RG with z reconstructed, octahedral
// unprojected; a map checked as the wrong format reads as nonsense, so the report names the format it assumed.
int check(const std::vector<std::string>& args) {
    std::string in;
    Format from = Format::rgb;
    tspace_cli::OptionsGiven given;
    for (std::size_t i = 0; i < args.size(); ++i) {
        if (args[i] == "--from") from = parse_format(given.value(args, i, "--from"));
        else take_path(args[i], {&in});
    }
    if (in.empty()) throw CliError{2, "normalmap check: needs IN.png"};
    const Picture p = load_png(in);
    if (from == Format::rgb && p.channels < 3)
        throw CliError{1, in + ": check reads RGB normal maps (this one has " + channel_count(p.channels) + "; a two-channel map: --from rg or oct)"};
    if (p.channels < 2) throw CliError{1, in + ": a normal map needs at least 2 channels (this one has " + channel_count(p.channels) + ")"};
    const std::size_t texels = std::size_t(p.width) * std::size_t(p.height);
    glm::dvec3 mean(0.0);
    std::size_t off_length = 0, below = 0, blue_low = 0;
    std::vector<glm::vec3> n(texels);
    for (int y = 0; y < p.height; ++y)
        for (int x = 0; x < p.width; ++x) {
            glm::vec3 u;
            if (from == Format::rgb) {
                const glm::vec3 raw(2 * p.at(x, y, 0) - 1, 2 * p.at(x, y, 1) - 1, 2 * p.at(x, y, 2) - 1);
                const float l = glm::length(raw);
                off_length += std::abs(l - 1.0f) > 0.1f;
                blue_low += p.at(x, y, 2) < 0.5f;
                u = l > 0 ? raw / l : glm::vec3(0, 0, 1);
            } else {
                // RG: x and y outside the unit disc leave no z (reconstruct_z clamps it to 0); every
                // octahedral code decodes to a unit normal, so there is nothing to count.
                const float ex = 2 * p.at(x, y, 0) - 1, ey = 2 * p.at(x, y, 1) - 1;
                if (from == Format::rg) off_length += std::sqrt(ex * ex + ey * ey) > 1.1f;
                u = read_normal(p, x, y, from);
            }
            below += u.z < 0.0f;
            mean += glm::dvec3(u);
            n[std::size_t(y) * std::size_t(p.width) + std::size_t(x)] = u;
        }
    mean /= double(texels);
    // Green convention from integrability: a map baked from a surface is the gradient of a height field,
    // so with slopes sx = -nx/nz and sy = -ny/nz (y up) d(sx)/dy = d(sy)/dx. With the other convention the
    // stored green is negated and the two mixed derivatives anti-correlate.
    double ab = 0, aa = 0, bb = 0;
    auto slope = [&](int x, int y, int c) {
        const glm::vec3 v = n[std::size_t(y) * std::size_t(p.width) + std::size_t(x)];
        return v.z > 0.05f ? -double(v[c]) / double(v.z) : 0.0;
    };
    for (int y = 1; y + 1 < p.height; ++y)
        for (int x = 1; x + 1 < p.width; ++x) {
            const double dsx_dy = (slope(x, y - 1, 0) - slope(x, y + 1, 0)) * 0.5;  // rows run down: y up is row - 1
            const double dsy_dx = (slope(x + 1, y, 1) - slope(x - 1, y, 1)) * 0.5;
            ab += dsx_dy * dsy_dx;
            aa += dsx_dy * dsx_dy;
            bb += dsy_dx * dsy_dx;
        }
    const double r = aa > 0 && bb > 0 ? ab / std::sqrt(aa * bb) : 0.0;
    const char* guess = r > 0.2 ? "OpenGL / glTF (+Y)" : r < -0.2 ? "DirectX (-Y)" : "undetermined";
    std::printf("file: %s\n", in.c_str());
    std::printf("size: %d x %d, %d channels, %d-bit\n", p.width, p.height, p.channels, p.bits);
    std::printf("texels: %zu\n", texels);
    std::printf("read as: %s\n", from == Format::rgb ? "rgb (xyz in RGB)" : from == Format::rg ? "rg (xy in RG, z reconstructed)" : "oct (octahedral in RG)");
    std::printf("mean normal: %.4f %.4f %.4f\n", mean.x, mean.y, mean.z);
    if (from == Format::rgb)
        std::printf("decoded length off by more than 10%%: %.2f%% (%zu texels)\n", 100.0 * double(off_length) / double(texels), off_length);
    else if (from == Format::rg)
        std::printf("xy longer than 1.1 (no z): %.2f%% (%zu texels)\n", 100.0 * double(off_length) / double(texels), off_length);
    std::printf("pointing below the surface (z < 0): %.2f%% (%zu texels)\n", 100.0 * double(below) / double(texels), below);
    std::printf("green convention: %s (integrability correlation %+.3f: +1 = OpenGL, -1 = DirectX)\n", guess, r);
    // A tangent-space RGB map points out of the surface: blue below half everywhere is what a two-channel map
    // (blue 0) looks like when read as RGB.
    if (!given.has("--from") && blue_low == texels) std::printf("note: blue is below 0.5 in every texel; if this is a two-channel map, check it with --from rg or --from oct\n");
    return 0;
}

}  // namespace

int run_normalmap(int argc, char** argv, std::string* error) {
    try {
        if (argc < 3) throw CliError{2, "normalmap: missing subcommand (convert, from-height, check)"};
        const std::string sub = argv[2];
        const std::vector<std::string> args(argv + 3, argv + argc);
        if (sub == "convert") return convert(args);
        if (sub == "from-height") return from_height(args);
        if (sub == "check") return check(args);
        throw CliError{2, "normalmap: unknown subcommand '" + sub + "' (convert, from-height, check)"};
    } catch (const CliError& f) {
        if (error)
            *error = f.message;
        else
            std::fprintf(stderr, "tspace: %s\n", f.message.c_str());
        return f.code;
    }
}
