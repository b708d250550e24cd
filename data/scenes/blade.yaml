# A wind-turbine blade section hanging vertically (span 0.9–2.1 m height), its upper surface
# (target +y) towards the origin, the leading edge towards world -y.
description: blade section, span vertical, 1.5 m ahead
targets:
  - mesh: ../targets/blade/blade.obj
    pose:
      position: [1.55, 0, 0.9]
      rpy_deg: [0, 0, 90]                   # target +y to world -x, target x (chord) to world +y
