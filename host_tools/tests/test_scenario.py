# SPDX-License-Identifier: Apache-2.0
"""The scenario loader (vsa_host.scenario): the shipped files load, bad files are refused with
file:line, the field and what is allowed; the schedule and the operator's script it writes; the
evaluation of a run's telemetry on hand-made columns."""
from __future__ import annotations

import math

import numpy as np
import pytest

from vsa_host import scenario

GOOD = """\
name: demo
hal: [sim, can]
end_s: 1.0
script:
  - {t_s: 0.05, mode: position, equilibrium_rad: 0.1, stiffness_Nm_per_rad: 100.0}
  - {t_s: 0.8, mode: position, equilibrium_rad: 0.1, stiffness_Nm_per_rad: 100.0, clear_faults: true}
faults:
  - {kind: silent, at_s: 0.5, until_s: 0.6, target: motor2}
expect:
  faults: [feedback_timeout]
  safe: zero_torque
  within_cycles: 3
  resumes: true
"""


def refused(text: str) -> str:
    with pytest.raises(scenario.ScenarioError) as e:
        scenario.loads(text, "s.yaml")
    return str(e.value)


def test_every_shipped_scenario_loads_and_they_are_at_least_twelve():
    paths = scenario.shipped()
    assert len(paths) >= 12
    names = [scenario.load(p).name for p in paths]
    assert len(set(names)) == len(names)
    # Every kind the issue names is covered by some scenario.
    kinds = {f.kind for p in paths for f in scenario.load(p).faults}
    assert kinds == set(scenario.FAULT_KINDS), set(scenario.FAULT_KINDS) - kinds


def test_a_good_file_loads():
    s = scenario.loads(GOOD, "s.yaml")
    assert s.name == "demo" and s.hal == ["sim", "can"] and s.seed == 1
    assert [st.t_s for st in s.script] == [0.05, 0.8]
    assert s.faults[0].kind == "silent" and s.faults[0].target == "motor2" and s.faults[0].line == 8
    assert s.expect["sim"].resumes and s.expect["can"].faults == ["feedback_timeout"]


@pytest.mark.parametrize("old, new, expected", [
    # unknown keys, with the allowed ones
    ("end_s: 1.0", "end_s: 1.0\ncolour: red",
     "s.yaml:4: colour: unknown key (allowed: name, description, hal, seed, end_s, config, wall_rad, script, faults, expect)"),
    ("target: motor2}", "target: motor2, speed: 3}",
     "s.yaml:8: faults[0].speed: unknown key (allowed: kind, at_s, until_s, target)"),
    # quoted numbers
    ("end_s: 1.0", "end_s: '1.0'", "s.yaml:3: end_s: must be a number > 0 (s), got the quoted string '1.0' "
                                   "(write the number without quotes)"),
    ("at_s: 0.5,", 'at_s: "0.5",', "s.yaml:8: faults[0].at_s: must be a number >= 0 (s), got the quoted string"),
    # unknown fault kinds, targets, modes, fault names
    ("kind: silent", "kind: gremlins", "s.yaml:8: faults[0].kind: unknown kind 'gremlins' (allowed: death, silent, "
                                       "drop, delay, corrupt"),
    ("target: motor2", "target: motor3", "s.yaml:8: faults[0].target: unknown target 'motor3' (allowed: all, motor1, "
                                         "motor2, link)"),
    ("faults: [feedback_timeout]", "faults: [feedback_timout]",
     "s.yaml:10: expect.faults: unknown name 'feedback_timout' (allowed: feedback_timeout, drive, bus"),
    # times out of order, and past the end
    ("t_s: 0.8", "t_s: 0.01", "s.yaml:6: script[1].t_s: 0.01 s comes before the previous step's 0.05 s: steps are "
                              "in time order"),
    ("until_s: 0.6", "until_s: 0.4", "s.yaml:8: faults[0].until_s: must be a number > at_s 0.5 (s), got 0.4"),
    ("at_s: 0.5,", "at_s: 1.5,", "s.yaml:8: faults[0].at_s: 1.5 s is past end_s 1 s"),
    # YAML 1.1's off/no: a bool where a name belongs
    ("safe: zero_torque", "safe: off", "s.yaml:11: expect.safe: must be text (zero_torque, hold, running, ride_or_idle), got False"),
    # a kind one of the HALs cannot inject
    ("kind: silent", "kind: bus_off", "s.yaml:8: faults[0].kind: bus_off cannot be injected on sim (it applies to: can)"),
    # missing keys, the parameter of a kind
    ("end_s: 1.0\n", "", "s.yaml:1: scenario: end_s is required"),
    ("kind: silent,", "kind: drop,", "s.yaml:8: faults[0]: percent is required"),
    ("kind: silent, at_s: 0.5, until_s: 0.6,", "kind: drop, at_s: 0.5, until_s: 0.6, percent: 120,",
     "s.yaml:8: faults[0].percent: must be number in (0, 100], got 120"),
])
def test_bad_files_are_refused_with_line_field_and_what_is_allowed(old, new, expected):
    assert old in GOOD
    message = refused(GOOD.replace(old, new, 1))
    assert message.startswith(expected), message


def test_duplicate_keys_name_both_lines():
    assert refused(GOOD.replace("end_s: 1.0", "end_s: 1.0\nseed: 2\nend_s: 2.0")) == \
        "s.yaml:5: end_s: given twice (first at line 3): each key once"
    # inside a flow mapping, and a whole section appended again
    assert refused(GOOD.replace("target: motor2}", "target: motor2, target: link}")).startswith(
        "s.yaml:8: target: given twice (first at line 8)")
    assert refused(GOOD + "expect:\n  faults: []\n").startswith("s.yaml:14: expect: given twice (first at line 9)")


def test_not_yaml_and_not_a_mapping():
    assert refused("name: [unclosed\n").startswith("s.yaml:")
    assert refused("- 1\n- 2\n").startswith("s.yaml:1: scenario: must be a mapping")


def test_resumes_needs_a_clear_in_the_script():
    assert "needs a script step with clear_faults: true" in refused(GOOD.replace(", clear_faults: true", ""))


def test_the_schedule_is_keyed_to_cycles():
    text = GOOD.replace("kind: silent, at_s: 0.5, until_s: 0.6, target: motor2",
                        "kind: delay, at_s: 0.5, until_s: 0.6, delay_ms: 3").replace("sim, can", "sim")
    s = scenario.loads(text, "s.yaml")
    # cycle_of(t) = round(t * rate) + 1: 0.5 s at 1 kHz is cycle 501; 3 ms is 3 cycles (1.5 at 500 Hz: 2).
    assert scenario.schedule_text(s, 1000.0).splitlines()[1:] == ["seed 1", "delay 501 601 all 3"]
    assert scenario.schedule_text(s, 500.0).splitlines()[-1] == "delay 251 301 all 2"


def test_the_operators_faults_are_in_the_script():
    s = scenario.loads(GOOD.replace("kind: silent, at_s: 0.5, until_s: 0.6, target: motor2",
                                    "kind: command_flood, at_s: 0.5, until_s: 0.51, per_cycle: 3"), "s.yaml")
    steps, end_s = scenario.operator_script(s, 1000.0)
    assert end_s == 1.0
    assert len(steps) == 2 + 10 * 3  # 10 cycles of 3 commands
    assert [st.t_s for st in steps] == sorted(st.t_s for st in steps)
    again, _ = scenario.operator_script(s, 1000.0)  # seeded: the same flood
    assert repr([st.fields for st in again]) == repr([st.fields for st in steps])
    silent = scenario.loads(GOOD.replace("kind: silent, at_s: 0.5, until_s: 0.6, target: motor2",
                                         "kind: operator_silent, at_s: 0.5"), "s.yaml")
    steps, end_s = scenario.operator_script(silent, 1000.0)
    assert end_s == 0.5 and [st.t_s for st in steps] == [0.05]  # the clear at 0.8 s is never sent


def columns(n: int, fault_at: int | None, off_at: int | None, clear_at: int | None = None) -> dict:
    """Telemetry of cycles 1..n: a fault latched at fault_at, drives off from off_at, cleared at clear_at."""
    cycles = np.arange(1, n + 1)
    faults = np.where((cycles >= (fault_at or n + 1)) & (cycles < (clear_at or n + 1)), 1, 0)
    off = (cycles >= (off_at or n + 1)) & (cycles < (clear_at or n + 1))
    return {"cycle": cycles, "faults": faults, "enabled": (~off).astype(int),
            "motor1_torque_Nm": np.where(off, 0.0, 0.3), "motor2_torque_Nm": np.where(off, 0.0, 0.01),
            "watchdog_tripped": np.zeros(n, int), "q_l_rad": np.zeros(n)}


def test_evaluate_counts_cycles_to_safe_and_checks_the_clear():
    s = scenario.loads(GOOD, "s.yaml")  # silent at 0.5 s = cycle 501, clear at 0.8 s = cycle 801
    r = scenario.evaluate(s, "sim", columns(1000, 503, 503, 801), 1000.0, 0.5)
    assert r.passed, r.failures
    assert r.raised == ["feedback_timeout"] and r.cycles_to_safe == 2
    assert scenario.evaluate(s, "sim", columns(1000, 503, 503, 801), 1000.0, 0.5, [(503, 1)]).passed
    wrong = scenario.evaluate(s, "sim", columns(1000, 503, 503, 801), 1000.0, 0.5, [(503, 2)])
    assert "events name ['drive'], telemetry ['feedback_timeout']" in wrong.failures
    late = scenario.evaluate(s, "sim", columns(1000, 503, 505, 801), 1000.0, 0.5)
    assert late.cycles_to_safe == 4 and "zero_torque only 4 cycles after the fault, allowed 3" in late.failures[0]


def test_may_raise_allows_a_fault_without_requiring_it():
    s = scenario.loads(GOOD.replace("  within_cycles: 3", "  within_cycles: 3\n  may_raise: [drive]"), "s.yaml")
    tel = columns(1000, 503, 503, 801)
    assert scenario.evaluate(s, "sim", tel, 1000.0, 0.5).passed
    tel["faults"][600:800] = 3  # feedback_timeout and drive
    assert scenario.evaluate(s, "sim", tel, 1000.0, 0.5).passed
    tel["faults"][600:800] = 5  # feedback_timeout and bus: not allowed
    assert "faults raised ['feedback_timeout', 'bus']" in scenario.evaluate(s, "sim", tel, 1000.0, 0.5).failures[0]


def test_evaluate_refuses_self_clearing_faults_nan_and_no_resume():
    s = scenario.loads(GOOD, "s.yaml")
    tel = columns(1000, 503, 503, 801)
    tel["faults"][600:700] = 0  # cleared itself at cycle 601
    tel["q_l_rad"][900] = math.nan
    r = scenario.evaluate(s, "sim", tel, 1000.0, 0.5)
    assert any("cleared themselves at cycle 601" in f for f in r.failures)
    assert any("telemetry q_l_rad not finite at cycle 901" in f for f in r.failures)
    stuck = scenario.evaluate(s, "sim", columns(1000, 503, 503, None), 1000.0, 0.5)
    assert any("did not resume after clear_faults at cycle 801" in f for f in stuck.failures)


def test_the_table_has_a_row_each():
    rows = scenario.table([scenario.Result("a", "sim", ["drive"], 2, 3, "zero_torque"),
                           scenario.Result("b", "can", [], None, 0, "running", ["never running"])]).splitlines()
    assert rows[0].split("|")[1:6] == [" scenario ", " HAL ", " fault raised ", " cycles to safe             ",
                                       " result "] or "cycles to safe" in rows[0]
    assert "PASS" in rows[2] and "FAIL: never running" in rows[3]


def test_a_stall_is_the_hosts_not_in_the_plants_schedule_and_sim_only_for_now():
    text = GOOD.replace("kind: silent, at_s: 0.5, until_s: 0.6, target: motor2", "kind: stall, at_s: 0.5, duration_ms: 50")
    s = scenario.loads(text.replace("sim, can", "sim"), "s.yaml")
    assert s.faults[0].kind == "stall" and s.faults[0].params == {"duration_ms": 50.0}
    assert scenario.schedule_text(s, 1000.0).splitlines()[1:] == ["seed 1"]
    with pytest.raises(scenario.ScenarioError, match="stall cannot be injected on can"):
        scenario.loads(text, "s.yaml")
    with pytest.raises(scenario.ScenarioError, match="duration_ms"):
        scenario.loads(text.replace(", duration_ms: 50", "").replace("sim, can", "sim"), "s.yaml")


def test_ride_or_idle_takes_running_or_a_latched_zero_torque_but_not_torque_with_a_fault():
    s = scenario.loads(GOOD.replace("safe: zero_torque", "safe: ride_or_idle").replace(
        "  within_cycles: 3", "  within_cycles: 0\n  may_raise: [drive]").replace("faults: [feedback_timeout]", "faults: []"),
        "s.yaml")
    assert scenario.evaluate(s, "sim", columns(1000, None, None), 1000.0, 0.5).passed  # rode through
    idled = columns(1000, 503, 503, 801)
    idled["faults"] = np.where(idled["faults"] != 0, 2, 0)  # drive: the drives' watchdog
    assert scenario.evaluate(s, "sim", idled, 1000.0, 0.5).passed
    late = columns(1000, 503, 506, 801)
    late["faults"] = np.where(late["faults"] != 0, 2, 0)
    assert any("not ride_or_idle again at cycle 503" in f for f in scenario.evaluate(s, "sim", late, 1000.0, 0.5).failures)


def test_a_wall_is_a_finite_angle():
    s = scenario.loads(GOOD.replace("end_s: 1.0", "end_s: 1.0\nwall_rad: 0.3"), "s.yaml")
    assert s.wall_rad == 0.3
    with pytest.raises(scenario.ScenarioError, match="wall_rad: must be a finite number"):
        scenario.loads(GOOD.replace("end_s: 1.0", "end_s: 1.0\nwall_rad: .inf"), "s.yaml")


def test_a_void_stall_run_is_a_skip_with_its_reason_not_a_pass():
    r = scenario.Result("stall_x", "sim", [], 0, 0, "ride_or_idle", skipped="too busy")
    assert r.passed and "SKIP: too busy" in scenario.table([r])
    assert scenario.stall_table([r]) == ""


def test_the_fault_names_a_scenario_may_expect_are_telemetrys():
    from vsa_host import telemetry

    assert scenario.FAULT_BITS == tuple(n for n in telemetry.fault_names(0xFFFFFFFF) if not n.startswith("unknown"))
