"""`ros2 run quad_sim simulate`: open-loop replay of wrench commands through the dynamics.

    simulate --vehicle quadrotor|aerial_manipulator|FILE.yaml --dynamics simple|realistic \\
             --initial STATE.json --commands CMDS.csv --out STATES.csv \\
             [--dtype float64|float32] [--duration SECONDS] [--ee]

The file formats are documented in quad_sim.replay. Physics runs at 100 Hz; STATES.csv has one
row per physics step, the initial state included. Errors are reported on stderr as one line and
exit with status 2. Example input: share/quad_sim/config/examples/ (state.json, commands.csv).
"""

import argparse
import dataclasses
import sys

PROG = "simulate"


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(
        prog=PROG,
        description=(
            "Replay body-frame wrench commands (CMDS.csv: t,thrust,mx,my,mz; each row held "
            "until the next row's t) open loop from an initial state (STATE.json: position, "
            "quaternion xyzw, velocity world, angular_velocity body) and write one state per "
            "100 Hz physics step (STATES.csv: t,px,py,pz,qx,qy,qz,qw,vx,vy,vz,wx,wy,wz)."
        ),
    )
    p.add_argument(
        "--vehicle", required=True, help="quadrotor, aerial_manipulator or a vehicle YAML file"
    )
    p.add_argument("--dynamics", required=True, choices=("simple", "realistic"))
    p.add_argument("--initial", required=True, metavar="STATE.json")
    p.add_argument("--commands", required=True, metavar="CMDS.csv")
    p.add_argument("--out", required=True, metavar="STATES.csv", help="output file ('-': stdout)")
    p.add_argument(
        "--dtype",
        choices=("float64", "float32"),
        default="float64",
        help="floating-point precision of the simulation (default float64)",
    )
    p.add_argument(
        "--duration",
        type=float,
        default=None,
        metavar="SECONDS",
        help="simulated time from the first command (default: up to the end of the "
        "last row, which is held as long as the row before it)",
    )
    p.add_argument(
        "--time-unit",
        choices=("s", "ms"),
        default=None,
        help="unit of CMDS.csv's column t (default s; whole-number times at least "
        "10 apart spanning over 1000 s are refused as probable milliseconds "
        "unless the unit is given)",
    )
    p.add_argument(
        "--ee",
        action="store_true",
        help="append the end-effector position and velocity (world): ex,ey,ez,evx,evy,evz",
    )
    return p


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        import torch

        from quad_sim.replay import (
            ReplayError,
            check_time_unit,
            format_states,
            read_commands,
            read_initial_state,
            replay,
        )
        from quad_sim.vehicles import load_vehicle

        try:
            vehicle = load_vehicle(args.vehicle)
            initial = read_initial_state(args.initial)
            commands = read_commands(args.commands)
            if args.time_unit == "ms":
                commands = dataclasses.replace(commands, t=commands.t / 1000.0)
            elif args.time_unit is None:
                check_time_unit(commands, args.commands, duration=args.duration)
            result = replay(
                vehicle,
                args.dynamics,
                initial,
                commands,
                duration=args.duration,
                dtype=getattr(torch, args.dtype),
                ee=args.ee,
                source=args.commands,
            )
            text = format_states(result, float32=args.dtype == "float32")
            if args.out == "-":
                sys.stdout.write(text)
            else:
                with open(args.out, "w") as f:
                    f.write(text)
                print(
                    f"{PROG}: {len(result.t)} states, t = {result.t[0]:g} .. {result.t[-1]:g} s "
                    f"({vehicle.name}, {args.dynamics}) -> {args.out}"
                )
        except (ReplayError, ValueError) as err:
            return _fail(str(err))
        except OSError as err:
            if err.filename is None:
                return _fail(str(err))
            return _fail(f"cannot access '{err.filename}': {err.strerror}")
    except KeyboardInterrupt:
        return 130
    return 0


def _fail(message: str) -> int:
    print(f"{PROG}: error: {' '.join(message.split())}", file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main())
