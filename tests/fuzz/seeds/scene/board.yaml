# The textured board (1.0 m x 0.8 m) standing on the ground 1.5 m ahead of the origin, leaning
# back 45°: its face (target +z) looks at the origin and up. Pitch −45° about y, as a quaternion.
description: textured board leaning at 45° on the ground, 1.5 m ahead
targets:
  - mesh: @DATA@/targets/board/board.obj
    pose:
      position: [1.5, 0, 0.353553]          # lower edge on the ground: 0.5 m · sin 45°
      orientation_wxyz: [0.9238795, 0, -0.3826834, 0]
