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
session's supervisor. plant_for(options) picks the backend from the options' type.
"""
from __future__ import annotations

import os
import queue
import re
import subprocess
import threading
import time
from pathlib import Path

import numpy as np
import yaml

from . import lcm_util, telemetry
from .lcm_link import PUMP_BATCH
from .options import CanSessionOptions, SessionOptions, with_overrides
from .paths import binary
from .supervisor import Child, SessionError, Supervisor, child_setup
from .timebase import CycleClock, FirmwareClock, state_on_firmware_time

PLANT_BINARY = "sim_plant/lcm_server/vsa_sim_plant"
DRIVES_BINARY = "sim_plant/can_drives/vsa_can_drives"
ARPHRD_CAN = 280  # /sys/class/net/<if>/type of a CAN interface (linux/if_arp.h)


class CanDemoError(RuntimeError):
    """The CAN run cannot be set up (no vcan, a namespace that could leak LCM); says what to do."""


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
        # Written each time: a copy left in a log folder by an earlier run may predate the config's keys.
        wall = {"environment.kind": 2, "environment.wall.angle_rad": float(o.wall_angle_rad)}
        path.write_text(with_overrides(Path(o.sim_config), wall))
        return path

    def argv(self, config_path: Path, log_dir: Path) -> list[str]:
        o = self.options
        argv = [str(binary(DRIVES_BINARY)), "--iface", o.iface, "--control-stdin",
                "--config", str(config_path), "--sim-config", str(self.sim_config_path(log_dir)),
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


def plant_for(options: SessionOptions) -> LcmPlant | CanDrives:
    """The plant backend the options describe: CanDrives for CanSessionOptions, else LcmPlant."""
    return CanDrives(options) if isinstance(options, CanSessionOptions) else LcmPlant(options)
