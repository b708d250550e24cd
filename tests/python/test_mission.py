"""run_scenario (vbic run) and map_dataset (vbic map) on the short mission of the test suite."""
import _thread
import json
import tempfile
import threading
import time

import numpy as np
import pytest

import vbic

QUICK = "tests/scenario/data/quick_half_cylinder.yaml"


def in_first_camera(tum):
    """Positions p_C0C of TUM rows (t, p_WC, q_WC as x y z w) in the first row's camera frame."""
    p_WC = tum[:, 1:4]
    x, y, z, w = tum[0, 4:8]
    R_WC0 = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                      [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                      [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    return (p_WC - p_WC[0]) @ R_WC0  # R_WC0ᵀ (p_WC − p_WC0), row by row


@pytest.fixture(scope="module")
def run(tmp_path_factory, source_dir):
    out = tmp_path_factory.mktemp("run") / "out"
    lines = []
    start = time.perf_counter()
    result = vbic.run_scenario(source_dir / QUICK, seed=1, out=out, dump_every=1, progress=lines.append)
    return result, lines, time.perf_counter() - start


def test_the_mission_runs_and_returns_its_metrics(run):
    (metrics, out), lines, wall_s = run
    assert wall_s < 60
    assert metrics["status"] == "ok", metrics["message"]
    assert metrics["seed"] == 1
    assert [p["name"] for p in metrics["phases"]][:2] == ["takeoff", "scan"]
    with open(out / "metrics.json") as f:
        assert json.load(f) == metrics
    for name in ("log.csv", "map.ply", "dense.ply", "projected.csv", "footpoints.ply"):
        assert (out / name).is_file(), name
    assert metrics["planning"]["ok_fraction"] == 1.0
    assert metrics["interaction"]["force_rmse_N"] < 0.3 and metrics["interaction"]["contact_fraction"] > 0.99
    assert any("slide" in line for line in lines)
    # The outputs read back with vbic's own reader.
    assert vbic.read_point_cloud(out / "dense.ply").shape == (metrics["mapping"]["dense_points"], 3)


def test_map_dataset_maps_the_runs_frames_as_the_mission_did(run):
    (metrics, out), _, _ = run
    frames = out / "frames"
    m = vbic.map_dataset(frames, "vbic", frames / "camera.yaml", dense=True)
    assert m["ok"], m["message"]
    # The mission's mapping ran the same session on the same (lossless) images.
    assert m["summary"]["frames"] == metrics["mapping"]["frames"]
    assert m["summary"]["keyframes"] == metrics["mapping"]["keyframes"]
    assert m["points"].shape == (metrics["mapping"]["map_points"], 3)
    assert m["dense"].shape == (metrics["mapping"]["dense_points"], 3)
    assert m["tracked"].all() and (m["status"] == "ok").all()
    # Against the truth (the dumped X_WC) and the mission's own estimate (trajectory_estimated.txt,
    # in W through the map's registration), both expressed in M, the first camera's frame.
    truth = np.loadtxt(frames / "poses.txt")
    estimate = np.loadtxt(out / "trajectory_estimated.txt")
    assert len(truth) == len(estimate) == len(m["poses"])
    np.testing.assert_allclose(m["timestamps"], truth[:, 0], atol=1e-6)
    p_MC_true, p_MC_mission = in_first_camera(truth), in_first_camera(estimate)
    errors = np.linalg.norm(m["poses"][:, :3, 3] - p_MC_true, axis=1)
    assert np.sqrt(np.mean(errors**2)) < 0.01 and errors.max() < 0.02, errors
    np.testing.assert_allclose(m["poses"][:, :3, 3], p_MC_mission, atol=2e-6)  # TUM files: 9 digits
    np.testing.assert_allclose(m["poses"][0], np.eye(4), atol=1e-9)
    assert m["keyframe_poses"].shape == (m["summary"]["keyframes"], 4, 4)
    assert (m["observations"] >= 3).all()


def test_map_dataset_reads_the_calibration_files_vbic_map_reads(run, tmp_path):
    """The run's pair written as a Kalibr camchain (pinhole, no distortion: nothing to remap) maps
    to the same poses, to the bit, as through vbic's own camera.yaml."""
    (_, out), _, _ = run
    frames = out / "frames"
    field = {}
    for line in (frames / "camera.yaml").read_text().splitlines():
        if ":" in line and not line.lstrip().startswith("#"):
            key, value = line.split(":", 1)
            field[key.strip()] = value.split("#")[0].strip()
    camera = (
        "  camera_model: pinhole\n  distortion_coeffs: [0.0, 0.0, 0.0, 0.0]\n  distortion_model: radtan\n"
        f"  intrinsics: [{field['fx']}, {field['fy']}, {field['cx']}, {field['cy']}]\n"
        f"  resolution: [{field['width']}, {field['height']}]\n"
    )
    chain = tmp_path / "camchain.yaml"
    chain.write_text(
        "cam0:\n  cam_overlaps: [1]\n" + camera + "  rostopic: /cam0/image_raw\n"
        "cam1:\n  T_cn_cnm1:\n"
        f"  - [1.0, 0.0, 0.0, -{field['baseline']}]\n  - [0.0, 1.0, 0.0, 0.0]\n"
        "  - [0.0, 0.0, 1.0, 0.0]\n  - [0.0, 0.0, 0.0, 1.0]\n"
        "  cam_overlaps: [0]\n" + camera + "  rostopic: /cam1/image_raw\n"
    )
    a = vbic.map_dataset(frames, "vbic", frames / "camera.yaml")
    b = vbic.map_dataset(frames, "vbic", chain)
    assert a["ok"] and b["ok"], (a["message"], b["message"])
    np.testing.assert_array_equal(a["poses"], b["poses"])
    np.testing.assert_array_equal(a["points"], b["points"])


def test_map_dataset_bad_input(run, tmp_path):
    (_, out), _, _ = run
    with pytest.raises(ValueError, match="calib is needed for a vbic dataset"):
        vbic.map_dataset(out / "frames", "vbic")
    with pytest.raises(ValueError, match="tum-rgbd"):  # the C++ lists the formats
        vbic.map_dataset(out / "frames", "kitti", out / "frames" / "camera.yaml")
    with pytest.raises(FileNotFoundError, match="dataset"):
        vbic.map_dataset(tmp_path / "none", "vbic", out / "frames" / "camera.yaml")
    (tmp_path / "camera.yaml").write_text("fx: 500\n")
    with pytest.raises(ValueError, match="camera.yaml"):
        vbic.map_dataset(out / "frames", "vbic", tmp_path / "camera.yaml")


def test_run_scenario_bad_input(source_dir, tmp_path, monkeypatch):
    with pytest.raises(ValueError, match="scan.passes"):
        vbic.run_scenario(source_dir / QUICK, overrides={"scan.passes": "many"}, out=tmp_path / "a")
    with pytest.raises(ValueError, match="nosuch"):
        vbic.run_scenario(source_dir / QUICK, overrides={"nosuch.key": 1}, out=tmp_path / "b")
    tempdir = tmp_path / "temporary"
    tempdir.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(tempdir))  # where out=None makes its folder
    with pytest.raises(FileNotFoundError):
        vbic.run_scenario(tmp_path / "none.yaml")
    with pytest.raises(ValueError, match="scan.passes"):
        vbic.run_scenario(source_dir / QUICK, overrides=["scan.passes=many"])
    assert not any(tempdir.iterdir()), "a refused run left its temporary folder"
    (tmp_path / "busy").mkdir()
    (tmp_path / "busy" / "notes.txt").write_text("mine")
    with pytest.raises(ValueError, match="not an empty folder"):
        vbic.run_scenario(source_dir / QUICK, out=tmp_path / "busy")
    assert not (tmp_path / "a").exists() and not (tmp_path / "b").exists()


def test_overrides_reach_the_scenario(source_dir, tmp_path):
    # A curve off the panel: the plan stops the run with its status, a result and not an error.
    metrics, out = vbic.run_scenario(source_dir / QUICK, out=tmp_path / "off",
                                     overrides={"curve.origin": [0.8, 2.0, 1.5], "scan.passes": 1})
    assert metrics["status"] != "ok" and out == tmp_path / "off"
    assert metrics["phases"][-1]["name"] == "plan"


def test_the_readme_example_runs(source_dir, tmp_path, monkeypatch):
    text = (source_dir / "README.md").read_text()
    section = text[text.index("## From Python"):]
    example = section[section.index("```python\n") + len("```python\n"):section.index("\n```\n")]
    monkeypatch.chdir(source_dir)
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))  # run_scenario's folder, out=None
    exec(compile(example, "README.md", "exec"), {})
    assert len(list(tmp_path.glob("vbic-quick_half_cylinder-*/metrics.json"))) == 1


def test_ctrl_c_and_a_failing_progress_callback_stop_the_run(source_dir, tmp_path):
    class Stop(Exception):
        pass

    def progress(line):
        raise Stop(line)

    with pytest.raises(Stop, match="scan"):
        vbic.run_scenario(source_dir / QUICK, out=tmp_path / "a", progress=progress)
    timer = threading.Timer(0.2, _thread.interrupt_main)  # as Ctrl-C would, while the C++ runs
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            vbic.run_scenario(source_dir / QUICK, out=tmp_path / "b")
    finally:
        timer.cancel()
