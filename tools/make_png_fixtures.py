#!/usr/bin/env python3
"""Writes the small PNGs the normalmap CLI tests read (stdlib only: zlib + struct).
  tools/make_png_fixtures.py [OUT_DIR]   (default tests/data)
height_ramp16.png:  16 x 8, 16-bit grey, value = 1000 * x (a ramp rising to the right).
height_ramp8.png:   16 x 8, 8-bit grey, value = 10 * y (rising downwards, i.e. towards -v).
normal_bumps16.png: 24 x 16, 16-bit RGB, the OpenGL-convention normal map of the height field
                    h = 3 sin(x / 4) cos(y / 3) (in texels): n = normalize(-dh/dx, -dh/dy, 1), each channel
                    round((n + 1) / 2 * 65535). Every code uses the low byte (a map that 8 bits cannot hold).
"""
import math, os, struct, sys, zlib

def png(path, width, height, bits, channels, value):
    rows = b''
    for y in range(height):
        row = b'\x00'  # filter: none
        for x in range(width):
            v = value(x, y)
            for c in (v if channels > 1 else (v,)):
                row += struct.pack('>H', c) if bits == 16 else struct.pack('B', c)
        rows += row
    def chunk(kind, data):
        return struct.pack('>I', len(data)) + kind + data + struct.pack('>I', zlib.crc32(kind + data) & 0xffffffff)
    colour = 0 if channels == 1 else 2  # grey, or RGB
    ihdr = struct.pack('>IIBBBBB', width, height, bits, colour, 0, 0, 0)
    with open(path, 'wb') as f:
        f.write(b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', ihdr) + chunk(b'IDAT', zlib.compress(rows, 9)) + chunk(b'IEND', b''))

def bump_normal(x, y):
    dx = 3 * math.cos(x / 4) / 4 * math.cos(y / 3)
    dy = -3 * math.sin(x / 4) * math.sin(y / 3) / 3
    n = (-dx, -dy, 1.0)
    length = math.sqrt(sum(c * c for c in n))
    return tuple(round((c / length + 1) / 2 * 65535) for c in n)

out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), '..', 'tests', 'data')
png(os.path.join(out, 'height_ramp16.png'), 16, 8, 16, 1, lambda x, y: 1000 * x)
png(os.path.join(out, 'height_ramp8.png'), 16, 8, 8, 1, lambda x, y: 10 * y)
png(os.path.join(out, 'normal_bumps16.png'), 24, 16, 16, 3, bump_normal)
