# Crack inspection: a 50 cm line along the front of a horizontal pipe (r 15 cm), pressing 4 N.
description: line of 50 cm along a horizontal pipe, 4 N, stereo
seed: 1
target:
  mesh: @DATA@/targets/pipe/pipe.obj
  pose: {position: [1.65, 0, 1.5], orientation_wxyz: [0.7071068, 0.7071068, 0, 0]}   # axis along y
  bounding_box: {centre: [1.65, 0, 1.5], size: [0.35, 1.25, 0.35]}
robot: {start_position: [0.2, 0, 0.3]}
camera: {mode: stereo, rate_hz: 10}
scan: {standoff_m: 0.8, arc_deg: 60, passes: 2, speed_mps: 0.15}
curve: {spec: "line:length=0.5", origin: [0.8, 0, 1.5], direction: [1, 0, 0], up: [0, 0, 1], samples: 100}
force: {start_N: 4, end_N: 4}
