# SPDX-License-Identifier: Apache-2.0
"""The virtual board (vsa_host.board_vm): its QEMU command line, its cache key, its errors, without a VM;
and, with VSA_BOARD_VM=1 only, a booted board end to end (systemd, journald, CAN can0 -> can1, a reboot)."""
from __future__ import annotations

import os
import shutil
import sys
import textwrap
import time
from pathlib import Path

import pytest

from vsa_host import board_vm, test_board
from vsa_host.board_vm import BoardError, BoardImage, QemuOptions, VirtualBoard


def options(tmp_path: Path, **kw) -> QemuOptions:
    base = dict(kernel=tmp_path / "vmlinuz", initrd=tmp_path / "initrd.img", drive=tmp_path / "root.qcow2",
                console=tmp_path / "console.log", port=40022)
    base.update(kw)
    return QemuOptions(**base)


def values(argv: list[str], flag: str) -> list[str]:
    return [argv[i + 1] for i, a in enumerate(argv[:-1]) if a == flag]


# ---------------------------------------------------------------------------------------------
# The QEMU command line

def test_the_network_is_the_user_network_restricted_to_a_loopback_forward(tmp_path):
    argv = board_vm.qemu_argv(options(tmp_path, port=40022))
    assert "-nodefaults" in argv  # no default NIC (an unrestricted user network) beside ours
    assert not {"-net", "-nic"} & set(argv)
    netdevs = values(argv, "-netdev")
    assert netdevs == ["user,id=net0,restrict=on,hostfwd=tcp:127.0.0.1:40022-:22"]
    assert "virtio-net-pci,netdev=net0" in values(argv, "-device")
    forwards = [part for n in netdevs for part in n.split(",") if part.startswith(("hostfwd", "guestfwd"))]
    assert forwards == ["hostfwd=tcp:127.0.0.1:40022-:22"]


def test_the_board_boots_debian_s_kernel_on_virt_with_its_console_in_a_file(tmp_path):
    o = options(tmp_path, drive=tmp_path / "a,b" / "root.qcow2")
    argv = board_vm.qemu_argv(o)
    assert argv[0] == "qemu-system-aarch64"
    assert values(argv, "-M") == ["virt"] and values(argv, "-cpu") == ["cortex-a72"]
    assert values(argv, "-smp") == ["2"] and values(argv, "-m") == ["1024"] and values(argv, "-accel") == ["tcg"]
    assert "-nographic" in argv and values(argv, "-monitor") == ["none"]
    assert values(argv, "-kernel") == [str(o.kernel)] and values(argv, "-initrd") == [str(o.initrd)]
    assert values(argv, "-append") == ["root=/dev/vda rw console=ttyAMA0"]
    assert values(argv, "-serial") == [f"file:{o.console}"]
    drive = values(argv, "-drive")[0]
    assert drive.startswith(f"file={tmp_path}/a,,b/root.qcow2,format=qcow2,")  # a comma in a path, doubled
    assert "virtio-blk-pci,drive=rootdisk" in values(argv, "-device")
    assert values(board_vm.qemu_argv(options(tmp_path, append="loglevel=7")), "-append") == [
        "root=/dev/vda rw console=ttyAMA0 loglevel=7"]


def test_ctucan_is_one_card_with_both_channels_on_one_bus(tmp_path):
    argv = board_vm.qemu_argv(options(tmp_path, can="ctucan"))
    assert values(argv, "-object") == ["can-bus,id=canbus0"]
    cans = [d for d in values(argv, "-device") if "can" in d]
    assert cans == ["ctucan_pci,canbus0=canbus0,canbus1=canbus0"]


def test_kvaser_is_two_cards_on_one_bus(tmp_path):
    argv = board_vm.qemu_argv(options(tmp_path, can="kvaser"))
    assert values(argv, "-object") == ["can-bus,id=canbus0"]
    assert [d for d in values(argv, "-device") if "can" in d] == ["kvaser_pci,canbus=canbus0"] * 2


def test_an_unknown_can_controller_or_port_is_refused(tmp_path):
    with pytest.raises(BoardError, match="unknown CAN controller 'mcp2515'"):
        board_vm.qemu_argv(options(tmp_path, can="mcp2515"))
    with pytest.raises(BoardError, match="not a TCP port"):
        board_vm.qemu_argv(options(tmp_path, port=70000))
    with pytest.raises(BoardError, match="unknown CAN controller"):
        VirtualBoard(tmp_path, can="mcp2515")


def test_auto_takes_the_can_controller_the_image_s_kernel_has_a_driver_for(tmp_path):
    image = fake_image(tmp_path)
    (image.dir / "info.json").write_text('{"kernel": "6.1.0-1-arm64", "can_drivers": {"kvaser": "m"}}')
    assert board_vm.resolve_can("auto", image) == "kvaser"
    assert board_vm.resolve_can("kvaser", image) == "kvaser"
    with pytest.raises(board_vm.BoardUnavailable, match=r"does not build CONFIG_CAN_CTUCANFD_PCI.*use kvaser \(--can kvaser\)"):
        board_vm.resolve_can("ctucan", image)
    (image.dir / "info.json").write_text('{"can_drivers": {"ctucan": "m", "kvaser": "m"}}')
    assert board_vm.resolve_can("auto", image) == "ctucan"
    (image.dir / "info.json").write_text('{"can_drivers": {}}')
    with pytest.raises(board_vm.BoardUnavailable, match="builds no driver"):
        board_vm.resolve_can("auto", image)


def test_a_free_port_is_on_loopback():
    import socket

    port = board_vm.free_loopback_port()
    with socket.socket() as s:
        s.bind(("127.0.0.1", port))


# ---------------------------------------------------------------------------------------------
# The cache

def test_the_image_holds_what_boots_and_the_firmware_s_depends():
    pkgs = board_vm.vm_packages()
    assert len(pkgs) == len(set(pkgs))
    for p in ("systemd", "systemd-sysv", "udev", "dbus", "openssh-server", "linux-image-arm64", "kmod", "iproute2",
              "can-utils", *test_board.PACKAGES):
        assert p in pkgs


def test_the_cache_key_follows_the_package_lists_and_the_recipe(monkeypatch):
    key = board_vm.cache_key()
    assert board_vm.cache_key() == key and key in board_vm.cached_image_dir().name
    with monkeypatch.context() as m:
        m.setattr(test_board, "PACKAGES", test_board.PACKAGES + ("less",))  # the firmware's Depends grew
        assert board_vm.cache_key() != key
    with monkeypatch.context() as m:
        m.setattr(board_vm, "BOOT_PACKAGES", board_vm.BOOT_PACKAGES + ("less",))
        assert board_vm.cache_key() != key
    with monkeypatch.context() as m:
        m.setattr(board_vm, "RECIPE", board_vm.RECIPE + "x")
        assert board_vm.cache_key() != key
    with monkeypatch.context() as m:
        m.setattr(board_vm, "NETWORK", board_vm.NETWORK + "# changed\n")
        assert board_vm.cache_key() != key
    assert board_vm.cache_key() == key


def test_the_initramfs_must_mount_the_root_from_the_virtio_disk():
    config = "CONFIG_VIRTIO_PCI=y\nCONFIG_VIRTIO_BLK=m\nCONFIG_EXT4_FS=m\n"
    listing = "usr/lib/modules/6.1.0-1-arm64/kernel/fs/ext4/ext4.ko\nusr/lib/modules/x/kernel/fs/jbd2/jbd2.ko\n"
    assert board_vm.initrd_missing(config, listing) == ["virtio_blk"]
    assert board_vm.initrd_missing(config, listing + "usr/lib/modules/x/kernel/drivers/block/virtio_blk.ko.xz\n") == []
    assert board_vm.initrd_missing("CONFIG_VIRTIO_PCI=y\nCONFIG_VIRTIO_BLK=y\nCONFIG_EXT4_FS=y\n", "") == []


def test_the_can_drivers_are_read_from_the_kernel_config():
    config = "CONFIG_CAN_CTUCANFD_PCI=m\n# CONFIG_CAN_KVASER_PCI is not set\n"
    assert board_vm.can_drivers_in(config) == {"ctucan": "m"}


def fake_image(tmp_path: Path, without: str = "") -> BoardImage:
    d = tmp_path / "image"
    d.mkdir(exist_ok=True)
    for name in BoardImage.FILES:
        if name != without:
            (d / name).write_bytes(b"\0" * (1 << 20) if name == "root.img" else b"x\n")
    if (d / "id_ed25519").exists():
        os.chmod(d / "id_ed25519", 0o600)
    return BoardImage(d)


def test_a_missing_kernel_is_named_with_what_to_do(tmp_path):
    image = fake_image(tmp_path, without="vmlinuz")
    with pytest.raises(BoardError) as e:
        image.verify()
    assert "has no vmlinuz" in str(e.value) and "python -m vsa_host.board_vm build" in str(e.value)
    board = VirtualBoard(tmp_path / "board", image=image, log=lambda m: None)
    with pytest.raises(BoardError, match="has no vmlinuz"):
        board.start()
    assert board.proc is None


def test_a_missing_qemu_names_its_debian_package(tmp_path, monkeypatch):
    monkeypatch.setenv("PATH", str(tmp_path))
    with pytest.raises(board_vm.BoardUnavailable, match=r"apt-get install qemu-system-arm"):
        board_vm.find_qemu()
    with pytest.raises(board_vm.BoardUnavailable, match=r"apt-get install qemu-utils"):
        board_vm.find_qemu_img()


# ---------------------------------------------------------------------------------------------
# What the waits read

def test_ssh_failures_that_retrying_cannot_mend_are_named():
    assert "refused the image's key" in board_vm.ssh_failure("root@127.0.0.1: Permission denied (publickey).")
    assert "host key" in board_vm.ssh_failure("Host key verification failed.")
    for not_up_yet in ("kex_exchange_identification: read: Connection reset by peer",
                       "ssh: connect to host 127.0.0.1 port 40022: Connection refused",
                       "Connection closed by 127.0.0.1 port 40022"):
        assert board_vm.ssh_failure(not_up_yet) is None


def test_a_console_that_will_not_boot_is_recognised():
    assert board_vm.console_fatal("[ 3.1] Kernel panic - not syncing: VFS: Unable to mount root fs\n")
    assert board_vm.console_fatal("Gave up waiting for root file system device.  Common problems:")
    assert board_vm.console_fatal("[  OK  ] Reached target multi-user.target\n") is None


def test_candump_lines_are_parsed():
    assert board_vm.parse_candump("(1703500000.123456) can1 123#DEADBEEF") == (1703500000.123456, "can1",
                                                                             "123#DEADBEEF")
    assert board_vm.parse_candump("t0 1703500000.1") is None


FAKE_QEMU = textwrap.dedent("""\
    #!{python}
    # a stand-in for qemu-system-aarch64: a kernel that never reaches userspace
    import sys, time
    argv = sys.argv[1:]
    if argv[:2] == ["-device", "help"]:
        print('name "ctucan_pci", bus PCI, desc "CTU CAN PCI"')
        print('name "kvaser_pci", bus PCI, desc "Kvaser PCICANx"')
        sys.exit(0)
    if "{mode}" == "exit":
        print("qemu-system-aarch64: could not load kernel 'vmlinuz'", file=sys.stderr)
        sys.exit(1)
    console = argv[argv.index("-serial") + 1][len("file:"):]
    with open(console, "w") as f:
        for n in range(40):
            f.write(f"[ {{n}}.000000] early boot line {{n}}\\r\\n")
    time.sleep(120)
    """)


def fake_qemu(tmp_path: Path, mode: str) -> str:
    path = tmp_path / f"fake-qemu-{mode}"
    path.write_text(FAKE_QEMU.format(python=sys.executable, mode=mode))
    path.chmod(0o755)
    return str(path)


needs_qemu_img = pytest.mark.skipif(shutil.which("qemu-img") is None, reason="qemu-img not installed (qemu-utils)")


@needs_qemu_img
def test_a_board_that_never_boots_shows_its_console_and_is_killed(tmp_path):
    board = VirtualBoard(tmp_path / "board", image=fake_image(tmp_path), qemu=fake_qemu(tmp_path, "hang"),
                         ready_timeout=4, log=lambda m: None)
    t0 = time.monotonic()
    with pytest.raises(BoardError) as e:
        board.start()
    assert time.monotonic() - t0 < 60
    text = str(e.value)
    assert "did not answer ssh" in text and "within 4 s" in text
    assert "early boot line 39" in text and "early boot line 10" in text and "early boot line 9\n" not in text
    assert board.proc is None  # QEMU (here its stand-in) was ended by its PID
    assert (tmp_path / "board" / "root.qcow2").exists() and "restrict=on" in (tmp_path / "board" / "qemu.argv").read_text()


@needs_qemu_img
def test_a_qemu_that_exits_at_once_is_reported(tmp_path):
    board = VirtualBoard(tmp_path / "board", image=fake_image(tmp_path), qemu=fake_qemu(tmp_path, "exit"),
                         log=lambda m: None)
    with pytest.raises(BoardError, match="exited at once: qemu-system-aarch64: could not load kernel"):
        board.start()
    assert board.proc is None


def test_ssh_to_a_board_not_started_is_refused(tmp_path):
    with pytest.raises(BoardError, match="not running"):
        VirtualBoard(tmp_path).ssh("true")


# ---------------------------------------------------------------------------------------------
# End to end: a booted board (VSA_BOARD_VM=1 only: it builds the image the first time, boots under TCG)

@pytest.fixture(scope="module")
def board(tmp_path_factory):
    if os.environ.get("VSA_BOARD_VM") != "1":
        pytest.skip("the booted virtual board runs only with VSA_BOARD_VM=1 (it builds a Debian image the first "
                    "time, boots it under TCG: minutes; VSA_BOARD_VM_CAN=kvaser|ctucan picks the CAN card)")
    say = lambda m: print(m, flush=True)  # noqa: E731
    try:
        t0 = time.monotonic()
        image = board_vm.build(log=say)
        say(f"board vm: image in {time.monotonic() - t0:.1f} s")
        b = VirtualBoard(tmp_path_factory.mktemp("board-vm"), image=image, can=os.environ.get("VSA_BOARD_VM_CAN", "auto"),
                         ready_timeout=300, log=say)
        b.start()
    except board_vm.BoardError as e:
        pytest.fail(f"VSA_BOARD_VM=1 but no virtual board: {e}")
    say(f"board vm: booted to ssh ready in {b.times['boot']:.1f} s ({b.state})")
    try:
        yield b
    finally:
        b.stop(timeout=60)


@pytest.fixture(scope="module")
def report(board):
    return board_vm.run_checks(board, reboot=True, log=lambda m: print(m, flush=True))


@pytest.mark.parametrize("check", ["pid 1 is systemd", "journald runs", "can0 driver", "can1 driver",
                                   "can0, can1 up at 500 kbit/s", "a frame can0 -> can1", "reboot"])
def test_the_booted_board(report, check):
    found = [(ok, detail) for name, ok, detail in report.results if name == check]
    assert found, f"{check} did not run: {report.results}"
    ok, detail = found[0]
    assert ok, f"{check}: {detail}"


def test_the_board_powers_off_cleanly(board, report):
    assert board.state in ("running", "degraded")
    assert board.stop(timeout=60), "the board did not power off within 60 s (QEMU was killed)"
    assert not board.running()
