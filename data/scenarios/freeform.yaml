# A lemniscate on a freeform double-curved panel, with a force rising from 3 to 6 N along it.
description: lemniscate (a = 15 cm) on a freeform panel, 3 to 6 N, stereo
seed: 1
target:
  mesh: ../targets/freeform/freeform.obj
  pose: {position: [1.6, 0, 1.5], rpy_deg: [0, -90, 0]}   # its +z (outwards) towards the robot
  bounding_box: {centre: [1.55, 0, 1.5], size: [0.3, 1.05, 1.05]}
robot: {start_position: [0.2, 0, 0.3]}
camera: {mode: stereo, rate_hz: 10}
scan: {standoff_m: 0.9, arc_deg: 60, passes: 2, speed_mps: 0.15}
curve: {spec: "lemniscate:a=0.15", origin: [0.8, 0, 1.5], direction: [1, 0, 0], up: [0, 0, 1], samples: 150}
force: {start_N: 3, end_N: 6}
