# SPDX-License-Identifier: Apache-2.0
"""vsa_host.session: sequence numbers, options, config overrides (unit); a real session with
the plant and the firmware, and a plant that dies at start (integration, private namespace)."""
from __future__ import annotations

import json
import textwrap
from pathlib import Path

import pytest
import yaml

from test_session_helpers import PY, require_private_netns
from vsa_host import netns
from vsa_host.paths import DEFAULT_CONFIG
from vsa_host.session import SequenceCounter, SessionOptions, with_overrides


class FakeClock:
    def __init__(self, ms: int):
        self.ns = ms * 1_000_000

    def __call__(self) -> int:
        return self.ns


def serial_ahead(a: int, b: int) -> bool:
    """b is after a the way the firmware compares sequences (int32 of the uint32 difference)."""
    d = (b - a) & 0xFFFFFFFF
    return 0 < d < 1 << 31


def test_sequence_strictly_increases_within_one_millisecond():
    clock = FakeClock(1_000)
    dut_ = SequenceCounter(clock)
    seqs = [dut_.next() for _ in range(5)]
    assert all(serial_ahead(a, b) for a, b in zip(seqs, seqs[1:]))


def test_sequence_increases_across_separate_counters():
    # Two invocations of vsa ctl, 80 ms apart: the second one's number is newer.
    first = SequenceCounter(FakeClock(5_000)).next()
    second = SequenceCounter(FakeClock(5_080)).next()
    assert serial_ahead(first, second)


def test_sequence_wraps_like_the_firmware_expects():
    clock = FakeClock((1 << 32) - 2)
    dut_ = SequenceCounter(clock)
    before = dut_.next()
    clock.ns += 5 * 1_000_000
    after = dut_.next()
    assert after < before and serial_ahead(before, after)


def test_options_refuse_a_bad_clock_and_a_missing_config(tmp_path):
    with pytest.raises(ValueError, match="clock 'fast': allowed lockstep, realtime"):
        SessionOptions(clock="fast").check()
    with pytest.raises(ValueError, match="no such file"):
        SessionOptions(config=tmp_path / "missing.yaml").check()


def test_config_overrides_change_only_that_key():
    text = with_overrides(DEFAULT_CONFIG, {"control.feedback_timeout_s": 0.1})
    got, base = yaml.safe_load(text), yaml.safe_load(DEFAULT_CONFIG.read_text())
    assert got["control"]["feedback_timeout_s"] == 0.1
    got["control"]["feedback_timeout_s"] = base["control"]["feedback_timeout_s"]
    assert got == base


def test_config_overrides_refuse_an_unknown_key():
    with pytest.raises(ValueError, match="control.no_such_key: .* has no such key"):
        with_overrides(DEFAULT_CONFIG, {"control.no_such_key": 1.0})


def run_in_private_netns(code: str, tmp_path: Path):
    require_private_netns()
    script = tmp_path / "session_script.py"
    script.write_text(textwrap.dedent(code))
    return netns.run_private([PY, str(script)], capture_output=True, text=True, timeout=120)


def test_a_session_runs_commands_and_collects_telemetry(tmp_path):
    done = run_in_private_netns(f"""
        import json
        from pathlib import Path
        from vsa_host.session import Session, SessionOptions
        with Session(SessionOptions(log_dir=Path({str(tmp_path / "logs")!r}))) as s:
            r = s.command("position", equilibrium_rad=0.2, stiffness_Nm_per_rad=100.0)
            s.wait(1.0)
            tel = s.telemetry()
            out = {{"reason": r.reason_name, "samples": len(tel["t_s"]), "span": float(tel["t_s"][-1]),
                    "q_l": float(tel["q_l_rad"][-1]), "k": float(tel["k_Nm_per_rad"][-1]),
                    "heartbeats": s.heartbeats, "trips": s.watchdog_trips()}}
        out["codes"] = s.stop()
        print(json.dumps(out))
    """, tmp_path)
    assert done.returncode == 0, done.stderr
    out = json.loads(done.stdout.strip().splitlines()[-1])
    assert out["reason"] == "accepted"
    assert out["span"] >= 1.0 and out["samples"] >= 150          # 200 Hz telemetry
    assert out["q_l"] == pytest.approx(0.2, abs=0.01)
    assert out["k"] == pytest.approx(100.0, rel=0.05)
    # Heartbeats are paced in firmware time but sent when this side gets to run: a lockstep firmware
    # on a loaded host can outrun it (seen: 1 in 1 s), so count that they flow, not how many.
    assert out["heartbeats"] >= 1 and out["trips"] == []         # the watchdog never took over
    assert set(out["codes"]) == {"vsa_firmware", "vsa_sim_plant"}


def test_a_plant_that_dies_at_start_is_reported_with_its_log(tmp_path):
    bad = tmp_path / "bad_sim.yaml"
    bad.write_text("integrator: {substep_hz: -1}\n")
    done = run_in_private_netns(f"""
        from pathlib import Path
        from vsa_host.session import Session, SessionError, SessionOptions
        try:
            with Session(SessionOptions(sim_config=Path({str(bad)!r}), start_timeout_s=10.0)):
                print("started")
        except SessionError as e:
            print("ERROR", e)
    """, tmp_path)
    assert done.returncode == 0, done.stderr
    assert "ERROR vsa_sim_plant" in done.stdout and "exited with status 2" in done.stdout
    assert "bad_sim.yaml" in done.stdout  # the plant's own message, from its log
