"""calibrate_dataset() and detect_dataset() in Python on images (labelled slow: the rendering
and the bundle fit take most of a minute under the sanitizers): the same calibration and the
same corners as pt_calibrate writes, progress reported and stoppable, and the fit runs without
the GIL."""
import struct
import threading
import time
import zlib

import pytest

import pantilt
from conftest import pt_calibrate_text, python_text, run, tool


def test_an_image_dataset_with_the_camera_estimated_calibrates_as_pt_calibrate_does(tmp_path):
    dataset = tmp_path / "webcam"
    run(tool("pt_sim"), "--preset", "webcam", "--seed", "2", "--pan-frames", "12", "--tilt-frames", "6", "--out", dataset)
    camera_file = tmp_path / "camera.yaml"
    pantilt.write_opencv_camera(camera_file, pantilt.scenario_by_name("webcam", 2).truth.camera)
    expected = pt_calibrate_text(dataset, tmp_path / "calib.yaml", "--camera-file", camera_file, "--intrinsics", "refine")
    calls = []
    got, calibrated = python_text(dataset, expected, camera_file=camera_file, intrinsics="refine",
                                  progress=lambda done, total: calls.append((done, total)))
    assert got == expected
    assert calibrated.result.method == "bundle" and calibrated.result.camera is not None
    assert calibrated.result.camera.fx_px > 0 and calibrated.result.rms_residual_px > 0
    # Refined but for k3, which the fit holds and tests, and each servo's rest pulse; RGB only,
    # the square's size is not seen.
    tests = calibrated.result.held_tests
    assert [(t.quantity, t.servo) for t in tests] == [("k3", "pan"), ("rest pulse", "pan"), ("rest pulse", "tilt")]
    for t in tests:
        assert t.dof == 1 and t.statistic >= 0 and 0 <= t.explained <= 1
        assert len(t.given) == len(t.suggested) == len(t.sigma) == 1
    assert tests[1].given[0] == 1500.0
    frames = len(calibrated.dataset.frames)
    assert sorted(c for c in calls if c[1] != 0) == [(k, frames) for k in range(1, frames + 1)]
    # Then the fit's iterations (total 0), counted.
    fit = [done for done, total in calls if total == 0]
    assert fit == list(range(1, len(fit) + 1)) and len(fit) > 3 and calls[-1][1] == 0

    # Stopped within a frame (issue 29): the search ends at the exception, not after every frame.
    stopped = []

    def stop(done, total):
        stopped.append(done)
        raise KeyboardInterrupt("stopped by the user")
    with pytest.raises(KeyboardInterrupt, match="stopped by the user"):
        pantilt.calibrate_dataset(dataset, camera_file=camera_file, progress=stop)
    assert len(stopped) == 1


def test_detect_dataset_finds_the_corners_pt_calibrate_detect_only_saves(tmp_path):
    dataset = tmp_path / "paper"
    run(tool("pt_sim"), "--preset", "paper", "--seed", "3", "--pan-frames", "8", "--tilt-frames", "5", "--out", dataset)
    saved = tmp_path / "corners.csv"
    printed = run(tool("pt_calibrate"), "--dataset", dataset, "--detect-only", "--save-corners", saved)
    found = pantilt.detect_dataset(dataset)
    assert found.from_images
    assert printed.splitlines()[0] == found.source
    assert pantilt.format_corners(found.corners) == saved.read_text()
    assert len(found.frames) == len(found.dataset.frames) and found.frames_used == len(found.frames)
    rest = found.frames[0]
    assert rest.used and rest.detector.startswith("findChessboardCorners") and not rest.warning
    board = found.dataset.rig.board
    assert rest.pixels.shape == (board.cols * board.rows, 2) and len(rest.corners) == board.cols * board.rows
    # A frame without the board is named in a RuntimeWarning and in its FrameCorners.
    camera = found.dataset.rig.camera
    (dataset / "color" / "frame_003.png").write_bytes(grey_png(camera.width, camera.height))
    with pytest.warns(RuntimeWarning, match="frame_003.png: no board found"):
        blank = pantilt.detect_dataset(dataset)
    assert not blank.frames[3].used and "frame 3 skipped" in blank.frames[3].warning
    assert blank.frames_used == len(blank.frames) - 1


def grey_png(width, height):
    """An 8-bit grey PNG of one shade (no board in it), written without an image library."""
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
    rows = b"".join(b"\0" + bytes([128]) * width for _ in range(height))
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(rows)) + chunk(b"IEND", b""))


def test_the_fit_releases_the_gil(corner_dataset):
    ticks = []
    done = threading.Event()

    def fit():
        for _ in range(3):
            pantilt.calibrate_dataset(corner_dataset, method="refined")
        done.set()
    worker = threading.Thread(target=fit)
    worker.start()
    while not done.is_set():
        ticks.append(time.monotonic())
        time.sleep(0.001)
    worker.join()
    assert len(ticks) > 20  # this thread ran while the fit did
