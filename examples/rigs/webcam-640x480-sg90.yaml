# rig.yaml for a 640 x 480 USB webcam on two SG90 micro servos, for pt_calibrate --rig (a live
# session) or a dataset you record yourself (docs/dataset-format.md). Copy it and change what
# differs: the board you printed, your servos' rest pulses.
format: pantilt-dataset/1
camera:
  width: 640             # only the image size: the sweep estimates the intrinsics
  height: 480            # (or give fx, fy, cx, cy and distortion, or --camera-file)
board:
  cols: 9                # inner corners (a 10 x 7 squares board has 9 x 6)
  rows: 6
  square_m: 0.025        # measure the printed squares: a wrong size scales every distance
servo:
  pan_rest_us: 1500      # the pose that defines the world frame: both servos here
  tilt_rest_us: 1500
  # SG90 datasheet: about 180 deg over 500..2400 us. The calibration fits the true gain; a
  # few percent off here does not matter. deg/us is converted to rad/us on reading.
  pan_gain_deg_per_us: 0.095
  tilt_gain_deg_per_us: 0.095
