"""Point clouds in and out as NumPy arrays."""
import numpy as np
import pytest

import vbic


def test_write_then_read_is_bit_exact(tmp_path):
    rng = np.random.default_rng(1)
    # The file holds float32: values that are float32 numbers come back bit for bit.
    points = rng.uniform(-2.0, 2.0, size=(1000, 3)).astype(np.float32).astype(np.float64)
    path = tmp_path / "cloud.ply"
    vbic.write_point_cloud(path, points)
    back = vbic.read_point_cloud(path)
    assert back.dtype == np.float64 and back.shape == (1000, 3)
    assert back.tobytes() == points.tobytes()


def test_reads_the_text_formats_as_numpy_writes_them(tmp_path):
    points = np.array([[0.0, 1.0, 2.0], [0.5, -0.25, 3.125], [1e-3, 2e-3, -4.0]])
    np.savetxt(tmp_path / "cloud.xyz", points)
    np.testing.assert_array_equal(vbic.read_point_cloud(str(tmp_path / "cloud.xyz")), points)


def test_reads_the_bundled_cloud(source_dir):
    points = vbic.read_point_cloud(source_dir / "data/clouds/half_cylinder.ply")
    assert points.shape == (100000, 3) and np.isfinite(points).all()


def test_accepts_any_real_dtype_and_lists(tmp_path):
    vbic.write_point_cloud(tmp_path / "i.ply", np.array([[1, 2, 3], [4, 5, 6]], dtype=np.int32))
    vbic.write_point_cloud(tmp_path / "l.ply", [[1.0, 2.0, 3.0]])
    np.testing.assert_array_equal(vbic.read_point_cloud(tmp_path / "i.ply"), [[1, 2, 3], [4, 5, 6]])
    np.testing.assert_array_equal(vbic.read_point_cloud(tmp_path / "l.ply"), [[1, 2, 3]])


@pytest.mark.parametrize(
    "points, message",
    [
        (np.zeros((4, 2)), r"write_point_cloud: points: expected an array of shape \(N, 3\), got shape \(4, 2\)"),
        (np.zeros(3), r"expected an array of shape \(N, 3\), got shape \(3,\)"),
        (np.zeros((2, 3), dtype=complex), r"expected real numbers \(a float or int dtype\), got dtype complex128"),
        (np.zeros((2, 3), dtype=bool), r"got dtype bool"),
        (np.array([[0.0, 0.0, 0.0], [1.0, np.inf, 0.0]]), r"expected finite values, got inf in row 1"),
        (None, r"expected an array of shape \(N, 3\), got None"),
    ],
)
def test_a_bad_array_raises_value_error_naming_it(tmp_path, points, message):
    with pytest.raises(ValueError, match=message):
        vbic.write_point_cloud(tmp_path / "bad.ply", points)
    assert not (tmp_path / "bad.ply").exists()


def test_the_library_rejects_what_is_beyond_its_bounds(tmp_path):
    # The C++ writer's own check (beyond 1e6 m), its message as it is.
    with pytest.raises(ValueError, match="point 0"):
        vbic.write_point_cloud(tmp_path / "far.ply", [[2e6, 0.0, 0.0]])


def test_file_errors(tmp_path):
    with pytest.raises(FileNotFoundError, match="does not exist"):
        vbic.read_point_cloud(tmp_path / "missing.ply")
    (tmp_path / "bad.ply").write_text("ply\nformat ascii 1.0\nelement vertex lots\nend_header\n")
    with pytest.raises(ValueError, match="bad.ply"):
        vbic.read_point_cloud(tmp_path / "bad.ply")
    with pytest.raises(ValueError, match=r"expected a \.ply path"):
        vbic.write_point_cloud(tmp_path / "cloud.xyz", np.zeros((1, 3)))
