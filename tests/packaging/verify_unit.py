#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""systemd-analyze verify of vsa-firmware.service, as the package installs it (ctest label package).

Stages the package's install component (cmake --install --component vsa-firmware) into a
temporary root, adds the host's systemd target units to it (the unit names network-online.target,
multi-user.target; verify loads its dependencies), and runs Debian 12's systemd 252
`systemd-analyze verify --root=STAGE --man=no --generators=no`. That exits 0 on settings it
ignores with a warning (a misspelt key, a bad value), so any line it prints fails the check too.
On top, the service's own policy: User=vsa, Type=notify, the watchdog, and the capability sets
(systemd accepts unknown capability names silently).

Then the check is shown to bite: each broken copy of the unit in BROKEN must be refused.
"""
import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

UNIT = "vsa-firmware.service"
CAPS = {"CAP_SYS_NICE", "CAP_IPC_LOCK", "CAP_NET_RAW"}
REQUIRED = {
    "User": "vsa",
    "Group": "vsa",
    "Type": "notify",
    "NotifyAccess": "main",
    "Restart": "on-failure",
    "EnvironmentFile": "-/etc/default/vsa-firmware",
    "ExecStart": "/usr/bin/vsa_firmware --config /etc/vsa/actuator.yaml --calibration /var/lib/vsa/calibration.yaml "
                 "--spring-table-if-present /etc/vsa/spring_table.bin $VSA_FIRMWARE_ARGS",
    "StateDirectory": "vsa",
    "NoNewPrivileges": "yes",
    "ProtectSystem": "strict",
    "LimitMEMLOCK": "infinity",
}
# (what is broken, old text, new text): each must make the check fail.
BROKEN = [
    ("misspelt type", "Type=notify", "Type=notfy"),
    ("misspelt key", "WatchdogSec=1s", "WatchdogSecs=1s"),
    ("missing binary", "ExecStart=/usr/bin/vsa_firmware ", "ExecStart=/usr/bin/vsa_firmwar "),
    ("misspelt section", "[Service]", "[Servce]"),
    ("unknown address family", "RestrictAddressFamilies=AF_UNIX AF_INET AF_CAN", "RestrictAddressFamilies=AF_UNIX AF_INET AF_BOGUS"),
    ("bad CPU list", "CPUAffinity=1-3", "CPUAffinity=x"),
    ("root user", "User=vsa", "User=root"),
    ("unknown capability", "CapabilityBoundingSet=CAP_SYS_NICE", "CapabilityBoundingSet=CAP_SYS_NICE CAP_BOGUS"),
    ("no watchdog", "WatchdogSec=1s\n", ""),
]


def settings(text):
    """Key -> value of the [Service] section (last one wins, as systemd's single-valued keys)."""
    section, out = None, {}
    for line in text.splitlines():
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        if line.startswith("["):
            section = line
            continue
        if section == "[Service]" and "=" in line:
            key, value = line.split("=", 1)
            out[key] = value
    return out


def policy_problems(text):
    s = settings(text)
    problems = [f"{k}={s.get(k)!r}, want {v!r}" for k, v in REQUIRED.items() if s.get(k) != v]
    watchdog = s.get("WatchdogSec", "")
    if not re.fullmatch(r"[0-9.]+(ms|s)?", watchdog):
        problems.append(f"WatchdogSec={watchdog!r}: the service must have a watchdog")
    for key in ("AmbientCapabilities", "CapabilityBoundingSet"):
        got = set(s.get(key, "").split())
        if got != CAPS:
            problems.append(f"{key}: {sorted(got)}, want exactly {sorted(CAPS)}")
    return problems


def verify(stage):
    """Problems with the unit installed in `stage` (empty: clean)."""
    unit = stage / "lib/systemd/system" / UNIT
    run = subprocess.run(
        ["systemd-analyze", "verify", f"--root={stage}", "--man=no", "--generators=no", UNIT],
        capture_output=True, text=True, timeout=60)
    problems = [line for line in (run.stdout + run.stderr).splitlines() if line.strip()]
    if run.returncode != 0:
        problems.append(f"systemd-analyze verify exited {run.returncode}")
    return problems + policy_problems(unit.read_text())


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build-dir", required=True, type=Path)
    args = ap.parse_args()
    if shutil.which("systemd-analyze") is None:
        sys.exit("verify_unit: systemd-analyze not found (Debian package systemd, in host_tools/setup/apt-packages.txt)")
    with tempfile.TemporaryDirectory(prefix="vsa_unit_") as tmp:
        stage = Path(tmp) / "root"
        env = dict(os.environ, DESTDIR=str(stage))
        subprocess.run(["cmake", "--install", str(args.build_dir), "--component", "vsa-firmware", "--prefix", "/usr"],
                       env=env, check=True, stdout=subprocess.DEVNULL, timeout=120)
        units = stage / "lib/systemd/system"
        for target in Path("/lib/systemd/system").glob("*.target"):
            shutil.copy(target, units / target.name)
        for path in ("usr/bin/vsa_firmware", "usr/lib/vsa-firmware/vsa-can-setup"):
            if not os.access(stage / path, os.X_OK):
                sys.exit(f"verify_unit: the package installs no executable /{path}")
        problems = verify(stage)
        if problems:
            print(f"verify_unit: {UNIT} has problems:", *problems, sep="\n  ")
            return 1
        print(f"verify_unit: {UNIT}: systemd-analyze verify clean, policy met")
        good = (units / UNIT).read_text()
        missed = []
        for what, old, new in BROKEN:
            assert old in good, f"the broken copy '{what}' no longer applies: '{old}' is not in the unit"
            (units / UNIT).write_text(good.replace(old, new, 1))
            found = verify(stage)
            print(f"verify_unit: broken copy ({what}): {'refused: ' + found[0] if found else 'NOT REFUSED'}")
            if not found:
                missed.append(what)
        (units / UNIT).write_text(good)
        if missed:
            print(f"verify_unit: the check let {len(missed)} broken copies pass: {', '.join(missed)}")
            return 1
        print(f"verify_unit: {len(BROKEN)} of {len(BROKEN)} broken copies refused")
    return 0


if __name__ == "__main__":
    sys.exit(main())
