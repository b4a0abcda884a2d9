"""calibrate_dataset() in Python: every method and option pt_calibrate has, and the same
calibration as pt_calibrate writes, byte for byte; its errors, warnings, progress; the fit runs
without the GIL."""
import threading
import time

import pytest
import yaml

import pantilt
from conftest import run, tool


def pt_calibrate_text(dataset, out, *options):
    run(tool("pt_calibrate"), "--dataset", dataset, "--out", out, *options)
    return open(out).read()


def python_text(dataset, reference_text, **options):
    """The calibration file text of calibrate_dataset(dataset, **options), recorded with the
    tool and date of the pt_calibrate file it is compared with."""
    fit = yaml.safe_load(reference_text)["fit"]
    calibrated = pantilt.calibrate_dataset(str(dataset), **options)
    return pantilt.format_calibration(calibrated.calibration(tool=fit["tool"], date_utc=fit["date"])), calibrated


@pytest.mark.parametrize("cli, python", [
    ([], {}),
    (["--method", "rigid"], dict(method="rigid")),
    (["--method", "refined"], dict(method="refined")),
    (["--method", "joint"], dict(method="joint")),
    (["--method", "linear"], dict(method="linear")),
    (["--method", "refined", "--servo-maps", "line", "--noise", "isotropic", "--sigma-mm", "2"],
     dict(method="refined", servo_maps="line", noise="isotropic", sigma_mm=2.0)),
    (["--noise", "rgbd", "--pixel-sigma", "0.3", "--threads", "1"], dict(noise="rgbd", pixel_sigma_px=0.3, threads=1)),
])
def test_corner_datasets_calibrate_as_pt_calibrate_does(tmp_path, corner_dataset, cli, python):
    expected = pt_calibrate_text(corner_dataset, tmp_path / "calib.yaml", *cli)
    got, calibrated = python_text(corner_dataset, expected, **python)
    assert got == expected
    result = calibrated.result
    assert result.method == python.get("method", "rigid")
    assert result.frames_used == len(result.frames) > 0
    if result.method in ("rigid", "refined"):
        assert 0 < result.pan.point_mm < 10 and 0 < result.tilt.direction_deg < 1
        assert len(result.pan_samples) > 10 and len(result.tilt_samples) > 5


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


def test_bad_options_and_datasets_raise_with_the_library_message(tmp_path, corner_dataset):
    for options, message in ((dict(method="best"), "unknown calibration method 'best'"),
                             (dict(intrinsics="guess"), "--intrinsics must be auto, fixed, refine or estimate"),
                             (dict(servo_maps="spline"), "--servo-maps must be curve or line, not 'spline'"),
                             (dict(noise="loud"), "--noise must be rgbd, isotropic or auto, not 'loud'"),
                             (dict(sigma_mm=-1.0, noise="isotropic"), "--sigma-mm must be positive")):
        with pytest.raises(pantilt.InputError, match=message):
            pantilt.calibrate_dataset(corner_dataset, **options)
    with pytest.raises(pantilt.Error, match=str(tmp_path / "nothing")):
        pantilt.calibrate_dataset(tmp_path / "nothing")


def test_warnings_are_python_warnings(tmp_path, corner_dataset):
    # corners.csv with a rig.yaml that gives no intrinsics: the calibration records a guess.
    import shutil
    copy = tmp_path / "copy"
    shutil.copytree(corner_dataset, copy)
    rig = (copy / "rig.yaml").read_text()
    lines = [line for line in rig.splitlines() if not line.strip().startswith(("fx:", "fy:", "cx:", "cy:", "distortion:"))]
    (copy / "rig.yaml").write_text("\n".join(lines) + "\n")
    with pytest.warns(RuntimeWarning, match="no intrinsics"):
        pantilt.calibrate_dataset(copy)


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
