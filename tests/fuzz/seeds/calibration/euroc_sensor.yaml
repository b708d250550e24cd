# General sensor definitions.
sensor_type: camera
comment: right camera (render_scan)

# Sensor extrinsics wrt. the body-frame.
T_BS:
  cols: 4
  rows: 4
  data: [-0.0083572075234013155, -0.99928908323769283, 0.036762551657660666, -0.020610265174308473,
         0.99915048105637871, -0.0098283868792721201, -0.040021481933562308, -0.010007077699547173,
         0.040354346571564087, 0.036396853343698791, 0.99852230610009884, 0.010924822295315627,
         0, 0, 0, 1]

# Camera specific definitions.
rate_hz: 10
resolution: [640, 480]
camera_model: pinhole
intrinsics: [464, 463, 317, 242] #fu, fv, cu, cv
distortion_model: radial-tangential
distortion_coefficients: [-0.27000000000000002, 0.074999999999999997, -0.00020000000000000001, 0.0001]
