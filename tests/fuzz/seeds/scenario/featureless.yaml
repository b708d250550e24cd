# A feature-poor board: the mapping cannot start, and the run must stop before flying at it.
description: feature-poor board standing 1.5 m ahead (expected status tracking_lost)
seed: 1
target:
  mesh: @DATA@/targets/board_featureless/board_featureless.obj
  pose: {position: [1.5, 0, 1.5], rpy_deg: [0, -90, 0]}
  bounding_box: {centre: [1.5, 0, 1.5], size: [0.1, 0.9, 1.05]}
robot: {start_position: [0.2, 0, 0.3]}
camera: {mode: stereo, rate_hz: 10}
scan: {standoff_m: 0.9, arc_deg: 40, passes: 1, speed_mps: 0.15}
curve: {spec: "circle:r=0.1", origin: [0.8, 0, 1.5], direction: [1, 0, 0], up: [0, 0, 1]}
