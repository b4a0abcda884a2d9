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


def test_str_and_report_say_what_pt_calibrate_prints_and_draws(tmp_path, corner_dataset):
    from conftest import run, tool
    printed = run(tool("pt_calibrate"), "--dataset", corner_dataset, "--out", tmp_path / "calib.yaml",
                  "--report-dir", tmp_path / "cli")
    calibrated = pantilt.calibrate_dataset(corner_dataset, progress=None)
    summary = str(calibrated)
    assert printed.startswith(summary) and "rigid" in summary
    pantilt.report(calibrated, tmp_path / "python")
    assert (tmp_path / "python" / "report.txt").read_text() == (tmp_path / "cli" / "report.txt").read_text() == summary
    assert (tmp_path / "python" / "report.png").read_bytes() == (tmp_path / "cli" / "report.png").read_bytes()
    with pytest.raises(pantilt.FileError):
        pantilt.report(calibrated, tmp_path / "python" / "report.png" / "below")


def test_progress_covers_the_search_and_the_fit_and_the_bar_draws_only_on_a_terminal(corner_dataset):
    import io

    calls = []
    pantilt.calibrate_dataset(corner_dataset, method="refined", progress=lambda done, total: calls.append((done, total)))
    # corners.csv: no search; the fit calls once an iteration, counting.
    iterations = [done for done, total in calls if total == 0]
    assert iterations == list(range(1, len(iterations) + 1)) and len(iterations) > 3, calls

    class Terminal(io.StringIO):
        def isatty(self):
            return True
    terminal, pipe = Terminal(), io.StringIO()
    for stream in (terminal, pipe):
        bar = pantilt.ProgressBar(stream)
        bar(3, 10)
        bar(10, 10)
        bar(1, 0)
        bar(12, 0)
        bar.close()
    assert pipe.getvalue() == "" and not pantilt.ProgressBar(pipe).on
    lines = terminal.getvalue().split("\r")
    assert lines[1].rstrip() == "searching the frames 3/10 [#########.....................]"
    assert lines[2].rstrip() == "searching the frames 10/10 [##############################]"
    assert lines[3].rstrip() == "fitting: iteration 1" and len(lines[3]) == len(lines[2])  # padded over the longer line
    assert lines[4] == "fitting: iteration 12\n"  # covers the shorter line before it; close() ends the line
    with pytest.raises(pantilt.InputError, match="progress='bars'"):
        pantilt.calibrate_dataset(corner_dataset, progress="bars")
