# rig.yaml for a 1280 x 720 USB webcam on two MG996R servos, for pt_calibrate --rig (a live
# session) or a dataset you record yourself (docs/dataset-format.md).
format: pantilt-dataset/1
camera:
  width: 1280            # only the image size: the sweep estimates the intrinsics; with a
  height: 720            # wide lens add --mixed-frames and --placements (docs/calibration.md)
board:
  cols: 9
  rows: 6
  square_m: 0.03
servo:
  pan_rest_us: 1500
  tilt_rest_us: 1500
  # MG996R: about 180 deg over 500..2500 us (0.09 deg/us); many turn less, which the
  # calibration measures.
  pan_gain_deg_per_us: 0.09
  tilt_gain_deg_per_us: 0.09
  # The board's limits, if yours are narrower than 500..2500 us (a live session reads them
  # from the board and records them):
  # pan_min_us: 600
  # pan_max_us: 2400
