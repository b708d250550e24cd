"""The installed Python package: imported from the prefix's site directory, with vbic's libraries
from the prefix (the module's RPATH), not from the build tree; a cloud round trip and a projection."""
import pathlib
import sys
import tempfile

import numpy as np

import vbic

prefix = pathlib.Path(sys.argv[1]).resolve()
assert pathlib.Path(vbic._vbic.__file__).resolve().is_relative_to(prefix), vbic._vbic.__file__
libraries = {line.split()[-1] for line in open("/proc/self/maps") if "libvbic_" in line}
assert libraries and all(pathlib.Path(p).resolve().is_relative_to(prefix) for p in libraries), libraries
assert (pathlib.Path(vbic.__file__).parent / "__init__.pyi").is_file()

xy = np.random.default_rng(1).uniform(-0.5, 0.5, size=(5000, 2))
cloud = np.c_[xy, np.zeros(len(xy))].astype(np.float32).astype(np.float64)
with tempfile.TemporaryDirectory() as tmp:
    vbic.write_point_cloud(pathlib.Path(tmp) / "plane.ply", cloud)
    back = vbic.read_point_cloud(pathlib.Path(tmp) / "plane.ply")
assert back.tobytes() == cloud.tobytes()
p = vbic.project_curve(vbic.curve("circle:r=0.2"), vbic.CurvePlane([0, 0, 0.5], [0, 0, -1]),
                       vbic.DirectedProjector(back), 20)
assert p.ok.all() and np.abs(p.footpoints[:, 2]).max() < 1e-6, p
print("installed vbic module:", vbic._vbic.__file__, p)
