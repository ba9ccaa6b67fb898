# SPDX-License-Identifier: Apache-2.0
"""Faults over CAN with the real firmware: drives that fall silent, an axis error, a killed
firmware, garbage on the bus. The firmware runs in lockstep where the app accepts it over CAN (a
stale Read then counts one period, whatever the VM's timing), else at its own rate (its real-time
loop, as on the board); either way the drives step the plant once per pair of torques. Behaviour
only: every wait is bounded and event-driven, nothing asserts how long it took (the bus config's
timeouts ride through the VM's freezes).
"""
from __future__ import annotations

import subprocess

import numpy as np
import pytest
from harness import (AXIS_CLOSED_LOOP, AXIS_IDLE, ERROR_WATCHDOG_TIMER_EXPIRED, IFACE, WAIT_S, HeartbeatListener,
                     drives_control, drives_stats, kill_firmware, telemetry_t)

from vsa_host import lcm_util
from vsa_host.options import CanSessionOptions
from vsa_host.session import Session

K_HOLD = 100.0
CURRENT_LIMIT_VIOLATION = 0x1000  # an ODrive axis error the DBC names
# cansend frames that are not ours to act on. To our nodes, with the wrong length for their
# command (each is ignored and counted by the firmware and by the drive it addresses):
WRONG_LENGTHS = ["029#0102",         # node 1 Get_Encoder_Estimates, 2 bytes of 8
                 "04E#01",           # node 2 Set_Input_Torque, 1 byte of 8
                 "061#0102030405",   # node 3 Heartbeat, 5 bytes of 8
                 "047#",             # node 2 Set_Axis_State, 0 bytes of 8
                 "07C#00"]           # node 3 Get_Torques, 1 byte of 8
# Not ours at all (another node, an extended id): both ends' sockets filter them out.
UNKNOWN_IDS = ["0A9#0000000000000000", "7FF#DEADBEEF", "1ABCDEF0#00"]


@pytest.fixture()
def session(out_dir):
    with Session(CanSessionOptions(log_dir=out_dir)) as s:
        print(f"\n(firmware clock: {s.options.clock})")
        yield s


def hold(s: Session, equilibrium_rad: float = 0.0) -> None:
    """Enabled in position mode and settled there, the drives in closed loop."""
    result = s.command("position", equilibrium_rad=equilibrium_rad, stiffness_Nm_per_rad=K_HOLD)
    assert result.reason_name in ("accepted", "stiffness_out_of_range"), result.reason_name
    s.wait(0.5)
    t = s.latest
    assert t.faults == 0 and t.enabled, (t.faults, t.health)
    nodes = drives_stats(s)["nodes"]
    assert nodes[1]["state"] == nodes[2]["state"] == "CLOSED_LOOP_CONTROL", nodes


def describe(tel: dict, i: int) -> str:
    """Telemetry around sample i, for a failure message."""
    rows = [f"cycle {int(tel['cycle'][j])}: faults {int(tel['faults'][j]):#x} health {int(tel['health'][j]):#x} "
            f"mode {int(tel['mode'][j])} period {tel['period_s'][j] * 1e3:.1f} ms read {tel['read_s'][j] * 1e3:.1f} ms"
            for j in range(max(0, i - 3), min(len(tel['t_s']), i + 2))]
    return "\n".join(rows)


def test_silent_drives_fault_within_three_cycles_and_get_zero_torque(session):
    T = telemetry_t()
    hold(session)
    before = session.latest
    drives_control(session, "silence all")
    session.wait_telemetry(lambda t: t.faults & T.FAULT_FEEDBACK_TIMEOUT, WAIT_S, "the feedback timeout fault")
    tel = session.telemetry()
    f = int(np.nonzero(tel["faults"])[0][0])
    # The first fault event of the session (the bring-up's, before its time 0, cleared by its zero, not).
    fault = next((e for e in session.events()
                  if e.kind == lcm_util.types().event_t.KIND_FAULTS and e.cycle >= tel["cycle"][0]), None)
    assert fault is not None, "no fault event on VSA_EVENTS"  # events are never decimated
    # Every cycle since the silence was stale: the stale cycles up to the faulting one, from the
    # counters (exact whatever the telemetry's decimation).
    stale = int(tel["stale_feedback_cycles"][f]) - before.stale_feedback_cycles - (int(tel["cycle"][f]) - fault.cycle)
    print(f"\nsilent drives: the fault latched in cycle {fault.cycle}, stale cycle number {stale} "
          f"(the firmware's period then {tel['period_s'][f]:.3f} s)")
    assert 1 <= stale <= 3
    assert fault.faults == T.FAULT_FEEDBACK_TIMEOUT and int(tel["faults"][f]) == T.FAULT_FEEDBACK_TIMEOUT
    # From the faulting cycle on: drives disabled, zero torque.
    for i in range(f, len(tel["t_s"])):
        assert tel["enabled"][i] == 0 and tel["motor1_torque_Nm"][i] == 0.0 and tel["motor2_torque_Nm"][i] == 0.0
        assert tel["mode"][i] == 0  # idle
    # The drives come back: the fault stays latched (only clear_faults clears it).
    drives_control(session, "resume all")
    session.wait_telemetry(lambda t: (t.health & (T.HEALTH_FEEDBACK_STALE | T.HEALTH_FEEDBACK_LOST)) == 0, WAIT_S,
                        "fresh feedback again")
    session.wait(0.2)
    assert session.latest.faults & T.FAULT_FEEDBACK_TIMEOUT
    assert not session.latest.enabled


def test_an_axis_error_latches_a_drive_fault_with_its_bits(session):
    T = telemetry_t()
    hold(session)
    drives_control(session, f"error motor2 {CURRENT_LIMIT_VIOLATION:#x}")
    session.wait_telemetry(lambda t: t.faults & T.FAULT_DRIVE, WAIT_S, "the drive fault")
    t = session.latest
    assert list(t.drive_error) == [0, CURRENT_LIMIT_VIOLATION, 0]
    assert not t.enabled and t.motor1_torque_Nm == 0.0 and t.motor2_torque_Nm == 0.0
    # Latched: commands without clear_faults are refused, and it stays.
    refused = session.command("position", equilibrium_rad=0.0, stiffness_Nm_per_rad=K_HOLD)
    assert refused.reason_name == "faulted"
    session.wait(0.3)
    assert session.latest.faults & T.FAULT_DRIVE
    assert list(session.latest.drive_error) == [0, CURRENT_LIMIT_VIOLATION, 0]


def test_clear_faults_clears_a_drive_fault_and_the_drives_come_back(session):
    T = telemetry_t()
    hold(session)
    drives_control(session, f"error motor2 {CURRENT_LIMIT_VIOLATION:#x}")
    session.wait_telemetry(lambda t: t.faults & T.FAULT_DRIVE, WAIT_S, "the drive fault")
    cleared = session.command("position", equilibrium_rad=0.0, stiffness_Nm_per_rad=K_HOLD, clear_faults=True)
    assert cleared.reason_name == "accepted"
    session.wait(0.5)
    t = session.latest
    assert t.faults == 0 and t.enabled and list(t.drive_error) == [0, 0, 0], (t.faults, list(t.drive_error))
    nodes = drives_stats(session)["nodes"]
    assert nodes[2]["state"] == "CLOSED_LOOP_CONTROL" and nodes[2]["error"] == 0, nodes


def test_garbage_frames_raise_no_fault_move_the_link_under_5_mrad_and_are_counted(session):
    T = telemetry_t()
    hold(session, equilibrium_rad=0.2)
    before = drives_stats(session)
    first = len(session.telemetry()["t_s"])
    # One after the other in the background, waited for while the session runs on: a process start
    # takes long in the VM, and the firmware's command watchdog must keep getting heartbeats meanwhile.
    script = " && ".join(f"cansend {IFACE} {frame}" for frame in WRONG_LENGTHS + UNKNOWN_IDS)
    sends = subprocess.Popen(["sh", "-c", script])
    session.wait_wall(lambda: sends.poll() is not None, WAIT_S, "cansend")
    assert sends.returncode == 0
    session.wait(0.3)
    after = drives_stats(session)
    tel = session.telemetry()
    window = slice(first, len(tel["t_s"]))
    assert after["ignored"] - before["ignored"] == len(WRONG_LENGTHS)
    faulted = np.nonzero(tel["faults"][window])[0]
    assert not len(faulted), describe(tel, first + int(faulted[0]) if len(faulted) else 0)
    assert int(tel["health"][window].max()) == 0
    assert np.all(tel["mode"][window] == 2) and np.all(tel["enabled"][window] == 1)
    assert float(np.max(np.abs(tel["q_l_rad"][window] - 0.2))) < 0.005
    for node in (1, 2):
        assert after["nodes"][node]["state"] == "CLOSED_LOOP_CONTROL" and after["nodes"][node]["error"] == 0
    # The firmware counts them in Feedback::frames_ignored; telemetry_t carries it once it has the field.
    if "frames_ignored" in T.__slots__:
        assert int(tel["frames_ignored"][-1]) - int(tel["frames_ignored"][first]) == len(WRONG_LENGTHS)


def test_a_killed_firmware_trips_the_drives_watchdog_and_they_idle_by_themselves(session):
    hold(session)
    listener = HeartbeatListener()
    try:
        kill_firmware(session)
        tripped = lambda hb: all(  # noqa: E731
            n in hb and hb[n][1] == AXIS_IDLE and hb[n][0] & ERROR_WATCHDOG_TIMER_EXPIRED for n in (1, 2))
        heartbeats = listener.wait(tripped, WAIT_S, "motors 1 and 2 idle on their watchdog")
    finally:
        listener.close()
    print(f"\nafter the kill: heartbeats {heartbeats}")
    nodes = drives_stats(session)["nodes"]
    for node in (1, 2):
        assert nodes[node]["state"] == "IDLE" and nodes[node]["error"] & ERROR_WATCHDOG_TIMER_EXPIRED, nodes
    assert heartbeats[1][1] != AXIS_CLOSED_LOOP
