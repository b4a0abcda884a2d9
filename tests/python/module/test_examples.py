"""The examples (examples/) run and agree, and README.md quotes them as they are."""
import os
import re
import subprocess
import sys

import numpy as np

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


class FakeI2c:
    """smbus2.SMBus's two calls, recording the PCA9685's registers."""

    def __init__(self):
        self.registers = {}

    def write_byte_data(self, address, register, value):
        assert address == 0x40
        self.registers[register] = value

    def write_i2c_block_data(self, address, register, data):
        assert address == 0x40 and len(data) == 4
        for k, value in enumerate(data):
            self.registers[register + k] = value

    def pulse_us(self, channel):
        base = 0x06 + 4 * channel
        return (self.registers[base + 2] | self.registers[base + 3] << 8) * 20000 / 4096


class FakeRealSense:
    """pyrealsense2's pipeline and align objects over the synthetic rig: the frames of the sim
    camera at the board's pulses, depth as z16 in 1 mm units."""

    def __init__(self, camera):
        self.camera = camera

    def poll_for_frames(self):
        return None

    def wait_for_frames(self):
        frame = self.camera.grab()
        depth_mm = np.round(frame.depth_m / 0.001).astype(np.uint16)
        data = lambda array: type("Frame", (), {"get_data": lambda self: array})()
        return type("Frameset", (), {"get_color_frame": lambda self: data(frame.color),
                                     "get_depth_frame": lambda self: data(depth_mm)})()

    def process(self, frames):  # rs.align: depth already registered to colour
        return frames


def test_own_hardware_classes_drive_the_check_as_the_built_in_ones(source_dir):
    sys.path.insert(0, example(source_dir, "python"))
    import own_hardware
    # The paper rig at half its image size: a quarter of the pixels to render (the sanitizer pass too).
    scenario = pantilt.scenario_by_name("paper", 4)
    scenario.truth.camera = scenario.truth.camera.resized(0.5)
    rig = pantilt.dataset_rig(scenario)
    model = pantilt.paper_model()
    model.camera = scenario.truth.camera
    clock = [0.0]
    bus = FakeI2c()

    class Observed(own_hardware.PCA9685Board):
        """The synthetic rig's servos follow every move (a real rig's do by themselves)."""

        def move(self, pan_us, tilt_us):
            super().move(pan_us, tilt_us)
            self.sim.passed_through(pan_us, tilt_us)

    board = Observed(bus, clock=lambda: clock[0], sleep=lambda s: clock.__setitem__(0, clock[0] + s))
    assert bus.registers[0xFE] == 121  # 50 Hz
    board.sim = pantilt.sim_camera(scenario, board)
    fake = FakeRealSense(board.sim)
    camera = own_hardware.RealSenseCamera(fake, fake, 0.001, clock=lambda: clock[0])
    options = dict(settle_s=0.1, rest_looks=2, max_targets=4)
    ours = pantilt.check_aim(camera, board, model, rig, **options)
    # The HAT got the last pulses, to its 4.9 us ticks; every wait was on the simulated clock.
    status = board.status()
    assert abs(bus.pulse_us(0) - status.target_pan_us) < 2.5 and abs(bus.pulse_us(1) - status.target_tilt_us) < 2.5
    assert clock[0] > 6 * 0.1

    class Scripted(pantilt.Board):
        def move(self, pan_us, tilt_us): pass
        def wait_settled(self, timeout_s): pass
        def limits_us(self): return (600.0, 2400.0, 600.0, 2400.0)
        def now_s(self): return 0.0
        def wait_s(self, seconds): pass

    reference = Scripted()
    built_in = pantilt.check_aim(pantilt.sim_camera(scenario, reference), reference, model, rig, **options)
    assert ours.csv() == built_in.csv() and ours.metrics.targets == 4
