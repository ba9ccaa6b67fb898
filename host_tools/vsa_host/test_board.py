# SPDX-License-Identifier: Apache-2.0
"""The test board: a stand-in for an arm64 Debian 12 controller board, for the deploy tier.

It is *not* a board: an arm64 Debian root (debootstrap --arch arm64, run through binfmt_misc and
qemu-user-static) in a network namespace of its own, with the arm64 sshd serving it, joined by a
veth pair to a second private namespace, "the host side", where `vsa flash`, the sim plant and LCM
listeners run. Multicast is routed over the veth on both sides, so LCM with ttl=1 crosses it and
nothing leaves the two namespaces. A chroot has no systemd: `systemctl` on the test board is a
stand-in (vsa_host/board_systemctl.py, named so in its header) that runs the unit's ExecStart as
systemd would.

The root is built once and cached under ~/.cache/vsa-board/ (keyed by a hash of what goes in it);
each board gets a fresh overlay of it, so runs do not leak into each other.

    python3 -m vsa_host.test_board build          # make the cached root (slow the first time)
    python3 -m vsa_host.test_board up DIR         # a board under DIR, prints how to reach it; Ctrl-C ends it
"""
from __future__ import annotations

import argparse
import hashlib
import os
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

SUITE = "bookworm"
ARCH = "arm64"
MIRROR = "http://deb.debian.org/debian"
# sshd to reach the board; the package's Depends (the firmware's runtime libraries, adduser for its
# user, iproute2 for its CAN set-up helper), as a board's image has them; python3 for the systemctl
# stand-in; procps for looking around on the board.
PACKAGES = (
    "openssh-server",
    "libyaml-cpp0.7",
    "libssl3",
    "libglib2.0-0",
    "libsystemd0",
    "adduser",
    "iproute2",
    "python3-minimal",
    "libpython3.11-stdlib",
    "procps",
)
# Bumped when the way the root is made changes (it is part of the cache key).
RECIPE = "2"
CACHE = Path(os.environ.get("VSA_BOARD_CACHE", Path.home() / ".cache" / "vsa-board"))
BINFMT = Path("/proc/sys/fs/binfmt_misc")
QEMU_BINFMT_CONF = Path("/usr/lib/binfmt.d/qemu-aarch64.conf")
STANDIN = Path(__file__).resolve().parent / "board_systemctl.py"

HOST_ADDR = "10.77.0.1"
BOARD_ADDR = "10.77.0.2"
PREFIX = 30


class BoardError(RuntimeError):
    """The test board could not be made or started; the message says why and what to do."""


class BoardUnavailable(BoardError):
    """This machine cannot run a test board at all (binfmt_misc, debootstrap, root missing)."""


def _run(cmd, check=True, **kw) -> subprocess.CompletedProcess:
    done = subprocess.run(cmd, capture_output=True, text=True, **kw)
    if check and done.returncode != 0:
        raise BoardError(f"{' '.join(map(str, cmd))} failed ({done.returncode}): "
                         f"{(done.stderr or done.stdout).strip()[-2000:]}")
    return done


# ---------------------------------------------------------------------------------------------
# binfmt_misc: arm64 binaries run transparently (also inside a chroot: the F flag)

def ensure_binfmt() -> None:
    """Mounts binfmt_misc if needed and registers qemu-aarch64 (with the F flag) if it is not."""
    if os.geteuid() != 0:
        raise BoardUnavailable("the test board needs root (mounts, chroot, network namespaces)")
    if not (BINFMT / "register").exists():
        done = subprocess.run(["mount", "-t", "binfmt_misc", "binfmt_misc", str(BINFMT)],
                              capture_output=True, text=True)
        if done.returncode != 0 or not (BINFMT / "register").exists():
            raise BoardUnavailable(f"binfmt_misc cannot be mounted on {BINFMT}: "
                                   f"{done.stderr.strip() or 'no register file after mount'}")
    entry = BINFMT / "qemu-aarch64"
    if entry.exists():
        text = entry.read_text()
        if "enabled" not in text.splitlines()[0]:
            entry.write_text("1")
        if "F" not in next((l for l in text.splitlines() if l.startswith("flags:")), ""):
            raise BoardUnavailable("qemu-aarch64 is registered in binfmt_misc without the F flag: "
                                   "it cannot run inside a chroot (re-register it with F)")
        return
    if QEMU_BINFMT_CONF.exists():
        line = QEMU_BINFMT_CONF.read_text().strip()
    else:
        qemu = shutil.which("qemu-aarch64-static")
        if qemu is None:
            raise BoardUnavailable("qemu-user-static is not installed (apt-get install qemu-user-static)")
        line = (r":qemu-aarch64:M::\x7f\x45\x4c\x46\x02\x01\x01\x00\x00\x00\x00\x00\x00\x00\x00\x00"
                r"\x02\x00\xb7\x00:\xff\xff\xff\xff\xff\xff\xff\x00\xff\xff\xff\xff\xff\xff\xff\xff"
                rf"\xfe\xff\xff\xff:{qemu}:F")
    try:
        (BINFMT / "register").write_text(line)
    except OSError as e:
        raise BoardUnavailable(f"cannot register qemu-aarch64 in binfmt_misc: {e}") from e


# ---------------------------------------------------------------------------------------------
# The cached root

def cache_key() -> str:
    h = hashlib.sha256("\n".join((RECIPE, SUITE, ARCH, MIRROR, *sorted(PACKAGES))).encode())
    return h.hexdigest()[:16]


def cached_root() -> Path:
    return CACHE / f"root-{SUITE}-{ARCH}-{cache_key()}"


def _copy_ca_certs(root: Path) -> None:
    """This workplace reaches the registries through its own CA: give the root the same trust."""
    for src in (Path("/usr/local/share/ca-certificates"),):
        if src.is_dir():
            shutil.copytree(src, root / src.relative_to("/"), dirs_exist_ok=True)
    bundle = Path("/etc/ssl/certs/ca-certificates.crt")
    if bundle.exists():
        (root / "etc/ssl/certs").mkdir(parents=True, exist_ok=True)
        shutil.copy2(bundle, root / "etc/ssl/certs/ca-certificates.crt")


def build_root(log=print) -> Path:
    """The cached arm64 root, made by debootstrap (two stages) if it is not there yet (under a lock:
    parallel runs wait for one build)."""
    import fcntl

    ensure_binfmt()
    root = cached_root()
    if (root / ".vsa-board-done").exists():
        return root
    CACHE.mkdir(parents=True, exist_ok=True)
    with open(CACHE / ".lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if (root / ".vsa-board-done").exists():
            return root
        return _build_root_locked(root, log)


def _build_root_locked(root: Path, log) -> Path:
    if shutil.which("debootstrap") is None:
        raise BoardUnavailable("debootstrap is not installed (apt-get install debootstrap)")
    work = root.with_name(root.name + ".partial")
    if work.exists():
        _umount_below(work)
        shutil.rmtree(work)
    work.mkdir(parents=True)
    t0 = time.monotonic()
    log(f"test board: debootstrap --foreign --arch {ARCH} {SUITE} (first stage) into {work}")
    _run(["debootstrap", "--foreign", f"--arch={ARCH}", "--variant=minbase",
          f"--include={','.join(PACKAGES)}", SUITE, str(work), MIRROR])
    log(f"test board: second stage in the chroot (arm64 under qemu-user), {time.monotonic() - t0:.0f} s so far")
    _run(["chroot", str(work), "/debootstrap/debootstrap", "--second-stage"])
    _copy_ca_certs(work)
    # Board basics a product image has: a hostname, sshd's run directory made at start.
    (work / "etc/hostname").write_text("vsa-test-board\n")
    _umount_below(work)
    (work / ".vsa-board-done").write_text(f"{cache_key()}\n{time.monotonic() - t0:.1f} s\n")
    work.rename(root)
    log(f"test board: root ready in {time.monotonic() - t0:.0f} s: {root}")
    for old in CACHE.glob("root-*"):  # roots of older package lists
        if old != root and not old.name.endswith(".partial"):
            _umount_below(old)
            shutil.rmtree(old, ignore_errors=True)
    return root


def _umount_below(path: Path) -> None:
    mounts = [l.split()[1] for l in Path("/proc/mounts").read_text().splitlines()]
    for m in sorted((m for m in mounts if m.startswith(str(path) + "/") or m == str(path)), reverse=True):
        subprocess.run(["umount", "-l", m], capture_output=True)


# ---------------------------------------------------------------------------------------------
# A running board

SSHD_CONFIG = """\
# test board: sshd for root with the test's key only
Port 22
ListenAddress {addr}
HostKey /etc/ssh/ssh_host_ed25519_key
PermitRootLogin prohibit-password
PasswordAuthentication no
KbdInteractiveAuthentication no
UsePAM no
AuthorizedKeysFile .ssh/authorized_keys
PidFile /run/sshd.pid
Subsystem sftp internal-sftp
AcceptEnv LANG
"""

BOARD_SCRIPT = r"""
set -e
root="$1"
mount --make-rprivate /
mount -t overlay overlay -o "lowerdir=$2,upperdir=$3/upper,workdir=$3/work" "$root"
mount -t proc proc "$root/proc"
mount -t sysfs sysfs "$root/sys"
mount --rbind /dev "$root/dev"
mount -t tmpfs -o mode=755 tmpfs "$root/run"
mount -t tmpfs -o mode=1777 tmpfs "$root/tmp"
mkdir -p "$root/run/sshd"
exec chroot "$root" /usr/sbin/sshd -D -e -f /etc/ssh/sshd_config_test
"""


@dataclass
class Board:
    """A running test board under `dir` (see up()); end it with down()."""
    dir: Path
    tag: str
    host_ns: str
    board_ns: str
    root: Path
    key: Path
    known_hosts: Path
    sshd: subprocess.Popen | None = None
    addr: str = BOARD_ADDR
    host_addr: str = HOST_ADDR
    log: list[str] = field(default_factory=list)

    @property
    def target(self) -> str:
        return f"root@{self.addr}"

    def ssh_options(self) -> list[str]:
        """ssh -o options for `vsa flash --ssh-option`."""
        return [f"IdentityFile={self.key}", f"UserKnownHostsFile={self.known_hosts}",
                "StrictHostKeyChecking=accept-new", "BatchMode=yes", "ConnectTimeout=20",
                "IdentitiesOnly=yes"]

    def host_side(self, argv: list[str]) -> list[str]:
        """`argv` as a command run in the host-side namespace."""
        return ["ip", "netns", "exec", self.host_ns, *argv]

    def ssh(self, command: str, timeout: float = 120, check: bool = True) -> subprocess.CompletedProcess:
        opts = [a for o in self.ssh_options() for a in ("-o", o)]
        done = subprocess.run(self.host_side(["ssh", *opts, self.target, command]),
                              capture_output=True, text=True, timeout=timeout)
        if check and done.returncode != 0:
            raise BoardError(f"ssh {self.target} {command!r} failed ({done.returncode}): {done.stderr.strip()}")
        return done

    def write(self, path: str, text: str) -> None:
        """Writes a file on the board (as a user would over ssh: here straight into its root)."""
        dest = self.dir / "upper" / path.lstrip("/")
        dest.parent.mkdir(parents=True, exist_ok=True)
        dest.write_text(text)

    def down(self) -> None:
        # Everything in the board's namespace was started by this board (sshd, the stand-in, the
        # firmware): end those by PID, then the namespaces (the mounts go with sshd's mount namespace).
        for _ in range(3):
            pids = _run(["ip", "netns", "pids", self.board_ns], check=False).stdout.split()
            if not pids:
                break
            for pid in pids:
                try:
                    os.kill(int(pid), signal.SIGKILL)
                except (ProcessLookupError, ValueError):
                    pass
            time.sleep(0.2)
        if self.sshd is not None:
            try:
                self.sshd.wait(timeout=10)
            except subprocess.TimeoutExpired:
                pass
        for ns in (self.board_ns, self.host_ns):
            pids = _run(["ip", "netns", "pids", ns], check=False).stdout.split()
            for pid in pids:
                try:
                    os.kill(int(pid), signal.SIGKILL)
                except (ProcessLookupError, ValueError):
                    pass
            _run(["ip", "netns", "del", ns], check=False)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.down()


def _netns_setup(host_ns: str, board_ns: str, tag: str) -> None:
    for ns in (host_ns, board_ns):
        _run(["ip", "netns", "add", ns])
    # The veth is made inside the host-side namespace and its peer moved straight to the board's:
    # neither end ever exists in this machine's own namespace.
    _run(["ip", "-n", host_ns, "link", "add", "veth-host", "type", "veth",
          "peer", "name", "veth-board", "netns", board_ns])
    for ns, dev, addr in ((host_ns, "veth-host", HOST_ADDR), (board_ns, "veth-board", BOARD_ADDR)):
        for cmd in (["link", "set", "lo", "up"],
                    ["addr", "add", f"{addr}/{PREFIX}", "dev", dev],
                    ["link", "set", dev, "multicast", "on"],
                    ["link", "set", dev, "up"],
                    ["route", "add", "224.0.0.0/4", "dev", dev]):
            _run(["ip", "-n", ns, *cmd])


def _prepare_upper(board_dir: Path, key_pub: str, host_key: Path) -> Path:
    upper = board_dir / "upper"
    for d in ("upper", "work", "root"):
        (board_dir / d).mkdir(parents=True, exist_ok=True)
    ssh_dir = upper / "root/.ssh"
    ssh_dir.mkdir(parents=True, exist_ok=True, mode=0o700)
    (ssh_dir / "authorized_keys").write_text(key_pub)
    os.chmod(ssh_dir, 0o700)
    os.chmod(ssh_dir / "authorized_keys", 0o600)
    etc_ssh = upper / "etc/ssh"
    etc_ssh.mkdir(parents=True, exist_ok=True)
    (etc_ssh / "sshd_config_test").write_text(SSHD_CONFIG.format(addr=BOARD_ADDR))
    shutil.copy2(host_key, etc_ssh / "ssh_host_ed25519_key")
    shutil.copy2(host_key.with_suffix(".pub"), etc_ssh / "ssh_host_ed25519_key.pub")
    os.chmod(etc_ssh / "ssh_host_ed25519_key", 0o600)
    # The systemctl stand-in, in place of the real one (there is no systemd in the chroot).
    bin_dir = upper / "usr/bin"
    bin_dir.mkdir(parents=True, exist_ok=True)
    shutil.copy2(STANDIN, bin_dir / "systemctl")
    os.chmod(bin_dir / "systemctl", 0o755)
    if not (bin_dir / "journalctl").exists():
        os.symlink("systemctl", bin_dir / "journalctl")  # the stand-in answers as journalctl -u UNIT too
    return upper


def up(board_dir: Path, log=print, ready_timeout: float = 120.0) -> Board:
    """Starts a fresh test board under `board_dir` (an overlay on the cached root); ssh is ready."""
    board_dir = Path(board_dir).resolve()
    lower = build_root(log)
    for tool in ("ssh", "ssh-keygen", "ip", "unshare", "chroot"):
        if shutil.which(tool) is None:
            raise BoardUnavailable(f"{tool} is not installed (openssh-client, iproute2, util-linux, coreutils)")
    board_dir.mkdir(parents=True, exist_ok=True)
    key = board_dir / "id_ed25519"
    host_key = board_dir / "ssh_host_ed25519_key"
    for k in (key, host_key):
        if not k.exists():
            _run(["ssh-keygen", "-q", "-t", "ed25519", "-N", "", "-C", "vsa-test-board", "-f", str(k)])
    _prepare_upper(board_dir, key.with_suffix(".pub").read_text(), host_key)
    tag = f"{os.getpid() % 100000}{int(time.monotonic() * 1000) % 1000}"
    board = Board(dir=board_dir, tag=tag, host_ns=f"vsa-host-{tag}", board_ns=f"vsa-board-{tag}",
                  root=board_dir / "root", key=key, known_hosts=board_dir / "known_hosts")
    try:
        _netns_setup(board.host_ns, board.board_ns, tag)
        sshd_log = open(board_dir / "sshd.log", "w")
        board.sshd = subprocess.Popen(
            ["ip", "netns", "exec", board.board_ns, "unshare", "-m", "--", "sh", "-c", BOARD_SCRIPT, "sh",
             str(board.root), str(lower), str(board_dir)],
            stdout=sshd_log, stderr=subprocess.STDOUT, start_new_session=True)
        deadline = time.monotonic() + ready_timeout
        while True:
            if board.sshd.poll() is not None:
                raise BoardError(f"the board's sshd exited ({board.sshd.returncode}): "
                                 f"{(board_dir / 'sshd.log').read_text()[-2000:]}")
            done = subprocess.run(board.host_side(
                ["ssh", *[a for o in board.ssh_options() for a in ("-o", o)], board.target, "true"]),
                capture_output=True, text=True, timeout=120)
            if done.returncode == 0:
                break
            if time.monotonic() > deadline:
                raise BoardError(f"ssh to the test board did not answer within {ready_timeout:.0f} s: "
                                 f"{done.stderr.strip()}")
            time.sleep(1.0)
    except BaseException:
        board.down()
        raise
    return board


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="test_board", description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    sub.add_parser("build", help="make the cached arm64 root (debootstrap) if it is not there")
    u = sub.add_parser("up", help="start a board under DIR and keep it up until Ctrl-C")
    u.add_argument("dir", type=Path)
    a = p.parse_args(argv)
    try:
        if a.cmd == "build":
            t0 = time.monotonic()
            root = build_root()
            print(f"{root} ({time.monotonic() - t0:.1f} s)")
            return 0
        board = up(a.dir)
        print(f"test board up: ip netns exec {board.host_ns} ssh "
              + " ".join(f"-o {o}" for o in board.ssh_options()) + f" {board.target}")
        try:
            signal.pause()
        except KeyboardInterrupt:
            pass
        board.down()
        return 0
    except BoardError as e:
        print(f"test board: {e}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
