# SPDX-License-Identifier: Apache-2.0
"""The main job: the firmware against the simulated plant, through a scripted session.

    python -m vsa_host.demo [--out DIR] [--realtime] [--short] [--keep-running] ...   (host_tools/vsa demo)

Starts vsa_sim_plant (a wall at --wall-angle) and vsa_firmware --hal sim over LCM in a private
network namespace, lockstep by default (deterministic), and drives it with actuator commands:
soft, move the equilibrium, hold, meet the wall, stiffen, press in torque mode, soften, return.
Prints a summary (tracking errors, time to each stiffness, torque at the wall soft and stiff,
motor 2 energy while holding), writes PNGs, summary.json and telemetry.csv into --out, and exits
0; 1 when the session fails its own sanity checks, 2 on bad arguments or a process that died.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from . import attach, command, lcm_util, log, metrics, netns, script
from .paths import DEFAULT_CONFIG, ROOT
from .progress import SimProgress
from .session import SIM_CONFIG, CommandResult, Session, SessionError, SessionOptions, config_actuator
from .telemetry import Columns, fault_names, window

_log = log.get("demo")

DEFAULT_OUT = ROOT / "out" / "demo"
SCRIPT_START_S = 0.05        # the first command's firmware time (the loop has read its first feedback)
STIFFNESS_TOLERANCE = 0.05   # "reached": within 5 % of the stiffness step (vsa_host.metrics)
SETTLED_TAIL = 0.3           # averages over the last 30 % of a phase
REALTIME_FEEDBACK_TIMEOUT_S = 0.1  # measured here: worst wake-up lateness 21-30 ms (PLATFORM.md)
# What --record keeps: the operator link and the plant's state, on the actuator's own channels.
RECORD_BASES = (lcm_util.COMMAND, lcm_util.TELEMETRY, lcm_util.EVENTS, lcm_util.PLANT_STATE)


@dataclass
class Phase:
    """One scripted step: a command, then this long before the next."""

    name: str
    label: str
    mode: str
    fields: dict
    duration_s: float
    holding: bool = False   # the last half is a hold at a fixed stiffness (motor 2 energy)


@dataclass
class DemoParams:
    """The scripted session's numbers (SI)."""

    k_soft_Nm_per_rad: float = 30.0
    k_stiff_Nm_per_rad: float = 250.0
    equilibrium_free_rad: float = 0.35
    wall_angle_rad: float = 0.5
    equilibrium_wall_rad: float = 0.55
    press_torque_Nm: float = 6.0
    time_scale: float = 1.0

    def phases(self) -> list[Phase]:
        s = self.time_scale
        soft, stiff = self.k_soft_Nm_per_rad, self.k_stiff_Nm_per_rad
        free, wall = self.equilibrium_free_rad, self.equilibrium_wall_rad
        pos = lambda eq, k: {"equilibrium_rad": eq, "stiffness_Nm_per_rad": k}  # noqa: E731
        return [
            Phase("soft", "soft", "position", pos(0.0, soft), 1.0 * s),
            Phase("move", "move", "position", pos(free, soft), 1.5 * s),
            Phase("hold_free", "hold", "position", pos(free, soft), 1.5 * s, holding=True),
            Phase("wall_soft", "meet wall", "position", pos(wall, soft), 1.5 * s),
            Phase("wall_stiff", "stiffen", "position", pos(wall, stiff), 2.0 * s, holding=True),
            Phase("press", "press (torque)", "torque",
                  {"stiffness_Nm_per_rad": stiff, "torque_Nm": self.press_torque_Nm}, 1.5 * s),
            Phase("soften", "soften", "torque",
                  {"stiffness_Nm_per_rad": soft, "torque_Nm": self.press_torque_Nm}, 1.5 * s),
            Phase("return", "return", "position", pos(0.0, soft), 2.0 * s),
        ]


@dataclass
class PhaseRun:
    phase: Phase
    result: CommandResult
    t_from_s: float
    t_to_s: float = 0.0


@dataclass
class Summary:
    """What the demo measured; printed, and written as summary.json."""

    clock: str
    duration_s: float
    tracking: dict = field(default_factory=dict)
    time_to_stiffness_s: dict = field(default_factory=dict)
    wall_torque_Nm: dict = field(default_factory=dict)
    motor2_hold: dict = field(default_factory=dict)
    commands: dict = field(default_factory=dict)
    loop: dict = field(default_factory=dict)
    bring_up: dict = field(default_factory=dict)
    failures: list = field(default_factory=list)


def script_steps(params: DemoParams) -> tuple[list[script.Step], float]:
    """The phases as a script keyed to the firmware's cycle, and its end [s of firmware time]."""
    steps, t = [], SCRIPT_START_S
    for phase in params.phases():
        steps.append(script.Step(t, phase.mode, phase.fields, phase.name))
        t += phase.duration_s
    return steps, t


def run_script(session: Session, params: DemoParams, progress: SimProgress | None = None) -> list[PhaseRun]:
    """Follows the scripted phases (session.options.script, from script_steps) as the firmware
    takes them at their cycles; each phase runs from its command's cycle to the next one's."""
    runs: list[PhaseRun] = []
    phases = params.phases()
    for i, phase in enumerate(phases):
        result = session.wait_script(i, progress=progress.phase(phase.label, phase.duration_s) if progress else None)
        run = PhaseRun(phase, result, session.time_of(result))
        if result.refused:
            faults = ", ".join(fault_names(session.latest.faults)) if session.latest is not None else ""
            hint = ""
            if faults and session.options.clock == "realtime":
                hint = (f"; the control loop woke up to {session.latest.lateness_max_s * 1e3:.1f} ms late and "
                        f"overran {session.latest.overruns} times: real time needs a quieter machine or an RT kernel"
                        + (" (--feedback-timeout relaxes the timeout)" if "feedback_timeout" in faults else "")
                        + "; the default lockstep clock is deterministic")
            raise SessionError(f"phase {phase.name}: the firmware refused {phase.mode} {phase.fields}: "
                               f"{result.reason_name}" + (f" (latched faults: {faults}{hint})" if faults else ""))
        run.t_to_s = run.t_from_s + phase.duration_s  # to the next step's cycle: the script's, not this host's
        runs.append(run)
    return runs


def script_columns(session: Session, runs: list[PhaseRun]) -> tuple[Columns, Columns]:
    """Telemetry and plant state to the script's end: what the firmware did after it (the session
    stops on the host's time) is not part of the run."""
    end = runs[-1].t_to_s + 1e-9
    tel, state = window(session.telemetry(), 0.0, end), session.plant_state()
    if len(state.get("t_s", ())):
        state = window(state, 0.0, end)
    return tel, state


def _tail(cols: Columns, run: PhaseRun, fraction: float) -> Columns:
    return window(cols, run.t_to_s - fraction * (run.t_to_s - run.t_from_s), run.t_to_s)


def _time_to_stiffness(tel: Columns, run: PhaseRun) -> float | None:
    """metrics.settle_time of the estimated stiffness, from its value at the command to the
    phase's target, within STIFFNESS_TOLERANCE of that step; from the command."""
    w = window(tel, run.t_from_s, run.t_to_s)
    if not len(w["t_s"]):
        return None
    return metrics.settle_time(w["t_s"] - run.t_from_s, w["k_Nm_per_rad"], start=float(w["k_Nm_per_rad"][0]),
                               target=float(w["stiffness_target_Nm_per_rad"][-1]), tol=STIFFNESS_TOLERANCE)


def _contact_mask(tel: Columns, state: Columns) -> np.ndarray:
    """Telemetry samples at which the plant saw the link touching something (nearest state sample)."""
    if not len(state.get("t_s", ())):
        return np.zeros(len(tel["t_s"]), dtype=bool)
    touching = (np.abs(state["tau_env_Nm"]) > 1e-9) | (np.abs(state["tau_link_stop_Nm"]) > 1e-9)
    idx = np.clip(np.searchsorted(state["t_s"], tel["t_s"]), 0, len(state["t_s"]) - 1)
    return touching[idx]


def summarize(tel: Columns, state: Columns, runs: list[PhaseRun], session: Session, params: DemoParams) -> Summary:
    by = {r.phase.name: r for r in runs}
    s = Summary(clock=session.options.clock, duration_s=float(tel["t_s"][-1]))

    # Tracking: motor 1 against the shaped equilibrium reference (what its loop controls), and the
    # link against it while the link is free (in contact the wall, not the controller, holds it).
    contact = _contact_mask(tel, state)
    for name in ("move", "return"):
        run = by[name]
        inside = (tel["t_s"] >= run.t_from_s) & (tel["t_s"] < run.t_to_s)
        free = inside & ~contact
        err_m1 = (tel["q_m1_rad"] - tel["equilibrium_ref_rad"])[inside]
        err_l = (tel["q_l_rad"] - tel["equilibrium_ref_rad"])[free]
        end = _tail(tel, run, 0.1)
        s.tracking[name] = {
            "motor1_rms_rad": float(np.sqrt(np.mean(err_m1 ** 2))),
            "motor1_max_rad": float(np.max(np.abs(err_m1))),
            "link_free_rms_rad": float(np.sqrt(np.mean(err_l ** 2))) if len(err_l) else None,
            "link_free_max_rad": float(np.max(np.abs(err_l))) if len(err_l) else None,
            "final_link_error_rad": float(np.mean(end["q_l_rad"] - end["equilibrium_target_rad"])),
        }
    if "press" in by:
        w = _tail(tel, by["press"], SETTLED_TAIL)
        s.tracking["press_torque_error_Nm"] = float(np.mean(-w["tau_spring_Nm"]) - params.press_torque_Nm)

    previous_k = None
    for run in runs:
        k = run.phase.fields.get("stiffness_Nm_per_rad")
        if k is not None and k != previous_k:
            w = window(tel, run.t_from_s, run.t_to_s)
            s.time_to_stiffness_s[run.phase.name] = {
                "commanded_Nm_per_rad": float(k),
                "target_Nm_per_rad": float(w["stiffness_target_Nm_per_rad"][-1]) if len(w["t_s"]) else None,
                "time_s": _time_to_stiffness(tel, run),
            }
        previous_k = k

    for name in ("wall_soft", "wall_stiff", "press", "soften"):
        if name not in by:
            continue
        w = _tail(tel, by[name], SETTLED_TAIL)
        ws = _tail(state, by[name], SETTLED_TAIL) if len(state.get("t_s", ())) else None
        s.wall_torque_Nm[name] = {
            "stiffness_Nm_per_rad": float(np.mean(w["k_Nm_per_rad"])),
            "deflection_rad": float(np.mean(w["delta_rad"])),
            "estimate_Nm": float(np.mean(-w["tau_spring_Nm"])),
            "plant_Nm": float(-np.mean(ws["tau_env_Nm"])) if ws is not None and len(ws["t_s"]) else None,
        }

    for run in runs:
        if not run.phase.holding:
            continue
        w = window(tel, 0.5 * (run.t_from_s + run.t_to_s), run.t_to_s)
        dt = float(w["t_s"][-1] - w["t_s"][0])
        s.motor2_hold[run.phase.name] = {
            "duration_s": dt,
            "deflection_rad": float(np.mean(w["delta_rad"])),
            "stiffness_Nm_per_rad": float(np.mean(w["k_Nm_per_rad"])),
            "drawn_J": float(w["motor2_drawn_J"][-1] - w["motor2_drawn_J"][0]),
            "work_J": float(w["motor2_work_J"][-1] - w["motor2_work_J"][0]),
            "mean_electrical_W": float(np.mean(w["motor2_electrical_W"])),
        }

    heartbeats = session.heartbeats + session.script_heartbeats
    s.commands = {
        "sent": len(session.commands) + session.script_heartbeats, "heartbeats": heartbeats,
        "refused": int(tel["commands_refused"][-1]),
        "clamped": {r.phase.name: r.result.reason_name for r in runs if r.result.clamped},
    }
    s.loop = {
        "overruns": int(tel["overruns"][-1]), "lateness_max_ms": float(tel["lateness_max_s"][-1] * 1e3),
        "compute_max_ms": float(tel["compute_max_s"][-1] * 1e3), "read_p99_ms": float(np.percentile(tel["read_s"], 99) * 1e3),
        "telemetry_dropped": int(tel["telemetry_dropped"][-1]), "cycles": int(tel["cycle"][-1]),
    }
    s.bring_up = session.bring_up_summary()
    s.failures = sanity_failures(tel, s, params)
    trips = session.watchdog_trips()
    if trips:
        s.failures.append(f"the command watchdog tripped {len(trips)} times (first at t = {trips[0]:.3f} s): this side "
                          "fell behind the firmware (an overloaded machine), so the script's timing is off")
    return s


def sanity_failures(tel: Columns, s: Summary, params: DemoParams) -> list[str]:
    """The demo's own checks of the physics and the firmware's behaviour."""
    fails: list[str] = []
    faulted = np.nonzero(tel["faults"])[0]
    if len(faulted):
        i = faulted[0]
        fails.append(f"faults latched at t = {tel['t_s'][i]:.3f} s: {', '.join(fault_names(int(tel['faults'][i])))}")
    if s.commands["refused"]:
        fails.append(f"{s.commands['refused']} commands refused")
    for name, t in s.time_to_stiffness_s.items():
        if t["time_s"] is None:
            fails.append(f"{name}: stiffness {t['target_Nm_per_rad']:.1f} N·m/rad not reached within "
                         f"{STIFFNESS_TOLERANCE:.0%} of the step")
    soft, stiff = s.wall_torque_Nm.get("wall_soft"), s.wall_torque_Nm.get("wall_stiff")
    if soft and stiff and not abs(stiff["estimate_Nm"]) > abs(soft["estimate_Nm"]) > 0.1:
        fails.append(f"torque at the wall: stiff {stiff['estimate_Nm']:.2f} N·m should exceed soft "
                     f"{soft['estimate_Nm']:.2f} N·m (> 0.1)")
    if soft and stiff and soft["plant_Nm"] is not None and not stiff["plant_Nm"] > soft["plant_Nm"] > 0.1:
        fails.append(f"plant's wall torque: stiff {stiff['plant_Nm']:.2f} N·m should exceed soft "
                     f"{soft['plant_Nm']:.2f} N·m (> 0.1)")
    if "press_torque_error_Nm" in s.tracking and abs(s.tracking["press_torque_error_Nm"]) > 0.1 * params.press_torque_Nm:
        fails.append(f"press: torque off by {s.tracking['press_torque_error_Nm']:+.2f} N·m "
                     f"(more than 10 % of {params.press_torque_Nm:g})")
    for name in ("move", "return"):
        err = s.tracking.get(name, {}).get("final_link_error_rad")
        if err is not None and abs(err) > 0.01:
            fails.append(f"{name}: the link ended {err:+.4f} rad from the equilibrium (> 0.01 rad)")
    return fails


def format_summary(s: Summary) -> str:
    lines = [f"vsa demo: {s.duration_s:.2f} s of firmware time, {s.clock} clock"]
    b = s.bring_up
    if b:
        homed = (f"homed at {b['homed_s']:.2f} s (screw offset {b['screw_offset_m'] * 1e3:.2f} mm, rollers at "
                 f"{b['x_r_m'] * 1e3:.2f} mm)" if b["homed_s"] is not None else "not homed (homing.required 0)")
        lines.append(f"  bring-up: {b['end_s']:.2f} s before t = 0: zeros motor 1 {b['motor1_zero_rad']:+.4f} rad, "
                     f"link {b['link_zero_rad']:+.4f} rad; {homed}")
    lines.append("  tracking of the shaped equilibrium reference:")
    for name in ("move", "return"):
        t = s.tracking.get(name)
        if t:
            link = (f"link (free) rms {t['link_free_rms_rad'] * 1e3:6.2f} max {t['link_free_max_rad'] * 1e3:6.2f}"
                    if t["link_free_rms_rad"] is not None else "link never free")
            lines.append(f"    {name:<8} motor 1 rms {t['motor1_rms_rad'] * 1e3:6.2f} max {t['motor1_max_rad'] * 1e3:6.2f}   "
                         f"{link}   at rest {t['final_link_error_rad'] * 1e3:+.3f}  [mrad]")
    if "press_torque_error_Nm" in s.tracking:
        lines.append(f"    press    torque error {s.tracking['press_torque_error_Nm']:+.3f} N·m (settled)")
    lines.append(f"  time to each stiffness (settled within {STIFFNESS_TOLERANCE:.0%} of the step):")
    for name, t in s.time_to_stiffness_s.items():
        got = f"{t['time_s'] * 1e3:6.0f} ms" if t["time_s"] is not None else "not reached"
        clamp = "" if t["target_Nm_per_rad"] is None or abs(t["target_Nm_per_rad"] - t["commanded_Nm_per_rad"]) < 1e-6 \
            else f" (clamped from {t['commanded_Nm_per_rad']:.0f})"
        lines.append(f"    {name:<10} k = {t['target_Nm_per_rad']:7.1f} N·m/rad{clamp}: {got}")
    lines.append("  torque at the wall (settled; estimate −T, plant's contact torque):")
    for name, w in s.wall_torque_Nm.items():
        plant = f"{w['plant_Nm']:6.2f}" if w["plant_Nm"] is not None else "   n/a"
        lines.append(f"    {name:<10} k {w['stiffness_Nm_per_rad']:7.1f} N·m/rad  δ {np.degrees(w['deflection_rad']):+6.2f}°"
                     f"   −T {w['estimate_Nm']:6.2f} N·m   plant {plant} N·m")
    lines.append("  motor 2 while holding a stiffness (second half of the phase):")
    for name, h in s.motor2_hold.items():
        lines.append(f"    {name:<10} δ {np.degrees(h['deflection_rad']):+6.2f}°  k {h['stiffness_Nm_per_rad']:7.1f}   "
                     f"drawn {h['drawn_J'] * 1e3:8.4f} mJ over {h['duration_s']:.2f} s   "
                     f"work {h['work_J'] * 1e3:+8.4f} mJ   mean {h['mean_electrical_W'] * 1e3:7.3f} mW")
    c, lp = s.commands, s.loop
    clamped = ", ".join(f"{k}: {v}" for k, v in c["clamped"].items()) or "none"
    lines.append(f"  commands: {c['sent']} sent ({c['heartbeats']} heartbeats), {c['refused']} refused, clamped: {clamped}")
    lines.append(f"  loop: {lp['cycles']} cycles, {lp['overruns']} overruns, worst lateness {lp['lateness_max_ms']:.2f} ms, "
                 f"worst compute {lp['compute_max_ms']:.3f} ms, read p99 {lp['read_p99_ms']:.3f} ms")
    if s.failures:
        lines.append("  SANITY CHECKS FAILED:")
        lines += [f"    - {f}" for f in s.failures]
    else:
        lines.append("  sanity checks: all passed")
    return "\n".join(lines)


def write_csv(cols: Columns, path: Path) -> Path:
    names = list(cols)
    data = np.column_stack([cols[n] for n in names])
    np.savetxt(path, data, delimiter=",", header=",".join(names), comments="", fmt="%.9g")
    return path


def add_arguments(ap: argparse.ArgumentParser) -> None:
    """The options of vsa demo (main's parser and vsa_host.cli's subparser)."""
    ap.add_argument("--hal", choices=("sim", "can"), default="sim", help="the firmware's HAL: sim (default: the "
                    "simulated plant over LCM) or can (vsa_host.can_demo: vsa demo --hal can --help)")
    ap.add_argument("--out", type=Path, default=DEFAULT_OUT, help="folder for the PNGs, summary.json, telemetry.csv "
                    "(default: out/demo)")
    ap.add_argument("--realtime", action="store_true", help="pace plant and firmware to the wall clock "
                    "(default: lockstep, deterministic and as fast as the machine allows)")
    ap.add_argument("--short", action="store_true", help="half the phase durations (tests)")
    ap.add_argument("--keep-running", action="store_true", help="after the session leave plant and firmware up "
                    "until Ctrl-C (vsa spy / vsa ctl reach them)")
    ap.add_argument("--record", type=Path, help="also write an LCM log (lcm-logger) of commands, telemetry, events and "
                    "the plant's state to this file (vsa log2csv, vsa plot, python -m vsa_host.replay read it)")
    ap.add_argument("--record-all", action="store_true", help="--record also the plant-firmware link (1 kHz each "
                    "way; a lockstep run on a busy machine can outpace the logger)")
    ap.add_argument("--config", type=Path, default=DEFAULT_CONFIG, help="actuator config")
    ap.add_argument("--sim-config", type=Path, default=SIM_CONFIG, help="plant simulator config")
    ap.add_argument("--wall-angle", type=float, default=DemoParams.wall_angle_rad, help="the wall [rad] (default 0.5)")
    ap.add_argument("--telemetry-rate-hz", type=float, default=200.0, help="telemetry rate (a divisor of the "
                    "control rate; default 200)")
    ap.add_argument("--feedback-timeout", type=float, help="override control.feedback_timeout_s [s] (default: the "
                    f"config's in lockstep; {REALTIME_FEEDBACK_TIMEOUT_S:g} s with --realtime, as a desktop kernel wakes "
                    "the loop up to tens of ms late)")
    ap.add_argument("--no-netns", action="store_true", help="use the current network namespace and LCM's "
                    "default URL (a user's machine); default as root: a private namespace of its own")
    ap.add_argument("--no-plots", action="store_true", help="skip the PNGs")
    ap.add_argument("--key", type=Path, metavar="FILE", help="command key file (vsa keygen): the firmware refuses "
                    "unsigned commands and the script signs its own (default: $VSA_COMMAND_KEY, else unsigned)")


def check_args(args: argparse.Namespace, ap: argparse.ArgumentParser) -> argparse.Namespace:
    """ARGS, or ap.error on values out of range."""
    if args.hal == "can":
        return args  # can_demo's parser checks its own
    if args.feedback_timeout is not None and not 0.0 < args.feedback_timeout <= 1.0:
        ap.error(f"--feedback-timeout {args.feedback_timeout}: must be in (0, 1] s")
    if not 0.2 <= args.wall_angle <= 1.5:
        ap.error(f"--wall-angle {args.wall_angle}: allowed 0.2 .. 1.5 rad (the script moves the link 0.15 rad short "
                 "of the wall and the equilibrium 0.05 rad into it, inside the link range)")
    return args


def use_private_netns(no_netns: bool) -> bool:
    """A private namespace unless told otherwise or not root (then LCM's default URL as usual)."""
    return not no_netns and os.geteuid() == 0


def session_options(args: argparse.Namespace, params: DemoParams, private: bool) -> SessionOptions:
    overrides = {}
    timeout = args.feedback_timeout if args.feedback_timeout is not None else (
        REALTIME_FEEDBACK_TIMEOUT_S if args.realtime else None)
    if timeout is not None:
        overrides["control.feedback_timeout_s"] = timeout
    if args.realtime:
        # Woken late, the loop reads late: a reading may be as old as the feedback may be missing
        # (the plausibility monitor's reading age).
        overrides["control.reading_age_max_s"] = timeout
    steps, end_s = script_steps(params)
    # Keyed to cycles (script), with its heartbeats: the config's own command watchdog holds.
    return SessionOptions(clock="realtime" if args.realtime else "lockstep", config=args.config, script=steps,
                          script_end_s=end_s, lockstep_watchdog_s=None,
                          sim_config=args.sim_config, config_overrides=overrides, wall_angle_rad=params.wall_angle_rad,
                          telemetry_rate_hz=args.telemetry_rate_hz, state_rate_hz=args.telemetry_rate_hz,
                          private_netns=private, log_dir=args.out / "logs", record=args.record,
                          record_channels=".*" if args.record_all else lcm_util.actuator_channels_regex(config_actuator(args.config), RECORD_BASES),
                          **({"command_key": args.key} if args.key is not None else {}))


# --hal can goes to vsa_host.can_demo before the tree is built (vsa_host.cli.demo_on_can), and so in main.
register, _main = command.subcommand(
    "demo", help="the main job: firmware vs simulated plant, scripted (--hal can: on a vcan bus)",
    add_arguments=add_arguments, run=lambda args, ap, argv: run(check_args(args, ap), ap, argv),
    description=__doc__.split("\n\n")[0])


def main(argv: list[str] | None = None) -> int:
    """vsa demo on ARGV (default: sys.argv[1:]); with --hal can, vsa_host.can_demo's main (its own options)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    from .cli import demo_on_can

    if demo_on_can(argv):
        from . import can_demo

        return can_demo.main(argv)
    return _main(argv)


def run(args: argparse.Namespace, ap: argparse.ArgumentParser | None, argv: list[str]) -> int:
    """vsa demo on checked ARGS (ARGV: the raw arguments, for the re-exec into a private namespace)."""
    if args.hal == "can":
        from . import can_demo

        return can_demo.main(argv)
    private = use_private_netns(args.no_netns)
    if private:
        netns.ensure_private(["-m", "vsa_host.demo", *argv])  # re-executes itself inside one, once
    params = DemoParams(wall_angle_rad=args.wall_angle, equilibrium_free_rad=args.wall_angle - 0.15,
                        equilibrium_wall_rad=args.wall_angle + 0.05, time_scale=0.5 if args.short else 1.0)
    args.out.mkdir(parents=True, exist_ok=True)
    options = session_options(args, params, private)
    total = sum(p.duration_s for p in params.phases())
    try:
        session = Session(options)
        if session.overrides:
            _log.info("for this run " + ", ".join(f"{k} = {v:g}" for k, v in session.overrides.items())
                      + (" (lockstep: the firmware's clock outruns this host's heartbeats)" if not args.realtime else ""))
        with session:
            _log.info(f"plant pid {session.pids()['vsa_sim_plant']}, firmware pid "
                      f"{session.pids()['vsa_firmware']}, {options.clock} clock, wall at {params.wall_angle_rad:g} rad"
                      + (", private network namespace" if private else f", LCM {options.lcm_url}")
                      + (f", commands signed ({options.command_key})" if options.command_key else ""))
            with SimProgress(total, "demo") as progress:
                runs = run_script(session, params, progress)
            if not args.keep_running:
                session.stop()  # a lockstep pair left alone would simulate on while the plots are drawn
                if args.record is not None:
                    from . import record

                    record.merge_into(args.record, session.replay_path,  # vsa replay LOG
                                      (lcm_util.channel(lcm_util.COMMAND, session.actuator),))
            tel, state = script_columns(session, runs)
            summary = summarize(tel, state, runs, session, params)
            print(format_summary(summary))
            write_outputs(args, tel, state, runs, summary)
            if args.keep_running:
                announce_keep_running(session, private, options)
                try:
                    session.keep_alive_until_interrupted()
                finally:
                    attach.remove_session_file(os.getpid())
    except (SessionError, ValueError) as e:
        _log.error(e)
        return 2
    except KeyboardInterrupt:
        _log.info("interrupted; plant and firmware stopped")
        return 130
    return 1 if summary.failures else 0


def write_outputs(args, tel: Columns, state: Columns, runs: list[PhaseRun], summary: Summary) -> None:
    from . import plot

    (args.out / "summary.json").write_text(json.dumps(asdict(summary), indent=2) + "\n")
    write_csv(tel, args.out / "telemetry.csv")
    if len(state.get("t_s", ())):
        write_csv(state, args.out / "plant_state.csv")
    if not args.no_plots:
        spans = [plot.Span(r.t_from_s, r.t_to_s, r.phase.label) for r in runs]
        for path in plot.timeseries(tel, state, args.out, spans, title="vsa demo"):
            _log.info(f"wrote {path}")
    _log.info(f"outputs in {args.out}")


def announce_keep_running(session: Session, private: bool, options: SessionOptions) -> None:
    pid = os.getpid()
    if private:
        attach.write_session_file(pid, session.pids(), options.lcm_url)
    where = (f"in the private network namespace of pid {pid} (nsenter --net=/proc/{pid}/ns/net ...)"
             if private else "in this network namespace")
    _log.info(f"plant (pid {session.pids()['vsa_sim_plant']}) and firmware (pid "
              f"{session.pids()['vsa_firmware']}) keep running on LCM {options.lcm_url} {where}.\n"
              f"  From another terminal: host_tools/vsa ctl status | host_tools/vsa ctl watch | host_tools/vsa spy"
              + (f"  (they join it by themselves, or give --netns {pid})" if private else "") +
              "\n  Ctrl-C here stops both."
              + ("\n  (lockstep keeps simulating as fast as the CPU allows; --realtime paces it to the wall clock)"
                 if options.clock == "lockstep" else ""))


if __name__ == "__main__":
    sys.exit(main())
