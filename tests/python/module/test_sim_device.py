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
