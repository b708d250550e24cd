width: 640
height: 480
fx: 500
fy: 500
cx: 319.5
cy: 239.5
fx: 600
