"""Curves and their sampling, the curve plane."""
import numpy as np
import pytest

import vbic


def test_specs_and_factories_make_the_same_curves():
    for spec, made in [("circle:r=0.2", vbic.Curve.circle(0.2)), ("ellipse:a=0.3,b=0.1", vbic.Curve.ellipse(0.3, 0.1)),
                       ("line:length=0.5", vbic.Curve.line(0.5)), ("lemniscate:a=0.3", vbic.Curve.lemniscate(0.3)),
                       ("raster:width=0.4,height=0.3,lines=5", vbic.Curve.raster(0.4, 0.3, 5))]:
        c = vbic.curve(spec)
        assert c.describe() == made.describe() and (c.theta_begin, c.theta_end) == (made.theta_begin, made.theta_end)
        np.testing.assert_array_equal(c.sample(17)[1], made.sample(17)[1])


def test_circle_points_tangents_and_length():
    c = vbic.curve("circle:r=0.2")
    assert c.is_closed and c.theta_begin == 0 and c.theta_end == pytest.approx(2 * np.pi)
    np.testing.assert_allclose(c.point(np.pi / 2), [0.0, 0.2], atol=1e-15)
    theta = np.linspace(0, 2 * np.pi, 9)
    np.testing.assert_allclose(c.point(theta), 0.2 * np.c_[np.cos(theta), np.sin(theta)], atol=1e-15)
    np.testing.assert_allclose(c.tangent(theta), 0.2 * np.c_[-np.sin(theta), np.cos(theta)], atol=1e-15)
    assert c.length() == pytest.approx(2 * np.pi * 0.2, rel=1e-12)


def test_sampling_by_count_and_by_spacing():
    theta, xy = vbic.curve("circle:r=0.2").sample(100)
    assert theta.shape == (100,) and xy.shape == (100, 2)
    np.testing.assert_allclose(np.diff(theta), 2 * np.pi / 100)  # closed: the end is not repeated
    theta, xy = vbic.curve("line:length=0.5").sample(spacing_m=0.01)
    assert len(theta) == 51 and xy[0, 0] == pytest.approx(-0.25) and xy[-1, 0] == pytest.approx(0.25)
    assert len(vbic.curve("line:length=0.5").sample()[0]) == 100
    with pytest.raises(ValueError, match="not both"):
        vbic.curve("line:length=0.5").sample(10, spacing_m=0.01)
    with pytest.raises(ValueError):
        vbic.curve("line:length=0.5").sample(1)


def test_polylines_from_arrays_and_files(tmp_path):
    square = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0, 0]], float)
    c = vbic.polyline(square)
    assert c.is_closed and c.length() == pytest.approx(4.0)
    (tmp_path / "path.csv").write_text("x,y\n0,0\n1,0\n1,1\n0,1\n0,0\n")
    np.testing.assert_array_equal(vbic.curve(f"polyline:{tmp_path / 'path.csv'}").sample(8)[1], c.sample(8)[1])
    with pytest.raises(ValueError, match=r"polyline: points: expected an array of shape \(M, 2\), got shape \(4,\)"):
        vbic.polyline(np.zeros(4))
    with pytest.raises(ValueError, match="point 1 equal to point 0"):
        vbic.polyline([[0, 0], [0, 0], [1, 1]])
    with pytest.raises(FileNotFoundError):
        vbic.curve(f"polyline:{tmp_path / 'none.csv'}")


@pytest.mark.parametrize("spec, message", [("spiral:r=1", "unknown curve kind 'spiral'"),
                                           ("circle", "got 'circle'"), ("circle:r=-1", "radius .* got -1"),
                                           ("circle:r=0.2,q=1", "unknown key 'q'")])
def test_a_bad_spec_raises_value_error_with_the_message(spec, message):
    with pytest.raises(ValueError, match=message):
        vbic.curve(spec)


def test_curve_plane():
    plane = vbic.CurvePlane([0, 0, 0.6], [0, 0, -2])
    np.testing.assert_array_equal(plane.direction, [0, 0, -1])
    np.testing.assert_allclose(np.cross(plane.e1, plane.e2), plane.direction, atol=1e-15)
    np.testing.assert_allclose(plane.to_world([1.0, 2.0]), [0, 0, 0.6] + 1.0 * plane.e1 + 2.0 * plane.e2)
    assert plane.to_world(np.zeros((5, 2))).shape == (5, 3)
    np.testing.assert_allclose(vbic.CurvePlane([0, 0, 0], [1, 0, 0], up=[0, 1, 1]).e2, [0, np.sqrt(0.5), np.sqrt(0.5)])
    with pytest.raises(ValueError, match="origin"):
        vbic.CurvePlane([0, 0], [1, 0, 0])
    with pytest.raises(ValueError):
        vbic.CurvePlane([0, 0, 0], [1, 0, 0], up=[2, 0, 0])
