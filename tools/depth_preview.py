#!/usr/bin/env python3
"""Colour-maps a 16-bit depth PNG (as `vbic render` writes it) into an 8-bit RGB PNG for docs.

usage: depth_preview.py DEPTH.png OUT.png [NEAR_M FAR_M] [UNITS_PER_METRE]

Near is dark blue, far is yellow (a viridis-like ramp); pixels without depth (0) are black.
The range defaults to the image's own minimum and maximum. Standard library only.
"""
import struct
import sys
import zlib


def read_png16(path):
    data = open(path, 'rb').read()
    if data[:8] != b'\x89PNG\r\n\x1a\n':
        sys.exit(f'{path}: not a PNG')
    pos, idat = 8, b''
    while pos < len(data):
        n, kind = struct.unpack('>I4s', data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b'IHDR':
            w, h, depth, colour, _, _, interlace = struct.unpack('>IIBBBBB', body)
        elif kind == b'IDAT':
            idat += body
        pos += 12 + n
    if (depth, colour, interlace) != (16, 0, 0):
        sys.exit(f'{path}: expected a 16-bit grey, non-interlaced PNG')
    raw, stride, bpp = zlib.decompress(idat), 2 * w, 2
    prev, values = bytearray(stride), []
    for r in range(h):
        f = raw[r * (stride + 1)]
        line = bytearray(raw[r * (stride + 1) + 1:(r + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b, c = prev[i], (prev[i - bpp] if i >= bpp else 0)
            p = a + b - c
            pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
            pr = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
            line[i] = (line[i] + (0, a, b, (a + b) // 2, pr)[f]) & 255
        values.append([(line[2 * u] << 8) | line[2 * u + 1] for u in range(w)])
        prev = line
    return w, h, values


# A few stops of matplotlib's viridis, linearly interpolated.
STOPS = [(68, 1, 84), (59, 82, 139), (33, 145, 140), (94, 201, 98), (253, 231, 37)]


def colour(t):
    t = min(max(t, 0.0), 1.0) * (len(STOPS) - 1)
    k = min(int(t), len(STOPS) - 2)
    f = t - k
    return bytes(round(STOPS[k][i] + f * (STOPS[k + 1][i] - STOPS[k][i])) for i in range(3))


def write_png_rgb(path, w, h, rows):
    raw = b''.join(b'\x00' + row for row in rows)
    def chunk(kind, body):
        return struct.pack('>I', len(body)) + kind + body + struct.pack('>I', zlib.crc32(kind + body) & 0xffffffff)
    png = (b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', struct.pack('>IIBBBBB', w, h, 8, 2, 0, 0, 0)) +
           chunk(b'IDAT', zlib.compress(raw, 9)) + chunk(b'IEND', b''))
    open(path, 'wb').write(png)


def main():
    if len(sys.argv) not in (3, 5, 6):
        sys.exit(__doc__)
    w, h, values = read_png16(sys.argv[1])
    units = float(sys.argv[5]) if len(sys.argv) == 6 else 1000.0
    seen = [v for row in values for v in row if v > 0]
    if len(sys.argv) >= 5:
        near, far = float(sys.argv[3]) * units, float(sys.argv[4]) * units
    else:
        near, far = (min(seen), max(seen)) if seen else (0.0, 1.0)
    span = max(far - near, 1.0)
    rows = [b''.join(colour((v - near) / span) if v > 0 else b'\x00\x00\x00' for v in row) for row in values]
    write_png_rgb(sys.argv[2], w, h, rows)


if __name__ == '__main__':
    main()
