# A spherical cap (R = 0.5 m, 60° half-angle) facing the origin, its apex 1.5 m ahead at hover height.
description: dome facing the robot, apex 1.5 m ahead at 1.5 m height
targets:
  - mesh: ../targets/dome/dome.obj
    pose:
      position: [1.75, 0, 1.5]              # apex 0.25 m above the base centre
      rpy_deg: [0, -90, 0]
