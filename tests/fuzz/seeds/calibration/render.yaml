# pinhole camera of the colour (left) images; pixel centres at integers,
mode: stereo
width: 640
height: 480
fx: 415.692194
fy: 415.692194
cx: 319.5
cy: 239.5
baseline: 0.061   # metres, right camera at +x of the left; 0 without a pair
depth_scale: 1000   # depth PNG value per metre; a 0 pixel has no depth
