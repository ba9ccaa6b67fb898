# SPDX-License-Identifier: Apache-2.0
"""A scripted session keyed to the firmware's control cycle, so that a lockstep run is deterministic.

    steps = [script.Step(0.1, "position", {"equilibrium_rad": 0.0, "stiffness_Nm_per_rad": 30.0}),
             script.Step(1.1, "position", {"equilibrium_rad": 0.35, "stiffness_Nm_per_rad": 30.0})]
    with Session(SessionOptions(script=steps, script_end_s=2.0)) as s:
        s.wait_script_end()

Each step is taken at a firmware time (t_s from the firmware's start: cycle round(t_s * rate) + 1),
and the last one is repeated every heartbeat_s as an operator's heartbeat would be. The script is
written as the recording of the session it describes: each command on VSA_COMMAND and, on
VSA_EVENTS, a command event naming the cycle that takes it, the form `vsa_firmware --replay LOG`
reads (a log recorded with `vsa record` replays the same way). A script sent on the wall clock
instead lands wherever the host happens to be; keyed to cycles, two runs give the same telemetry.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from . import lcm_util, telemetry
from .actuator import ONE_SHOT_MODES, CommandResult, SequenceCounter, command_message, encode_command

BRING_UP_ZERO_S = 0.01   # the first zero: the first feedback is in (cycle 1), the plant at rest
BRING_UP_SETTLE_S = 0.02  # from the last bring-up step to the session's own time 0


@dataclass
class Step:
    """One command of a script: taken at firmware time t_s [s]."""

    t_s: float
    mode: str
    fields: dict = field(default_factory=dict)
    label: str = ""


def homing_flags(config: dict) -> tuple[bool, bool]:
    """(homing.required, homing.at_startup) of an actuator config (both false without a homing section)."""
    homing = config.get("homing") or {}
    return bool(int(homing.get("required", 0))), bool(int(homing.get("at_startup", 0)))


def bring_up(config: dict) -> tuple[list[Step], float]:
    """The bring-up a session goes through before its own script, as the actuator's config asks
    for it (docs/design.md, Bring-up), and the firmware time [s] the session's time 0 is at (a
    whole number of control cycles):

      zero, clear_faults  encoder zeros at rest (zeros not yet known may read a deflection or a
                          link angle past its limit: that fault latched at start-up is cleared
                          with it, and homing at start-up waits for no fault)
      home                if homing.required and not homing.at_startup (at_startup: it homes itself)
      zero                once homing is over (homing.timeout_s bounds it: past it, fault
                          homing): a zero refused above because homing had begun is taken here
    """
    rate_hz = float(config["control"]["rate_hz"])
    required, at_startup = homing_flags(config)
    steps = [Step(BRING_UP_ZERO_S, "zero", {"clear_faults": True}, "bring-up: zero")]
    if required or at_startup:
        if not at_startup:
            steps.append(Step(2 * BRING_UP_ZERO_S, "home", {}, "bring-up: home"))
        done_s = steps[-1].t_s + float(config["homing"]["timeout_s"])
        steps.append(Step(done_s, "zero", {}, "bring-up: zero after homing"))
    origin_s = round((steps[-1].t_s + BRING_UP_SETTLE_S) * rate_hz) / rate_hz
    return steps, origin_s


def cycle_of(t_s: float, rate_hz: float) -> int:
    """The control cycle whose Update first sees a command taken at firmware time t_s."""
    return int(round(t_s * rate_hz)) + 1


def check(steps: list[Step], end_s: float) -> None:
    """ValueError naming the step that is out of order or past the end."""
    last = -1.0
    for i, step in enumerate(steps):
        if not step.t_s >= 0:
            raise ValueError(f"script step {i} ({step.label or step.mode}): t_s {step.t_s}: must be >= 0")
        if step.t_s < last:
            raise ValueError(f"script step {i} ({step.label or step.mode}): t_s {step.t_s:g} s comes before "
                             f"the previous step's {last:g} s: steps are in time order")
        if step.t_s > end_s:
            raise ValueError(f"script step {i} ({step.label or step.mode}): t_s {step.t_s:g} s is past the "
                             f"script's end {end_s:g} s")
        telemetry.mode_value(step.mode)  # a ValueError names an unknown mode
        last = step.t_s


def write(path: Path, steps: list[Step], end_s: float, rate_hz: float, heartbeat_s: float = 0.1,
          sequences: SequenceCounter | None = None, actuator: str = "") -> tuple[list[CommandResult], int]:
    """Writes the script as an LCM log at `path` (on the channels of the actuator called
    `actuator`, as its firmware's --replay reads them); returns each step's CommandResult (to be
    answered by the firmware's events) and the number of heartbeats written."""
    import lcm

    check(steps, end_s)
    sequences = sequences or SequenceCounter()
    t = lcm_util.types()
    log = lcm.EventLog(str(path), "w", overwrite=True)
    results: list[CommandResult] = []
    heartbeats = 0
    try:
        def put(at_s: float, step: Step) -> CommandResult:
            seq = sequences.next()
            mode = telemetry.mode_value(step.mode)
            msg = command_message(seq, mode, utime_us=int(round(at_s * 1e6)), **step.fields)
            cycle = cycle_of(at_s, rate_hz)
            ev = t.event_t()
            ev.utime = msg.utime
            ev.cycle = cycle
            ev.kind = t.event_t.KIND_COMMAND
            ev.command_sequence = seq
            ev.command_mode = mode
            log.write_event(msg.utime, lcm_util.channel(lcm_util.COMMAND, actuator), encode_command(msg))
            log.write_event(msg.utime, lcm_util.channel(lcm_util.EVENTS, actuator), ev.encode())
            return CommandResult(seq, telemetry.mode_name(mode), dict(step.fields))

        for i, step in enumerate(steps):
            results.append(put(step.t_s, step))
            until_s = steps[i + 1].t_s if i + 1 < len(steps) else end_s
            if heartbeat_s > 0 and step.mode not in ONE_SHOT_MODES:
                n = 1
                while step.t_s + n * heartbeat_s < until_s - 0.5 / rate_hz:
                    put(step.t_s + n * heartbeat_s, step)
                    heartbeats += 1
                    n += 1
    finally:
        log.close()
    return results, heartbeats
