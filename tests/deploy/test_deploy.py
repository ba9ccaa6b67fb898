# SPDX-License-Identifier: Apache-2.0
"""The deploy tier: `vsa flash` against a test board, end to end.

The test board (vsa_host.test_board) is a stand-in for the product's controller: an arm64 Debian 12
root (debootstrap, arm64 binaries through binfmt_misc + qemu-user-static) whose own sshd serves it
in a network namespace, joined by a veth pair to the "host side" namespace where this test runs
`vsa flash`, the sim plant and the LCM listener (multicast routed over the veth, ttl=1: nothing
leaves the two namespaces). A chroot has no systemd: the board's `systemctl` is the test-board
stand-in (vsa_host/board_systemctl.py), which runs the package's unit as systemd would (ExecStart
with EnvironmentFile, User, capabilities, NOTIFY_SOCKET, READY=1, WatchdogSec); the unit itself is
checked by `systemd-analyze verify` in the package's tests.

As a user of a board without CAN would, the test sets the board's /etc/default/vsa-firmware to the
sim HAL once, and flashes a config with a control cycle an emulated board keeps up with.

    .venv/bin/python -m pytest -m deploy tests/deploy      (root; VSA_DEPLOY_DEB=FILE picks the package)
"""
from __future__ import annotations

import hashlib
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "host_tools"))

from vsa_host import test_board  # noqa: E402
from vsa_host.paths import BUILD  # noqa: E402

pytestmark = pytest.mark.deploy

LCM_URL = "udpm://239.255.76.67:7667?ttl=1"
# The board's service arguments: the sim HAL over the veth; no SCHED_FIFO and no mlockall under
# qemu-user on a shared machine (a real board keeps the defaults).
BOARD_ARGS = f'VSA_FIRMWARE_ARGS="--hal sim --lcm-url {LCM_URL} --rt-priority 0 --no-mlockall"\n'
PLANT = BUILD / "sim_plant" / "lcm_server" / "vsa_sim_plant"
FLASH_TIMEOUT_S = 180  # the service and its identity, on an emulated board of a loaded machine
PY = str(ROOT / ".venv" / "bin" / "python") if (ROOT / ".venv" / "bin" / "python").exists() else sys.executable


def good_deb() -> Path:
    given = os.environ.get("VSA_DEPLOY_DEB")
    if given:
        return Path(given)
    found = sorted((ROOT / "build" / "board-aarch64" / "packages").glob("vsa-firmware_*_arm64.deb"),
                   key=lambda p: p.stat().st_mtime)
    if not found:
        pytest.skip("no arm64 package: run host_tools/vsa package --arch arm64 (or set VSA_DEPLOY_DEB=FILE)")
    return found[-1]


def board_config(out: Path) -> Path:
    """The product's actuator config with a 250 Hz cycle and a feedback timeout that rides through the
    emulator's stalls (the spring section is unchanged: the firmware's table check passes)."""
    text = (ROOT / "config" / "default_actuator.yaml").read_text()
    for key, value in (("rate_hz", "250.0"), ("telemetry_rate_hz", "50.0"), ("command_watchdog_s", "30.0"),
                       ("feedback_timeout_s", "1.0"), ("drive_ready_timeout_s", "5.0")):
        text, n = re.subn(rf"^(  {key}:)\s*[0-9.eE+-]+", rf"\g<1> {value}", text, count=1, flags=re.M)
        assert n == 1, f"control.{key} not found in default_actuator.yaml"
    out.write_text("# the deploy tier's actuator: default_actuator.yaml at 250 Hz for an emulated board\n" + text)
    return out


def broken_deb(good: Path, out_dir: Path, how: str) -> Path:
    """The good package, version bumped, with a firmware that is broken on purpose."""
    tree = out_dir / f"tree-{how}"
    shutil.rmtree(tree, ignore_errors=True)
    subprocess.run(["dpkg-deb", "-R", str(good), str(tree)], check=True)
    fw = tree / "usr" / "bin" / "vsa_firmware"
    if how == "exits":
        fw.write_text("#!/bin/sh\necho 'vsa_firmware: broken on purpose (deploy tier): exit 1' >&2\nexit 1\n")
    else:  # "silent": READY=1, then no watchdog and no identity
        fw.write_text("#!/usr/bin/python3\nimport os, socket, time\n"
                      "s = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)\n"
                      "s.sendto(b'READY=1', os.environ['NOTIFY_SOCKET'])\n"
                      "print('vsa_firmware: broken on purpose (deploy tier): ready, then silent', flush=True)\n"
                      "time.sleep(3600)\n")
    fw.chmod(0o755)
    control = tree / "DEBIAN" / "control"
    text = control.read_text()
    version = re.search(r"^Version: (.+)$", text, re.M).group(1)
    new_version = f"{version}+broken{how}"
    control.write_text(re.sub(r"^Version: .+$", f"Version: {new_version}", text, flags=re.M))
    md5 = tree / "DEBIAN" / "md5sums"
    if md5.exists():
        md5.unlink()  # dpkg does not need it; the firmware's line would be wrong
    deb = out_dir / f"vsa-firmware_{new_version}_arm64.deb"
    subprocess.run(["dpkg-deb", "--root-owner-group", "-b", str(tree), str(deb)], check=True, capture_output=True)
    return deb


@pytest.fixture(scope="module")
def board(tmp_path_factory):
    try:
        test_board.ensure_binfmt()
    except test_board.BoardUnavailable as e:
        pytest.skip(f"no test board here: {e}")
    if not PLANT.exists():
        pytest.skip(f"{PLANT} is not built: host_tools/vsa build")
    t0 = time.monotonic()
    cold = not (test_board.cached_root() / ".vsa-board-done").exists()
    b = test_board.up(tmp_path_factory.mktemp("board"), log=lambda m: print(m, flush=True))
    print(f"deploy: test board up in {time.monotonic() - t0:.1f} s ({'cold: debootstrap' if cold else 'warm'}), "
          f"systemctl on the board is the test-board stand-in for systemctl", flush=True)
    b.write("/etc/default/vsa-firmware", "# the test board has no CAN: the sim HAL, the plant on the host side\n"
            + BOARD_ARGS)
    plant = None
    try:
        cfg = board_config(b.dir / "board_actuator.yaml")
        plant = start_plant(b, cfg, "plant.log")
        b.config = cfg
        yield b
    finally:
        if plant is not None:
            stop_plant(plant)
        b.down()


def start_plant(b, config: Path, log_name: str) -> subprocess.Popen:
    """The sim plant on the host side of the veth (its channels follow the config's name)."""
    log = open(b.dir / log_name, "w")
    return subprocess.Popen(b.host_side([str(PLANT), "--config", str(config), "--sim-config",
                                         str(ROOT / "config" / "sim_plant.yaml"),
                                         "--lcm-url", LCM_URL, "--state-rate-hz", "0"]),
                            stdout=log, stderr=subprocess.STDOUT, start_new_session=True)


def stop_plant(plant: subprocess.Popen) -> None:
    plant.send_signal(signal.SIGTERM)
    try:
        plant.wait(timeout=10)
    except subprocess.TimeoutExpired:
        plant.kill()
        plant.wait(timeout=10)


def flash(board, *args: str) -> subprocess.CompletedProcess:
    argv = [PY, "-m", "vsa_host.flash", "--board", board.target, "--lcm-url", LCM_URL,
            "--timeout", str(FLASH_TIMEOUT_S), *[a for o in board.ssh_options() for a in ("--ssh-option", o)], *args]
    env = dict(os.environ, PYTHONPATH=str(ROOT / "host_tools"), VSA_BUILD=str(BUILD), VSA_ROOT=str(ROOT))
    t0 = time.monotonic()
    done = subprocess.run(board.host_side(argv), capture_output=True, text=True, env=env,
                          timeout=6 * FLASH_TIMEOUT_S)
    print(f"--- vsa flash {' '.join(args)}: exit {done.returncode} in {time.monotonic() - t0:.1f} s\n"
          f"{done.stdout}{done.stderr}", flush=True)
    return done


def calibrate(board) -> subprocess.CompletedProcess:
    """vsa calibrate from the host side, against the board's firmware over the veth."""
    argv = [PY, "-m", "vsa_host.calibrate", "--no-netns", "--lcm-url", LCM_URL]
    env = dict(os.environ, PYTHONPATH=str(ROOT / "host_tools"), VSA_BUILD=str(BUILD), VSA_ROOT=str(ROOT))
    done = subprocess.run(board.host_side(argv), capture_output=True, text=True, env=env, timeout=FLASH_TIMEOUT_S)
    print(f"--- vsa calibrate: exit {done.returncode}\n{done.stdout}{done.stderr}", flush=True)
    return done


def board_calibration(board) -> str:
    """sha256 of the board's kept calibration, "" without one."""
    done = board.ssh("sha256sum /var/lib/vsa/calibration.yaml", check=False)
    return done.stdout.split()[0] if done.returncode == 0 and done.stdout.split() else ""


def installed_version(board) -> str:
    return board.ssh("dpkg-query -W -f '${Version}' vsa-firmware").stdout.strip()


def identity_line(text: str) -> str:
    lines = [l for l in text.splitlines() if "identity:" in l or "runs again" in l]
    assert lines, f"no identity in the output:\n{text}"
    return lines[-1]


def test_flash_then_roll_back_broken_packages(board, tmp_path):
    good = good_deb()
    version = subprocess.run(["dpkg-deb", "-f", str(good), "Version"], capture_output=True, text=True,
                             check=True).stdout.strip()
    config_sha = hashlib.sha256(board.config.read_bytes()).hexdigest()

    # A dry run does nothing on the board.
    dry = flash(board, "--deb", str(good), "--config", str(board.config), "--dry-run")
    assert dry.returncode == 0, dry.stderr
    assert [int(n) for n in re.findall(r"^\[(\d)/7\]", dry.stdout, re.M)] == [1, 2, 3, 4, 5, 6, 7]
    assert "dpkg -i --force-confold" in dry.stdout
    assert board.ssh("dpkg-query -W vsa-firmware", check=False).returncode != 0, "the dry run installed something"

    # 1. The good package: installed, active, and its identity confirmed.
    ok = flash(board, "--deb", str(good), "--config", str(board.config))
    assert ok.returncode == 0, f"flash of the good package failed:\n{ok.stdout}\n{ok.stderr}"
    line = identity_line(ok.stdout)
    assert f"version " in line and "hal sim" in line and "aarch64-linux-gnu" in line, line
    assert config_sha[:16] in line, f"identity shows another config than {config_sha[:16]}: {line}"
    # The spring table made from the config went with it, and the service runs that file.
    table_sha = board.ssh("sha256sum /etc/vsa/spring_table.bin").stdout.split()[0]
    assert f"file /etc/vsa/spring_table.bin (nominal, from {board.config.name}, sha256 {table_sha})" in line, line
    assert installed_version(board) == version
    assert board.ssh("systemctl is-active vsa-firmware.service").stdout.strip() == "active"
    kept = board.ssh("cat /var/lib/vsa-flash/current").stdout.split()
    assert kept[0] == version and kept[1].endswith(".deb")
    # The service runs as the package's user, not root.
    user = board.ssh("ps -o user= -C vsa_firmware || true").stdout.split()
    assert user and all(u != "root" for u in user), f"vsa_firmware runs as {user}"

    # 1b. A calibration from the host: the firmware keeps it in its StateDirectory (not in the
    # package); the rollbacks below keep it, and the firmware they restore loads it.
    cal = calibrate(board)
    assert cal.returncode == 0, cal.stdout + cal.stderr
    kept_sha = board_calibration(board)
    assert kept_sha and f"kept on the board, sha256 {kept_sha}" in cal.stdout, (kept_sha, cal.stdout)

    # 2. A firmware that exits at start: the flash fails at the restart and rolls back.
    bad = broken_deb(good, tmp_path, "exits")
    failed = flash(board, "--deb", str(bad))
    assert failed.returncode == 1, failed.stdout
    assert "step restart" in failed.stderr, failed.stderr
    assert "broken on purpose" in failed.stdout + failed.stderr, "the service's log is not shown"
    assert f"runs the previous {version} again" in failed.stderr, failed.stderr
    assert config_sha[:16] in identity_line(failed.stdout)
    assert installed_version(board) == version
    assert board.ssh("systemctl is-active vsa-firmware.service").stdout.strip() == "active"

    # 3. A firmware that says READY=1 and then neither feeds the watchdog nor sends its identity.
    silent = broken_deb(good, tmp_path, "silent")
    failed = flash(board, "--deb", str(silent), "--timeout", "40")
    assert failed.returncode == 1, failed.stdout
    assert re.search(r"step (identity|restart)", failed.stderr), failed.stderr
    assert f"runs the previous {version} again" in failed.stderr, failed.stderr
    assert installed_version(board) == version
    log = board.ssh("journalctl -u vsa-firmware.service -n 400").stdout
    assert "Watchdog timeout" in log or "no identity" in failed.stderr, log[-2000:]
    # The calibration outlived two installs and two rollbacks, and the restored firmware loaded it.
    assert board_calibration(board) == kept_sha
    assert "calibration /var/lib/vsa/calibration.yaml: loaded" in log, log[-2000:]

    # 4. A named actuator: its config with `name: knee`, its plant on knee/ channels, --actuator knee.
    knee = tmp_path / "knee.yaml"
    knee.write_text("name: knee\n" + board.config.read_text())
    plant = start_plant(board, knee, "plant-knee.log")
    try:
        named = flash(board, "--deb", str(good), "--config", str(knee), "--actuator", "knee")
    finally:
        stop_plant(plant)
    assert named.returncode == 0, f"{named.stdout}\n{named.stderr}"
    assert "knee/VSA_IDENTITY" in named.stdout
    line = identity_line(named.stdout)
    assert "actuator knee," in line and hashlib.sha256(knee.read_bytes()).hexdigest()[:16] in line, line
