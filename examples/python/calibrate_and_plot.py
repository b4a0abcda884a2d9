#!/usr/bin/env python3
"""Calibrates a dataset directory and plots each servo's residuals: the angle every move was
recovered at, less the fitted pulse-to-angle map, against its pulse (from below and from
above: the backlash shows as two bands if the map did not take it). A good calibration
scatters them about zero; a trend says the map's shape is wrong.
  calibrate_and_plot.py DATASET OUT.png [--method rigid|refined|bundle|...] [--out calib.yaml]"""
import argparse
import math
import sys

import matplotlib

matplotlib.use("Agg")  # files only, no display needed
import matplotlib.pyplot as plt  # noqa: E402

import pantilt  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("dataset")
    parser.add_argument("plot")
    parser.add_argument("--method", default="auto")
    parser.add_argument("--out", help="also write the calibration file here")
    arguments = parser.parse_args()

    calibrated = pantilt.calibrate_dataset(arguments.dataset, method=arguments.method)
    result = calibrated.result
    print(f"{result.method}: {result.frames_used} frames, {result.corners_used} corners, "
          f"RMS {result.rms_residual_mm:.3f} mm")
    for name, axis, sigma in (("pan", result.model.pan_axis, result.pan), ("tilt", result.model.tilt_axis, result.tilt)):
        print(f"{name} axis: direction {axis.direction.round(5)} +- {sigma.direction_deg:.3f} deg, "
              f"point {(axis.point * 1e3).round(2)} mm +- {sigma.point_mm:.2f} mm, gain +- {sigma.gain_pct:.2f} %")
    if arguments.out:
        pantilt.write_calibration(arguments.out, calibrated.calibration())

    figure, panels = plt.subplots(1, 2, figsize=(11, 4))
    for panel, name, samples in ((panels[0], "pan", result.pan_samples), (panels[1], "tilt", result.tilt_samples)):
        for approach, colour, label in ((1, "tab:blue", "from below"), (-1, "tab:orange", "from above")):
            chosen = [s for s in samples if s.approach == approach]
            panel.scatter([s.pulse_us for s in chosen], [math.degrees(s.residual_rad) * 60 for s in chosen],
                          s=12, c=colour, label=label)
        panel.axhline(0, color="grey", linewidth=0.8)
        panel.set_title(f"{name} servo: recovered angle less the fitted map")
        panel.set_xlabel("pulse (us)")
        panel.set_ylabel("residual (arcmin)")
        panel.legend()
    figure.tight_layout()
    figure.savefig(arguments.plot, dpi=100)
    print(f"wrote {arguments.plot}")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except pantilt.Error as error:
        print(f"calibrate_and_plot: {error}", file=sys.stderr)
        sys.exit(2)
