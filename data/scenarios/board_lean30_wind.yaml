# With 1 N wind gusts. A circle on a board leaning back 30° and turned 30° about the vertical: the normal turns in
# pitch (30° up) as well as yaw, so the vehicle presses nose-down. Issue 17.
description: circle of radius 12 cm on a board turned 30 deg and leaning back 30 deg, 5 N, stereo, wind gusts 1 N
seed: 1
target:
  mesh: ../targets/board/board.obj
  pose: {position: [1.6, 0, 1.5], rpy_deg: [0, -60, 30]}   # its face (+z) towards the robot and 30° up
  bounding_box: {centre: [1.6, 0, 1.5], size: [0.7, 0.95, 0.95]}
robot: {start_position: [0.2, 0, 0.3]}
camera: {mode: stereo, rate_hz: 10}
scan: {standoff_m: 0.9, arc_deg: 60, passes: 2, speed_mps: 0.15}
curve: {spec: "circle:r=0.12", origin: [0.8, 0, 1.5], direction: [1, 0, 0], up: [0, 0, 1], samples: 100}
force: {start_N: 5, end_N: 5}
# The force loop on, with a force/torque sensor of the kind a tool carries: 0.02 N noise per
# sample, a 0.02 N bias left after taring, a 100 Hz filter (docs/control.md, "The force loop").
gains: {force_feedback: true}
noise: {wind_gust_N: 1, force_sensor_noise_N: 0.02, force_sensor_bias_N: 0.02, force_sensor_bandwidth_hz: 100}
