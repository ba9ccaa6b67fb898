# SPDX-License-Identifier: Apache-2.0
"""Homing the ball screw over CAN, as on an actuator with an incremental screw encoder: the emulated
drives' plant starts its rollers at a seeded random position in the travel with motor 2's encoder
counting from 0 there (sim config initial.x_r_seed, sensors.motor2_encoder_absolute 0); the firmware
(homing.required 1, homing.at_startup 1) drives motor 2 in the drive's torque mode into the end stop,
sets the offset, backs off in the drive's position mode, and only then accepts a stiffness. Over
VSA_HOMING_SEEDS seeds (default 20), in lockstep: homed within 0.05 mm of the plant's true x_r (the
drives' stats line), within 3 s of firmware time, no fault. Every wait is bounded."""
from __future__ import annotations

import os

import pytest

from harness import drives_stats
from vsa_host.options import SIM_CONFIG, CanSessionOptions, with_overrides
from vsa_host.session import Session

SEEDS = range(1, int(os.environ.get("VSA_HOMING_SEEDS", "20")) + 1)
HOMING = {"homing.required": 1, "homing.at_startup": 1}


def homing_session(out_dir, seed: int) -> Session:
    sim = out_dir / f"sim_seed{seed}.yaml"
    sim.write_text(with_overrides(SIM_CONFIG, {"initial.x_r_seed": seed, "sensors.motor2_encoder_absolute": 0,
                                               "sensors.encoder_offset_seed": 0}))  # the zeros: not this test
    # Homing itself is the test: no session bring-up (it would home before the first command).
    return Session(CanSessionOptions(log_dir=out_dir / f"seed{seed}", sim_config=sim, config_overrides=HOMING,
                                     start_timeout_s=60.0, bring_up=False))


def test_seeded_starts_home_over_can(out_dir):
    worst_x_mm = worst_s = 0.0
    starts = []
    for seed in SEEDS:
        with homing_session(out_dir, seed) as s:
            start = drives_stats(s)["x_r_nm"] * 1e-9
            starts.append(start)
            # Before homing has ended a stiffness is refused by name.
            refused = s.command("position", equilibrium_rad=0.0, stiffness_Nm_per_rad=200.0)
            assert refused.reason_name == "not_homed", (seed, refused)
            t0 = s.now_s
            assert s.wait(5.0, until=lambda t: t is not None and (t.homed or t.faults)), f"seed {seed}: not homed in 5 s"
            t = s.latest
            assert t.faults == 0, f"seed {seed}: faults {t.faults:#x}"
            took = s.now_s - t0
            truth = drives_stats(s)["x_r_nm"] * 1e-9
            error_mm = abs(t.x_r_m - truth) * 1e3
            print(f"vcan homing seed {seed}: start {start * 1e3:.2f} mm, homed at x_r {t.x_r_m * 1e3:.4f} mm "
                  f"(truth {truth * 1e3:.4f} mm) in {took:.3f} s")
            assert error_mm <= 0.05, f"seed {seed}: x_r {t.x_r_m * 1e3:.4f} mm, truth {truth * 1e3:.4f} mm"
            assert took <= 3.0, f"seed {seed}: {took:.3f} s"
            result = s.command("position", equilibrium_rad=0.0, stiffness_Nm_per_rad=200.0)
            assert result.reason_name == "accepted", (seed, result)
            worst_x_mm, worst_s = max(worst_x_mm, error_mm), max(worst_s, took)
    print(f"vcan homing over {len(starts)} seeds (starts {min(starts) * 1e3:.1f} .. {max(starts) * 1e3:.1f} mm): "
          f"worst |x_r error| {worst_x_mm:.4f} mm, worst time {worst_s:.3f} s")
    if len(starts) >= 20:
        assert min(starts) < 0.025 and max(starts) > 0.045, starts
