#!/usr/bin/env python3
"""Writes a twin of a Wavefront OBJ whose faces wind the other way round, everything else (vertex
normals, uvs, material) kept: the way exported and scanned meshes often come (issue 20, section 4).

    tools/reverse_winding.py data/targets/half_cylinder/half_cylinder.obj /tmp/twin/half_cylinder.obj

The MTL and texture files the OBJ names are copied beside the twin."""
import pathlib
import shutil
import sys


def main() -> int:
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    src, dst = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2])
    dst.parent.mkdir(parents=True, exist_ok=True)
    out = []
    for line in src.read_text().splitlines():
        fields = line.split()
        if fields and fields[0] == "f" and len(fields) >= 4:
            line = " ".join([fields[0], fields[1]] + fields[:1:-1])  # v0 v1 v2 ... -> v0 vn ... v1
        elif fields and fields[0] == "mtllib":
            mtl = src.parent / fields[1]
            shutil.copy(mtl, dst.parent / fields[1])
            for m in mtl.read_text().splitlines():
                parts = m.split()
                if parts and parts[0].startswith("map_"):
                    shutil.copy(src.parent / parts[-1], dst.parent / parts[-1])
        out.append(line)
    dst.write_text("\n".join(out) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
