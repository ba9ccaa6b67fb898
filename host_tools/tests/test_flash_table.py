# SPDX-License-Identifier: Apache-2.0
"""vsa flash ships the spring table made from --config (docs/design.md, The spring table as data):
the table file it makes, the steps that copy, install, keep and roll it back, and the identity
check that the board runs that very file. (The deploy tier flashes the arm64 test board end to end.)"""
from __future__ import annotations

import hashlib
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import pytest

from vsa_host import flash
from vsa_host.paths import BUILD, DEFAULT_CONFIG, ROOT

GEN = BUILD / "host_tools" / "table_gen" / "vsa_table_gen"
FIRMWARE = BUILD / "firmware" / "app" / "vsa_firmware"
needs_gen = pytest.mark.skipif(not GEN.exists(), reason="vsa_table_gen is not built")


def make_deb(tmp_path: Path, version: str = "0.1.0~5.gabc1234") -> Path:
    tree = tmp_path / "tree"
    (tree / "DEBIAN").mkdir(parents=True)
    (tree / "DEBIAN" / "control").write_text(
        f"Package: vsa-firmware\nVersion: {version}\nArchitecture: arm64\nMaintainer: t <t@example.invalid>\n"
        "Depends: adduser\nDescription: test\n")
    deb = tmp_path / f"vsa-firmware_{version}_arm64.deb"
    subprocess.run(["dpkg-deb", "--root-owner-group", "-b", str(tree), str(deb)], check=True, capture_output=True)
    return deb


@needs_gen
def test_the_table_file_carries_the_configs_hash_and_the_firmware_runs_it(tmp_path):
    out = tmp_path / "spring_table.bin"
    h = flash.make_table(DEFAULT_CONFIG, out)
    data = out.read_bytes()
    assert data[:8] == b"VSASPRNG"
    assert h == flash.table_hash_of(DEFAULT_CONFIG) and len(h) == 18 and int(h, 16) != 0
    # Same config, same bytes: the file is made deterministically (its sha256 is what the identity shows).
    again = tmp_path / "again.bin"
    flash.make_table(DEFAULT_CONFIG, again)
    assert again.read_bytes() == data
    # Other leaves: another hash.
    thick = tmp_path / "thick.yaml"
    thick.write_text(DEFAULT_CONFIG.read_text().replace("  thickness_m: 0.001\n", "  thickness_m: 0.00105\n", 1))
    assert "0.00105" in thick.read_text()
    assert flash.make_table(thick, tmp_path / "thick.bin") != h
    if FIRMWARE.exists():  # the firmware takes the file: --help lists the option, a bad file is refused early
        done = subprocess.run([str(FIRMWARE), "--config", str(thick), "--spring-table", str(out), "--cycles", "1"],
                              capture_output=True, text=True, timeout=30)
        assert done.returncode == 2 and "first difference: spring.thickness_m" in done.stderr, done.stderr


@needs_gen
def test_a_refused_config_makes_no_table(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(DEFAULT_CONFIG.read_text().replace("rate_hz: 1000.0", "rate_hz: -5", 1))
    with pytest.raises(flash.FlashError) as e:
        flash.make_table(bad, tmp_path / "t.bin")
    assert e.value.step == "check" and "is refused" in str(e.value)


def test_dry_run_with_a_config_ships_installs_keeps_its_table(tmp_path):
    deb = make_deb(tmp_path)
    done = subprocess.run([sys.executable, "-m", "vsa_host.flash", "--board", "root@192.0.2.1", "--deb", str(deb),
                           "--config", str(DEFAULT_CONFIG), "--dry-run"],
                          capture_output=True, text=True, cwd=ROOT / "host_tools", timeout=60)
    assert done.returncode == 0, done.stderr
    out = done.stdout
    assert "vsa_table_gen --config" in out and "--table-out TMP/spring_table.bin" in out
    assert "scp TMP/spring_table.bin root@192.0.2.1:/var/lib/vsa-flash/incoming/spring_table.bin" in out
    assert "install -m 0644 /var/lib/vsa-flash/incoming/spring_table.bin /etc/vsa/spring_table.bin" in out
    assert "cp /etc/vsa/spring_table.bin /var/lib/vsa-flash/before-flash.spring_table.bin" in out
    assert "cp /etc/vsa/spring_table.bin /var/lib/vsa-flash/0.1.0~5.gabc1234.spring_table.bin" in out


def ident(**fields):
    base = dict(version="abc1234", git_commit="a" * 40, spring_table_hash="0x00000000000000aa", config_hash="c" * 64,
                actuator="", spring_table_source="compiled-in (from default_actuator.yaml)")
    base.update(fields)
    return SimpleNamespace(**base)


def test_identity_must_name_the_shipped_table_file():
    sha = hashlib.sha256(b"table").hexdigest()
    expected = flash.Expected("0.1.0~1.gabc1234", "0x00000000000000aa", "c" * 64, table_sha256=sha)
    wrong = flash.identity_mismatches(ident(), expected)
    assert len(wrong) == 1 and "expected the file /etc/vsa/spring_table.bin shipped" in wrong[0]
    other = ident(spring_table_source=f"file /etc/vsa/spring_table.bin (nominal, from x.yaml, sha256 {'0' * 64})")
    assert flash.identity_mismatches(other, expected)
    right = ident(spring_table_source=f"file /etc/vsa/spring_table.bin (nominal, from x.yaml, sha256 {sha})")
    assert flash.identity_mismatches(right, expected) == []
    # Without --config nothing is shipped: whichever table runs, its hash is what counts.
    assert flash.identity_mismatches(ident(), flash.Expected("0.1.0~1.gabc1234", "0x00000000000000aa", "")) == []
    assert "table 0x00000000000000aa (compiled-in" in flash.describe_identity(
        SimpleNamespace(**vars(ident()), build_type="Release", target="t", hal="sim", health="ok"))


def test_the_unit_runs_the_table_file_where_it_exists():
    unit = (ROOT / "packaging" / "systemd" / "vsa-firmware.service").read_text()
    start = [l for l in unit.splitlines() if l.startswith("ExecStart=")]
    assert len(start) == 1 and start[0].startswith("ExecStart=/usr/bin/vsa_firmware ")
    assert f"--spring-table-if-present {flash.SPRING_TABLE} " in start[0]


@needs_gen
def test_the_generator_writes_both_forms_and_refuses_a_grid_the_firmware_cannot_load(tmp_path):
    done = subprocess.run([str(GEN), "--config", str(DEFAULT_CONFIG), "--out", str(tmp_path / "t.cpp"),
                           "--table-out", str(tmp_path / "t.bin")], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    h = f"0x{int.from_bytes((tmp_path / 't.bin').read_bytes()[24:32], 'little'):016x}"
    assert f".params_hash = {h}ULL" in (tmp_path / "t.cpp").read_text()  # one builder, one hash
    assert not (tmp_path / "t.bin.tmp").exists()
    done = subprocess.run([str(GEN), "--config", str(DEFAULT_CONFIG), "--table-out", str(tmp_path / "big.bin"),
                           "--n-w", "2000"], capture_output=True, text=True, timeout=120)
    assert done.returncode == 2 and "the firmware loads at most 1025 nodes along w" in done.stderr, done.stderr
    assert not (tmp_path / "big.bin").exists()
    done = subprocess.run([str(GEN), "--config", str(DEFAULT_CONFIG)], capture_output=True, text=True, timeout=120)
    assert done.returncode == 2 and "missing --out FILE.cpp or --table-out FILE" in done.stderr
