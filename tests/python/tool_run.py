"""Running pantilt's tools from the Python tests: a tool that fails ends the test with its
exit code and standard error."""
import subprocess
import sys


def run(*arguments):
    """Runs a tool; its standard output, or the test's end when it exits other than 0."""
    done = subprocess.run(arguments, capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"{arguments[0]} exited {done.returncode}: {done.stderr}")
    return done.stdout
