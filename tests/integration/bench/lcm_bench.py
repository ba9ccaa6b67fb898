#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Benchmarks of the firmware and the plant across processes over LCM. They print numbers and
never fail on timing. Each runs in a private network namespace of its own.

    .venv/bin/python tests/integration/bench/lcm_bench.py lockstep [--cycles 20000] [--telemetry-rate-hz 1000]
        lockstep cycles per second: vsa_firmware --lockstep against vsa_sim_plant --clock lockstep
    .venv/bin/python tests/integration/bench/lcm_bench.py telemetry [--duration 60]
        telemetry at 1 kHz in real time: every message counted, gaps in the cycle numbers reported

(or: cmake --build build/host-release --target bench_lcm_lockstep / bench_lcm_telemetry)
"""
from __future__ import annotations

import argparse
import os
import re
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from vsa_host import lcm_util, netns
from vsa_host.paths import BUILD, ROOT

FIRMWARE = BUILD / "firmware" / "app" / "vsa_firmware"
PLANT = BUILD / "sim_plant" / "lcm_server" / "vsa_sim_plant"
CONFIG = ROOT / "host_tools" / "config" / "default_actuator.yaml"
SIM_CONFIG = ROOT / "host_tools" / "config" / "sim_plant.yaml"


def start(argv: list, log: Path) -> subprocess.Popen:
    return subprocess.Popen([str(a) for a in argv], stdout=open(log, "w"), stderr=subprocess.STDOUT)


def stop(proc: subprocess.Popen) -> int:
    if proc.poll() is None:
        os.kill(proc.pid, signal.SIGTERM)
    return proc.wait(timeout=30)


def summary(log: Path, prefix: str) -> str:
    lines = [line for line in log.read_text().splitlines() if line.startswith(prefix)]
    return lines[-1] if lines else f"(no '{prefix}' line in {log})"


def bench_lockstep(args, workdir: Path) -> None:
    plant = start([PLANT, "--config", CONFIG, "--sim-config", SIM_CONFIG, "--clock", "lockstep",
                   "--state-rate-hz", "100"], workdir / "plant.log")
    try:
        fw_log = workdir / "firmware.log"
        done = subprocess.run([str(FIRMWARE), "--config", str(CONFIG), "--lockstep", "--cycles", str(args.cycles),
                               "--telemetry-rate-hz", str(args.telemetry_rate_hz)],
                              stdout=open(fw_log, "w"), stderr=subprocess.STDOUT, timeout=600)
    finally:
        stop(plant)
    line = summary(fw_log, "vsa_firmware: stopped")
    print(line)
    print(summary(workdir / "plant.log", "vsa_sim_plant: stopped"))
    match = re.search(r"in ([0-9.]+) s \(([0-9]+) cycles/s\)", line)
    if done.returncode != 0 or not match:
        print(f"lockstep: the firmware exited {done.returncode}:\n{fw_log.read_text()}")
        return
    rate = int(match.group(2))
    print(f"RESULT lockstep: {args.cycles} cycles in {match.group(1)} s = {rate} cycles/s across processes "
          f"over LCM (telemetry {args.telemetry_rate_hz:g} Hz; goal >= 5000: {'met' if rate >= 5000 else 'NOT met'})")


def bench_telemetry(args, workdir: Path) -> None:
    t = lcm_util.types()
    lc = lcm_util.open_lcm()
    rec = lcm_util.Recorder(lc, [lcm_util.TELEMETRY])
    plant = start([PLANT, "--config", CONFIG, "--sim-config", SIM_CONFIG, "--clock", "realtime"],
                  workdir / "plant.log")
    firmware = start([FIRMWARE, "--config", CONFIG, "--telemetry-rate-hz", "1000", "--duration", str(args.duration)],
                     workdir / "firmware.log")
    # Count as they come; keep only what the count needs (a minute is 60,000 messages).
    received = gaps = missing = max_gap = 0
    last = None
    start_s = time.monotonic()
    try:
        while firmware.poll() is None or rec.poll(0.2) > 0:
            rec.poll(0.2)
            for m in rec.messages[lcm_util.TELEMETRY]:
                received += 1
                if last is not None and m.cycle != last + 1:
                    gaps += 1
                    missing += max(0, m.cycle - last - 1)
                    max_gap = max(max_gap, m.cycle - last - 1)
                last = m.cycle
            rec.messages[lcm_util.TELEMETRY].clear()
    finally:
        stop(firmware)
        stop(plant)
    wall_s = time.monotonic() - start_s
    print(summary(workdir / "firmware.log", "vsa_firmware: stopped"))
    print(summary(workdir / "plant.log", "vsa_sim_plant: stopped"))
    print(f"RESULT telemetry: {received} messages in {wall_s:.1f} s at 1 kHz, {missing} lost in {gaps} gaps "
          f"(largest {max_gap}); last cycle {last}")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="what", required=True)
    lock = sub.add_parser("lockstep", help="lockstep cycles per second across processes")
    lock.add_argument("--cycles", type=int, default=20000)
    lock.add_argument("--telemetry-rate-hz", type=float, default=1000.0)
    tele = sub.add_parser("telemetry", help="1 kHz telemetry in real time, counting lost messages")
    tele.add_argument("--duration", type=float, default=60.0, help="seconds (default 60)")
    args = parser.parse_args()
    for binary in (FIRMWARE, PLANT):
        if not binary.exists():
            print(f"lcm_bench: {binary} is not built (host_tools/vsa build)", file=sys.stderr)
            return 2
    netns.ensure_private()
    with tempfile.TemporaryDirectory(prefix="vsa_lcm_bench_") as tmp:
        {"lockstep": bench_lockstep, "telemetry": bench_telemetry}[args.what](args, Path(tmp))
    return 0


if __name__ == "__main__":
    sys.exit(main())
