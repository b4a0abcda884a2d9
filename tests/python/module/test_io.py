"""Files in Python: the calibration file read and written as pantilt's tools do, to the last
digit; the dataset; camera files; the URDF checked by ROS's check_urdf and by its own chain."""
import math
import shutil
import subprocess
import xml.etree.ElementTree as ElementTree

import numpy as np
import pytest
import yaml

import pantilt
from conftest import run, tool


def test_read_calibration_gives_the_file_numbers_exactly(paper_calibration):
    with open(paper_calibration) as text:
        document = yaml.safe_load(text)
    calibration = pantilt.read_calibration(paper_calibration)
    model = calibration.model
    for joint, axis, servo in (("pan", model.pan_axis, model.pan_servo), ("tilt", model.tilt_axis, model.tilt_servo)):
        assert list(axis.direction) == document[joint]["direction"]
        assert list(axis.point) == document[joint]["point_m"]
        assert servo.rest_us == document[joint]["rest_us"]
        assert servo.gain_rad_per_us == document[joint]["gain_rad_per_us"]
        assert (servo.min_us, servo.max_us) == (document[joint]["min_us"], document[joint]["max_us"])
    assert (model.camera.width, model.camera.fx, model.camera.cy) == (1920, 1081.37, 539.5)


def test_write_then_read_is_exact_and_atomic(tmp_path, paper_calibration):
    calibration = pantilt.read_calibration(paper_calibration)
    path = tmp_path / "copy.yaml"
    pantilt.write_calibration(path, calibration)
    assert pantilt.format_calibration(pantilt.read_calibration(path)) == pantilt.format_calibration(calibration)
    pantilt.write_calibration(str(tmp_path / "model.yaml"), pantilt.random_model(3))  # a model is a calibration
    assert pantilt.read_calibration(tmp_path / "model.yaml").model.pan_axis.point.tolist() == \
        pantilt.random_model(3).pan_axis.point.tolist()
    with pytest.raises(pantilt.FileError):
        pantilt.write_calibration(tmp_path / "no-such-dir" / "c.yaml", calibration)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["copy.yaml", "model.yaml"]


def test_a_bad_calibration_names_the_line_and_key(tmp_path, paper_calibration):
    text = open(paper_calibration).read().replace("gain_rad_per_us: 0.0015707963267948967", "gain_rad_per_us: -1", 1)
    with pytest.raises(pantilt.InputError, match=r"bad\.yaml:\d+: pan\.gain_rad_per_us"):
        pantilt.parse_calibration(text, "bad.yaml")
    with pytest.raises(pantilt.FileError, match="missing.yaml"):
        pantilt.read_calibration(tmp_path / "missing.yaml")


def test_read_dataset(corner_dataset):
    dataset = pantilt.read_dataset(corner_dataset)
    assert dataset.has_corners and not dataset.has_images()
    assert dataset.frames[dataset.rest_frame].pan_us == dataset.rig.pan_servo.rest_us
    assert dataset.rig.board.cols > 0 and len(dataset.corners) > 100
    assert dataset.corners[0].camera_m.shape == (3,)


def test_a_dataset_written_from_python_reads_back(tmp_path, corner_dataset):
    dataset = pantilt.read_dataset(corner_dataset)
    copy = tmp_path / "copy"
    copy.mkdir()
    pantilt.write_file_atomically(copy / "rig.yaml", pantilt.format_rig(dataset.rig))
    pantilt.write_file_atomically(copy / "frames.csv", pantilt.format_frames(dataset.frames))
    pantilt.write_file_atomically(copy / "corners.csv", pantilt.format_corners(dataset.corners))
    for name in ("rig.yaml", "frames.csv", "corners.csv"):
        assert (copy / name).read_bytes() == (corner_dataset / name).read_bytes(), name
    frames = pantilt.parse_frames((copy / "frames.csv").read_text())
    assert [f.pan_us for f in frames] == [f.pan_us for f in dataset.frames]
    with pytest.raises(pantilt.InputError, match=r"frames\.csv:2"):
        pantilt.parse_frames("frame,pan_us,tilt_us,color,depth\n0,abc,1500,,\n")


def test_camera_file_round_trip(tmp_path):
    camera = pantilt.random_model(4).camera
    path = tmp_path / "camera.yaml"
    pantilt.write_opencv_camera(path, camera)
    back = pantilt.read_camera_file(path)
    assert (back.fx, back.fy, back.cx, back.cy, back.distortion) == (camera.fx, camera.fy, camera.cx, camera.cy,
                                                                    camera.distortion)


def rpy_matrix(roll, pitch, yaw):
    """URDF's origin rotation: Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr, cp, sp, cy, sy = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch), math.cos(yaw), math.sin(yaw)
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    return rz @ ry @ rx


def axis_angle(axis, angle):
    n = np.asarray(axis) / np.linalg.norm(axis)
    k = np.array([[0, -n[2], n[1]], [n[2], 0, -n[0]], [-n[1], n[0], 0]])
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * k @ k


def chain(root, base, tip, positions):
    """The transform base -> tip of a URDF, walking its joints from the tip up (parsed here with
    ElementTree, not pantilt)."""
    joints = {j.find("child").get("link"): j for j in root.findall("joint")}
    transform = np.eye(4)
    link = tip
    while link != base:
        joint = joints[link]
        origin = joint.find("origin")
        t = np.eye(4)
        t[:3, :3] = rpy_matrix(*map(float, origin.get("rpy").split()))
        t[:3, 3] = list(map(float, origin.get("xyz").split()))
        if joint.get("type") == "revolute":
            motion = np.eye(4)
            motion[:3, :3] = axis_angle(list(map(float, joint.find("axis").get("xyz").split())),
                                        positions[joint.get("name")])
            t = t @ motion
        transform = t @ transform
        link = joint.find("parent").get("link")
    return transform


BODY_FROM_OPTICAL = np.array([[0, 0, 1, 0], [-1, 0, 0, 0], [0, -1, 0, 0], [0, 0, 0, 1]], dtype=float)


def test_urdf_passes_check_urdf_and_its_chain_is_world_T_camera_in_body_axes(tmp_path, corner_dataset):
    urdf_path = tmp_path / "rig.urdf"
    calib_path = tmp_path / "calib.yaml"
    run(tool("pt_calibrate"), "--dataset", corner_dataset, "--out", calib_path, "--urdf", urdf_path,
        "--urdf-prefix", "left_", "--urdf-effort", "0.2", "--urdf-velocity", "8")
    check = shutil.which("check_urdf")
    assert check, "check_urdf (liburdfdom-tools) is not installed: scripts/setup installs it"
    checked = subprocess.run([check, str(urdf_path)], capture_output=True, text=True)
    assert checked.returncode == 0, checked.stdout + checked.stderr
    assert "root Link: left_base_link has 1 child(ren)" in checked.stdout, checked.stdout
    root = ElementTree.parse(urdf_path).getroot()
    model = pantilt.read_calibration(calib_path).model
    assert pantilt.format_urdf(model, prefix="left_", effort_n_m=0.2, velocity_rad_s=8) == open(urdf_path).read()
    limits = {j.get("name"): j.find("limit") for j in root.findall("joint") if j.get("type") == "revolute"}
    assert float(limits["left_pan"].get("lower")) == min(model.pan_servo.min_rad, model.pan_servo.max_rad)
    assert float(limits["left_tilt"].get("effort")) == 0.2 and float(limits["left_tilt"].get("velocity")) == 8
    rng = np.random.default_rng(11)
    for _ in range(50):
        pan = rng.uniform(model.pan_servo.min_rad, model.pan_servo.max_rad)
        tilt = rng.uniform(model.tilt_servo.min_rad, model.tilt_servo.max_rad)
        got = chain(root, "left_base_link", "left_camera_optical_frame", {"left_pan": pan, "left_tilt": tilt})
        np.testing.assert_allclose(got, BODY_FROM_OPTICAL @ model.world_T_camera(pan, tilt), rtol=0, atol=1e-12)
        # camera_link is the camera in body axes: x along the optical axis.
        body = chain(root, "left_base_link", "left_camera_link", {"left_pan": pan, "left_tilt": tilt})
        np.testing.assert_allclose(body[:3, 0], got[:3, 2], rtol=0, atol=1e-12)
    with pytest.raises(pantilt.InputError, match="not a ROS name"):
        pantilt.format_urdf(model, prefix="left rig")
