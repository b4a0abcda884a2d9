"""The model and the aim in Python: the same numbers as the C++ tools, to the last digit."""
import math

import numpy as np
import pytest

import pantilt
from conftest import pt_aim_json


def turn(direction, point, angle):
    """A(q) = T(p) R(n, q) T(-p), written here from Rodrigues' formula, not pantilt's."""
    n = np.asarray(direction) / np.linalg.norm(direction)
    k = np.array([[0, -n[2], n[1]], [n[2], 0, -n[0]], [-n[1], n[0], 0]])
    r = np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * k @ k
    a = np.eye(4)
    a[:3, :3] = r
    a[:3, 3] = point - r @ point
    return a


def test_world_T_camera_is_the_two_turns_over_random_rigs():
    rng = np.random.default_rng(7)
    for seed in range(20):
        model = pantilt.random_model(seed)
        for _ in range(10):
            pan = rng.uniform(model.pan_servo.min_rad, model.pan_servo.max_rad)
            tilt = rng.uniform(model.tilt_servo.min_rad, model.tilt_servo.max_rad)
            expected = turn(model.pan_axis.direction, model.pan_axis.point, pan) @ turn(
                model.tilt_axis.direction, model.tilt_axis.point, tilt)
            got = model.world_T_camera(pan, tilt)
            assert got.shape == (4, 4)
            np.testing.assert_allclose(got, expected, rtol=0, atol=1e-12)
            point = rng.normal(size=3)
            np.testing.assert_allclose(model.world_from_camera(point, pan, tilt), (got @ np.append(point, 1))[:3],
                                       rtol=0, atol=1e-12)


@pytest.mark.parametrize("arguments", [
    dict(target=[0.4, -0.3, 2.0]),
    dict(target=[-0.7, 0.2, 1.5], pixel=[200.0, 900.0]),
    dict(target=[0.1, 0.1, 3.0], solver="jacobian-transpose"),
    dict(target=[0.3, -0.1, 2.5], solver="ideal"),
    dict(target=[20.0, 0.0, 0.1]),  # beyond the pan limits
    dict(target=[0.0768558473789762, -0.004986653171817401, 0.021781850316754114]),  # on the pan axis: unreachable
    dict(target=[0.0, 0.0, 0.0]),  # the optical centre at rest
])
def test_aim_equals_pt_aim_to_the_last_digit(paper_calibration, arguments):
    model = pantilt.read_calibration(paper_calibration).model
    options = ["--target=" + ",".join(repr(v) for v in arguments["target"])]
    if "pixel" in arguments:
        options.append("--pixel=" + ",".join(repr(v) for v in arguments["pixel"]))
    options += ["--solver", arguments.get("solver", "newton")]
    expected = pt_aim_json(paper_calibration, *options)
    got = pantilt.aim(model, arguments["target"], pixel=arguments.get("pixel"), solver=arguments.get("solver", "newton"))
    assert got.status == expected["status"]
    assert got.message == expected.get("message", "")
    if expected["status"] == "ok":
        for field in ("pan_rad", "tilt_rad", "pan_us", "tilt_us", "range_m", "residual_m", "iterations"):
            assert getattr(got, field) == expected[field], field


def test_aim_predicts_its_error_as_pt_aim_does(paper_calibration, tmp_path):
    calibration = pantilt.read_calibration(paper_calibration)
    assert pantilt.model_uncertainty(calibration) is None  # the example file has no sigmas
    for name in ("pan", "tilt"):
        estimate = pantilt.JointEstimate()
        estimate.sigma_direction_deg, estimate.sigma_point_mm, estimate.sigma_gain_pct = 0.01, 1.0, 0.1
        estimate.sigma_settle_deg = 0.02
        setattr(calibration, name, estimate)
    path = tmp_path / "calib.yaml"
    pantilt.write_calibration(str(path), calibration)
    read = pantilt.read_calibration(str(path))
    uncertainty = pantilt.model_uncertainty(read)
    assert uncertainty.pan.settle_rad == pytest.approx(math.radians(0.02), rel=1e-12)
    target = [0.4, -0.3, 2.0]
    expected = pt_aim_json(str(path), "--target=" + ",".join(repr(v) for v in target))
    got = pantilt.aim(read.model, target, uncertainty=uncertainty)
    assert got.predicted_error.sigma_mm == expected["predicted_sigma_mm"]
    assert got.predicted_error.sigma_px == expected["predicted_sigma_px"]
    assert pantilt.aim(read.model, target).predicted_error is None


def test_aim_from_a_pose_chooses_the_nearest_solution_and_takes_pairs_or_joint_angles(paper_calibration):
    model = pantilt.read_calibration(paper_calibration).model
    target = [0.4, -0.3, 2.0]
    by_pair = pantilt.aim(model, target, from_=(0.1, -0.05))
    by_angles = pantilt.aim(model, target, from_=pantilt.JointAngles(0.1, -0.05))
    assert (by_pair.pan_rad, by_pair.tilt_rad) == (by_angles.pan_rad, by_angles.tilt_rad)
    seen = model.camera_from_world(target, by_pair.pan_rad, by_pair.tilt_rad)
    assert math.hypot(seen[0], seen[1]) < 1e-9


def test_bad_input_raises_input_error_with_the_library_message(paper_calibration):
    model = pantilt.read_calibration(paper_calibration).model
    with pytest.raises(pantilt.InputError, match="solver must be newton, jacobian-transpose or ideal, not 'fast'"):
        pantilt.aim(model, [0, 0, 2], solver="fast")
    with pytest.raises(ValueError, match="ServoMap"):
        pantilt.ServoMap(1500, -1.0, 500, 2500)
    with pytest.raises(pantilt.Error, match="RotationAxis: the direction must be finite and non-zero"):
        pantilt.RotationAxis([0, 0, 0], [0, 0, 0])


def test_arguments_that_cannot_be_aimed_at_raise_input_error_naming_them(paper_calibration):
    """Issue 29: a non-finite target, a pixel outside the image, a vector of the wrong length or
    a pose that is neither JointAngles nor a pair raise InputError saying what was expected,
    not "unreachable" or pybind11's list of signatures."""
    model = pantilt.read_calibration(paper_calibration).model
    cases = [
        (dict(target_m=[math.nan, 0, 2]), "the target \\(nan, 0, 2\\) is not a finite point"),
        (dict(target_m=[1, 2]), "target_m must be 3 numbers \\(x, y, z in metres, world frame\\), not \\[1, 2\\]"),
        (dict(target_m="0,0,2"), "target_m must be 3 numbers"),
        (dict(target_m=[0, 0, 2], from_=1500), "from_ must be a JointAngles or \\(pan_rad, tilt_rad\\), not 1500"),
        (dict(target_m=[0, 0, 2], pixel=[-100, 5]), "the pixel \\(-100, 5\\) lies outside the 1920 x 1080 image"),
        (dict(target_m=[0, 0, 2], pixel=[1, 2, 3]), "pixel must be 2 numbers"),
    ]
    for arguments, message in cases:
        with pytest.raises(pantilt.InputError, match=message):
            pantilt.aim(model, **arguments)
    assert pantilt.aim(model, np.array([0.1, 0.0, 2.0]), pixel=(960.0, 540.0)).status == "ok"


def test_without_numpy_the_import_says_so():
    """Issue 30: an interpreter without numpy fails at the import, naming numpy and itself."""
    import subprocess
    import sys
    result = subprocess.run([sys.executable, "-c", "import sys; sys.modules['numpy'] = None; import pantilt"],
                            capture_output=True, text=True)
    assert result.returncode != 0
    assert "pantilt needs numpy, which " + sys.executable + " cannot import" in result.stderr, result.stderr


def test_objects_print_their_values(paper_calibration):
    """Issue 30: reprs show the values, not an address."""
    model = pantilt.read_calibration(paper_calibration).model
    text = repr(model)
    assert text.startswith("PanTiltModel(pan_axis=RotationAxis(direction=[") and "camera=PinholeCamera(width=1920" in text
    assert "0x" not in text
    assert repr(pantilt.Checkerboard(10, 7, 0.1)) == "Checkerboard(cols=10, rows=7, square_m=0.1)"
    assert model.camera.try_ray([960.0, 540.0]) is not None
    # Every other class shows its values too: numbers as they are, arrays by shape, lists by length.
    assert repr(pantilt.BoardPlacement(1.0, 45.0)) == "BoardPlacement(distance_factor=1.0, turn_deg=45.0)"
    assert repr(pantilt.JointAngles(0.1, 0.2)) == "JointAngles(pan_rad=0.1, tilt_rad=0.2)"
    scenario = repr(pantilt.scenario_by_name("paper", 1))
    assert "name='paper'" in scenario and "world_T_board=array(4, 4)" in scenario and "placements=[0 items]" in scenario
    calibration = repr(pantilt.read_calibration(paper_calibration))
    assert calibration.startswith("Calibration(") and "0x" not in calibration
    for name in dir(pantilt):
        cls = getattr(pantilt, name)
        if isinstance(cls, type) and not issubclass(cls, BaseException):
            assert cls.__repr__ is not object.__repr__, name


def test_the_module_documents_itself():
    assert "solver" in pantilt.aim.__doc__ and "from_" in pantilt.aim.__doc__
    for name in ("RotationAxis", "ServoMap", "PinholeCamera", "PanTiltModel", "read_calibration",
                 "calibrate_dataset", "open_serial_link", "write_dataset", "format_urdf"):
        assert getattr(pantilt, name).__doc__, name
