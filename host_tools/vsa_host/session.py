# SPDX-License-Identifier: Apache-2.0
"""One run of the firmware against a plant, driven from Python over LCM.

    with Session(SessionOptions(wall_angle_rad=0.5)) as s:      # plant, firmware, first telemetry
        s.command("position", equilibrium_rad=0.3, stiffness_Nm_per_rad=40.0)
        s.wait(1.0)                                               # one second of firmware time
        tel = s.telemetry()                                       # columns, t_s from the first sample

Every session goes through the actuator's bring-up first (script.bring_up: the encoder zeros,
homing as the config asks), as on hardware; its time axis starts after it: t_s, now_s, a
script's t_s and telemetry() count from the end of the bring-up (SessionOptions.bring_up False:
from the firmware's start, nothing sent before the caller's first command).

A Session composes four parts, each its own module:
  supervisor.Supervisor  the programs it starts (own process group, log in log_dir, stopped by PID)
  lcm_link.LcmLink       commands with sequence numbers, heartbeats, telemetry/events/state collected
  plants.LcmPlant | plants.CanDrives   the plant backend: vsa_sim_plant over LCM (the firmware
                         --hal sim), or vsa_can_drives on SocketCAN (--hal can); plants.plant_for
                         picks it from the options (options.SessionOptions / CanSessionOptions)
  timebase.FirmwareClock | timebase.CycleClock   the time axis (the backend's choice)

Call it inside a private network namespace (vsa_host.netns.ensure_private) unless
SessionOptions.private_netns is False (a user's machine on LCM's default URL). Every wait is
bounded in wall time and fails with the tail of a dead process's log.
"""
from __future__ import annotations

import dataclasses
import functools
import signal
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from . import lcm_util, record, signing, telemetry
from .lcm_link import CommandResult, LcmLink, SequenceCounter  # noqa: F401 (SequenceCounter: ctl)
from .options import SIM_CONFIG, SessionOptions, config_actuator, with_overrides  # noqa: F401 (the public API)
from .paths import binary
from .plants import CanDrives, LcmPlant, open_lcm, plant_for  # noqa: F401 (open_lcm: ctl)
from .supervisor import Child, SessionError, Supervisor  # noqa: F401
from .timebase import state_on_firmware_time  # noqa: F401 (plot)

FIRMWARE_BINARY = "firmware/app/vsa_firmware"
LOCKSTEP_NICENESS = 19
STOP_ORDER = ("vsa_firmware", "vsa_sim_plant", "lcm-logger")  # the logger last: the log has the end


class Session:
    """The plant and the firmware, with commands and telemetry over LCM. A context manager."""

    def __init__(self, options: SessionOptions, plant: LcmPlant | CanDrives | None = None):
        options.check()
        self.options = options
        self.plant = plant if plant is not None else plant_for(options)
        self.supervisor = Supervisor(STOP_ORDER)
        self.link: LcmLink | None = None
        self.exit_codes: dict[str, int | None] = {}
        self._tmp = None
        self._config_copy: Path | None = None
        self._last_check = 0.0
        self.script_results: list[CommandResult] = []  # a script's steps, answered by their events
        self.script_heartbeats = 0
        self.bring_up_results: list[CommandResult] = []  # the bring-up's commands, answered
        self.origin_s = 0.0  # the firmware time (the clock's) the session's time 0 is at: the bring-up's end
        self._origin_index: int | None = None  # the first telemetry sample at or after it
        self._bring_up_steps: list = []  # a scripted session's bring-up, as written
        self._script_origin_s = 0.0  # a scripted session's time 0 in the script's cycles (times the period)
        self._config_dict: dict | None = None
        self.clock = self.plant.clock(self.config_path)
        self.telemetry_rate_hz = self.plant.telemetry_rate_hz(self.config_path)

    # ------------------------------------------------------------------ lifetime
    def __enter__(self) -> "Session":
        try:
            self.start()
        except BaseException:
            self.stop()
            raise
        return self

    def __exit__(self, *exc) -> None:
        self.stop()

    @property
    def log_dir(self) -> Path:
        if self.options.log_dir is not None:
            path = Path(self.options.log_dir)
            path.mkdir(parents=True, exist_ok=True)
            return path
        if self._tmp is None:
            self._tmp = tempfile.TemporaryDirectory(prefix="vsa-session-")
        return Path(self._tmp.name)

    @property
    def overrides(self) -> dict:
        """The config keys this run changes (the options' overrides, and the lockstep watchdog)."""
        o = self.options
        out = dict(o.config_overrides)
        if o.clock == "lockstep" and o.lockstep_watchdog_s is not None:
            out.setdefault("control.command_watchdog_s", o.lockstep_watchdog_s)
        if self._plant_spring_is_nominal:
            # The simulated plant's spring is the one the nominal table is made from, so the online
            # stiffness check may trust that table (docs/design.md, Plausibility); a real one, or a
            # drawn truth (spring.truth_seed), is checked only once identified.
            out.setdefault("control.stiffness_check_nominal_table", 1)
        return out

    @functools.cached_property
    def _plant_spring_is_nominal(self) -> bool:
        """The plant is vsa_sim_plant with its nominal spring (spring.truth_seed 0): the spring of
        the actuator config's section, the one a nominal table is made from (read once)."""
        if not isinstance(self.plant, LcmPlant) or self.options.replay is not None:
            return False
        import yaml

        sim = yaml.safe_load(Path(self.options.sim_config).read_text()) or {}
        return int((sim.get("spring") or {}).get("truth_seed", 0)) == 0

    @property
    def config_path(self) -> Path:
        """The actuator config both programs run with: a copy with the overrides, if any (written
        once, before either starts, and fresh: the folder may be reused)."""
        o = self.options
        if not self.overrides:
            return Path(o.config)
        if self._config_copy is None:
            self._config_copy = self.log_dir / "actuator.yaml"
            self._config_copy.write_text(with_overrides(Path(o.config), self.overrides))
        return self._config_copy

    @property
    def actuator(self) -> str:
        """The actuator's name from its config (`name:`; "" unnamed): its channels' prefix."""
        return config_actuator(self.config_path)

    def pump(self, timeout_s: float) -> None:
        """Handles messages once (heartbeats, stall and exit checks), for callers that keep
        several sessions going at once."""
        self._pump(timeout_s)

    @property
    def firmware_program(self) -> Path:
        """The vsa_firmware this session runs: options.firmware_binary, else the build's."""
        o = self.options
        return Path(o.firmware_binary) if o.firmware_binary is not None else binary(FIRMWARE_BINARY)

    def firmware_argv(self) -> list[str]:
        o = self.options
        argv = [str(self.firmware_program), "--config", str(self.config_path), *self.plant.firmware_hal_args(),
                "--lcm-url", o.lcm_url, "--telemetry-rate-hz", f"{self.telemetry_rate_hz:g}"]
        if o.clock == "lockstep":
            argv.append("--lockstep")
        if self.replay_path is not None:
            argv += ["--replay", str(self.replay_path)]
        if o.command_key is not None:
            argv += ["--command-key", str(o.command_key)]
        return argv + list(o.firmware_args)

    @property
    def replay_path(self) -> Path | None:
        """What the firmware replays: the options' log, or the script written as one."""
        o = self.options
        if o.replay is not None:
            return Path(o.replay)
        return self.log_dir / "script.lcmlog" if o.script is not None else None

    @property
    def brings_up(self) -> bool:
        """Whether this session runs the bring-up (a replayed log carries its own)."""
        return self.options.bring_up and self.options.replay is None

    def _config(self) -> dict:
        """The actuator config both programs run with, read once (it is written before either starts)."""
        if self._config_dict is None:
            import yaml

            self._config_dict = yaml.safe_load(self.config_path.read_text())
        return self._config_dict

    def bring_up_plan(self) -> tuple[list, float]:
        """The bring-up's steps (firmware time) and the firmware time this session's time 0 is at,
        for a scripted session (script.bring_up; none without the bring-up)."""
        from . import script

        return script.bring_up(self._config()) if self.brings_up else ([], 0.0)

    def _write_script(self) -> None:
        # The script's commands are answered like sent ones: their events fill in the results.
        from . import script

        o = self.options
        self._script_rate_hz = float(self._config()["control"]["rate_hz"])
        bring_up, self.origin_s = self.bring_up_plan()
        self._script_origin_s = self.origin_s  # where the script's cycles put time 0
        self._bring_up_steps = bring_up
        steps = bring_up + [dataclasses.replace(s, t_s=s.t_s + self.origin_s) for s in o.script]
        results, self.script_heartbeats = script.write(
            self.replay_path, steps, o.script_end_s + self.origin_s, self._script_rate_hz, o.heartbeat_s,
            actuator=self.actuator)
        self.bring_up_results, self.script_results = results[:len(bring_up)], results[len(bring_up):]
        self.link.commands.extend(results)

    def start(self) -> None:
        """Starts the logger (if asked), the plant and the firmware; returns at the first telemetry."""
        o = self.options
        scripted = o.script is not None or o.replay is not None
        # Scripted: the heartbeats are in the script, keyed to cycles like its commands.
        self.link = LcmLink(self.plant.open_lcm(), self.plant.channels, self.clock, 0.0 if scripted else o.heartbeat_s,
                            self.plant.pump_batch, key=signing.key_from(o.command_key) if o.command_key else None,
                            actuator=self.actuator)
        if o.script is not None:
            self._write_script()
        if o.record is not None:
            Path(o.record).parent.mkdir(parents=True, exist_ok=True)
            self.supervisor.start("lcm-logger", record.logger_argv(Path(o.record), o.lcm_url, o.record_channels),
                                  self.log_dir / "lcm-logger.log")
        # In lockstep the pair runs as fast as it can; niced, it yields the CPU to this process, so
        # that a busy machine delays the simulation rather than this side's commands and heartbeats.
        niceness = LOCKSTEP_NICENESS if o.clock == "lockstep" else 0
        self.plant.start(self.supervisor, self.config_path, self.log_dir, niceness)
        if o.clock == "realtime" and o.state_rate_hz > 0 and isinstance(self.plant, LcmPlant):
            # A real-time firmware counts a plant still starting (building its spring table) as silent
            # feedback and latches a timeout: start it once the plant runs.
            self.wait_wall(lambda: bool(self.link.messages(lcm_util.PLANT_STATE)), o.start_timeout_s,
                           "the plant's first state", stall_ok=True)
        self.supervisor.start("vsa_firmware", self.firmware_argv(), self.log_dir / "vsa_firmware.log", niceness)
        self.link.last_telemetry_wall = time.monotonic()
        self.wait_wall(lambda: self.link.telemetry_count > 0, o.start_timeout_s, self.plant.first_telemetry,
                       stall_ok=True)
        if self.brings_up:
            self._bring_up_scripted() if o.script is not None else self._bring_up_live()

    # ------------------------------------------------------------------ bring-up
    def _bring_up_scripted(self) -> None:
        """Runs the script's bring-up to the session's time 0 and checks it ended ready. The
        script is keyed to cycles, so time 0 is the clock's time at the origin's cycle: in real
        time a loop that missed deadlines (a late start, a loaded machine) gets there after the
        clock's origin_s, and the session's times then count from where its script's do."""
        origin_cycle = int(round(self._script_origin_s * self._script_rate_hz))
        budget_s = 10.0 + (2.0 if self.options.clock == "realtime" else 5.0) * self.origin_s
        self.wait_telemetry(lambda t: t.cycle >= origin_cycle, budget_s, f"the bring-up's end (cycle {origin_cycle})")
        msgs = self.link.telemetry_messages
        self._origin_index = msgs.first_index(lambda m: m.cycle >= origin_cycle)
        self.origin_s = self.clock.now_s([msgs[self._origin_index]])
        self._check_ready(self._answer(self.bring_up_results[-1], self._bring_up_steps[-1]))

    def _bring_up_live(self) -> None:
        """The bring-up, sent as an operator would: zero (clearing what wrong zeros latched), home
        when the config asks and the firmware does not do it by itself, wait for homed, zero."""
        from . import script

        required, at_startup = script.homing_flags(self._config())
        t = self.latest
        since = t.cycle  # what the telemetry says from the cycle after the last command taken
        if t.faults and telemetry.mode_name(t.mode) != "home":
            since = max(since, self.command("zero", clear_faults=True).cycle)  # refused: the last zero says why
        if required or at_startup:
            if not at_startup:
                since = max(since, self.command("home").cycle)
            timeout_s = 10.0 + 3.0 * float(self._config()["homing"]["timeout_s"])
            self.wait_telemetry(lambda t: t.cycle > since and (t.faults or (t.homed and telemetry.mode_name(t.mode) != "home")),
                                timeout_s, "the end of homing (bring-up)")
        self._check_ready(self.command("zero"))
        self.origin_s = self.clock.now_s(self.link.telemetry_messages)

    def bring_up_summary(self) -> dict:
        """What the bring-up did, from its telemetry: the firmware time it ended at, when the
        screw was homed (None: not homed) and where, the zeros it set ({} without a bring-up)."""
        session = self._telemetry_messages()  # from the bring-up's end
        if not self.brings_up or not session:
            return {}
        t, msgs = session[0], self.link.telemetry_messages
        homed = msgs.first_index(lambda m: m.homed)
        return {"end_s": self.origin_s, "homed_s": self.clock.now_s([msgs[homed]]) if homed is not None else None,
                "x_r_m": t.x_r_m, "screw_offset_m": t.screw_offset_m, "motor1_zero_rad": t.motor1_zero_rad,
                "link_zero_rad": t.link_zero_rad}

    def _check_ready(self, zero: CommandResult) -> None:
        from . import script

        t = self.latest
        required, _ = script.homing_flags(self._config())
        if t.faults:
            raise SessionError(f"bring-up: faults latched: {', '.join(telemetry.fault_names(t.faults))} "
                               f"(homing {telemetry.homing_phase_name(t.homing_phase)})")
        if required and not t.homed:
            raise SessionError(f"bring-up: not homed (homing {telemetry.homing_phase_name(t.homing_phase)})")
        if zero.refused:
            raise SessionError(f"bring-up: the encoder zero was refused: {zero.reason_name}")

    def stop(self) -> dict[str, int | None]:
        """Stops the firmware, then the plant, then the logger (so the log has the end); returns
        their exit statuses by name (also kept in exit_codes). Safe to call twice."""
        self.exit_codes.update(self.supervisor.stop())
        if self.link is not None and not self.link.closed:
            self.link.drain(0.05)
            self.link.close()
        return dict(self.exit_codes)

    def keep_alive_until_interrupted(self) -> None:
        """Blocks (handling messages, watching the programs) until Ctrl-C, SIGTERM or a program exits."""
        def interrupt(signum, frame):
            raise KeyboardInterrupt

        previous = {sig: signal.signal(sig, interrupt) for sig in (signal.SIGINT, signal.SIGTERM)}
        if self.link is not None:
            self.link.close()  # stop collecting: this can last for hours
        try:
            while True:
                self.supervisor.wait_any(0.5)
        except KeyboardInterrupt:
            pass
        finally:
            for sig, handler in previous.items():
                signal.signal(sig, handler)

    def pids(self) -> dict[str, int]:
        return self.supervisor.pids()

    @property
    def children(self) -> list[Child]:
        return self.supervisor.children

    # ------------------------------------------------------------------ commands
    @property
    def commands(self) -> list[CommandResult]:
        """Every command sent, heartbeats included."""
        return self.link.commands if self.link is not None else []

    @property
    def heartbeats(self) -> int:
        return self.link.heartbeats if self.link is not None else 0

    def command(self, mode: str | int, confirm: bool = True, timeout_s: float = 5.0, **fields) -> CommandResult:
        """Sends an actuator command (unnamed fields zero); with confirm, waits for the firmware's
        answer on VSA_EVENTS and returns it. Later heartbeats repeat it."""
        mode_value = telemetry.mode_value(mode) if isinstance(mode, str) else int(mode)
        result = self.link.send(mode_value, dict(fields))
        if confirm:
            self.wait_wall(lambda: result.sequence in self.link.results, timeout_s,
                           f"the firmware's answer to command {result.sequence} ({result.mode})")
        return self.link.results.get(result.sequence, result)

    # ------------------------------------------------------------------ time
    def _telemetry_messages(self) -> list:
        """The session's telemetry: from the first sample at or after the bring-up's end."""
        msgs = self.link.telemetry_messages if self.link is not None else []
        if self.origin_s <= 0.0 or not msgs:
            return msgs
        if self._origin_index is None:
            self._origin_index = msgs.first_index(lambda m: self.clock.now_s([m]) >= self.origin_s - 1e-9)
            if self._origin_index is None:
                return []
        return msgs.since(self._origin_index)

    def telemetry_samples(self) -> list:
        """The session's telemetry_t samples from the bring-up's end, in order (decoded as read)."""
        return self._telemetry_messages()

    def sample_time_s(self, sample) -> float:
        """A telemetry sample's time on the session's clock (0 at the bring-up's end)."""
        return self.clock.now_s([sample]) - self.origin_s

    @property
    def actuator_config(self) -> dict:
        """The actuator config (a dict) both programs run with, overrides included."""
        return self._config()

    @property
    def now_s(self) -> float:
        """The session's clock at the latest telemetry [s] (the time base's: firmware time, or
        cycles), from the end of the bring-up (negative during it)."""
        msgs = self.link.telemetry_messages if self.link is not None else []
        return self.clock.now_s(msgs) - self.origin_s if msgs else 0.0

    @property
    def elapsed_s(self) -> float:
        """The latest telemetry's time from the first sample [s] (telemetry()'s t_s)."""
        return self.clock.elapsed_s(self._telemetry_messages())

    def time_of(self, result: CommandResult) -> float:
        """When the firmware took a command, in telemetry()'s t_s."""
        return self.clock.time_of(result, self._telemetry_messages())

    @property
    def latest(self):
        """The latest telemetry_t (None before the first)."""
        return self.link.latest if self.link is not None else None

    # ------------------------------------------------------------------ waiting
    def wait(self, duration_s: float, until: Callable[[object], bool] | None = None,
             progress: Callable[[float], None] | None = None) -> bool:
        """Handles messages for duration_s of session time, or until until(latest telemetry) holds.
        Returns True if `until` held (always True without one). Bounded in wall time."""
        start = self.now_s
        target = start + duration_s
        realtime = self.options.clock == "realtime"
        budget = 10.0 + (2.0 if realtime else 5.0) * duration_s
        deadline = time.monotonic() + budget
        while self.now_s < target:
            if until is not None and until(self.latest):
                return True
            if time.monotonic() > deadline:
                raise SessionError(f"{duration_s:g} s of firmware time took more than {budget:g} s of wall time "
                                   f"(reached {self.now_s - start:.3f} s): the loop is too slow or stuck")
            self._pump(0.1)
            if progress is not None:
                progress(self.now_s - start)
        return until is None or bool(until(self.latest))

    def wait_script(self, step: int, progress: Callable[[float], None] | None = None) -> CommandResult:
        """Handles messages until the firmware has run the script's step `step` to the next step's
        time (or the script's end), and returns the step's answer (bounded in wall time)."""
        o = self.options
        steps = o.script or []
        if not 0 <= step < len(self.script_results):
            raise SessionError(f"script step {step}: this session's script has {len(self.script_results)} steps "
                               "(give SessionOptions.script to run one)")
        until_s = steps[step + 1].t_s if step + 1 < len(steps) else o.script_end_s
        self.wait(until_s - self.now_s, progress=progress)
        return self._answer(self.script_results[step], dataclasses.replace(steps[step], t_s=steps[step].t_s + self._script_origin_s))

    def _answer(self, result: CommandResult, step) -> CommandResult:
        """A script step's answer (step.t_s in firmware time), from its event or the telemetry."""
        try:
            self.wait_wall(lambda: result.sequence in self.link.results, 2.0, "")
        except SessionError:
            # Its event lost on the way (udpm drops under load): the script says the cycle, the
            # telemetry the outcome (last_command_sequence/_reason of the samples after it).
            self._answer_from_telemetry(result, step)
        return self.link.results[result.sequence]

    def _answer_from_telemetry(self, result: CommandResult, step) -> None:
        from . import script

        cycle = script.cycle_of(step.t_s, self._script_rate_hz)
        for m in self.link.telemetry_messages:
            if m.cycle >= cycle and m.last_command_sequence == result.sequence:
                result.reason = m.last_command_reason
                result.reason_name = telemetry.reason_name(m.last_command_reason)
                result.cycle = cycle
                result.utime_us = int(round((cycle - 1) * 1e6 / self._script_rate_hz))
                self.link.results[result.sequence] = result
                return
        self.supervisor.check()
        raise SessionError(f"no answer to script step {step.label or result.mode} (sequence {result.sequence}): "
                           "neither its event nor a telemetry sample naming it arrived")

    def wait_wall(self, condition: Callable[[], bool], timeout_s: float, what: str, stall_ok: bool = False) -> None:
        """Handles messages (heartbeats keep going) until condition() holds; SessionError naming
        `what` after timeout_s of wall time."""
        deadline = time.monotonic() + timeout_s
        while not condition():
            if time.monotonic() > deadline:
                self.supervisor.check()
                raise SessionError(f"timed out after {timeout_s:g} s waiting for {what}")
            self._pump(0.05, stall_ok=stall_ok)

    def wait_telemetry(self, until: Callable[[object], bool], timeout_s: float, what: str) -> None:
        """Handles messages until until(latest telemetry) holds; bounded in wall time."""
        self.wait_wall(lambda: self.latest is not None and bool(until(self.latest)), timeout_s, what)

    def _pump(self, timeout_s: float, stall_ok: bool = False) -> None:
        self.link.pump(timeout_s)
        now = time.monotonic()
        if now - self._last_check > 0.2:
            self._last_check = now
            self.supervisor.check()
            if not stall_ok and now - self.link.last_telemetry_wall > self.options.stall_timeout_s:
                raise SessionError(f"no telemetry for {self.options.stall_timeout_s:g} s of wall time "
                                   f"(last at firmware time {self.now_s:.3f} s): the firmware or the plant stalled")

    # ------------------------------------------------------------------ data
    def telemetry(self) -> telemetry.Columns:
        """Every telemetry sample so far as columns; t_s from the first sample."""
        return self.clock.columns(self._telemetry_messages())

    def plant_state(self) -> telemetry.Columns:
        """The plant's true state as columns on telemetry()'s time axis (none from CAN drives)."""
        return self.plant.plant_state(self.link, self.telemetry())

    def watchdog_trips(self) -> list[float]:
        """Telemetry times [s] at which the firmware's command watchdog tripped (the heartbeats came
        too late: in lockstep, this side fell behind the simulation). A script's heartbeats end
        with it: a trip after its end (the host stops the run a little later) is not counted."""
        tel = self.telemetry()
        if not len(tel.get("t_s", ())):
            return []
        tripped = tel["watchdog_tripped"] > 0
        if self.options.script is not None:
            end_cycle = round((self.options.script_end_s + self._script_origin_s) * self._script_rate_hz)
            tripped &= tel["cycle"] <= end_cycle
        rising = tripped & ~np.concatenate(([False], tripped[:-1]))
        return [float(t) for t in tel["t_s"][rising]]

    def events(self) -> list:
        return list(self.link.messages(lcm_util.EVENTS)) if self.link is not None else []
