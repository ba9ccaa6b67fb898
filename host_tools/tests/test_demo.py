# SPDX-License-Identifier: Apache-2.0
"""The main job end to end: `vsa demo --short` (lockstep, private namespace) prints its summary,
passes its own sanity checks, and writes its plots and data."""
from __future__ import annotations

import json

import pytest

from test_session_helpers import assert_pngs, require_private_netns, run_tool

PLOTS = ["positions.png", "deflection.png", "stiffness.png", "torques.png", "motor2_energy.png", "loop_timing.png"]


@pytest.fixture(scope="module")
def demo(tmp_path_factory):
    require_private_netns()
    out = tmp_path_factory.mktemp("demo")
    done = run_tool("demo", "--short", "--out", str(out))
    return done, out


def test_demo_exits_0_and_prints_its_summary(demo):
    done, _ = demo
    assert done.returncode == 0, done.stdout + done.stderr
    for line in ("s of firmware time, lockstep clock", "tracking of the shaped equilibrium reference",
                 "time to each stiffness", "torque at the wall", "motor 2 while holding a stiffness",
                 "sanity checks: all passed"):
        assert line in done.stdout, f"summary lacks {line!r}:\n{done.stdout}"


def test_demo_summary_shows_the_wall_torques_and_motor2_energy_it_claims(demo):
    _, out = demo
    s = json.loads((out / "summary.json").read_text())
    wall = s["wall_torque_Nm"]
    # Same equilibrium into the wall: the stiffer spring pushes harder (estimate and plant agree).
    assert wall["wall_stiff"]["plant_Nm"] > 3 * wall["wall_soft"]["plant_Nm"] > 0
    assert wall["wall_stiff"]["estimate_Nm"] == pytest.approx(wall["wall_stiff"]["plant_Nm"], rel=0.05)
    # Torque mode holds the commanded torque whatever the stiffness.
    assert wall["press"]["estimate_Nm"] == pytest.approx(6.0, abs=0.3)
    assert wall["soften"]["estimate_Nm"] == pytest.approx(6.0, abs=0.3)
    # Holding a stiffness at equilibrium costs motor 2 next to nothing; deflected it costs copper loss.
    hold = s["motor2_hold"]
    assert hold["hold_free"]["drawn_J"] < 0.01 * hold["wall_stiff"]["drawn_J"]
    for name, t in s["time_to_stiffness_s"].items():
        assert t["time_s"] is not None and t["time_s"] < 0.5, name


def test_demo_plots_show_the_script(demo):
    _, out = demo
    drawn = assert_pngs(out, PLOTS)
    # The script (demo.DemoParams): the link moves to 0.35 rad, meets the wall at 0.5 rad and stays
    # there (the wall holds it within a centimetre of penetration, < 0.02 rad), then returns towards 0 (within 0.02 rad at the end of --short).
    positions = drawn["positions.png"]
    assert positions["wall at 0.5 rad"]["y_max"] == 0.5
    link = positions["link q_l"]
    assert 0.49 < link["y_max"] < 0.52 and abs(link["y_last"]) < 0.02
    # Commanded stiffness: 30 and 250 N·m/rad only; the estimate stays within 5 % of that range, or
    # of where the bring-up left the rollers: homed, 2 mm from the soft end stop (k 22.6 N·m/rad).
    stiffness = drawn["stiffness.png"]
    commanded = stiffness["commanded (target)"]
    assert (commanded["y_min"], commanded["y_max"]) == (30.0, 250.0)
    estimate = stiffness["estimated k (firmware's table)"]
    assert 0.95 * 22.6 < estimate["y_min"] < 0.95 * 30.0 and estimate["y_max"] < 1.05 * 250.0
    # Torque mode asks 6 N·m; the spring's torque on the link peaks at the stiff wall (~11 N·m).
    torques = drawn["torques.png"]
    ref = torques["torque reference (torque mode)"]
    assert ref["y_min"] == ref["y_max"] == 6.0
    assert 10.0 < torques["spring torque on the link −T (estimate)"]["y_max"] < 13.0


def test_demo_writes_plots_and_data(demo):
    _, out = demo
    header = (out / "telemetry.csv").read_text().splitlines()[0].split(",")
    assert {"t_s", "q_l_rad", "k_Nm_per_rad", "motor2_drawn_J"} <= set(header)
    assert (out / "logs" / "vsa_firmware.log").read_text().strip()


def test_demo_refuses_bad_arguments_with_the_allowed_range():
    done = run_tool("demo", "--wall-angle", "5", "--no-netns")
    assert done.returncode == 2
    assert "--wall-angle 5.0: allowed 0.2 .. 1.5 rad" in done.stderr


# Wall-clock measurements of the loop: the only part of the summary a lockstep run does not fix.
WALL_CLOCK_KEYS = ("compute_max_ms", "read_p99_ms", "lateness_max_ms")


def _physics(summary: dict) -> dict:
    loop = {k: v for k, v in summary["loop"].items() if k not in WALL_CLOCK_KEYS}
    return {**summary, "loop": loop}


def test_two_lockstep_demos_give_identical_summaries(demo, tmp_path):
    # The script is keyed to the firmware's cycle (vsa_firmware --replay of the written script), so
    # a second run takes every command at the same cycle and the plant's seeded noise repeats.
    _, first = demo
    done = run_tool("demo", "--short", "--no-plots", "--out", str(tmp_path))
    assert done.returncode == 0, done.stdout + done.stderr
    a = json.loads((first / "summary.json").read_text())
    b = json.loads((tmp_path / "summary.json").read_text())
    assert _physics(a) == _physics(b)
    assert a["commands"]["sent"] > 50 and a["loop"]["cycles"] > 6000  # a whole --short session (6.3 s)
