# SPDX-License-Identifier: Apache-2.0
"""vsa flash without a board: its arguments, the package checks, the dry run, the version match,
and the test board's systemctl stand-in parsing a unit. (The deploy tier, tests/deploy, flashes the
arm64 test board end to end.)"""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from vsa_host import board_systemctl, flash
from vsa_host.paths import BUILD, DEFAULT_CONFIG, ROOT


def make_deb(tmp_path: Path, arch: str = "arm64", package: str = "vsa-firmware", version: str = "0.1.0~5.gabc1234",
             commit: str = "a" * 40) -> Path:
    tree = tmp_path / f"tree-{arch}-{package}"
    (tree / "DEBIAN").mkdir(parents=True)
    (tree / "DEBIAN" / "control").write_text(
        f"Package: {package}\nVersion: {version}\nArchitecture: {arch}\nMaintainer: t <t@example.invalid>\n"
        "Depends: adduser, libyaml-cpp0.7 (>= 0.7.0), libc6 (>= 2.34) | libc6-udeb\nDescription: test\n")
    doc = tree / "usr" / "share" / "doc" / "vsa-firmware"
    doc.mkdir(parents=True)
    (doc / "BUILD").write_text(f"package_version={version}\ngit_describe=abc1234\ngit_commit={commit}\n")
    deb = tmp_path / f"{package}_{version}_{arch}.deb"
    subprocess.run(["dpkg-deb", "--root-owner-group", "-b", str(tree), str(deb)], check=True, capture_output=True)
    return deb


def run_flash(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "vsa_host.flash", *args], capture_output=True, text=True,
                          cwd=ROOT / "host_tools", timeout=60)


@pytest.mark.parametrize("args, says", [
    (["--board", "root@b", "--actuator", "Knee"], "--actuator 'Knee': 1..32 characters"),
    (["--board", "root@b", "--lcm-url", "udpm://239.255.76.67:7667?ttl=2"], "ttl=0 or ttl=1"),
    (["--board", "root@b", "--lcm-url", "memq://"], "a udpm:// URL"),
    (["--board", "root@b", "--timeout", "0"], "--timeout 0.0: a number of seconds > 0"),
    (["--board", "root@b", "--config", "/nonexistent.yaml"], "--config /nonexistent.yaml: no such file"),
    (["--board", "root@b;rm -rf /"], "--board 'root@b;rm -rf /': [USER@]HOST"),
    (["--board", "root@b", "--arch", "armhf"], "invalid choice: 'armhf'"),
])
def test_bad_arguments_are_refused_naming_what_is_allowed(args, says):
    done = run_flash(*args)
    assert done.returncode == 2
    assert says in done.stderr


def test_dry_run_prints_seven_steps_and_touches_nothing(tmp_path):
    deb = make_deb(tmp_path)
    # An address nothing answers on: a dry run must not try it.
    done = run_flash("--board", "root@192.0.2.1", "--deb", str(deb), "--dry-run", "--actuator", "knee")
    assert done.returncode == 0, done.stderr
    steps = [line.split("]")[0] + "]" for line in done.stdout.splitlines() if line.startswith("[")]
    assert steps == [f"[{n}/7]" for n in range(1, 8)]
    assert "dpkg -i --force-confold" in done.stdout
    assert "systemctl restart vsa-firmware.service" in done.stdout
    assert "knee/VSA_IDENTITY" in done.stdout
    assert "dry run: nothing done" in done.stdout


def test_package_of_another_architecture_or_name_is_refused(tmp_path):
    amd = make_deb(tmp_path, arch="amd64")
    done = run_flash("--board", "root@192.0.2.1", "--deb", str(amd), "--dry-run")
    assert done.returncode == 1
    assert "step check: " in done.stderr and "is for amd64, not --arch arm64" in done.stderr
    other = make_deb(tmp_path, package="something-else")
    done = run_flash("--board", "root@192.0.2.1", "--deb", str(other), "--dry-run")
    assert done.returncode == 1 and "not vsa-firmware" in done.stderr
    not_deb = tmp_path / "x.deb"
    not_deb.write_text("no")
    done = run_flash("--board", "root@192.0.2.1", "--deb", str(not_deb), "--dry-run")
    assert done.returncode == 1 and "is not a Debian package" in done.stderr


def test_unreachable_board_names_the_step_and_the_remedy(tmp_path):
    deb = make_deb(tmp_path)
    done = run_flash("--board", "root@127.0.0.1", "--deb", str(deb), "--ssh-option", "Port=1",
                     "--ssh-option", "ConnectTimeout=3")
    assert done.returncode == 1
    assert "step check: ssh to 127.0.0.1 failed" in done.stderr
    assert "ssh-copy-id root@127.0.0.1" in done.stderr


def test_package_fields_depends_and_build_info(tmp_path):
    deb = make_deb(tmp_path)
    assert flash.deb_fields(deb) == {"Package": "vsa-firmware", "Version": "0.1.0~5.gabc1234", "Architecture": "arm64"}
    assert flash.depends_names(deb) == ["adduser", "libyaml-cpp0.7", "libc6"]
    info = flash.deb_build_info(deb)
    assert info["git_commit"] == "a" * 40 and info["git_describe"] == "abc1234"


@pytest.mark.parametrize("ident, package, commit, same", [
    ("abc1234", "0.1.0~12.gabc1234", "", True),
    ("abc1234-dirty", "0.1.0~12.gabc1234.dirty", "", True),
    ("v1.2.0-3-gabc1234", "1.2.0+3.gabc1234", "", True),
    ("v1.2.0", "1.2.0", "", True),
    ("unknown", "0.1.0~12.gabc1234", "abc1234" + "0" * 33, True),
    ("def5678", "0.1.0~12.gabc1234", "def5678" + "0" * 33, False),
    ("", "0.1.0", "", False),
])
def test_identity_version_against_package_version(ident, package, commit, same):
    assert flash.version_matches(ident, package, commit) is same


def test_expected_table_hash_comes_from_the_config():
    if not (BUILD / "host_tools" / "table_gen" / "vsa_table_gen").exists():
        pytest.skip("vsa_table_gen is not built")
    h = flash.table_hash_of(DEFAULT_CONFIG)
    assert h.startswith("0x") and len(h) == 18
    assert int(h, 16) != 0


def test_a_config_the_firmware_would_refuse_is_refused_at_check(tmp_path):
    if not (BUILD / "host_tools" / "table_gen" / "vsa_table_gen").exists():
        pytest.skip("vsa_table_gen is not built")
    bad = tmp_path / "bad.yaml"
    bad.write_text(DEFAULT_CONFIG.read_text().replace("rate_hz: 1000.0", "rate_hz: -5", 1))
    with pytest.raises(flash.FlashError) as e:
        flash.table_hash_of(bad)
    assert e.value.step == "check" and "is refused" in str(e.value)


def test_standin_reads_the_unit_as_systemd(tmp_path):
    unit = tmp_path / "x.service"
    unit.write_text("[Unit]\nDescription=x\n[Service]\nType=notify\nWatchdogSec=1s\n"
                    "Environment=A=1 \"B=two words\"\nEnvironmentFile=-/nonexistent\n"
                    "ExecStart=/usr/bin/prog --config /etc/x.yaml $ARGS \\\n  ${B} --last\n")
    u = board_systemctl.parse_unit(str(unit))
    assert board_systemctl.seconds(board_systemctl.last(u, "WatchdogSec"), 0) == 1.0
    assert board_systemctl.seconds("1min 30s", 0) == 90 and board_systemctl.seconds("500ms", 0) == 0.5
    env = board_systemctl.load_environment(u)
    assert env["A"] == "1" and env["B"] == "two words"
    env["ARGS"] = "--hal sim --lcm-url udpm://239.255.76.67:7667?ttl=1"
    prefixes, argv = board_systemctl.split_command(u["ExecStart"][0], env)
    assert argv == ["/usr/bin/prog", "--config", "/etc/x.yaml", "--hal", "sim", "--lcm-url",
                    "udpm://239.255.76.67:7667?ttl=1", "two words", "--last"]
    prefixes, argv = board_systemctl.split_command("+/usr/lib/x/setup $ARGS", env)
    assert prefixes == "+" and argv[0] == "/usr/lib/x/setup"


def test_test_board_says_why_it_cannot_run(tmp_path, monkeypatch):
    from vsa_host import test_board

    monkeypatch.setattr(test_board, "BINFMT", tmp_path / "no-such-dir" / "binfmt_misc")
    with pytest.raises(test_board.BoardUnavailable) as e:
        test_board.ensure_binfmt()
    text = str(e.value)
    assert "needs root" in text or "binfmt_misc cannot be mounted on" in text


def test_test_board_cache_key_follows_the_package_list(monkeypatch):
    from vsa_host import test_board

    key = test_board.cache_key()
    monkeypatch.setattr(test_board, "PACKAGES", test_board.PACKAGES + ("less",))
    assert test_board.cache_key() != key
