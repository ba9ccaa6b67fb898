# SPDX-License-Identifier: Apache-2.0
"""vsa spring error: the nominal table against the plant's truth, its numbers (from --json) and its refusals."""
import json
import subprocess
import sys

import pytest
import yaml

from vsa_host.paths import DEFAULT_CONFIG, ROOT

SIM_CONFIG = ROOT / "config" / "sim_plant.yaml"
PERTURBED = ROOT / "config" / "sim_plant_perturbed.yaml"


def vsa_spring(*args):
    return subprocess.run([sys.executable, "-m", "vsa_host.cli", "spring", *map(str, args)], capture_output=True,
                          text=True, timeout=120)


def report(*args):
    done = vsa_spring("error", "--json", *args)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.strip().splitlines()
    assert len(lines) == 1, done.stdout
    return json.loads(lines[0])


def sim_config_with(tmp_path, **spring):
    """The shipped sim config with spring.KEY = VALUE for each of SPRING."""
    cfg = yaml.safe_load(SIM_CONFIG.read_text())
    cfg["spring"].update(spring)
    path = tmp_path / "sim.yaml"
    path.write_text(yaml.safe_dump(cfg))
    return path


def test_nominal_truth_reads_only_interpolation_error():
    r = report()  # the defaults: config/default_actuator.yaml against config/sim_plant.yaml
    assert r["truth"] == {"seed": 0, "eh3_factor": 1.0, "leaf_factors": [], "stiffness_factor": 1.0,
                          "roller_offset_m": 0.0}
    assert r["invalid"] == 0 and r["points"] == 81 * 201
    assert r["k"]["compared"] == r["points"] and 0 < r["tau"]["compared"] < r["points"]
    # Measured: 2.3e-8 in T, 1.5e-6 in k (the two tables' interpolation; tests/sim_plant/plant/spring_error_test).
    assert r["tau"]["max_rel_err"] < 1e-7
    assert r["k"]["max_rel_err"] < 1e-5


def test_a_pure_eh3_factor_reads_one_over_f_minus_one(tmp_path):
    r = report("--sim-config", sim_config_with(tmp_path, truth_seed=5, truth_eh3_spread=0.2, truth_leaf_spread=0.0,
                                               truth_roller_offset_m=0.0))
    f = r["truth"]["stiffness_factor"]
    assert f == pytest.approx(r["truth"]["eh3_factor"], rel=1e-15)  # the mean of 8 equal leaves, to round-off
    assert abs(f - 1.0) <= 0.2 and f != 1.0
    assert r["truth"]["leaf_factors"] == [r["truth"]["eh3_factor"]] * 8
    for out, bound in (("tau", 1e-7), ("k", 1e-5)):
        assert r[out]["max_signed_rel_err"] == pytest.approx(1.0 / f - 1.0, abs=bound / f)
        assert r[out]["max_rel_err"] == pytest.approx(abs(1.0 / f - 1.0), abs=bound / f)
        assert r[out]["rms_rel_err"] == pytest.approx(abs(1.0 / f - 1.0), abs=bound / f)


def test_the_shipped_perturbed_truth():
    r = report("--sim-config", PERTURBED)
    t = r["truth"]
    assert t["seed"] == 3
    assert abs(t["eh3_factor"] - 1.0) <= 0.2
    assert all(abs(leaf / t["eh3_factor"] - 1.0) <= 0.05 + 1e-12 for leaf in t["leaf_factors"])
    assert t["stiffness_factor"] == pytest.approx(sum(t["leaf_factors"]) / len(t["leaf_factors"]), rel=1e-15)
    assert abs(t["roller_offset_m"]) <= 0.0005
    f, o = t["stiffness_factor"], t["roller_offset_m"]
    # k ~ f / x_r^3 where the rollers really stand (x_r + o): the worst is at the stiff end, x_r_min.
    x_min = yaml.safe_load(DEFAULT_CONFIG.read_text())["spring"]["x_r_min_m"]
    assert r["k"]["max_at_x_r_m"] == pytest.approx(x_min)
    assert r["k"]["max_signed_rel_err"] == pytest.approx((1.0 + o / x_min) ** 3 / f - 1.0, abs=2e-3)
    assert r["k"]["rms_rel_err"] < r["k"]["max_rel_err"]
    assert r["tau"]["max_rel_err"] > 0.05  # a stiffness 8 % off reads as such, not as a round-off


def test_text_output_says_what_it_compared():
    done = vsa_spring("error", "--sim-config", PERTURBED)
    assert done.returncode == 0, done.stderr
    assert "spring truth: seed 3:" in done.stdout
    assert "  T  max " in done.stdout and "  k  max " in done.stdout
    assert "where |T| >" in done.stdout


def test_a_missing_file_is_named(tmp_path):
    for option in ("--config", "--sim-config"):
        done = vsa_spring("error", option, tmp_path / "nope.yaml")
        assert done.returncode == 2
        assert f"vsa spring: error: {option} {tmp_path / 'nope.yaml'}: no such file" in done.stderr, done.stderr


def test_a_bad_key_is_named(tmp_path):
    done = vsa_spring("error", "--sim-config", sim_config_with(tmp_path, truth_sead=3))
    assert done.returncode == 2
    assert "spring.truth_sead: unknown field" in done.stderr, done.stderr
    done = vsa_spring("error", "--sim-config", sim_config_with(tmp_path, truth_leaf_spread=1.2))
    assert done.returncode == 2
    assert "spring.truth_leaf_spread: must be in [0, 1)" in done.stderr, done.stderr
    assert "Traceback" not in done.stderr


def test_spring_needs_its_subcommand():
    done = vsa_spring()
    assert done.returncode == 2
    assert "error" in done.stderr
