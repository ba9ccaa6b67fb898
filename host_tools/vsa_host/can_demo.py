# SPDX-License-Identifier: Apache-2.0
"""The firmware on the CAN bus: vsa_firmware --hal can against the plant as three ODrive nodes.

    python -m vsa_host.can_demo [--out DIR] [--short] [--candump] ...    (host_tools/vsa demo --hal can)

Runs the demo's scripted session (vsa_host.demo: soft, move, hold, meet the wall, stiffen, press,
soften, return) with the plant as ODrive nodes on SocketCAN (vsa_can_drives --lockstep: the plant
steps one control period per pair of torque commands, so the run is the same whatever the
machine's timing) and the firmware on the bus (vsa_firmware --hal can). Where the kernel has no
CAN it runs inside a small VM (host_tools/vm/vcan-run); either way in a network namespace of its
own, with its own vcan0 and LCM on the loopback only. Prints the demo's summary plus the bus's
numbers, writes summary.json and telemetry.csv (and the candump capture with --candump) into
--out, and exits 0; 1 when the session fails its sanity checks, 2 on bad arguments or a process
that died.

The CanSession class below is also the vcan closed-loop tier's harness (tests/vcan/closed_loop).
Times are the plant's: telemetry cycles times the control period (the drives step the plant once
per cycle), whatever clock the firmware's loop runs on.
"""
from __future__ import annotations

import argparse
import json
import os
import queue
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from collections import Counter
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np
import yaml

from . import demo, lcm_util, telemetry
from .paths import ROOT, binary
from .session import (FIRMWARE_BINARY, LOCKSTEP_NICENESS, Child, Session, SessionError, SessionOptions, _child_setup,
                      with_overrides)

VCAN_ACTUATOR = ROOT / "tests" / "vcan" / "vcan_actuator.yaml"
VCAN_BUS = ROOT / "tests" / "vcan" / "closed_loop" / "can_bus_closed_loop.yaml"
VCAN_RUN = ROOT / "host_tools" / "vm" / "vcan-run"
DRIVES_BINARY = "sim_plant/can_drives/vsa_can_drives"
DEFAULT_OUT = ROOT / "out" / "demo-can"
# Set in the re-executed program: "vm" inside vcan-run, "netns" inside the private namespace.
STAGE_VAR = "VSA_CAN_DEMO_STAGE"

ARPHRD_CAN = 280  # /sys/class/net/<if>/type of a CAN interface (linux/if_arp.h)
BUS_BITRATE = 1_000_000  # classic CAN of the product (DESIGN.md)
BITS_PER_FRAME = 135  # worst case of an 8-byte standard frame with stuffing (DESIGN.md)
# CAN Simple command ids (odrive_protocol.h) the bus statistics name.
CMD_NAMES = {0x01: "Heartbeat", 0x02: "Estop", 0x03: "Get_Error", 0x07: "Set_Axis_State",
             0x09: "Get_Encoder_Estimates", 0x0B: "Set_Controller_Mode", 0x0E: "Set_Input_Torque",
             0x18: "Clear_Errors", 0x1C: "Get_Torques", 0x00: "Get_Version"}
SET_INPUT_TORQUE, GET_ENCODER_ESTIMATES = 0x0E, 0x09


class CanDemoError(RuntimeError):
    """The CAN run cannot be set up (no vcan, a namespace that could leak LCM); says what to do."""


# ---------------------------------------------------------------------------------- namespace
def _interface_type(name: str) -> int:
    try:
        return int(Path(f"/sys/class/net/{name}/type").read_text())
    except (OSError, ValueError):
        return -1


def in_private_can_netns() -> bool:
    """True when this network namespace has nothing LCM's multicast could leave by: the loopback
    and CAN interfaces only (a vcan-run VM, or a namespace made by private_can_argv)."""
    try:
        names = os.listdir("/sys/class/net")
    except OSError:
        return False
    return "lo" in names and all(n == "lo" or _interface_type(n) == ARPHRD_CAN for n in names)


def private_can_argv(argv: list[str], iface: str = "vcan0") -> list[str]:
    """argv run in a fresh network namespace (unshare -n, as root) with the loopback up, multicast
    routed to it, and a vcan interface `iface` of its own."""
    unshare = shutil.which("unshare")
    if unshare is None:
        raise CanDemoError("unshare (util-linux) is not installed")
    if not re.fullmatch(r"[A-Za-z0-9_.-]{1,15}", iface):
        raise CanDemoError(f"interface name {iface!r}: 1..15 letters, digits, '_', '.', '-'")
    setup = ("set -e; ip link set lo up; ip link set lo multicast on; ip route add 224.0.0.0/4 dev lo; "
             f"ip link add dev {iface} type vcan; ip link set {iface} up; exec \"$@\"")
    return [unshare, "-n", "--", "sh", "-c", setup, "sh", *argv]


def setup_loopback_multicast() -> None:
    """Multicast on lo, for LCM's udpm; refuses outside a private CAN namespace."""
    if not in_private_can_netns():
        raise CanDemoError("refusing to change the network: this namespace has interfaces besides lo and CAN")
    for cmd in (["ip", "link", "set", "lo", "up"], ["ip", "link", "set", "lo", "multicast", "on"],
                ["ip", "route", "add", "224.0.0.0/4", "dev", "lo"]):
        done = subprocess.run(cmd, capture_output=True, text=True)
        if done.returncode != 0 and "File exists" not in done.stderr:
            raise CanDemoError(f"{' '.join(cmd)} failed: {done.stderr.strip()}")


# ---------------------------------------------------------------------------------- the drives
_STATS = re.compile(r"(\w+)=(\S+)")


def parse_drive_stats(line: str) -> dict:
    """vsa_can_drives' "stats steps=.. rx=.. ignored=.. node1=STATE/0xERR[/silent] ..." line as
    {"steps": int, ..., "nodes": {1: {"state": "IDLE", "error": int, "silent": bool}, ...}}."""
    if not line.startswith("stats "):
        raise ValueError(f"not a stats line: {line!r}")
    out: dict = {"nodes": {}}
    for key, value in _STATS.findall(line):
        if key.startswith("node") and key[4:].isdigit():
            parts = value.split("/")
            out["nodes"][int(key[4:])] = {"state": parts[0], "error": int(parts[1], 16) if len(parts) > 1 else 0,
                                          "silent": "silent" in parts[2:]}
        else:
            out[key] = int(value)
    return out


class DrivesChild(Child):
    """vsa_can_drives with its test-control channel (--control-stdin): lines to its stdin, its
    answers ("ready", "ok", "stats", "error") read from its stdout, which also goes to its log."""

    def __init__(self, argv: list[str], log_path: Path, niceness: int = 0):
        self.name = "vsa_can_drives"
        self.argv = argv
        self.log_path = log_path
        self._log = open(log_path, "wb")
        self.proc = subprocess.Popen(argv, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=self._log,
                                     start_new_session=True, preexec_fn=_child_setup(niceness))
        self.pid = self.proc.pid
        self._lines: queue.Queue[str | None] = queue.Queue()
        self._reader = threading.Thread(target=self._read, name="drives-stdout", daemon=True)
        self._reader.start()

    def _read(self) -> None:
        for raw in self.proc.stdout:
            self._log.write(raw)
            self._log.flush()
            self._lines.put(raw.decode(errors="replace").rstrip("\n"))
        self._lines.put(None)

    def expect(self, prefix: str, timeout_s: float) -> str:
        """The next line starting with prefix; SessionError on "error ...", exit or timeout."""
        deadline = time.monotonic() + timeout_s
        while True:
            try:
                line = self._lines.get(timeout=max(0.0, deadline - time.monotonic()))
            except queue.Empty:
                raise SessionError(f"vsa_can_drives did not answer '{prefix} ...' within {timeout_s:g} s") from None
            if line is None:
                self.proc.wait()
                raise SessionError(self.describe_exit())
            if line.startswith(prefix):
                return line
            if line.startswith("error"):
                raise SessionError(f"vsa_can_drives refused a control line: {line}")

    def control(self, line: str, timeout_s: float = 30.0) -> str:
        """Sends one control line (silence/resume/error/fault/repair TARGET ...) and waits for its ok."""
        self.proc.stdin.write((line + "\n").encode())
        self.proc.stdin.flush()
        return self.expect("ok", timeout_s)

    def stats(self, timeout_s: float = 30.0) -> dict:
        self.proc.stdin.write(b"stats\n")
        self.proc.stdin.flush()
        return parse_drive_stats(self.expect("stats", timeout_s))

    def stop(self, timeout_s: float = 5.0) -> int | None:
        code = super().stop(timeout_s)
        self._reader.join(timeout=timeout_s)
        return code


# ---------------------------------------------------------------------------------- the session
def firmware_program(options: "CanSessionOptions") -> Path:
    """The vsa_firmware a session runs: options.firmware_binary, else the build's."""
    return Path(options.firmware_binary) if options.firmware_binary is not None else binary(FIRMWARE_BINARY)


@dataclass
class CanSessionOptions(SessionOptions):
    """A Session whose plant is vsa_can_drives on a SocketCAN interface. `clock` is the firmware's
    loop: "lockstep" (paced by the drives' estimates: deterministic) or "realtime" (its own rate; the
    drives still step the plant once per cycle)."""

    clock: str = "lockstep"
    config: Path = VCAN_ACTUATOR
    iface: str = "vcan0"
    can_config: Path = VCAN_BUS
    telemetry_rate_hz: float = 0.0       # lockstep; 0: the config's control.telemetry_rate_hz
    realtime_telemetry_rate_hz: float = 100.0  # realtime: the loop does not wait for this side, and
                                         # Python in the VM cannot take every cycle of it
    drives_lockstep: bool = True         # the plant steps once per torque pair (else: in real time)
    small_spring: bool = True            # the closed-form spring as the plant's truth: starts in
                                         # a second in the VM, where the elastica table takes long
    candump: Path | None = None          # capture the bus with candump -L into this file
    firmware_binary: Path | None = field(  # another vsa_firmware than the build's (one under review)
        default_factory=lambda: Path(os.environ["VSA_FIRMWARE_BINARY"]) if os.environ.get("VSA_FIRMWARE_BINARY")
        else None)
    start_timeout_s: float = 120.0       # VM: drives, bring-up, first telemetry
    stall_timeout_s: float = 20.0        # VM: freezes, and a silent drive costs read_timeout_s a cycle
    drives_args: list[str] = field(default_factory=list)

    def check(self) -> None:
        # The base class's checks, with "the config's telemetry rate" standing in for 0.
        SessionOptions.check(replace(self, telemetry_rate_hz=self.telemetry_rate_hz or 1.0))
        if not Path(self.can_config).is_file():
            raise ValueError(f"can_config {self.can_config}: no such file")
        if self.telemetry_rate_hz < 0:
            raise ValueError(f"telemetry_rate_hz {self.telemetry_rate_hz}: must be >= 0 (0: the config's)")
        if not self.realtime_telemetry_rate_hz > 0:
            raise ValueError(f"realtime_telemetry_rate_hz {self.realtime_telemetry_rate_hz}: must be > 0")


class CanSession(Session):
    """vsa_can_drives (--lockstep unless options.drives_lockstep is off) and vsa_firmware --hal can on
    one SocketCAN interface, commands and telemetry over LCM, the drives' test-control channel at
    .drives. Needs a private CAN namespace (in_private_can_netns) unless options.private_netns is
    False. Times are the plant's: cycles x the control period (with lockstep drives, exactly)."""

    def __init__(self, options: CanSessionOptions):
        super().__init__(options)
        control = yaml.safe_load(Path(self.config_path).read_text())["control"]
        self.period_s = 1.0 / float(control["rate_hz"])
        self.telemetry_rate_hz = (options.realtime_telemetry_rate_hz if options.clock == "realtime" else
                                  options.telemetry_rate_hz or float(control["telemetry_rate_hz"]))
        self.drives: DrivesChild | None = None
        self.firmware: Child | None = None
        self.candump: Child | None = None
        self.stopped: dict[str, int | None] = {}

    def start(self) -> None:
        o = self.options
        if o.private_netns and not in_private_can_netns():
            raise CanDemoError("the CAN session's LCM must stay in a private namespace holding only lo and CAN "
                               "interfaces (run under host_tools/vm/vcan-run, or vsa_host.can_demo.private_can_argv)")
        import lcm

        self._lc = lcm.LCM(o.lcm_url)
        self._recorder = lcm_util.Recorder(self._lc, [lcm_util.TELEMETRY, lcm_util.EVENTS])
        if o.candump is not None:
            Path(o.candump).parent.mkdir(parents=True, exist_ok=True)
            self.candump = Child("candump", ["candump", "-L", "-r", "4194304", o.iface], Path(o.candump))
            self.children.append(self.candump)
        # In lockstep the pair runs as fast as it can; niced, it leaves this process the CPU it needs
        # to keep up with the telemetry (one vCPU in the VM), as vsa_host.session does.
        niceness = LOCKSTEP_NICENESS if o.clock == "lockstep" else 0
        self.drives = DrivesChild(self.drives_argv(), self.log_dir / "vsa_can_drives.log", niceness)
        self.children.append(self.drives)
        self.drives.expect("ready", o.start_timeout_s)
        self._start("vsa_firmware", self.firmware_argv(), niceness)
        self.firmware = self.children[-1]
        self._last_telemetry_wall = time.monotonic()
        self._wait_wall(lambda: self._telemetry_count > 0, o.start_timeout_s,
                        "the firmware's first telemetry (CAN bring-up, then the loop)", stall_ok=True)

    @property
    def sim_config_path(self) -> Path:
        """The plant simulator's config (a copy with a wall at wall_angle_rad, if set)."""
        o = self.options
        if o.wall_angle_rad is None:
            return Path(o.sim_config)
        path = self.log_dir / "sim_plant.yaml"
        if not path.exists():
            wall = {"environment.kind": 2, "environment.wall.angle_rad": float(o.wall_angle_rad)}
            path.write_text(with_overrides(Path(o.sim_config), wall))
        return path

    def drives_argv(self) -> list[str]:
        o = self.options
        argv = [str(binary(DRIVES_BINARY)), "--iface", o.iface, "--control-stdin",
                "--config", str(self.config_path), "--sim-config", str(self.sim_config_path),
                "--can-config", str(o.can_config)]
        if o.drives_lockstep:
            argv.append("--lockstep")
        if o.small_spring:
            argv.append("--small-spring")
        return argv + list(o.drives_args)

    @property
    def firmware_program(self) -> Path:
        return firmware_program(self.options)

    def firmware_argv(self) -> list[str]:
        o = self.options
        argv = [str(self.firmware_program), "--config", str(self.config_path), "--hal", "can", "--iface", o.iface,
                "--can-config", str(o.can_config), "--lcm-url", o.lcm_url,
                "--telemetry-rate-hz", f"{self.telemetry_rate_hz:g}"]
        if o.clock == "lockstep":
            argv.append("--lockstep")
        return argv + list(o.firmware_args)

    def stop(self) -> dict[str, int | None]:
        codes = super().stop()
        self.stopped.update(codes)
        return codes

    def kill_firmware(self) -> int | None:
        """SIGKILL to the firmware (by its PID): no Stop frames, no goodbye. Returns its status."""
        child = self.firmware
        if child is None or not child.alive():
            raise SessionError("the firmware is not running")
        child.proc.send_signal(signal.SIGKILL)
        child.proc.wait()
        self.children.remove(child)
        self.stopped["vsa_firmware"] = child.proc.returncode
        return child.proc.returncode

    # The plant's clock: one control period per cycle.
    @property
    def now_s(self) -> float:
        latest = self.latest if self._recorder is not None else None
        return latest.cycle * self.period_s if latest is not None else 0.0

    @property
    def elapsed_s(self) -> float:
        msgs = self._recorder_messages(lcm_util.TELEMETRY)
        return (msgs[-1].cycle - msgs[0].cycle) * self.period_s if msgs else 0.0

    def time_of(self, result) -> float:
        """When the firmware took a command, in telemetry()'s t_s."""
        msgs = self._recorder_messages(lcm_util.TELEMETRY)
        return (result.cycle - msgs[0].cycle) * self.period_s if msgs else 0.0

    def telemetry(self) -> telemetry.Columns:
        cols = super().telemetry()
        if len(cols.get("t_s", ())):
            cols["t_s"] = (cols["cycle"] - cols["cycle"][0]) * self.period_s
        return cols

    def _after_messages(self) -> None:
        # Take everything that has arrived first: one message per pump cannot keep up with a
        # cycle-rate telemetry stream in the VM, and command answers would queue behind it.
        while self._lc.handle_timeout(0) > 0:
            pass
        super()._after_messages()

    def plant_state(self) -> telemetry.Columns:
        return {"t_s": np.zeros(0)}  # the drives report only what real drives would

    def wait_cycles(self, until, timeout_s: float, what: str) -> None:
        """Handles messages until until(latest telemetry) holds; bounded in wall time."""
        self._wait_wall(lambda: self.latest is not None and bool(until(self.latest)), timeout_s, what)

    def wait_wall(self, condition, timeout_s: float, what: str) -> None:
        """Handles messages (heartbeats keep going) until condition() holds; bounded in wall time."""
        self._wait_wall(condition, timeout_s, what)


# ---------------------------------------------------------------------------------- analysis
@dataclass
class StepResult:
    settle_s: float | None  # from the command to the last entry into the band (None: never settled)
    overshoot: float        # beyond the target, as a fraction of the step
    final_error_rad: float


def step_response(t_s: np.ndarray, q_rad: np.ndarray, start_rad: float, target_rad: float,
                  band: float = 0.02) -> StepResult:
    """Settling (to within band of the step) and overshoot of q over t (seconds from the command)."""
    step = target_rad - start_rad
    error = (q_rad - target_rad) * np.sign(step)
    outside = np.abs(error) > band * abs(step)
    if not len(t_s) or outside[-1]:
        settle = None
    else:
        idx = np.nonzero(outside)[0]
        settle = float(t_s[idx[-1] + 1]) if len(idx) else float(t_s[0])
    return StepResult(settle, float(max(0.0, error.max())) / abs(step) if len(t_s) else 0.0,
                      float(q_rad[-1] - target_rad) if len(t_s) else float("nan"))


def time_to_reach(t_s: np.ndarray, value: np.ndarray, target: float, tolerance: float = 0.02) -> float | None:
    """First time after which value stays within tolerance (relative) of target; None if it ends outside."""
    off = np.abs(value - target) > tolerance * abs(target)
    if not len(t_s) or off[-1]:
        return None
    idx = np.nonzero(off)[0]
    return float(t_s[idx[-1] + 1]) if len(idx) else float(t_s[0])


@dataclass
class Frame:
    t_s: float
    can_id: int
    data: bytes | None  # None: RTR

    @property
    def node(self) -> int:
        return self.can_id >> 5

    @property
    def cmd(self) -> int:
        return self.can_id & 0x1F


_CANDUMP = re.compile(r"^\((?P<ts>[0-9.]+)\)\s+\S+\s+(?P<id>[0-9A-Fa-f]{3})#(?P<data>R\d*|[0-9A-Fa-f]*)$")


def parse_candump(lines) -> list[Frame]:
    """Standard-id frames of a candump -L capture (other lines are skipped: candump_check judges them)."""
    frames = []
    for line in lines:
        m = _CANDUMP.match(line.strip())
        if m:
            data = None if m["data"].startswith("R") else bytes.fromhex(m["data"])
            frames.append(Frame(float(m["ts"]), int(m["id"], 16), data))
    return frames


@dataclass
class BusNumbers:
    """What one run put on the bus, per control cycle, and what that would load a 1 Mbit/s bus with."""

    cycles: int
    frames: int
    frames_per_cycle: float
    per_cycle: dict                # message name -> frames per cycle
    rate_hz: float                 # the run's control rate
    load_at_rate: float            # bus load at rate_hz, 135 bits a frame, 1 Mbit/s
    load_at_1kHz: float            # the same frames per cycle at 1 kHz
    round_trip_ms: dict            # firmware's last torque of a cycle -> drives' last estimate: p50, p99, max


def bus_numbers(frames: list[Frame], rate_hz: float, motor_nodes=(1, 2), estimate_nodes=(1, 2, 3)) -> BusNumbers:
    """Frames per cycle by message, bus loads, and the cycle round trip seen on the bus: from the
    Set_Input_Torque that completes a cycle's pair to the last Get_Encoder_Estimates that answers it
    (lockstep drives answer every pair with one estimate per node)."""
    torques = [f for f in frames if f.cmd == SET_INPUT_TORQUE and f.node in motor_nodes and f.data is not None]
    cycles = len(torques) // len(motor_nodes)
    names = Counter(CMD_NAMES.get(f.cmd, f"cmd_{f.cmd:#04x}") + ("?" if f.data is None else "") for f in frames)
    per_cycle = {k: v / cycles for k, v in sorted(names.items())} if cycles else {}
    fpc = len(frames) / cycles if cycles else 0.0
    trips = []
    pending_t = None
    seen: set[int] = set()
    got: set[int] = set()
    for f in frames:
        if f.cmd == SET_INPUT_TORQUE and f.node in motor_nodes and f.data is not None:
            seen.add(f.node)
            if seen == set(motor_nodes):
                pending_t, got, seen = f.t_s, set(), set()
        elif f.cmd == GET_ENCODER_ESTIMATES and f.data is not None and pending_t is not None:
            got.add(f.node)
            if got == set(estimate_nodes):
                trips.append(f.t_s - pending_t)
                pending_t = None
    rt = np.array(trips) * 1e3
    round_trip = ({"p50": float(np.percentile(rt, 50)), "p99": float(np.percentile(rt, 99)), "max": float(rt.max()),
                   "n": int(len(rt))} if len(rt) else {})
    def load(hz: float) -> float:
        return fpc * hz * BITS_PER_FRAME / BUS_BITRATE

    return BusNumbers(cycles, len(frames), fpc, per_cycle, rate_hz, load(rate_hz), load(1000.0), round_trip)


def frames_per_cycle(rate_hz: float, torques_rate_hz: float, heartbeat_rate_hz: float,
                     half_rate_streams: int = 0) -> float:
    """Frames a control cycle at rate_hz puts on the bus: a Set_Input_Torque per motor and an
    estimate per node every cycle (five streams; half_rate_streams of them every other cycle),
    Get_Torques of both motors and the three nodes' heartbeats at their rates."""
    return 5.0 - 0.5 * half_rate_streams + (2.0 * torques_rate_hz + 3.0 * heartbeat_rate_hz) / rate_hz


def bus_budget(rate_hz: float = 1000.0, torques_rate_hz: float = 100.0, heartbeat_rate_hz: float = 10.0) -> list:
    """(what, frames per cycle, load) at rate_hz on 1 Mbit/s, 135 bits a frame: the bus as configured,
    and what decimating each stream would buy."""
    cases = [("as configured (2 torques, 3 estimates, Get_Torques, heartbeats)", torques_rate_hz, 0),
             ("Get_Torques off (the core only checks the reported torque is finite)", 0.0, 0),
             ("... and one stream at half rate (e.g. the link's estimates)", 0.0, 1),
             ("... and motor 2's loop at half rate (its torque and its estimate)", 0.0, 2)]
    out = []
    for what, torques, halves in cases:
        fpc = frames_per_cycle(rate_hz, torques, heartbeat_rate_hz, halves)
        out.append((what, fpc, fpc * rate_hz * BITS_PER_FRAME / BUS_BITRATE))
    return out


def format_bus(b: BusNumbers) -> str:
    per = ", ".join(f"{k} {v:.3f}" for k, v in b.per_cycle.items())
    rt = b.round_trip_ms
    lines = [f"  bus: {b.frames} frames in {b.cycles} cycles = {b.frames_per_cycle:.2f} frames/cycle ({per})",
             f"    load at {BITS_PER_FRAME} bits/frame on {BUS_BITRATE / 1e6:g} Mbit/s: {b.load_at_rate:.1%} at "
             f"{b.rate_hz:g} Hz, {b.load_at_1kHz:.1%} at 1 kHz"]
    if rt:
        lines.append(f"    cycle round trip on the bus (last torque -> last estimate): p50 {rt['p50']:.3f} ms, "
                     f"p99 {rt['p99']:.3f} ms, max {rt['max']:.3f} ms over {rt['n']} cycles")
    return "\n".join(lines)


# ---------------------------------------------------------------------------------- the demo
def parse_args(argv: list[str]) -> argparse.Namespace:
    ap = argparse.ArgumentParser(prog="vsa demo --hal can", description=__doc__.split("\n\n")[0])
    ap.add_argument("--hal", choices=("can",), default="can", help="the firmware's HAL: can (this program; "
                    "vsa demo without it runs the simulated plant over LCM)")
    ap.add_argument("--out", type=Path, default=DEFAULT_OUT, help="folder for summary.json, telemetry.csv, logs "
                    "(default: out/demo-can)")
    ap.add_argument("--short", action="store_true", help="half the phase durations")
    ap.add_argument("--config", type=Path, default=VCAN_ACTUATOR, help="actuator config (default: the vcan tier's, "
                    "500 Hz with relaxed timeouts)")
    ap.add_argument("--can-config", type=Path, default=VCAN_BUS, help="CAN bus config of both ends")
    ap.add_argument("--sim-config", type=Path, default=demo.SIM_CONFIG, help="plant simulator config")
    ap.add_argument("--wall-angle", type=float, default=demo.DemoParams.wall_angle_rad, help="the wall [rad] "
                    "(default 0.5)")
    ap.add_argument("--firmware-clock", choices=("lockstep", "realtime"), default="lockstep",
                    help="the firmware's loop: lockstep (default; paced by the drives: deterministic) or realtime "
                    "(its own rate)")
    ap.add_argument("--candump", action="store_true", help="capture the bus (candump -L), check every frame against "
                    "the vendor's DBC and print the bus's numbers")
    ap.add_argument("--timeout", type=int, default=900, help="VM: wall-clock limit in seconds (default 900)")
    ap.add_argument("--here", action="store_true", help="run in this environment (it has vcan0 and a private "
                    "namespace already) instead of through host_tools/vm/vcan-run")
    args = ap.parse_args(argv)
    if not 0.2 <= args.wall_angle <= 1.5:
        ap.error(f"--wall-angle {args.wall_angle}: the script needs it in [0.2, 1.5] rad")
    for name in ("config", "can_config", "sim_config"):
        path = getattr(args, name)
        if not path.is_file():
            ap.error(f"--{name.replace('_', '-')} {path}: no such file")
    if args.timeout <= 0:
        ap.error(f"--timeout {args.timeout}: must be > 0")
    return args


def reexec_argv(argv: list[str]) -> list[str]:
    """This program again, with the venv's interpreter (not a shim: 7 s a start in the VM)."""
    return [sys.executable, "-m", "vsa_host.can_demo", *argv]


def vm_argv(args: argparse.Namespace, argv: list[str]) -> list[str]:
    """The vcan-run command line that runs this program where vcan exists, --out writable."""
    return [str(VCAN_RUN), "--timeout", str(args.timeout), "--mem", "1024", "--share-rw", str(args.out), "--",
            *reexec_argv(argv)]


def run_demo(args: argparse.Namespace) -> int:
    params = demo.DemoParams(wall_angle_rad=args.wall_angle, equilibrium_free_rad=args.wall_angle - 0.15,
                             equilibrium_wall_rad=args.wall_angle + 0.05, time_scale=0.5 if args.short else 1.0)
    setup_loopback_multicast()
    args.out.mkdir(parents=True, exist_ok=True)
    # The capture goes to local storage first: candump keeps up there (a VM's 9p share is slow).
    capture_dir = tempfile.TemporaryDirectory(prefix="vsa-can-demo-")
    capture = Path(capture_dir.name) / "candump.log"
    options = CanSessionOptions(clock=args.firmware_clock, config=args.config, can_config=args.can_config,
                                sim_config=args.sim_config, wall_angle_rad=params.wall_angle_rad,
                                log_dir=args.out / "logs", candump=capture if args.candump else None)
    try:
        session = CanSession(options)
        with session:
            print(f"vsa demo --hal can: drives pid {session.drives.pid}, firmware pid {session.firmware.pid} on "
                  f"{options.iface}, {1 / session.period_s:g} Hz, firmware clock {options.clock}, drives in lockstep, "
                  f"wall at {params.wall_angle_rad:g} rad", file=sys.stderr)
            runs = demo.run_script(session, params)
        # Stopped first: the analysis takes a while in the VM, and the bus's numbers are the script's.
        tel = session.telemetry()
        summary = demo.summarize(tel, session.plant_state(), runs, session, params)
        summary.loop["firmware_exit"] = session.stopped.get("vsa_firmware")
    except (SessionError, CanDemoError, ValueError) as e:
        print(f"vsa demo --hal can: error: {e}", file=sys.stderr)
        return 2
    text = demo.format_summary(summary).replace("vsa demo:", "vsa demo --hal can:", 1)
    out = asdict(summary)
    if args.candump:
        import cantools  # slow to import in the VM: only with --candump

        from . import candump_check

        shutil.copy(capture, args.out / "candump.log")
        lines = capture.read_text().splitlines()
        report = candump_check.check_lines(lines, cantools.database.load_file(str(candump_check.default_dbc_path())),
                                           {1, 2, 3})
        bus = bus_numbers(parse_candump(lines), 1.0 / session.period_s)
        text += "\n" + format_bus(bus)
        text += (f"\n    DBC check: {report.frames} frames, all decode" if report.ok else
                 f"\n    DBC check FAILED: {len(report.failures)} of {report.frames} frames, "
                 f"first: {report.failures[0] if report.failures else 'no frames'}")
        out["bus"] = asdict(bus)
        out["dbc"] = {"frames": report.frames, "ok": report.ok, "failures": len(report.failures)}
        if not report.ok:
            summary.failures.append("the candump capture does not decode entirely with the DBC")
    print(text)
    (args.out / "summary.json").write_text(json.dumps(out, indent=2) + "\n")
    demo.write_csv(tel, args.out / "telemetry.csv")
    print(f"vsa demo --hal can: outputs in {args.out}", file=sys.stderr)
    return 1 if summary.failures else 0


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    args = parse_args(argv)
    stage = os.environ.get(STAGE_VAR, "")
    try:
        if not args.here and stage == "":
            # vcan-run picks: the host if its kernel has vcan, else a VM that sees this tree.
            args.out.mkdir(parents=True, exist_ok=True)
            env = dict(os.environ, **{STAGE_VAR: "vm", "PYTHONDONTWRITEBYTECODE": "1"})
            return subprocess.run(vm_argv(args, argv), env=env).returncode
        if not in_private_can_netns():
            if stage == "netns":
                raise CanDemoError("unshare -n ran but the namespace still has other interfaces")
            cmd = private_can_argv(reexec_argv(argv))
            os.execve(cmd[0], cmd, dict(os.environ, **{STAGE_VAR: "netns"}))
        return run_demo(args)
    except CanDemoError as e:
        print(f"vsa demo --hal can: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
