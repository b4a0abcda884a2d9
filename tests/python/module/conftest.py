"""The pytest suite of the Python module (`import pantilt`), run by ctest: the build tree's
module (PYTHONPATH) against the build tree's tools, whose paths come from the environment
ctest sets (tests/CMakeLists.txt): PANTILT_APPS (the tools' folder), PANTILT_SOURCE_DIR,
PANTILT_FIRMWARE_ELF (empty without the firmware), PANTILT_BUILD_DIR."""
import json
import os
import subprocess
import time

import pytest
import yaml

import pantilt


def tool(name):
    """The path of one of the project's tools in the build tree."""
    return os.path.join(os.environ["PANTILT_APPS"], name)


def run(*arguments):
    """Runs a tool; its standard output. A tool that fails fails the test with its stderr."""
    done = subprocess.run([str(a) for a in arguments], capture_output=True, text=True)
    assert done.returncode == 0, f"{arguments[0]} exited {done.returncode}: {done.stderr}"
    return done.stdout


def pt_aim_json(calibration, *arguments):
    """pt_aim --json's object for a calibration file and options."""
    done = subprocess.run([tool("pt_aim"), "--calib", str(calibration), "--json", *arguments],
                          capture_output=True, text=True)
    return json.loads(done.stdout)


def pt_calibrate_text(dataset, out, *options):
    run(tool("pt_calibrate"), "--dataset", dataset, "--out", out, *options)
    return open(out).read()


def python_text(dataset, reference_text, **options):
    """The calibration file text of calibrate_dataset(dataset, **options), recorded with the
    tool and date of the pt_calibrate file it is compared with."""
    fit = yaml.safe_load(reference_text)["fit"]
    calibrated = pantilt.calibrate_dataset(str(dataset), **options)
    return pantilt.format_calibration(calibrated.calibration(tool=fit["tool"], date_utc=fit["date"])), calibrated


@pytest.fixture(scope="session")
def source_dir():
    return os.environ["PANTILT_SOURCE_DIR"]


@pytest.fixture(scope="session")
def paper_calibration(source_dir):
    """The example calibration of the paper's rig (examples/paper-rig.yaml)."""
    return os.path.join(source_dir, "examples", "paper-rig.yaml")


@pytest.fixture(scope="session")
def corner_dataset(tmp_path_factory):
    """A paper-preset dataset without images (corners.csv), written by pt_sim."""
    directory = tmp_path_factory.mktemp("datasets") / "paper"
    run(tool("pt_sim"), "--preset", "paper", "--seed", "5", "--no-images", "--out", directory)
    return directory


@pytest.fixture
def fwsim_port(tmp_path):
    """pt_fwsim running the real firmware in the background; the path of its serial port."""
    elf = os.environ.get("PANTILT_FIRMWARE_ELF", "")
    if not elf:
        pytest.skip("built without the firmware (gcc-avr) or simavr")
    link = tmp_path / "board"
    process = subprocess.Popen([tool("pt_fwsim"), elf, "--link", str(link), "--quiet", "--seconds", "120"],
                               stdout=subprocess.DEVNULL)
    for _ in range(500):
        if link.exists():
            break
        time.sleep(0.01)
    yield str(link)
    process.terminate()
    process.wait()
