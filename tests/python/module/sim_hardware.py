"""The tests' own camera and board classes over the synthetic rig, as a user's would be written
(pantilt.Camera, pantilt.Board): test_live.py and pantilt.view's X test (tests/apps/pt_view_test.py)
drive them where the built-in sim camera and pt_fwsim's firmware are driven, and expect the same."""
import numpy as np

import pantilt


class SimulatedBoard(pantilt.Board):
    """A board that does each move at once and keeps its own clock: waiting takes no real time."""

    def __init__(self):
        super().__init__()
        self.clock_s = 0.0
        self.moves = []

    def move(self, pan_us, tilt_us):
        self.moves.append((pan_us, tilt_us))

    def wait_settled(self, timeout_s):
        pass

    def limits_us(self):
        return (600.0, 2400.0, 600.0, 2400.0)

    def now_s(self):
        return self.clock_s

    def wait_s(self, seconds):
        self.clock_s += seconds


class WrappedCamera(pantilt.Camera):
    """A user's camera class whose 'hardware' is the synthetic rig: each grab is the sim
    camera's frame, handed over as numpy arrays in a pantilt.Frame stamped with the board's clock."""

    def __init__(self, scenario, board):
        super().__init__()
        self.inner = pantilt.sim_camera(scenario, board)
        self.board = board
        self.grabs = 0

    def grab(self):
        frame = self.inner.grab()
        self.grabs += 1
        assert frame.color.dtype == np.uint8 and frame.color.ndim == 3
        return pantilt.Frame(frame.color, frame.depth_m, time_s=self.board.now_s())

    def has_depth(self):
        return self.inner.has_depth()

    def passed_through(self, pan_us, tilt_us):
        # The synthetic rig's servos move through a take-up pose too (a real camera has nothing to do).
        self.inner.passed_through(pan_us, tilt_us)
