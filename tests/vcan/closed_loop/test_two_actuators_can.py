# SPDX-License-Identifier: Apache-2.0
"""Two actuators on one CAN bus and one LCM network: two firmware instances (configs named `knee`
and `hip`) with two drive sets (vsa_can_drives with node ids 1, 2, 3 and 4, 5, 6) on ONE vcan0.
Each is commanded over its own prefixed LCM channels while the other must not move; each
identity names its actuator and its CAN config; neither side's protocol sees the other's frames
(the sockets' filters keep them out, and the bus masters count any that come through as ignored:
nothing must break). The candump capture gives the frames per cycle of each actuator.
Behaviour only: every wait is bounded, nothing asserts how long it took."""
from __future__ import annotations

import hashlib
import time
from pathlib import Path

import numpy as np
import pytest
from harness import WAIT_S, drives_stats

from vsa_host import can_demo, lcm_util
from vsa_host.options import CanSessionOptions, with_overrides
from vsa_host.session import Session, SessionError

HERE = Path(__file__).parent
FIRST_BUS = HERE / "can_bus_closed_loop.yaml"  # nodes 1, 2, 3
SECOND_NODES = {"nodes.motor1_node_id": 4, "nodes.motor2_node_id": 5, "nodes.link_node_id": 6}
BUS = {"knee": FIRST_BUS, "hip": None}  # hip: the first's schedule with SECOND_NODES (written per test)
NODES = {"knee": (1, 2, 3), "hip": (4, 5, 6)}
K_HOLD = 100.0
STILL_RAD = 2e-3   # the idle actuator's link: within this of where it was (noise, encoder counts)
STILL_M = 1e-5     # ... and its rollers


def named_config(folder: Path, name: str) -> Path:
    path = folder / f"{name}.yaml"
    path.write_text(f"name: {name}\n" + Path(can_demo.VCAN_ACTUATOR).read_text())
    return path


def pump_all(sessions: list[Session], done, timeout_s: float, what: str) -> None:
    """Handles every session's messages (heartbeats, stall checks) until done(); bounded."""
    deadline = time.monotonic() + timeout_s
    while not done():
        if time.monotonic() > deadline:
            raise SessionError(f"timed out after {timeout_s:g} s waiting for {what}")
        for s in sessions:
            s.pump(0.02)


def run_for(sessions: list[Session], lead: Session, seconds: float) -> None:
    """`seconds` of the lead's firmware time, every session kept going."""
    target = lead.now_s + seconds
    pump_all(sessions, lambda: lead.now_s >= target, WAIT_S + 20 * seconds, f"{seconds:g} s of firmware time")


def command(sessions: list[Session], s: Session, **fields):
    result = s.command("position", confirm=False, **fields)
    pump_all(sessions, lambda: result.sequence in s.link.results, WAIT_S, f"the answer to command {result.sequence}")
    return s.link.results[result.sequence]


def settled(s: Session, n: int = 20) -> tuple[float, float]:
    """Mean link angle and roller position of the last n samples."""
    tel = s.telemetry()
    return float(np.mean(tel["q_l_rad"][-n:])), float(np.mean(tel["x_r_m"][-n:]))


def window_ok(s: Session, first: int, what: str) -> None:
    tel = s.telemetry()
    window = slice(first, len(tel["t_s"]))
    assert int(tel["faults"][window].max()) == 0, f"{what}: faults {int(tel['faults'][window].max()):#x}"
    assert int(tel["health"][window].max()) == 0, f"{what}: health {int(tel['health'][window].max()):#x}"
    assert np.all(tel["enabled"][window] == 1), f"{what}: drives off"


@pytest.fixture()
def pair(out_dir):
    capture = out_dir / "candump.log"
    configs = {n: named_config(out_dir, n) for n in BUS}
    BUS["hip"] = out_dir / "can_bus_second.yaml"
    BUS["hip"].write_text(with_overrides(FIRST_BUS, SECOND_NODES))
    sessions = {}
    try:
        for name in ("knee", "hip"):
            (out_dir / name).mkdir(exist_ok=True)
            options = CanSessionOptions(log_dir=out_dir / name, config=configs[name], can_config=BUS[name],
                                        telemetry_rate_hz=50.0, candump=capture if name == "knee" else None)
            s = Session(options)
            sessions[name] = s
            s.start()
        # The knee went unattended while the hip started: its link catches up now.
        sessions["knee"].link.last_telemetry_wall = time.monotonic()
        yield sessions["knee"], sessions["hip"], configs, capture
    finally:
        for s in reversed(list(sessions.values())):
            s.stop()


def test_two_actuators_on_one_bus_move_only_when_told(pair):
    knee, hip, configs, capture = pair
    both = [knee, hip]
    assert (knee.actuator, hip.actuator) == ("knee", "hip")
    ignored_before = {n: drives_stats(s)["ignored"] for n, s in (("knee", knee), ("hip", hip))}

    # Each says who it is, on its own channel.
    lc = knee.link.lc
    got: dict[str, object] = {}
    identity_t = lcm_util.types().identity_t
    subs = [lc.subscribe(lcm_util.channel(lcm_util.IDENTITY, n), lambda c, d: got.__setitem__(c, identity_t.decode(d)))
            for n in BUS]
    try:
        for n in BUS:
            request = lcm_util.types().identity_request_t()
            lc.publish(lcm_util.channel(lcm_util.IDENTITY_REQUEST, n), request.encode())
        pump_all(both, lambda: len(got) == 2, WAIT_S, "both identities")
    finally:
        for sub in subs:
            lc.unsubscribe(sub)
    for n, s in (("knee", knee), ("hip", hip)):
        i = got[lcm_util.channel(lcm_util.IDENTITY, n)]
        print(f"\n{n}/VSA_IDENTITY: actuator {i.actuator} version {i.version} hal {i.hal} "
              f"can_config_hash {i.can_config_hash[:16]}... health {i.health}")
        assert i.actuator == n and i.hal == "can"
        # The file the firmware was started with (the session's copy, with its lockstep watchdog).
        assert i.config_hash == hashlib.sha256(s.config_path.read_bytes()).hexdigest()
        assert i.can_config_hash == hashlib.sha256(BUS[n].read_bytes()).hexdigest()

    # Both enabled, holding 0.
    for s in both:
        assert command(both, s, equilibrium_rad=0.0, stiffness_Nm_per_rad=K_HOLD).reason_name == "accepted"
    run_for(both, knee, 1.0)
    run_for(both, hip, 0.5)
    first = {id(s): len(s.telemetry()["t_s"]) for s in both}

    # The knee moves (and stiffens: its rollers travel); the hip must stay where it is.
    hip_q0, hip_x0 = settled(hip)
    assert command(both, knee, equilibrium_rad=0.3, stiffness_Nm_per_rad=400.0).reason_name == "accepted"
    run_for(both, knee, 1.5)
    knee_q, knee_x = settled(knee)
    hip_q1, hip_x1 = settled(hip)
    print(f"knee commanded 0.3 rad at 400 N·m/rad: knee q_l {knee_q:+.4f} rad x_r {knee_x * 1e3:.3f} mm; "
          f"hip q_l {hip_q0:+.6f} -> {hip_q1:+.6f} rad, x_r {hip_x0 * 1e3:.4f} -> {hip_x1 * 1e3:.4f} mm")
    assert abs(knee_q - 0.3) < 0.02
    assert abs(hip_q1 - hip_q0) < STILL_RAD and abs(hip_x1 - hip_x0) < STILL_M

    # Then the hip; the knee must stay.
    knee_q0, knee_x0 = knee_q, knee_x
    assert command(both, hip, equilibrium_rad=-0.2, stiffness_Nm_per_rad=600.0).reason_name == "accepted"
    run_for(both, hip, 1.5)
    hip_q, hip_x = settled(hip)
    knee_q1, knee_x1 = settled(knee)
    print(f"hip commanded -0.2 rad at 600 N·m/rad: hip q_l {hip_q:+.4f} rad x_r {hip_x * 1e3:.3f} mm; "
          f"knee q_l {knee_q0:+.6f} -> {knee_q1:+.6f} rad, x_r {knee_x0 * 1e3:.4f} -> {knee_x1 * 1e3:.4f} mm")
    assert abs(hip_q + 0.2) < 0.02 and abs(hip_x - hip_x0) > 1e-4
    assert abs(knee_q1 - knee_q0) < STILL_RAD and abs(knee_x1 - knee_x0) < STILL_M

    # Nothing broke on either side: no fault, clean feedback health, drives on all along; neither
    # drive set's protocol saw a frame of the other's nodes.
    for name, s in (("knee", knee), ("hip", hip)):
        window_ok(s, first[id(s)], name)
        stats = drives_stats(s)
        assert stats["ignored"] == ignored_before[name], (name, stats)
        assert set(stats["nodes"]) == set(NODES[name]), stats
    assert knee.latest.commands_accepted >= 1 and hip.latest.commands_accepted >= 1

    # What each put on the one bus (lockstep: estimates every step, so every node's answer each cycle).
    for s in both:
        s.stop()
    frames = can_demo.parse_candump(capture.read_text().splitlines())
    for name in BUS:
        mine = [f for f in frames if f.node in NODES[name]]
        bus = can_demo.bus_numbers(mine, 500.0, motor_nodes=NODES[name][:2], estimate_nodes=NODES[name])
        per = ", ".join(f"{k} {v:.3f}" for k, v in bus.per_cycle.items())
        print(f"{name} (nodes {NODES[name]}): {bus.frames} frames in {bus.cycles} cycles = "
              f"{bus.frames_per_cycle:.2f} frames/cycle ({per})")
        assert bus.cycles > 100 and len({f.node for f in mine}) == 3
    strangers = [f for f in frames if f.node not in NODES["knee"] + NODES["hip"]]
    assert not strangers, f"{len(strangers)} frames of other nodes on the bus"
