cam0:
  cam_overlaps: [1]
  camera_model: pinhole
  distortion_coeffs: [-0.2795, 0.0711, 0.00021, 2.1e-05]
  distortion_model: radtan
  intrinsics: [459.75, 458.5, 367.0, 248.25]
  resolution: [752, 480]
  rostopic: /cam0/image_raw
cam1:
  T_cn_cnm1:
  - [0.9999972564, 0.0023121, 0.0003760, -0.1100741]
  - [-0.0023171, 0.9998980, 0.0140898, 0.0003991]
  - [-0.0003434, -0.0140907, 0.9999007, -0.0008531]
  - [0.0, 0.0, 0.0, 1.0]
  cam_overlaps: [0]
  camera_model: pinhole
  distortion_coeffs: [-0.2812, 0.0743, -0.00012, -3.1e-05]
  distortion_model: radtan
  intrinsics: [457.25, 456.0, 379.5, 255.0]
  resolution: [752, 480]
  rostopic: /cam1/image_raw
