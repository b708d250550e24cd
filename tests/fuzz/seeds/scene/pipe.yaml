# A horizontal pipe (r = 0.15 m, 1.2 m long) across the view along world y, nearest side 1.5 m ahead.
description: horizontal pipe, 1.5 m ahead at 1.5 m height
targets:
  - mesh: @DATA@/targets/pipe/pipe.obj
    pose:
      position: [1.65, 0, 1.5]
      orientation_wxyz: [0.7071068, 0.7071068, 0, 0]   # roll 90°: target axis z to world -y
