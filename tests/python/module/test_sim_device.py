"""The synthetic rigs and the board in Python: write_dataset() writes what pt_sim writes, byte
for byte; the serial link drives the real firmware under pt_fwsim."""
import pytest

import pantilt
from conftest import run, tool


@pytest.mark.parametrize("preset, seed", [("paper", 3), ("desk", 1), ("random", 8)])
def test_write_dataset_writes_what_pt_sim_writes(tmp_path, preset, seed):
    run(tool("pt_sim"), "--preset", preset, "--seed", seed, "--no-images", "--out", tmp_path / "cli")
    scenario = pantilt.scenario_by_name(preset, seed)
    assert scenario.name == preset and scenario.seed == seed
    pantilt.write_dataset(scenario, tmp_path / "python", images=False)
    for name in ("rig.yaml", "frames.csv", "corners.csv", "truth.yaml"):
        assert (tmp_path / "python" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name


def test_scenario_options_are_pt_sims(tmp_path):
    scenario = pantilt.scenario_by_name("paper", 2)
    scenario.stations = 2
    scenario.mixed_frames = 4
    scenario.placements = [pantilt.BoardPlacement(1.0, 45.0)]
    pantilt.write_dataset(scenario, tmp_path / "python", images=False)
    run(tool("pt_sim"), "--preset", "paper", "--seed", 2, "--stations", 2, "--mixed-frames", 4, "--placements", "1:45",
        "--no-images",
        "--out", tmp_path / "cli")
    assert (tmp_path / "python" / "frames.csv").read_bytes() == (tmp_path / "cli" / "frames.csv").read_bytes()
    with pytest.raises(pantilt.InputError, match="preset"):
        pantilt.scenario_by_name("garden", 1)


def test_the_serial_link_drives_the_firmware(fwsim_port):
    with pantilt.open_serial_link(fwsim_port) as board:
        assert board.firmware.startswith("pantilt-fw")
        limits = board.limits()
        assert limits.pan_min_us < 1500 < limits.pan_max_us
        board.move(1612.5, 1400)
        status = board.wait_until_settled(10.0)
        assert status.settled and (status.pan_us, status.tilt_us) == (1612.5, 1400)
        assert (board.status().target_pan_us, board.status().target_tilt_us) == (1612.5, 1400)
        with pytest.raises(pantilt.DeviceError, match=r"the board refused the move: error:\d+ pan \S+ outside"):
            board.move(limits.pan_max_us + 100, 1500)
    with pytest.raises(pantilt.DeviceError, match="closed"):
        board.status()
    with pytest.raises(pantilt.DeviceError):
        pantilt.open_serial_link(fwsim_port + ".none", banner_timeout_s=0.5)


def test_move_to_takes_up_the_backlash_as_pt_aim_does(fwsim_port, paper_calibration):
    model = pantilt.read_calibration(paper_calibration).model
    model.pan_servo = model.pan_servo.with_backlash(4.0)
    model.tilt_servo = model.tilt_servo.with_backlash(3.0)
    with pantilt.open_serial_link(fwsim_port) as board:
        up = board.move_to(model, 1600.2, 1550)
        # From the rest (1500) upward: no take-up; the pulses on the firmware's step.
        assert up.take_up is None and (up.pan_us, up.tilt_us) == (1600, 1550), up
        assert (up.settled.pan_us, up.settled.tilt_us) == (1600, 1550) and up.warnings == []
        down = board.move_to(model, 1580, 1560)
        # Pan comes from above: taken up twice the backlash, at least 10 us, below; tilt at its final pulse there.
        assert down.take_up is not None and (down.take_up.pan_us, down.take_up.tilt_us) == (1570, 1560), down
        assert (down.settled.pan_us, down.settled.tilt_us) == (1580, 1560) and down.settled.settled
        # At the lower limit (the board's, narrower than the calibration's) the take-up falls
        # short, and says so.
        low = board.limits().pan_min_us
        assert low > model.pan_servo.min_us and board.within_limits(model).pan_servo.min_us == low
        board.move_to(model, low + 20, 1500)
        short = board.move_to(model, low + 2, 1500)
        assert short.take_up is not None and short.take_up.pan_us == low, short
        assert len(short.warnings) == 1 and "pan take-up" in short.warnings[0] and "2 us" in short.warnings[0], short.warnings
