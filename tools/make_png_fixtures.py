#!/usr/bin/env python3
"""Writes the small PNGs the normalmap CLI tests read, and the normalmap fuzz target's seeds (stdlib only:
zlib + struct).
  tools/make_png_fixtures.py [OUT_DIR]          (default tests/data)
  tools/make_png_fixtures.py --fuzz-seeds DIR   (fuzz/corpus/normalmap_cli: 5 x 3 maps of every PNG colour
                                                type and bit depth, a palette with transparency, Adam7)
height_ramp16.png:  16 x 8, 16-bit grey, value = 1000 * x (a ramp rising to the right).
height_ramp8.png:   16 x 8, 8-bit grey, value = 10 * y (rising downwards, i.e. towards -v).
normal_bumps16.png: 24 x 16, 16-bit RGB, the OpenGL-convention normal map of the height field
                    h = 3 sin(x / 4) cos(y / 3) (in texels): n = normalize(-dh/dx, -dh/dy, 1), each channel
                    round((n + 1) / 2 * 65535). Every code uses the low byte (a map that 8 bits cannot hold).
"""
import math, os, struct, sys, zlib

ADAM7 = [(0, 0, 8, 8), (4, 0, 8, 8), (0, 4, 4, 8), (2, 0, 4, 4), (0, 2, 2, 4), (1, 0, 2, 2), (0, 1, 1, 2)]

def png(path, width, height, bits, channels, value, colour=None, palette=None, transparency=None, interlace=False):
    """value(x, y): the texel's samples (a tuple, or one number for grey or a palette index)."""
    if colour is None:
        colour = {1: 0, 2: 4, 3: 2, 4: 6}[channels]  # grey, grey + alpha, RGB, RGBA
    def row_bytes(y, xs):
        packed, acc, used = b'\x00', 0, 0  # filter: none
        for x in xs:
            v = value(x, y)
            for c in (v if isinstance(v, tuple) else (v,)):
                if bits == 16:
                    packed += struct.pack('>H', c)
                elif bits == 8:
                    packed += struct.pack('B', c)
                else:  # 1, 2 or 4 bits: packed from the high bits of each byte (PNG specification, 7.2)
                    acc, used = acc << bits | c, used + bits
                    if used == 8:
                        packed, acc, used = packed + bytes([acc]), 0, 0
        return packed + (bytes([acc << (8 - used)]) if used else b'')
    rows = b''
    for (x0, y0, dx, dy) in (ADAM7 if interlace else [(0, 0, 1, 1)]):
        xs = list(range(x0, width, dx))
        if xs:
            for y in range(y0, height, dy):
                rows += row_bytes(y, xs)
    def chunk(kind, data):
        return struct.pack('>I', len(data)) + kind + data + struct.pack('>I', zlib.crc32(kind + data) & 0xffffffff)
    ihdr = struct.pack('>IIBBBBB', width, height, bits, colour, 0, 0, 1 if interlace else 0)
    extra = (chunk(b'PLTE', palette) if palette else b'') + (chunk(b'tRNS', transparency) if transparency else b'')
    with open(path, 'wb') as f:
        f.write(b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', ihdr) + extra + chunk(b'IDAT', zlib.compress(rows, 9)) + chunk(b'IEND', b''))

def fuzz_seeds(out):
    w, h = 5, 3
    for bits in (1, 2, 4, 8, 16):
        png(os.path.join(out, 'grey%d.png' % bits), w, h, bits, 1, lambda x, y, b=bits: (x + 2 * y) % (1 << b))
    for bits in (8, 16):
        top = (1 << bits) - 1
        png(os.path.join(out, 'grey_alpha%d.png' % bits), w, h, bits, 2, lambda x, y, t=top: (x * t // 4, t - y))
        png(os.path.join(out, 'rgb%d.png' % bits), w, h, bits, 3, lambda x, y, t=top: (x * t // 4, y * t // 2, t))
        png(os.path.join(out, 'rgba%d.png' % bits), w, h, bits, 4, lambda x, y, t=top: (x * t // 4, y * t // 2, t, t // 2))
    palette = bytes([128, 128, 255, 200, 128, 230, 128, 60, 230, 90, 170, 240])
    png(os.path.join(out, 'palette4.png'), w, h, 4, 1, lambda x, y: (x + y) % 4, colour=3, palette=palette,
        transparency=bytes([255, 128]))
    png(os.path.join(out, 'adam7_rgb8.png'), 9, 9, 8, 3, lambda x, y: (x * 28, y * 28, 255), interlace=True)

def bump_normal(x, y):
    dx = 3 * math.cos(x / 4) / 4 * math.cos(y / 3)
    dy = -3 * math.sin(x / 4) * math.sin(y / 3) / 3
    n = (-dx, -dy, 1.0)
    length = math.sqrt(sum(c * c for c in n))
    return tuple(round((c / length + 1) / 2 * 65535) for c in n)

if len(sys.argv) == 3 and sys.argv[1] == '--fuzz-seeds':
    fuzz_seeds(sys.argv[2])
    sys.exit(0)
out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), '..', 'tests', 'data')
png(os.path.join(out, 'height_ramp16.png'), 16, 8, 16, 1, lambda x, y: 1000 * x)
png(os.path.join(out, 'height_ramp8.png'), 16, 8, 8, 1, lambda x, y: 10 * y)
png(os.path.join(out, 'normal_bumps16.png'), 24, 16, 16, 3, bump_normal)
