#!/usr/bin/env python3
"""pt_view under a virtual X server (run by ctest through xvfb-run): a synthetic click on a board
corner; the frame saved after the aim must show that corner on the chosen pixel (the principal
point), the aim closed-loop. Twice: pt_view with the sim:paper camera and the real firmware under
pt_fwsim, then Python's pantilt.view with the tests' own pantilt.Camera and pantilt.Board over the
same rig (tests/python/module/sim_hardware.py), which must aim at the same point with the same
pulses. The second is skipped when no Python module was built (PYTHONPATH has none).

    xvfb-run -a -s "-screen 0 2200x1300x24" python3 pt_view_test.py APPS_DIR FIRMWARE_ELF"""
import importlib.util
import os
import queue
import subprocess
import sys
import tempfile
import threading
import time

import cv2
import numpy as np
import yaml

apps, elf = sys.argv[1], sys.argv[2]

# pantilt.view with the tests' Python hardware: what the second run starts in place of pt_view.
PYTHON_VIEW = """
import sys
import pantilt
from sim_hardware import SimulatedBoard, WrappedCamera
calibration, save_dir = sys.argv[1:3]
scenario = pantilt.scenario_by_name("paper", 1)  # sim:paper
board = SimulatedBoard()
pantilt.view(WrappedCamera(scenario, board), board, pantilt.read_calibration(calibration).model,
             pantilt.dataset_rig(scenario), settle_s=0.1, correct=True, save_dir=save_dir,
             log=lambda line: print(line, flush=True), warn=lambda line: print(line, file=sys.stderr, flush=True))
"""


def lines_of(process):
    """A queue of the process's stdout lines, read in the background."""
    q = queue.Queue()
    threading.Thread(target=lambda: [q.put(line.rstrip("\n")) for line in process.stdout], daemon=True).start()
    return q


def wait_for(q, prefix, timeout_s=60):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        try:
            line = q.get(timeout=1)
        except queue.Empty:
            continue
        if line.startswith(prefix):
            return line
    sys.exit(f"pt_view_test: no line starting '{prefix}' within {timeout_s} s")


def corners(path):
    grey = cv2.cvtColor(cv2.imread(path), cv2.COLOR_BGR2GRAY)
    found, points = cv2.findChessboardCorners(grey, (10, 7))
    assert found, f"no board in {path}"
    points = cv2.cornerSubPix(grey, points, (5, 5), (-1, -1), (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 50, 1e-3))
    return points.reshape(-1, 2)


def xdotool(*arguments):
    return subprocess.run(["xdotool", *map(str, arguments)], check=True, capture_output=True, text=True).stdout




def click_a_corner(command, calib, work):
    """Runs the viewer `command`, clicks the board corner nearest a point up and to the right of
    the image's centre, and returns its "aimed at" line and how far the corner lands from the
    chosen pixel."""
    view = subprocess.Popen(command, stdout=subprocess.PIPE, text=True)
    try:
        out = lines_of(view)
        wait_for(out, "showing 1920 x 1080 frames")
        window = xdotool("search", "--sync", "--onlyvisible", "--name", "pt_view").split()[0]
        xdotool("key", "--window", window, "s")
        seen = corners(wait_for(out, "saved ").split(" ", 1)[1])
        centre = np.array([959.5, 539.5])
        wanted = seen[np.argmin(np.linalg.norm(seen - (centre + [250, -150]), axis=1))]
        xdotool("mousemove", "--window", window, int(round(wanted[0])), int(round(wanted[1])))
        xdotool("click", "--window", window, 1)
        clicked = np.array([float(v) for v in wait_for(out, "click at ").split(" ")[2].split(",")])
        assert np.linalg.norm(clicked - np.round(wanted)) <= 1.5, (clicked, wanted)
        aimed = wait_for(out, "aimed at ")
        print("pt_view_test:", aimed)
        xdotool("key", "--window", window, "s")
        after = corners(wait_for(out, "saved ").split(" ", 1)[1])
        # The clicked corner now sits on the principal point (the truth.yaml camera's cx, cy).
        camera = yaml.safe_load(open(calib))["camera"]
        principal = np.array([camera["cx"], camera["cy"]])
        miss = np.min(np.linalg.norm(after - principal, axis=1))
        print(f"pt_view_test: the clicked corner lands {miss:.2f} px from the chosen pixel")
        assert miss < 1.5, miss
        xdotool("key", "--window", window, "q")
        assert view.wait(timeout=30) == 0
        return aimed
    finally:
        if view.poll() is None:
            view.kill()


with tempfile.TemporaryDirectory() as work:
    subprocess.run([os.path.join(apps, "pt_sim"), "--preset", "paper", "--no-images", "--out", os.path.join(work, "ds")],
                   check=True, capture_output=True)
    calib = os.path.join(work, "ds", "truth.yaml")
    board = os.path.join(work, "board")
    fwsim = subprocess.Popen([os.path.join(apps, "pt_fwsim"), elf, "--link", board, "--quiet", "--seconds", "300"],
                             stdout=subprocess.DEVNULL)
    try:
        for _ in range(500):
            if os.path.exists(board):
                break
            time.sleep(0.01)
        built_in = click_a_corner([os.path.join(apps, "pt_view"), "--calib", calib, "--device", board, "--camera",
                                   "sim:paper", "--settle", "0.1", "--correct", "--save-dir", work], calib, work)
    finally:
        fwsim.terminate()
        fwsim.wait()
    if importlib.util.find_spec("pantilt") is None:
        print("pt_view_test: no Python module on PYTHONPATH: pantilt.view not run")
    else:
        python = click_a_corner([sys.executable, "-c", PYTHON_VIEW, calib, work], calib, work)
        assert python == built_in, (python, built_in)
print("pt_view_test: ok")
