# SPDX-License-Identifier: Apache-2.0
"""Recorded runs replay as regression tests: the firmware takes the recorded commands at their
cycles (vsa_firmware --replay), so the replay repeats the run cycle for cycle."""
from __future__ import annotations

import csv
import json
import shutil

from test_session_helpers import require_private_netns, run_tool

from vsa_host import replay


def test_the_golden_session_replays_within_tolerance(tmp_path):
    require_private_netns()
    done = run_tool("replay", "--golden", "--out", str(tmp_path))
    assert done.returncode == 0, done.stdout + done.stderr
    assert "PASS" in done.stdout
    result = json.loads((tmp_path / "replay.json").read_text())
    setup = json.loads((replay.GOLDEN / "setup.json").read_text())
    assert result["commands"] == setup["commands"] > 50
    # Every recorded sample (50 Hz over the whole --short session, from the end of its bring-up)
    # compared on its own cycle.
    assert setup["first_cycle"] > 3000  # the bring-up: zero, homing (homing.timeout_s 3 s), zero
    assert result["samples_compared"] == result["samples_recorded"] == \
        (setup["cycles"] - setup["first_cycle"]) // 20 + 1
    assert all(f["ok"] for f in result["fields"].values())


def test_a_changed_behaviour_fails_the_replay(tmp_path):
    # The golden telemetry with the link 0.1 mrad off on one sample in the middle: a regression of
    # that size must fail (the tolerance on q_l is 1e-6 rad).
    require_private_netns()
    golden = tmp_path / "golden"
    shutil.copytree(replay.GOLDEN, golden)
    with open(golden / "telemetry.csv", newline="") as f:
        rows = list(csv.reader(f))
    col = rows[0].index("q_l_rad")
    middle = len(rows) // 2
    rows[middle][col] = repr(float(rows[middle][col]) + 1e-4)
    with open(golden / "telemetry.csv", "w", newline="") as f:
        csv.writer(f).writerows(rows)
    done = run_tool("replay", "--golden", str(golden), "--out", str(tmp_path / "out"))
    assert done.returncode == 1, done.stdout + done.stderr
    assert f"q_l_rad           max diff 0.0001" in done.stdout
    assert f"EXCEEDED at cycle {rows[middle][0]}" in done.stdout


def test_a_recorded_demo_replays_within_tolerance(tmp_path):
    require_private_netns()
    log = tmp_path / "demo.lcmlog"
    done = run_tool("demo", "--short", "--no-plots", "--out", str(tmp_path / "demo"), "--record", str(log))
    assert done.returncode == 0, done.stdout + done.stderr
    done = run_tool("replay", str(log), "--out", str(tmp_path / "replay"))
    assert done.returncode == 0, done.stdout + done.stderr
    assert "PASS" in done.stdout
    result = json.loads((tmp_path / "replay" / "replay.json").read_text())
    assert result["commands"] > 50
    assert result["samples_compared"] == result["samples_recorded"] > 1000  # 200 Hz, 6.3 s
    assert all(f["ok"] for f in result["fields"].values())


def test_a_named_actuators_recording_replays_on_its_own_channels(tmp_path):
    # A config with `name: knee` records knee/VSA_*; the replay takes the name from --config, and
    # without it says which actuator the log holds.
    require_private_netns()
    from vsa_host.paths import DEFAULT_CONFIG

    config = tmp_path / "knee.yaml"
    config.write_text("name: knee\n" + DEFAULT_CONFIG.read_text())
    log = tmp_path / "knee.lcmlog"
    done = run_tool("demo", "--short", "--no-plots", "--config", str(config), "--out", str(tmp_path / "demo"),
                    "--record", str(log))
    assert done.returncode == 0, done.stdout + done.stderr
    done = run_tool("replay", str(log), "--config", str(config), "--out", str(tmp_path / "replay"))
    assert done.returncode == 0, done.stdout + done.stderr
    assert "PASS" in done.stdout
    unnamed = run_tool("replay", str(log), "--out", str(tmp_path / "unnamed"))
    assert unnamed.returncode == 2
    assert "no VSA_COMMAND messages; the log has it for knee" in unnamed.stderr


def test_replay_refuses_a_log_without_commands(tmp_path):
    import lcm

    log = tmp_path / "empty.lcmlog"
    lcm.EventLog(str(log), "w", overwrite=True).close()
    done = run_tool("replay", str(log), "--no-netns")
    assert done.returncode == 2
    assert "no VSA_COMMAND messages" in done.stderr


def test_the_firmware_refuses_a_replay_log_it_cannot_use(tmp_path):
    # vsa_firmware --replay names the log and what is wrong, before anything runs.
    import subprocess

    from vsa_host.paths import DEFAULT_CONFIG, binary

    missing = subprocess.run([str(binary("firmware/app/vsa_firmware")), "--config", str(DEFAULT_CONFIG),
                              "--replay", str(tmp_path / "none.lcmlog")], capture_output=True, text=True, timeout=30)
    assert missing.returncode != 0
    assert "--replay: " in missing.stderr and "none.lcmlog: cannot read the log" in missing.stderr
