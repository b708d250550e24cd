# The paper's first experiment: a circle on a tilted planar board. The board stands turned 30°
# about the vertical and leans back 10°, so the tool must turn and tilt to stay normal to it.
description: circle of radius 12 cm on a board turned 30 deg and leaning back 10 deg, 5 N, stereo
seed: 1
target:
  mesh: ../targets/board/board.obj
  pose: {position: [1.6, 0, 1.5], rpy_deg: [0, -80, 30]}   # its face (+z of the board) towards the robot
  bounding_box: {centre: [1.6, 0, 1.5], size: [0.6, 0.9, 1.05]}
robot: {start_position: [0.2, 0, 0.3]}
camera: {mode: stereo, rate_hz: 10}
scan: {standoff_m: 0.9, arc_deg: 60, passes: 2, speed_mps: 0.15}
curve: {spec: "circle:r=0.12", origin: [0.8, 0, 1.5], direction: [1, 0, 0], up: [0, 0, 1], samples: 100}
force: {start_N: 5, end_N: 5}
