# SPDX-License-Identifier: Apache-2.0
"""vsa ctl: bad arguments refused with the allowed range from the actuator config (no bus
needed); against a running demo, commands answered, status decoded, sequences increasing."""
from __future__ import annotations

import json

import pytest

from test_session_helpers import KeepRunningDemo, require_private_netns, run_tool


@pytest.mark.parametrize("args, message", [
    (["stiffness", "5000"], "stiffness 5000 N·m/rad is out of range: allowed 21.64 .. 1066.67 N·m/rad"),
    (["position", "0.1", "--stiffness", "3"], "stiffness 3 N·m/rad is out of range: allowed 21.64 .. 1066.67"),
    (["equilibrium", "4"], "equilibrium 4 rad is out of range: allowed -3 .. 3 rad"),
    (["torque", "20", "--stiffness", "250"], "torque 20 N·m is out of range at stiffness 250 N·m/rad: allowed "
                                             "-14.81 .. 14.81 N·m"),
    (["sweep", "--k-min", "30", "--k-max", "500", "--period", "0.1"],
     "sweep period 0.1 s is out of range: allowed 0.5 .. 3600 s"),
    (["sweep", "--k-min", "500", "--k-max", "30", "--period", "2"], "--k-min 500 must be below --k-max 30"),
])
def test_ctl_refuses_bad_arguments_with_the_allowed_range(args, message):
    done = run_tool("ctl", *args)
    assert done.returncode == 2, done.stdout + done.stderr
    assert message in done.stderr


def test_ctl_refuses_a_number_that_is_not_finite():
    done = run_tool("ctl", "stiffness", "nan")
    assert done.returncode == 2
    assert "stiffness must be finite, got 'nan'" in done.stderr


def test_ctl_without_a_session_says_how_to_get_one(monkeypatch, tmp_path):
    require_private_netns()
    env = dict(__import__("os").environ, TMPDIR=str(tmp_path))  # no session file there
    done = run_tool("ctl", "status", env=env)
    assert done.returncode == 1
    assert "vsa demo --keep-running" in done.stderr and "--no-netns" in done.stderr


@pytest.fixture(scope="module")
def running(tmp_path_factory):
    require_private_netns()
    with KeepRunningDemo(tmp_path_factory.mktemp("ctl_demo")) as demo:
        yield demo


def ctl(demo, *args):
    return run_tool("ctl", "--netns", str(demo.netns_pid), *args, timeout=60)


def test_ctl_status_decodes_the_telemetry(running):
    done = ctl(running, "status")
    assert done.returncode == 0, done.stderr
    for label in ("mode", "faults (latched)", "deflection", "stiffness", "torques", "loop timing"):
        assert label in done.stdout
    as_json = json.loads(ctl(running, "status", "--json").stdout)
    assert as_json["faults"] == 0 and as_json["k_Nm_per_rad"] > 0


def test_ctl_identity_names_what_runs(running):
    done = ctl(running, "identity", "--json")
    assert done.returncode == 0, done.stderr
    i = json.loads(done.stdout)
    assert i["actuator"] == "" and i["hal"] == "sim" and i["healthy"] is True and i["health"] == "ok"
    assert len(i["git_commit"]) == 40 or i["git_commit"] == "unknown"
    assert len(i["config_hash"]) == 64 and i["can_config_hash"] == ""
    assert i["spring_table_hash"].startswith("0x") and len(i["spring_table_hash"]) == 18
    assert i["cycles"] > 0 and i["uptime_us"] > 0
    shown = ctl(running, "status")
    assert shown.returncode == 0, shown.stderr
    for label in ("version", "spring table hash", "config sha256", "uptime", "health"):
        assert label in shown.stdout
    assert i["version"] in shown.stdout


def test_ctl_identity_of_an_absent_actuator_names_the_channel(running):
    done = ctl(running, "identity", "--actuator", "nobody")
    assert done.returncode == 1
    assert "no identity on nobody/VSA_IDENTITY" in done.stderr and "actuator nobody" in done.stderr


def test_ctl_refuses_a_bad_actuator_name():
    done = run_tool("ctl", "status", "--actuator", "Knee/1")
    assert done.returncode == 2
    assert "must be 1..32 characters of a-z, 0-9, '_' and '-', starting with a letter" in done.stderr


def test_ctl_commands_are_answered_and_sequences_increase(running):
    first = ctl(running, "position", "0.2", "--stiffness", "100")
    assert first.returncode == 0 and "accepted" in first.stdout, first.stdout + first.stderr
    second = ctl(running, "torque", "2", "--for", "0.3")  # a separate invocation: a newer sequence number
    assert second.returncode == 0 and "accepted" in second.stdout, second.stdout + second.stderr
    seqs = [int(line.split()[3]) for line in (first.stdout + second.stdout).splitlines() if "command" in line]
    assert seqs[1] > seqs[0]
    status = json.loads(ctl(running, "status", "--json").stdout)
    assert status["last_command_reason"] == 0 and status["commands_refused"] == 0


def test_ctl_clear_then_torque_is_refused_in_idle_with_a_hint(running):
    assert ctl(running, "clear").returncode == 0
    done = ctl(running, "torque", "1", "--stiffness", "100")
    assert done.returncode == 1
    assert "refused: invalid_in_state" in done.stdout and "enable first" in done.stdout


def test_ctl_home_drives_the_screw_into_its_stop_and_back(running):
    import re

    done = ctl(running, "home")
    assert done.returncode == 0, done.stdout + done.stderr
    m = re.search(r"vsa ctl: homed: x_r ([0-9.]+) mm, offset ([0-9.-]+) mm, mode (\w+)", done.stdout)
    assert m, done.stdout
    assert float(m.group(1)) == pytest.approx(53.0, abs=0.05)  # the stop at 55 mm, backed off by 2 mm
    # The plant's screw encoder is incremental: it read 0 where the rollers stood at power-up (initial.x_r_m).
    assert float(m.group(2)) == pytest.approx(35.0, abs=0.05)
    status = json.loads(ctl(running, "status", "--json").stdout)
    assert status["homed"] and status["homing_phase"] == 0
