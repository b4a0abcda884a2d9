"""calibrate_dataset() in Python on corner datasets: every method and option pt_calibrate has,
and the same calibration as pt_calibrate writes, byte for byte; its errors and warnings.
(Images, progress and the GIL: test_calibrate_images.py.)"""
import pytest

import pantilt
from conftest import pt_calibrate_text, python_text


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
    # The noise model, as the calibration file records it.
    fit = pantilt.parse_calibration(got, "got").fit
    assert result.noise == fit.noise.replace("own covariances", "learned")
    if result.learned_noise is not None:
        assert result.learned_noise.fits == fit.noise_learned.fits
        assert result.learned_noise.components.lateral_px == fit.noise_learned.lateral_px


def test_bad_options_and_datasets_raise_with_the_library_message(tmp_path, corner_dataset):
    # Named as Python takes them (keywords), never as pt_calibrate's flags.
    for options, message in ((dict(method="best"), "^method must be auto, bundle, rigid, refined, joint or linear, not 'best'"),
                             (dict(method="rigd"), "not 'rigd' \\(did you mean 'rigid'\\?\\)"),
                             (dict(intrinsics="guess"), "^intrinsics must be auto, fixed, refine or estimate"),
                             (dict(servo_maps="spline"), "^servo_maps must be curve or line, not 'spline'"),
                             (dict(noise="loud"), "^noise must be rgbd, isotropic or auto, not 'loud'"),
                             (dict(sigma_mm=-1.0, noise="isotropic"), "^sigma_mm is -1: a corner's noise")):
        with pytest.raises(pantilt.InputError, match=message) as raised:
            pantilt.calibrate_dataset(corner_dataset, **options)
        assert "--" not in str(raised.value)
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


def test_a_misfit_warning_names_python_keywords_not_flags(corner_dataset):
    # A noise model several times too small: the fit warns of a misfit and says what to try, in
    # Python's words (pt_calibrate's are its flags: test_errors_name_the_flags in the C++ tests).
    with pytest.warns(RuntimeWarning) as caught:
        pantilt.calibrate_dataset(corner_dataset, method="rigid", noise="rgbd", pixel_sigma_px=0.01)
    texts = [str(w.message) for w in caught if "miss the calibrated model" in str(w.message)]
    assert texts, [str(w.message) for w in caught]
    assert "camera_file" in texts[0] and "intrinsics='refine'" in texts[0] and "method='bundle'" in texts[0]
    assert "--" not in texts[0]


def test_strict_turns_any_warning_into_strict_error(tmp_path, corner_dataset):
    # The same misfit with strict=True: StrictError (a pantilt.Error) listing the warning, and no
    # result; the dataset as it is calibrates without one.
    with pytest.raises(pantilt.StrictError, match="miss the calibrated model") as raised:
        pantilt.calibrate_dataset(corner_dataset, method="rigid", noise="rgbd", pixel_sigma_px=0.01, strict=True)
    assert isinstance(raised.value, pantilt.Error)
    assert pantilt.calibrate_dataset(corner_dataset, strict=True).result.warnings == []
