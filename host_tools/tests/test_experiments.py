# SPDX-License-Identifier: Apache-2.0
"""The paper's experiments on the simulated plant (quick variants): the numbers each figure is
about, read from the CSV it was drawn from and from results.json."""
from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from test_session_helpers import assert_pngs, require_private_netns, run_tool


@pytest.fixture(scope="module")
def experiments(tmp_path_factory):
    require_private_netns()
    out = tmp_path_factory.mktemp("experiments")
    done = {}
    for name in ("fig6a", "fig6b"):
        folder = out / name  # each its own results.json
        done[name] = (run_tool("experiments", name, "--quick", "--out", str(folder)), folder)
    return done


def results(folder, name):
    return json.loads((folder / "results.json").read_text())[name]


def fig6a_curve(rows, mode):
    """Plant torque against the deflection into the wall, ordered by deflection."""
    d = np.array([float(r["deflection_into_wall_rad"]) for r in rows if r["mode"] == mode])
    tau = np.array([float(r["torque_plant_Nm"]) for r in rows if r["mode"] == mode])
    order = np.argsort(d)
    return d[order], tau[order]


def test_fig6a_softer_pushes_less_than_stiffer_at_each_deflection_both_reach(experiments):
    done, out = experiments["fig6a"]
    assert done.returncode == 0, done.stdout + done.stderr
    assert_pngs(out, ["fig6a_torque_vs_deflection.png"], curves=False)
    rows = list(csv.DictReader(open(out / "fig6a_torque_vs_deflection.csv")))
    assert {r["mode"] for r in rows} == {"softer", "stiffer"}
    soft, stiff = fig6a_curve(rows, "softer"), fig6a_curve(rows, "stiffer")
    for mode, (d, _) in (("softer", soft), ("stiffer", stiff)):
        assert d.max() > 0.02, f"{mode} reached only {d.max():.4f} rad into the wall"
    # From the CSV itself: at 30, 60, 90 % of the deflection both reach, soft torque < stiff torque,
    # and by about the stiffness ratio (40 vs 300 N·m/rad: 7.5x; at least 3x).
    overlap = min(soft[0].max(), stiff[0].max())
    for d in overlap * np.array([0.3, 0.6, 0.9]):
        t_soft, t_stiff = float(np.interp(d, *soft)), float(np.interp(d, *stiff))
        assert 0 < t_soft < t_stiff / 3, f"at {d:.4f} rad: softer {t_soft:.3f} N·m vs stiffer {t_stiff:.3f} N·m"
    # results.json says the same numbers the summary line prints.
    r = results(out, "fig6a")
    for c in r["compare"]:
        assert c["softer_Nm"] == pytest.approx(float(np.interp(c["deflection_rad"], *soft)), rel=1e-6)
        assert c["stiffer_Nm"] == pytest.approx(float(np.interp(c["deflection_rad"], *stiff)), rel=1e-6)
        assert f"softer {c['softer_Nm']:.2f} < stiffer {c['stiffer_Nm']:.2f} N·m" in done.stdout


def test_fig6b_equilibrium_sweep_costs_under_a_tenth_of_the_deflected_one(experiments):
    done, out = experiments["fig6b"]
    assert done.returncode == 0, done.stdout + done.stderr
    assert_pngs(out, ["fig6b_stiffness_sweep.png"], curves=False)
    r = results(out, "fig6b")
    e = r["energy"]
    eq, de = e["equilibrium"]["sweep"]["drawn_J"], e["deflected"]["sweep"]["drawn_J"]
    assert 0 < eq < 0.1 * de
    assert r["sweep_energy_ratio"] == pytest.approx(eq / de)
    # Holding a stiffness at equilibrium costs motor 2 nothing but the copper loss of sensor noise,
    # and holding does no work at all, deflected or not (the paper's claim).
    assert e["equilibrium"]["hold"]["mean_drawn_W"] < 1e-3
    for case in ("equilibrium", "deflected"):
        assert abs(e[case]["hold"]["work_J"]) < 1e-5, case
    # After the sweep, 2 s of holding the stiffness it ended on: less than the sweep's own energy in
    # both cases (no kick at the hand-over; measured ~0.3 mJ against 27 and 530 mJ).
    for case in ("equilibrium", "deflected"):
        after = e[case]["after"]
        assert after["duration_s"] == pytest.approx(2.0, abs=0.01), case
        assert 0 <= after["drawn_J"] < e[case]["sweep"]["drawn_J"], case
        assert abs(after["work_J"]) < 1e-5, case
    assert r["k_range_Nm_per_rad"][1] > 10 * r["k_range_Nm_per_rad"][0]
    # The CSV the plot was drawn from: the energy drawn over each sweep is results.json's, and the
    # commanded stiffness spans the range.
    rows = list(csv.DictReader(open(out / "fig6b_stiffness_sweep.csv")))
    assert {row["case"] for row in rows} == {"equilibrium", "deflected"}
    for case in ("equilibrium", "deflected"):
        sweep = [row for row in rows if row["case"] == case and row["phase"] == "sweep"]
        drawn = [float(row["motor2_drawn_from_sweep_start_J"]) for row in sweep]
        k = [float(row["k_commanded_Nm_per_rad"]) for row in sweep]
        assert drawn[-1] - drawn[0] == pytest.approx(e[case]["sweep"]["drawn_J"], rel=0.05, abs=1e-5), case
        assert min(k) == pytest.approx(r["k_range_Nm_per_rad"][0], rel=0.05), case
        assert max(k) == pytest.approx(r["k_range_Nm_per_rad"][1], rel=0.05), case


def test_experiment_refuses_an_unknown_figure():
    done = run_tool("experiments", "fig7")
    assert done.returncode == 2 and "invalid choice: 'fig7'" in done.stderr


def test_a_second_run_gives_the_same_numbers(experiments, tmp_path):
    # The experiments are scripts keyed to the firmware's cycle: a second lockstep run draws the
    # same curve, sample for sample, and reports the same energies.
    _, first = experiments["fig6b"]
    done = run_tool("experiments", "fig6b", "--quick", "--out", str(tmp_path))
    assert done.returncode == 0, done.stdout + done.stderr
    assert (tmp_path / "fig6b_stiffness_sweep.csv").read_bytes() == (first / "fig6b_stiffness_sweep.csv").read_bytes()
    assert results(tmp_path, "fig6b")["energy"] == results(first, "fig6b")["energy"]
