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
"""
from __future__ import annotations

import argparse
import json
import math
import signal
import sys
import time
from pathlib import Path

from . import attach, lcm_util, signing, telemetry
from .limits import Limits, load
from .paths import DEFAULT_CONFIG
from .session import SequenceCounter

ANSWER_TIMEOUT_S = 3.0
IDENTITY_TIMEOUT_S = 2.0  # the firmware answers a request within ~0.1 s, and sends one every second anyway


class CtlError(RuntimeError):
    """No telemetry or no answer; the message says where it listened."""


class Link:
    """LCM to a running firmware: the latest telemetry, commands with their answers."""

    def __init__(self, url: str, private: bool, key: bytes | None = None, actuator: str = ""):
        from .session import open_lcm

        self.url = url
        self.key = key  # signs every command (vsa_host.signing); None: unsigned
        self.actuator = actuator
        self.channels = {base: lcm_util.channel(base, actuator) for base in lcm_util.CHANNELS}
        self.lc = open_lcm(url, private)
        self.latest = None
        self.identity = None
        self.answers: dict[int, object] = {}
        types = lcm_util.types()
        self._tel = types.telemetry_t
        self._event = types.event_t
        self._identity = types.identity_t
        sub = self.lc.subscribe(self.channels[lcm_util.TELEMETRY], self._on_telemetry)
        sub.set_queue_capacity(4)  # only the newest matters here
        self.lc.subscribe(self.channels[lcm_util.EVENTS], self._on_event)
        self.lc.subscribe(self.channels[lcm_util.IDENTITY], self._on_identity)
        self.sequence = SequenceCounter()

    def _where(self) -> str:
        return f"on {self.url}" + (f" (actuator {self.actuator})" if self.actuator else " (unnamed actuator)")

    def _on_telemetry(self, channel, data):
        self.latest = self._tel.decode(data)

    def _on_identity(self, channel, data):
        self.identity = self._identity.decode(data)

    def request_identity(self, timeout_s: float = IDENTITY_TIMEOUT_S):
        """Asks for the identity and waits (bounded) for the answer."""
        request = lcm_util.types().identity_request_t()
        request.utime = int(time.time() * 1e6)
        self.identity = None
        self.lc.publish(self.channels[lcm_util.IDENTITY_REQUEST], request.encode())
        deadline = time.monotonic() + timeout_s
        while self.identity is None:
            left = deadline - time.monotonic()
            if left <= 0:
                hint = ("" if self.actuator else
                        "; a named actuator answers on NAME/VSA_IDENTITY: give --actuator NAME")
                raise CtlError(f"no identity on {self.channels[lcm_util.IDENTITY]} within {timeout_s:g} s "
                               f"{self._where()} (asked on {self.channels[lcm_util.IDENTITY_REQUEST]}): is "
                               f"vsa_firmware running, with this actuator name?{hint}")
            self.lc.handle_timeout(int(min(left, 0.1) * 1000) + 1)
        return self.identity

    def _on_event(self, channel, data):
        ev = self._event.decode(data)
        # The controller's answer, or the command receiver's refusal (unsigned, bad tag, ...).
        if ev.kind in (self._event.KIND_COMMAND, self._event.KIND_LINK_REFUSAL):
            self.answers[ev.command_sequence] = ev

    def wait_telemetry(self, timeout_s: float = ANSWER_TIMEOUT_S):
        deadline = time.monotonic() + timeout_s
        self.latest = None
        while self.latest is None:
            left = deadline - time.monotonic()
            if left <= 0:
                raise CtlError(f"no telemetry on {self.channels[lcm_util.TELEMETRY]} within {timeout_s:g} s "
                               f"{self._where()}: is vsa_firmware running? (host_tools/vsa demo --keep-running "
                               "starts one; a named actuator needs --actuator NAME)")
            self.lc.handle_timeout(int(min(left, 0.1) * 1000) + 1)
        return self.latest

    def send(self, mode: int, **fields) -> int:
        seq = self.sequence.next()
        self.lc.publish(self.channels[lcm_util.COMMAND], lcm_util.command(seq, mode, key=self.key, **fields).encode())
        return seq

    def answer(self, seq: int, timeout_s: float = ANSWER_TIMEOUT_S):
        deadline = time.monotonic() + timeout_s
        while seq not in self.answers:
            left = deadline - time.monotonic()
            if left <= 0:
                raise CtlError(f"no answer to command {seq} on {self.channels[lcm_util.EVENTS]} within "
                               f"{timeout_s:g} s {self._where()}: is vsa_firmware running?")
            self.lc.handle_timeout(int(min(left, 0.1) * 1000) + 1)
        return self.answers[seq]

    def repeat(self, seq_mode: int, fields: dict, duration_s: float, every_s: float = 0.1) -> int:
        """Re-sends the command every `every_s` of the firmware's time for duration_s of it."""
        start = last = self.wait_telemetry().utime * 1e-6
        count = 0
        try:
            while True:
                now = self.wait_telemetry().utime * 1e-6
                if now - start >= duration_s:
                    return count
                if now - last >= every_s:
                    self.send(seq_mode, **fields)
                    last = now
                    count += 1
        except KeyboardInterrupt:
            return count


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


def current_setpoints(status) -> tuple[float | None, float | None]:
    """(stiffness, equilibrium) to keep: the commanded ones, or where the actuator is while idle."""
    if status is None:
        return None, None
    if status.enabled:
        return status.stiffness_target_Nm_per_rad, status.equilibrium_target_rad
    return status.k_Nm_per_rad, status.q_m1_rad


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
                              f"expired {t.commands_expired}"),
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
        ("config sha256", i.config_hash),
        ("CAN config sha256", i.can_config_hash or "(none)"),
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


def watch(link: Link, refresh_hz: float) -> int:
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
    try:
        with Live(Text(f"waiting for telemetry on {link.url} ..."), console=console,
                  refresh_per_second=refresh_hz) as live:
            while True:
                next_draw = time.monotonic() + period
                while time.monotonic() < next_draw:
                    try:
                        link.lc.handle_timeout(max(1, int((next_draw - time.monotonic()) * 1000)))
                    except OSError:  # interrupted by a signal; Ctrl-C follows as KeyboardInterrupt
                        continue
                if link.latest is not None:
                    last_seen = time.monotonic()
                    live.update(status_table(link.latest, f"vsa ctl watch — {link.url} (Ctrl-C ends)"))
                    link.latest = None
                elif time.monotonic() - last_seen > 2.0:
                    live.update(Text(f"no telemetry for {time.monotonic() - last_seen:.0f} s on {link.url}",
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



def parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="vsa ctl", description="Commands and status of the actuator over LCM.",
                                 epilog="Sequence numbers follow the millisecond clock; exit status 0 accepted, "
                                 "1 refused or no answer, 2 bad arguments.")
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
    m.add_argument("mode", choices=["idle", "hold", "position", "torque", "sweep"])
    s = sub.add_parser("sweep", help="sweep the stiffness min -> max -> min at the held equilibrium")
    s.add_argument("--k-min", type=_finite("--k-min"), required=True, help="[N·m/rad]")
    s.add_argument("--k-max", type=_finite("--k-max"), required=True, help="[N·m/rad]")
    s.add_argument("--period", type=_finite("--period"), required=True, help="one min->max->min cycle [s]")
    sub.add_parser("clear", help="clear latched faults")
    return ap


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    ap = parser()
    args = ap.parse_args(argv)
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
        print(f"vsa ctl: error: {e}", file=sys.stderr)
        return 2
    try:
        url, private = attach.reach("vsa_host.ctl", argv, args, "vsa ctl")
        link = Link(url, private, key, args.actuator)
        if args.what == "watch":
            return watch(link, args.refresh_hz)
        title = url + (f" — actuator {args.actuator}" if args.actuator else "")
        if args.what == "identity":
            i = link.request_identity()
            if args.json:
                print(json.dumps(identity_fields(i), indent=1))
            else:
                from rich.console import Console

                Console().print(status_table(None, f"vsa ctl identity — {title}", i))
            return 0
        if args.what == "status":
            t = link.wait_telemetry()
            try:
                i = link.request_identity()
            except CtlError as e:  # a firmware without identity still has a status
                i = None
                print(f"vsa ctl: warning: {e}", file=sys.stderr)
            if args.json:
                print(json.dumps(dict(telemetry.fields(t), identity=identity_fields(i) if i else None), indent=1))
            else:
                from rich.console import Console

                Console().print(status_table(t, f"vsa ctl status — {title}", i))
            return 0
        status = link.wait_telemetry() if needs_status(args) else None
        try:
            mode, fields = build_command(args, lim, status)
        except ValueError as e:
            print(f"vsa ctl: error: {e}", file=sys.stderr)
            return 2
        mode_value = telemetry.mode_value(mode)
        seq = link.send(mode_value, **fields)
        ev = link.answer(seq)
    except (attach.AttachError, CtlError, lcm_util.LcmUtilError) as e:
        print(f"vsa ctl: error: {e}", file=sys.stderr)
        return 1
    shown = " ".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}" for k, v in fields.items())
    if ev.kind == lcm_util.types().event_t.KIND_LINK_REFUSAL:
        why = telemetry.link_refusal_name(ev.link_refusal)
        hint = {"unsigned": " (the firmware wants signed commands: --key FILE or $" + signing.KEY_ENV + ")",
                "bad_tag": " (signed with another key than the firmware's --command-key)",
                "expired": " (this host's clock and the firmware's differ by more than its --command-window)",
                "replayed": " (a sequence not newer than the last signed one)"}.get(why, "")
        print(f"vsa ctl: command {seq} ({mode} {shown}) refused by the command receiver: {why}{hint}")
        return 1
    reason = telemetry.reason_name(ev.command_reason)
    if telemetry.is_refusal(ev.command_reason):
        faults = ", ".join(telemetry.fault_names(ev.faults))
        hint = ""
        if faults:
            hint = f" (latched faults: {faults}; `vsa ctl clear` clears them)"
        elif reason == "invalid_in_state" and mode in ("torque", "sweep"):
            hint = " (from idle, enable first: `vsa ctl position EQ` or `vsa ctl mode hold`)"
        print(f"vsa ctl: command {seq} ({mode} {shown}) refused: {reason}{hint}")
        return 1
    note = "accepted" if reason == "accepted" else f"accepted, clamped: {reason}"
    print(f"vsa ctl: command {seq} ({mode} {shown}) {note}")
    if args.repeat_s > 0:
        n = link.repeat(mode_value, fields, args.repeat_s)
        print(f"vsa ctl: repeated it {n} times over {args.repeat_s:g} s of firmware time")
    return 0


if __name__ == "__main__":
    sys.exit(main())
