# The double-curved freeform panel (1 m x 1 m) upright, facing the origin, about 1.5 m ahead.
description: freeform panel, upright, about 1.5 m ahead at 1.5 m height
background_rgb: [0.55, 0.62, 0.70]
light:
  ambient: 0.35
  diffuse: 0.65
  direction: [0.5, 0.2, -1.0]               # travelling away from the light, in W
targets:
  - mesh: ../targets/freeform/freeform.obj
    pose:
      position: [1.6, 0, 1.5]
      rpy_deg: [0, -90, 0]
