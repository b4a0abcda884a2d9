%YAML 1.0
---
# pantilt calibration. Frames: OpenCV camera axes (x right, y down, z forward); the world is the camera at rest. Units: metres, radians, microseconds. A larger pulse turns the camera positively (right-hand rule) about each direction.
format: pantilt-calibration/1
camera:
  width: 1920
  height: 1080
  fx: 1081.37
  fy: 1081.37
  cx: 959.5
  cy: 539.5
  distortion: [0, 0, 0, 0, 0]
pan:
  direction: [-0.011783037999135954, -0.9829568029279202, -0.18345866998654706]
  point_m: [0.0768558473789762, -0.004986653171817401, 0.021781850316754114]
  rest_us: 1500
  gain_rad_per_us: 0.0015707963267948967
  min_us: 500
  max_us: 2500
tilt:
  direction: [-0.9984299408894534, 0.007633506999154814, -0.05549218599385587]
  point_m: [-0.0011198960549707593, -0.15048566667694066, -0.000551350380890759]
  rest_us: 1500
  gain_rad_per_us: 0.0015707963267948967
  min_us: 1000
  max_us: 2000
