# SPDX-License-Identifier: Apache-2.0
"""Replay a recorded lockstep run's commands into a fresh firmware and plant; compare telemetry.

    python -m vsa_host.replay LOG [--out DIR]        (e.g. LOG from host_tools/vsa demo --record LOG)

The regression test of recorded runs. The log gives the commands (VSA_COMMAND), the control cycle
at which the firmware took each (VSA_EVENTS), the telemetry to compare with, and the plant's
setup (a wall, from VSA_PLANT_STATE). A fresh lockstep session receives the commands on the
recorded schedule: each stretch between two different commands starts as many cycles after the
previous one as it did in the recording. A host cannot hit a cycle exactly in a run it does not
pace, so each stretch is compared after aligning it on the cycle at which the replay took its
first command: the physics is deterministic, only the start moves.
Exits 0 when every compared field stays within its tolerance, 1 otherwise, 2 on a bad log.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import lcm_util, log2csv, netns, telemetry
from .paths import DEFAULT_CONFIG
from .progress import SimProgress
from .session import SIM_CONFIG, Session, SessionError, SessionOptions

# Largest allowed difference after alignment: field -> (absolute, relative to the field's range).
# Measured on replays of `vsa demo --short` whose sends all landed within a few cycles: the largest
# differences were 1.3 mrad (delta, at the wall's impact), 0.1 N·m, 0.4 % in k.
TOLERANCES = {
    "q_m1_rad": 3e-3,
    "q_l_rad": 3e-3,
    "delta_rad": 3e-3,
    "x_r_m": 3e-4,
    "k_Nm_per_rad": 0.02,       # relative to the value
    "tau_spring_Nm": 0.3,
}
MAX_LEAD_CYCLES = 10            # a send lands a decimation or so late; more is a stall, not a delay
TIME_SLACK_CYCLES = 3           # the tube's half-width in time
EXACT_SLACK_CYCLES = 6          # a telemetry decimation (5) and a cycle of transit
SETTLED_TAIL = 0.3              # the part of a stretch compared after a late send
MIN_WHOLE_FRACTION = 0.5        # fewer stretches compared whole: the host lagged too much to judge
RELATIVE = {"k_Nm_per_rad"}
COMMAND_FIELDS = ("mode", "equilibrium_rad", "stiffness_Nm_per_rad", "torque_Nm", "sweep_k_min_Nm_per_rad",
                  "sweep_k_max_Nm_per_rad", "sweep_period_s", "clear_faults")


class ReplayError(RuntimeError):
    """The log cannot be replayed; the message says why."""


@dataclass
class Recorded:
    """What the log holds for a replay."""

    commands: list            # actuator_command_t in the order the firmware took them
    cycles: list[int]         # the cycle at which it took each
    telemetry: telemetry.Columns
    wall_angle_rad: float | None
    telemetry_rate_hz: float


def _content(cmd) -> tuple:
    return tuple(getattr(cmd, f) for f in COMMAND_FIELDS)


def load(path: Path) -> Recorded:
    msgs, _, _ = log2csv.read_messages(path)
    for needed in (lcm_util.COMMAND, lcm_util.EVENTS, lcm_util.TELEMETRY):
        if not msgs.get(needed):
            raise ReplayError(f"{path}: no {needed} messages (record a whole session: vsa demo --record LOG)")
    tel = telemetry.columns(list(msgs[lcm_util.TELEMETRY]))
    if np.max(tel["lateness_max_s"]) > 0:
        raise ReplayError(f"{path}: a real-time recording (the loop woke late); only lockstep runs replay exactly")
    kind = lcm_util.types().event_t.KIND_COMMAND
    taken = {ev.command_sequence: ev.cycle for ev in msgs[lcm_util.EVENTS]
             if ev.kind == kind and not telemetry.is_refusal(ev.command_reason)}
    pairs = sorted(((taken[c.sequence], i, c) for i, c in enumerate(msgs[lcm_util.COMMAND]) if c.sequence in taken),
                   key=lambda p: (p[0], p[1]))
    if not pairs:
        raise ReplayError(f"{path}: none of its commands was taken by the firmware")
    wall = None
    for st in msgs.get(lcm_util.PLANT_STATE, []):
        if st.environment_kind == st.ENV_WALL:
            wall = st.wall_angle_rad
            break
    step = float(np.median(np.diff(tel["cycle"]))) if len(tel["cycle"]) > 1 else 1.0
    rate = 1.0 / (step * float(np.median(tel["period_s"])))
    return Recorded([p[2] for p in pairs], [int(p[0]) for p in pairs], tel, wall, rate)


def stretch_starts(commands: list) -> list[int]:
    """Indices of the commands that differ from the one before (the rest repeat it)."""
    return [0] + [i for i in range(1, len(commands)) if _content(commands[i]) != _content(commands[i - 1])]


def replay(rec: Recorded, options: SessionOptions) -> tuple[telemetry.Columns, list[int]]:
    """Sends the commands into a fresh session as it reaches their cycles; returns its telemetry
    and the cycle at which it took each command."""
    end_cycle = int(rec.telemetry["cycle"][-1])
    sent: list = []  # (CommandResult, the cycle it was meant to land in)
    with Session(options) as s, SimProgress(end_cycle / 1000.0, "replay") as bar:
        tick = bar.phase("commands", end_cycle / 1000.0)
        # Each stretch starts as many cycles after the previous stretch's start (as the replay took
        # it) as in the recording, so that a late start or a stall shifts the rest instead of
        # changing a stretch's length; repeats within a stretch go out on the same schedule. A send
        # lands a few cycles late (telemetry decimation, transit): learn that delay from the answers
        # and send that much earlier.
        lead, shift = 0, 0
        starts = set(stretch_starts(rec.commands))
        for i, (cmd, cycle) in enumerate(zip(rec.commands, rec.cycles)):
            s.wait(3600.0, until=lambda t, c=cycle + shift - lead: t.cycle >= c)
            fields = {f: getattr(cmd, f) for f in COMMAND_FIELDS if f != "mode"}
            result = s.command(cmd.mode, confirm=i in starts, **fields)
            sent.append((result, cycle + shift))
            if i in starts:
                shift = result.cycle - cycle
            delays = [r.cycle - meant for r, meant in sent[-9:] if r.cycle]
            lead = int(np.clip(np.median(delays), 0, MAX_LEAD_CYCLES)) if len(delays) > 1 else 0
            tick(s.latest.cycle / 1000.0)
        s.wait(3600.0, until=lambda t: t.cycle >= end_cycle + 50)
        tel = s.telemetry()
        s.wait_wall(lambda: all(r.cycle for r, _ in sent), 5.0, "the answers to the replayed commands")
    return tel, [r.cycle for r, _ in sent]


def compare(rec: Recorded, tel: telemetry.Columns, cycles: list[int]) -> dict:
    """Per field, the largest difference over the stretches between different commands, each
    aligned on the cycle at which its first command was taken.

    A stretch starts from the same state in both runs only if the replay took the previous
    stretch's command as punctually as this one's (the offsets agree within EXACT_SLACK_CYCLES):
    then the whole stretch is compared. After a late send (the host lagged) the two runs enter the
    stretch from slightly different states, so only its settled tail (the last SETTLED_TAIL) is."""
    starts = stretch_starts(rec.commands)
    orig = rec.telemetry
    worst = {f: 0.0 for f in TOLERANCES}
    where = {f: None for f in TOLERANCES}
    offsets, compared, exact = [], 0, 0
    for j, first in enumerate(starts):
        c0 = rec.cycles[first]
        c1 = rec.cycles[starts[j + 1]] if j + 1 < len(starts) else int(orig["cycle"][-1]) + 1
        offset = cycles[first] - c0
        if j + 1 < len(starts):  # ... and where the replay's next stretch began, on the original's cycles
            c1 = min(c1, cycles[starts[j + 1]] - offset)
        whole = not offsets or abs(offset - offsets[-1]) <= EXACT_SLACK_CYCLES
        offsets.append(offset)
        exact += whole
        c_from = c0 if whole else c1 - SETTLED_TAIL * (c1 - c0)
        rows = np.nonzero((orig["cycle"] >= c_from) & (orig["cycle"] < c1))[0]
        shifted = orig["cycle"][rows] + offset
        inside = (shifted >= tel["cycle"][0]) & (shifted <= tel["cycle"][-1])
        rows, shifted = rows[inside], shifted[inside]
        compared += len(rows)
        for f in TOLERANCES:
            # The two runs sample different cycles: the replay's value at the aligned cycle, interpolated,
            # and the closest within a few cycles of it (a tube in time as well as in value).
            diff = np.min([np.abs(np.interp(shifted + d, tel["cycle"], tel[f]) - orig[f][rows])
                           for d in range(-TIME_SLACK_CYCLES, TIME_SLACK_CYCLES + 1)], axis=0)
            if f in RELATIVE:
                diff = diff / np.maximum(np.abs(orig[f][rows]), 1e-9)
            if len(diff) and diff.max() > worst[f]:
                worst[f], where[f] = float(diff.max()), float(orig["t_s"][rows[np.argmax(diff)]])
    return {"fields": {f: {"max_diff": worst[f], "tolerance": TOLERANCES[f], "at_t_s": where[f],
                           "relative": f in RELATIVE, "ok": worst[f] <= TOLERANCES[f]} for f in TOLERANCES},
            "samples_compared": compared, "stretches": len(starts), "stretches_whole": exact,
            "offset_cycles": {"min": int(min(offsets)), "max": int(max(offsets))}}


def plot(rec: Recorded, tel: telemetry.Columns, cycles: list[int], out: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(3, 1, figsize=(11, 8), sharex=True)
    t0 = tel["utime"][0] * 1e-6
    replay_t = tel["utime"] * 1e-6 - t0
    for ax, f, label, scale in ((axes[0], "q_l_rad", "link q_l [rad]", 1.0),
                                (axes[1], "k_Nm_per_rad", "stiffness k [N·m/rad]", 1.0),
                                (axes[2], "tau_spring_Nm", "spring torque T [N·m]", 1.0)):
        ax.plot(rec.telemetry["t_s"], rec.telemetry[f] * scale, color="C0", lw=2.2, alpha=0.6, label="recorded")
        ax.plot(replay_t, tel[f] * scale, color="C3", lw=1.0, ls="--", label="replayed (unaligned)")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8, loc="upper right")
    axes[-1].set_xlabel("time t [s] (firmware clock)")
    fig.suptitle("Replay of a recorded lockstep run: recorded vs replayed telemetry", fontsize=11)
    fig.tight_layout()
    path = out / "replay_compare.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    ap = argparse.ArgumentParser(prog="vsa replay", description=__doc__.split("\n\n")[0])
    ap.add_argument("log", type=Path, help="an LCM log of a lockstep session (vsa demo --record LOG)")
    ap.add_argument("--out", type=Path, help="folder for replay.json and replay_compare.png (default: LOG + _replay)")
    ap.add_argument("--config", type=Path, default=DEFAULT_CONFIG, help="actuator config of the recording")
    ap.add_argument("--sim-config", type=Path, default=SIM_CONFIG, help="plant simulator config of the recording")
    ap.add_argument("--no-netns", action="store_true", help="use the current network namespace (a user's machine)")
    args = ap.parse_args(argv)
    private = not args.no_netns and os.geteuid() == 0
    if private:
        netns.ensure_private(["-m", "vsa_host.replay", *argv])
    out = args.out or args.log.with_name(args.log.name + "_replay")
    out.mkdir(parents=True, exist_ok=True)
    try:
        rec = load(args.log)
        options = SessionOptions(config=args.config, sim_config=args.sim_config, wall_angle_rad=rec.wall_angle_rad,
                                 telemetry_rate_hz=rec.telemetry_rate_hz, state_rate_hz=0.0, heartbeat_s=0.0,
                                 private_netns=private, log_dir=out / "logs")
        tel, cycles = replay(rec, options)
    except (ReplayError, log2csv.LogError) as e:
        print(f"vsa replay: {e}", file=sys.stderr)
        return 2
    except SessionError as e:
        print(f"vsa replay: error: {e}", file=sys.stderr)
        return 2
    result = compare(rec, tel, cycles)
    result["commands"] = len(rec.commands)
    result["png"] = str(plot(rec, tel, cycles, out))
    (out / "replay.json").write_text(json.dumps(result, indent=2) + "\n")
    whole_ok = result["stretches_whole"] >= MIN_WHOLE_FRACTION * result["stretches"]
    ok = all(f["ok"] for f in result["fields"].values()) and whole_ok
    tails = result["stretches"] - result["stretches_whole"]
    print(f"vsa replay: {len(rec.commands)} commands, {result['stretches']} stretches compared"
          + (f" ({tails} only by their settled end, after a late send)" if tails else "")
          + f", {result['samples_compared']} samples (alignment {result['offset_cycles']['min']}.."
          f"{result['offset_cycles']['max']} cycles)")
    if not whole_ok:
        print(f"  too few stretches compared whole (needs {MIN_WHOLE_FRACTION:.0%}): this host lagged behind the "
              "replayed firmware (an overloaded machine?)")
    for name, f in result["fields"].items():
        print(f"  {name:<15} max diff {f['max_diff']:.3g}{' (relative)' if f['relative'] else ''}   "
              f"tolerance {f['tolerance']:g}   {'ok' if f['ok'] else 'EXCEEDED at t = %.3f s' % f['at_t_s']}")
    print(f"vsa replay: {'PASS' if ok else 'FAIL'} ({out})")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
