"""The directed projection from Python, against ground truth and against `vbic project`."""
import csv
import os
import subprocess
import threading
import time

import numpy as np
import pytest

import vbic
from conftest import plane_cloud

P0 = np.array([1.5, 0.2, 1.0])
N0 = np.array([-np.cos(np.radians(30)), 0.0, np.sin(np.radians(30))])  # a board leaning back 30°


@pytest.fixture(scope="module")
def board():
    points, e1, e2 = plane_cloud(P0, N0)
    return points, vbic.DirectedProjector(points)


def angle_deg(a, b):
    cos = np.clip(np.einsum("ij,ij->i", a, b) / np.linalg.norm(a, axis=1) / np.linalg.norm(b, axis=1), -1.0, 1.0)
    return np.degrees(np.arccos(cos))


@pytest.mark.parametrize("tilt_deg", [0.0, 25.0])
def test_footpoints_on_the_plane_and_normals_within_1_degree(board, tilt_deg):
    points, projector = board
    # Rays from 0.2 m in front of the board, along its normal or tilted off it about z.
    t = np.radians(tilt_deg)
    direction = -N0 @ np.array([[np.cos(t), -np.sin(t), 0], [np.sin(t), np.cos(t), 0], [0, 0, 1]]).T
    plane = vbic.CurvePlane(P0 + 0.2 * N0, direction)
    p = vbic.project_curve(vbic.curve("circle:r=0.12"), plane, projector, 60)
    assert len(p) == 60 and p.ok.all() and (p.status == "ok").all()
    # On the plane (σ = 0.5 mm of noise), on its own ray, and facing the robot.
    assert np.abs((p.footpoints - P0) @ N0).max() < 0.5e-3
    along = p.footpoints - p.starts
    assert np.linalg.norm(np.cross(along, direction), axis=1).max() < 1e-9
    assert angle_deg(p.normals, np.tile(N0, (60, 1))).max() < 1.0
    assert (p.normals @ direction < 0).all()
    assert np.isfinite(p.normal_sigma_rad).all() and (p.points_used >= 10).all()
    np.testing.assert_allclose(p.ray_parameter, np.linalg.norm(along, axis=1) / np.linalg.norm(direction), atol=1e-9)


def test_project_equals_project_curve_and_any_thread_count(board):
    _, projector = board
    plane = vbic.CurvePlane(P0 + 0.5 * N0, -N0)
    one = vbic.project_curve(vbic.curve("lemniscate:a=0.2"), plane, projector, 80)
    two = vbic.project_curve(vbic.curve("lemniscate:a=0.2"), plane, projector, 80, threads=2)
    rays = projector.project(one.starts, -N0)
    for other in (two, rays):
        np.testing.assert_array_equal(other.footpoints, one.footpoints)
        np.testing.assert_array_equal(other.normals, one.normals)
        np.testing.assert_array_equal(other.status, one.status)
    theta, xy = vbic.curve("lemniscate:a=0.2").sample(80)
    np.testing.assert_array_equal(one.theta, theta)
    np.testing.assert_allclose(one.starts, plane.to_world(xy), atol=1e-15)
    assert rays.theta is None


def test_rays_beside_the_cloud_miss_with_nan(board):
    _, projector = board
    origins = np.array([P0 + 0.5 * N0, P0 + 0.5 * N0 + [0.0, 2.0, 0.0]])
    p = projector.project(origins, -N0)
    assert list(p.status) == ["ok", "miss"] and list(p.ok) == [True, False]
    assert np.isnan(p.footpoints[1]).all() and np.isnan(p.normals[1]).all()
    assert "ok=1, miss=1" in repr(p)


def test_methods_and_derived_parameters(board):
    points, _ = board
    dp = vbic.DirectedProjector(points, vbic.ProjectionParams(method="dp"))
    p = dp.project([P0 + 0.5 * N0], -N0)
    assert p.ok.all() and abs((p.footpoints[0] - P0) @ N0) < 1e-3 and np.isnan(p.normal_sigma_rad).all()
    scale = dp.scale(-N0)
    assert 0.5e-3 < scale["median_spacing_m"] < 5e-3 and 0.2e-3 < scale["noise_m"] < 1e-3
    resolved = dp.resolved_params(-N0)
    assert resolved.method == "dp" and resolved.cylinder_radius_m == pytest.approx(4 * scale["median_spacing_m"])
    assert dp.params.cylinder_radius_m == 0 and len(dp) == len(points)


@pytest.mark.parametrize(
    "call, error, message",
    [
        (lambda pr: pr.project(np.zeros((3, 2)), [0, 0, 1]), ValueError, r"origins: expected an array of shape \(N, 3\), got shape \(3, 2\)"),
        (lambda pr: pr.project(np.zeros((1, 3)), [0, 0]), ValueError, r"direction: expected 3 numbers \(shape \(3,\)\), got shape \(2,\)"),
        (lambda pr: pr.project([[0, np.nan, 0]], [0, 0, 1]), ValueError, r"origins: expected finite values, got nan in row 0"),
        (lambda pr: pr.project(np.zeros((1, 3)), [0, 0, 0]), ValueError, r"direction"),
        (lambda pr: vbic.DirectedProjector(np.zeros((5, 3))), ValueError, r"expected at least min_points = 10 points, got 5"),
        (lambda pr: vbic.ProjectionParams(method="nearest"), ValueError, r"nearest"),
        (lambda pr: vbic.DirectedProjector(np.zeros((20, 3)), vbic.ProjectionParams(max_incidence_deg=95)), ValueError, r"max_incidence_deg"),
    ],
)
def test_bad_input_raises_value_error_with_the_message(board, call, error, message):
    with pytest.raises(error, match=message):
        call(board[1])


def test_the_gil_is_released_while_projecting(board):
    _, projector = board
    origins = P0 + 0.5 * N0 + np.random.default_rng(3).uniform(-0.2, 0.2, size=(300, 1)) * [0.0, 1.0, 0.0]
    span = {}

    def work():
        span["start"] = time.perf_counter()
        projector.project(origins, -N0)
        span["end"] = time.perf_counter()

    ticks = []
    worker = threading.Thread(target=work)
    worker.start()
    while worker.is_alive():
        now = time.perf_counter()
        if not ticks or now - ticks[-1] > 1e-3:
            ticks.append(now)
    worker.join()
    inside = [t for t in ticks if span["start"] + 0.02 < t < span["end"] - 0.02]
    assert span["end"] - span["start"] > 0.1, "too short a call to tell"
    assert len(inside) > 10, "this thread did not run while the other projected: the GIL was held"


def test_agrees_with_vbic_project(tmp_path, source_dir):
    cli = os.environ.get("VBIC_CLI")
    if not cli or not os.path.exists(cli):
        pytest.skip("VBIC_CLI (the vbic program) not given")
    cloud = source_dir / "data/clouds/half_cylinder.ply"
    subprocess.run([cli, "project", "--cloud", str(cloud), "--origin", "0,0,0.6", "--direction", "0,0,-1",
                    "--curve", "circle:r=0.15", "--samples", "50", "--out", str(tmp_path / "p.csv")],
                   check=True, capture_output=True)
    with open(tmp_path / "p.csv") as f:
        rows = list(csv.DictReader(f))
    p = vbic.project_curve(vbic.curve("circle:r=0.15"), vbic.CurvePlane([0, 0, 0.6], [0, 0, -1]),
                           vbic.DirectedProjector(vbic.read_point_cloud(cloud)), 50)
    assert list(p.status) == [r["status"] for r in rows]
    column = lambda *names: np.array([[float(r[n]) for n in names] for r in rows])
    # The table has 9 significant digits.
    np.testing.assert_allclose(p.footpoints, column("foot_x", "foot_y", "foot_z"), rtol=0, atol=1e-9)
    np.testing.assert_allclose(p.normals, column("normal_x", "normal_y", "normal_z"), rtol=0, atol=1e-8)
    np.testing.assert_allclose(np.degrees(p.normal_sigma_rad), column("normal_sigma_deg")[:, 0], rtol=1e-8)
    np.testing.assert_allclose(p.theta, column("theta")[:, 0], rtol=1e-8, atol=1e-12)
