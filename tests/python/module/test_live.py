"""Cameras and boards of Python's own: a user's pantilt.Camera and pantilt.Board (here the
tests' fakes over the synthetic rig, a simulated clock) run a live calibration and the check,
and give what the built-in sim camera and the real firmware under pt_fwsim give."""
import os

import numpy as np
import pytest

import pantilt
from conftest import run, tool
from sim_hardware import SimulatedBoard, WrappedCamera


SESSION = dict(pan_frames=9, tilt_frames=5, mixed_frames=4, settle_s=0.25, progress=None)


def test_a_python_camera_and_board_calibrate_live_as_the_built_in_sim_camera(tmp_path):
    scenario = pantilt.scenario_by_name("desk", 2)
    rig = pantilt.dataset_rig(scenario)
    board = SimulatedBoard()
    camera = WrappedCamera(scenario, board)
    lines = []
    ours = pantilt.calibrate_live(camera, board, rig, tmp_path / "python", log=lines.append, **SESSION)
    # 1 + 9 + 5 poses of the cross, 4 diagonal ones; the settle time waited on the board's clock.
    assert camera.grabs == 19 and board.clock_s == pytest.approx(19 * 0.25)
    assert any("(19/19)" in line for line in lines), lines
    assert board.moves[-1] == (1500.0, 1500.0)  # back to rest

    reference_board = SimulatedBoard()
    built_in = pantilt.calibrate_live(pantilt.sim_camera(scenario, reference_board), reference_board, rig,
                                      tmp_path / "built-in", **SESSION)
    assert reference_board.moves == board.moves
    # (the built-in sim camera also writes its truth.yaml; a user's camera has none)
    for name in ("frames.csv", "rig.yaml", "color/frame_007.png"):
        assert (tmp_path / "python" / name).read_bytes() == (tmp_path / "built-in" / name).read_bytes(), name
    assert np.array_equal(ours.model.pan_axis.point, built_in.model.pan_axis.point)
    assert ours.model.tilt_servo.gain_rad_per_us == built_in.model.tilt_servo.gain_rad_per_us


def test_check_aim_with_python_hardware_gives_pt_checks_numbers_through_the_firmware(tmp_path, fwsim_port):
    scenario = pantilt.scenario_by_name("desk", 2)
    rig = pantilt.dataset_rig(scenario)
    board = SimulatedBoard()
    calibrated = pantilt.calibrate_live(WrappedCamera(scenario, board), board, rig, tmp_path / "session", **SESSION)
    calibration = tmp_path / "calib.yaml"
    pantilt.write_calibration(calibration, calibrated.calibration())

    # The check as a user runs it: pt_check, the real firmware under pt_fwsim, the sim camera at
    # the pulse widths it measures on the pins.
    run(tool("pt_check"), "--calib", calibration, "--device", fwsim_port, "--camera", "sim:desk:2", "--settle", "0",
        "--rest-looks", "2", "--targets", "6", "--out", tmp_path / "check")
    # The same with the Python board and camera: the same moves, so the same frames and figures.
    board = SimulatedBoard()
    result = pantilt.check_aim(WrappedCamera(scenario, board), board, calibrated.model, rig, settle_s=0, rest_looks=2,
                               max_targets=6)
    assert result.metrics.targets == 6 and not result.unseen
    assert 0 < result.metrics.rmse_px < 20, str(result)
    assert "| pantilt |" in str(result)
    assert (tmp_path / "check" / "check.csv").read_text() == result.csv()


def test_a_camera_or_board_without_its_methods_is_told(tmp_path):
    class Blind(pantilt.Camera):
        pass

    class Mute(pantilt.Board):
        def limits_us(self):
            return (600.0, 2400.0, 600.0, 2400.0)

    scenario = pantilt.scenario_by_name("desk", 1)
    pantilt.write_dataset(scenario, tmp_path, images=False)
    truth = pantilt.read_calibration(tmp_path / "truth.yaml").model
    with pytest.raises(pantilt.InputError, match="must define move"):
        pantilt.check_aim(pantilt.sim_camera(scenario, SimulatedBoard()), Mute(), truth,
                          pantilt.dataset_rig(scenario))
    board = SimulatedBoard()
    with pytest.raises(pantilt.InputError, match="must define grab"):
        pantilt.check_aim(Blind(), board, truth, pantilt.dataset_rig(scenario))
    with pytest.raises(pantilt.InputError, match="pantilt.Board, not str"):
        pantilt.check_aim(Blind(), "COM3", truth, pantilt.dataset_rig(scenario))


def test_aim_closed_loop_puts_a_seen_corner_on_the_pixel(tmp_path):
    import cv2
    scenario = pantilt.scenario_by_name("paper", 3)
    pantilt.write_dataset(scenario, tmp_path, images=False)
    truth = pantilt.read_calibration(tmp_path / "truth.yaml").model
    board = SimulatedBoard()
    camera = WrappedCamera(scenario, board)
    centre = np.array([truth.camera.cx, truth.camera.cy])

    def corners(frame):
        grey = cv2.cvtColor(frame.color, cv2.COLOR_BGR2GRAY)
        found, points = cv2.findChessboardCorners(grey, (scenario.board.cols, scenario.board.rows))
        assert found
        points = cv2.cornerSubPix(grey, points, (5, 5), (-1, -1),
                                  (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 50, 1e-3))
        return points.reshape(-1, 2)

    # The target: the corner nearest a pixel off the centre at rest, in 3D from the depth there.
    rest = camera.grab()
    off_centre = centre + np.array([60.0, -40.0])
    seen = corners(rest)
    pixel = seen[np.argmin(np.linalg.norm(seen - off_centre, axis=1))]
    depth = rest.depth_m[int(round(pixel[1])), int(round(pixel[0]))]
    target = truth.camera.unproject(pixel, depth)

    def find(frame, pan_us, tilt_us):
        points = corners(frame)
        return points[np.argmin(np.linalg.norm(points - centre, axis=1))]

    result = pantilt.aim_closed_loop(camera, board, truth, target, find, tolerance_px=0.3, looks=6, settle_s=0.2)
    assert result.open_loop.status == "ok"
    assert result.within_tolerance, [look.error_px for look in result.looks]
    assert np.linalg.norm(result.looks[-1].error_px) <= 0.3 and 1 <= len(result.looks) <= 6
    assert result.elapsed_s == pytest.approx(0.2 * len(result.looks))  # the settle, on the board's clock
