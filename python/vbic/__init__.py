"""vbic from Python: the library of vision-based impedance control (see the README).

Point clouds in and out as NumPy arrays, curves and their sampling, the directed projection of a
curve onto a cloud with its normals, the interaction trajectory, mapping an image sequence, and a
whole mission in the simulator. Arrays are (N, 3) float64 in metres unless a docstring says
otherwise. Invalid input raises ValueError with the library's message (FileNotFoundError for a
missing file); the long calls release the GIL.

    import numpy as np, vbic
    cloud = vbic.read_point_cloud("data/clouds/half_cylinder.ply")
    plane = vbic.CurvePlane(origin=[0, 0, 0.6], direction=[0, 0, -1])
    p = vbic.project_curve(vbic.curve("circle:r=0.15"), plane, vbic.DirectedProjector(cloud), 200)
    p.footpoints[p.ok], p.normals[p.ok]
"""
from __future__ import annotations

import json
import math
import numbers
import os
import pathlib
import tempfile
from typing import Any, Callable, Iterable, Mapping, NamedTuple, Optional, Union

from . import _vbic
from ._vbic import (
    FOOTPOINT_STATUSES,
    Curve,
    CurvePlane,
    DirectedProjector,
    InteractionTrajectory,
    Projection,
    ProjectionParams,
    curve,
    map_dataset,
    polyline,
    project_curve,
    read_point_cloud,
    write_point_cloud,
)

__all__ = [
    "FOOTPOINT_STATUSES",
    "Curve",
    "CurvePlane",
    "DirectedProjector",
    "InteractionTrajectory",
    "Projection",
    "ProjectionParams",
    "ScenarioRun",
    "curve",
    "map_dataset",
    "polyline",
    "project_curve",
    "read_point_cloud",
    "run_scenario",
    "write_point_cloud",
]

PathLike = Union[str, "os.PathLike[str]"]


class ScenarioRun(NamedTuple):
    """What run_scenario returns: metrics.json as a dict, and the folder holding the run's outputs."""

    metrics: dict
    out: pathlib.Path


def _yaml_value(key: str, value: Any) -> str:
    """An override's value in YAML syntax, as `vbic run --set key=value` takes it."""
    if isinstance(value, str):
        return value
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, numbers.Integral):
        return str(int(value))
    if isinstance(value, numbers.Real):
        if not math.isfinite(value):
            raise ValueError(f"run_scenario: overrides[{key!r}]: expected a finite number, got {value!r}")
        return repr(float(value))
    if isinstance(value, Iterable):
        return "[" + ", ".join(_yaml_value(key, v) for v in value) + "]"
    raise ValueError(f"run_scenario: overrides[{key!r}]: expected a str, number, bool or a list of them, got {type(value).__name__}")


def _new_or_empty_folder(path: pathlib.Path, what: str) -> None:
    if path.exists() and (not path.is_dir() or any(path.iterdir())):
        raise ValueError(f"run_scenario: {what} '{path}' exists and is not an empty folder")


def run_scenario(
    path: PathLike,
    seed: Optional[int] = None,
    overrides: Optional[Union[Mapping[str, Any], Iterable[str]]] = None,
    out: Optional[PathLike] = None,
    *,
    dump_every: int = 0,
    record: Optional[PathLike] = None,
    progress: Optional[Callable[[str], None]] = None,
) -> ScenarioRun:
    """Runs a scenario's whole mission in the simulator, as `vbic run` does (docs/scenario.md),
    without the PNG figures (tools/plot_run.py OUT draws them).

    seed: replaces the scenario's seed (None: the file's). overrides: {dotted.key: value} applied
    before the checks, as `--set key=value` (values: str in YAML syntax, numbers, bools, lists), or
    "key=value" strings. out: a new or empty folder for the outputs (None: a new temporary folder,
    left for the caller). dump_every: camera frames every N scan frames into out/frames (a vbic
    frame folder map_dataset reads). record: a new folder for the EuRoC-layout recording.
    progress: called with each progress line. Returns ScenarioRun(metrics, out), metrics being
    metrics.json (status "ok" or the phase's status that stopped the run; a run that fails is a
    result, not an exception). Raises ValueError for a bad scenario or override (the message names
    the key and line; an override's names "--set"), FileNotFoundError for a missing file, and
    KeyboardInterrupt at the next progress line after Ctrl-C.
    """
    texts: list
    if overrides is None:
        texts = []
    elif isinstance(overrides, Mapping):
        texts = [f"{key}={_yaml_value(key, value)}" for key, value in overrides.items()]
    elif isinstance(overrides, str):
        texts = [overrides]
    else:
        texts = list(overrides)
    if out is None:
        out_dir = pathlib.Path(tempfile.mkdtemp(prefix=f"vbic-{pathlib.Path(path).stem}-"))
    else:
        out_dir = pathlib.Path(out)
        _new_or_empty_folder(out_dir, "out")
    if record is not None:
        _new_or_empty_folder(pathlib.Path(record), "record")
    try:
        _vbic._run_mission(os.fspath(path), texts, seed, out_dir, dump_every,
                           None if record is None else pathlib.Path(record), progress)
    except BaseException:
        if out is None and not any(out_dir.iterdir()):
            out_dir.rmdir()  # refused before it wrote anything: no empty folder left behind
        raise
    with open(out_dir / "metrics.json", encoding="utf-8") as f:
        metrics = json.load(f)
    return ScenarioRun(metrics, out_dir)
