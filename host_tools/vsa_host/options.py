# SPDX-License-Identifier: Apache-2.0
"""How a session runs: plain option aggregates with defaults (SessionOptions for the LCM plant,
CanSessionOptions for the CAN drives), and the config-override helper both programs' configs go
through. No processes, no LCM: vsa_host.session composes the parts these describe."""
from __future__ import annotations

import os
from dataclasses import dataclass, field, replace
from pathlib import Path

import yaml

from . import lcm_util, signing
from .paths import DEFAULT_CONFIG, ROOT

SIM_CONFIG = ROOT / "config" / "sim_plant.yaml"
VCAN_ACTUATOR = ROOT / "tests" / "vcan" / "vcan_actuator.yaml"
VCAN_BUS = ROOT / "tests" / "vcan" / "closed_loop" / "can_bus_closed_loop.yaml"
CLOCKS = ("lockstep", "realtime")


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
    # A script keyed to the firmware's cycle (vsa_host.script.Step list): the firmware takes each
    # step at its cycle (--replay), so a lockstep run is deterministic; heartbeats are in it too.
    script: list | None = None
    script_end_s: float = 0.0            # firmware time the script runs to (heartbeats until then)
    replay: Path | None = None           # a recorded LCM log to replay instead (vsa_firmware --replay)
    # The actuator's bring-up before the script or the first command (vsa_host.script.bring_up:
    # encoder zeros, homing as the config asks); the session's time 0 after it. False: none.
    bring_up: bool = True
    plant_args: list[str] = field(default_factory=list)
    firmware_args: list[str] = field(default_factory=list)
    # A command key file: the firmware gets --command-key, every command is signed with it
    # (default: $VSA_COMMAND_KEY, else none: unsigned, as before).
    command_key: Path | None = field(default_factory=lambda: Path(os.environ[signing.KEY_ENV])
                                     if os.environ.get(signing.KEY_ENV) else None)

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
        if self.script is not None and self.replay is not None:
            raise ValueError("script and replay: give one (both are what the firmware replays)")
        if self.script is not None:
            from . import script

            script.check(self.script, self.script_end_s)
        if self.replay is not None and not Path(self.replay).is_file():
            raise ValueError(f"replay {self.replay}: no such file")
        for name in ("config", "sim_config"):
            path = Path(getattr(self, name))
            if not path.is_file():
                raise ValueError(f"{name} {path}: no such file")
        if self.command_key is not None:
            signing.load_key(self.command_key)  # KeyFileError (a ValueError) names the file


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


def config_actuator(config: Path) -> str:
    """The actuator's name in its config (`name:`; "" unnamed): its LCM channels' prefix."""
    return str((yaml.safe_load(Path(config).read_text()) or {}).get("name") or "")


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
    # A CAN bus config names the drives' endpoint file relative to itself: the copy, elsewhere, names it absolutely.
    if isinstance(data, dict) and isinstance(data.get("drive_endpoints"), str) and \
            not Path(data["drive_endpoints"]).is_absolute():
        data["drive_endpoints"] = str((Path(config).resolve().parent / data["drive_endpoints"]).resolve())
    return f"# {config.name} with {', '.join(f'{k} = {v}' for k, v in overrides.items())} (vsa_host.session)\n" + \
        yaml.safe_dump(data, sort_keys=False)
