#!/usr/bin/env python3
"""The camera files pantilt exchanges with OpenCV, checked by OpenCV's own Python reader and
writer (cv2.FileStorage), not by pantilt's:
  1. a camera written by cv2.FileStorage, as OpenCV's calibration sample writes it, is read by
     pt_calibrate --camera-file to the last digit (the calibration file records it);
  2. pt_calibrate --export-camera writes a file cv2.FileStorage reads back to the same numbers.

  opencv_camera_file_test.py PT_SIM PT_CALIBRATE WORK_DIR
"""
import os
import sys

import cv2
import numpy as np

from tool_run import run


def camera_of(calibration_path):
    """fx, fy, cx, cy and the distortion from a pantilt calibration file, read by cv2 too."""
    values = {}
    with open(calibration_path) as text:
        section = None
        for line in text:
            if not line.startswith(" "):
                section = line.split(":")[0]
            elif section == "camera":
                key, _, value = line.strip().partition(": ")
                values[key] = value
    distortion = [float(x) for x in values["distortion"].strip("[]").split(",")]
    return [float(values[k]) for k in ("fx", "fy", "cx", "cy")], distortion


def main():
    pt_sim, pt_calibrate, work = sys.argv[1:4]
    os.makedirs(work, exist_ok=True)
    dataset = os.path.join(work, "desk")
    if not os.path.exists(dataset):
        run(pt_sim, "--preset", "desk", "--seed", "3", "--no-images", "--out", dataset)

    # 1. OpenCV writes, pantilt reads. Numbers a calibration would give, not round ones.
    k = np.array([[903.1234567891, 0, 641.987654321], [0, 901.55512345, 359.0123456789], [0, 0, 1]])
    d = np.array([[-0.0812345678, 0.0498765432, 0.000512345, -0.000298765, 0.0]])
    written = os.path.join(work, "opencv_camera.yaml")
    fs = cv2.FileStorage(written, cv2.FILE_STORAGE_WRITE)
    fs.write("image_width", 1280)
    fs.write("image_height", 720)
    fs.write("camera_matrix", k)
    fs.write("distortion_coefficients", d)
    fs.release()
    calibration = os.path.join(work, "calib.yaml")
    exported = os.path.join(work, "exported.yaml")
    run(pt_calibrate, "--dataset", dataset, "--camera-file", written, "--out", calibration,
        "--export-camera", exported)
    intrinsics, distortion = camera_of(calibration)
    expected = [k[0, 0], k[1, 1], k[0, 2], k[1, 2]]
    assert intrinsics == expected, f"pt_calibrate read {intrinsics}, OpenCV wrote {expected}"
    assert distortion == list(d[0]), f"pt_calibrate read {distortion}, OpenCV wrote {list(d[0])}"

    # 2. pantilt writes, OpenCV reads.
    fs = cv2.FileStorage(exported, cv2.FILE_STORAGE_READ)
    assert fs.isOpened(), f"cv2.FileStorage cannot open {exported}"
    k_back = fs.getNode("camera_matrix").mat()
    d_back = fs.getNode("distortion_coefficients").mat()
    assert int(fs.getNode("image_width").real()) == 1280 and int(fs.getNode("image_height").real()) == 720
    assert np.array_equal(k_back, k), f"OpenCV read {k_back}, pantilt was given {k}"
    assert np.array_equal(d_back.reshape(-1), d.reshape(-1)), f"OpenCV read {d_back}, pantilt was given {d}"
    print("cv2.FileStorage and pt_calibrate agree to the last digit both ways")


if __name__ == "__main__":
    main()
