# SPDX-License-Identifier: Apache-2.0
"""The plant a session runs the firmware against, one backend each:

LcmPlant   vsa_sim_plant over LCM; the firmware runs --hal sim. The plant's true state comes on
           VSA_PLANT_STATE; times are the firmware's clock (timebase.FirmwareClock).
CanDrives  vsa_can_drives, the plant as three ODrive nodes on a SocketCAN interface; the firmware
           runs --hal can. Only what real drives report; times are cycles x the control period
           (timebase.CycleClock: the drives step the plant once per cycle). Its test-control
           channel (silence, errors, stats) is .drives.

Each says which LCM channels the link collects, how the firmware reaches it (its --hal
arguments), and what telemetry rate the firmware is asked for; it starts its programs with the
session's supervisor.
"""
from __future__ import annotations

import os
import queue
import re
import subprocess
import threading
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
import yaml

from . import lcm_util, record, telemetry
from .lcm_link import PUMP_BATCH
from .paths import DEFAULT_CONFIG, ROOT, binary
from .supervisor import Child, SessionError, Supervisor, child_setup
from .timebase import CycleClock, FirmwareClock

SIM_CONFIG = ROOT / "host_tools" / "config" / "sim_plant.yaml"
PLANT_BINARY = "sim_plant/lcm_server/vsa_sim_plant"
DRIVES_BINARY = "sim_plant/can_drives/vsa_can_drives"
VCAN_ACTUATOR = ROOT / "tests" / "vcan" / "vcan_actuator.yaml"
VCAN_BUS = ROOT / "tests" / "vcan" / "closed_loop" / "can_bus_closed_loop.yaml"
CLOCKS = ("lockstep", "realtime")
ARPHRD_CAN = 280  # /sys/class/net/<if>/type of a CAN interface (linux/if_arp.h)


class CanDemoError(RuntimeError):
    """The CAN run cannot be set up (no vcan, a namespace that could leak LCM); says what to do."""


@dataclass
class SessionOptions:
    """How to run the plant and the firmware (every path relative to the working directory)."""

    clock: str = "lockstep"              # lockstep (deterministic, as fast as it goes) or realtime
    config: Path = DEFAULT_CONFIG        # the actuator config, for both programs
    sim_config: Path = SIM_CONFIG        # the plant simulator's config
    wall_angle_rad: float | None = None  # a wall there (the sim config's wall otherwise)
    external_torque_Nm: float | None = None
    telemetry_rate_hz: float = 200.0     # a divisor of control.rate_hz
    state_rate_hz: float = 200.0         # the plant's true state (0: off)
    lcm_url: str = lcm_util.DEFAULT_URL
    private_netns: bool = True           # refuse udpm outside a private network namespace
    log_dir: Path | None = None          # the programs' output (default: a temporary folder)
    record: Path | None = None           # an LCM log (lcm-logger), if set
    record_channels: str = ".*"          # ... of these channels (a regex)
    heartbeat_s: float = 0.1             # firmware time between repeats of the last command; 0: off
    start_timeout_s: float = 15.0        # wall time for the first telemetry
    stall_timeout_s: float = 5.0         # wall time without telemetry that counts as a stall
    config_overrides: dict = field(default_factory=dict)  # {"control.feedback_timeout_s": 0.1, ...}
    # Lockstep: control.command_watchdog_s for the run. The firmware's clock then runs ~10x faster
    # than this host's, whose heartbeats come in wall time: 0.5 s of it is 50 ms here, less than a
    # busy 2-core machine may keep this process waiting. None: the config's.
    lockstep_watchdog_s: float | None = 5.0
    firmware_binary: Path | None = None  # another vsa_firmware than the build's (None: the build's)
    plant_args: list[str] = field(default_factory=list)
    firmware_args: list[str] = field(default_factory=list)

    def check(self) -> None:
        """ValueError naming the bad option and what is allowed."""
        if self.clock not in CLOCKS:
            raise ValueError(f"clock {self.clock!r}: allowed {', '.join(CLOCKS)}")
        if not self.telemetry_rate_hz > 0:
            raise ValueError(f"telemetry_rate_hz {self.telemetry_rate_hz}: must be > 0")
        if self.state_rate_hz < 0:
            raise ValueError(f"state_rate_hz {self.state_rate_hz}: must be >= 0")
        if self.heartbeat_s < 0:
            raise ValueError(f"heartbeat_s {self.heartbeat_s}: must be >= 0")
        for name in ("config", "sim_config"):
            path = Path(getattr(self, name))
            if not path.is_file():
                raise ValueError(f"{name} {path}: no such file")

    def plant(self) -> "LcmPlant":
        """The plant backend these options describe."""
        return LcmPlant(self)


def open_lcm(url: str, private_netns: bool):
    """lcm.LCM on url; with private_netns, only inside a private network namespace."""
    if private_netns:
        return lcm_util.open_lcm(url)
    import lcm

    return lcm.LCM(url)


# ---------------------------------------------------------------------------------- LCM plant
class LcmPlant:
    """vsa_sim_plant over LCM (a wall at options.wall_angle_rad, an external torque, if set)."""

    name = "vsa_sim_plant"
    channels = [lcm_util.TELEMETRY, lcm_util.EVENTS, lcm_util.PLANT_STATE]
    pump_batch: int | None = PUMP_BATCH
    first_telemetry = f"the first telemetry on {lcm_util.TELEMETRY}"

    def __init__(self, options: SessionOptions):
        self.options = options

    def clock(self, config_path: Path) -> FirmwareClock:
        return FirmwareClock()

    def open_lcm(self):
        return open_lcm(self.options.lcm_url, self.options.private_netns)

    def telemetry_rate_hz(self, config_path: Path) -> float:
        return self.options.telemetry_rate_hz

    def firmware_hal_args(self) -> list[str]:
        return ["--hal", "sim"]

    def argv(self, config_path: Path) -> list[str]:
        o = self.options
        argv = [str(binary(PLANT_BINARY)), "--config", str(config_path), "--sim-config", str(o.sim_config),
                "--clock", o.clock, "--lcm-url", o.lcm_url, "--state-rate-hz", f"{o.state_rate_hz:g}"]
        if o.wall_angle_rad is not None:
            argv += ["--wall-angle", repr(float(o.wall_angle_rad))]
        if o.external_torque_Nm is not None:
            argv += ["--external-torque", repr(float(o.external_torque_Nm))]
        return argv + list(o.plant_args)

    def start(self, supervisor: Supervisor, config_path: Path, log_dir: Path, niceness: int) -> None:
        supervisor.start(self.name, self.argv(config_path), log_dir / f"{self.name}.log", niceness)

    def plant_state(self, link, tel: telemetry.Columns) -> telemetry.Columns:
        """The plant's true state as columns, on the firmware's time axis (t_s, by cycle)."""
        return state_on_firmware_time(telemetry.columns(link.messages(lcm_util.PLANT_STATE)), tel)


def logger_child(supervisor: Supervisor, options: SessionOptions, log_dir: Path) -> None:
    """lcm-logger into options.record (its channels options.record_channels), if set."""
    if options.record is not None:
        Path(options.record).parent.mkdir(parents=True, exist_ok=True)
        supervisor.start("lcm-logger", record.logger_argv(Path(options.record), options.lcm_url,
                                                          options.record_channels), log_dir / "lcm-logger.log")


def state_on_firmware_time(state: telemetry.Columns, tel: telemetry.Columns) -> telemetry.Columns:
    """Plant-state columns with t_s on the telemetry's axis: mapped through the control cycle
    (in lockstep the two clocks agree; in real time they start at different moments)."""
    if not len(state.get("t_s", ())) or not len(tel.get("t_s", ())):
        return state
    out = dict(state)
    out["t_s"] = _interp_extrapolate(state["cycle"], tel["cycle"], tel["t_s"])
    return out


def _interp_extrapolate(x, xp, fp):
    if len(xp) < 2:
        return np.full(len(x), fp[0])
    slope = (fp[-1] - fp[0]) / (xp[-1] - xp[0]) if xp[-1] != xp[0] else 0.0
    y = np.interp(x, xp, fp)
    y = np.where(x < xp[0], fp[0] + (x - xp[0]) * slope, y)
    return np.where(x > xp[-1], fp[-1] + (x - xp[-1]) * slope, y)


def with_overrides(config: Path, overrides: dict) -> str:
    """The YAML text of `config` with dotted keys replaced ("control.feedback_timeout_s": 0.1);
    a ValueError names a key the file does not have."""
    data = yaml.safe_load(config.read_text())
    for dotted, value in overrides.items():
        node = data
        *parents, leaf = dotted.split(".")
        for key in parents:
            node = node.get(key) if isinstance(node, dict) else None
        if not isinstance(node, dict) or leaf not in node:
            raise ValueError(f"config override {dotted}: {config} has no such key")
        node[leaf] = value
    return f"# {config.name} with {', '.join(f'{k} = {v}' for k, v in overrides.items())} (vsa_host.session)\n" + \
        yaml.safe_dump(data, sort_keys=False)


# ---------------------------------------------------------------------------------- CAN drives
def _interface_type(name: str) -> int:
    try:
        return int(Path(f"/sys/class/net/{name}/type").read_text())
    except (OSError, ValueError):
        return -1


def in_private_can_netns() -> bool:
    """True when this network namespace has nothing LCM's multicast could leave by: the loopback
    and CAN interfaces only (a vcan-run VM, or a namespace made by can_demo.private_can_argv)."""
    try:
        names = os.listdir("/sys/class/net")
    except OSError:
        return False
    return "lo" in names and all(n == "lo" or _interface_type(n) == ARPHRD_CAN for n in names)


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
    """vsa_can_drives with its control channel (--control-stdin): lines to its stdin (.proc.stdin),
    its answers ("ready", "ok", "stats", "error") read from its stdout by expect(), which also goes
    to its log. The session waits for "ready"; the vcan tier's harness injects faults through it."""

    def __init__(self, argv: list[str], log_path: Path, niceness: int = 0):
        self.name = "vsa_can_drives"
        self.argv = argv
        self.log_path = log_path
        self._log = open(log_path, "wb")
        self.proc = subprocess.Popen(argv, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=self._log,
                                     start_new_session=True, preexec_fn=child_setup(niceness))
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

    def stop(self, timeout_s: float = 5.0) -> int | None:
        code = super().stop(timeout_s)
        self._reader.join(timeout=timeout_s)
        return code


@dataclass
class CanSessionOptions(SessionOptions):
    """A session whose plant is vsa_can_drives on a SocketCAN interface. `clock` is the firmware's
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

    def plant(self) -> "CanDrives":
        return CanDrives(self)


class CanDrives:
    """vsa_can_drives (--lockstep unless options.drives_lockstep is off) on options.iface, and a
    candump -L capture of the bus if options.candump is set. Needs a private CAN namespace
    (in_private_can_netns) unless options.private_netns is False."""

    name = "vsa_can_drives"
    channels = [lcm_util.TELEMETRY, lcm_util.EVENTS]
    # Take everything that has arrived: one message per pump cannot keep up with a cycle-rate
    # telemetry stream in the VM, and command answers would queue behind it.
    pump_batch: int | None = None
    first_telemetry = "the firmware's first telemetry (CAN bring-up, then the loop)"

    def __init__(self, options: CanSessionOptions):
        self.options = options
        self.drives: DrivesChild | None = None
        self.candump: Child | None = None
        self.period_s = 0.0
        self._control: dict = {}
        self._sim_config: Path | None = None

    def _control_config(self, config_path: Path) -> dict:
        if not self._control:
            self._control = yaml.safe_load(Path(config_path).read_text())["control"]
        return self._control

    def clock(self, config_path: Path) -> CycleClock:
        self.period_s = 1.0 / float(self._control_config(config_path)["rate_hz"])
        return CycleClock(self.period_s)

    def open_lcm(self):
        o = self.options
        if o.private_netns and not in_private_can_netns():
            raise CanDemoError("the CAN session's LCM must stay in a private namespace holding only lo and CAN "
                               "interfaces (run under host_tools/vm/vcan-run, or vsa_host.can_demo.private_can_argv)")
        import lcm

        return lcm.LCM(o.lcm_url)

    def telemetry_rate_hz(self, config_path: Path) -> float:
        o = self.options
        if o.clock == "realtime":
            return o.realtime_telemetry_rate_hz
        return o.telemetry_rate_hz or float(self._control_config(config_path)["telemetry_rate_hz"])

    def firmware_hal_args(self) -> list[str]:
        o = self.options
        return ["--hal", "can", "--iface", o.iface, "--can-config", str(o.can_config)]

    def sim_config_path(self, log_dir: Path) -> Path:
        """The plant simulator's config (a copy with a wall at wall_angle_rad, if set)."""
        o = self.options
        if o.wall_angle_rad is None:
            return Path(o.sim_config)
        path = log_dir / "sim_plant.yaml"
        if not path.exists():
            wall = {"environment.kind": 2, "environment.wall.angle_rad": float(o.wall_angle_rad)}
            path.write_text(with_overrides(Path(o.sim_config), wall))
        return path

    def argv(self, config_path: Path, log_dir: Path) -> list[str]:
        o = self.options
        argv = [str(binary(DRIVES_BINARY)), "--iface", o.iface, "--control-stdin",
                "--actuator-config", str(config_path), "--sim-config", str(self.sim_config_path(log_dir)),
                "--can-config", str(o.can_config)]
        if o.drives_lockstep:
            argv.append("--lockstep")
        if o.small_spring:
            argv.append("--small-spring")
        return argv + list(o.drives_args)

    def start(self, supervisor: Supervisor, config_path: Path, log_dir: Path, niceness: int) -> None:
        o = self.options
        if o.candump is not None:
            Path(o.candump).parent.mkdir(parents=True, exist_ok=True)
            self.candump = supervisor.start("candump", ["candump", "-L", "-r", "4194304", o.iface], Path(o.candump))
        self.drives = DrivesChild(self.argv(config_path, log_dir), log_dir / f"{self.name}.log", niceness)
        supervisor.add(self.drives)
        self.drives.expect("ready", o.start_timeout_s)

    def plant_state(self, link, tel: telemetry.Columns) -> telemetry.Columns:
        return {"t_s": np.zeros(0)}  # the drives report only what real drives would
