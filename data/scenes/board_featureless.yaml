# As board.yaml, with the nearly uniform texture: where feature tracking must fail gracefully.
description: feature-poor board leaning at 45° on the ground, 1.5 m ahead
targets:
  - mesh: ../targets/board_featureless/board_featureless.obj
    pose:
      position: [1.5, 0, 0.353553]
      rpy_deg: [0, -45, 0]
