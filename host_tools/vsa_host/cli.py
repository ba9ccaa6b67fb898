# SPDX-License-Identifier: Apache-2.0
"""vsa: the host tools' subcommands as one argparse tree (host_tools/vsa hands its Python subcommands here).

Each subcommand is registered by its own module (`register(subparsers)`), from the same argument builder as
that module's `main(argv)` (vsa_host.command.subcommand), so `python -m vsa_host.X` and `vsa SUB` take the
same options. Messages go to stderr through vsa_host.log (`vsa SUB: ...`; -v/--verbose and -q/--quiet before
SUB set its level). setup, build, test, model, figures, bench and package stay in host_tools/vsa (bash).
"""

from __future__ import annotations

import argparse
import importlib
import logging
import sys

from . import log

# vsa subcommand -> the vsa_host module that registers it (host_tools/vsa's dispatch, in its order).
SUBCOMMANDS: dict[str, str] = {
    "demo": "demo",
    "spy": "spy",
    "flash": "flash",
    "ctl": "ctl",
    "calibrate": "calibrate",
    "replay": "replay",
    "keygen": "signing",
    "record": "record",
    "log2csv": "log2csv",
    "log2mcap": "log2mcap",
    "foxglove": "foxglove_live",
    "drives": "drives",
    "figures": "figures",
    "bench": "bench",
    "plot": "plot",
    "experiment": "experiments",
    "scenario": "scenario",
    "spring": "spring_error",
    "margins": "margins",
}


def demo_on_can(argv: list[str]) -> bool:
    """`vsa demo --hal can ...` (or --hal=can) runs vsa_host.can_demo, with its own options; else vsa_host.demo."""
    return any(a == "--hal=can" or (prev == "--hal" and a == "can") for prev, a in zip(["", *argv], argv))


# Options of vsa itself, before the subcommand: the log's level (vsa_host.log).
LEVEL_OPTIONS = {"-v": logging.DEBUG, "--verbose": logging.DEBUG, "-q": logging.WARNING, "--quiet": logging.WARNING}


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    """The tree. ONLY: import and register that subcommand's module alone (the others as bare names: a run of
    one subcommand does not import every module; `vsa --help` and errors build the whole tree)."""
    ap = argparse.ArgumentParser(prog="vsa", description="The VSA controller's host tools (host_tools/vsa help: "
                                 "every subcommand, the bash ones too).")
    level = ap.add_mutually_exclusive_group()
    level.add_argument("-v", "--verbose", dest="log_level", action="store_const", const=logging.DEBUG,
                       help="log debug messages too")
    level.add_argument("-q", "--quiet", dest="log_level", action="store_const", const=logging.WARNING,
                       help="log warnings and errors only")
    sub = ap.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, module in SUBCOMMANDS.items():
        if only is None or name == only:
            importlib.import_module(f"vsa_host.{module}").register(sub)
        else:
            sub.add_parser(name, add_help=False)
    return ap


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    ours = 0  # vsa's own options come first
    while ours < len(argv) and argv[ours] in LEVEL_OPTIONS:
        ours += 1
    name = argv[ours] if ours < len(argv) else None
    rest = argv[ours + 1:]
    for option in argv[:ours]:
        log.set_level(LEVEL_OPTIONS[option])
    if name == "demo" and demo_on_can(rest):
        from . import can_demo

        return can_demo.main(rest)
    ap = build_parser(name if name in SUBCOMMANDS else None)
    args = ap.parse_args(argv)
    return args._run(args, rest)


if __name__ == "__main__":
    sys.exit(main())
