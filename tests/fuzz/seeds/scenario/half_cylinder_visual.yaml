# The paper's second experiment with its future work: the loop closed on vision, not motion capture.
description: circle of radius 10 cm on the half-cylinder panel, 5 N, stereo, flown on the camera and an IMU (no motion capture)
seed: 1
target:
  mesh: @DATA@/targets/half_cylinder/half_cylinder.obj
  # The panel stands with its axis vertical (target y to world z), crest at x = 1.5 m facing -x:
  # following its normals then asks the vehicle to turn in yaw, not to pitch.
  pose: {position: [1.8, 0, 1.5], rpy_deg: [90, 0, -90]}
  bounding_box: {centre: [1.65, 0, 1.5], size: [0.35, 0.65, 0.85]}  # all the robot is told
  stiffness_N_per_m: 1.0e4
  damping_N_s_per_m: 50
  friction: 0.3
# The camera sees the panel from the start, where the robot knows its pose: the map is
# anchored there and the camera keeps the estimate on track from the first second.
robot: {start_position: [0.55, 0, 1.3]}
camera: {mode: stereo, width: 640, height: 480, hfov_deg: 66, baseline_m: 0.061, rate_hz: 10}
scan: {standoff_m: 0.9, arc_deg: 60, passes: 2, speed_mps: 0.15}
curve:
  spec: circle:r=0.1
  origin: [0.8, 0, 1.5]       # the plane the user draws on, in front of the panel
  direction: [1, 0, 0]        # projected along +x onto the panel
  up: [0, 0, 1]
  samples: 100
  roll_deg: 0
force: {start_N: 5, end_N: 5}
timing: {slide_speed_mps: 0.05, max_accel_mps2: 0.1, approach_speed_mps: 0.05}
state_source: visual
