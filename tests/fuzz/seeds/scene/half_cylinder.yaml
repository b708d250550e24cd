# A half-cylinder panel like the paper's (our dimensions, r = 0.3 m, 0.8 m long; the paper gives none) at hover height, axis horizontal along
# world y, convex side towards the origin: its crest is at x = 1.5 m.
description: half-cylinder panel, crest 1.5 m ahead at 1.5 m height
targets:
  - mesh: @DATA@/targets/half_cylinder/half_cylinder.obj
    pose:
      position: [1.8, 0, 1.5]
      rpy_deg: [0, -90, 0]                  # target +z (the crest) to world -x, target x up
