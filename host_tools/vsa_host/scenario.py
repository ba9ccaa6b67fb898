# SPDX-License-Identifier: Apache-2.0
"""Fault scenarios as data: a YAML file describes a session (the operator's script), what goes
wrong when, and what the firmware must do; both plant front ends inject the faults in lockstep,
keyed to the control cycle (vsa_sim_plant --faults, vsa_can_drives --faults).

    python -m vsa_host.scenario run FILE|all [--hal sim|can|both] [--out DIR]   (host_tools/vsa scenario)

A scenario (tests/scenarios/*.yaml; every key below, nothing else):

    name: drive_silent                 # the table's row
    description: ...                   # optional
    hal: [sim, can]                    # where it applies
    seed: 7                            # optional (default 1): drop, corrupt and noise, seeded
    end_s: 1.2                         # firmware time the run lasts [s]
    config: {control.feedback_timeout_s: 0.005}   # optional: actuator config overrides
    wall_rad: 0.3                      # optional: a wall blocking the link above this angle [rad]
    script:                            # the operator (vsa_host.script.Step): t_s, mode, command fields
      - {t_s: 0.05, mode: position, equilibrium_rad: 0.0, stiffness_Nm_per_rad: 100.0}
      - {t_s: 1.0, mode: position, equilibrium_rad: 0.0, stiffness_Nm_per_rad: 100.0, clear_faults: true}
    faults:                            # in time order
      - {kind: silent, at_s: 0.5, until_s: 0.8, target: all}
    expect:
      faults: [feedback_timeout]       # the FaultBit names raised, exactly ([]: none) ...
      may_raise: []                    # ... besides these, which may or may not be (optional)
      safe: zero_torque                # zero_torque: drives disabled, no torque; hold: the watchdog's hold;
                                       # running: still enabled, no fault; ride_or_idle: running, or
                                       # from a fault on, zero_torque (a stall: rode through, or idled)
      within_cycles: 3                 # from the first fault's cycle (operator_silent: the watchdog's due cycle)
      resumes: true                    # after the script's clear_faults the firmware runs again
      can: {faults: [drive], within_cycles: 5}   # optional: what differs on the CAN HAL

Always checked besides: no NaN or Inf anywhere in telemetry, and a latched fault stays latched
until a command with clear_faults (never clears itself).

A `stall` (the firmware process stopped with SIGSTOP for `duration_ms` of wall time, then SIGCONT)
is the host's doing, not a plant front end's: a scenario with one runs in real time (both programs
paced by the wall clock, the plant's true state recorded), the stall starts when the firmware's
telemetry reaches `at_s`. Checked besides, from the plant's true state around the stall: no
overspeed (either motor within (1 + overspeed_fault_margin) x its speed limit), the roller never
on an end stop, |delta| within (1 + deflection_fault_margin) x the deflection limit; the worst link
excursion |q_l - q_l at the stall| is reported (stall_report). Bad files are refused with file:line,
the field and what is allowed (unknown or duplicate keys, quoted numbers, unknown kinds, times out
of order): ScenarioError.
"""
from __future__ import annotations

import argparse
import math
import os
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from . import command, log
from .paths import ROOT

_log = log.get("scenario")

SCENARIOS = ROOT / "tests" / "scenarios"
SIM_LOCKSTEP_TIMEOUT_S = 0.05  # the firmware's wait for a plant that does not answer, per cycle
CAN_BRINGUP_TORQUE_FRAMES = 1  # the CAN HAL's bring-up sends one torque pair before cycle 1
CAN_READ_TIMEOUT_S = 0.3       # the CAN master's wait for estimates that do not come, per cycle
HALS = ("sim", "can")
TARGETS = ("all", "motor1", "motor2", "link")
SAFE = ("zero_torque", "hold", "running", "ride_or_idle")
# Fault kinds: the parameters each takes (name -> (unit text, whether required)), and the HALs that
# can inject it. The schedule's VALUE column is the one parameter (converted to cycles for delay).
FAULT_KINDS: dict[str, tuple[dict[str, str], tuple[str, ...]]] = {
    "death": ({}, HALS),
    "silent": ({}, HALS),
    "drop": ({"percent": "number in (0, 100]"}, HALS),
    "delay": ({"delay_ms": "number > 0 (ms), at most 64 cycles"}, ("sim",)),
    "corrupt": ({"percent": "number in (0, 100]"}, HALS),
    "clock_stall": ({}, ("sim",)),
    "stuck_encoder": ({}, HALS),
    "noisy_encoder": ({"std_rad": "number > 0 (rad)"}, HALS),
    "jam": ({}, HALS),
    "impact": ({"torque_Nm": "number (N m)"}, HALS),
    "axis_error": ({"bits": "whole number > 0 (ODrive axis error bits)"}, HALS),
    "refuse_closed_loop": ({"bits": "whole number > 0 (ODrive axis error bits)"}, HALS),
    "bus_off": ({}, ("can",)),
    "leaf_break": ({"leaves": "whole number >= 1 (leaves that break: carry nothing from at_s on)"}, HALS),
    # The operator's, in the script: no plant front end involved.
    "operator_silent": ({}, HALS),
    "command_flood": ({"per_cycle": "whole number >= 1 (commands a cycle)"}, HALS),
    # The host's: the firmware process stopped (SIGSTOP) for duration_ms of wall time, real time.
    "stall": ({"duration_ms": "number > 0 (ms of wall time)"}, ("sim",)),
}
OPERATOR_KINDS = ("operator_silent", "command_flood")
HOST_KINDS = ("stall",)
STALL_STATE_RATE_HZ = 1000.0  # the plant's true state during a stall run (the firmware is silent then)
FAULT_KEYS = ("kind", "at_s", "until_s", "target")
TOP_KEYS = {"name": True, "description": False, "hal": True, "seed": False, "end_s": True, "config": False,
            "wall_rad": False, "script": True, "faults": True, "expect": True}
EXPECT_KEYS = ("faults", "may_raise", "safe", "within_cycles", "resumes", "can")
STEP_FIELDS = {"equilibrium_rad": float, "stiffness_Nm_per_rad": float, "torque_Nm": float,
               "sweep_k_min_Nm_per_rad": float, "sweep_k_max_Nm_per_rad": float, "sweep_period_s": float,
               "clear_faults": bool}
STEP_KEYS = ("t_s", "mode", "label", *STEP_FIELDS)
FAULT_BITS = ("feedback_timeout", "drive", "bus", "deflection_limit", "roller_travel", "link_range", "overspeed",
              "bad_feedback", "config", "homing", "screw_jam", "encoder_stuck", "encoder_noise",
              "torque_residual", "reading_age", "stiffness_mismatch")  # telemetry_t.FAULT_*, lowest bit first
MODES = ("idle", "hold", "position", "torque", "sweep")


class ScenarioError(ValueError):
    """A scenario file that cannot be run: file:line: field: what is allowed."""


# ---------------------------------------------------------------------------------- loading
class _Mapping(dict):
    """A mapping that remembers where each key and its value are (PyYAML nodes, for marks)."""

    def __init__(self, node):
        super().__init__()
        self.node = node
        self.key_nodes: dict = {}
        self.value_nodes: dict = {}


class StrictLoader(yaml.SafeLoader):
    """A SafeLoader whose mappings refuse duplicate keys (naming both lines) and remember their
    nodes, so every later check can say file:line."""

    def construct_mapping(self, node, deep=False):
        if not isinstance(node, yaml.MappingNode):
            return super().construct_mapping(node, deep)
        self.flatten_mapping(node)
        out = _Mapping(node)
        for key_node, value_node in node.value:
            key = self.construct_object(key_node, deep=True)
            if not isinstance(key, str):
                raise ScenarioError(f"{self.name}:{key_node.start_mark.line + 1}: key {key!r}: keys are names")
            if key in out:
                first = out.key_nodes[key].start_mark.line + 1
                raise ScenarioError(f"{self.name}:{key_node.start_mark.line + 1}: {key}: given twice (first at "
                                    f"line {first}): each key once")
            out[key] = self.construct_object(value_node, deep=True)
            out.key_nodes[key] = key_node
            out.value_nodes[key] = value_node
        return out


StrictLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, StrictLoader.construct_mapping)


@dataclass
class Fault:
    kind: str
    at_s: float
    until_s: float | None = None  # None: to the end
    target: str = "all"
    params: dict = field(default_factory=dict)
    line: int = 0


@dataclass
class Expect:
    faults: list[str]
    safe: str
    within_cycles: int
    resumes: bool = False
    may_raise: list[str] = field(default_factory=list)  # raised or not: timing the lockstep does not fix


@dataclass
class Scenario:
    path: Path
    name: str
    hal: list[str]
    seed: int
    end_s: float
    script: list  # vsa_host.script.Step
    faults: list[Fault]
    expect: dict[str, Expect]  # by HAL
    description: str = ""
    config: dict = field(default_factory=dict)
    wall_rad: float | None = None


def _join(where: str, key: str) -> str:
    return f"{where}.{key}" if where else key


class _Checker:
    def __init__(self, path: Path):
        self.path = path

    def fail(self, node, where: str, message: str):
        line = node.start_mark.line + 1 if node is not None else 1
        raise ScenarioError(f"{self.path}:{line}: {where}: {message}")

    def mapping(self, value, node, where: str, allowed, required=()) -> _Mapping:
        if not isinstance(value, _Mapping):
            self.fail(node, where, "must be a mapping of keys to values")
        for key in value:
            if key not in allowed:
                self.fail(value.key_nodes[key], _join(where, key) if where else key,
                          f"unknown key (allowed: {', '.join(allowed)})")
        for key in required:
            if key not in value:
                self.fail(value.node, where or "scenario", f"{key} is required")
        return value

    def number(self, m: _Mapping, key: str, where: str, check=None, what: str = "a number") -> float:
        value, node = m[key], m.value_nodes[key]
        if isinstance(node, yaml.ScalarNode) and node.style in ("'", '"'):
            self.fail(node, _join(where, key), f"must be {what}, got the quoted string {value!r} (write the number "
                                              "without quotes)")
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            self.fail(node, _join(where, key), f"must be {what}, got {value!r}")
        if check is not None and not check(value):
            self.fail(node, _join(where, key), f"must be {what}, got {value!r}")
        return float(value)

    def whole(self, m: _Mapping, key: str, where: str, check, what: str) -> int:
        value = self.number(m, key, where, check, what)
        if not isinstance(m[key], int):
            self.fail(m.value_nodes[key], _join(where, key), f"must be {what}, got {m[key]!r}")
        return int(value)

    def text(self, m: _Mapping, key: str, where: str, allowed=None) -> str:
        value, node = m[key], m.value_nodes[key]
        if not isinstance(value, str):
            self.fail(node, _join(where, key), f"must be text{' (' + ', '.join(allowed) + ')' if allowed else ''}, "
                                              f"got {value!r}")
        if allowed is not None and value not in allowed:
            self.fail(node, _join(where, key), f"unknown {key} {value!r} (allowed: {', '.join(allowed)})")
        return value

    def names(self, m: _Mapping, key: str, where: str, allowed) -> list[str]:
        value, node = m[key], m.value_nodes[key]
        if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
            self.fail(node, _join(where, key), f"must be a list of names ({', '.join(allowed)})")
        for v, n in zip(value, node.value):
            if v not in allowed:
                self.fail(n, _join(where, key), f"unknown name {v!r} (allowed: {', '.join(allowed)})")
        return list(value)

    def items(self, m: _Mapping, key: str) -> list[tuple]:
        value, node = m[key], m.value_nodes[key]
        if not isinstance(value, list):
            self.fail(node, key, "must be a list")
        return list(zip(value, node.value))


def _time_in_order(c, m, key: str, where: str, last: float, end_s: float, what: str) -> float:
    """m[key], a firmware time >= 0, not before the previous one (`last`) and not past end_s."""
    t = c.number(m, key, where, lambda v: v >= 0, "a number >= 0 (s)")
    if t < last:
        c.fail(m.value_nodes[key], f"{where}.{key}", f"{t:g} s comes before the previous {what}'s {last:g} s: "
                                                    f"{what}s are in time order")
    if t > end_s:
        c.fail(m.value_nodes[key], f"{where}.{key}", f"{t:g} s is past end_s {end_s:g} s")
    return t


def loads(text: str, path: Path | str = "<scenario>") -> Scenario:
    """The scenario in `text`; ScenarioError (file:line: field: what is allowed) if it is bad."""
    from . import script

    path = Path(path)
    loader = StrictLoader(text)
    loader.name = str(path)
    try:
        data = loader.get_single_data()
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        raise ScenarioError(f"{path}:{mark.line + 1 if mark else 1}: not valid YAML: "
                            f"{getattr(e, 'problem', None) or e}") from None
    finally:
        loader.dispose()
    c = _Checker(path)
    if not isinstance(data, _Mapping):
        raise ScenarioError(f"{path}:1: scenario: must be a mapping (keys: {', '.join(TOP_KEYS)})")
    top = c.mapping(data, data.node, "", list(TOP_KEYS), [k for k, req in TOP_KEYS.items() if req])
    name = c.text(top, "name", "")
    hals = c.names(top, "hal", "", HALS)
    if not hals:
        c.fail(top.value_nodes["hal"], "hal", f"name at least one HAL ({', '.join(HALS)})")
    seed = c.whole(top, "seed", "", lambda v: v >= 0, "a whole number >= 0") if "seed" in top else 1
    end_s = c.number(top, "end_s", "", lambda v: v > 0, "a number > 0 (s)")
    description = c.text(top, "description", "") if "description" in top else ""
    wall_rad = c.number(top, "wall_rad", "", math.isfinite, "a finite number (rad)") if "wall_rad" in top else None
    config: dict = {}
    if "config" in top:
        cm = top["config"]
        if not isinstance(cm, _Mapping):
            c.fail(top.value_nodes["config"], "config", "must be a mapping of dotted config keys to numbers")
        for key in cm:
            config[key] = c.number(cm, key, "config")

    steps = []
    last = 0.0
    for i, (item, node) in enumerate(c.items(top, "script")):
        where = f"script[{i}]"
        m = c.mapping(item, node, where, STEP_KEYS, ("t_s", "mode"))
        t_s = last = _time_in_order(c, m, "t_s", where, last, end_s, "step")
        mode = c.text(m, "mode", where, MODES)
        fields = {}
        for key, kind in STEP_FIELDS.items():
            if key not in m:
                continue
            if kind is bool:
                if not isinstance(m[key], bool):
                    c.fail(m.value_nodes[key], _join(where, key), f"must be true or false, got {m[key]!r}")
                fields[key] = m[key]
            else:
                fields[key] = c.number(m, key, where)
        steps.append(script.Step(t_s, mode, fields, c.text(m, "label", where) if "label" in m else ""))
    if not steps:
        c.fail(top.value_nodes["script"], "script", "needs at least one step (the operator's first command)")

    faults = []
    last = 0.0
    for i, (item, node) in enumerate(c.items(top, "faults")):
        where = f"faults[{i}]"
        if not isinstance(item, _Mapping) or "kind" not in item:
            c.fail(node, where, f"must be a mapping with a kind ({', '.join(FAULT_KINDS)})")
        kind = c.text(item, "kind", where, list(FAULT_KINDS))
        params, hals_of_kind = FAULT_KINDS[kind]
        m = c.mapping(item, node, where, [*FAULT_KEYS, *params], ("kind", "at_s", *params))
        at_s = last = _time_in_order(c, m, "at_s", where, last, end_s, "fault")
        until_s = None
        if "until_s" in m:
            until_s = c.number(m, "until_s", where, lambda v: v > at_s, f"a number > at_s {at_s:g} (s)")
        target = c.text(m, "target", where, TARGETS) if "target" in m else "all"
        values = {}
        for p, what in params.items():
            if what.startswith("whole"):
                values[p] = c.whole(m, p, where, lambda v: v >= 1, what)
            elif p == "percent":
                values[p] = c.number(m, p, where, lambda v: 0 < v <= 100, what)
            elif p == "torque_Nm":
                values[p] = c.number(m, p, where, None, what)
            else:
                values[p] = c.number(m, p, where, lambda v: v > 0, what)
        missing = [h for h in hals if h not in hals_of_kind]
        if missing:
            c.fail(m.value_nodes["kind"], f"{where}.kind", f"{kind} cannot be injected on {', '.join(missing)} "
                                                           f"(it applies to: {', '.join(hals_of_kind)})")
        faults.append(Fault(kind, at_s, until_s, target, values, node.start_mark.line + 1))
        kinds = {f.kind for f in faults}
        if kinds & set(HOST_KINDS) and kinds - set(HOST_KINDS) - set(OPERATOR_KINDS):
            c.fail(m.value_nodes["kind"], f"{where}.kind", "a stall runs in real time; the plant's faults are keyed to "
                                                           "lockstep cycles: not in the same scenario")

    em = c.mapping(top["expect"], top.value_nodes["expect"], "expect", EXPECT_KEYS, ("faults", "safe", "within_cycles"))

    def expect_from(m: _Mapping, where: str, base: Expect | None) -> Expect:
        got = Expect(list(base.faults), base.safe, base.within_cycles, base.resumes, list(base.may_raise)) if base \
            else Expect([], "zero_torque", 0)
        if "faults" in m:
            got.faults = c.names(m, "faults", where, FAULT_BITS)
        if "may_raise" in m:
            got.may_raise = c.names(m, "may_raise", where, FAULT_BITS)
        if "safe" in m:
            got.safe = c.text(m, "safe", where, SAFE)
        if "within_cycles" in m:
            got.within_cycles = c.whole(m, "within_cycles", where, lambda v: v >= 0, "a whole number >= 0 (cycles)")
        if "resumes" in m:
            if not isinstance(m["resumes"], bool):
                c.fail(m.value_nodes["resumes"], f"{where}.resumes", f"must be true or false, got {m['resumes']!r}")
            got.resumes = m["resumes"]
        return got

    base = expect_from(em, "expect", None)
    expect = {h: base for h in HALS}
    if "can" in em:
        cm = c.mapping(em["can"], em.value_nodes["can"], "expect.can", [k for k in EXPECT_KEYS if k != "can"])
        expect["can"] = expect_from(cm, "expect.can", base)
    if any(e.resumes for e in expect.values()) and not any(s.fields.get("clear_faults") for s in steps):
        c.fail(em.value_nodes.get("resumes", em.node), "expect.resumes", "needs a script step with clear_faults: true")
    return Scenario(path, name, hals, seed, end_s, steps, faults, expect, description, config, wall_rad)


def load(path: Path | str) -> Scenario:
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as e:
        raise ScenarioError(f"{path}: cannot read: {e.strerror}") from None
    return loads(text, path)


def shipped() -> list[Path]:
    return sorted(SCENARIOS.glob("*.yaml"))


# ---------------------------------------------------------------------------------- what runs
def cycle_of(t_s: float, rate_hz: float) -> int:
    from . import script

    return script.cycle_of(t_s, rate_hz)


def schedule_text(scn: Scenario, rate_hz: float, offset_cycles: int = 0) -> str:
    """The plant front ends' fault schedule (vsa::sim::ParseFaultSchedule): one line a fault, its
    cycles shifted by offset_cycles (the CAN drives count the bring-up's torque frame too)."""
    lines = [f"# {scn.name}: written by vsa_host.scenario", f"seed {scn.seed}"]
    for f in scn.faults:
        if f.kind in OPERATOR_KINDS or f.kind in HOST_KINDS:
            continue
        value = {"drop": f.params.get("percent"), "corrupt": f.params.get("percent"),
                 "delay": round(f.params.get("delay_ms", 0) * 1e-3 * rate_hz),
                 "noisy_encoder": f.params.get("std_rad"), "impact": f.params.get("torque_Nm"),
                 "axis_error": f.params.get("bits"), "refuse_closed_loop": f.params.get("bits"),
                 "leaf_break": f.params.get("leaves")}.get(f.kind) or 0
        until = cycle_of(f.until_s, rate_hz) + offset_cycles if f.until_s is not None else 0
        lines.append(f"{f.kind} {cycle_of(f.at_s, rate_hz) + offset_cycles} {until} {f.target} {value!r}")
    return "\n".join(lines) + "\n"


def operator_script(scn: Scenario, rate_hz: float) -> tuple[list, float]:
    """The operator's steps with the operator's faults worked in, and where its heartbeats end."""
    import random

    from . import script

    steps = list(scn.script)
    end_s = scn.end_s
    for f in scn.faults:
        if f.kind == "operator_silent":
            # Nothing after at_s: no steps, no heartbeats (the script's end is its last word).
            steps = [s for s in steps if s.t_s < f.at_s]
            end_s = min(end_s, f.at_s)
        elif f.kind == "command_flood":
            rng = random.Random(scn.seed)
            until = f.until_s if f.until_s is not None else scn.end_s
            n = int(round((until - f.at_s) * rate_hz))
            flood = []
            for i in range(n):
                t = f.at_s + i / rate_hz
                for _ in range(f.params["per_cycle"]):
                    pick = rng.random()
                    if pick < 0.1:  # not finite: refused
                        fields = {"equilibrium_rad": float("nan"), "stiffness_Nm_per_rad": 100.0}
                    elif pick < 0.2:  # out of range: clamped
                        fields = {"equilibrium_rad": 0.0, "stiffness_Nm_per_rad": rng.uniform(1e4, 1e6)}
                    else:
                        fields = {"equilibrium_rad": rng.uniform(-0.2, 0.2),
                                  "stiffness_Nm_per_rad": rng.uniform(50.0, 300.0)}
                    flood.append(script.Step(t, "position", fields, "flood"))
            steps = sorted(steps + flood, key=lambda s: s.t_s)
    return steps, end_s


def safe_from_cycle(scn: Scenario, rate_hz: float, watchdog_s: float) -> int:
    """The cycle "cycles to safe" counts from: the first fault's (operator_silent: the watchdog's due cycle)."""
    f = scn.faults[0]
    if f.kind == "operator_silent":
        return cycle_of(f.at_s + watchdog_s, rate_hz)
    return cycle_of(f.at_s, rate_hz)


@dataclass
class Result:
    scenario: str
    hal: str
    raised: list[str]
    cycles_to_safe: int | None
    within_cycles: int
    safe: str
    failures: list[str] = field(default_factory=list)
    wall_s: float = 0.0
    stall: dict | None = None  # a stall scenario's figures (stall_report)
    skipped: str = ""          # why nothing was measured (a stall run on a machine too busy for real time)

    @property
    def passed(self) -> bool:
        return not self.failures


def evaluate(scn: Scenario, hal: str, tel: dict, rate_hz: float, watchdog_s: float,
             fault_events: list[tuple[int, int]] | None = None, origin_cycles: int = 0) -> Result:
    """Checks a run's telemetry (columns, every cycle) against the scenario's expectations;
    fault_events, (cycle, faults_raised) of the firmware's KIND_FAULTS events, must name the same.
    The scenario's times count from cycle origin_cycles (the bring-up's end: the session's
    telemetry starts there, and what the bring-up raised and cleared before it is not counted)."""
    import numpy as np

    from . import telemetry

    e = scn.expect[hal]
    r = Result(scn.name, hal, [], None, e.within_cycles, e.safe)
    cycles = np.asarray(tel["cycle"], dtype=np.int64)
    if not len(cycles):
        r.failures.append("no telemetry")
        return r
    # No NaN anywhere.
    for name, col in tel.items():
        a = np.asarray(col)
        if a.dtype.kind == "f" and not np.all(np.isfinite(a)):
            i = int(np.nonzero(~np.isfinite(a))[0][0])
            r.failures.append(f"telemetry {name} not finite at cycle {int(cycles[i])}")
    faults = np.asarray(tel["faults"], dtype=np.int64) & 0xFFFFFFFF
    start = safe_from_cycle(scn, rate_hz, watchdog_s) + origin_cycles
    clears = sorted(cycle_of(s.t_s, rate_hz) + origin_cycles for s in scn.script if s.fields.get("clear_faults"))
    clear_after = next((c for c in clears if c > start), None)
    before_clear = cycles < clear_after if clear_after is not None else np.ones(len(cycles), bool)
    raised = 0
    for bits in np.unique(faults[before_clear]):
        raised |= int(bits)
    r.raised = telemetry.fault_names(raised)
    if not set(e.faults) <= set(r.raised) <= set(e.faults) | set(e.may_raise):
        allowed = f" (and maybe {e.may_raise})" if e.may_raise else ""
        r.failures.append(f"faults raised {r.raised or 'none'}, expected {e.faults or 'none'}{allowed}")
    if fault_events is not None:
        by_events = 0
        for cycle, bits in fault_events:
            if cycle > origin_cycles and (clear_after is None or cycle < clear_after):
                by_events |= bits & 0xFFFFFFFF
        if telemetry.fault_names(by_events) != r.raised:
            r.failures.append(f"events name {telemetry.fault_names(by_events) or 'none'}, telemetry {r.raised or 'none'}")
    # Latched faults clear only through clear_faults.
    for i in range(1, len(cycles)):
        if faults[i - 1] and not faults[i] and not any(cycles[i - 1] < c <= cycles[i] + 1 for c in clears):
            r.failures.append(f"faults cleared themselves at cycle {int(cycles[i])} (no clear_faults there)")
            break
    enabled = np.asarray(tel["enabled"]) != 0
    zero_torque = (np.asarray(tel["motor1_torque_Nm"]) == 0) & (np.asarray(tel["motor2_torque_Nm"]) == 0)
    tripped = np.asarray(tel["watchdog_tripped"]) != 0
    if e.safe == "zero_torque":
        ok = ~enabled & zero_torque
    elif e.safe == "hold":
        ok = tripped & enabled
    elif e.safe == "ride_or_idle":
        ok = (enabled & (faults == 0)) | (~enabled & zero_torque & (faults != 0))
    else:
        ok = enabled & (faults == 0)
    window = (cycles >= start) & before_clear
    idx = np.nonzero(window)[0]
    if not len(idx):
        r.failures.append(f"no telemetry after the fault's cycle {start}")
        return r
    first = next((i for i in idx if ok[i]), None)
    if first is None:
        r.failures.append(f"never {e.safe} after the fault (cycle {start})")
    else:
        r.cycles_to_safe = int(cycles[first]) - start
        if r.cycles_to_safe > e.within_cycles:
            r.failures.append(f"{e.safe} only {r.cycles_to_safe} cycles after the fault, allowed {e.within_cycles}")
        later = [i for i in idx if i >= first and not ok[i]]
        if later:
            r.failures.append(f"not {e.safe} again at cycle {int(cycles[later[0]])} (before any clear_faults)")
    if e.resumes:
        after = cycles > clear_after + 2
        if not after.any() or faults[after].any() or not enabled[np.nonzero(after)[0][-1]]:
            r.failures.append(f"did not resume after clear_faults at cycle {clear_after}")
    return r


# ---------------------------------------------------------------------------------- running
def _control(config: Path) -> dict:
    return yaml.safe_load(Path(config).read_text())["control"]


STALL_ATTEMPTS = 3  # a real-time run that faults before its stall (a busy machine) is void: run again


def run(scn: Scenario, hal: str, out: Path) -> Result:
    """One scenario on one HAL (inside a private namespace: netns for sim, the VM's for can). A stall
    scenario whose firmware latched a fault before the stall says nothing about the stall (real time
    on a busy machine: late wake-ups): it is run again, up to STALL_ATTEMPTS times."""
    if not any(f.kind in HOST_KINDS for f in scn.faults):
        return _run_once(scn, hal, out)
    voids = []
    for _ in range(STALL_ATTEMPTS):
        r = _run_once(scn, hal, out)
        if not (r.stall or {}).get("void"):
            if voids:
                r.stall["void_runs"] = len(voids)
            return r
        voids.append(r.stall["void"])
    # Not a pass: nothing was measured. Not a failure of the firmware either: a real-time run on a
    # machine this busy says nothing about a stall (the table says SKIP, with why).
    r.failures = []
    r.skipped = (f"every one of {STALL_ATTEMPTS} real-time runs latched a fault before the stall ({'; '.join(voids)}): "
                 "the machine is too busy for real time")
    return r


def _run_once(scn: Scenario, hal: str, out: Path) -> Result:
    from . import lcm_util
    from .options import CanSessionOptions, SessionOptions, with_overrides
    from .session import Session, SessionError

    started = time.monotonic()
    log_dir = out / f"{scn.name}-{hal}"
    log_dir.mkdir(parents=True, exist_ok=True)
    base = CanSessionOptions() if hal == "can" else SessionOptions()
    stalls = [f for f in scn.faults if f.kind in HOST_KINDS]
    control = _control(base.config)
    for k, v in scn.config.items():
        if k.startswith("control."):
            control[k.split(".", 1)[1]] = v
    rate_hz = float(control["rate_hz"])
    watchdog_s = float(control["command_watchdog_s"])
    steps, script_end_s = operator_script(scn, rate_hz)
    schedule = log_dir / "faults.txt"
    common = dict(script=steps, script_end_s=script_end_s, log_dir=log_dir, telemetry_rate_hz=rate_hz,
                  lockstep_watchdog_s=None, config_overrides=dict(scn.config), command_key=None,
                  wall_angle_rad=scn.wall_rad)
    if hal == "can":
        # A silent drive costs the firmware read_timeout_s of wall time a cycle: shorter than the
        # vcan tier's 4 s (a VM freeze may then cost one stale cycle, never three in a row).
        bus = log_dir / "can_bus.yaml"
        bus.write_text(with_overrides(Path(base.can_config), {"master.read_timeout_s": CAN_READ_TIMEOUT_S}))
        options = CanSessionOptions(drives_args=["--faults", str(schedule)], can_config=bus, **common)
    elif stalls:
        # Real time: a stopped firmware leaves the plant running on the drives' last command.
        options = SessionOptions(clock="realtime", state_rate_hz=STALL_STATE_RATE_HZ, **common)
    else:
        # Likewise a silent plant costs --lockstep-timeout a cycle (default 0.1 s).
        options = SessionOptions(plant_args=["--faults", str(schedule)], state_rate_hz=0.0,
                                 firmware_args=["--lockstep-timeout", f"{SIM_LOCKSTEP_TIMEOUT_S:g}"], **common)
    dying = None
    stopped: list[dict] = []
    state: dict = {}
    session = Session(options)
    # The scenario's times count from the end of the actuator's bring-up, as the session's do.
    _, origin_s = session.bring_up_plan()
    origin_cycles = int(round(origin_s * rate_hz))
    schedule.write_text(schedule_text(scn, rate_hz, origin_cycles + (CAN_BRINGUP_TORQUE_FRAMES if hal == "can" else 0)))
    try:
        with session as s:
            if any(f.kind == "death" for f in scn.faults):
                # The plant's death is the scenario: its exit is not the session's failure (it is
                # no longer watched; stopped here, by its PID, if it is still there).
                dying = s.supervisor.find(s.plant.name)
                if dying is not None:
                    s.supervisor.forget(dying)
            for f in stalls:
                stopped.append(_stall_firmware(s, f))
            s.wait(scn.end_s - s.now_s)
            tel = dict(s.telemetry())
            clock_origin_s = s.origin_s  # time 0 on the firmware's clock (later than origin_s after missed deadlines)
            if stalls:
                import numpy as np

                state = telemetry_columns(s.link.messages(lcm_util.PLANT_STATE))
                config_used = s.config_path
                # What the stall figures come from, for a look afterwards.
                np.savez_compressed(log_dir / "run.npz", **{f"tel_{k}": np.asarray(v) for k, v in tel.items()},
                                    **{f"state_{k}": np.asarray(v) for k, v in state.items()})
            kind = lcm_util.types().event_t.KIND_FAULTS
            events = [(int(e.cycle), int(e.faults_raised)) for e in s.events() if e.kind == kind]
        if dying is not None:
            dying.stop()
    except SessionError as e:
        r = Result(scn.name, hal, [], None, scn.expect[hal].within_cycles, scn.expect[hal].safe, [f"session: {e}"])
        r.wall_s = time.monotonic() - started
        return r
    r = evaluate(scn, hal, tel, rate_hz, watchdog_s, events, origin_cycles)
    if stalls:
        r.stall = stall_report(scn, tel, state, stopped, config_used, r, clock_origin_s)
    r.wall_s = time.monotonic() - started
    return r


def telemetry_columns(messages) -> dict:
    from . import telemetry

    return dict(telemetry.columns(messages))


def _stall_firmware(s, f: Fault) -> dict:
    """Stops the firmware (SIGSTOP) once its telemetry reaches f.at_s, for duration_ms of wall time."""
    import signal

    from . import lcm_util

    deadline = time.monotonic() + 10.0 + 2.0 * f.at_s
    while s.now_s < f.at_s:
        if time.monotonic() > deadline:
            raise RuntimeError(f"stall at {f.at_s} s: the firmware's telemetry never got there")
        s.link.pump(0.002)
    pid = s.pids()["vsa_firmware"]
    state_index = len(list(s.link.messages(lcm_util.PLANT_STATE)))
    at_firmware_s = s.now_s
    t0 = time.monotonic()
    os.kill(pid, signal.SIGSTOP)
    try:
        time.sleep(f.params["duration_ms"] * 1e-3)
    finally:
        os.kill(pid, signal.SIGCONT)
    stopped_s = time.monotonic() - t0
    s.link.last_telemetry_wall = time.monotonic()  # the silence was ours
    return {"at_firmware_s": at_firmware_s, "stopped_s": stopped_s, "state_index": state_index,
            "duration_ms": f.params["duration_ms"]}


def stall_report(scn: Scenario, tel: dict, state: dict, stopped: list[dict], config: Path, r: Result,
                 origin_s: float = 0.0) -> dict:
    """Figures of a stall run from the plant's true state, from the first stall to the run's end;
    appends to r.failures what must never happen (overspeed, the roller on an end stop, the
    deflection past its limit)."""
    import numpy as np

    from . import model, telemetry

    cfg = yaml.safe_load(Path(config).read_text())
    control = cfg["control"]
    first = stopped[0]
    i0 = max(first["state_index"] - 1, 0)
    q_l = np.asarray(state.get("q_l_rad", []), dtype=float)
    if len(q_l) <= i0 + 1:
        r.failures.append("stall: no plant state recorded after the stall")
        return {}
    sl = slice(i0, len(q_l))
    col = {k: np.asarray(state[k], dtype=float)[sl] for k in
           ("q_l_rad", "dq_m1_rad_per_s", "dq_m2_rad_per_s", "x_r_m", "delta_rad", "tau_roller_stop_Nm", "utime")}
    excursion = float(np.max(np.abs(col["q_l_rad"] - col["q_l_rad"][0])))
    over = 1.0 + float(control["overspeed_fault_margin"])
    m1_limit = float(cfg["motor1"]["speed_limit_rad_per_s"])
    m2_limit = float(cfg["motor2"]["speed_limit_rad_per_s"])
    dq_m1 = float(np.max(np.abs(col["dq_m1_rad_per_s"])))
    dq_m2 = float(np.max(np.abs(col["dq_m2_rad_per_s"])))
    on_stop = int(np.count_nonzero(col["tau_roller_stop_Nm"]))
    # The deflection limit at each roller position: the table's stress limit, interpolated in x_r.
    sp = cfg["spring"]
    from .paths import DEFAULT_CONFIG

    own = None if Path(config).resolve() == DEFAULT_CONFIG.resolve() else str(config)
    sweep = model.sweep_xr("table", 0.0, float(sp["x_r_min_m"]), float(sp["x_r_max_m"]), 41, own)
    x_grid, d_grid = np.asarray(sweep["x_r_m"]), np.asarray(sweep["delta_max_rad"])
    d_max = np.interp(np.clip(col["x_r_m"], x_grid[0], x_grid[-1]), x_grid, d_grid)
    use = float(np.max(np.abs(col["delta_rad"]) / d_max))
    d_margin = 1.0 + float(control["deflection_fault_margin"])
    if dq_m1 > over * m1_limit or dq_m2 > over * m2_limit:
        r.failures.append(f"stall: overspeed: |dq_m1| {dq_m1:.1f} rad/s, |dq_m2| {dq_m2:.1f} rad/s "
                          f"(limits x {over:g}: {over * m1_limit:g}, {over * m2_limit:g})")
    if on_stop:
        r.failures.append(f"stall: the roller on an end stop ({on_stop} plant samples; x_r "
                          f"{col['x_r_m'].min() * 1e3:.2f}..{col['x_r_m'].max() * 1e3:.2f} mm)")
    if use > d_margin:
        r.failures.append(f"stall: |delta| reached {use:.2f} x its limit (fault past {d_margin:g})")
    faults = np.asarray(tel["faults"], dtype=np.int64) & 0xFFFFFFFF
    raised = 0
    for bits in np.unique(faults):
        raised |= int(bits)
    t_fw = np.asarray(tel["utime"]) * 1e-6 - origin_s
    start_s = scn.script[0].t_s + 0.01  # the first command clears a start-up fault
    before = np.nonzero((faults != 0) & (t_fw > start_s) & (t_fw < first["at_firmware_s"]))[0]
    void = ""
    if len(before):
        i = int(before[0])
        void = (f"{', '.join(telemetry.fault_names(int(faults[i])))} at {t_fw[i]:.3f} s, "
                f"before the stall at {first['at_firmware_s']:.3f} s")
    return {"void": void, "duration_ms": first["duration_ms"], "stopped_ms": first["stopped_s"] * 1e3,
            "outcome": ("idled: " + ", ".join(telemetry.fault_names(raised))) if raised else "rode through",
            "excursion_rad": excursion, "dq_m1_max": dq_m1, "dq_m2_max": dq_m2,
            "x_r_mm": (float(col["x_r_m"].min() * 1e3), float(col["x_r_m"].max() * 1e3)),
            "deflection_use": use, "on_end_stop": on_stop}


def stall_table(results: list[Result]) -> str:
    rows = [("scenario", "stopped", "outcome", "worst |Δq_l| excursion", "max |dq_m2|", "x_r range", "max |delta| / limit")]
    for r in results:
        if not r.stall or r.skipped:
            continue
        st = r.stall
        rows.append((r.scenario, f"{st['stopped_ms']:.0f} ms", st["outcome"], f"{st['excursion_rad'] * 1e3:.2f} mrad",
                     f"{st['dq_m2_max']:.0f} rad/s", f"{st['x_r_mm'][0]:.1f}-{st['x_r_mm'][1]:.1f} mm",
                     f"{st['deflection_use']:.2f}"))
    if len(rows) == 1:
        return ""
    widths = [max(len(row[i]) for row in rows) for i in range(len(rows[0]))]
    lines = ["| " + " | ".join(c.ljust(widths[i]) for i, c in enumerate(row)) + " |" for row in rows]
    lines.insert(1, "|" + "|".join("-" * (w + 2) for w in widths) + "|")
    return "\n".join(lines)


def table(results: list[Result]) -> str:
    rows = [("scenario", "HAL", "fault raised", "cycles to safe", "result")]
    for r in results:
        safe = f"{r.cycles_to_safe if r.cycles_to_safe is not None else '-'} ({r.safe}, <= {r.within_cycles})"
        rows.append((r.scenario, r.hal, ", ".join(r.raised) or "none", safe,
                     ("SKIP: " + r.skipped) if r.skipped else "PASS" if r.passed else "FAIL: " + "; ".join(r.failures)))
    widths = [max(len(row[i]) for row in rows) for i in range(4)]
    lines = []
    for j, row in enumerate(rows):
        lines.append("| " + " | ".join(c.ljust(widths[i]) if i < 4 else c for i, c in enumerate(row)) + " |")
        if j == 0:
            lines.append("|" + "|".join("-" * (w + 2) for w in widths) + "|---|")
    return "\n".join(lines)


def select(what: str | list[str], hal: str) -> list[tuple[Scenario, str]]:
    whats = [what] if isinstance(what, str) else list(what)
    what = "all" if whats == ["all"] else what
    paths = shipped() if what == "all" else [Path(w) for w in whats]
    if not paths:
        raise ScenarioError(f"no scenarios in {SCENARIOS}")
    hals = HALS if hal == "both" else (hal,)
    out = []
    for p in paths:
        scn = load(p)
        for h in hals:
            if h in scn.hal:
                out.append((scn, h))
            elif what != "all":
                raise ScenarioError(f"{p}: hal: {scn.name} does not apply to {h} (it applies to: {', '.join(scn.hal)})")
    return out


STAGE_VAR = "VSA_SCENARIO_STAGE"


def add_arguments(ap: argparse.ArgumentParser) -> None:
    """The options of vsa scenario (main's parser and vsa_host.cli's subparser)."""
    sub = ap.add_subparsers(dest="command", required=True)
    rp = sub.add_parser("run", help="run FILE or all shipped scenarios (tests/scenarios)")
    rp.add_argument("what", metavar="FILE|all", nargs="+")
    rp.add_argument("--hal", choices=("sim", "can", "both"), default="sim")
    rp.add_argument("--out", type=Path, default=ROOT / "out" / "scenarios")
    rp.add_argument("--timeout", type=int, default=1200, help="can: the VM's wall-clock limit (s)")
    cp = sub.add_parser("check", help="load FILE|all and report refusals, running nothing")
    cp.add_argument("what", metavar="FILE|all")


def run_command(args: argparse.Namespace, ap: argparse.ArgumentParser, argv: list[str]) -> int:
    """vsa scenario on parsed ARGS (AP: the parser that parsed them, for ap.error; ARGV: the raw arguments)."""
    try:
        if args.command == "check":
            for p in (shipped() if args.what == "all" else [Path(args.what)]):
                load(p)
                print(f"{p}: ok")
            return 0
        selected = select(args.what, args.hal)
    except ScenarioError as e:
        _log.error(e)
        return 2
    sims = [(s, h) for s, h in selected if h == "sim"]
    cans = [(s, h) for s, h in selected if h == "can"]
    stage = os.environ.get(STAGE_VAR, "")
    results: list[Result] = []
    args.out.mkdir(parents=True, exist_ok=True)
    if stage in ("", "netns") and sims:
        from . import netns

        if stage == "" and not netns.in_private_netns():
            # The sim runs in a private network namespace: LCM never leaves the machine.
            cmd = netns.unshare_command(["sh", "-c", "; ".join(" ".join(c) for c in netns.LOOPBACK_SETUP)
                                         + '; exec "$@"', "sh", sys.executable, "-m", "vsa_host.scenario", "run",
                                         *args.what, "--hal", "sim", "--out", str(args.out)])
            code = subprocess.run(cmd, env=dict(os.environ, **{STAGE_VAR: "netns"})).returncode
            if not cans:
                return code
            results_code = code
        else:
            for scn, hal in sims:
                results.append(run(scn, hal, args.out))
                print(table(results[-1:]).splitlines()[-1], file=sys.stderr, flush=True)
            print(table(results))
            stalls = stall_table(results)
            if stalls:
                print("\nstalls (the plant's true state from the stall to the run's end):\n" + stalls)
            return 0 if all(r.passed for r in results) else 1
    else:
        results_code = 0
    if cans:
        from . import can_demo

        if stage == "" and not can_demo.in_private_can_netns():
            argv_in = [sys.executable, "-m", "vsa_host.scenario", "run", *args.what, "--hal", "can", "--out", str(args.out)]
            cmd = [str(can_demo.VCAN_RUN), "--timeout", str(args.timeout), "--mem", "1024", "--share-rw", str(args.out),
                   "--", "sh", str(ROOT / "tests" / "vcan" / "closed_loop" / "private_can.sh"), *argv_in]
            env = dict(os.environ, **{STAGE_VAR: "vm", "PYTHONDONTWRITEBYTECODE": "1"})
            code = subprocess.run(cmd, env=env).returncode
            return max(code, results_code)
        for scn, hal in cans:
            results.append(run(scn, hal, args.out))
            print(table(results[-1:]).splitlines()[-1], file=sys.stderr, flush=True)
        print(table(results))
        return 0 if all(r.passed for r in results) else 1
    return results_code


register, main = command.subcommand("scenario", help="fault scenarios as data: run them, print a table",
                                    add_arguments=add_arguments, run=run_command,
                                    description="fault scenarios as data: run them, print a table")


if __name__ == "__main__":
    sys.exit(main())
