# A raster over a wind-turbine blade section (NACA 0018, twisted, tapered), span vertical:
# four passes of 20 cm across the chord, 5 N, from an RGB-D camera (the paper's D435 setup).
description: raster of 4 lines 20 x 20 cm on a blade section, 5 N, RGB-D
seed: 1
target:
  mesh: ../targets/blade/blade.obj
  pose: {position: [1.55, 0, 0.9], rpy_deg: [0, 0, 90]}   # span up, chord along y, suction side to -x
  bounding_box: {centre: [1.55, 0.1, 1.5], size: [0.25, 0.65, 1.25]}
robot: {start_position: [0.2, 0, 0.3]}
camera: {mode: rgbd, rate_hz: 10}
scan: {standoff_m: 0.8, arc_deg: 60, passes: 2, speed_mps: 0.15}
# The blade's texture has smooth patches that neither the features nor the stereo map: gaps of
# up to 1.5 cm along the raster are bridged from their neighbours (reported in metrics.json).
curve: {spec: "raster:width=0.2,height=0.2,lines=4", origin: [0.8, 0.1, 1.5], direction: [1, 0, 0], up: [0, 0, 1],
        samples: 200, bridge_gaps_m: 0.015}
force: {start_N: 5, end_N: 5}
