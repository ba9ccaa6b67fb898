# SPDX-License-Identifier: Apache-2.0
"""The simulation tier's closed-loop scenario (tests/closed_loop), over CAN with the real firmware.

One session, in lockstep (the firmware paced by the drives' estimates, the plant stepped once per
pair of torques: every run the same, however slow the VM): enable soft, a 0.5 rad equilibrium step,
a full-range stiffness change, a 0.5 rad step back at the stiff end; a candump -L capture of the
whole run. Times are simulated: cycles x the control period. Measured on what the firmware sees
(the drives' encoder estimates, in its telemetry): over CAN nothing else reports the plant.
"""
from __future__ import annotations

import os
import shutil
from dataclasses import dataclass

import cantools
import numpy as np
import pytest

from vsa_host import bench, candump_check, metrics
from harness import drives_stats
from vsa_host.can_demo import SET_INPUT_TORQUE, BusNumbers, bus_numbers, format_bus, parse_candump
from vsa_host.options import CanSessionOptions
from vsa_host.session import Session


STEP_RAD = 0.5
K_SOFT = 22.0          # the softest end (about 22 N m/rad at x_r = 55 mm)
K_STIFF_ASK = 1.0e4    # beyond the stiffest end: clamped to what the roller travel allows
PHASE_S = 1.0          # simulated seconds each phase runs before the next command
REQUIRED = ("Heartbeat,Heartbeat?,Get_Encoder_Estimates,Get_Torques,Get_Error,Set_Input_Torque,Set_Input_Pos,Set_Limits,"
            "Set_Pos_Gain,Set_Vel_Gains,Set_Axis_State,Set_Controller_Mode,Clear_Errors").split(",")


@dataclass
class Run:
    tel: dict
    period_s: float
    starts: dict           # phase -> telemetry t_s of the firmware taking its command
    reasons: dict          # phase -> the command's reason
    drives: dict           # the drives' stats at the end
    capture: list[str]     # candump -L lines
    bus: BusNumbers
    can_config: str = ""
    actuator_config: str = ""

    def phase(self, name: str, next_name: str | None) -> dict:
        """Telemetry columns of one phase, t_s from its command."""
        t = self.tel["t_s"]
        keep = (t >= self.starts[name]) & ((t < self.starts[next_name]) if next_name else True)
        cols = {k: v[keep] for k, v in self.tel.items()}
        cols["t_s"] = cols["t_s"] - self.starts[name]
        return cols


@pytest.fixture(scope="module")
def run(tmp_path_factory) -> Run:
    out = tmp_path_factory.mktemp("closed_loop")
    capture = out / "candump.log"  # on the VM's tmpfs: candump keeps up there (9p is slow)
    options = CanSessionOptions(clock="lockstep", log_dir=out / "logs", candump=capture)
    starts, reasons = {}, {}
    with Session(options) as s:
        def phase(name, equilibrium_rad, k):
            result = s.command("position", equilibrium_rad=equilibrium_rad, stiffness_Nm_per_rad=k)
            starts[name], reasons[name] = s.time_of(result), result.reason_name
            s.wait(PHASE_S)

        phase("enable", 0.0, K_SOFT)
        phase("step_soft", STEP_RAD, K_SOFT)
        phase("stiffen", STEP_RAD, K_STIFF_ASK)
        phase("step_stiff", 0.0, K_STIFF_ASK)
        drives = drives_stats(s)
        tel = s.telemetry()
        period_s = s.plant.period_s
    lines = capture.read_text().splitlines()
    if os.environ.get("VSA_VCAN_OUT"):  # keep the run for a look afterwards
        shutil.copytree(out, os.path.join(os.environ["VSA_VCAN_OUT"], "closed_loop"), dirs_exist_ok=True)
    bus = bus_numbers(parse_candump(lines), 1.0 / period_s)
    print("\n" + format_bus(bus))
    return Run(tel, period_s, starts, reasons, drives, lines, bus, str(options.can_config), str(options.config))


def check_step(run: Run, name: str, next_name: str, start_rad: float, target_rad: float) -> None:
    w = run.phase(name, next_name)
    r = metrics.step_response(w["t_s"], w["q_l_rad"], start_rad, target_rad, tol=0.02)
    k = float(np.mean(w["k_Nm_per_rad"]))
    settle = f"{r.settle_s:.3f} s" if r.settle_s is not None else "never"
    print(f"\n{name}: k = {k:.1f} N m/rad, settled (2 %) in {settle}, overshoot {100 * r.overshoot:.2f} %, "
          f"final error {r.final_error * 1e3:+.3f} mrad")
    assert r.settle_s is not None, f"{name}: the link never settled within 2 % of the step"
    assert r.settle_s <= 0.5
    assert r.overshoot <= 0.10
    assert int(w["faults"].max()) == 0


def test_every_cycle_was_fresh_and_on_time(run: Run):
    # Lockstep: every Read had the estimates its previous torques asked for; nothing faulted.
    assert int(run.tel["faults"].max()) == 0
    assert int(run.tel["stale_feedback_cycles"][-1]) == 0
    assert np.all(run.tel["period_s"] == pytest.approx(run.period_s))
    assert all(r == "accepted" or r == "stiffness_out_of_range" for r in run.reasons.values()), run.reasons
    for node in (1, 2):
        assert run.drives["nodes"][node]["state"] == "CLOSED_LOOP_CONTROL", run.drives
    assert run.drives["ignored"] == 0


def test_soft_step_settles_within_2_percent_in_half_a_second_with_at_most_10_percent_overshoot(run: Run):
    check_step(run, "step_soft", "stiffen", 0.0, STEP_RAD)


def test_full_range_stiffness_change_settles_to_2_percent_of_the_step_in_0_3_s_and_the_link_stays_within_5_mrad(run: Run):
    w = run.phase("stiffen", "step_stiff")
    target = float(w["stiffness_target_Nm_per_rad"][-1])
    assert target > 1000.0  # the stiffest end the roller travel allows
    start = float(w["k_Nm_per_rad"][0])
    t = metrics.settle_time(w["t_s"], w["k_Nm_per_rad"], start, target, tol=0.02)
    reached = f"{t:.3f} s" if t is not None else "never"
    print(f"\nstiffen: {start:.1f} -> {target:.1f} N m/rad (asked {K_STIFF_ASK:g}): settled within 2 % of the step "
          f"after {reached}")
    assert t is not None, f"the stiffness did not settle to {target:.1f} N m/rad within 2 % of the step"
    assert t <= 0.3  # "a full-range stiffness change in about 0.25 s" (docs/design.md, The default actuator)
    assert float(np.max(np.abs(w["q_l_rad"] - STEP_RAD))) < 0.005


def test_stiff_step_settles_within_2_percent_in_half_a_second_with_at_most_10_percent_overshoot(run: Run):
    check_step(run, "step_stiff", None, STEP_RAD, 0.0)


def test_the_capture_of_the_run_decodes_entirely_with_the_dbc(run: Run):
    db = cantools.database.load_file(str(candump_check.default_dbc_path()))
    report = candump_check.check_lines(run.capture, db, {1, 2, 3})
    assert report.ok, report.failures[:5]
    missing = [m for m in REQUIRED if report.messages[m] == 0]
    assert not missing, f"not in the capture: {missing}"
    # The bus schedule the code computes (ComputeBusBudget) for this run's configs at its rate, against
    # what candump counted: the cycle-locked kinds within a few hundredths of a frame a cycle (the
    # rest of the difference is bring-up and heartbeats, which go by the wall clock).
    rate_hz = 1.0 / run.period_s
    want = bench.budget(run.can_config, run.actuator_config, rate_hz)["frames_per_s"]
    got = run.bus.per_cycle
    # The bring-up's homing (not in the running schedule): motor 2's drive in torque mode, a
    # Set_Input_Torque to node 2 each of its cycles in place of the Set_Input_Pos schedule.
    frames = parse_candump(run.capture)
    homing = sum(1 for f in frames if f.cmd == SET_INPUT_TORQUE and f.node == 2 and f.data is not None) / run.bus.cycles
    print(f"\nhoming in the bring-up: {homing:.3f} of the capture's {run.bus.cycles} cycles")
    assert 0.05 < homing < 0.5  # the bring-up homed, and the run is mostly the running schedule
    measured = {"Set_Input_Torque": got.get("Set_Input_Torque", 0.0) - homing,
                "Set_Input_Pos": got.get("Set_Input_Pos", 0.0) / (1.0 - homing),
                "Get_Encoder_Estimates": got.get("Get_Encoder_Estimates", 0.0), "Get_Torques": got.get("Get_Torques", 0.0),
                "Get_Error": got.get("Get_Error", 0.0)}
    computed = {"Set_Input_Torque": want["motor1_command"] / rate_hz, "Set_Input_Pos": want["motor2_command"] / rate_hz,
                "Get_Encoder_Estimates": (want["motor1_estimates"] + want["motor2_estimates"] + want["link_estimates"]) / rate_hz,
                "Get_Torques": want["torques"] / rate_hz, "Get_Error": want["errors"] / rate_hz}
    print("\nframes a cycle, measured (candump) vs computed: "
          + ", ".join(f"{k} {measured[k]:.3f} / {computed[k]:.3f}" for k in computed))
    for kind in computed:
        assert measured[kind] == pytest.approx(computed[kind], abs=0.03), (kind, measured, computed)
