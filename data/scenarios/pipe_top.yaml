# Built infeasible: an arc over the front-top quarter of a horizontal pipe (r 15 cm), projected
# from 45° above, where the normal pitches from about 10° to 80° up. The tool would point nearly
# straight down; the 47°-tilted hexarotor cannot hold that with 4 N pressed, and the plan must
# say `infeasible` before the approach, naming the sample and the rotor. Issue 17.
description: arc over the front-top quarter of a horizontal pipe, 4 N, stereo (built infeasible)
seed: 1
target:
  mesh: ../targets/pipe/pipe.obj
  pose: {position: [1.65, 0, 1.3], orientation_wxyz: [0.7071068, 0.7071068, 0, 0]}   # axis along y
  bounding_box: {centre: [1.65, 0, 1.3], size: [0.35, 1.25, 0.35]}
robot: {start_position: [0.2, 0, 0.3]}
camera: {mode: stereo, rate_hz: 10}
scan: {standoff_m: 0.8, arc_deg: 60, passes: 2, speed_mps: 0.15}
curve: {spec: "line:length=0.18", origin: [1.04, 0, 1.91], direction: [1, 0, -1], up: [0, 1, 0], samples: 60}
force: {start_N: 4, end_N: 4}
