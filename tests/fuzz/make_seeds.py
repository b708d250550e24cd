#!/usr/bin/env python3
"""Writes the generated seed files of the parser fuzzer (tests/fuzz/seeds/): small clouds in each
PLY and PCD encoding, and small PNGs. The text seeds (YAML, CSV, lists) are written by hand.
Usage: python3 tests/fuzz/make_seeds.py   (from the repository root; deterministic)"""
import os
import random
import struct
import zlib

root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "seeds")
rng = random.Random(14)
# A 12 x 12 patch of the plane x = 1 m (with 1 mm noise): enough points for the projector, so
# mutated clouds that still parse go on through `vbic project`'s planning path.
points = [(1.0 + rng.gauss(0, 1e-3), -0.1 + 0.2 * i / 11, 0.9 + 0.2 * j / 11) for i in range(12) for j in range(12)]


def write(rel, data):
    path = os.path.join(root, rel)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


def ply(fmt, scalar, code, extra):
    head = f"ply\nformat {fmt} 1.0\ncomment fuzz seed\nelement vertex {len(points)}\n"
    head += "".join(f"property {scalar} {c}\n" for c in "xyz")
    if extra:
        head += "property uchar red\nproperty uchar green\nproperty uchar blue\n"
    head += "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
    if fmt == "ascii":
        body = "".join(f"{x:.6f} {y:.6f} {z:.6f}" + (" 10 20 30" if extra else "") + "\n" for x, y, z in points)
        return (head + body + "3 0 1 2\n").encode()
    end = "<" if fmt == "binary_little_endian" else ">"
    body = b"".join(struct.pack(end + code * 3, *p) + (b"\x0a\x14\x1e" if extra else b"") for p in points)
    return head.encode() + body + struct.pack(end + "Biii", 3, 0, 1, 2)


write("ply/ascii.ply", ply("ascii", "float", "f", True))
write("ply/binary_le_float.ply", ply("binary_little_endian", "float", "f", True))
write("ply/binary_le_double.ply", ply("binary_little_endian", "double", "d", False))
write("ply/binary_be_float.ply", ply("binary_big_endian", "float", "f", False))


def pcd_header(data, fields="x y z intensity", size="4 4 4 4", typ="F F F F", count="1 1 1 1"):
    return (f"# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS {fields}\nSIZE {size}\n"
            f"TYPE {typ}\nCOUNT {count}\nWIDTH {len(points)}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n"
            f"POINTS {len(points)}\nDATA {data}\n")


def lzf(raw):
    """LZF as PCD writes it: literal runs (control byte < 32) and back-references of 3+ bytes."""
    out, i, lit = bytearray(), 0, bytearray()

    def flush():
        for k in range(0, len(lit), 32):
            chunk = lit[k:k + 32]
            out.append(len(chunk) - 1)
            out.extend(chunk)
        lit.clear()

    while i < len(raw):
        best_len, best_off = 0, 0
        for off in range(1, min(i, 8192) + 1):
            n = 0
            while i + n < len(raw) and n < 264 and raw[i + n - off] == raw[i + n]:
                n += 1
            if n > best_len:
                best_len, best_off = n, off
        if best_len >= 3:
            flush()
            length, ref = best_len - 2, best_off - 1
            if length < 7:
                out.append((length << 5) | (ref >> 8))
            else:
                out.append((7 << 5) | (ref >> 8))
                out.append(length - 7)
            out.append(ref & 0xFF)
            i += best_len
        else:
            lit.append(raw[i])
            i += 1
    flush()
    return bytes(out)


ascii_body = "".join(f"{x:.6f} {y:.6f} {z:.6f} 0.5\n" for x, y, z in points)
write("pcd/ascii.pcd", pcd_header("ascii") + ascii_body)
binary_body = b"".join(struct.pack("<ffff", *p, 0.5) for p in points)
write("pcd/binary.pcd", pcd_header("binary").encode() + binary_body)
# binary_compressed stores the fields one after another (all x, then all y, ...).
soa = b"".join(struct.pack("<f", p[k]) for k in range(3) for p in points) + struct.pack("<f", 0.5) * len(points)
packed = lzf(soa)
write("pcd/binary_compressed.pcd", pcd_header("binary_compressed").encode() + struct.pack("<II", len(packed), len(soa)) + packed)
write("pcd/double_rgb.pcd", pcd_header("ascii", "x y z rgb", "8 8 8 4", "F F F U") +
      "".join(f"{x:.9f} {y:.9f} {z:.9f} 4278190080\n" for x, y, z in points))


def png(width, height, bit_depth, colour_type, channels, value):
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)
    bytes_per = channels * bit_depth // 8
    rows = b"".join(b"\x00" + b"".join(value(u, v).to_bytes(bytes_per, "big") for u in range(width)) for v in range(height))
    ihdr = struct.pack(">IIBBBBB", width, height, bit_depth, colour_type, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(rows)) + chunk(b"IEND", b"")


write("rgb-png/colour.png", png(8, 6, 8, 2, 3, lambda u, v: (u * 30) << 16 | (v * 40) << 8 | 128))
write("rgb-png/grey.png", png(7, 5, 8, 0, 1, lambda u, v: u * v * 7))
write("depth-png/depth_mm.png", png(8, 6, 16, 0, 1, lambda u, v: 1000 + 10 * u + v))
write("depth-png/depth_holes.png", png(6, 4, 16, 0, 1, lambda u, v: 0 if u == v else 1500))


# A binary mesh for the PLY checks vbic makes before assimp reads a mesh.
square = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)]
mesh_head = ("ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
             "property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\nelement face 2\n"
             "property list uchar uint vertex_indices\nend_header\n")
mesh_body = b"".join(struct.pack("<fffBBB", *p, 200, 100, 50) for p in square)
mesh_body += struct.pack("<BIII", 3, 0, 1, 2) + struct.pack("<BIII", 3, 0, 2, 3)
write("mesh-ply/square_binary.ply", mesh_head.encode() + mesh_body)
