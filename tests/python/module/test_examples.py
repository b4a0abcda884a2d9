"""The examples (examples/) run and agree, and README.md quotes them as they are."""
import os
import re
import subprocess
import sys

import pantilt
from conftest import run

TARGETS = [("0.4", "-0.3", "2.0"), ("-0.7", "0.2", "1.5", "200", "900"), ("0.1", "0.1", "3.0")]


def example(source_dir, *parts):
    return os.path.join(source_dir, "examples", *parts)


def test_aim_from_file_in_cpp_and_python_print_the_same(source_dir, paper_calibration):
    cpp = os.path.join(os.environ["PANTILT_BUILD_DIR"], "examples", "aim_from_file")
    python = example(source_dir, "python", "aim_from_file.py")
    for target in TARGETS:
        from_cpp = run(cpp, paper_calibration, *target)
        from_python = run(sys.executable, python, paper_calibration, *target)
        assert from_cpp == from_python and from_cpp.startswith("pan "), (from_cpp, from_python)
        aim = pantilt.aim(pantilt.read_calibration(paper_calibration).model, [float(v) for v in target[:3]],
                          pixel=[float(v) for v in target[3:]] or None)
        assert from_python == f"pan {pantilt.quantise_pulse_us(aim.pan_us):g} us, " \
                              f"tilt {pantilt.quantise_pulse_us(aim.tilt_us):g} us\n"
    for program in ([cpp], [sys.executable, python]):
        on_pan_axis = ["0.0768558473789762", "-0.004986653171817401", "0.021781850316754114"]
        unreachable = subprocess.run(program + [paper_calibration, *on_pan_axis], capture_output=True, text=True)
        assert unreachable.returncode == 3 and unreachable.stderr.startswith("unreachable: "), unreachable.stderr
        missing = subprocess.run(program + ["/no/calib.yaml", "0", "0", "2"], capture_output=True, text=True)
        assert missing.returncode == 2 and "/no/calib.yaml" in missing.stderr, missing.stderr


def test_calibrate_and_plot(tmp_path, source_dir, corner_dataset):
    plot = tmp_path / "residuals.png"
    out = run(sys.executable, example(source_dir, "python", "calibrate_and_plot.py"), corner_dataset, plot,
              "--method", "refined", "--out", tmp_path / "calib.yaml")
    assert out.startswith("refined: ") and "pan axis: direction" in out, out
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert pantilt.read_calibration(tmp_path / "calib.yaml").fit.method == "refined"


def test_drive_board_against_pt_fwsim(fwsim_port, source_dir, paper_calibration):
    # The last one lies on the paper rig's pan axis (examples/paper-rig.yaml's pan.point_m).
    targets = ["0.4,-0.3,2.0", "-0.2,0.1,1.5", "0.0768558473789762,-0.004986653171817401,0.021781850316754114"]
    out = run(sys.executable, example(source_dir, "python", "drive_board.py"), fwsim_port, paper_calibration, *targets)
    lines = out.splitlines()
    assert lines[0].startswith("pantilt-fw"), out
    model = pantilt.read_calibration(paper_calibration).model
    first = pantilt.aim(model, [0.4, -0.3, 2.0])
    assert lines[1] == f"target 0.4,-0.3,2.0: pan {pantilt.quantise_pulse_us(first.pan_us):g} us, " \
                       f"tilt {pantilt.quantise_pulse_us(first.tilt_us):g} us, settled True", out
    second = pantilt.aim(model, [-0.2, 0.1, 1.5])
    assert lines[2] == f"target -0.2,0.1,1.5: pan {pantilt.quantise_pulse_us(second.pan_us):g} us, " \
                       f"tilt {pantilt.quantise_pulse_us(second.tilt_us):g} us, settled True", out
    assert lines[3].startswith(f"target {targets[2]}: unreachable: "), out


def test_readme_quotes_the_examples_as_they_are(source_dir):
    readme = open(os.path.join(source_dir, "README.md")).read()
    blocks = re.findall(r"```(?:cpp|python)\n(.*?)```", readme, re.S)
    for path in ("cpp/aim_from_file.cpp", "python/aim_from_file.py"):
        text = open(example(source_dir, *path.split("/"))).read()
        assert text in blocks, f"README.md does not quote examples/{path} as it is"
