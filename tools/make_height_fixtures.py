#!/usr/bin/env python3
"""Writes the small height-map PNGs the normalmap CLI tests read (stdlib only: zlib + struct).
  tools/make_height_fixtures.py [OUT_DIR]   (default tests/data)
height_ramp16.png: 16 x 8, 16-bit grey, value = 1000 * x (a ramp rising to the right).
height_ramp8.png:  16 x 8, 8-bit grey, value = 10 * y (rising downwards, i.e. towards -v).
"""
import os, struct, sys, zlib

def png(path, width, height, bits, value):
    rows = b''
    for y in range(height):
        row = b'\x00'  # filter: none
        for x in range(width):
            v = value(x, y)
            row += struct.pack('>H', v) if bits == 16 else struct.pack('B', v)
        rows += row
    def chunk(kind, data):
        return struct.pack('>I', len(data)) + kind + data + struct.pack('>I', zlib.crc32(kind + data) & 0xffffffff)
    ihdr = struct.pack('>IIBBBBB', width, height, bits, 0, 0, 0, 0)  # colour type 0: grey
    with open(path, 'wb') as f:
        f.write(b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', ihdr) + chunk(b'IDAT', zlib.compress(rows, 9)) + chunk(b'IEND', b''))

out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), '..', 'tests', 'data')
png(os.path.join(out, 'height_ramp16.png'), 16, 8, 16, lambda x, y: 1000 * x)
png(os.path.join(out, 'height_ramp8.png'), 16, 8, 8, lambda x, y: 10 * y)
