#!/usr/bin/env python3
"""The calibration from rendered images against the truth, as a user runs it.

For each seed: pt_sim --preset PRESET --seed S, then pt_calibrate --dataset DIR --out calib.yaml
(its defaults, plus --extra), and each axis's direction (deg) and point (mm) error against
truth.yaml with the error over the sigma the calibration reports; the learned pixel noise
(px). RMS over the seeds, and each seed's worst error/sigma.

  PYTHONPATH=build/release/python /usr/bin/python3 bench/images_vs_truth.py --build build/release \
      --preset paper --first 41 --seeds 10 [--extra "--method rigid"]
"""
import argparse
import math
import os
import shlex
import subprocess
import tempfile

import numpy as np
import pantilt


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--build", default="build/release", help="the build directory holding apps/pt_sim, apps/pt_calibrate")
    parser.add_argument("--preset", default="paper")
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--first", type=int, default=41)
    parser.add_argument("--extra", default="", help="further pt_calibrate options")
    args = parser.parse_args()
    tools = os.path.join(args.build, "apps")
    names = ("pan direction", "pan point", "tilt direction", "tilt point")
    errors, ratios, pixels = [], [], []
    with tempfile.TemporaryDirectory() as work:
        for seed in range(args.first, args.first + args.seeds):
            dataset = os.path.join(work, "d%d" % seed)
            subprocess.run([os.path.join(tools, "pt_sim"), "--preset", args.preset, "--seed", str(seed), "--out", dataset],
                           check=True, capture_output=True)
            out = os.path.join(work, "c%d.yaml" % seed)
            subprocess.run([os.path.join(tools, "pt_calibrate"), "--dataset", dataset, "--out", out] + shlex.split(args.extra),
                           check=True, capture_output=True)
            result = pantilt.read_calibration(out)
            truth = pantilt.read_calibration(os.path.join(dataset, "truth.yaml")).model
            row, ratio = [], []
            for axis, true, estimate in ((result.model.pan_axis, truth.pan_axis, result.pan),
                                         (result.model.tilt_axis, truth.tilt_axis, result.tilt)):
                direction = math.degrees(math.acos(min(1.0, abs(float(np.dot(axis.direction, true.direction))))))
                point = float(np.linalg.norm(axis.point - true.point)) * 1e3
                row += [direction, point]
                ratio += [direction / estimate.sigma_direction_deg, point / estimate.sigma_point_mm]
            learned = result.fit.noise_learned if result.fit else None
            pixel = learned.lateral_px if learned else float("nan")
            errors.append(row)
            ratios.append(ratio)
            pixels.append(pixel)
            print("seed %d: %s; pixels %.4f px" % (seed, ", ".join(
                "%s %.4f (%.1f sigma)" % (n, e, r) for n, e, r in zip(names, row, ratio)), pixel), flush=True)
    e = np.sqrt(np.mean(np.square(errors), axis=0))
    r = np.sqrt(np.mean(np.square(ratios), axis=0))
    worst = np.max(ratios, axis=0)
    print("\n| %s, %d seeds | %s | learned pixels (px) |" % (args.preset, len(errors), " | ".join(names)))
    print("|---|---|---|---|---|---|")
    print("| RMS error (deg, mm) | %s | %.4f |" % (" | ".join("%.4f" % x for x in e), float(np.sqrt(np.mean(np.square(pixels))))))
    print("| RMS error / sigma | %s | |" % " | ".join("%.2f" % x for x in r))
    print("| worst error / sigma | %s | |" % " | ".join("%.2f" % x for x in worst))


if __name__ == "__main__":
    main()
