#!/usr/bin/env python3
"""A live session with the board: aims a calibrated rig at each target in turn, moves there as
pt_aim --device does (each servo arriving from below, through a take-up pose when the last move
was above: the calibrated maps assume it), waits until both servos have settled and reads back
where they are; warnings go to stderr. Works with a real
board on /dev/ttyACM0 and with pt_fwsim's simulated one:
  pt_fwsim --link /tmp/board &
  drive_board.py /tmp/board calib.yaml 0.4,-0.3,2.0 -0.2,0.1,1.5 ..."""
import sys

import pantilt


def main(argv):
    if len(argv) < 4:
        print(__doc__, file=sys.stderr)
        return 2
    port, calibration, targets = argv[1], argv[2], argv[3:]
    with pantilt.open_serial_link(port) as board:
        # Aims planned within the board's limits: aim() says out_of_limits for what it would refuse.
        rig = board.within_limits(pantilt.read_calibration(calibration).model)
        limits = board.limits()
        print(f"{board.firmware}: pan {limits.pan_min_us:g}..{limits.pan_max_us:g} us, "
              f"tilt {limits.tilt_min_us:g}..{limits.tilt_max_us:g} us")
        pose = None  # where the rig stands: of several solutions, aim() takes the nearest
        for text in targets:
            target_m = [float(v) for v in text.split(",")]
            aim = pantilt.aim(rig, target_m, from_=pose)
            if aim.status != "ok":
                print(f"target {text}: {aim.status}: {aim.message}")
                continue
            if aim.warning:
                print(f"target {text}: warning: {aim.warning}", file=sys.stderr)
            move = board.move_to(rig, aim.pan_us, aim.tilt_us, settle_timeout_s=10.0)
            for warning in move.warnings:
                print(f"target {text}: warning: {warning}", file=sys.stderr)
            pose = (aim.pan_rad, aim.tilt_rad)
            taken_up = f" (backlash taken up at pan {move.take_up.pan_us:g} us, tilt {move.take_up.tilt_us:g} us)" \
                if move.take_up else ""
            status = move.settled
            print(f"target {text}: pan {status.pan_us:g} us, tilt {status.tilt_us:g} us, settled {status.settled}{taken_up}")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv))
    except pantilt.Error as error:
        print(f"drive_board: {error}", file=sys.stderr)
        sys.exit(4 if isinstance(error, pantilt.DeviceError) else 2)
