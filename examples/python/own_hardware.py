#!/usr/bin/env python3
"""Hardware of your own: a PCA9685 servo HAT (a Raspberry Pi's I2C bus, smbus2) as a
pantilt.Board and an Intel RealSense (pyrealsense2) as a pantilt.Camera, then the acceptance
check of a calibrated rig (pt_check's, in Python) with them.

    own_hardware.py calib.yaml rig.yaml [--bus 1] [--pan-channel 0] [--tilt-channel 1]

Neither smbus2 nor pyrealsense2 is in Debian: pip install them on the Pi. The classes take the
bus and the pipeline as arguments, so the tests run them with fakes over the synthetic rig."""
import argparse
import sys
import time

import numpy as np

import pantilt


class PCA9685Board(pantilt.Board):
    """Two servos on a PCA9685 at 50 Hz. It has no position feedback, so a move is taken as
    settled after the servo's slew time (its datasheet speed) for the largest step."""

    ADDRESS = 0x40
    MODE1, PRESCALE, LED0_ON_L = 0x00, 0xFE, 0x06
    FRAME_US = 20000.0  # 50 Hz

    def __init__(self, bus, pan_channel=0, tilt_channel=1, limits_us=(600.0, 2400.0, 600.0, 2400.0),
                 us_per_s=1000.0 / 0.2, clock=time.monotonic, sleep=time.sleep):
        super().__init__()
        self.bus, self.channels, self.limits = bus, (pan_channel, tilt_channel), limits_us
        self.us_per_s, self.clock, self.sleep = us_per_s, clock, sleep
        self.last_us, self.step_us = None, 0.0
        # 25 MHz oscillator / (4096 * 50 Hz) - 1 = 121: the prescaler is set while asleep.
        bus.write_byte_data(self.ADDRESS, self.MODE1, 0x10)
        bus.write_byte_data(self.ADDRESS, self.PRESCALE, round(25e6 / (4096 * 50)) - 1)
        bus.write_byte_data(self.ADDRESS, self.MODE1, 0x20)  # awake, register auto-increment

    def move(self, pan_us, tilt_us):
        for channel, pulse_us in zip(self.channels, (pan_us, tilt_us)):
            off = round(pulse_us * 4096 / self.FRAME_US)  # 4.88 us a tick: coarser than the 0.5 us step
            self.bus.write_i2c_block_data(self.ADDRESS, self.LED0_ON_L + 4 * channel, [0, 0, off & 0xFF, off >> 8])
        if self.last_us is not None:
            self.step_us = max(abs(pan_us - self.last_us[0]), abs(tilt_us - self.last_us[1]))
        self.last_us = (pan_us, tilt_us)

    def wait_settled(self, timeout_s):
        self.wait_s(min(self.step_us / self.us_per_s + 0.04, timeout_s))

    def limits_us(self):
        return self.limits

    def now_s(self):
        return self.clock()

    def wait_s(self, seconds):
        self.sleep(seconds)

    def firmware(self):
        return "PCA9685 on I2C 0x40"


class RealSenseCamera(pantilt.Camera):
    """Colour and depth aligned to colour from a pyrealsense2 pipeline (started by the caller);
    each frame stamped with the board's clock when it arrived."""

    def __init__(self, pipeline, align, depth_units_m, clock=time.monotonic):
        super().__init__(depth_scale_m=depth_units_m)
        self.pipeline, self.align, self.depth_units_m, self.clock = pipeline, align, depth_units_m, clock

    def grab(self):
        for _ in range(3):  # frames queued before the move ended are stale
            self.pipeline.poll_for_frames()
        frames = self.align.process(self.pipeline.wait_for_frames())
        color = np.asanyarray(frames.get_color_frame().get_data())
        depth = np.asanyarray(frames.get_depth_frame().get_data()).astype(np.float64) * self.depth_units_m
        return pantilt.Frame(color, depth, time_s=self.clock())

    def has_depth(self):
        return True

    def description(self):
        return "RealSense (pyrealsense2)"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("calibration")
    parser.add_argument("rig")
    parser.add_argument("--bus", type=int, default=1)
    parser.add_argument("--pan-channel", type=int, default=0)
    parser.add_argument("--tilt-channel", type=int, default=1)
    args = parser.parse_args()
    try:
        import pyrealsense2 as rs
        import smbus2
    except ImportError as e:
        sys.exit(f"own_hardware.py: {e} (pip install smbus2 pyrealsense2 on the rig's computer)")
    rig = pantilt.read_rig(args.rig)
    pipeline = rs.pipeline()
    config = rs.config()
    config.enable_stream(rs.stream.color, rig.camera.width, rig.camera.height, rs.format.bgr8, 30)
    config.enable_stream(rs.stream.depth, rig.camera.width, rig.camera.height, rs.format.z16, 30)
    profile = pipeline.start(config)
    units = profile.get_device().first_depth_sensor().get_depth_scale()
    board = PCA9685Board(smbus2.SMBus(args.bus), args.pan_channel, args.tilt_channel)
    camera = RealSenseCamera(pipeline, rs.align(rs.stream.color), units)
    result = pantilt.check_aim(camera, board, pantilt.read_calibration(args.calibration).model, rig,
                               log=lambda line: print(line, file=sys.stderr))
    print(result)


if __name__ == "__main__":
    main()
