"""Shared by the Python tests: the source tree and a plane cloud of known pose."""
import pathlib

import numpy as np
import pytest

SOURCE_DIR = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def source_dir() -> pathlib.Path:
    return SOURCE_DIR


def plane_cloud(p0, n0, half_size=0.3, count=40000, sigma=0.5e-3, seed=7):
    """Points on the plane through p0 with unit normal n0 (a square of 2 half_size), with
    Gaussian noise sigma along the normal; returns (points, e1, e2) with e1, e2 spanning the plane."""
    rng = np.random.default_rng(seed)
    n0 = np.asarray(n0, float) / np.linalg.norm(n0)
    e1 = np.cross(n0, [0.0, 0.0, 1.0] if abs(n0[2]) < 0.9 else [0.0, 1.0, 0.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(n0, e1)
    uv = rng.uniform(-half_size, half_size, size=(count, 2))
    points = np.asarray(p0) + uv[:, :1] * e1 + uv[:, 1:] * e2 + rng.normal(0.0, sigma, size=(count, 1)) * n0
    return points, e1, e2
