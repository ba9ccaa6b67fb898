# SPDX-License-Identifier: Apache-2.0
"""vsa spring: the spring as the plant has it, against the firmware's nominal table.

    vsa spring error [--config A.yaml] [--sim-config S.yaml] [--table FILE] [--json] [--x-r-points N] [--delta-points N]

error: the firmware's spring table (made from the actuator config's spring section) against the
plant's spring truth (the sim config's spring.truth_*: a real spring is not nominal), sampled over
the envelope: x_r over the travel, delta over +- the table's stress-limited delta_max(x_r). Prints
the max and RMS relative error of T and of k, table / truth - 1, and where the max is (T where
|T| exceeds 0.1 % of the largest torque: at delta = 0 both are 0). The numbers come from
vsa_spring_error (host_tools/table_gen; its report: sim_plant/plant/spring_error), which this runs. --table FILE measures a table
file instead (an identified one from vsa calibrate spring; loaded with the firmware's checks
against --config).
"""
from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

from . import command, log
from .paths import DEFAULT_CONFIG, ROOT, binary

_log = log.get("spring")

SIM_CONFIG = ROOT / "config" / "sim_plant.yaml"
PROGRAM = "host_tools/table_gen/vsa_spring_error"


def add_arguments(ap: argparse.ArgumentParser) -> None:
    """The options of vsa spring (main's parser and vsa_host.cli's subparser)."""
    sub = ap.add_subparsers(dest="spring_command", required=True, metavar="{error}")
    ep = sub.add_parser("error", help="the nominal table's relative error in T and k against the plant's truth")
    ep.add_argument("--config", type=Path, default=DEFAULT_CONFIG, metavar="A.yaml",
                    help="actuator config: the nominal table's spring (default config/default_actuator.yaml)")
    ep.add_argument("--sim-config", type=Path, default=SIM_CONFIG, metavar="S.yaml",
                    help="plant sim config: the truth, spring.truth_* (default config/sim_plant.yaml, the nominal "
                         "truth; config/sim_plant_perturbed.yaml: a drawn one)")
    ep.add_argument("--table", type=Path, default=None, metavar="FILE",
                    help="a spring table file to measure instead of the nominal table (e.g. the identified table "
                         "of vsa calibrate spring), loaded as the firmware loads it against --config")
    ep.add_argument("--json", action="store_true", help="one JSON object instead of the text")
    ep.add_argument("--x-r-points", type=int, default=81, metavar="N", help="x_r samples over the travel")
    ep.add_argument("--delta-points", type=int, default=201, metavar="N",
                    help="delta samples over +- delta_max at each x_r")


def run(args: argparse.Namespace, ap: argparse.ArgumentParser, argv: list[str]) -> int:
    """vsa spring error on parsed ARGS: the program's output as it is, its refusals as errors (exit 2)."""
    paths = [("--config", args.config), ("--sim-config", args.sim_config)]
    if args.table is not None:
        paths.append(("--table", args.table))
    for option, path in paths:
        if not path.is_file():
            _log.error(f"{option} {path}: no such file")
            return 2
    for option, n in (("--x-r-points", args.x_r_points), ("--delta-points", args.delta_points)):
        if n < 2:
            _log.error(f"{option} {n}: must be at least 2")
            return 2
    try:
        program = binary(PROGRAM)
    except FileNotFoundError as e:
        _log.error(e)
        return 2
    cmd = [str(program), "--config", str(args.config), "--sim-config", str(args.sim_config),
           "--x-r-points", str(args.x_r_points), "--delta-points", str(args.delta_points)]
    if args.table is not None:
        cmd += ["--table", str(args.table)]
    if args.json:
        cmd.append("--json")
    done = subprocess.run(cmd, capture_output=True, text=True)
    sys.stdout.write(done.stdout)
    message = done.stderr.strip().removeprefix("vsa_spring_error: error: ")
    if message:
        _log.error(message)
    return done.returncode


register, main = command.subcommand("spring", help="the plant's spring truth against the firmware's nominal table",
                                    add_arguments=add_arguments, run=run,
                                    description="the plant's spring truth against the firmware's nominal table "
                                                "(vsa spring error)")

if __name__ == "__main__":
    sys.exit(main())
