#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""The unit's capabilities are what the loop needs (ctest label package; root, util-linux setpriv).

Runs the built vsa_firmware (--hal sim, against vsa_sim_plant, in a private network namespace) as
an unprivileged uid with no new privileges and exactly the unit's AmbientCapabilities as ambient,
inheritable and bounding sets, as systemd starts it: the start-up banner must say
"SCHED_FIFO 80, mlockall". Then without CAP_SYS_NICE and CAP_IPC_LOCK: both must be refused (the
check can fail). RLIMIT_RTPRIO/RLIMIT_MEMLOCK stay at this host's defaults here (raising them needs
CAP_SYS_RESOURCE, which this machine's root lacks): the capabilities alone must carry the loop, and
the unit's LimitRTPRIO/LimitMEMLOCK are the second line.
"""
import argparse
import os
import shutil
import subprocess
import sys
from pathlib import Path

UID = 64123  # no passwd entry needed: setpriv sets the ids directly


def unit_caps(unit):
    for line in unit.read_text().splitlines():
        if line.startswith("AmbientCapabilities="):
            return line.split("=", 1)[1].split()
    sys.exit(f"unit_capabilities: no AmbientCapabilities= in {unit}")


def banner(build, source, caps):
    cfg = source / "host_tools/config"
    setpriv_caps = ",".join("+" + c.removeprefix("CAP_").lower() for c in caps)
    drop = "-all" + ("," + setpriv_caps if caps else "")
    firmware = [
        "setpriv", f"--reuid={UID}", f"--regid={UID}", "--clear-groups", f"--inh-caps={drop}",
        f"--ambient-caps={drop}", f"--bounding-set={drop}", "--no-new-privs",
        str(build / "firmware/app/vsa_firmware"), "--config", str(cfg / "default_actuator.yaml"),
        "--hal", "sim", "--duration", "0.5"]
    plant = [str(build / "sim_plant/lcm_server/vsa_sim_plant"), "--config", str(cfg / "default_actuator.yaml"),
             "--sim-config", str(cfg / "sim_plant.yaml"), "--duration", "3"]
    script = ("ip link set lo up; ip link set lo multicast on; ip route add 224.0.0.0/4 dev lo; "
              f"{' '.join(plant)} >/dev/null 2>&1 & plant=$!; sleep 0.3; {' '.join(firmware)}; rc=$?; "
              "kill $plant 2>/dev/null; wait $plant 2>/dev/null; exit $rc")
    # cwd /: the uid has no access to the build's parent folders' working directory otherwise.
    run = subprocess.run(["unshare", "-n", "sh", "-c", script], capture_output=True, text=True, timeout=60, cwd="/")
    lines = [line for line in run.stderr.splitlines() if line.startswith("vsa_firmware: hal sim")]
    if run.returncode != 0 or not lines:
        sys.exit(f"unit_capabilities: the firmware did not run (exit {run.returncode}):\n{run.stderr}")
    return lines[0]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build-dir", required=True, type=Path)
    ap.add_argument("--source-dir", required=True, type=Path)
    args = ap.parse_args()
    if os.geteuid() != 0 or shutil.which("setpriv") is None or shutil.which("unshare") is None:
        print("unit_capabilities: SKIPPED: needs root, setpriv and unshare (util-linux)")
        return 77
    caps = unit_caps(args.source_dir / "packaging/systemd/vsa-firmware.service")
    got = banner(args.build_dir, args.source_dir, caps)
    print(f"unit_capabilities: with {' '.join(caps)}: {got}")
    if "SCHED_FIFO 80, mlockall" not in got or "refused" in got:
        print("unit_capabilities: FAILED: the unit's capabilities do not carry SCHED_FIFO and mlockall")
        return 1
    fewer = [c for c in caps if c not in ("CAP_SYS_NICE", "CAP_IPC_LOCK")]
    got = banner(args.build_dir, args.source_dir, fewer)
    print(f"unit_capabilities: with {' '.join(fewer) or 'none'}: {got}")
    if "no SCHED_FIFO, no mlockall" not in got:
        print("unit_capabilities: FAILED: without CAP_SYS_NICE and CAP_IPC_LOCK both should be refused here")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
