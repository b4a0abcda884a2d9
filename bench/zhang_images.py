#!/usr/bin/env python3
"""The sweep's camera against OpenCV's calibrateCamera on the same images, as a user runs both.

For each seed: pt_sim --preset random-webcam --no-intrinsics (a strong lens nobody calibrated;
rig.yaml gives only the image size), then pt_calibrate --dataset DIR --out calib.yaml with its
defaults, and OpenCV's findChessboardCorners + cornerSubPix + calibrateCamera (k3 held at 0, as
pantilt's model) on the same colour images. Each camera's error is its projection difference
against the true lens (truth.yaml): a 33 x 19 grid of pixels over the image, unprojected with
the true camera and projected with the estimated one; RMS over the grid and over seeds. The
axes fitted with the estimated camera against those pt_calibrate fits with the true camera
given (--camera-file, an OpenCV file of truth.yaml's lens): direction (deg) and point (mm)
errors against the truth, RMS over both axes and the seeds; and the estimated camera's axes
again, turned by the rotation that best turns its rays onto the true rays of the same pixels
(whether their error is the turn of the frame the estimated intrinsics define, which aiming,
projecting through the same camera, would not see: on the benchmarks.md seeds it is not); and
the directions' reported sigmas, estimated and known.

  PYTHONPATH=build/release/python /usr/bin/python3 bench/zhang_images.py --build build/release \
      [--seeds 8] [--first 1] [--placements 0.5:0,1:45,1:-45]
"""
import argparse
import math
import os
import subprocess
import sys
import tempfile

import cv2
import numpy as np
import pantilt


def grid_pixels(camera):
    """A 33 x 19 grid of pixels over the camera's image, its edges included."""
    for i in range(33):
        for j in range(19):
            yield np.array([camera.width * i / 32.0, camera.height * j / 18.0])


def grid_difference(estimate, truth):
    worst, total, n = 0.0, 0.0, 0
    for pixel in grid_pixels(truth):
        miss = float(np.linalg.norm(estimate.project(truth.unproject(pixel, 1.0)) - pixel))
        worst, total, n = max(worst, miss), total + miss * miss, n + 1
    return math.sqrt(total / n), worst


def write_opencv_camera(camera, path):
    """The camera as OpenCV's calibration sample writes it (cv::FileStorage)."""
    storage = cv2.FileStorage(path, cv2.FILE_STORAGE_WRITE)
    storage.write("image_width", camera.width)
    storage.write("image_height", camera.height)
    storage.write("camera_matrix", np.array([[camera.fx, 0, camera.cx], [0, camera.fy, camera.cy], [0, 0, 1]]))
    storage.write("distortion_coefficients", np.array(camera.distortion).reshape(1, 5))
    storage.release()


def ray_turn(estimate, truth):
    """The rotation that best turns the estimated camera's rays onto the true camera's rays of the
    same pixels (Kabsch, over the 33 x 19 grid): how the frame the estimated intrinsics define
    (its principal point above all) is turned from the true camera's."""
    covariance = np.zeros((3, 3))
    for pixel in grid_pixels(truth):
        true_ray = np.asarray(truth.unproject(pixel, 1.0), float)
        estimated_ray = np.asarray(estimate.unproject(pixel, 1.0), float)
        covariance += np.outer(true_ray / np.linalg.norm(true_ray), estimated_ray / np.linalg.norm(estimated_ray))
    u, _, vt = np.linalg.svd(covariance)
    return u @ np.diag([1.0, 1.0, np.linalg.det(u @ vt)]) @ vt


def axis_errors(model, truth, turn=np.eye(3)):
    """Both axes' direction (deg) and point (mm) errors, as (squared sums, count), each axis
    first turned by `turn` (about the optical centre)."""
    direction, point = 0.0, 0.0
    for axis, true in ((model.pan_axis, truth.pan_axis), (model.tilt_axis, truth.tilt_axis)):
        cosine = min(1.0, abs(float(np.dot(turn @ np.asarray(axis.direction), true.direction))))
        direction += math.degrees(math.acos(cosine)) ** 2
        point += (float(np.linalg.norm(turn @ np.asarray(axis.point) - true.point)) * 1e3) ** 2
    return direction, point


def opencv_camera(dataset, truth):
    """calibrateCamera (k3 held) on the corners OpenCV finds in the colour images."""
    board = pantilt.read_dataset(dataset).rig.board
    object_points = np.zeros((board.rows * board.cols, 3), np.float32)
    for r in range(board.rows):
        for c in range(board.cols):
            object_points[r * board.cols + c] = (c * board.square_m, r * board.square_m, 0)
    objects, images = [], []
    for name in sorted(os.listdir(os.path.join(dataset, "color"))):
        grey = cv2.imread(os.path.join(dataset, "color", name), cv2.IMREAD_GRAYSCALE)
        found, corners = cv2.findChessboardCorners(
            grey, (board.cols, board.rows),
            cv2.CALIB_CB_ADAPTIVE_THRESH | cv2.CALIB_CB_NORMALIZE_IMAGE | cv2.CALIB_CB_FAST_CHECK)
        if not found:
            continue
        spacing = float(np.median(np.linalg.norm(np.diff(corners.reshape(board.rows, board.cols, 2), axis=1), axis=2)))
        half = int(min(10, max(2, spacing / 4)))
        corners = cv2.cornerSubPix(grey, corners, (half, half), (-1, -1),
                                   (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_COUNT, 100, 1e-4))
        objects.append(object_points)
        images.append(corners)
    _, k, distortion, _, _ = cv2.calibrateCamera(objects, images, (truth.width, truth.height), None, None,
                                                 flags=cv2.CALIB_FIX_K3)
    camera = pantilt.PinholeCamera()
    camera.width, camera.height = truth.width, truth.height
    camera.fx, camera.fy, camera.cx, camera.cy = k[0, 0], k[1, 1], k[0, 2], k[1, 2]
    camera.distortion = [float(x) for x in distortion.ravel()[:5]]
    return camera, len(images)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--build", default="build/release", help="the build directory holding apps/pt_sim, apps/pt_calibrate")
    parser.add_argument("--seeds", type=int, default=8)
    parser.add_argument("--first", type=int, default=1)
    parser.add_argument("--placements", default="",
                        help="pt_sim --placements (e.g. 0.5:0,1:45,1:-45, the standard three); none by default")
    args = parser.parse_args()
    tools = os.path.join(args.build, "apps")
    rows = []
    with tempfile.TemporaryDirectory() as work:
        for seed in range(args.first, args.first + args.seeds):
            dataset = os.path.join(work, "d%d" % seed)
            extra = ["--placements", args.placements] if args.placements else []
            made = subprocess.run([os.path.join(tools, "pt_sim"), "--preset", "random-webcam", "--seed", str(seed),
                                   "--no-intrinsics", "--out", dataset] + extra, capture_output=True, text=True)
            if made.returncode != 0:  # e.g. a nearer board that would not be wholly in view
                print("seed %d: skipped: %s" % (seed, made.stderr.strip()), flush=True)
                continue
            calibration = os.path.join(work, "c%d.yaml" % seed)
            run = subprocess.run([os.path.join(tools, "pt_calibrate"), "--dataset", dataset, "--out", calibration],
                                 capture_output=True, text=True)
            true_model = pantilt.read_calibration(os.path.join(dataset, "truth.yaml")).model
            truth = true_model.camera
            opencv, frames = opencv_camera(dataset, truth)
            zhang = grid_difference(opencv, truth)
            if run.returncode != 0:
                print("seed %d: pt_calibrate exit %d: %s" % (seed, run.returncode, run.stderr.strip()), file=sys.stderr)
                rows.append((seed, zhang, None, frames, None, None))
                continue
            estimated_file = pantilt.read_calibration(calibration)
            estimated = estimated_file.model
            ours = grid_difference(estimated.camera, truth)
            warned = "warning" in run.stderr.lower()
            lens = os.path.join(work, "lens%d.yaml" % seed)
            write_opencv_camera(truth, lens)
            known_file = os.path.join(work, "k%d.yaml" % seed)
            subprocess.run([os.path.join(tools, "pt_calibrate"), "--dataset", dataset, "--camera-file", lens,
                            "--out", known_file], check=True, capture_output=True)
            known = pantilt.read_calibration(known_file)
            sigmas = tuple(math.sqrt((c.pan.sigma_direction_deg ** 2 + c.tilt.sigma_direction_deg ** 2) / 2)
                           for c in (estimated_file, known))
            turn = ray_turn(estimated.camera, truth)
            axes = (axis_errors(estimated, true_model), axis_errors(known.model, true_model),
                    axis_errors(estimated, true_model, turn))
            rows.append((seed, zhang, ours, frames, axes, sigmas))
            print("seed %d: %d frames, calibrateCamera %.3f px RMS (%.2f max), pantilt %.3f (%.2f)%s; axes, camera "
                  "estimated / known: direction %.4f / %.4f deg, point %.3f / %.3f mm; in the estimated rays' frame "
                  "(turned %.4f deg): direction %.4f deg, point %.3f mm; reported direction sigmas %.4f / %.4f deg" %
                  (seed, frames, zhang[0], zhang[1], ours[0], ours[1], ", warned" if warned else "",
                   math.sqrt(axes[0][0] / 2), math.sqrt(axes[1][0] / 2), math.sqrt(axes[0][1] / 2),
                   math.sqrt(axes[1][1] / 2), math.degrees(math.acos(min(1.0, (np.trace(turn) - 1) / 2))),
                   math.sqrt(axes[2][0] / 2), math.sqrt(axes[2][1] / 2), sigmas[0], sigmas[1]), flush=True)
    usable = [r for r in rows if r[2] is not None and r[1][0] < 10]
    print("\n| seeds | calibrateCamera RMS (px) | pantilt RMS (px) | pantilt / calibrateCamera |")
    print("|---|---|---|---|")
    if usable:
        zhang = math.sqrt(sum(r[1][0] ** 2 for r in usable) / len(usable))
        ours = math.sqrt(sum(r[2][0] ** 2 for r in usable) / len(usable))
        print("| %d where calibrateCamera landed within 10 px | %.3f | %.3f | %.2f |" % (len(usable), zhang, ours, ours / zhang))
    failed = [r for r in rows if r[1][0] >= 10]
    if failed:
        print("| %d where calibrateCamera landed over 10 px off (pantilt: %s) | | | |" %
              (len(failed), ", ".join("%.3f" % r[2][0] if r[2] else "failed" for r in failed)))
    fitted = [r for r in rows if r[2] is not None]
    if fitted:
        n = 2 * len(fitted)
        rms = [math.sqrt(sum(r[4][k][m] for r in fitted) / n) for k in (0, 1, 2) for m in (0, 1)]
        print("\n| %d seeds, axes | direction RMS (deg) | point RMS (mm) |" % len(fitted))
        print("|---|---|---|")
        print("| camera known (truth.yaml's lens, --camera-file) | %.4f | %.3f |" % (rms[2], rms[3]))
        print("| camera estimated (the defaults) | %.4f | %.3f |" % (rms[0], rms[1]))
        print("| estimated / known | %.2f | %.2f |" % (rms[0] / rms[2], rms[1] / rms[3]))
        print("| camera estimated, in the frame its rays define (turned onto the true rays) | %.4f | %.3f |" % (rms[4], rms[5]))
        print("| that / known | %.2f | %.2f |" % (rms[4] / rms[2], rms[5] / rms[3]))
        reported = [math.sqrt(sum(r[5][k] ** 2 for r in fitted) / len(fitted)) for k in (0, 1)]
        print("\nReported direction sigmas (RMS over both axes and the seeds): %.4f deg estimated, %.4f known (%.2fx)" %
              (reported[0], reported[1], reported[0] / reported[1]))


if __name__ == "__main__":
    main()
