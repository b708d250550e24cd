image_width: 640
image_height: 480
camera_name: narrow_stereo/left
camera_matrix:
  rows: 3
  cols: 3
  data: [430.5, 0, 320.25, 0, 431.25, 240.5, 0, 0, 1]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [-0.21, 0.05, 0.0004, -0.0002, 0]
rectification_matrix:
  rows: 3
  cols: 3
  data: [0.9999, 0.0099998, 0, -0.0099998, 0.9999, 0, 0, 0, 1]
projection_matrix:
  rows: 3
  cols: 4
  data: [420, 0, 322, 0, 0, 420, 241, 0, 0, 0, 1, 0]
