# With 1 N wind gusts. A 16 cm horizontal line on the dome (a spherical cap, R 0.5 m) lying on
# its side towards the robot, 31° above its pole: the normal pitches 31° up all along and yaws
# ±9°. The roll about the tool is left to the planner (no `roll_deg` given). Issue 17.
description: 16 cm line across the dome 31 deg above its pole, 4 N, roll free, stereo, wind gusts 1 N
seed: 1
target:
  mesh: ../targets/dome/dome.obj
  pose: {position: [1.5, 0, 1.3], rpy_deg: [0, -90, 0]}   # apex towards the robot (-x)
  bounding_box: {centre: [1.38, 0, 1.3], size: [0.3, 0.9, 0.9]}
robot: {start_position: [0.2, 0, 0.3]}
camera: {mode: stereo, rate_hz: 10}
scan: {standoff_m: 0.9, arc_deg: 60, passes: 2, speed_mps: 0.15}
curve: {spec: "line:length=0.16", origin: [0.8, 0, 1.5575], direction: [1, 0, 0], up: [0, 0, 1], samples: 100}
force: {start_N: 4, end_N: 4}
# The force loop on, with a force/torque sensor of the kind a tool carries: 0.02 N noise per
# sample, a 0.02 N bias left after taring, a 100 Hz filter (docs/control.md, "The force loop").
gains: {force_feedback: true}
noise: {wind_gust_N: 1, force_sensor_noise_N: 0.02, force_sensor_bias_N: 0.02, force_sensor_bandwidth_hz: 100}
