# SPDX-License-Identifier: Apache-2.0
"""The virtual board: an arm64 Debian 12 controller board that boots, for the deploy tier.

The test board (vsa_host.test_board) is a chroot with a systemctl stand-in; this board boots:
qemu-system-aarch64 -M virt (TCG, Cortex-A72, 2 CPUs, 1 GiB), Debian 12's own arm64 kernel and
initramfs (linux-image-arm64), a root made by debootstrap with systemd as PID 1, journald, sshd, and
the firmware package's runtime Depends (test_board.PACKAGES). It has a real CAN controller: two
Kvaser PCICANx cards (QEMU's kvaser_pci, an SJA1000 each) on one emulated CAN bus, so can0 and can1
on the board are the kernel's own CAN driver (kvaser_pci, sja1000) joined by an emulated wire.
(QEMU's two-channel CTU CAN FD card, ctucan_pci, is the other choice, `--can ctucan`, but Debian 12's
arm64 kernel does not build its driver, CONFIG_CAN_CTUCANFD_PCI; `auto`, the default, takes the first
of ctucan, kvaser that the image's kernel has.) Its one network is QEMU's user-mode network with
restrict=on: the host reaches the board's sshd through a forward on 127.0.0.1, the board reaches
nothing beyond its host's forward.

The image is built once and cached under ~/.cache/vsa-board-vm/ (keyed by a hash of what goes in it:
the recipe, the package list, the files written into the root; VSA_BOARD_VM_CACHE moves it); each
board boots a qcow2 overlay of it in its own directory, so runs do not leak into each other. Building
needs root (debootstrap, chroot through binfmt_misc as the test board); booting a built image does not.

    python3 -m vsa_host.board_vm build          # make the cached image (slow the first time: debootstrap)
    python3 -m vsa_host.board_vm up DIR         # boot a board under DIR, print how to reach it; Ctrl-C powers it off
    python3 -m vsa_host.board_vm check          # boot one: systemd, journald, CAN can0 -> can1, a reboot; the times
"""
from __future__ import annotations

import argparse
import ctypes
import fcntl
import hashlib
import json
import os
import re
import shlex
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

from vsa_host import test_board
from vsa_host.test_board import (ARCH, MIRROR, SUITE, BoardError, BoardUnavailable, _run, _umount_below,
                                 ensure_binfmt)

# What boots and serves the board (systemd as PID 1, udev for the drivers, sshd, the kernel and its
# initramfs, the CAN tools); the firmware package's runtime Depends come from test_board.PACKAGES.
BOOT_PACKAGES = (
    "systemd",
    "systemd-sysv",
    "udev",
    "dbus",
    "openssh-server",
    "linux-image-arm64",
    "kmod",
    "iproute2",
    "can-utils",
)
# Bumped when the way the image is made changes (it is part of the cache key, with the files below).
RECIPE = "1"
IMAGE_SIZE = "3G"  # the root file system (a sparse raw file): the packages take about a quarter of it
CACHE = Path(os.environ.get("VSA_BOARD_VM_CACHE", Path.home() / ".cache" / "vsa-board-vm"))
HOSTNAME = "vsa-board-vm"
HOST_KEY_ALIAS = "vsa-board-vm"  # the name the board's host key is known by (the port changes per run)
DONE = ".vsa-board-vm-done"

# The CAN controllers QEMU can put on the board's bus: the QEMU device(s), the Linux driver that binds
# them, the kernel option that builds that driver. Debian 12's arm64 kernel builds kvaser_pci (module,
# with sja1000) and not the CTU CAN FD PCI driver, so on its image ctucan is refused at start.
CAN_DEVICES = {
    "ctucan": {"qemu": "ctucan_pci", "driver": "ctucanfd", "config": "CONFIG_CAN_CTUCANFD_PCI",
               "devices": ("ctucan_pci,canbus0={bus},canbus1={bus}",)},
    "kvaser": {"qemu": "kvaser_pci", "driver": "kvaser_pci", "config": "CONFIG_CAN_KVASER_PCI",
               "devices": ("kvaser_pci,canbus={bus}", "kvaser_pci,canbus={bus}")},
}
CAN_BUS = "canbus0"
CAN_PREFERENCE = ("ctucan", "kvaser")  # what `auto` takes, the first the image's kernel has a driver for

# What boots the root from /dev/vda (virtio-blk-pci) must be in the initramfs, or built in.
INITRD_NEEDS = {"virtio_pci": "CONFIG_VIRTIO_PCI", "virtio_blk": "CONFIG_VIRTIO_BLK", "ext4": "CONFIG_EXT4_FS"}

# Files written into the root (their text is part of the cache key).
FSTAB = "# the board's root: the virtio disk\n/dev/vda / ext4 defaults,errors=remount-ro 0 1\n"
HOSTS = f"127.0.0.1\tlocalhost\n127.0.1.1\t{HOSTNAME}\n::1\tlocalhost ip6-localhost ip6-loopback\n"
# The C.UTF-8 locale is in libc: without this file pam_env logs a warning for each ssh session.
LOCALE = "LANG=C.UTF-8\n"
RESOLV_CONF = "# the board's network reaches only its host (QEMU user network, restrict=on): no DNS\n"
NETWORK = """\
# the board's one Ethernet (virtio-net): DHCP from QEMU's user network (10.0.2.15)
[Match]
Type=ether
Name=en* eth*

[Network]
DHCP=ipv4
LinkLocalAddressing=no
IPv6AcceptRA=no
"""
SSHD_CONFIG = """\
# the virtual board: root by key only (the cache's key pair), one host key
HostKey /etc/ssh/ssh_host_ed25519_key
PermitRootLogin prohibit-password
PasswordAuthentication no
KbdInteractiveAuthentication no
UseDNS no
"""
ENABLE_UNITS = ("systemd-networkd.service",)
# Nothing to fetch from (no route to a mirror): the timers would only wake the emulated CPUs.
MASK_UNITS = ("apt-daily.timer", "apt-daily-upgrade.timer")

# Console lines after which the board does not come up by itself.
CONSOLE_FATAL = ("Kernel panic - not syncing", "Gave up waiting for root file system device",
                 "You are in emergency mode", "Cannot open access to console, the root account is locked")
CONSOLE_TAIL = 30


def vm_packages() -> tuple[str, ...]:
    """The image's packages: what boots the board, then the firmware package's runtime Depends."""
    return tuple(dict.fromkeys((*BOOT_PACKAGES, *test_board.PACKAGES)))


def cache_key() -> str:
    parts = (RECIPE, SUITE, ARCH, MIRROR, IMAGE_SIZE, *sorted(vm_packages()), FSTAB, HOSTS, LOCALE, RESOLV_CONF,
             NETWORK, SSHD_CONFIG, *ENABLE_UNITS, *MASK_UNITS, HOSTNAME, HOST_KEY_ALIAS)
    return hashlib.sha256("\n".join(parts).encode()).hexdigest()[:16]


def cached_image_dir() -> Path:
    return CACHE / f"image-{SUITE}-{ARCH}-{cache_key()}"


# ---------------------------------------------------------------------------------------------
# The cached image

@dataclass(frozen=True)
class BoardImage:
    """A built board image: the root file system (raw ext4), the kernel and initramfs booted beside it,
    the client key pair root accepts and the known_hosts line of the board's host key."""
    dir: Path

    FILES = ("root.img", "vmlinuz", "initrd.img", "id_ed25519", "id_ed25519.pub", "known_hosts")

    @property
    def root_image(self) -> Path:
        return self.dir / "root.img"

    @property
    def kernel(self) -> Path:
        return self.dir / "vmlinuz"

    @property
    def initrd(self) -> Path:
        return self.dir / "initrd.img"

    @property
    def key(self) -> Path:
        return self.dir / "id_ed25519"

    @property
    def known_hosts(self) -> Path:
        return self.dir / "known_hosts"

    def info(self) -> dict:
        try:
            return json.loads((self.dir / "info.json").read_text())
        except (OSError, ValueError):
            return {}

    def verify(self) -> "BoardImage":
        missing = [name for name in self.FILES if not (self.dir / name).is_file()]
        if missing:
            raise BoardError(f"the board image {self.dir} has no {', '.join(missing)}: rebuild it "
                             f"(python -m vsa_host.board_vm build; remove {self.dir} first if it is kept)")
        return self


def initrd_missing(config_text: str, listing: str) -> list[str]:
    """Of INITRD_NEEDS, the modules neither built into the kernel (`config_text`, /boot/config-*) nor in
    the initramfs (`listing`, lsinitramfs's file list)."""
    config = dict(re.findall(r"^(CONFIG_\w+)=(\S+)", config_text, re.M))
    present = {Path(line.strip()).name.split(".ko")[0] for line in listing.splitlines() if ".ko" in line}
    return [m for m, opt in INITRD_NEEDS.items() if config.get(opt) != "y" and m not in present]


def can_drivers_in(config_text: str) -> dict[str, str]:
    """can -> how the kernel config builds its driver (y, m), for the CAN devices the kernel has."""
    config = dict(re.findall(r"^(CONFIG_\w+)=(\S+)", config_text, re.M))
    return {name: config[d["config"]] for name, d in CAN_DEVICES.items() if config.get(d["config"]) in ("y", "m")}


def is_built() -> bool:
    return (cached_image_dir() / DONE).exists()


def build(log=print) -> BoardImage:
    """The cached image, made if it is not there yet (under a lock: parallel runs wait for one build)."""
    target = cached_image_dir()
    if (target / DONE).exists():
        return BoardImage(target).verify()
    ensure_binfmt()
    CACHE.mkdir(parents=True, exist_ok=True)
    with open(CACHE / ".lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if (target / DONE).exists():
            return BoardImage(target).verify()
        try:
            return _build_locked(target, log)
        except subprocess.TimeoutExpired as e:
            cmd = e.cmd if isinstance(e.cmd, str) else " ".join(map(str, e.cmd[:3]))
            raise BoardError(f"building the board image: {cmd} ... did not finish within {e.timeout:.0f} s "
                             f"(the half-built image is in {target.with_name(target.name + '.partial')})") from e


def _build_locked(target: Path, log) -> BoardImage:
    for tool, package in (("debootstrap", "debootstrap"), ("mke2fs", "e2fsprogs"), ("ssh-keygen", "openssh-client"),
                          ("chroot", "coreutils")):
        if shutil.which(tool) is None:
            raise BoardUnavailable(f"{tool} is not installed (apt-get install {package})")
    work = target.with_name(target.name + ".partial")
    if work.exists():
        _umount_below(work)
        shutil.rmtree(work)
    root = work / "root"
    root.mkdir(parents=True)
    t0 = time.monotonic()
    log(f"board vm: debootstrap --foreign --arch {ARCH} {SUITE} (first stage) into {root}")
    try:
        _run(["debootstrap", "--foreign", f"--arch={ARCH}", "--variant=minbase",
              f"--include={','.join(vm_packages())}", SUITE, str(root), MIRROR], timeout=3600)
        log(f"board vm: second stage in the chroot (arm64 under qemu-user), {time.monotonic() - t0:.0f} s so far")
        _run(["chroot", str(root), "/debootstrap/debootstrap", "--second-stage"], timeout=7200)
    except BoardError as e:
        tail = _tail(root / "debootstrap" / "debootstrap.log", 20)
        raise BoardError(f"debootstrap of the board image failed: {e}" + (f"\ndebootstrap.log ends:\n{tail}" if tail else "")
                         + f"\n(the half-built root is in {root}; the next build starts over)") from e
    finally:
        _umount_below(root)
    t_debootstrap = time.monotonic() - t0

    log("board vm: configuring the root (hostname, fstab, networkd, sshd, keys)")
    _configure_root(root, work)
    version = _kernel_version(root)
    config_text = (root / "boot" / f"config-{version}").read_text()
    listing = _run(["chroot", str(root), "lsinitramfs", f"/boot/initrd.img-{version}"], timeout=900).stdout
    missing = initrd_missing(config_text, listing)
    if missing:
        raise BoardError(f"the initramfs of kernel {version} lacks {', '.join(missing)} (neither built in nor in "
                         f"/boot/initrd.img-{version}): the board could not mount its root from /dev/vda")
    cans = can_drivers_in(config_text)
    if not cans:
        raise BoardError(f"kernel {version} builds none of {', '.join(d['config'] for d in CAN_DEVICES.values())}: "
                         "no CAN driver for the board's emulated controller")
    shutil.copy2(root / "boot" / f"vmlinuz-{version}", work / "vmlinuz")
    shutil.copy2(root / "boot" / f"initrd.img-{version}", work / "initrd.img")
    shutil.copy2(root / "boot" / f"config-{version}", work / "kernel-config")
    for deb in (root / "var/cache/apt/archives").glob("*.deb"):
        deb.unlink()

    log(f"board vm: mke2fs -t ext4 -d (the root into a {IMAGE_SIZE} image)")
    t1 = time.monotonic()
    image = work / "root.img"
    _run(["mke2fs", "-q", "-F", "-t", "ext4", "-L", "vsa-root", "-d", str(root), str(image), IMAGE_SIZE], timeout=1800)
    t_image = time.monotonic() - t1
    shutil.rmtree(root)  # the image holds it now
    info = {
        "key": cache_key(), "suite": SUITE, "arch": ARCH, "mirror": MIRROR, "packages": list(vm_packages()),
        "kernel": version, "can_drivers": cans, "initrd_built_in_or_modules": list(INITRD_NEEDS),
        "built": time.strftime("%Y-%m-%dT%H:%M:%S%z"), "debootstrap_s": round(t_debootstrap, 1),
        "image_s": round(t_image, 1), "build_s": round(time.monotonic() - t0, 1),
    }
    (work / "info.json").write_text(json.dumps(info, indent=2) + "\n")
    (work / DONE).write_text(f"{cache_key()}\n")
    work.rename(target)
    log(f"board vm: image ready in {time.monotonic() - t0:.0f} s (kernel {version}, CAN drivers "
        f"{', '.join(f'{k}={v}' for k, v in cans.items())}): {target}")
    for old in CACHE.glob("image-*"):  # images of older recipes or package lists
        if old != target and not old.name.endswith(".partial"):
            shutil.rmtree(old, ignore_errors=True)
    return BoardImage(target).verify()


def _kernel_version(root: Path) -> str:
    kernels = sorted(p.name[len("vmlinuz-"):] for p in (root / "boot").glob("vmlinuz-*"))
    if len(kernels) != 1:
        raise BoardError(f"expected one kernel in the board root's /boot, found {kernels or 'none'} "
                         "(linux-image-arm64 not installed?)")
    version = kernels[0]
    for name in (f"initrd.img-{version}", f"config-{version}"):
        if not (root / "boot" / name).is_file():
            raise BoardError(f"the board root has no /boot/{name} (update-initramfs did not run in the chroot?)")
    return version


def _write(path: Path, text: str, mode: int = 0o644) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.is_symlink():
        path.unlink()
    path.write_text(text)
    os.chmod(path, mode)


def _configure_root(root: Path, work: Path) -> None:
    _write(root / "etc/hostname", HOSTNAME + "\n")
    _write(root / "etc/hosts", HOSTS)
    _write(root / "etc/fstab", FSTAB)
    _write(root / "etc/resolv.conf", RESOLV_CONF)
    _write(root / "etc/default/locale", LOCALE)
    _write(root / "etc/systemd/network/10-board.network", NETWORK)
    _write(root / "etc/ssh/sshd_config.d/vsa-board-vm.conf", SSHD_CONFIG)
    # The host key made for this image (known to the host as HOST_KEY_ALIAS), and the client key root accepts.
    host_key = work / "ssh_host_ed25519_key"
    for k, comment in ((host_key, HOST_KEY_ALIAS), (work / "id_ed25519", "vsa-board-vm client")):
        _run(["ssh-keygen", "-q", "-t", "ed25519", "-N", "", "-C", comment, "-f", str(k)], timeout=60)
    for suffix, mode in (("", 0o600), (".pub", 0o644)):
        dest = root / f"etc/ssh/ssh_host_ed25519_key{suffix}"
        shutil.copy2(str(host_key) + suffix, dest)
        os.chmod(dest, mode)
    host_pub = Path(str(host_key) + ".pub").read_text().split()
    (work / "known_hosts").write_text(f"{HOST_KEY_ALIAS} {host_pub[0]} {host_pub[1]}\n")
    os.unlink(host_key)
    os.unlink(str(host_key) + ".pub")
    ssh_dir = root / "root/.ssh"
    ssh_dir.mkdir(parents=True, exist_ok=True)
    os.chmod(ssh_dir, 0o700)
    _write(ssh_dir / "authorized_keys", (work / "id_ed25519.pub").read_text(), 0o600)
    # A machine id of its own (an empty one would make the first boot run systemd-firstboot's prompts).
    machine_id = root / "etc/machine-id"
    if not machine_id.exists() or not machine_id.read_text().strip() or "uninitialized" in machine_id.read_text():
        _write(machine_id, os.urandom(16).hex() + "\n", 0o444)
    _run(["chroot", str(root), "systemctl", "enable", *ENABLE_UNITS], timeout=600)
    _run(["chroot", str(root), "systemctl", "mask", *MASK_UNITS], timeout=600)


# ---------------------------------------------------------------------------------------------
# QEMU

def find_qemu() -> str:
    qemu = shutil.which("qemu-system-aarch64")
    if qemu is None:
        raise BoardUnavailable("qemu-system-aarch64 is not installed (apt-get install qemu-system-arm)")
    return qemu


def find_qemu_img() -> str:
    qemu_img = shutil.which("qemu-img")
    if qemu_img is None:
        raise BoardUnavailable("qemu-img is not installed (apt-get install qemu-utils): it makes the board's overlay")
    return qemu_img


def _qemu_opt(value) -> str:
    """A value inside a QEMU option list (-drive file=...): commas doubled."""
    return str(value).replace(",", ",,")


@dataclass(frozen=True)
class QemuOptions:
    kernel: Path
    initrd: Path
    drive: Path
    console: Path
    port: int
    can: str = "kvaser"
    cpu: str = "cortex-a72"
    smp: int = 2
    mem_mb: int = 1024
    drive_format: str = "qcow2"
    append: str = ""
    qemu: str = "qemu-system-aarch64"


def qemu_argv(o: QemuOptions) -> list[str]:
    """The board's QEMU command line: nothing but what is named here (-nodefaults: no default NIC), the
    user network restricted to the host's forward of 127.0.0.1:port to the board's sshd."""
    if o.can not in CAN_DEVICES:
        raise BoardError(f"unknown CAN controller {o.can!r}: one of {', '.join(CAN_DEVICES)}")
    if not 0 < o.port < 65536:
        raise BoardError(f"the ssh forward's port {o.port} is not a TCP port")
    argv = [o.qemu, "-M", "virt", "-cpu", o.cpu, "-accel", "tcg", "-smp", str(o.smp), "-m", str(o.mem_mb),
            "-nographic", "-nodefaults", "-no-user-config", "-monitor", "none", "-serial", f"file:{o.console}",
            "-kernel", str(o.kernel), "-initrd", str(o.initrd),
            "-append", " ".join(["root=/dev/vda rw console=ttyAMA0", o.append]).strip(),
            "-drive", f"file={_qemu_opt(o.drive)},format={o.drive_format},if=none,id=rootdisk",
            "-device", "virtio-blk-pci,drive=rootdisk",
            "-netdev", f"user,id=net0,restrict=on,hostfwd=tcp:127.0.0.1:{o.port}-:22",
            "-device", "virtio-net-pci,netdev=net0",
            "-device", "virtio-rng-pci",
            "-object", f"can-bus,id={CAN_BUS}"]
    for device in CAN_DEVICES[o.can]["devices"]:
        argv += ["-device", device.format(bus=CAN_BUS)]
    return argv


def free_loopback_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _die_with_parent() -> None:
    """In the child before exec: QEMU is killed if this process dies without stopping it (PR_SET_PDEATHSIG)."""
    try:
        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)
    except (OSError, AttributeError):
        pass


def _tail(path: Path, n: int = CONSOLE_TAIL) -> str:
    try:
        text = path.read_text(errors="replace")
    except OSError:
        return ""
    lines = [l.rstrip("\r") for l in text.replace("\r\n", "\n").splitlines()]
    return "\n".join(lines[-n:])


def console_fatal(text: str) -> str | None:
    """The console line that says the board will not come up by itself, if there is one."""
    for line in text.splitlines():
        if any(p in line for p in CONSOLE_FATAL):
            return line.strip()
    return None


def ssh_failure(stderr: str) -> str | None:
    """What an ssh failure means when retrying cannot help (a refused key, a changed host key); None for
    the failures of a board that is not up yet."""
    if "Permission denied (publickey" in stderr:
        return ("the board refused the image's key (root's authorized_keys does not hold id_ed25519.pub of the "
                "image): rebuild the image (remove its directory, python -m vsa_host.board_vm build)")
    if "Host key verification failed" in stderr or "REMOTE HOST IDENTIFICATION HAS CHANGED" in stderr:
        return ("the board's host key is not the one in the image's known_hosts: something else answers on the "
                "port, or the image is inconsistent (rebuild it)")
    if "Load key" in stderr and "bad permissions" in stderr.lower():
        return "ssh will not use the image's key: its file permissions are too open (chmod 600 id_ed25519)"
    return None


def resolve_can(can: str, image: BoardImage) -> str:
    """`can` (auto: the first of CAN_PREFERENCE) checked against the drivers the image's kernel builds."""
    built = image.info().get("can_drivers")
    if built is None and (image.dir / "kernel-config").is_file():
        built = can_drivers_in((image.dir / "kernel-config").read_text())
    if built is None:  # an image that does not say: take the request as it is
        return CAN_PREFERENCE[-1] if can == "auto" else can
    if can == "auto":
        for name in CAN_PREFERENCE:
            if name in built:
                return name
        raise BoardUnavailable(f"the image's kernel {image.info().get('kernel', '')} builds no driver of "
                               f"{', '.join(d['qemu'] for d in CAN_DEVICES.values())}")
    if can not in built:
        raise BoardUnavailable(f"the image's kernel {image.info().get('kernel', '')} does not build "
                               f"{CAN_DEVICES[can]['config']} (the driver of {CAN_DEVICES[can]['qemu']}): use "
                               + (f"{next(iter(built))} (--can {next(iter(built))})" if built else "another kernel"))
    return can


def parse_candump(line: str) -> tuple[float, str, str] | None:
    """`candump -L` line -> (timestamp, interface, frame), e.g. (1703500000.123456, "can1", "123#DEADBEEF")."""
    m = re.match(r"\s*\((\d+\.\d+)\)\s+(\S+)\s+(\S+)", line)
    return (float(m.group(1)), m.group(2), m.group(3)) if m else None


# ---------------------------------------------------------------------------------------------
# A running board

class VirtualBoard:
    """A booted virtual board under `dir`: start() boots it (a fresh overlay of the image) and waits until
    ssh answers `systemctl is-system-running --wait`; ssh(cmd) runs a command on it as root; stop()
    powers it off (killing QEMU by its PID if it has not exited in time). A context manager."""

    def __init__(self, dir: Path, image: BoardImage | None = None, can: str = "auto", port: int | None = None,
                 cpu: str = "cortex-a72", smp: int = 2, mem_mb: int = 1024, ready_timeout: float = 300.0,
                 append: str = "", qemu: str | None = None, log=print):
        if can != "auto" and can not in CAN_DEVICES:
            raise BoardError(f"unknown CAN controller {can!r}: auto or one of {', '.join(CAN_DEVICES)}")
        self.dir = Path(dir).resolve()
        self.image = image
        self.can = can
        self.fixed_port = port
        self.port: int | None = port
        self.cpu, self.smp, self.mem_mb, self.append = cpu, smp, mem_mb, append
        self.ready_timeout = ready_timeout
        self.qemu = qemu
        self.log = log
        self.proc: subprocess.Popen | None = None
        self.state = ""
        self.failed_units: list[str] = []
        self.times: dict[str, float] = {}

    # -- how to reach it
    @property
    def target(self) -> str:
        return "root@127.0.0.1"

    @property
    def console_log(self) -> Path:
        return self.dir / "console.log"

    @property
    def qemu_log(self) -> Path:
        return self.dir / "qemu.log"

    def ssh_options(self) -> list[str]:
        """ssh -o options that reach the board (also for `vsa flash --ssh-option`, scp too)."""
        assert self.image is not None and self.port is not None, "the board is not started"
        return [f"Port={self.port}", f"IdentityFile={self.image.key}", f"UserKnownHostsFile={self.image.known_hosts}",
                f"HostKeyAlias={HOST_KEY_ALIAS}", "StrictHostKeyChecking=yes", "IdentitiesOnly=yes", "BatchMode=yes",
                "ConnectTimeout=10", "ServerAliveInterval=5", "ServerAliveCountMax=12", "LogLevel=ERROR"]

    def ssh_argv(self, command: str) -> list[str]:
        return ["ssh", "-F", "none", *[a for o in self.ssh_options() for a in ("-o", o)], self.target, command]

    def ssh_command_line(self) -> str:
        return shlex.join(["ssh", "-F", "none", *[a for o in self.ssh_options() for a in ("-o", o)], self.target])

    # -- life
    def start(self) -> "VirtualBoard":
        if self.proc is not None and self.proc.poll() is None:
            return self
        if self.image is not None:
            self.image.verify()
        qemu = self.qemu or find_qemu()
        qemu_img = find_qemu_img()
        t0 = time.monotonic()
        if self.image is None:
            self.image = build(self.log)
        self.times["image"] = time.monotonic() - t0
        self.can = resolve_can(self.can, self.image)
        self._check_qemu_has_can(qemu)
        self.dir.mkdir(parents=True, exist_ok=True)
        overlay = self.dir / "root.qcow2"
        if overlay.exists():
            overlay.unlink()
        _run([qemu_img, "create", "-q", "-f", "qcow2", "-F", "raw", "-b", str(self.image.root_image), str(overlay)],
             timeout=120)
        for attempt in range(3):
            self.port = self.fixed_port or free_loopback_port()
            argv = qemu_argv(QemuOptions(kernel=self.image.kernel, initrd=self.image.initrd, drive=overlay,
                                         console=self.console_log, port=self.port, can=self.can, cpu=self.cpu,
                                         smp=self.smp, mem_mb=self.mem_mb, append=self.append, qemu=qemu))
            (self.dir / "qemu.argv").write_text(shlex.join(argv) + "\n")
            with open(self.qemu_log, "w") as qlog:
                self.proc = subprocess.Popen(argv, stdin=subprocess.DEVNULL, stdout=qlog, stderr=subprocess.STDOUT,
                                             start_new_session=True, preexec_fn=_die_with_parent)
            t_boot = time.monotonic()
            try:
                self.proc.wait(timeout=2)
            except subprocess.TimeoutExpired:
                break
            text = _tail(self.qemu_log, 20)
            if "host forwarding" in text and self.fixed_port is None and attempt < 2:
                continue  # the free port was taken in between: another one
            self.proc = None
            raise BoardError(f"qemu-system-aarch64 exited at once: {text or '(no output)'} (command line in "
                             f"{self.dir / 'qemu.argv'})")
        self.log(f"board vm: booting (pid {self.proc.pid}, ssh on 127.0.0.1:{self.port}, console {self.console_log})")
        try:
            self.wait_ready(self.ready_timeout)
        except BaseException:
            self.kill()
            raise
        self.times["boot"] = time.monotonic() - t_boot
        return self

    def _check_qemu_has_can(self, qemu: str) -> None:
        wanted = CAN_DEVICES[self.can]["qemu"]
        try:
            done = _run([qemu, "-device", "help"], check=False, timeout=60)
        except subprocess.TimeoutExpired:
            return
        if f'"{wanted}"' not in done.stdout + done.stderr:
            others = [n for n, d in CAN_DEVICES.items() if f'"{d["qemu"]}"' in done.stdout]
            raise BoardUnavailable(f"{qemu} has no {wanted} device (QEMU built without it)"
                                   + (f": try can={others[0]!r}" if others else ""))

    def running(self) -> bool:
        return self.proc is not None and self.proc.poll() is None

    def _not_up(self, why: str) -> BoardError:
        console = _tail(self.console_log)
        return BoardError(f"{why}; the console ({self.console_log}) ends:\n{console or '(empty)'}")

    def _try_ssh(self, command: str, timeout: float):
        """ssh once; (CompletedProcess or None on timeout). Raises on failures retrying cannot mend."""
        try:
            done = subprocess.run(self.ssh_argv(command), capture_output=True, text=True, stdin=subprocess.DEVNULL,
                                  timeout=max(timeout, 1.0))
        except subprocess.TimeoutExpired:
            return None
        if done.returncode == 255:
            hard = ssh_failure(done.stderr)
            if hard:
                raise BoardError(f"ssh to the board on 127.0.0.1:{self.port}: {hard} ({done.stderr.strip()})")
        return done

    def wait_ready(self, timeout: float) -> str:
        """Until ssh answers `systemctl is-system-running --wait` with running or degraded (bounded)."""
        deadline = time.monotonic() + timeout
        last = "no answer yet"
        while True:
            if self.proc is None or self.proc.poll() is not None:
                rc = None if self.proc is None else self.proc.returncode
                raise self._not_up(f"QEMU exited ({rc}) before the board answered ssh: {_tail(self.qemu_log, 5) or '-'}")
            fatal = console_fatal(_tail(self.console_log, 200))
            if fatal:
                raise self._not_up(f"the board will not come up: {fatal!r}")
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                raise self._not_up(f"the board did not answer ssh (systemctl is-system-running --wait) within "
                                   f"{timeout:.0f} s (last: {last})")
            done = self._try_ssh("systemctl is-system-running --wait", min(remaining, 240))
            if done is None:
                last = "ssh timed out"
                continue
            out = done.stdout.strip().splitlines()
            state = out[-1].strip() if out else ""
            if done.returncode == 255 or not state:
                last = (done.stderr.strip().splitlines() or ["ssh failed"])[-1]
                time.sleep(min(2.0, max(deadline - time.monotonic(), 0)))
                continue
            if state in ("running", "degraded"):
                self.state = state
                self.failed_units = []
                if state == "degraded":
                    failed = self._try_ssh("systemctl --failed --no-legend --plain --no-pager", 60)
                    self.failed_units = [l.split()[0] for l in (failed.stdout if failed else "").splitlines() if l.strip()]
                    self.log(f"board vm: the board is up, degraded: failed units {', '.join(self.failed_units) or '?'}")
                return state
            if state in ("maintenance",):
                raise self._not_up("the board booted into maintenance (emergency) mode")
            last = f"system {state}"  # starting, stopping (a reboot on its way), ...
            time.sleep(min(2.0, max(deadline - time.monotonic(), 0)))

    def ssh(self, command: str, timeout: float = 120, check: bool = True) -> subprocess.CompletedProcess:
        if not self.running():
            raise BoardError("the board is not running (start() it first)")
        try:
            done = subprocess.run(self.ssh_argv(command), capture_output=True, text=True, stdin=subprocess.DEVNULL,
                                  timeout=timeout)
        except subprocess.TimeoutExpired as e:
            raise BoardError(f"on the board, {command!r} did not finish within {timeout:.0f} s") from e
        if done.returncode == 255:
            hard = ssh_failure(done.stderr)
            if hard:
                raise BoardError(f"ssh to the board: {hard} ({done.stderr.strip()})")
        if check and done.returncode != 0:
            raise BoardError(f"on the board, {command!r} failed ({done.returncode}): "
                             f"{(done.stderr or done.stdout).strip()[-2000:]}")
        return done

    def copy_to(self, local: Path, remote: str, timeout: float = 300) -> None:
        argv = ["scp", "-q", "-F", "none", *[a for o in self.ssh_options() for a in ("-o", o)], str(local),
                f"{self.target}:{remote}"]
        try:
            _run(argv, timeout=timeout)
        except subprocess.TimeoutExpired as e:
            raise BoardError(f"scp {local} to the board did not finish within {timeout:.0f} s") from e

    def boot_id(self) -> str:
        return self.ssh("cat /proc/sys/kernel/random/boot_id", timeout=60).stdout.strip()

    def reboot(self, timeout: float | None = None) -> float:
        """`systemctl reboot`, then until a new boot answers ssh as start() waits; returns the seconds."""
        timeout = self.ready_timeout if timeout is None else timeout
        old = self.boot_id()
        t0 = time.monotonic()
        deadline = t0 + timeout
        self._try_ssh("systemctl reboot", 30)  # the connection may drop on the way down
        while True:
            if not self.running():
                raise self._not_up(f"QEMU exited ({self.proc.returncode if self.proc else None}) during the reboot")
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                raise self._not_up(f"the board did not come back from its reboot within {timeout:.0f} s")
            done = self._try_ssh("cat /proc/sys/kernel/random/boot_id", min(remaining, 30))
            if done is not None and done.returncode == 0 and done.stdout.strip() and done.stdout.strip() != old:
                break
            time.sleep(min(2.0, max(deadline - time.monotonic(), 0)))
        self.wait_ready(max(deadline - time.monotonic(), 1.0))
        self.times["reboot"] = time.monotonic() - t0
        return self.times["reboot"]

    def stop(self, timeout: float = 60.0) -> bool:
        """Powers the board off (`systemctl poweroff`); kills QEMU by its PID if it has not exited within
        `timeout` s. True if it powered off by itself."""
        if self.proc is None:
            return True
        if self.proc.poll() is not None:
            self.proc = None
            return True
        t0 = time.monotonic()
        try:
            self._try_ssh("systemctl poweroff", 20)
        except BoardError:
            pass
        try:
            self.proc.wait(timeout=max(timeout - (time.monotonic() - t0), 1.0))
            clean = True
        except subprocess.TimeoutExpired:
            self.log(f"board vm: the board did not power off within {timeout:.0f} s: killing QEMU (pid {self.proc.pid})")
            self.kill()
            clean = False
        self.times["poweroff"] = time.monotonic() - t0
        self.proc = None
        return clean

    def kill(self) -> None:
        """Ends QEMU at once (SIGTERM, then SIGKILL), by its PID."""
        if self.proc is None:
            return
        if self.proc.poll() is None:
            for sig, wait in ((signal.SIGTERM, 10), (signal.SIGKILL, 10)):
                try:
                    os.kill(self.proc.pid, sig)
                except ProcessLookupError:
                    break
                try:
                    self.proc.wait(timeout=wait)
                    break
                except subprocess.TimeoutExpired:
                    continue
        self.proc = None

    def __enter__(self):
        return self.start()

    def __exit__(self, *exc):
        self.stop()


# ---------------------------------------------------------------------------------------------
# check: what the board must do

@dataclass
class CheckReport:
    results: list[tuple[str, bool, str]] = field(default_factory=list)
    times: dict[str, float] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return bool(self.results) and all(ok for _, ok, _ in self.results)

    def add(self, name: str, ok: bool, detail: str) -> bool:
        self.results.append((name, ok, detail))
        return ok


CAN_ROUND_TRIP = r"""
rm -f /run/vsa-check-rx
timeout 20 candump -n 2 -L {tx} {rx} > /run/vsa-check-rx &
pid=$!
sleep 1
t0=$(date +%s.%N)
cansend {tx} {frame}
wait $pid
rc=$?
echo "t0 $t0"
echo "rc $rc"
cat /run/vsa-check-rx
"""


def run_checks(board: VirtualBoard, reboot: bool = True, log=print) -> CheckReport:
    """On a started board: PID 1 is systemd, journald runs, the CAN driver is bound to can0 and can1, both
    come up at 500 kbit/s, a frame sent on can0 is received on can1; then a reboot (bounded)."""
    r = CheckReport()

    def step(name, fn):
        try:
            ok, detail = fn()
        except BoardError as e:
            ok, detail = False, str(e)
        r.add(name, ok, detail)
        log(f"board vm: {'ok  ' if ok else 'FAIL'} {name}: {detail}")
        return ok

    def pid1():
        comm = board.ssh("cat /proc/1/comm; readlink /proc/1/exe", timeout=60).stdout.split()
        return comm[:1] == ["systemd"], " ".join(comm)

    def journald():
        active = board.ssh("systemctl is-active systemd-journald.service", timeout=60, check=False).stdout.strip()
        entries = board.ssh("journalctl -b --no-pager -q -n 1 -o cat", timeout=60, check=False).stdout.strip()
        return active == "active" and bool(entries), f"systemd-journald {active}, last entry {entries[:80]!r}"

    want = CAN_DEVICES[board.can]["driver"]

    def driver(iface):
        def fn():
            drv = board.ssh(f"basename \"$(readlink /sys/class/net/{iface}/device/driver)\"", timeout=60).stdout.strip()
            details = board.ssh(f"ip -details link show {iface}", timeout=60).stdout
            named = re.search(r"^\s+(\w+): tseg1", details, re.M)
            return (want in drv and " can " in details,
                    f"driver {drv or 'none'} (wanted {want}), ip -details names {named.group(1) if named else '?'}")
        return fn

    def bring_up():
        out = []
        for iface in ("can0", "can1"):
            board.ssh(f"ip link set {iface} down; ip link set {iface} type can bitrate 500000 && ip link set {iface} up",
                      timeout=60)
            shown = board.ssh(f"ip -details link show {iface}", timeout=60).stdout
            state = re.search(r"can state (\S+)", shown)
            bitrate = re.search(r"bitrate (\d+)", shown)
            out.append(f"{iface} {'UP' if ',UP' in shown or '<UP' in shown else 'down'} "
                       f"{state.group(1) if state else '?'} bitrate {bitrate.group(1) if bitrate else '?'}")
        return all(" UP " in o + " " for o in out), "; ".join(out)

    def round_trip():
        t0 = time.monotonic()
        out = board.ssh(CAN_ROUND_TRIP.format(rx="can1", tx="can0", frame="123#DEADBEEF"), timeout=60,
                        check=False).stdout
        r.times["can_step"] = time.monotonic() - t0
        sent = re.search(r"^t0 (\d+\.\d+)", out, re.M)
        rc = re.search(r"^rc (\d+)", out, re.M)
        frames = [p for p in map(parse_candump, out.splitlines()) if p]
        got = next((p for p in frames if p[1] == "can1"), None)
        echo = next((p for p in frames if p[1] == "can0"), None)  # can0's own frame, looped back when sent
        if not got or not sent:
            return False, f"can1 received nothing within 20 s (rc {rc.group(1) if rc else '?'}): {out.strip()[-300:]}"
        r.times["can_latency"] = got[0] - float(sent.group(1))
        if echo:
            r.times["can_wire"] = got[0] - echo[0]
        return (got[2] == "123#DEADBEEF",
                f"can1 received {got[2]} {r.times['can_latency'] * 1000:.1f} ms after cansend started on can0"
                + (f", {r.times['can_wire'] * 1000:.2f} ms after can0's echo of it" if echo else "")
                + f" (the ssh step {r.times['can_step']:.1f} s, with a 1 s wait for candump)")

    def do_reboot():
        seconds = board.reboot()
        r.times["reboot"] = seconds
        back = board.ssh("ip link show can0 >/dev/null && ip link show can1 >/dev/null && echo both", timeout=60,
                         check=False).stdout.strip()
        return back == "both", f"back in {seconds:.1f} s ({board.state}), can0 and can1 {'there' if back else 'missing'}"

    step("pid 1 is systemd", pid1)
    step("journald runs", journald)
    drivers = [step(f"{iface} driver", driver(iface)) for iface in ("can0", "can1")]
    if all(drivers) and step("can0, can1 up at 500 kbit/s", bring_up):
        step("a frame can0 -> can1", round_trip)
    if reboot:
        step("reboot", do_reboot)
    return r


# ---------------------------------------------------------------------------------------------
# CLI

def _image_line(image: BoardImage, seconds: float, cold: bool) -> str:
    info = image.info()
    if cold:
        return f"image built (cold) in {seconds:.1f} s: {image.dir}"
    return (f"image cached: {seconds:.1f} s (its cold build took {info.get('build_s', '?')} s on "
            f"{info.get('built', '?')}): {image.dir}")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="board_vm", description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    sub.add_parser("build", help="make the cached image (debootstrap, mke2fs) if it is not there")
    for name, text in (("up", "boot a board under DIR and keep it up until Ctrl-C (then power it off)"),
                       ("check", "boot a board, check systemd, journald, CAN and a reboot, print the times")):
        s = sub.add_parser(name, help=text)
        if name == "up":
            s.add_argument("dir", type=Path)
        else:
            s.add_argument("--dir", type=Path, help="the board's directory (default: a temporary one, removed after)")
            s.add_argument("--no-reboot", action="store_true", help="leave the reboot out")
        s.add_argument("--can", choices=["auto", *sorted(CAN_DEVICES)], default="auto",
                       help="the board's CAN controller (auto: ctucan if the kernel has its driver, else kvaser)")
        s.add_argument("--port", type=int, help="the ssh forward's port on 127.0.0.1 (default: a free one)")
        s.add_argument("--timeout", type=float, default=300.0, help="seconds to wait for the boot (default 300)")
    a = p.parse_args(argv)
    try:
        t0 = time.monotonic()
        cold = not is_built()
        image = build()
        image_line = _image_line(image, time.monotonic() - t0, cold)
        print(f"board vm: {image_line}")
        if a.cmd == "build":
            return 0
        if a.cmd == "up":
            return _up(a, image)
        return _check(a, image, image_line)
    except BoardError as e:
        print(f"board vm: {e}", file=sys.stderr)
        return 1


def _up(a, image: BoardImage) -> int:
    board = VirtualBoard(a.dir, image=image, can=a.can, port=a.port, ready_timeout=a.timeout)
    stop = {"now": False}

    def on_signal(*_):
        stop["now"] = True

    old = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        board.start()
        print(f"board vm: up in {board.times['boot']:.1f} s ({board.state}); console {board.console_log}")
        print(f"  ssh:        {board.ssh_command_line()}")
        print("  vsa flash:  --board root@127.0.0.1 " + " ".join(f"--ssh-option {o}" for o in board.ssh_options()))
        print("  Ctrl-C powers the board off")
        while not stop["now"] and board.running():
            time.sleep(0.5)
        if not board.running():
            print("board vm: QEMU exited (the board powered off)", file=sys.stderr)
    finally:
        for s, h in old.items():
            signal.signal(s, h)
        if board.running():
            clean = board.stop()
            print(f"board vm: {'powered off' if clean else 'killed'} in {board.times.get('poweroff', 0):.1f} s")
    return 0


def _check(a, image: BoardImage, image_line: str) -> int:
    tmp = None
    board_dir = a.dir
    if board_dir is None:
        tmp = tempfile.mkdtemp(prefix="vsa-board-vm-")
        board_dir = Path(tmp)
    board = VirtualBoard(board_dir, image=image, can=a.can, port=a.port, ready_timeout=a.timeout)
    try:
        board.start()
        print(f"board vm: booted to ssh ready in {board.times['boot']:.1f} s ({board.state}"
              + (f": failed {', '.join(board.failed_units)}" if board.failed_units else "") + ")")
        report = run_checks(board, reboot=not a.no_reboot)
    except BoardError as e:
        print(f"board vm: {e}", file=sys.stderr)
        board.kill()
        return 1
    finally:
        if board.running():
            clean = board.stop()
            print(f"board vm: {'powered off' if clean else 'killed'} in {board.times.get('poweroff', 0):.1f} s")
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)
    t = report.times
    print("board vm: times:")
    print(f"  {image_line}")
    print(f"  boot to ssh ready:   {board.times['boot']:.1f} s")
    if "can_latency" in t:
        print(f"  CAN frame can0 -> can1: {t['can_latency'] * 1000:.1f} ms on the board from cansend's start to "
              f"can1's reception" + (f", {t['can_wire'] * 1000:.2f} ms from can0's echo (sent) to can1's reception"
                                     if "can_wire" in t else "") + f"; the ssh step {t['can_step']:.1f} s")
    if "reboot" in t:
        print(f"  reboot to ssh ready: {t['reboot']:.1f} s")
    if "poweroff" in board.times:
        print(f"  poweroff:            {board.times['poweroff']:.1f} s")
    passed = sum(ok for _, ok, _ in report.results)
    print(f"board vm: check: {passed} of {len(report.results)} passed (CAN: QEMU's {CAN_DEVICES[board.can]['qemu']}, "
          f"the board's driver {CAN_DEVICES[board.can]['driver']})")
    return 0 if report.ok else 1


if __name__ == "__main__":
    sys.exit(main())
