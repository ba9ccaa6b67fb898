# SPDX-License-Identifier: Apache-2.0
"""vsa calibrate: the actuator's calibration, made from the host and kept on the board by the
firmware (its --calibration file, /var/lib/vsa/calibration.yaml in the service; docs/design.md,
Calibration): the encoder zeros of motor 1 and the link (idle, at rest, the link free at its zero
pose), with --home the ball screw's homing too (kept where the screw encoder is absolute). Prints
the kept file's sha256, as identity_t.calibration_hash says it.

    vsa calibrate [--home]
    vsa calibrate spring --out FILE [--approach-rad Q] [--json] ...   the spring, identified
    vsa calibrate spring --sim-config S.yaml --out FILE              ... against the simulated plant

`vsa calibrate spring` identifies the spring with the link against a fixed stop and writes an
identified spring table (vsa_host.spring_cal, docs/calibration-spring.md), shipped with
`vsa flash --spring-table FILE`. With --sim-config it starts the plant (a wall at --wall-angle)
and the firmware itself, in a private network namespace, and runs the same procedure there."""
from __future__ import annotations

import argparse
import contextlib
import sys
from pathlib import Path

from . import command, ctl, log

_log = log.get("calibrate")


def _positive(name: str):
    def parse(text: str) -> float:
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} {text!r}: expected a number") from None
        if not v > 0 or v != v or v == float("inf"):
            raise argparse.ArgumentTypeError(f"{name} {text}: must be a finite number > 0")
        return v
    return parse


def _fractions(text: str) -> tuple:
    try:
        values = tuple(float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"--fractions {text!r}: expected numbers separated by commas") from None
    if list(values) != sorted(set(values)):
        raise argparse.ArgumentTypeError(f"--fractions {text}: increasing, each once")
    return values


def add_spring_arguments(sp: argparse.ArgumentParser) -> None:
    from .spring_cal import SpringCalParams

    d = SpringCalParams()
    ctl._common(sp, argparse.SUPPRESS)
    sp.add_argument("--out", type=Path, default=Path("spring_table_identified.bin"), metavar="FILE",
                    help="the identified table file to write (default spring_table_identified.bin; written only "
                         "when every check passed)")
    sp.add_argument("--json", action="store_true", help="print the points and the fit as one JSON object")
    sp.add_argument("--approach-rad", type=float, default=None, metavar="Q",
                    help="first bring the link to the stop in position mode, equilibrium Q [rad] past it, at the "
                         "softest stiffness (default: the link is against the stop already)")
    sp.add_argument("--direction", type=int, choices=(1, -1), default=d.direction,
                    help="the side the stop holds: 1 the link is pushed toward +q_l (default), -1 toward -q_l")
    sp.add_argument("--both-directions", action="store_true",
                    help="a fixture that holds the link both ways: measure with both signs of torque")
    sp.add_argument("--x-r-points", type=int, default=d.x_r_points, metavar="N",
                    help=f"roller positions across the travel (default {d.x_r_points})")
    sp.add_argument("--fractions", type=_fractions, default=d.fractions, metavar="F,F,...",
                    help="the deflection steps, as fractions of the nominal delta_max(x_r) (default "
                         + ",".join(f"{f:g}" for f in d.fractions) + ")")
    sp.add_argument("--max-link-motion-rad", type=_positive("--max-link-motion-rad"), default=d.max_link_motion_rad,
                    metavar="RAD", help=f"refuse when the link moves more under torque (default {d.max_link_motion_rad:g})")
    sp.add_argument("--max-approach-rad", type=_positive("--max-approach-rad"), default=d.max_approach_rad,
                    metavar="RAD", help=f"refuse when the link travels more to meet the stop (default {d.max_approach_rad:g})")
    sp.add_argument("--max-noise-rad", type=_positive("--max-noise-rad"), default=d.max_noise_rad, metavar="RAD",
                    help=f"refuse when the deflection scatters more at rest, rms (default {d.max_noise_rad:g})")
    sp.add_argument("--max-residual", type=_positive("--max-residual"), default=d.max_residual, metavar="R",
                    help=f"refuse when the fit's RMS relative residual is larger (default {d.max_residual:g})")
    sp.add_argument("--min-points", type=int, default=d.min_points, metavar="N",
                    help=f"refuse with fewer averaged points (default {d.min_points})")
    sp.add_argument("--settle-timeout-s", type=_positive("--settle-timeout-s"), default=d.settle_timeout_s,
                    metavar="S", help=f"firmware time to come to rest at each step (default {d.settle_timeout_s:g})")
    sp.add_argument("--rest-speed", type=_positive("--rest-speed"), default=d.rest_speed_rad_per_s, metavar="RAD_S",
                    help=f"at rest below this speed of motor 1 and the link (default {d.rest_speed_rad_per_s:g})")
    sim = sp.add_argument_group("against the simulated plant (starts it and the firmware itself)")
    sim.add_argument("--sim-config", type=Path, default=None, metavar="S.yaml",
                     help="run the procedure on the plant of this sim config (e.g. config/sim_plant_perturbed.yaml)")
    sim.add_argument("--wall-angle", type=float, default=0.3, metavar="RAD",
                     help="the plant's wall (the stop), with --sim-config (default 0.3; --approach-rad defaults "
                          "to 0.1 past it)")
    sim.add_argument("--no-wall", action="store_true",
                     help="with --sim-config: no wall, the sim config's own environment (a free link in the shipped "
                          "ones): the procedure refuses")
    sim.add_argument("--spring-table", type=Path, default=None, metavar="FILE",
                     help="with --sim-config: the firmware runs this table file")


def add_arguments(ap: argparse.ArgumentParser) -> None:
    ctl._common(ap, None)
    ap.add_argument("--home", action="store_true", help="home the ball screw after the zeros")
    sub = ap.add_subparsers(dest="calibrate_what", metavar="{spring}")
    sp = sub.add_parser("spring", help="identify the spring against a fixed stop: an identified spring table",
                        description="Identify the spring on the actuator (the link against a fixed stop, "
                                    "docs/calibration-spring.md) and write an identified spring table.")
    add_spring_arguments(sp)
    ap.set_defaults(what="calibrate", calibrate_what=None)


def _params(args: argparse.Namespace):
    from .spring_cal import SpringCalParams

    approach = args.approach_rad
    if approach is None and args.sim_config is not None:
        approach = args.wall_angle + 0.1  # past the wall (or, --no-wall, where it would be)
    p = SpringCalParams(x_r_points=args.x_r_points, fractions=args.fractions, direction=args.direction,
                        both_directions=args.both_directions, max_link_motion_rad=args.max_link_motion_rad,
                        max_approach_rad=args.max_approach_rad, max_noise_rad=args.max_noise_rad,
                        max_residual=args.max_residual, min_points=args.min_points,
                        settle_timeout_s=args.settle_timeout_s, rest_speed_rad_per_s=args.rest_speed,
                        approach_rad=approach)
    p.check()
    return p


def _report(r, args) -> None:
    from . import spring_cal

    if args.json:
        print(spring_cal.result_json(r))
        return
    f = r.fit
    print(f"vsa calibrate spring: {len(r.points)} points in {r.measure_s:.1f} s of firmware time; fit c "
          f"{f.stiffness_factor:.5f}, roller offset {f.roller_offset_m * 1e3:+.4f} mm, RMS residual "
          f"{100 * f.rms:.3f} % (max {100 * f.max_residual:.3f} %)")
    print(f"vsa calibrate spring: wrote {r.out} (identified, sha256 {r.sha256}); ship it with "
          f"`vsa flash --config ACTUATOR.yaml --spring-table {r.out}`")


def run_spring(args: argparse.Namespace, ap: argparse.ArgumentParser, argv: list[str]) -> int:
    from . import attach, signing, spring_cal

    try:
        params = _params(args)
        if args.sim_config is not None and not args.sim_config.is_file():
            raise ValueError(f"--sim-config {args.sim_config}: no such file")
        if not Path(args.config).is_file():
            raise ValueError(f"--config {args.config}: no such file")
        key = signing.key_from(args.key)
    except ValueError as e:
        _log.error(e)
        return 2
    say = (lambda m: None) if args.json else (lambda m: print(f"  {m}", flush=True))
    from .actuator import ActuatorTimeout, CommandRefused
    from .supervisor import SessionError

    try:
        with contextlib.ExitStack() as stack:
            r = spring_cal.identify(_spring_actuator(args, argv, key, stack), args.config, args.out, params, say)
    except spring_cal.SpringCalError as e:
        print(f"vsa calibrate spring: refused: {e}")
        return 1
    except (ActuatorTimeout, CommandRefused) as e:  # no firmware there, or it refused a step's command
        _log.error(e)
        return 1
    except (SessionError, ValueError, attach.AttachError, ctl.CtlError) as e:
        _log.error(f"the simulated session: {e}" if args.sim_config is not None else str(e))
        return 1
    _report(r, args)
    return 0


def _spring_actuator(args: argparse.Namespace, argv: list[str], key, stack: contextlib.ExitStack):
    """The actuator the procedure runs on: with --sim-config the plant and the firmware started here
    (in a private network namespace; the stiffness check off, it would judge the very table being
    measured), else the running firmware reached as vsa ctl reaches it."""
    from . import attach

    if args.sim_config is None:
        url, private = attach.reach("vsa_host.calibrate", argv, args, "ctl")
        return stack.enter_context(ctl.open_actuator(url, private, key, args.actuator))
    from . import netns
    from .actuator import Actuator
    from .session import Session, SessionOptions

    netns.ensure_private(["-m", "vsa_host.calibrate", *argv])
    opts = SessionOptions(config=args.config, sim_config=args.sim_config,
                          wall_angle_rad=None if args.no_wall else args.wall_angle,
                          config_overrides={"control.stiffness_check_nominal_table": 0},
                          firmware_args=["--spring-table", str(args.spring_table)] if args.spring_table else [])
    s = stack.enter_context(Session(opts))
    return stack.enter_context(Actuator(url=s.options.lcm_url, key=key, heartbeat_s=0.1))


def run(args: argparse.Namespace, ap: argparse.ArgumentParser, argv: list[str]) -> int:
    if getattr(args, "calibrate_what", None) == "spring":
        if args.home:
            ap.error("--home: not with spring (home first: vsa calibrate --home)")
        return run_spring(args, ap, argv)
    return ctl.run(args, ap, argv)


register, main = command.subcommand("calibrate", help="encoder zeros (and --home the screw), kept on the board; "
                                    "spring: the spring identified",
                                    add_arguments=add_arguments, run=run,
                                    description="The actuator's calibration, kept on the board by the firmware; "
                                                "`vsa calibrate spring`: the spring, identified against a stop.",
                                    epilog="Exit status 0 kept, 1 refused, not kept or no answer, 2 bad arguments.")


if __name__ == "__main__":
    sys.exit(main())
