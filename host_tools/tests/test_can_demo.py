# SPDX-License-Identifier: Apache-2.0
"""vsa_host.can_demo's pure parts: the drives' stats line, the namespace checks, candump
parsing and the bus's numbers, options and arguments. (The CAN session itself
runs in the vcan tier: tests/vcan/closed_loop.)"""
from __future__ import annotations

import struct
from pathlib import Path

import numpy as np
import pytest

from vsa_host import can_demo, plants
from vsa_host.can_demo import BITS_PER_FRAME, CanSessionOptions, Frame, bus_numbers, parse_candump, parse_drive_stats


def test_the_drives_stats_line_parses_with_each_node():
    line = ("stats steps=4324 late_ticks=0 rx=8662 tx=14529 tx_overruns=0 tx_errors=0 ignored=5 "
            "node1=CLOSED_LOOP_CONTROL/0x00000000 node2=IDLE/0x01000000 node3=IDLE/0x00000000/silent")
    dut_ = parse_drive_stats(line)
    assert dut_["steps"] == 4324 and dut_["ignored"] == 5 and dut_["tx"] == 14529
    assert dut_["nodes"][1] == {"state": "CLOSED_LOOP_CONTROL", "error": 0, "silent": False}
    assert dut_["nodes"][2]["error"] == 0x01000000
    assert dut_["nodes"][3]["silent"] is True


def test_a_line_that_is_not_stats_is_refused():
    with pytest.raises(ValueError, match="not a stats line"):
        parse_drive_stats("ok silence all")


def test_this_hosts_namespace_is_not_private_but_a_namespace_of_lo_and_can_is(monkeypatch, tmp_path):
    # The checks read /sys/class/net: fake one with lo and two CAN interfaces, then an ethernet one.
    net = tmp_path / "net"
    for name, kind in (("lo", 772), ("vcan0", 280), ("vcan1", 280)):
        (net / name).mkdir(parents=True)
        (net / name / "type").write_text(f"{kind}\n")
    real_listdir = plants.os.listdir
    monkeypatch.setattr(plants.os, "listdir",
                        lambda p: real_listdir(net) if p == "/sys/class/net" else real_listdir(p))
    monkeypatch.setattr(plants, "_interface_type", lambda n: int((net / n / "type").read_text()))
    assert plants.in_private_can_netns()
    (net / "eth0").mkdir()
    (net / "eth0" / "type").write_text("1\n")
    assert not plants.in_private_can_netns()


def test_the_private_namespace_command_makes_its_own_vcan_and_refuses_odd_names():
    argv = can_demo.private_can_argv(["python3", "-c", "1"], "vcan7")
    assert argv[1:3] == ["-n", "--"] and argv[-3:] == ["python3", "-c", "1"]
    script = argv[argv.index("-c") + 1]
    assert "ip link add dev vcan7 type vcan" in script and "224.0.0.0/4 dev lo" in script
    with pytest.raises(can_demo.CanDemoError, match="interface name"):
        can_demo.private_can_argv(["true"], "vcan0; reboot")


def candump_line(t_s: float, can_id: int, data: bytes | None) -> str:
    payload = "R" if data is None else data.hex().upper()
    return f"({t_s:.6f}) vcan0 {can_id:03X}#{payload}"


def lockstep_cycles(n: int, rtt_s: float) -> list[str]:
    """n lockstep cycles: two torques, then three estimates rtt_s after the second; a heartbeat a cycle."""
    lines, t = [], 100.0
    torque, estimate = struct.pack("<f", 0.1), struct.pack("<ff", 0.0, 0.0)
    for _ in range(n):
        lines += [candump_line(t, 1 << 5 | 0x0E, torque), candump_line(t + 1e-5, 2 << 5 | 0x0E, torque)]
        for node in (1, 2, 3):
            lines.append(candump_line(t + 1e-5 + rtt_s * node / 3, node << 5 | 0x09, estimate))
        lines.append(candump_line(t + 0.0015, 3 << 5 | 0x01, bytes(8)))
        t += 0.002
    return lines


def test_candump_lines_parse_with_rtr_and_other_lines_skipped():
    frames = parse_candump(["(1.500000) vcan0 061#R", "garbage", "(2.000000) vcan0 02E#CDCCCC3D00000000",
                            "(3.0) vcan0 1ABCDEF0#00"])
    assert [(f.node, f.cmd, f.data) for f in frames] == [(3, 0x01, None), (1, 0x0E, bytes.fromhex("CDCCCC3D00000000"))]


def test_bus_numbers_count_frames_per_cycle_load_and_round_trip():
    dut_ = bus_numbers(parse_candump(lockstep_cycles(100, 0.001)), rate_hz=500.0)
    assert dut_.cycles == 100 and dut_.frames == 600
    assert dut_.frames_per_cycle == pytest.approx(6.0)
    assert dut_.per_cycle["Set_Input_Torque"] == pytest.approx(2.0)
    assert dut_.per_cycle["Get_Encoder_Estimates"] == pytest.approx(3.0)
    assert dut_.load_at_rate == pytest.approx(6.0 * 500 * BITS_PER_FRAME / 1e6)
    assert dut_.load_at_1kHz == pytest.approx(6.0 * 1000 * BITS_PER_FRAME / 1e6)
    assert dut_.round_trip_ms["p50"] == pytest.approx(1.0, abs=1e-3) and dut_.round_trip_ms["n"] == 100
    assert "frames/cycle" in can_demo.format_bus(dut_)


def test_design_md_numbers_four_frames_at_1khz_are_54_percent():
    frames = [Frame(0.0, 1 << 5 | 0x0E, bytes(4)), Frame(0.0, 2 << 5 | 0x0E, bytes(4)),
              Frame(0.0, 1 << 5 | 0x09, bytes(8)), Frame(0.0, 2 << 5 | 0x09, bytes(8))]
    assert bus_numbers(frames, 1000.0).load_at_1kHz == pytest.approx(0.54)


def test_options_refuse_a_missing_can_config_and_accept_auto(tmp_path):
    CanSessionOptions().check()  # the vcan tier's configs, clock auto
    with pytest.raises(ValueError, match="can_config .*no such file"):
        CanSessionOptions(can_config=tmp_path / "none.yaml").check()
    with pytest.raises(ValueError, match="clock 'fast'"):
        CanSessionOptions(clock="fast").check()
    with pytest.raises(ValueError, match="realtime_telemetry_rate_hz"):
        CanSessionOptions(realtime_telemetry_rate_hz=0.0).check()


def test_arguments_are_checked_before_anything_starts(tmp_path, capsys):
    with pytest.raises(SystemExit):
        can_demo.parse_args(["--wall-angle", "2.0"])
    assert "--wall-angle 2.0" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        can_demo.parse_args(["--config", str(tmp_path / "missing.yaml")])
    assert "no such file" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        can_demo.parse_args(["--hal", "sim"])
    args = can_demo.parse_args(["--hal", "can", "--out", str(tmp_path / "o"), "--short"])
    assert args.short and args.firmware_clock == "lockstep"


def test_the_vm_command_shares_the_output_folder_and_runs_this_module(tmp_path):
    args = can_demo.parse_args(["--out", str(tmp_path / "o")])
    argv = can_demo.vm_argv(args, ["--out", str(tmp_path / "o")])
    assert Path(argv[0]).name == "vcan-run"
    assert argv[argv.index("--share-rw") + 1] == str(tmp_path / "o")
    rest = argv[argv.index("--") + 1:]
    assert rest[1:3] == ["-m", "vsa_host.can_demo"] and rest[-2:] == ["--out", str(tmp_path / "o")]


# What the vcan tier's actuator may change: the cycle's rate and the timeouts (tests/vcan/vcan_actuator.yaml).
# The rate and what follows from it (motor 1's loop delay is one period: 2 ms at the tier's 500 Hz;
# the reading age's bound is 1.5 periods), and the timeouts (the torque residual's spans 2.5 of this
# bus's torque reports); and the stiffness check not armed on the nominal table (this tier's plant
# runs the closed-form spring, not the elastica the table is made from: its spring is not the table's).
VCAN_CONTROL_CHANGES = {"rate_hz", "telemetry_rate_hz", "motor1_feedback_latency_s", "command_watchdog_s",
                        "feedback_timeout_s", "drive_ready_timeout_s", "reading_age_max_s", "torque_residual_time_s",
                        "stiffness_check_nominal_table"}


def test_the_vcan_actuator_is_the_default_one_but_for_rate_and_timeouts():
    import yaml

    from vsa_host.paths import DEFAULT_CONFIG

    vcan, default = (yaml.safe_load(Path(p).read_text()) for p in (can_demo.VCAN_ACTUATOR, DEFAULT_CONFIG))
    assert vcan.keys() == default.keys()
    for section in default:
        assert vcan[section].keys() == default[section].keys(), \
            f"{section}: keys differ from default_actuator.yaml (copy the new ones into vcan_actuator.yaml)"
        changed = {k for k in default[section] if vcan[section][k] != default[section][k]}
        allowed = VCAN_CONTROL_CHANGES if section == "control" else set()
        assert changed <= allowed, f"{section}: {sorted(changed - allowed)} differ from default_actuator.yaml"


@pytest.mark.parametrize("args, can", [("--hal can", True), ("--short --hal can --out x", True), ("--hal=can", True),
                                       ("--realtime", False), ("--out can", False), ("", False)])
def test_vsa_demo_dispatches_hal_can_to_this_module(args, can):
    import subprocess

    from vsa_host.paths import ROOT

    script = (f"source <(sed -n '/^demo_on_can()/,/^}}/p' {ROOT / 'host_tools' / 'vsa'}); "
              f"if demo_on_can {args}; then echo can; else echo sim; fi")
    out = subprocess.run(["bash", "-c", script], capture_output=True, text=True, check=True).stdout.strip()
    assert out == ("can" if can else "sim")
