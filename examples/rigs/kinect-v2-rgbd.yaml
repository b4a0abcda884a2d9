# rig.yaml for a Kinect v2-like RGB-D camera (1920 x 1080 colour, depth registered to it in
# millimetres) on two hobby servos: the paper's set-up (docs/dataset-format.md).
format: pantilt-dataset/1
camera:
  width: 1920
  height: 1080
  fx: 1081.37            # the device's factory intrinsics (or --camera-file, or leave
  fy: 1081.37            # fx..distortion out to estimate them from the sweep)
  cx: 959.5
  cy: 539.5
  distortion: [0, 0, 0, 0, 0]
  depth_scale_m: 0.001   # metres per depth unit
board:
  cols: 10
  rows: 7
  square_m: 0.1
servo:
  pan_rest_us: 1500
  tilt_rest_us: 1500
  pan_gain_deg_per_us: 0.09
  tilt_gain_deg_per_us: 0.09
