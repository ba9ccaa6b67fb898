# SPDX-License-Identifier: Apache-2.0
"""Replay recorded operator commands into a fresh firmware and plant, keyed to the firmware's
cycle, and compare the telemetry with the recording's: the regression test of recorded runs.

    python -m vsa_host.replay LOG [--out DIR]        a log recorded in lockstep (vsa record, vsa demo --record)
    python -m vsa_host.replay --golden [DIR]         the committed golden session (tests/data/golden/demo_short)
    python -m vsa_host.replay --regenerate-golden    write the golden session anew from `vsa demo --short`

The firmware takes the log's commands itself (vsa_firmware --replay LOG: each at the cycle its
VSA_EVENTS answer names), so the replay repeats the recorded run cycle for cycle and the two
telemetries are compared sample by sample on the same cycles, within TOLERANCES. A golden
session keeps only what the replay needs: the commands and their events (commands.lcmlog), the
compared telemetry fields (telemetry.csv) and the set-up (setup.json).
Exits 0 when every compared field stays within its tolerance, 1 otherwise, 2 on a bad log.
"""
from __future__ import annotations

import argparse
import csv
import json
import os
import shutil
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import command, lcm_util, log, log2csv, netns, telemetry
from .options import config_actuator
from .paths import DEFAULT_CONFIG, ROOT
from .session import SIM_CONFIG, Session, SessionError, SessionOptions

_log = log.get("replay")

GOLDEN = ROOT / "tests" / "data" / "golden" / "demo_short"
# Largest allowed difference on a cycle: field -> absolute (or relative to the value, RELATIVE).
# A replay in lockstep repeats the recorded run: on the build that recorded it the differences are
# 0; these bounds leave room for another compiler's rounding of the same arithmetic, and catch any
# change of behaviour (a control-law change moves these by orders of magnitude more).
TOLERANCES = {
    "q_m1_rad": 1e-6,
    "q_l_rad": 1e-6,
    "delta_rad": 1e-6,
    "x_r_m": 1e-8,
    "k_Nm_per_rad": 1e-6,        # relative to the value
    "tau_spring_Nm": 1e-5,
    "motor1_torque_Nm": 1e-4,
    "motor2_torque_Nm": 1e-6,
}
RELATIVE = {"k_Nm_per_rad"}
GOLDEN_RATE_HZ = 50.0            # the golden telemetry's rate (small enough to commit)


class ReplayError(RuntimeError):
    """The log cannot be replayed; the message says why."""


@dataclass
class Recorded:
    """What a replay is compared with."""

    telemetry: telemetry.Columns  # at least cycle and the TOLERANCES fields
    wall_angle_rad: float | None
    telemetry_rate_hz: float
    commands: int                 # the operator commands the log holds


def load_log(path: Path, actuator: str = "") -> Recorded:
    """A lockstep recording of the actuator called `actuator` ("": unnamed, unprefixed channels): its
    telemetry, the plant's wall (VSA_PLANT_STATE) and its commands."""
    msgs, _, _ = log2csv.read_messages(path)
    ch = {base: lcm_util.channel(base, actuator) for base in
          (lcm_util.COMMAND, lcm_util.EVENTS, lcm_util.TELEMETRY, lcm_util.PLANT_STATE)}
    for needed in (lcm_util.COMMAND, lcm_util.EVENTS, lcm_util.TELEMETRY):
        if not msgs.get(ch[needed]):
            recorded = sorted({lcm_util.split_channel(c)[0] or "(unnamed)" for c in msgs
                               if lcm_util.split_channel(c)[1] == needed})
            hint = (f"; the log has it for {', '.join(recorded)}: give --config with that actuator's name"
                    if recorded else " (record a whole session: vsa record while it runs, or vsa demo --record LOG)")
            raise ReplayError(f"{path}: no {ch[needed]} messages{hint}")
    tel = telemetry.columns(list(msgs[ch[lcm_util.TELEMETRY]]))
    if np.max(tel["lateness_max_s"]) > 0:
        raise ReplayError(f"{path}: a real-time recording (the loop woke late); only lockstep runs replay exactly")
    wall = None
    for st in msgs.get(ch[lcm_util.PLANT_STATE], []):
        if st.environment_kind == st.ENV_WALL:
            wall = st.wall_angle_rad
            break
    step = float(np.median(np.diff(tel["cycle"]))) if len(tel["cycle"]) > 1 else 1.0
    rate = 1.0 / (step * float(np.median(tel["period_s"])))
    return Recorded(tel, wall, rate, len(msgs[ch[lcm_util.COMMAND]]))


def load_golden(folder: Path) -> tuple[Path, Recorded]:
    """The golden session in `folder`: its command log and what to compare with."""
    try:
        setup = json.loads((folder / "setup.json").read_text())
        with open(folder / "telemetry.csv", newline="") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        raise ReplayError(f"{folder}: not a golden session ({e.strerror}: {e.filename}); "
                          "write one with --regenerate-golden") from e
    tel = {name: np.array([float(r[name]) for r in rows]) for name in rows[0]} if rows else {}
    if "cycle" not in tel:
        raise ReplayError(f"{folder / 'telemetry.csv'}: no cycle column")
    return folder / "commands.lcmlog", Recorded(tel, setup.get("wall_angle_rad"), float(setup["telemetry_rate_hz"]),
                                                int(setup["commands"]))


def run(log: Path, rec: Recorded, options: SessionOptions) -> telemetry.Columns:
    """Runs a fresh lockstep session replaying `log` to the recording's last cycle."""
    end_cycle = int(rec.telemetry["cycle"][-1])
    with Session(options) as s:
        s.wait_telemetry(lambda t: t.cycle >= end_cycle, 30.0 + end_cycle / 200.0,
                         f"the replay to reach cycle {end_cycle}")
        return s.telemetry()


def compare(rec: Recorded, tel: telemetry.Columns) -> dict:
    """Per field, the largest difference on the cycles both runs sampled."""
    cycles, at_rec, at_tel = np.intersect1d(rec.telemetry["cycle"], tel["cycle"], return_indices=True)
    fields = {}
    for f, tol in TOLERANCES.items():
        diff = np.abs(tel[f][at_tel] - rec.telemetry[f][at_rec])
        if f in RELATIVE:
            diff = diff / np.maximum(np.abs(rec.telemetry[f][at_rec]), 1e-9)
        worst = int(np.argmax(diff)) if len(diff) else 0
        fields[f] = {"max_diff": float(diff[worst]) if len(diff) else 0.0, "tolerance": tol,
                     "at_cycle": int(cycles[worst]) if len(diff) else None, "relative": f in RELATIVE,
                     "ok": bool(len(diff) == 0 or diff[worst] <= tol)}
    return {"fields": fields, "samples_compared": int(len(cycles)), "samples_recorded": int(len(rec.telemetry["cycle"]))}


def plot(rec: Recorded, tel: telemetry.Columns, out: Path) -> Path:
    from .plot import pyplot

    plt = pyplot()
    fig, axes = plt.subplots(3, 1, figsize=(11, 8), sharex=True)
    period = 1.0 / 1000.0 if "period_s" not in tel else float(np.median(tel["period_s"]))
    for ax, f, label in ((axes[0], "q_l_rad", "link q_l [rad]"), (axes[1], "k_Nm_per_rad", "stiffness k [N·m/rad]"),
                         (axes[2], "tau_spring_Nm", "spring torque T [N·m]")):
        ax.plot(rec.telemetry["cycle"] * period, rec.telemetry[f], color="C0", lw=2.2, alpha=0.6, label="recorded")
        ax.plot(tel["cycle"] * period, tel[f], color="C3", lw=1.0, ls="--", label="replayed")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8, loc="upper right")
    axes[-1].set_xlabel("firmware time [s] (cycle x period)")
    fig.suptitle("Replay keyed to the firmware's cycle: recorded vs replayed telemetry", fontsize=11)
    fig.tight_layout()
    path = out / "replay_compare.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _control_rate_hz(config: Path) -> float:
    import yaml

    return float(yaml.safe_load(Path(config).read_text())["control"]["rate_hz"])


def regenerate_golden(folder: Path, private: bool) -> int:
    """`vsa demo --short` (lockstep), kept as a golden session: its script log, the compared
    telemetry at GOLDEN_RATE_HZ, the set-up."""
    from . import demo

    with tempfile.TemporaryDirectory(prefix="vsa-golden-") as tmp:
        out = Path(tmp)
        argv = ["--short", "--no-plots", "--out", str(out)] + ([] if private else ["--no-netns"])
        if demo.main(argv) != 0:
            _log.error("the demo failed; the golden session is unchanged")
            return 1
        with open(out / "telemetry.csv", newline="") as f:
            rows = list(csv.DictReader(f))
        summary = json.loads((out / "summary.json").read_text())
        # The firmware sends telemetry on cycles that are multiples of its decimation: keep those of
        # GOLDEN_RATE_HZ (the replay asks for that rate, and samples the same cycles).
        every = int(round(_control_rate_hz(DEFAULT_CONFIG) / GOLDEN_RATE_HZ))
        rows = [r for r in rows if int(float(r["cycle"])) % every == 0]
        folder.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(out / "logs" / "script.lcmlog", folder / "commands.lcmlog")
        with open(folder / "telemetry.csv", "w", newline="") as f:
            w = csv.writer(f)
            names = ["cycle", *TOLERANCES]
            w.writerow(names)
            for r in rows:
                w.writerow([int(float(r["cycle"]))] + [repr(float(r[n])) for n in TOLERANCES])
        commands = summary["commands"]["sent"]
        (folder / "setup.json").write_text(json.dumps({
            "from": "host_tools/vsa demo --short (lockstep), default actuator and sim configs; the telemetry "
                    "from the end of the bring-up (first_cycle), its commands in the log",
            "wall_angle_rad": demo.DemoParams().wall_angle_rad, "telemetry_rate_hz": GOLDEN_RATE_HZ,
            "commands": commands, "first_cycle": int(rows[0]["cycle"]) if rows else 0,
            "cycles": int(rows[-1]["cycle"]) if rows else 0,
        }, indent=2) + "\n")
    print(f"vsa replay: wrote the golden session to {folder} ({commands} commands, {len(rows)} telemetry samples)")
    return 0


def add_arguments(ap: argparse.ArgumentParser) -> None:
    """The options of vsa replay (main's parser and vsa_host.cli's subparser)."""
    ap.add_argument("log", type=Path, nargs="?", help="an LCM log of a lockstep session (vsa demo --record LOG)")
    ap.add_argument("--golden", type=Path, nargs="?", const=GOLDEN,
                    help=f"replay a golden session (default {GOLDEN.relative_to(ROOT)})")
    ap.add_argument("--regenerate-golden", type=Path, nargs="?", const=GOLDEN, metavar="DIR",
                    help="write the golden session anew from vsa demo --short (see docs/testing.md: when that is right)")
    ap.add_argument("--out", type=Path, help="folder for replay.json and replay_compare.png")
    ap.add_argument("--config", type=Path, default=DEFAULT_CONFIG, help="actuator config of the recording")
    ap.add_argument("--sim-config", type=Path, default=SIM_CONFIG, help="plant simulator config of the recording")
    ap.add_argument("--no-netns", action="store_true", help="use the current network namespace (a user's machine)")


def run_command(args: argparse.Namespace, ap: argparse.ArgumentParser, argv: list[str]) -> int:
    """vsa replay on parsed ARGS (AP: the parser that parsed them, for ap.error; ARGV: the raw arguments)."""
    if sum(x is not None for x in (args.log, args.golden, args.regenerate_golden)) != 1:
        ap.error("give one of LOG, --golden or --regenerate-golden")
    private = not args.no_netns and os.geteuid() == 0
    if private:
        netns.ensure_private(["-m", "vsa_host.replay", *argv])
    if args.regenerate_golden is not None:
        return regenerate_golden(args.regenerate_golden, private)
    try:
        if args.golden is not None:
            log, rec = load_golden(args.golden)
            out = args.out or Path(tempfile.mkdtemp(prefix="vsa-replay-"))
        else:
            log, rec = args.log, load_log(args.log, config_actuator(args.config))
            out = args.out or args.log.with_name(args.log.name + "_replay")
        out.mkdir(parents=True, exist_ok=True)
        options = SessionOptions(config=args.config, sim_config=args.sim_config, wall_angle_rad=rec.wall_angle_rad,
                                 telemetry_rate_hz=rec.telemetry_rate_hz, state_rate_hz=0.0, replay=log,
                                 lockstep_watchdog_s=None, private_netns=private, log_dir=out / "logs")
        tel = run(log, rec, options)
    except (ReplayError, log2csv.LogError, ValueError, SessionError) as e:
        _log.error(e)
        return 2
    result = compare(rec, tel)
    result["commands"] = rec.commands
    result["png"] = str(plot(rec, tel, out))
    (out / "replay.json").write_text(json.dumps(result, indent=2) + "\n")
    ok = all(f["ok"] for f in result["fields"].values()) and result["samples_compared"] == result["samples_recorded"]
    print(f"vsa replay: {rec.commands} commands, {result['samples_compared']} of {result['samples_recorded']} "
          "recorded samples compared on the same cycles")
    for name, f in result["fields"].items():
        print(f"  {name:<17} max diff {f['max_diff']:.3g}{' (relative)' if f['relative'] else ''}   "
              f"tolerance {f['tolerance']:g}   {'ok' if f['ok'] else 'EXCEEDED at cycle %d' % f['at_cycle']}")
    print(f"vsa replay: {'PASS' if ok else 'FAIL'} ({out})")
    return 0 if ok else 1


register, main = command.subcommand("replay", help="replay recorded commands keyed to cycles, compare telemetry",
                                    add_arguments=add_arguments, run=run_command, description=__doc__.split("\n\n")[0])


if __name__ == "__main__":
    sys.exit(main())
