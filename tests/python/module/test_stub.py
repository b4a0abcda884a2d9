"""The type stub python/pantilt.pyi is the module's (regenerated from the build tree's module by
python/generate_stub.py, byte for byte), is valid for mypy --strict, and the examples
type-check against it. (Labelled packaging: the asan pass leaves it to the dev pass.)"""
import os
import shutil
import subprocess
import sys

import pantilt


def test_the_checked_in_stub_is_the_modules(tmp_path, source_dir):
    generated = tmp_path / "pantilt.pyi"
    done = subprocess.run([sys.executable, os.path.join(source_dir, "python", "generate_stub.py"), str(generated)],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    checked_in = os.path.join(source_dir, "python", "pantilt.pyi")
    assert generated.read_text() == open(checked_in).read(), \
        "python/pantilt.pyi is out of date: regenerate it (PYTHONPATH=build/dev/python python3 python/generate_stub.py " \
        "python/pantilt.pyi)"
    # Every public name of the module is in it.
    text = generated.read_text()
    for name in dir(pantilt):
        if not name.startswith("_"):
            assert f"class {name}" in text or f"def {name}(" in text or f"{name}: " in text, name


def test_mypy_accepts_the_stub_and_the_examples_against_it(tmp_path, source_dir):
    mypy = shutil.which("mypy")
    assert mypy, "mypy is missing (scripts/setup installs it)"
    shutil.copy(os.path.join(source_dir, "python", "pantilt.pyi"), tmp_path / "pantilt.pyi")
    environment = dict(os.environ, MYPYPATH=str(tmp_path))
    stub = subprocess.run([mypy, "--strict", "--no-incremental", "--cache-dir", os.devnull, str(tmp_path / "pantilt.pyi")],
                          capture_output=True, text=True, env=environment)
    assert stub.returncode == 0, stub.stdout + stub.stderr
    examples = [os.path.join(source_dir, "examples", "python", name)
                for name in ("aim_from_file.py", "drive_board.py", "calibrate_and_plot.py")]
    checked = subprocess.run([mypy, "--no-incremental", "--cache-dir", os.devnull, "--ignore-missing-imports", *examples],
                             capture_output=True, text=True, env=environment)
    assert checked.returncode == 0, checked.stdout + checked.stderr
    # And it finds a misuse: a pulse is a float, not a string.
    wrong = tmp_path / "wrong.py"
    wrong.write_text("import pantilt\npantilt.quantise_pulse_us('1500')\n")
    misuse = subprocess.run([mypy, "--no-incremental", "--cache-dir", os.devnull, str(wrong)], capture_output=True,
                            text=True, env=environment)
    assert misuse.returncode == 1 and "quantise_pulse_us" in misuse.stdout, misuse.stdout
