# SPDX-License-Identifier: Apache-2.0
"""vsa margins: the soak's script (unit), the residual ratios against a config (unit), a short
soak on the sim plant with no fault and every judged residual under its threshold (integration,
private namespace), bad arguments refused."""
from __future__ import annotations

import json
import subprocess
from types import SimpleNamespace

import pytest
import yaml

from test_session_helpers import PY, require_private_netns
from vsa_host import margins
from vsa_host.paths import DEFAULT_CONFIG, ROOT


def test_the_script_is_the_seeds_and_stays_inside_the_run():
    a, b = margins.soak_steps(3, 120.0), margins.soak_steps(3, 120.0)
    assert [(s.t_s, s.mode, s.fields) for s in a] == [(s.t_s, s.mode, s.fields) for s in b]
    assert [s.t_s for s in a] != [s.t_s for s in margins.soak_steps(4, 120.0)]
    assert all(s.t_s < 120.0 for s in a) and [s.t_s for s in a] == sorted(s.t_s for s in a)
    modes = {s.mode for s in a}
    assert {"position", "torque", "sweep"} <= modes  # moves, presses and sweeps all drawn in two minutes
    with pytest.raises(ValueError, match="must be > 0"):
        margins.soak_steps(1, 0.0)


def test_the_ratios_are_each_residual_over_its_threshold_and_an_unjudged_shaft_is_skipped():
    control = yaml.safe_load(DEFAULT_CONFIG.read_text())["control"]
    sample = SimpleNamespace(faults=0, stiffness_check_armed=1, reading_age_s=0.5 * control["reading_age_max_s"],
                             encoder_noise_rad=[0.25 * control["encoder_noise_max_motor1_rad"], 1.0, 0.0],
                             torque_residual_Nm=-0.5, tau_spring_Nm=5.0, stiffness_ratio=0.97, stiffness_judged=True)
    unjudged = SimpleNamespace(**{**sample.__dict__, "stiffness_ratio": 0.5, "stiffness_judged": False})
    report = margins.SoakReport(seed=1, duration_s=1.0, steps=0)
    margins.evaluate([sample, unjudged], control, lambda m: 0.25, report)
    got = {r.name: r for r in report.residuals}
    assert got["reading_age"].peak_ratio == pytest.approx(0.5)
    assert got["encoder_noise_motor1"].peak_ratio == pytest.approx(0.25)
    assert not got["encoder_noise_motor2"].judged and got["encoder_noise_motor2"].peak_ratio == 0.0
    bound = control["torque_residual_Nm"] + control["torque_residual_fraction"] * 5.0
    assert got["torque_residual"].peak_ratio == pytest.approx(0.5 / bound)
    assert got["torque_residual"].at_s == 0.25 and report.faults == []
    # The stiffness ratio where it was judged only (the held 0.5 is not).
    assert got["stiffness_ratio"].peak_ratio == pytest.approx(0.03 / control["stiffness_margin"])


def run_margins(*args: str, timeout: float = 300) -> subprocess.CompletedProcess:
    return subprocess.run([PY, "-m", "vsa_host.margins", *args], cwd=ROOT / "host_tools", capture_output=True,
                          text=True, timeout=timeout)


def test_a_short_soak_ends_without_a_fault_and_under_every_threshold(tmp_path):
    require_private_netns()
    done = run_margins("--minutes", "0.5", "--seed", "2", "--json", "--out", str(tmp_path))
    assert done.returncode == 0, done.stdout + done.stderr
    r = json.loads(done.stdout.strip().splitlines()[-1])
    assert r["faults"] == [] and r["first_fault_s"] is None
    assert r["stiffness_check_armed"]  # the plant's nominal spring: the session trusts the nominal table
    assert r["samples"] >= 0.9 * 30 * 200  # 200 Hz telemetry over the 30 s
    judged = {k: v for k, v in r["residuals"].items() if v["judged"]}
    assert {"encoder_noise_motor1", "encoder_noise_link", "torque_residual", "stiffness_ratio"} <= set(judged)
    assert all(0.0 < v["peak_ratio"] < 1.0 for k, v in judged.items() if k != "reading_age"), judged


@pytest.mark.parametrize("args, said", [
    (["--minutes", "0"], "--minutes 0.0: must be a number > 0"),
    (["--minutes", "nan"], "must be a number > 0"),
    (["--config", "/nonexistent.yaml"], "--config /nonexistent.yaml: no such file"),
])
def test_bad_arguments_are_refused_naming_what_is_allowed(args, said):
    done = run_margins(*args, "--no-netns", timeout=60)
    assert done.returncode == 2 and said in done.stderr, done.stderr
