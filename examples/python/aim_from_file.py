#!/usr/bin/env python3
"""Aims a calibrated rig: reads a calibration file and prints the pulses that put a target
(metres, the camera at rest: x right, y down, z forward) on the image centre or a pixel.
  aim_from_file.py calib.yaml X Y Z [U V]"""
import sys

import pantilt


def main(argv):
    if len(argv) not in (5, 7):
        print("usage: aim_from_file.py calib.yaml X Y Z [U V]", file=sys.stderr)
        return 2
    rig = pantilt.read_calibration(argv[1]).model
    target_m = [float(v) for v in argv[2:5]]
    pixel = [float(v) for v in argv[5:7]] if len(argv) == 7 else None
    aim = pantilt.aim(rig, target_m, pixel=pixel)
    if aim.status != "ok":
        print(f"{aim.status}: {aim.message}", file=sys.stderr)
        return 3
    # A pulse beyond what the calibration saw: said, as pt_aim says it.
    if aim.warning:
        print(f"warning: {aim.warning}", file=sys.stderr)
    # Pulses that land arriving from below (docs/aiming.md), in the board's 0.5 us steps.
    print(f"pan {pantilt.quantise_pulse_us(aim.pan_us):g} us, tilt {pantilt.quantise_pulse_us(aim.tilt_us):g} us")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv))
    except pantilt.Error as error:
        print(f"aim_from_file: {error}", file=sys.stderr)
        sys.exit(2)
