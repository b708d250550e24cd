# A case built to check the realistic plant on something no plant figure was tuned on (issue 19
# §1): a circle near the dome's apex, the dome turned 15° about the vertical and off the start's
# axis, the force ramping 4 → 6 N, an RGB-D camera. Flown with the exact plant and with
# `--set plant.preset=realistic` (docs/benchmarks.md, 2026-12-20 "Plant mismatch").
description: circle of radius 6 cm near the apex of a dome turned 15 deg, 4 to 6 N, rgbd
seed: 1
target:
  mesh: ../../data/targets/dome/dome.obj
  pose: {position: [1.5, 0.15, 1.35], rpy_deg: [0, -90, -15]}   # apex towards the robot (-x), turned 15°
  bounding_box: {centre: [1.39, 0.18, 1.35], size: [0.45, 0.95, 0.95]}
robot: {start_position: [0.2, 0, 0.3]}
camera: {mode: rgbd, rate_hz: 10}
scan: {standoff_m: 0.9, arc_deg: 60, passes: 2, speed_mps: 0.15}
curve: {spec: "circle:r=0.06", origin: [0.8, 0.18, 1.35], direction: [1, 0, 0], up: [0, 0, 1], samples: 100}
force: {start_N: 4, end_N: 6}
