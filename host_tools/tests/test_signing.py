# SPDX-License-Identifier: Apache-2.0
"""Signed commands, host side: the key file (made and checked as the firmware checks it), the tag
(the same bytes as the firmware's, vsa/app/command_auth.h), and against a demo run with a key:
the script's own commands signed, `vsa ctl --key` accepted, unsigned and wrongly signed ones
refused by the firmware's command receiver and counted in `vsa ctl status`."""
from __future__ import annotations

import json
import os
import stat

import pytest

from test_session_helpers import KeepRunningDemo, require_private_netns, run_tool
from vsa_host import lcm_util, signing

T = lcm_util.types()
HEX = bytes(range(32)).hex()


def write(path, text: str, mode: int):
    path.write_text(text)
    path.chmod(mode)
    return path


def test_keygen_makes_a_0600_key_of_32_random_bytes_and_never_overwrites(tmp_path):
    old = os.umask(0)  # the mode must not depend on the umask
    try:
        made = signing.keygen(tmp_path / "a.key")
    finally:
        os.umask(old)
    assert stat.S_IMODE(made.stat().st_mode) == 0o600
    assert len(signing.load_key(made)) == 32
    assert signing.load_key(made) != signing.load_key(signing.keygen(tmp_path / "b.key"))
    with pytest.raises(FileExistsError):
        signing.keygen(made)
    done = run_tool("signing", "--out", str(made))
    assert done.returncode == 1 and "File exists" in done.stderr


def test_a_key_file_of_64_hex_digits_loads(tmp_path):
    assert signing.load_key(write(tmp_path / "k", HEX + "\n", 0o600)) == bytes(range(32))
    assert signing.load_key(write(tmp_path / "r", HEX.upper(), 0o400)) == bytes(range(32))


@pytest.mark.parametrize("text, mode, says", [
    (HEX, 0o640, "mode 0640 lets group or others at it; allowed: 0600 or stricter"),
    (HEX, 0o604, "mode 0604"),
    (HEX[1:], 0o600, "holds 63 characters, not 64"),
    (HEX + "0", 0o600, "holds 65 characters, not 64"),
    (HEX + "\r\n", 0o600, "too long"),
    ("g" + HEX[1:], 0o600, "not hex digits"),
])
def test_a_bad_key_file_is_refused_naming_the_file_and_what_is_allowed(tmp_path, text, mode, says):
    path = write(tmp_path / "bad.key", text, mode)
    with pytest.raises(signing.KeyFileError) as e:
        signing.load_key(path)
    assert str(path) in str(e.value) and says in str(e.value) and "64 hex digits" in str(e.value)


def test_a_missing_key_file_is_refused(tmp_path):
    with pytest.raises(signing.KeyFileError, match="none.key: cannot open"):
        signing.load_key(tmp_path / "none.key")


def test_the_tag_is_the_firmwares():
    # tests/firmware/app/command_auth_test.cpp (MatchesThePythonSigner) holds the same pair.
    msg = lcm_util.command(42, T.actuator_command_t.MODE_POSITION, equilibrium_rad=0.5, stiffness_Nm_per_rad=200.0)
    msg.utime = 1_700_000_000_000_000
    assert signing.tag(msg, bytes(range(32))).hex() == \
        "f85fe5ab2a8ef0bdd17d3fcc154c4f75b3ee76a0e822698058fbaea3c90e6ae7"


def test_signed_commands_verify_and_any_change_breaks_them():
    key = bytes(range(32))
    msg = lcm_util.command(7, T.actuator_command_t.MODE_POSITION, key=key, equilibrium_rad=0.1,
                           stiffness_Nm_per_rad=50.0)
    assert signing.verify(msg, key)
    assert len(msg.encode()) == len(lcm_util.command(7, 0).encode())  # unsigned: the same size, tag zero
    assert bytes(lcm_util.command(7, 0).tag) == bytes(32)
    decoded = T.actuator_command_t.decode(msg.encode())
    assert signing.verify(decoded, key)
    decoded.equilibrium_rad = 0.2
    assert not signing.verify(decoded, key)
    assert not signing.verify(msg, bytes(31) + b"\x01")


def test_tools_take_the_key_from_the_environment(tmp_path, monkeypatch):
    path = write(tmp_path / "env.key", HEX, 0o600)
    monkeypatch.setenv(signing.KEY_ENV, str(path))
    assert signing.key_from(None) == bytes(range(32))
    from vsa_host.options import SessionOptions
    assert SessionOptions().command_key == path
    monkeypatch.delenv(signing.KEY_ENV)
    assert signing.key_from(None) is None and SessionOptions().command_key is None


# ---------------------------------------------------------------- against the firmware
@pytest.fixture(scope="module")
def signed_demo(tmp_path_factory):
    require_private_netns()
    folder = tmp_path_factory.mktemp("signed_demo")
    key = signing.keygen(folder / "actuator.key")
    with KeepRunningDemo(folder / "out", args=("--key", str(key))) as demo:
        demo.key = key
        demo.folder = folder
        yield demo


def ctl(demo, *args):
    return run_tool("ctl", "--netns", str(demo.netns_pid), *args, timeout=60)


def test_the_demo_signs_its_commands(signed_demo):
    summary = json.loads((signed_demo.out / "summary.json").read_text())
    assert summary.get("commands", {}).get("refused", 0) == 0, summary.get("commands")
    status = json.loads(ctl(signed_demo, "status", "--json").stdout)
    assert status["commands_signed"] == 1 and status["commands_accepted"] > 5
    assert status["commands_unsigned"] == status["commands_bad_tag"] == status["commands_replayed"] == 0


def test_ctl_signs_with_its_key_and_the_firmware_refuses_the_others(signed_demo):
    done = ctl(signed_demo, "--key", str(signed_demo.key), "position", "0.2", "--stiffness", "100")
    assert done.returncode == 0 and "accepted" in done.stdout, done.stdout + done.stderr
    before = json.loads(ctl(signed_demo, "status", "--json").stdout)
    unsigned = ctl(signed_demo, "position", "0.3", "--stiffness", "100")
    assert unsigned.returncode == 1
    assert "refused by the command receiver: unsigned" in unsigned.stdout, unsigned.stdout + unsigned.stderr
    other = signing.keygen(signed_demo.folder / "other.key")
    wrong = ctl(signed_demo, "--key", str(other), "position", "0.3", "--stiffness", "100")
    assert wrong.returncode == 1 and "refused by the command receiver: bad_tag" in wrong.stdout, wrong.stdout
    after = json.loads(ctl(signed_demo, "status", "--json").stdout)
    assert after["commands_unsigned"] == before["commands_unsigned"] + 1
    assert after["commands_bad_tag"] == before["commands_bad_tag"] + 1
    assert after["commands_accepted"] == before["commands_accepted"]
    assert after["equilibrium_target_rad"] == pytest.approx(0.2)
    shown = ctl(signed_demo, "status")
    assert "signed commands" in shown.stdout and "required" in shown.stdout and "bad tag 1" in shown.stdout


def test_ctl_refuses_a_loose_key_file_before_sending(tmp_path):
    loose = write(tmp_path / "loose.key", HEX, 0o644)
    done = run_tool("ctl", "--key", str(loose), "stiffness", "100")
    assert done.returncode == 2 and "mode 0644" in done.stderr, done.stderr
