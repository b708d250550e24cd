# With 1 N wind gusts. A circle on the dome (a spherical cap, R 0.5 m) lying on its side towards the robot, 32° above
# its pole: the normal pitches 25–39° up and yaws ±8°, a doubly curved path. The roll about the
# tool is left to the planner (no `roll_deg` given). Issue 17.
description: circle of radius 6 cm on the dome 32 deg above its pole, 4 N, roll free, stereo, wind gusts 1 N
seed: 1
target:
  mesh: ../targets/dome/dome.obj
  pose: {position: [1.5, 0, 1.3], rpy_deg: [0, -90, 0]}   # apex towards the robot (-x)
  bounding_box: {centre: [1.38, 0, 1.3], size: [0.3, 0.9, 0.9]}
robot: {start_position: [0.2, 0, 0.3]}
camera: {mode: stereo, rate_hz: 10}
scan: {standoff_m: 0.9, arc_deg: 60, passes: 2, speed_mps: 0.15}
curve: {spec: "circle:r=0.06", origin: [0.8, 0, 1.565], direction: [1, 0, 0], up: [0, 0, 1], samples: 100}
force: {start_N: 4, end_N: 4}
noise: {wind_gust_N: 1}
