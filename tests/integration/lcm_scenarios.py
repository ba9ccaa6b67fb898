#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Multi-process integration tests: vsa_firmware and vsa_sim_plant over LCM.

Each scenario runs in a private network namespace of its own (unshare -n, multicast on lo), so
nothing leaves the host and parallel scenarios cannot hear each other. Waiting is bounded polling
on LCM; nothing asserts wall-clock timing.

    tests/integration/lcm_scenarios.py --scenario step_deterministic   (ctest -L integration)
"""
from __future__ import annotations

import argparse
import ctypes
import math
import os
import random
import re
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from vsa_host import lcm_link, lcm_util, metrics, netns, telemetry
from vsa_host.paths import BUILD, ROOT

FIRMWARE = BUILD / "firmware" / "app" / "vsa_firmware"
PLANT = BUILD / "sim_plant" / "lcm_server" / "vsa_sim_plant"
CONFIG = ROOT / "config" / "default_actuator.yaml"
SIM_CONFIG = ROOT / "config" / "sim_plant.yaml"

T = None  # vsa_lcm, once imported
SKIP = 77


def _die_with_parent() -> None:
    """In a child: SIGTERM when the test process dies, however it dies (no orphaned plants)."""
    PR_SET_PDEATHSIG = 1
    ctypes.CDLL("libc.so.6", use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGTERM)


class Rig:
    """The plant and the firmware as child processes, and a recorder of what they publish."""

    def __init__(self, workdir: Path):
        self.workdir = workdir
        self.procs: dict[str, subprocess.Popen] = {}
        self.killed: set[str] = set()
        self.lc = lcm_util.open_lcm()
        self.rec = lcm_util.Recorder(self.lc, [lcm_util.TELEMETRY, lcm_util.EVENTS])
        self.sequence = 0

    # -- processes
    def start(self, name: str, argv: list[str]) -> subprocess.Popen:
        self.workdir.mkdir(parents=True, exist_ok=True)
        log = open(self.workdir / f"{name}.log", "w")
        proc = subprocess.Popen([str(a) for a in argv], stdout=log, stderr=subprocess.STDOUT,
                                preexec_fn=_die_with_parent)
        self.procs[name] = proc
        return proc

    def start_plant(self, clock: str = "lockstep", *extra, sim_config: Path = SIM_CONFIG) -> None:
        self.start("plant", [PLANT, "--config", CONFIG, "--sim-config", sim_config, "--clock", clock, *extra])

    def start_firmware(self, *extra, config: Path = CONFIG) -> None:
        self.start("firmware", [FIRMWARE, "--config", config, *extra])

    def log(self, name: str) -> str:
        return (self.workdir / f"{name}.log").read_text()

    def kill(self, name: str, sig: int = signal.SIGKILL) -> None:
        self.killed.add(name)
        proc = self.procs[name]
        if proc.poll() is None:
            os.kill(proc.pid, sig)
        proc.wait(timeout=10)

    def close(self) -> None:
        for name, proc in self.procs.items():
            if proc.poll() is None:
                os.kill(proc.pid, signal.SIGTERM)
                try:
                    proc.wait(timeout=5)
                except subprocess.TimeoutExpired:
                    os.kill(proc.pid, signal.SIGKILL)
                    proc.wait()
        self.rec.close()

    def wait(self, condition, timeout_s: float, what: str) -> None:
        """Bounded polling on LCM until condition(); fails at once if a child process died."""

        def done():
            for name, proc in self.procs.items():
                if name not in self.killed and proc.poll() is not None:
                    raise AssertionError(f"{name} exited {proc.returncode} while waiting for {what}:\n"
                                         f"{self.log(name)}")
            return condition()

        self.rec.wait_until(done, timeout_s, what)

    # -- traffic
    @property
    def telemetry(self) -> list:
        return self.rec.messages[lcm_util.TELEMETRY]

    @property
    def events(self) -> list:
        return self.rec.messages[lcm_util.EVENTS]

    def send(self, mode: int, sequence: int | None = None, **fields) -> int:
        if sequence is None:
            self.sequence += 1
            sequence = self.sequence
        self.lc.publish(lcm_util.COMMAND, lcm_util.command(sequence, mode, **fields).encode())
        return sequence

    def send_signed(self, key: bytes, sequence: int, **fields) -> int:
        """A signed position command (stiffness STIFFNESS unless given)."""
        fields.setdefault("stiffness_Nm_per_rad", STIFFNESS)
        self.lc.publish(lcm_util.COMMAND, lcm_util.command(sequence, T.actuator_command_t.MODE_POSITION, key=key,
                                                           **fields).encode())
        return sequence

    def wait_for_telemetry(self, timeout_s: float = 20.0) -> None:
        self.wait(lambda: len(self.telemetry) > 0, timeout_s, "the firmware's first telemetry")

    def bring_up(self, timeout_s: float = 30.0) -> int:
        """The shipped actuator's bring-up, as vsa_host.session runs it: zero (clearing what the
        plant's encoder offsets latched), the homing the firmware starts by itself, zero; returns
        the cycle of the last zero (from the next one on, nothing is latched)."""
        zero = T.actuator_command_t.MODE_ZERO
        self.wait_command_event(self.send(zero, clear_faults=True))
        self.wait(lambda: self.telemetry[-1].homed and self.telemetry[-1].mode != T.actuator_command_t.MODE_HOME,
                  timeout_s, "the end of homing")
        event = self.wait_command_event(self.send(zero))
        check(event.command_reason == T.telemetry_t.REASON_ACCEPTED, f"bring-up: the zero refused, reason "
              f"{event.command_reason}")
        self.ready_cycle = event.cycle
        return event.cycle

    @property
    def ready_telemetry(self) -> list:
        """Telemetry after the bring-up."""
        return [m for m in self.telemetry if m.cycle > getattr(self, "ready_cycle", -1)]

    def wait_command_event(self, sequence: int, timeout_s: float = 10.0):
        found = []

        def seen():
            found[:] = [e for e in self.events
                        if e.kind == T.event_t.KIND_COMMAND and e.command_sequence == sequence]
            return bool(found)

        self.wait(seen, timeout_s, f"the event of command {sequence}")
        return found[0]

    def wait_cycle(self, cycle: int, timeout_s: float = 30.0) -> None:
        self.wait(lambda: self.telemetry and self.telemetry[-1].cycle >= cycle, timeout_s,
                  f"telemetry of cycle {cycle}")

    def by_cycle(self) -> dict:
        return {m.cycle: m for m in self.telemetry}


def udp_receive_errors() -> str:
    """This namespace's UDP drops (full receive buffers): what explains lost messages."""
    lines = [line.split() for line in open("/proc/self/net/snmp") if line.startswith("Udp:")]
    stats = dict(zip(lines[0][1:], lines[1][1:]))
    return f"UDP in this namespace: {stats.get('RcvbufErrors')} receive-buffer drops, {stats.get('InErrors')} in-errors"


def check(condition: bool, message: str) -> None:
    if not condition:
        raise AssertionError(message)


# An actuator that needs no bring-up, for the scenarios about the link rather than the actuator
# (determinism to the last bit from rest, signed commands only, two actuators on one bus): the
# screw encoder absolute and the firmware told so, motor 1 and the link reading true.
NO_BRING_UP = {"homing.required": 0, "homing.at_startup": 0}
NO_BRING_UP_PLANT = {"sensors.motor2_encoder_absolute": 1, "sensors.encoder_offset_seed": 0}


def no_bring_up_pair(workdir: Path, config: Path = CONFIG) -> tuple[Path, Path]:
    """(actuator config, sim config) copies in workdir for a pair that starts ready."""
    from vsa_host.options import with_overrides

    workdir.mkdir(parents=True, exist_ok=True)
    actuator, sim = workdir / "ready_actuator.yaml", workdir / "ready_sim.yaml"
    actuator.write_text(with_overrides(config, NO_BRING_UP))
    sim.write_text(with_overrides(SIM_CONFIG, NO_BRING_UP_PLANT))
    return actuator, sim


def lockstep_rig(workdir: Path, *firmware_extra, config: Path = CONFIG) -> Rig:
    rig = Rig(workdir)
    try:
        rig.start_plant("lockstep")
        rig.start_firmware("--lockstep", *firmware_extra, config=config)
        rig.wait_for_telemetry()
        rig.bring_up()
    except BaseException:
        rig.close()
        raise
    return rig


# ------------------------------------------------------------------ scenarios

STEP_RAD = 0.5
STIFFNESS = 200.0
# The closed-loop tier's step test (tests/closed_loop/step_response_test.cpp), across processes:
# enable at the stiffness, 0.4 s later step the equilibrium by 0.5 rad; the plant's true link
# angle settles to 2 % of the step within 0.5 s with at most 10 % overshoot, at the softest and
# the stiffest setting.
STEP_STIFFNESSES = (22.0, 1070.0)
STATE_FIELDS = ("q_m1_rad", "dq_m1_rad_per_s", "q_m2_rad", "q_l_rad", "dq_l_rad_per_s", "x_r_m", "k_Nm_per_rad",
                "tau_spring_Nm", "motor1_torque_Nm", "motor2_torque_Nm")
TELEMETRY_FIELDS = ("mode", "faults", "health", "q_l_rad", "x_r_m", "k_Nm_per_rad", "equilibrium_ref_rad", "x_r_ref_m",
                    "motor1_torque_Nm", "motor2_torque_Nm", "motor1_energy_J", "motor2_energy_J")


def step_response(workdir: Path, k: float, enable_first: bool) -> list[tuple]:
    """A 0.5 rad step at stiffness k; the trace from the cycle the step command was taken.

    enable_first: as the closed-loop test, enable at k and step 0.4 s later (when the step
    command arrives depends on the machine's pace, so the state it meets does too, in its last
    digits). Otherwise the step is the first command, from rest: every run is then the same to
    the last bit.
    """
    rig = Rig(workdir)
    rig.rec.close()
    rig.rec = lcm_util.Recorder(rig.lc, [lcm_util.TELEMETRY, lcm_util.EVENTS, lcm_util.PLANT_STATE])
    # From rest to the last bit: no bring-up, whose commands land on the wall clock's cycles.
    config, sim = no_bring_up_pair(workdir) if not enable_first else (CONFIG, SIM_CONFIG)
    try:
        rig.start_plant("lockstep", "--state-rate-hz", "1000", sim_config=sim)
        rig.start_firmware("--lockstep", config=config)
        rig.wait_for_telemetry()
        if enable_first:
            rig.bring_up()
        accepted = (T.telemetry_t.REASON_ACCEPTED, T.telemetry_t.REASON_STIFFNESS_OUT_OF_RANGE)
        if enable_first:
            enable = rig.wait_command_event(rig.send(T.actuator_command_t.MODE_POSITION, equilibrium_rad=0.0,
                                                     stiffness_Nm_per_rad=k))
            check(enable.command_reason in accepted, f"k={k}: enabling refused, reason {enable.command_reason}")
            rig.wait_cycle(enable.cycle + 400)
        event = rig.wait_command_event(rig.send(T.actuator_command_t.MODE_POSITION, equilibrium_rad=STEP_RAD,
                                                stiffness_Nm_per_rad=k))
        check(event.command_reason in accepted, f"k={k}: the step was refused, reason {event.command_reason}")
        c0 = event.cycle
        states = rig.rec.messages[lcm_util.PLANT_STATE]
        rig.wait(lambda: states and states[-1].cycle >= c0 + 1000, 30.0, f"the plant state of cycle {c0 + 1000}")
        rig.wait_cycle(c0 + 1000)  # telemetry comes from the publisher thread: it may trail the plant
        truth = {m.cycle: m for m in states}
        missing = [c for c in range(c0, c0 + 1001) if c not in truth]
        check(not missing, f"k={k}: {len(missing)} plant states lost, first at cycle {missing[:1]}")
        # vsa_host.metrics' definition, 2 % of the step, over the cycles after the command's.
        cycles = range(c0 + 1, c0 + 1001)
        r = metrics.step_response([(c - c0) * 1e-3 for c in cycles], [truth[c].q_l_rad for c in cycles], 0.0, STEP_RAD,
                                  tol=0.02)
        end = truth[c0 + 1000]
        how = "enabled 0.4 s before" if enable_first else "from rest"
        settled = f"{r.settle_s:.3f} s" if r.settle_s is not None else "never"
        print(f"step k={k:g} ({how}): settled in {settled}, overshoot {100 * r.overshoot:.2f} %, "
              f"q_m1 {end.q_m1_rad:.4f} rad, q_l {end.q_l_rad:.4f} rad, k {end.k_Nm_per_rad:.1f} N m/rad")
        check(r.settle_s is not None, f"k={k}: never settled")
        check(r.settle_s <= 0.5, f"k={k}: settled in {settled} > 0.5 s")
        check(r.overshoot <= 0.10, f"k={k}: overshoot {100 * r.overshoot:.2f} % > 10 %")
        check(abs(end.q_m1_rad - STEP_RAD) < 0.002 and abs(end.q_l_rad - STEP_RAD) < 0.002,
              f"k={k}: ended at q_m1 {end.q_m1_rad:.4f}, q_l {end.q_l_rad:.4f} rad, not on the equilibrium")
        check(all(m.faults == 0 for m in rig.ready_telemetry), f"k={k}: a fault was raised")
        trace = [tuple(getattr(truth[c], f) for f in STATE_FIELDS) for c in range(c0, c0 + 1001)]
        cycles = rig.by_cycle()
        lost = [c for c in range(c0, c0 + 1001) if c not in cycles]
        check(not lost, f"k={k}: {len(lost)} telemetry samples lost, first at cycle {lost[:1]}")
        return trace + [tuple(getattr(cycles[c], f) for f in TELEMETRY_FIELDS) for c in range(c0, c0 + 1001)]
    finally:
        rig.close()


def scenario_step_deterministic(workdir: Path) -> None:
    for k in STEP_STIFFNESSES:
        step_response(workdir / f"k{k:g}_enabled", k, enable_first=True)
        first = step_response(workdir / f"k{k:g}_run1", k, enable_first=False)
        second = step_response(workdir / f"k{k:g}_run2", k, enable_first=False)
        check(len(first) == len(second), f"k={k}: traces of {len(first)} and {len(second)} samples")
        for i, (a, b) in enumerate(zip(first, second)):
            check(a == b, f"k={k}: the two runs differ at sample {i}: {a} vs {b}")
        print(f"step k={k:g}: two runs from rest identical over {len(first)} samples "
              "(true state and telemetry, each cycle)")


def scenario_plant_killed(workdir: Path) -> None:
    rig = lockstep_rig(workdir, "--lockstep-timeout", "0.1")
    try:
        seq = rig.send(T.actuator_command_t.MODE_POSITION, equilibrium_rad=0.3, stiffness_Nm_per_rad=STIFFNESS)
        c0 = rig.wait_command_event(seq).cycle
        rig.wait_cycle(c0 + 300)
        rig.kill("plant")
        stale = T.telemetry_t.HEALTH_FEEDBACK_STALE
        timeout_bit = T.telemetry_t.FAULT_FEEDBACK_TIMEOUT
        rig.wait(lambda: rig.telemetry[-1].faults & timeout_bit, 30.0, "the feedback-timeout fault")
        cycles = rig.by_cycle()
        fault_cycle = min(c for c, m in cycles.items() if m.faults & timeout_bit)
        last_fresh = max(c for c, m in cycles.items() if c < fault_cycle and not m.health & stale)
        faulted = cycles[fault_cycle]
        print(f"plant_killed: last fresh feedback cycle {last_fresh}, fault in cycle {fault_cycle} "
              f"(+{fault_cycle - last_fresh}), torques {faulted.motor1_torque_Nm} / {faulted.motor2_torque_Nm}")
        check(fault_cycle - last_fresh <= 3, f"fault {fault_cycle - last_fresh} cycles after the last feedback (> 3)")
        check(faulted.motor1_torque_Nm == 0.0 and faulted.motor2_torque_Nm == 0.0,
              f"torques not zero in the fault cycle: {faulted.motor1_torque_Nm}, {faulted.motor2_torque_Nm}")
        check(not faulted.enabled, "drives still enabled in the fault cycle")
        check(faulted.mode == T.actuator_command_t.MODE_IDLE, f"mode {faulted.mode} in the fault cycle, not idle")
        rig.wait(lambda: any(e.kind == T.event_t.KIND_FAULTS and e.faults_raised & timeout_bit
                                       and e.cycle == fault_cycle for e in rig.events), 10.0,
                           "the fault event of the fault cycle")
        rig.wait_cycle(fault_cycle + 2)  # the loop keeps running, still without a plant
        check(all(m.motor1_torque_Nm == 0.0 and m.motor2_torque_Nm == 0.0
                  for m in rig.telemetry if m.cycle >= fault_cycle), "torque commanded after the fault")
    finally:
        rig.close()


def scenario_watchdog(workdir: Path) -> None:
    rig = lockstep_rig(workdir)
    try:
        seq = rig.send(T.actuator_command_t.MODE_POSITION, equilibrium_rad=0.2, stiffness_Nm_per_rad=STIFFNESS)
        c0 = rig.wait_command_event(seq).cycle
        rig.wait(lambda: rig.telemetry[-1].watchdog_tripped, 30.0, "the command watchdog")
        tripped = min(m.cycle for m in rig.telemetry if m.watchdog_tripped)
        rig.wait_cycle(tripped + 200)
        cycles = rig.by_cycle()
        after = [cycles[c] for c in range(tripped, tripped + 201) if c in cycles]
        print(f"watchdog: command in cycle {c0}, tripped in cycle {tripped} (+{tripped - c0}), "
              f"mode {after[-1].mode}, q_l {after[-1].q_l_rad:.4f} rad")
        check(495 <= tripped - c0 <= 505, f"tripped {tripped - c0} cycles after the command, not ~500 (0.5 s)")
        check(all(m.mode == T.actuator_command_t.MODE_HOLD for m in after), "not holding after the watchdog")
        check(all(m.enabled and m.faults == 0 for m in after), "drives off or faulted while holding")
        check(all(abs(m.q_l_rad - 0.2) < 0.01 for m in after), "the link did not hold its equilibrium")
    finally:
        rig.close()


def scenario_bad_commands(workdir: Path) -> None:
    # A long watchdog: in lockstep 0.5 s pass in well under a second of wall time, and after a
    # trip any sequence starts a new session (no stale refusal to see).
    config = workdir / "long_watchdog.yaml"
    text = re.sub(r"(?m)^(\s*command_watchdog_s:).*$", r"\1 60.0", CONFIG.read_text())
    config.write_text(text)
    rig = lockstep_rig(workdir, config=config)
    try:
        m = T.actuator_command_t
        r = T.telemetry_t
        good = rig.send(m.MODE_POSITION, sequence=10, equilibrium_rad=0.1, stiffness_Nm_per_rad=STIFFNESS)
        check(rig.wait_command_event(good).command_reason == r.REASON_ACCEPTED, "the valid command was refused")
        cases = [
            ("NaN stiffness", dict(sequence=11, mode=m.MODE_POSITION, equilibrium_rad=0.1,
                                   stiffness_Nm_per_rad=math.nan), r.REASON_NOT_FINITE),
            ("unknown mode 99", dict(sequence=12, mode=99, equilibrium_rad=0.1, stiffness_Nm_per_rad=STIFFNESS),
             r.REASON_UNKNOWN_MODE),
            ("stale sequence 5", dict(sequence=5, mode=m.MODE_POSITION, equilibrium_rad=0.3,
                                      stiffness_Nm_per_rad=STIFFNESS), r.REASON_STALE_SEQUENCE),
            ("infinite equilibrium", dict(sequence=13, mode=m.MODE_POSITION, equilibrium_rad=math.inf,
                                          stiffness_Nm_per_rad=STIFFNESS), r.REASON_NOT_FINITE),
        ]
        for name, fields, reason in cases:
            refused_before = rig.telemetry[-1].commands_refused
            seq = fields.pop("sequence")
            mode = fields.pop("mode")
            rig.send(mode, sequence=seq, **fields)
            event = rig.wait_command_event(seq)
            check(event.command_reason == reason, f"{name}: reason {event.command_reason}, expected {reason}")
            rig.wait_cycle(event.cycle + 5)  # the loop keeps running
            after = rig.by_cycle()[event.cycle]
            check(after.last_command_reason == reason,
                  f"{name}: telemetry says reason {after.last_command_reason}, expected {reason}")
            check(after.commands_refused == refused_before + 1,
                  f"{name}: commands_refused {after.commands_refused}, expected {refused_before + 1}")
            latest = rig.telemetry[-1]
            check(latest.mode == m.MODE_POSITION and latest.faults == 0,
                  f"{name}: mode {latest.mode}, faults {latest.faults:#x} after the refusal")
            print(f"bad_commands: {name}: refused with reason {reason} in cycle {event.cycle}")
        final = rig.telemetry[-1]
        check(final.equilibrium_target_rad == 0.1,
              f"a refused command moved the target to {final.equilibrium_target_rad}")
    finally:
        rig.close()


def run(argv: list, timeout_s: float = 30.0) -> subprocess.CompletedProcess:
    return subprocess.run([str(a) for a in argv], capture_output=True, text=True, timeout=timeout_s)


def scenario_cli_refusals(workdir: Path) -> None:
    bad = workdir / "bad.yaml"
    bad.write_text(re.sub(r"(?m)^(\s*length_m:).*$", r"\1 -0.06", CONFIG.read_text(), count=1))
    other_spring = workdir / "other_spring.yaml"
    other_spring.write_text(re.sub(r"(?m)^(\s*width_m:).*$", r"\1 0.012", CONFIG.read_text(), count=1))
    cases = [
        ("firmware without --config", [FIRMWARE], 2, "--config"),
        ("firmware with a bad config", [FIRMWARE, "--config", bad], 2, "spring.length_m"),
        ("firmware with another spring", [FIRMWARE, "--config", other_spring], 2, "spring"),
        ("firmware telemetry rate", [FIRMWARE, "--config", CONFIG, "--telemetry-rate-hz", "300"], 2, "telemetry rate"),
        ("firmware unknown backend", [FIRMWARE, "--config", CONFIG, "--hal", "nope"], 2, "allowed: sim"),
        ("firmware unknown option", [FIRMWARE, "--config", CONFIG, "--fast"], 2, "unknown option"),
        ("firmware without a plant", [FIRMWARE, "--config", CONFIG, "--lockstep", "--start-timeout", "0.2"], 1,
         "no feedback from the plant"),
        ("plant with a bad clock", [PLANT, "--config", CONFIG, "--sim-config", SIM_CONFIG, "--clock", "fast"], 2,
         "--clock"),
        ("plant with a bad config", [PLANT, "--config", bad, "--sim-config", SIM_CONFIG], 2, "spring.length_m"),
        ("plant without --sim-config", [PLANT, "--config", CONFIG], 2, "--sim-config"),
    ]
    for name, argv, code, needle in cases:
        done = run(argv)
        print(f"cli_refusals: {name}: exit {done.returncode}: {done.stderr.strip().splitlines()[0]}")
        check(done.returncode == code, f"{name}: exit {done.returncode}, expected {code}\n{done.stderr}")
        check(needle in done.stderr, f"{name}: the message does not name {needle!r}:\n{done.stderr}")


def scenario_realtime_shutdown(workdir: Path) -> None:
    """Real-time clocks on both sides; SIGTERM ends both cleanly. Behaviour only, no timing."""
    rig = Rig(workdir)
    try:
        rig.start_plant("realtime")
        rig.start_firmware("--telemetry-rate-hz", "100")
        rig.wait_for_telemetry()
        seq = rig.send(T.actuator_command_t.MODE_POSITION, equilibrium_rad=0.2, stiffness_Nm_per_rad=STIFFNESS)
        rig.wait_command_event(seq)
        first = rig.telemetry[-1].cycle
        rig.wait_cycle(first + 50)  # it keeps running at its own pace
        for name in ("firmware", "plant"):
            os.kill(rig.procs[name].pid, signal.SIGTERM)
            code = rig.procs[name].wait(timeout=10)
            check(code == 0, f"{name} exited {code} on SIGTERM:\n{rig.log(name)}")
            check("stopped after" in rig.log(name), f"{name} printed no summary:\n{rig.log(name)}")
        print("realtime_shutdown: " + rig.log("firmware").strip().splitlines()[-1])
    finally:
        rig.close()


PROBE_MESSAGES = 2000
PROBE_SEED = 20261218
PROBE_BATCH = 50


def _refusal_counts(t) -> dict[str, int]:
    return {"undecodable": t.commands_undecodable, "unsigned": t.commands_unsigned, "bad_tag": t.commands_bad_tag,
            "replayed": t.commands_replayed, "expired": t.commands_expired,
            "sequence_out_of_range": t.commands_sequence_out_of_range}


def _probe_messages(rng: random.Random, key: bytes, fingerprint: bytes, next_sequence) -> list[tuple[str, bytes]]:
    """The issue's probe, seeded: random bytes, random bytes behind our type's fingerprint,
    truncated and bit-flipped signed commands, and unsigned commands that are otherwise valid."""
    m = T.actuator_command_t

    def signed() -> bytes:
        return lcm_util.command(next_sequence(), m.MODE_POSITION, key=key, equilibrium_rad=rng.uniform(-0.5, 0.5),
                                stiffness_Nm_per_rad=rng.uniform(30.0, 900.0)).encode()

    out = []
    for i in range(PROBE_MESSAGES):
        kind = i % 5
        if kind == 0:
            out.append(("random", rng.randbytes(rng.randint(0, 200))))
        elif kind == 1:
            good = signed()
            out.append(("random behind the fingerprint", fingerprint + rng.randbytes(len(good) - len(fingerprint))))
        elif kind == 2:
            good = signed()
            out.append(("truncated", good[:rng.randrange(len(good))]))
        elif kind == 3:
            data = bytearray(signed())
            for bit in rng.sample(range(8 * len(data)), rng.randint(1, 3)):
                data[bit // 8] ^= 1 << (bit % 8)
            out.append(("bit-flipped", bytes(data)))
        else:
            out.append(("unsigned", lcm_util.command(next_sequence(), rng.choice([m.MODE_POSITION, m.MODE_HOLD]),
                                                     equilibrium_rad=rng.uniform(-0.5, 0.5),
                                                     stiffness_Nm_per_rad=rng.uniform(30.0, 900.0)).encode()))
    return out


def scenario_signed_probe(workdir: Path) -> None:
    """Issue 12's probe with a command key: 2,000 garbage messages, none accepted; a captured
    signed command replayed (at once, after the watchdog tripped, after a restart) refused."""
    from vsa_host import signing

    key_path = signing.keygen(workdir / "actuator.key")
    key = signing.load_key(key_path)
    # The key file's checks: the firmware refuses to start, naming the file and what is allowed.
    loose = workdir / "loose.key"
    loose.write_text(key_path.read_text())
    loose.chmod(0o644)
    short = workdir / "short.key"
    short.write_text(key.hex()[:62] + "\n")
    short.chmod(0o600)
    for name, path, needle in (("mode 0644", loose, "mode 0644 lets group or others at it; allowed: 0600"),
                               ("missing", workdir / "none.key", "cannot open"),
                               ("62 digits", short, "holds 62 characters, not 64")):
        done = run([FIRMWARE, "--config", CONFIG, "--lockstep", "--command-key", path])
        print(f"signed_probe: key file {name}: exit {done.returncode}: {done.stderr.strip().splitlines()[0]}")
        check(done.returncode == 2, f"key file {name}: exit {done.returncode}, expected 2\n{done.stderr}")
        check(str(path) in done.stderr and needle in done.stderr, f"key file {name}: {done.stderr}")
    done = run([FIRMWARE, "--config", CONFIG, "--lockstep", "--start-timeout", "0.2"])
    check("commands are unauthenticated" in done.stderr, f"no warning without a key:\n{done.stderr}")

    rig = Rig(workdir)
    rig.rec.close()
    rig.rec = lcm_util.Recorder(rig.lc, [lcm_util.TELEMETRY, lcm_util.EVENTS, lcm_util.PLANT_STATE])
    m, e = T.actuator_command_t, T.event_t
    sequence = lcm_link.SequenceCounter()
    try:
        config, sim = no_bring_up_pair(workdir)  # every command signed: the probe's own
        rig.start_plant("lockstep", "--state-rate-hz", "100", sim_config=sim)
        rig.start_firmware("--lockstep", "--command-key", key_path, config=config)
        rig.wait_for_telemetry()
        check(rig.telemetry[-1].commands_signed, "telemetry does not say commands must be signed")
        check("commands must be signed" in rig.log("firmware"), "the firmware did not say it wants signed commands")

        # -- the probe
        fingerprint = lcm_util.command(1, m.MODE_IDLE).encode()[:8]
        probe = _probe_messages(random.Random(PROBE_SEED), key, fingerprint, sequence.next)
        for start in range(0, len(probe), PROBE_BATCH):
            for _, data in probe[start:start + PROBE_BATCH]:
                rig.lc.publish(lcm_util.COMMAND, data)
            sent = min(start + PROBE_BATCH, len(probe))
            rig.wait(lambda: sum(_refusal_counts(rig.telemetry[-1]).values()) + rig.telemetry[-1].commands_accepted
                     + rig.telemetry[-1].commands_refused >= sent, 30.0, f"the firmware's count of {sent} messages")
        # The counters are exact. Each refusal is an event, unless the firmware's publisher fell behind
        # (its ring full: counted in telemetry's events_dropped, seen on a loaded host in lockstep);
        # the datagrams themselves are not lost in this namespace (its UDP drops are printed on a
        # failure). So: every refusal either arrives as an event or is counted as dropped.
        def arrived() -> int:
            return sum(1 for ev in rig.events if ev.kind == e.KIND_LINK_REFUSAL)
        try:
            rig.wait(lambda: arrived() + rig.telemetry[-1].events_dropped >= len(probe), 30.0,
                     f"{len(probe)} link-refusal events (arrived or counted as dropped)")
        except TimeoutError as error:
            raise TimeoutError(f"{error}: {arrived()} arrived, {rig.telemetry[-1].events_dropped} dropped by the "
                               f"firmware, counters {_refusal_counts(rig.telemetry[-1])}") from None
        if rig.telemetry[-1].events_dropped:
            print(f"signed_probe: {arrived()} of {len(probe)} refusal events arrived, "
                  f"{rig.telemetry[-1].events_dropped} dropped by the firmware's publisher (a loaded host)")
        t = rig.telemetry[-1]
        counts = _refusal_counts(t)
        events = [ev for ev in rig.events if ev.kind == e.KIND_LINK_REFUSAL]
        by_kind = {name: sum(1 for ev in events if telemetry.link_refusal_name(ev.link_refusal) == name) for name in counts}
        kinds = {}
        for name, _ in probe:
            kinds[name] = kinds.get(name, 0) + 1
        print(f"signed_probe: {len(probe)} messages ({', '.join(f'{n} {c}' for n, c in kinds.items())}): "
              f"accepted {t.commands_accepted}, refused by the controller {t.commands_refused}; refused by the "
              f"receiver: {', '.join(f'{n} {c}' for n, c in counts.items())}; events {by_kind}")
        check(t.commands_accepted == 0 and t.commands_refused == 0,
              f"{t.commands_accepted} accepted and {t.commands_refused} refused by the controller: it saw them")
        check(sum(counts.values()) == len(probe), f"the counters account for {sum(counts.values())} of {len(probe)}")
        check(all(by_kind[n] <= counts[n] for n in counts), f"more events {by_kind} than the counters {counts}")
        if sum(by_kind.values()) == len(probe):
            check(by_kind == counts, f"events {by_kind} differ from the counters {counts}")
        check(counts["unsigned"] == kinds["unsigned"], f"unsigned {counts['unsigned']} of {kinds['unsigned']}")
        check(not any(ev.kind == e.KIND_COMMAND for ev in rig.events), "a probe message reached the controller")
        check(t.mode == m.MODE_IDLE and not t.enabled and t.faults == 0, f"mode {t.mode}, enabled {t.enabled}")
        states = rig.rec.messages[lcm_util.PLANT_STATE]
        rig.wait(lambda: len(states) > 0 and states[-1].cycle >= t.cycle, 30.0, "the plant's state after the probe")
        first = states[0]
        moved = max(abs(s.q_l_rad - first.q_l_rad) + abs(s.q_m1_rad - first.q_m1_rad) + abs(s.q_m2_rad - first.q_m2_rad)
                    for s in states)
        print(f"signed_probe: the plant over {len(states)} states: moved {moved:.3g} rad at most")
        check(moved == 0.0, f"the plant moved by {moved} rad")

        # -- a captured signed command, replayed
        captured = lcm_util.command(sequence.next(), m.MODE_POSITION, key=key, equilibrium_rad=0.2,
                                    stiffness_Nm_per_rad=STIFFNESS)
        rig.lc.publish(lcm_util.COMMAND, captured.encode())
        taken = rig.wait_command_event(captured.sequence)
        check(taken.command_reason == T.telemetry_t.REASON_ACCEPTED, f"the signed command: reason {taken.command_reason}")

        def replay(what: str, expect: str) -> None:
            before = _refusal_counts(rig.telemetry[-1])[expect]
            seen = len(rig.events)
            rig.lc.publish(lcm_util.COMMAND, captured.encode())
            rig.wait(lambda: any(ev.kind == e.KIND_LINK_REFUSAL and ev.command_sequence == captured.sequence
                                 for ev in list(rig.events)[seen:]), 10.0, f"the refusal of the replay {what}")
            ev = next(ev for ev in list(rig.events)[seen:] if ev.kind == e.KIND_LINK_REFUSAL)
            rig.wait(lambda: _refusal_counts(rig.telemetry[-1])[expect] == before + 1, 10.0, f"{expect} + 1 ({what})")
            check(telemetry.link_refusal_name(ev.link_refusal) == expect,
                  f"replay {what}: {telemetry.link_refusal_name(ev.link_refusal)}, expected {expect}")
            print(f"signed_probe: captured command {captured.sequence} replayed {what}: refused ({expect}), counted")

        replay("at once", "replayed")
        rig.wait(lambda: rig.telemetry[-1].watchdog_tripped, 30.0, "the command watchdog")
        replay("after the watchdog tripped", "replayed")
        t = rig.telemetry[-1]
        check(t.watchdog_tripped and t.mode == m.MODE_HOLD and t.commands_accepted == 1,
              f"after the replay: watchdog {t.watchdog_tripped}, mode {t.mode}, accepted {t.commands_accepted}")
        old = lcm_util.command(sequence.next(), m.MODE_POSITION, key=key, equilibrium_rad=0.4,
                               stiffness_Nm_per_rad=STIFFNESS)
        old.utime -= 10_000_000  # signed by the key holder, 10 s ago
        signing.sign(old, key)
        rig.lc.publish(lcm_util.COMMAND, old.encode())
        rig.wait(lambda: rig.telemetry[-1].commands_expired == 1, 10.0, "a 10 s old signed command refused as expired")
        fresh = rig.send_signed(key, sequence.next(), equilibrium_rad=0.1)
        check(rig.wait_command_event(fresh).command_reason == T.telemetry_t.REASON_ACCEPTED, "a fresh command refused")

        # -- the firmware restarted: the capture is older than its start
        rig.kill("firmware", signal.SIGTERM)
        rig.killed.discard("firmware")
        rig.rec.drain()  # the old firmware's last messages
        last_cycle = rig.telemetry[-1].cycle
        rig.start_firmware("--lockstep", "--command-key", key_path, config=config)
        rig.wait(lambda: rig.telemetry[-1].cycle < last_cycle, 30.0, "the restarted firmware's telemetry")
        replay("after the firmware restarted", "expired")
        # The new firmware met the plant mid-run (a feedback timeout is latched): clear it, signed.
        fresh = rig.send_signed(key, sequence.next(), equilibrium_rad=0.1, clear_faults=True)
        answer = rig.wait_command_event(fresh)
        check(answer.command_reason == T.telemetry_t.REASON_ACCEPTED,
              f"a fresh command after the restart: reason {answer.command_reason}, faults {answer.faults:#x}")
    finally:
        rig.close()


SCENARIOS = {name[len("scenario_"):]: fn for name, fn in globals().items() if name.startswith("scenario_")}


def main(scenarios: dict | None = None, doc: str | None = None, prefix: str = "vsa_") -> int:
    """Runs one scenario of `scenarios` (default: this file's) named by --scenario: exit 0 pass,
    1 fail (with the processes' logs), 2 not built, SKIP without a private network namespace."""
    scenarios = SCENARIOS if scenarios is None else scenarios
    parser = argparse.ArgumentParser(description=doc or __doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--scenario", required=True, choices=sorted(scenarios))
    parser.add_argument("--keep", action="store_true", help="keep the work folder with the processes' logs")
    args = parser.parse_args()
    for binary in (FIRMWARE, PLANT):
        if not binary.exists():
            print(f"{Path(sys.argv[0]).stem}: {binary} is not built", file=sys.stderr)
            return 2
    try:
        netns.ensure_private()
    except netns.NetnsError as e:
        # ctest reports this code as skipped (SKIP_RETURN_CODE): no private namespace, no multicast.
        print(f"SKIP {args.scenario}: {e} (needs root for unshare -n)", file=sys.stderr)
        return SKIP
    global T
    T = lcm_util.types()
    workdir = Path(tempfile.mkdtemp(prefix=f"{prefix}{args.scenario}_"))
    start = time.monotonic()
    try:
        scenarios[args.scenario](workdir)
    except (AssertionError, TimeoutError) as e:
        print(f"FAIL {args.scenario}: {e}\n{udp_receive_errors()}\n(logs in {workdir})", file=sys.stderr)
        for log in sorted(workdir.rglob("*.log")):
            print(f"--- {log.relative_to(workdir)}\n{log.read_text()[-3000:]}", file=sys.stderr)
        return 1
    print(f"PASS {args.scenario} ({time.monotonic() - start:.1f} s)")
    if not args.keep:
        subprocess.run(["rm", "-rf", str(workdir)])
    return 0


if __name__ == "__main__":
    sys.exit(main())
