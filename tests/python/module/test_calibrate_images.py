"""calibrate_dataset() in Python on images (labelled slow: the rendering and the bundle fit
take most of a minute under the sanitizers): the same calibration as pt_calibrate writes,
progress reported and stoppable, and the fit runs without the GIL."""
import threading
import time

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
    assert sorted(calls) == [(k, len(calibrated.dataset.frames)) for k in range(1, len(calibrated.dataset.frames) + 1)]

    def stop(done, total):
        raise KeyboardInterrupt("stopped by the user")
    with pytest.raises(KeyboardInterrupt, match="stopped by the user"):
        pantilt.calibrate_dataset(dataset, camera_file=camera_file, progress=stop)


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
