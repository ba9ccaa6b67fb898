# SPDX-License-Identifier: Apache-2.0
"""Command line of the actuator: commands over LCM, one-shot status and a live view.

    host_tools/vsa ctl status [--json]          one telemetry sample and the identity, decoded
    host_tools/vsa ctl identity [--json]        what runs: version, commit, target, hashes, HAL, health
    host_tools/vsa ctl watch                    live terminal view (Ctrl-C ends it)
    host_tools/vsa ctl position EQ_RAD [--stiffness K]
    host_tools/vsa ctl equilibrium EQ_RAD       keeps the stiffness commanded now
    host_tools/vsa ctl stiffness K              keeps the equilibrium commanded now
    host_tools/vsa ctl torque TAU_NM [--stiffness K]
    host_tools/vsa ctl mode idle|hold|position|torque|sweep
    host_tools/vsa ctl sweep --k-min K --k-max K --period S
    host_tools/vsa ctl clear                    clears latched faults (drives stay idle)

Arguments are checked against the actuator config before anything is sent (the allowed range is
in the message). Each command waits for the firmware's answer on VSA_EVENTS and prints it
(accepted, clamped and why, or refused and why). Sequence numbers come from the millisecond clock,
so they increase across separate invocations. --for S repeats the command for S seconds of the
firmware's time (it holds after control.command_watchdog_s of silence). --key FILE (or
$VSA_COMMAND_KEY) signs every command for a firmware run with --command-key; a command its
receiver refuses (unsigned, bad tag, replayed, expired) is reported as such. --actuator NAME talks
to the actuator whose config says `name: NAME` (its channels NAME/VSA_...). Exit status: 0
accepted, 1 refused or no answer, 2 bad arguments (a bad key file among them).

Everything goes through the Python API, vsa_host.Actuator (commands, answers, telemetry, identity);
this module adds the argument checks against the config, the tables and the hints for people.
"""
from __future__ import annotations

import argparse
import json
import math
import signal
import sys
import time
from pathlib import Path

from . import attach, command, lcm_util, log, signing, telemetry
from .actuator import (RECEIVER_REASONS, Actuator, ActuatorError, ActuatorTimeout, CommandRefused,
                       current_setpoints, shown_fields)
from .limits import Limits, load
from .paths import DEFAULT_CONFIG

_log = log.get("ctl")

ANSWER_TIMEOUT_S = 3.0
CALIBRATION_WAIT_S = 5.0  # the firmware writes the file within a telemetry sample of the change
IDENTITY_TIMEOUT_S = 2.0  # the firmware answers a request within ~0.1 s, and sends one every second anyway
REPEAT_S = 0.1  # --for: firmware time between repeats of the command
# What to do about a refusal by the command receiver, for this tool's user.
RECEIVER_HINTS = {
    "unsigned": " (the firmware wants signed commands: --key FILE or $" + signing.KEY_ENV + ")",
    "bad_tag": " (signed with another key than the firmware's --command-key)",
    "expired": " (this host's clock and the firmware's differ by more than its --command-window)",
    "replayed": " (a sequence not newer than the last signed one)",
}


class CtlError(RuntimeError):
    """No telemetry or no answer; the message says where it listened."""


def timeout_hint(e: ActuatorTimeout, actuator: str) -> str:
    """What this tool's user can do about a wait that ran out (appended to its message)."""
    if e.what == "telemetry":
        return " (host_tools/vsa demo --keep-running starts one; a named actuator needs --actuator NAME)"
    if e.what == "identity" and not actuator:
        return "; a named actuator answers on NAME/VSA_IDENTITY: give --actuator NAME"
    return ""


def ctl_error(e: ActuatorTimeout, actuator: str) -> CtlError:
    """The wait's message with this tool's hint."""
    return CtlError(f"{e}{timeout_hint(e, actuator)}")


def open_actuator(url: str, private: bool, key: bytes | None = None, actuator: str = "") -> Actuator:
    """The Actuator this tool talks through (commands signed with `key`, if given)."""
    return Actuator(actuator, key=key, url=url, private_netns=private, heartbeat_s=REPEAT_S,
                    answer_timeout_s=ANSWER_TIMEOUT_S)


def wait_telemetry(a: Actuator):
    """A telemetry sample received from now on (CtlError with the hint otherwise)."""
    try:
        return a.telemetry(fresh=True, timeout_s=ANSWER_TIMEOUT_S)
    except ActuatorTimeout as e:
        raise ctl_error(e, a.actuator) from None


def request_identity(a: Actuator):
    """The identity, asked for (CtlError with the hint otherwise)."""
    try:
        return a.identity(timeout_s=IDENTITY_TIMEOUT_S)
    except ActuatorTimeout as e:
        raise ctl_error(e, a.actuator) from None


def refusal_line(mode: str, shown: str, refused: CommandRefused) -> str:
    """The line this tool prints for a refused command: the firmware's reason and a hint."""
    why, seq = refused.reason, refused.sequence
    if refused.by_receiver:
        hint = RECEIVER_HINTS.get(why) or (f" ({RECEIVER_REASONS[why]})" if why in RECEIVER_REASONS else "")
        return f"vsa ctl: command {seq} ({mode} {shown}) refused by the command receiver: {why}{hint}"
    hint = ""
    if refused.faults:
        hint = f" (latched faults: {', '.join(refused.faults)}; `vsa ctl clear` clears them)"
    elif why == "invalid_in_state" and mode in ("torque", "sweep"):
        hint = " (from idle, enable first: `vsa ctl position EQ` or `vsa ctl mode hold`)"
    elif why == "not_at_rest":
        hint = " (motor 1 or the link is moving: let the link come to rest, drives off, then again)"
    elif why == "invalid_in_state" and mode == "zero":
        hint = " (zero is taken in idle: `vsa ctl mode idle` first, the link free)"
    elif why == "not_homed":
        hint = " (the ball screw is not homed, or homing runs: `vsa ctl home`, then wait for it)"
    return f"vsa ctl: command {seq} ({mode} {shown}) refused: {why}{hint}"


def calibrate(a: Actuator, home: bool) -> int:
    """vsa calibrate: zero (and home), then wait for the identity to carry the kept file's hash."""
    before = request_identity(a).calibration_hash
    for mode in ("zero", "home") if home else ("zero",):
        try:
            if mode == "zero":
                a.zero()
                t = a.telemetry(fresh=True)
            else:
                t = a.home()
        except CommandRefused as refused:
            print(refusal_line(mode, "", refused))
            return 1
    kept = before
    deadline = time.monotonic() + CALIBRATION_WAIT_S
    while time.monotonic() < deadline and kept == before:
        kept = request_identity(a).calibration_hash
        if kept == before:
            time.sleep(0.2)
    line = (f"zeros motor 1 {t.motor1_zero_rad:+.6f}, link {t.link_zero_rad:+.6f} rad"
            + (f"; homed, x_r {t.x_r_m * 1e3:.3f} mm, offset {t.screw_offset_m * 1e3:.3f} mm" if home else ""))
    if not kept:
        _log.error(f"{line}: set, but the firmware keeps no calibration file (it runs without --calibration FILE; "
                   "the service keeps /var/lib/vsa/calibration.yaml): they are lost at its next start")
        return 1
    print(f"vsa calibrate: {line}; kept on the board, sha256 {kept}" + (" (unchanged)" if kept == before else ""))
    return 0


# ---------------------------------------------------------------------- argument checks
def _finite(name: str):
    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be a number, got {text!r}") from None
        if not math.isfinite(value):
            raise argparse.ArgumentTypeError(f"{name} must be finite, got {text!r}")
        return value
    return parse


def build_command(args: argparse.Namespace, lim: Limits, status) -> tuple[str, dict]:
    """The mode and fields the subcommand asks for, checked against the limits (ValueError)."""
    k_now, eq_now = current_setpoints(status)
    what = args.what
    if what == "position":
        lim.check_equilibrium(args.equilibrium)
        k = args.stiffness if args.stiffness is not None else k_now
        lim.check_stiffness(k)
        return "position", {"equilibrium_rad": args.equilibrium, "stiffness_Nm_per_rad": k}
    if what == "equilibrium":
        lim.check_equilibrium(args.equilibrium)
        return "position", {"equilibrium_rad": args.equilibrium, "stiffness_Nm_per_rad": k_now}
    if what == "stiffness":
        lim.check_stiffness(args.stiffness)
        return "position", {"equilibrium_rad": eq_now, "stiffness_Nm_per_rad": args.stiffness}
    if what == "torque":
        k = args.stiffness if args.stiffness is not None else k_now
        lim.check_stiffness(k)
        lim.check_torque(args.torque, k)
        return "torque", {"stiffness_Nm_per_rad": k, "torque_Nm": args.torque}
    if what == "sweep":
        lim.check_stiffness(args.k_min, "--k-min")
        lim.check_stiffness(args.k_max, "--k-max")
        if not args.k_min < args.k_max:
            raise ValueError(f"--k-min {args.k_min:g} must be below --k-max {args.k_max:g}")
        lim.check_sweep_period(args.period)
        return "sweep", {"sweep_k_min_Nm_per_rad": args.k_min, "sweep_k_max_Nm_per_rad": args.k_max,
                         "sweep_period_s": args.period}
    if what == "mode":
        fields = {"equilibrium_rad": eq_now or 0.0, "stiffness_Nm_per_rad": k_now or 0.0}
        if args.mode == "torque":
            fields["torque_Nm"] = status.torque_ref_Nm if status is not None else 0.0
        return args.mode, fields
    if what == "clear":
        return "idle", {"clear_faults": True}
    if what == "home":
        return "home", {}
    if what == "zero":
        # Wrong zeros latch the deflection and link-range faults: the zero clears them with it.
        return "zero", {"clear_faults": True}
    raise ValueError(f"unknown subcommand {what!r}")


def precheck(args: argparse.Namespace, lim: Limits) -> None:
    """Checks every value given on the command line, before the bus is touched (ValueError)."""
    for name in ("stiffness",):
        value = getattr(args, name, None)
        if value is not None:
            lim.check_stiffness(value)
    if getattr(args, "equilibrium", None) is not None:
        lim.check_equilibrium(args.equilibrium)
    if args.what == "torque" and args.stiffness is not None:
        lim.check_torque(args.torque, args.stiffness)
    if args.what == "torque" and args.stiffness is None:
        lim.check_torque(args.torque, lim.k_max_Nm_per_rad)  # the widest it can be; refined with the status
    if args.what in ("sweep", "clear"):
        build_command(args, lim, None)


def needs_status(args: argparse.Namespace) -> bool:
    """Whether the command takes fields from the current state."""
    return (args.what in ("equilibrium", "stiffness", "mode")
            or (args.what in ("position", "torque") and args.stiffness is None))


# ---------------------------------------------------------------------- status
def status_rows(t) -> list[tuple[str, str]]:
    """The telemetry decoded for people: (label, value) rows."""
    deg = math.degrees
    faults = ", ".join(telemetry.fault_names(t.faults)) or "none"
    health = ", ".join(telemetry.health_names(t.health)) or "ok"
    return [
        ("mode", f"{telemetry.mode_name(t.mode)}{'  (watchdog: holding)' if t.watchdog_tripped else ''}"
                 f"{'  drives on' if t.enabled else '  drives off'}"),
        ("faults (latched)", faults),
        ("feedback health", health + (f"  drive errors {list(t.drive_error)}" if any(t.drive_error) else "")),
        ("time / cycle", f"{t.utime * 1e-6:.3f} s   cycle {t.cycle}"),
        ("equilibrium", f"target {t.equilibrium_target_rad:+.4f}  reference {t.equilibrium_ref_rad:+.4f} rad"),
        ("motor 1 / link", f"q_m1 {t.q_m1_rad:+.4f}  q_l {t.q_l_rad:+.4f} rad   "
                           f"speeds {t.dq_m1_rad_per_s:+.3f} / {t.dq_l_rad_per_s:+.3f} rad/s"),
        ("deflection", f"δ {t.delta_rad:+.5f} rad ({deg(t.delta_rad):+.3f}°)   limit ±{t.delta_max_rad:.4f} rad "
                       f"({deg(t.delta_max_rad):.2f}°)"),
        ("roller", f"x_r {t.x_r_m * 1e3:.3f} mm   reference {t.x_r_ref_m * 1e3:.3f} mm"),
        ("ball screw", ("homed" if t.homed else "NOT homed: stiffness refused until `vsa ctl home`")
                       + f"   homing {telemetry.homing_phase_name(t.homing_phase)}   offset "
                         f"{t.screw_offset_m * 1e3:.3f} mm"),
        ("encoder zeros", f"motor 1 {t.motor1_zero_rad:+.5f}  link {t.link_zero_rad:+.5f} rad (`vsa ctl zero`)"),
        ("stiffness", f"commanded {t.stiffness_target_Nm_per_rad:.2f} (shaped {t.stiffness_ref_Nm_per_rad:.2f})   "
                      f"estimated {t.k_Nm_per_rad:.2f} N·m/rad   achievable now {t.k_lo_Nm_per_rad:.1f} .. "
                      f"{t.k_hi_Nm_per_rad:.1f}"),
        ("torques", f"on the link −T {-t.tau_spring_Nm:+.3f}   reference {t.torque_ref_Nm:+.3f} (max "
                    f"{t.torque_max_Nm:.2f})   motor 1 {t.motor1_torque_Nm:+.3f} N·m"),
        ("motor 2", f"torque {t.motor2_torque_Nm * 1e3:+.2f} mN·m   τ_d {t.tau_d_Nm * 1e3:+.2f} mN·m   "
                    f"power {t.motor2_electrical_W * 1e3:+.2f} mW   drawn {t.motor2_drawn_J:.4f} J"),
        ("motor 1 energy", f"power {t.motor1_electrical_W:+.3f} W   drawn {t.motor1_drawn_J:.3f} J"),
        ("commands", f"accepted {t.commands_accepted}  clamped {t.commands_clamped}  refused {t.commands_refused}  "
                     f"last #{t.last_command_sequence}: {telemetry.reason_name(t.last_command_reason)}"),
        ("signed commands", ("required" if t.commands_signed else "off: commands are unauthenticated")
                            + f"   refused: undecodable {t.commands_undecodable}  unsigned {t.commands_unsigned}  "
                              f"bad tag {t.commands_bad_tag}  replayed {t.commands_replayed}  "
                              f"expired {t.commands_expired}  sequence out of range "
                              f"{t.commands_sequence_out_of_range}"),
        ("loop timing", f"period {t.period_s * 1e3:.3f} ms  read {t.read_s * 1e3:.3f}  compute {t.compute_s * 1e3:.3f} "
                        f"(worst {t.compute_max_s * 1e3:.3f})  late {t.lateness_s * 1e3:.3f} (worst "
                        f"{t.lateness_max_s * 1e3:.3f}) ms  overruns {t.overruns}  dropped tel "
                        f"{t.telemetry_dropped} cmd {t.commands_dropped} events {t.events_dropped}"),
    ]


def identity_fields(i) -> dict:
    """The identity message as a plain dict (every field, for --json)."""
    return {name: getattr(i, name) for name in i.__slots__}


def identity_rows(i) -> list[tuple[str, str]]:
    """The identity decoded for people: (label, value) rows."""
    return [
        ("actuator", i.actuator or "(unnamed: unprefixed channels)"),
        ("version", f"{i.version}   commit {i.git_commit}"),
        ("build", f"{i.build_type}   target {i.target}   HAL {i.hal}"),
        ("spring table hash", i.spring_table_hash),
        ("spring table", getattr(i, "spring_table_source", "") or "(not said)"),
        ("config sha256", i.config_hash),
        ("CAN config sha256", i.can_config_hash or "(none)"),
        ("calibration", f"{i.calibration_status}" + (f"   sha256 {i.calibration_hash}" if i.calibration_hash else "")),
        ("uptime", f"{i.uptime_us * 1e-6:.1f} s   {i.cycles} cycles   mode {telemetry.mode_name(i.mode)}"),
        ("loop", f"overruns {i.overruns}   worst lateness {i.lateness_max_ms:.3f} ms"),
        ("health", ("healthy: " if i.healthy else "UNHEALTHY: ") + i.health),
    ]


def status_table(t, title: str, identity=None):
    from rich.table import Table

    table = Table(title=title, show_header=False, expand=False, title_justify="left")
    table.add_column(style="bold cyan", no_wrap=True)
    table.add_column(overflow="fold")  # hashes wrap, never end in an ellipsis
    if t is not None:
        for label, value in status_rows(t):
            style = "bold red" if label == "faults (latched)" and value != "none" else None
            table.add_row(label, value, style=style)
    if identity is not None:
        if t is not None:
            table.add_section()
        for label, value in identity_rows(identity):
            style = "bold red" if label == "health" and not identity.healthy else None
            table.add_row(label, value, style=style)
    return table


def watch(a: Actuator, refresh_hz: float) -> int:
    from rich.console import Console
    from rich.live import Live
    from rich.text import Text

    def interrupt(signum, frame):
        raise KeyboardInterrupt

    signal.signal(signal.SIGTERM, interrupt)
    signal.signal(signal.SIGINT, interrupt)  # also when started with SIGINT ignored (a background job)
    console = Console()
    period = 1.0 / refresh_hz
    last_seen = time.monotonic()
    drawn = 0  # telemetry samples received when the table was last drawn
    try:
        with Live(Text(f"waiting for telemetry on {a.url} ..."), console=console,
                  refresh_per_second=refresh_hz) as live:
            while True:
                next_draw = time.monotonic() + period
                while time.monotonic() < next_draw:
                    try:
                        a.poll(max(0.001, next_draw - time.monotonic()))
                    except OSError:  # interrupted by a signal; Ctrl-C follows as KeyboardInterrupt
                        continue
                if a.telemetry_count != drawn:
                    drawn = a.telemetry_count
                    last_seen = time.monotonic()
                    live.update(status_table(a.latest, f"vsa ctl watch — {a.url} (Ctrl-C ends)"))
                elif time.monotonic() - last_seen > 2.0:
                    live.update(Text(f"no telemetry for {time.monotonic() - last_seen:.0f} s on {a.url}",
                                     style="bold red"))
    except KeyboardInterrupt:
        pass
    return 0


# ---------------------------------------------------------------------- main
def _common(ap: argparse.ArgumentParser, default) -> None:
    """Options taken before or after the subcommand (after it, they default to SUPPRESS)."""
    d = (lambda value: value) if default is None else (lambda value: default)
    ap.add_argument("--config", type=Path, default=d(DEFAULT_CONFIG), help="actuator config (for the allowed ranges)")
    ap.add_argument("--for", dest="repeat_s", type=_finite("--for"), default=d(0.0), metavar="S",
                    help="repeat the command for S seconds of firmware time (past the command watchdog)")
    ap.add_argument("--netns", type=int, metavar="PID", default=d(None),
                    help="join the network namespace of this process (printed by vsa demo --keep-running)")
    ap.add_argument("--no-netns", action="store_true", default=d(False),
                    help="use the current network namespace as it is (a user's machine: LCM's default URL)")
    ap.add_argument("--lcm-url", default=d(None), help=f"LCM URL (default: the session's, else {lcm_util.DEFAULT_URL})")
    ap.add_argument("--key", type=Path, metavar="FILE", default=d(None),
                    help=f"command key file: sign every command (default: ${signing.KEY_ENV}, else unsigned)")
    ap.add_argument("--actuator", type=attach.actuator_name, metavar="NAME", default=d(""),
                    help="the actuator whose config has `name: NAME` (its channels NAME/VSA_...; default: unnamed)")



PARSER_KWARGS = dict(description="Commands and status of the actuator over LCM.",
                     epilog="Sequence numbers follow the millisecond clock; exit status 0 accepted, "
                     "1 refused or no answer, 2 bad arguments.")


def parser() -> argparse.ArgumentParser:
    """vsa ctl's stand-alone parser (main's)."""
    return command.parser("ctl", add_arguments, **PARSER_KWARGS)


def add_arguments(ap: argparse.ArgumentParser) -> None:
    """The options and commands of vsa ctl (main's parser and vsa_host.cli's subparser)."""
    _common(ap, None)
    common = argparse.ArgumentParser(add_help=False)
    _common(common, argparse.SUPPRESS)
    sub = ap.add_subparsers(dest="what", required=True, metavar="COMMAND",
                            parser_class=lambda **kw: argparse.ArgumentParser(parents=[common], **kw))
    sub.add_parser("status", help="one telemetry sample and the identity, decoded").add_argument(
        "--json", action="store_true", help="every field, as JSON")
    sub.add_parser("identity", help="what runs: version, commit, target, hashes, HAL, uptime, health").add_argument(
        "--json", action="store_true", help="every field, as JSON")
    w = sub.add_parser("watch", help="live view")
    w.add_argument("--refresh-hz", type=_finite("--refresh-hz"), default=10.0)
    p = sub.add_parser("position", help="position mode: equilibrium [rad] and stiffness")
    p.add_argument("equilibrium", type=_finite("equilibrium"), help="equilibrium [rad]")
    p.add_argument("--stiffness", type=_finite("--stiffness"), help="[N·m/rad] (default: the commanded one)")
    sub.add_parser("equilibrium", help="move the equilibrium [rad]").add_argument(
        "equilibrium", type=_finite("equilibrium"), help="[rad]")
    sub.add_parser("stiffness", help="set the stiffness [N·m/rad]").add_argument(
        "stiffness", type=_finite("stiffness"), help="[N·m/rad]")
    t = sub.add_parser("torque", help="torque mode: output torque [N·m] through the deflection")
    t.add_argument("torque", type=_finite("torque"), help="torque on the link [N·m]")
    t.add_argument("--stiffness", type=_finite("--stiffness"), help="[N·m/rad] (default: the commanded one)")
    m = sub.add_parser("mode", help="switch mode, keeping the commanded setpoints")
    m.add_argument("mode", choices=["idle", "hold", "position", "torque", "sweep", "home", "zero"])
    s = sub.add_parser("sweep", help="sweep the stiffness min -> max -> min at the held equilibrium")
    s.add_argument("--k-min", type=_finite("--k-min"), required=True, help="[N·m/rad]")
    s.add_argument("--k-max", type=_finite("--k-max"), required=True, help="[N·m/rad]")
    s.add_argument("--period", type=_finite("--period"), required=True, help="one min->max->min cycle [s]")
    sub.add_parser("clear", help="clear latched faults")
    sub.add_parser("home", help="home the ball screw: into its end stop and back (docs/design.md, Homing)")
    sub.add_parser("zero", help="the encoder zeros, in idle at rest with the link free: here the link reads 0 "
                                "and the deflection 0 (clears latched faults with it)")


def run(args: argparse.Namespace, ap: argparse.ArgumentParser, argv: list[str]) -> int:
    """vsa ctl on parsed ARGS (AP: for ap.error; ARGV: the raw arguments, for a re-exec into a namespace)."""
    if args.what == "watch" and not args.refresh_hz > 0:
        ap.error(f"--refresh-hz {args.refresh_hz}: must be > 0")
    if args.repeat_s < 0:
        ap.error(f"--for {args.repeat_s}: must be >= 0 seconds")
    sending = args.what not in ("status", "watch", "identity")
    try:
        lim = load(args.config)
        if sending:
            precheck(args, lim)  # refuse bad arguments before touching the bus
        key = signing.key_from(args.key) if sending else None
    except ValueError as e:
        _log.error(e)
        return 2
    try:
        module = "vsa_host.calibrate" if args.what == "calibrate" else "vsa_host.ctl"
        url, private = attach.reach(module, argv, args, "ctl")
        a = open_actuator(url, private, key, args.actuator)
        if args.what == "watch":
            return watch(a, args.refresh_hz)
        title = url + (f" — actuator {args.actuator}" if args.actuator else "")
        if args.what == "identity":
            i = request_identity(a)
            if args.json:
                print(json.dumps(identity_fields(i), indent=1))
            else:
                from rich.console import Console

                Console().print(status_table(None, f"vsa ctl identity — {title}", i))
            return 0
        if args.what == "status":
            t = wait_telemetry(a)
            try:
                i = request_identity(a)
            except CtlError as e:  # a firmware without identity still has a status
                i = None
                _log.warning(e)
            if args.json:
                print(json.dumps(dict(telemetry.fields(t), identity=identity_fields(i) if i else None), indent=1))
            else:
                from rich.console import Console

                Console().print(status_table(t, f"vsa ctl status — {title}", i))
            return 0
        if args.what == "calibrate":
            return calibrate(a, args.home)
        status = wait_telemetry(a) if needs_status(args) else None
        try:
            mode, fields = build_command(args, lim, status)
        except ValueError as e:
            _log.error(e)
            return 2
        shown = shown_fields(fields)
        if mode == "home":
            try:
                t = a.home()
            except CommandRefused as refused:
                print(refusal_line(mode, shown, refused))
                return 1
            print(f"vsa ctl: homed: x_r {t.x_r_m * 1e3:.3f} mm, offset {t.screw_offset_m * 1e3:.3f} mm, "
                  f"mode {telemetry.mode_name(t.mode)}")
            return 0
        try:
            result = a.command(mode, **fields)
        except CommandRefused as refused:
            print(refusal_line(mode, shown, refused))
            return 1
        note = "accepted" if result.reason_name == "accepted" else f"accepted, clamped: {result.reason_name}"
        print(f"vsa ctl: command {result.sequence} ({mode} {shown}) {note}")
        if args.repeat_s > 0:
            before = a.heartbeats
            try:
                n = a.keep_alive(args.repeat_s)
            except KeyboardInterrupt:
                n = a.heartbeats - before
            print(f"vsa ctl: repeated it {n} times over {args.repeat_s:g} s of firmware time")
    except ActuatorTimeout as e:
        _log.error(f"{e}{timeout_hint(e, args.actuator)}")
        return 1
    except (attach.AttachError, CtlError, ActuatorError, lcm_util.LcmUtilError) as e:
        _log.error(e)
        return 1
    return 0


register, main = command.subcommand("ctl", help="commands and status over LCM: status, watch, position, stiffness, "
                                    "torque, ...", add_arguments=add_arguments, run=run, **PARSER_KWARGS)


if __name__ == "__main__":
    sys.exit(main())
