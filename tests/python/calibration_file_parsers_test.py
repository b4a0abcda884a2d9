#!/usr/bin/env python3
"""A pantilt calibration file read by parsers other than pantilt's: PyYAML (yaml.safe_load)
and OpenCV's cv2.FileStorage, as Python and OpenCV users will load it. Both must take the
file, see the same numbers pt_calibrate wrote, and read the fit's date as text.

  calibration_file_parsers_test.py PT_SIM PT_CALIBRATE WORK_DIR
"""
import os
import sys

import cv2
import yaml

from tool_run import run


def main():
    pt_sim, pt_calibrate, work = sys.argv[1:4]
    os.makedirs(work, exist_ok=True)
    dataset = os.path.join(work, "paper")
    if not os.path.exists(dataset):
        run(pt_sim, "--preset", "paper", "--seed", "4", "--no-images", "--out", dataset)
    calibration = os.path.join(work, "calib.yaml")
    run(pt_calibrate, "--dataset", dataset, "--out", calibration)

    with open(calibration) as text:
        document = yaml.safe_load(text)
    assert document["format"] == "pantilt-calibration/1", document["format"]
    date = document["fit"]["date"]
    assert isinstance(date, str), f"PyYAML reads the date as {type(date).__name__}, not text"

    fs = cv2.FileStorage(calibration, cv2.FILE_STORAGE_READ)
    assert fs.isOpened(), f"cv2.FileStorage cannot open {calibration}"
    assert fs.getNode("fit").getNode("date").string() == date
    for joint in ("pan", "tilt"):
        node = fs.getNode(joint)
        assert node.getNode("rest_us").real() == document[joint]["rest_us"]
        assert node.getNode("gain_rad_per_us").real() == document[joint]["gain_rad_per_us"]
        direction = [node.getNode("direction").at(i).real() for i in range(3)]
        assert direction == document[joint]["direction"], (direction, document[joint]["direction"])
    assert fs.getNode("camera").getNode("fx").real() == document["camera"]["fx"]
    print("PyYAML and cv2.FileStorage read the calibration file alike, its date as text")


if __name__ == "__main__":
    main()
