"""Tracking from Python (pantilt.run_tracking, pt_track's loop; pantilt.Tracker): a user's own camera, board and detector
(here Python classes over the synthetic rig's slewing board and rendered target, on its simulated
clock) track as the built-in ones do, to the last digit; the baseline PID and the latency tool."""
import numpy as np
import pytest

import pantilt


def half_size(preset, seed):
    scenario = pantilt.scenario_by_name(preset, seed)
    scenario.truth.camera = scenario.truth.camera.resized(0.5)
    return scenario


@pytest.fixture
def rig(tmp_path):
    scenario = half_size("paper", 1)
    pantilt.write_dataset(scenario, tmp_path, images=False)
    return scenario, pantilt.read_calibration(tmp_path / "truth.yaml").model


class UsersBoard(pantilt.Board):
    """A user's board class; its 'hardware' is the simulated slewing board."""

    def __init__(self, inner):
        super().__init__()
        self.inner = inner

    def move(self, pan_us, tilt_us):
        self.inner.move(pan_us, tilt_us)

    def wait_settled(self, timeout_s):
        self.inner.wait_settled(timeout_s)

    def limits_us(self):
        return self.inner.limits_us()

    def now_s(self):
        return self.inner.now_s()

    def wait_s(self, seconds):
        self.inner.wait_s(seconds)


class UsersCamera(pantilt.Camera):
    """A user's camera class: the rendered target's frames as numpy, stamped with their exposure."""

    def __init__(self, inner):
        super().__init__()
        self.inner = inner

    def grab(self):
        frame = self.inner.grab()
        return pantilt.Frame(frame.color, None, time_s=frame.time_s)


def test_a_users_camera_board_and_detector_track_as_the_built_in_ones(rig):
    scenario, model = rig
    board = pantilt.SimSlewingBoard(scenario)
    camera = pantilt.SimTargetCamera(scenario, board, "sinusoid:8")
    built_in = pantilt.run_tracking(camera, board, model, camera.detector(model.camera), seconds=3)

    inner_board = pantilt.SimSlewingBoard(scenario)
    inner_camera = pantilt.SimTargetCamera(scenario, inner_board, "sinusoid:8")
    blob = pantilt.blob_detector(camera=model.camera)
    seen = []

    def users_detector(frame):
        # The user's own code: here the built-in blob finder on the numpy frame.
        assert frame.color.dtype == np.uint8 and frame.color.shape == (540, 960, 3)
        found = blob(frame)
        seen.append(found is not None)
        return None if found is None else pantilt.Detection(found.pixel_px, range_m=found.range_m)

    ours = pantilt.run_tracking(UsersCamera(inner_camera), UsersBoard(inner_board), model, users_detector, seconds=3)
    assert len(ours) == len(built_in) == 90
    assert all(seen)
    assert [s.command for s in ours] == [s.command for s in built_in]
    assert [s.exposed_s for s in ours] == [s.exposed_s for s in built_in]
    assert inner_board.moves == board.moves > 10
    # Against the truth the camera kept: the target within a few pixels of the centre after 1 s.
    centre = np.array([model.camera.cx, model.camera.cy])
    errors = [np.linalg.norm(p - centre) for p in inner_camera.true_pixels()[30:]]
    assert np.sqrt(np.mean(np.square(errors))) < 4.0


def test_the_pid_baseline_lags_a_moving_target_the_tracker_follows(rig):
    scenario, model = rig
    errors = {}
    for controller in ("pantilt", "pid"):
        board = pantilt.SimSlewingBoard(scenario)
        camera = pantilt.SimTargetCamera(scenario, board, "constant:20")
        samples = pantilt.run_tracking(camera, board, model, camera.detector(model.camera), controller=controller, seconds=2.5,
                                pid=(0.3, 0.0, 0.0))
        assert samples[-1].command.state in ("tracking", "still")
        centre = np.array([model.camera.cx, model.camera.cy])
        errors[controller] = np.sqrt(np.mean([np.linalg.norm(p - centre) ** 2 for p in camera.true_pixels()[45:]]))
    assert errors["pantilt"] < 3.0
    assert errors["pantilt"] < 0.5 * errors["pid"], errors


def test_measure_latency_through_a_users_board_and_camera(rig):
    scenario, model = rig
    inner_board = pantilt.SimSlewingBoard(scenario, command_latency_s=0.03)
    inner_camera = pantilt.SimTargetCamera(scenario, inner_board, "still")
    m = pantilt.measure_latency(UsersCamera(inner_camera), UsersBoard(inner_board))
    assert m.stamped and m.frame_period_s == pytest.approx(1 / 30)
    assert 0.03 <= m.command_to_motion_s <= 0.03 + m.frame_period_s + 1e-9
    with pytest.raises(pantilt.InputError, match="controller must be 'pantilt' or 'pid'"):
        pantilt.run_tracking(inner_camera, inner_board, model, inner_camera.detector(model.camera), controller="kalman")


def test_an_aruco_marker_as_the_target(rig):
    scenario, model = rig
    board = pantilt.SimSlewingBoard(scenario)
    camera = pantilt.SimTargetCamera(scenario, board, "sinusoid:6", diameter_m=0.2, marker_id=5)
    samples = pantilt.run_tracking(camera, board, model, pantilt.aruco_detector(model.camera, id=5, side_m=0.2), seconds=2.5)
    assert all(s.seen is not None for s in samples)
    assert 1.5 < samples[-1].seen.range_m < 2.5  # the marker 2 m away
    centre = np.array([model.camera.cx, model.camera.cy])
    assert np.sqrt(np.mean([np.linalg.norm(p - centre) ** 2 for p in camera.true_pixels()[30:]])) < 4.0


def test_the_tracker_on_its_own_puts_a_seen_point_in_the_world(rig):
    scenario, model = rig
    tracker = pantilt.Tracker(model, model.pan_servo.rest_us, model.tilt_servo.rest_us)
    target = np.array([0.3, -0.1, 2.0])
    # Seen from the pose the tracker believes the servos stand at (rest, settled from below).
    pose = tracker.pose_at(0.0)
    in_camera = model.camera_from_world(target, pose.pan_rad, pose.tilt_rad)
    seen = pantilt.Detection(model.camera.project(in_camera), range_m=float(np.linalg.norm(in_camera)))
    assert np.allclose(tracker.world_point(seen, 0.0), target, atol=1e-9)
    command = tracker.step(seen, 0.0, 0.05)
    assert command.move and command.state == "restarted"
    assert np.allclose(tracker.target_at(0.0), target, atol=1e-9)


def test_a_face_as_the_target():
    """OpenCV's Haar cascade (opencv-data) on a real photograph (Grace Hopper's, from
    python-matplotlib-data): the face's centre and a range from its width."""
    import cv2
    photo = "/usr/share/matplotlib/mpl-data/sample_data/grace_hopper.jpg"
    camera = pantilt.PinholeCamera()
    camera.width, camera.height, camera.fx, camera.fy, camera.cx, camera.cy = 512, 600, 600.0, 600.0, 255.5, 299.5
    found = pantilt.face_detector(camera)(pantilt.Frame(cv2.imread(photo)))
    assert found is not None
    assert np.linalg.norm(found.pixel_px - np.array([265.5, 215.5])) < 15
    assert found.range_m == pytest.approx(600 * 0.15 / 222, rel=0.1)
    with pytest.raises(pantilt.InputError, match="opencv-data"):
        pantilt.face_detector(camera, cascade_file="/no/such.xml")
