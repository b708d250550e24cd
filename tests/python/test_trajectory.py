"""The interaction trajectory over projected footpoints (eqs. (7), (8))."""
import numpy as np
import pytest

import vbic
from conftest import plane_cloud


def test_desired_pose_presses_the_force_through_the_spring():
    n0 = np.array([-1.0, 0.0, 0.0])
    points, _, _ = plane_cloud([1.5, 0.0, 1.5], n0, count=20000)
    p = vbic.project_curve(vbic.curve("line:length=0.2"), vbic.CurvePlane([1.0, 0, 1.5], [1, 0, 0]),
                           vbic.DirectedProjector(points), 21)
    assert p.ok.all()
    k = 1000.0
    traj = vbic.InteractionTrajectory(p.theta, p.footpoints, p.normals, force_N=5.0, stiffness_x_N_per_m=k,
                                      speed_mps=0.05, max_accel_mps2=0.1)
    assert len(traj) == 21
    length = np.linalg.norm(np.diff(p.footpoints, axis=0), axis=1).sum()
    assert traj.duration == pytest.approx(length / 0.05 + 0.05 / 0.1, rel=1e-9)  # trapezoid, cruise reached
    start = traj.at(0.0)
    assert start["f_d"] == 5.0 and start["delta_off"] == pytest.approx(5.0 / k)
    np.testing.assert_allclose(start["p_WF"], p.footpoints[0])
    X = start["X_WD"]
    assert X.shape == (4, 4)
    np.testing.assert_allclose(X[:3, 3], p.footpoints[0] - 5.0 / k * p.normals[0], atol=1e-12)  # eq. (7)
    np.testing.assert_allclose(X[:3, 0], -p.normals[0], atol=1e-12)  # the tool axis into the surface
    np.testing.assert_allclose(X[:3, :3] @ X[:3, :3].T, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(start["F_D"], [0, 0, 0, 5.0, 0, 0], atol=1e-12)
    states = traj.at(np.linspace(0, traj.duration, 50))
    assert states["X_WD"].shape == (50, 4, 4) and states["V_WD_W"].shape == (50, 6)
    np.testing.assert_allclose(states["p_WF"][-1], p.footpoints[-1], atol=1e-12)
    assert (np.diff(states["arc_length"]) >= 0).all()


def test_bad_input_raises_value_error():
    f = np.array([[1.5, 0, 1.5], [1.5, 0.1, 1.5]])
    n = np.array([[-1.0, 0, 0], [-1.0, 0, 0]])
    with pytest.raises(ValueError, match="one K"):
        vbic.InteractionTrajectory([0.0, 1.0, 2.0], f, n, force_N=5, stiffness_x_N_per_m=1000)
    with pytest.raises(ValueError, match="normal"):  # the C++ check: not unit
        vbic.InteractionTrajectory([0.0, 1.0], f, 2 * n, force_N=5, stiffness_x_N_per_m=1000)
    with pytest.raises(ValueError, match="footpoints: expected finite values"):
        vbic.InteractionTrajectory([0.0, 1.0], [[np.nan, 0, 0], [1, 0, 0]], n, force_N=5, stiffness_x_N_per_m=1000)
    with pytest.raises(ValueError):
        vbic.InteractionTrajectory([0.0, 1.0], f, n, force_N=5, stiffness_x_N_per_m=-1)
