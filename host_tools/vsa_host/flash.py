# SPDX-License-Identifier: Apache-2.0
"""vsa flash: put the firmware package on a board, start it, and confirm what runs; roll back otherwise.

    host_tools/vsa flash --board root@board [--config my_actuator.yaml] [--actuator knee]
    host_tools/vsa flash --board root@board --deb build/board-aarch64/packages/vsa-firmware_..._arm64.deb
    host_tools/vsa flash --board root@board --dry-run

Steps (each printed as it goes):
  1 package    build the board package (host_tools/vsa package --arch ARCH) or take --deb
  2 check      the package's fields, the board's architecture and what is installed there
  3 copy       the .deb (and --config with its spring table file) to the board over ssh
  4 install    dpkg -i --force-confold (the board's own configs stay), then --config as /etc/vsa/actuator.yaml
               and the spring table made from it (vsa_table_gen --table-out) as /etc/vsa/spring_table.bin,
               which the service runs (vsa_firmware --spring-table-if-present): no firmware build per spring
  5 restart    systemctl restart vsa-firmware.service, until it is active (Type=notify: READY=1)
  6 identity   the firmware's identity on [NAME/]VSA_IDENTITY (asked for with an identity request):
               the new package's version, the spring table hash and config hash of the installed config
               (with --config: the table file shipped, by its sha256)
  7 keep       the .deb is kept on the board (/var/lib/vsa-flash/) as the one to roll back to next time
A failure in steps 4-6 reinstalls the package kept by the last good flash (and its config), restarts it,
waits for its identity, and exits 1 naming the failed step and the remedy.
Exit status: 0 flashed and confirmed; 1 failed (rolled back, or nothing to roll back to); 2 bad arguments.
"""
from __future__ import annotations

import argparse
import hashlib
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from urllib.parse import parse_qs, urlparse

from . import command, log
from .paths import BUILD, ROOT, TABLE_GEN, binary

_log = log.get("flash")

SERVICE = "vsa-firmware.service"
PACKAGE = "vsa-firmware"
ACTUATOR_CONFIG = "/etc/vsa/actuator.yaml"
# The spring table made from the config; the unit passes --spring-table-if-present with it.
SPRING_TABLE = "/etc/vsa/spring_table.bin"
STATE_DIR = "/var/lib/vsa-flash"
# The firmware's default URL has ttl=0 (nothing leaves its machine); a board talks to the host with ttl=1.
DEFAULT_URL = "udpm://239.255.76.67:7667?ttl=1"
ARCHES = ("arm64", "amd64")
STEPS = ("package", "check", "copy", "install", "restart", "identity", "keep")
NAME_RE = re.compile(r"^[a-z][a-z0-9_-]{0,31}$")


class FlashError(RuntimeError):
    """A step failed: `step` names it, the message says what happened and what to do."""

    def __init__(self, step: str, message: str, remedy: str = ""):
        super().__init__(message)
        self.step = step
        self.remedy = remedy

    def __str__(self) -> str:
        text = f"{self.step}: {self.args[0]}"
        return text + (f" ({self.remedy})" if self.remedy else "")


@dataclass
class Options:
    board: str
    arch: str = "arm64"
    config: Path | None = None
    deb: Path | None = None
    actuator: str = ""
    dry_run: bool = False
    spring_table: Path | None = None  # with config: ship this table file (vsa calibrate spring's) instead
    lcm_url: str = DEFAULT_URL
    timeout_s: float = 60.0
    ssh_options: list[str] = field(default_factory=list)

    @property
    def host(self) -> str:
        return self.board.rsplit("@", 1)[-1]


def channel(base: str, actuator: str) -> str:
    """`[NAME/]BASE`, as the firmware names its channels."""
    from . import lcm_util

    return lcm_util.channel(base, actuator)


# ---------------------------------------------------------------------------------------------
# ssh

class Board:
    """The board over ssh (the real openssh client; options from --ssh-option)."""

    def __init__(self, opts: Options, say):
        self.opts = opts
        self.say = say
        self.ssh_base = ["ssh", "-o", "BatchMode=yes", "-o", "ConnectTimeout=15"]
        self.scp_base = ["scp", "-q", "-o", "BatchMode=yes", "-o", "ConnectTimeout=15"]
        for o in opts.ssh_options:
            self.ssh_base += ["-o", o]
            self.scp_base += ["-o", o]

    def ssh_argv(self, command: str) -> list[str]:
        return [*self.ssh_base, self.opts.board, command]

    def run(self, step: str, command: str, timeout: float = 300, check: bool = True) -> subprocess.CompletedProcess:
        try:
            done = subprocess.run(self.ssh_argv(command), capture_output=True, text=True, timeout=timeout)
        except subprocess.TimeoutExpired:
            raise FlashError(step, f"`{command}` on {self.opts.host} did not finish in {timeout:.0f} s",
                             "check that the board is up and not overloaded")
        if done.returncode == 255:
            raise FlashError(step, f"ssh to {self.opts.host} failed: {done.stderr.strip()}",
                             f"check the address, the key: ssh-copy-id {self.opts.board}")
        if check and done.returncode != 0:
            raise FlashError(step, f"`{command}` on {self.opts.host} failed ({done.returncode}): "
                             f"{(done.stderr or done.stdout).strip()[-1500:]}")
        return done

    def copy(self, step: str, local: Path, remote: str) -> None:
        argv = [*self.scp_base, str(local), f"{self.opts.board}:{remote}"]
        done = subprocess.run(argv, capture_output=True, text=True, timeout=600)
        if done.returncode != 0:
            raise FlashError(step, f"scp {local.name} to {self.opts.host} failed: {done.stderr.strip()}",
                             f"check the address, the key (ssh-copy-id {self.opts.board}) and the board's free space")


# ---------------------------------------------------------------------------------------------
# the package

def build_package(arch: str) -> Path:
    """The board package from this checkout: `host_tools/vsa package --arch ARCH` (prints its path)."""
    vsa = ROOT / "host_tools" / "vsa"
    done = subprocess.run([str(vsa), "package", "--arch", arch], stdout=subprocess.PIPE, text=True)
    paths = [l.strip() for l in done.stdout.splitlines() if l.strip().endswith(".deb")]
    if done.returncode != 0 or not paths:
        raise FlashError("package", f"host_tools/vsa package --arch {arch} failed ({done.returncode})",
                         "see its output above, or pass a built package with --deb FILE")
    return Path(paths[-1])


def deb_fields(deb: Path) -> dict[str, str]:
    done = subprocess.run(["dpkg-deb", "-f", str(deb), "Package", "Version", "Architecture"],
                          capture_output=True, text=True)
    if done.returncode != 0:
        raise FlashError("check", f"{deb} is not a Debian package: {done.stderr.strip()}",
                         "pass the .deb that host_tools/vsa package printed")
    out = {}
    for line in done.stdout.splitlines():
        k, _, v = line.partition(":")
        out[k.strip()] = v.strip()
    return out


def depends_names(deb: Path) -> list[str]:
    """The package names of the .deb's Depends (the first of each set of alternatives)."""
    done = subprocess.run(["dpkg-deb", "-f", str(deb), "Depends"], capture_output=True, text=True)
    names = []
    for dep in done.stdout.replace("\n", " ").split(","):
        first = dep.split("|")[0].strip()
        name = re.split(r"[\s(:]", first, maxsplit=1)[0] if first else ""
        if name:
            names.append(name)
    return names


def sha256_file(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


TABLE_MAGIC = b"VSASPRNG"


def _table_gen() -> str:
    """The project's table generator (the firmware's own table loader and builder)."""
    try:
        return str(binary(TABLE_GEN))
    except FileNotFoundError as e:
        raise FlashError("check", str(e).removesuffix(": run host_tools/vsa build"), "run host_tools/vsa build") from None


def make_table(config: Path, out: Path) -> str:
    """Writes the spring table file of this config to OUT (`vsa_table_gen --config CONFIG --table-out
    OUT`: the config loaded and checked by the firmware's own loader, the table by the firmware's
    builder) and returns the hash it carries, "0x%016x": SpringParamsHash of the config's spring
    parameters, which the firmware's identity shows (docs/design.md, The spring table as data)."""
    done = subprocess.run([_table_gen(), "--config", str(config), "--table-out", str(out)],
                          capture_output=True, text=True, timeout=300)
    if done.returncode != 0:
        said = (done.stderr or done.stdout).strip()
        raise FlashError("check", f"the actuator config {config} is refused: "
                         f"{said.splitlines()[0] if said else done.returncode}",
                         "fix the field it names (config/default_actuator.yaml shows them all)")
    head = out.read_bytes()[:32]
    if len(head) < 32 or head[:8] != TABLE_MAGIC:
        raise FlashError("check", f"the table generator wrote no table file to {out}", "rebuild: host_tools/vsa build")
    return f"0x{int.from_bytes(head[24:32], 'little'):016x}"


def check_table(config: Path, table: Path) -> None:
    """FlashError unless TABLE loads against CONFIG as the firmware loads it (`vsa_table_gen --check`)."""
    done = subprocess.run([_table_gen(), "--config", str(config), "--check", str(table)], capture_output=True,
                          text=True)
    if done.returncode != 0:
        raise FlashError("check", done.stderr.strip().removeprefix("vsa_table_gen: error: "),
                         "ship the table made for this config: vsa calibrate spring --config CONFIG")


def table_hash_of(config: Path) -> str:
    """The spring table hash a firmware accepting this config carries, "0x%016x" (make_table's)."""
    with tempfile.TemporaryDirectory(prefix="vsa-flash-") as tmp:
        return make_table(config, Path(tmp) / "spring_table.bin")


# ---------------------------------------------------------------------------------------------
# the identity

@dataclass
class Expected:
    version: str
    spring_table_hash: str
    config_hash: str
    describe: str = ""  # git describe / commit the package was built from (its BUILD file), if known
    commit: str = ""
    table_sha256: str = ""  # the table file shipped (--config): the identity must name it and its sha256


BUILD_FILE = "usr/share/doc/vsa-firmware/BUILD"


def deb_build_info(deb: Path) -> dict[str, str]:
    """The package's BUILD file (package_version=, git_describe=, git_commit=), {} without one."""
    import tarfile

    proc = subprocess.Popen(["dpkg-deb", "--fsys-tarfile", str(deb)], stdout=subprocess.PIPE)
    out: dict[str, str] = {}
    try:
        with tarfile.open(fileobj=proc.stdout, mode="r|*") as tar:
            for member in tar:
                if member.name.lstrip("./") == BUILD_FILE and member.isfile():
                    for line in tar.extractfile(member).read().decode(errors="replace").splitlines():
                        k, _, v = line.partition("=")
                        out[k.strip()] = v.strip()
                    break
    except tarfile.TarError:
        pass
    finally:
        proc.stdout.close()
        proc.kill()
        proc.wait()
    return out


def identity_is(ident, expected: Expected) -> bool:
    """The identity is of the expected build: its commit and describe (from the package's BUILD
    file), else its version compared with the package version."""
    if expected.commit:
        return ident.git_commit == expected.commit and (not expected.describe or ident.version == expected.describe)
    return version_matches(ident.version, expected.version, ident.git_commit)


def version_matches(identity_version: str, package_version: str, identity_commit: str = "") -> bool:
    """The identity says `git describe`; the package version is made from it (Debian allows no
    leading letter and no '-' in an upstream version without a revision, so it may be mangled)."""
    def norm(v: str) -> str:
        v = v.split(":", 1)[-1]
        v = v[1:] if v[:1] in ("v", "V") and v[1:2].isdigit() else v
        return re.sub(r"[-+~_.]", ".", v)
    m = re.search(r"(?:^|[.+~-])g([0-9a-f]{7,40})(?:$|[.+~-])", package_version)
    if m and (m.group(1) in identity_version or identity_commit.startswith(m.group(1))):
        return True
    return bool(identity_version) and (identity_version == package_version or
                                       norm(identity_version) == norm(package_version) or
                                       norm(package_version).startswith(norm(identity_version)))


def identity_mismatches(ident, expected: Expected, actuator: str = "") -> list[str]:
    """What in the identity IDENT differs from EXPECTED (and the actuator's name), one phrase each."""
    wrong = []
    if not identity_is(ident, expected):
        wrong.append(f"version {ident.version!r}, commit {ident.git_commit[:12]} (expected the package's "
                     f"{expected.version!r}" + (f", built from {expected.describe or expected.commit[:12]}"
                                                if expected.commit else "") + ")")
    if expected.spring_table_hash and ident.spring_table_hash.lower() != expected.spring_table_hash:
        wrong.append(f"spring_table_hash {ident.spring_table_hash} (expected {expected.spring_table_hash})")
    source = getattr(ident, "spring_table_source", "")
    if expected.table_sha256 and not (source.startswith(f"file {SPRING_TABLE} ") and
                                      f"sha256 {expected.table_sha256}" in source):
        wrong.append(f"spring table {source or '(not said)'} (expected the file {SPRING_TABLE} shipped, "
                     f"sha256 {expected.table_sha256[:16]}...)")
    if expected.config_hash and ident.config_hash.lower() != expected.config_hash:
        wrong.append(f"config_hash {ident.config_hash[:16]}... (expected {expected.config_hash[:16]}...)")
    if actuator and ident.actuator != actuator:
        wrong.append(f"actuator {ident.actuator!r} (expected {actuator!r})")
    return wrong


def wait_identity(opts: Options, expected: Expected, timeout_s: float, step: str):
    """Asks for and waits for an identity_t showing `expected`; returns it, or raises naming what differs."""
    try:
        import lcm
        from . import lcm_util
        t = lcm_util.types()
        identity_t, request_t = t.identity_t, t.identity_request_t
    except (ImportError, AttributeError, RuntimeError) as e:
        raise FlashError(step, f"the identity message type is not available here: {e}", "run host_tools/vsa build")
    url = opts.lcm_url
    lc = lcm.LCM(url)
    got = {"last": None}
    ident_ch = channel("VSA_IDENTITY", opts.actuator)
    req_ch = channel("VSA_IDENTITY_REQUEST", opts.actuator)

    def on_identity(_ch, data):
        try:
            got["last"] = identity_t.decode(data)
        except ValueError:
            pass

    sub = lc.subscribe(ident_ch, on_identity)
    deadline = time.monotonic() + timeout_s
    next_request = 0.0
    mismatch = ""
    try:
        while time.monotonic() < deadline:
            now = time.monotonic()
            if now >= next_request:
                req = request_t()
                req.utime = int(time.time() * 1e6)
                lc.publish(req_ch, req.encode())
                next_request = now + 0.5
            lc.handle_timeout(100)
            ident = got["last"]
            if ident is None:
                continue
            got["last"] = None
            wrong = identity_mismatches(ident, expected, opts.actuator)
            if not wrong:
                return ident
            mismatch = "; ".join(wrong)
    finally:
        lc.unsubscribe(sub)
    if mismatch:
        raise FlashError(step, f"the board runs something else: {mismatch}",
                         "the service may not have restarted; see journalctl -u vsa-firmware on the board")
    raise FlashError(step, f"no identity on {ident_ch} within {timeout_s:.0f} s (via {url})",
                     "check that the board's VSA_FIRMWARE_ARGS has --lcm-url with ttl=1 and the host a "
                     "multicast route towards the board (ip route add 224.0.0.0/4 dev IFACE)")


def describe_identity(ident) -> str:
    return (f"actuator {ident.actuator or '(unnamed)'}, version {ident.version}, commit {ident.git_commit[:12]}, "
            f"{ident.build_type} {ident.target}, hal {ident.hal}, table {ident.spring_table_hash} "
            f"({getattr(ident, 'spring_table_source', '') or 'source not said'}), "
            f"config {ident.config_hash[:16]}..., health {ident.health}")


# ---------------------------------------------------------------------------------------------
# the steps

class Flash:
    def __init__(self, opts: Options, out=sys.stdout):
        self.opts = opts
        self.out = out
        self.board = Board(opts, self.say)
        self.n = 0
        self.previous: dict | None = None  # {"version", "deb", "config"} kept by the last good flash
        self.installed_version = ""
        self.touched = False                # the board's package or config was changed
        self.build_info: dict[str, str] = {}
        self._tmp: tempfile.TemporaryDirectory | None = None  # the spring table made from --config

    def say(self, text: str) -> None:
        print(text, file=self.out, flush=True)

    def step(self, name: str, text: str) -> None:
        self.n = STEPS.index(name) + 1
        self.say(f"[{self.n}/{len(STEPS)}] {text}")

    def show(self, command: str) -> None:
        self.say(f"      $ {command}")

    def remote(self, step: str, command: str, timeout: float = 300) -> subprocess.CompletedProcess | None:
        self.show(f"ssh {self.opts.board} {shlex.quote(command)}")
        if self.opts.dry_run:
            return None
        return self.board.run(step, command, timeout=timeout)

    def run(self) -> int:
        o = self.opts
        # 1 package
        if o.deb is not None:
            self.step("package", f"take {o.deb}")
            if not o.deb.exists():
                raise FlashError("package", f"{o.deb} does not exist", "pass the path host_tools/vsa package printed")
            deb = o.deb
        else:
            self.step("package", f"build the board package: host_tools/vsa package --arch {o.arch}")
            if o.dry_run:
                deb = Path(f"build/board-aarch64/packages/{PACKAGE}_VERSION_{o.arch}.deb")
            else:
                deb = build_package(o.arch)
        # 2 check
        self.step("check", f"check {deb.name} and {o.host}")
        if o.dry_run and not deb.exists():
            fields = {"Package": PACKAGE, "Version": "VERSION", "Architecture": o.arch}
        else:
            fields = deb_fields(deb)
            self.show(f"dpkg-deb -f {deb} Package Version Architecture")
        if fields.get("Package") != PACKAGE:
            raise FlashError("check", f"{deb.name} is package {fields.get('Package')!r}, not {PACKAGE}",
                             "pass the firmware's package")
        if fields.get("Architecture") != o.arch:
            raise FlashError("check", f"{deb.name} is for {fields.get('Architecture')}, not --arch {o.arch}",
                             f"build it with host_tools/vsa package --arch {o.arch}")
        version = fields["Version"]
        self.build_info = {} if (o.dry_run and not deb.exists()) else deb_build_info(deb)
        if self.build_info.get("git_commit"):
            self.say(f"      {deb.name}: version {version}, built from {self.build_info.get('git_describe', '?')} "
                     f"({self.build_info['git_commit'][:12]})")
        config_hash = table_hash = table_sha256 = ""
        table_file = None
        if o.config is not None:
            self._tmp = tempfile.TemporaryDirectory(prefix="vsa-flash-")
            table_file = Path(self._tmp.name) / "spring_table.bin"
            self.show(f"{BUILD}/{TABLE_GEN} --config {o.config} --table-out TMP/spring_table.bin"
                      "  (the config loads; its spring table)")
            if not o.dry_run:
                table_hash = make_table(o.config, table_file)
                if o.spring_table is not None:  # an identified table, held to the config as the firmware holds it
                    check_table(o.config, o.spring_table)
                    shutil.copyfile(o.spring_table, table_file)
                    self.say(f"      spring table {o.spring_table}: loads against {o.config.name}, shipped instead")
                table_sha256 = sha256_file(table_file)
                config_hash = sha256_file(o.config)
                self.say(f"      config {o.config}: sha256 {config_hash[:16]}..., spring table {table_hash} "
                         f"(file sha256 {table_sha256[:16]}...)")
        needed = [] if (o.dry_run and not deb.exists()) else depends_names(deb)
        r = self.remote("check", "dpkg --print-architecture; "
                        f"dpkg-query -W -f '${{Version}} ${{db:Status-Abbrev}}\\n' {PACKAGE} 2>/dev/null || true; "
                        f"cat {STATE_DIR}/current 2>/dev/null || true", timeout=120)
        if r is not None:
            lines = r.stdout.splitlines() + ["", "", ""]
            board_arch = lines[0].strip()
            if board_arch != o.arch:
                raise FlashError("check", f"{o.host} is {board_arch or 'of unknown architecture'}, the package {o.arch}",
                                 f"pass --arch {board_arch}" if board_arch in ARCHES else "flash a board of this architecture")
            inst = lines[1].split()
            self.installed_version = inst[0] if len(inst) >= 2 and inst[1].startswith("ii") else ""
            kept = lines[2].split()
            if len(kept) >= 2:
                self.previous = {"version": kept[0], "deb": kept[1], "config": f"{STATE_DIR}/{kept[0]}.actuator.yaml",
                                 "git_commit": kept[2] if len(kept) > 2 else "",
                                 "git_describe": kept[3] if len(kept) > 3 else ""}
            if needed:
                have = self.board.run("check", "dpkg-query -W -f '${Package} ${db:Status-Abbrev}\\n' "
                                      + " ".join(needed) + " 2>/dev/null || true", timeout=120).stdout
                present = {l.split()[0].split(":")[0] for l in have.splitlines()
                           if len(l.split()) >= 2 and l.split()[1].startswith("ii")}
                missing = [n for n in needed if n not in present]
                if missing:
                    raise FlashError("check", f"{o.host} lacks packages {PACKAGE} depends on: {' '.join(missing)}",
                                     f"install them on the board: apt-get install {' '.join(missing)}")
            self.say(f"      board: {board_arch}, installed {self.installed_version or 'nothing'}, "
                     f"kept for roll-back: {self.previous['version'] if self.previous else 'nothing'}")
            if self.installed_version and (not self.previous or self.previous["version"] != self.installed_version):
                self.say(f"      note: the installed {self.installed_version} was not put there by vsa flash: "
                         "a failure now can only go back to " +
                         (self.previous["version"] if self.previous else "nothing (the service is stopped)"))
        # 3 copy
        incoming = f"{STATE_DIR}/incoming"
        remote_deb = f"{incoming}/{deb.name}"
        self.step("copy", f"copy {deb.name} to {o.host}" + (f" with {o.config.name}" if o.config else ""))
        self.remote("copy", f"mkdir -p {incoming}")
        self.show(f"scp {deb} {o.board}:{remote_deb}")
        if not o.dry_run:
            self.board.copy("copy", deb, remote_deb)
        if o.config is not None:
            self.show(f"scp {o.config} {o.board}:{incoming}/actuator.yaml")
            self.show(f"scp TMP/spring_table.bin {o.board}:{incoming}/spring_table.bin")
            if not o.dry_run:
                self.board.copy("copy", o.config, f"{incoming}/actuator.yaml")
                self.board.copy("copy", table_file, f"{incoming}/spring_table.bin")
        # 4-6 on the board; failures roll back
        try:
            self.install_and_confirm(remote_deb, version, incoming, table_hash, config_hash, o.config is not None,
                                     table_sha256)
        except FlashError as failure:
            if o.dry_run or not self.touched:
                raise
            self.say(f"flash FAILED at {failure}")
            self.rollback(failure)
            raise
        # 7 keep
        self.step("keep", f"keep {deb.name} on {o.host} for the next roll-back")
        self.remote("keep", f"cp {remote_deb} {STATE_DIR}/{deb.name} && cp {ACTUATOR_CONFIG} "
                    f"{STATE_DIR}/{version}.actuator.yaml && "
                    f"{{ if [ -f {SPRING_TABLE} ]; then cp {SPRING_TABLE} {STATE_DIR}/{version}.spring_table.bin; "
                    f"else rm -f {STATE_DIR}/{version}.spring_table.bin; fi; }} && "
                    f"echo '{version} {STATE_DIR}/{deb.name} {self.build_info.get('git_commit', '')} "
                    f"{self.build_info.get('git_describe', '')}' > {STATE_DIR}/current && "
                    + (f"[ '{self.previous['deb']}' = '{STATE_DIR}/{deb.name}' ] || "
                       f"echo '{self.previous['version']} {self.previous['deb']}' > {STATE_DIR}/previous; "
                       if self.previous else "true; ")
                    + f"rm -rf {incoming}")
        self.say(f"flashed {PACKAGE} {version} to {o.host}" + (" (dry run: nothing done)" if o.dry_run else ""))
        return 0

    def install_and_confirm(self, remote_deb, version, incoming, table_hash, config_hash, with_config,
                            table_sha256="") -> None:
        o = self.opts
        self.step("install", f"install {PACKAGE} {version} on {o.host}")
        self.touched = True
        # The config and spring table in use now are saved first: a roll-back puts them back.
        self.remote("install", f"mkdir -p {STATE_DIR} && if [ -f {ACTUATOR_CONFIG} ]; then "
                    f"cp {ACTUATOR_CONFIG} {STATE_DIR}/before-flash.actuator.yaml; fi && "
                    f"rm -f {STATE_DIR}/before-flash.spring_table.bin && if [ -f {SPRING_TABLE} ]; then "
                    f"cp {SPRING_TABLE} {STATE_DIR}/before-flash.spring_table.bin; fi")
        try:
            self.remote("install", f"DEBIAN_FRONTEND=noninteractive dpkg -i --force-confold {remote_deb}", timeout=600)
        except FlashError as e:
            e.remedy = e.remedy or "dpkg's message above names the problem (a missing dependency: apt-get install it on the board)"
            raise
        if with_config:
            # The table next to its config: the service's --spring-table-if-present runs it.
            self.remote("install", f"install -m 0644 {incoming}/actuator.yaml {ACTUATOR_CONFIG} && "
                        f"install -m 0644 {incoming}/spring_table.bin {SPRING_TABLE}")
        self.restart_and_confirm(version, table_hash, config_hash, "restart", "identity", table_sha256)

    def restart_and_confirm(self, version, table_hash, config_hash, restart_step, identity_step, table_sha256=""):
        o = self.opts
        version_is_new = restart_step == "restart"  # a roll-back's package is known by its version only
        if restart_step == "restart":
            self.step("restart", f"restart {SERVICE} (active after READY=1)")
        self.remote(restart_step, "systemctl daemon-reload")
        t0 = time.monotonic()
        try:
            self.remote(restart_step, f"systemctl restart {SERVICE}", timeout=o.timeout_s + 30)
        except FlashError as e:
            raise FlashError(restart_step, f"{SERVICE} did not start: {e.args[0]}{self.journal()}",
                             "the firmware's start-up message above says why") from None
        if not o.dry_run:
            self.wait_active(restart_step, max(1.0, o.timeout_s - (time.monotonic() - t0)))
        if identity_step == "identity":
            self.step("identity", f"wait for the identity on {channel('VSA_IDENTITY', o.actuator)}: "
                      f"version {version}, table and config hashes")
        if not table_hash:
            # No --config: the board's own /etc/vsa/actuator.yaml (kept by --force-confold) is the one.
            self.show(f"ssh {o.board} 'cat {ACTUATOR_CONFIG}'  (its sha256 and spring table hash)")
            if not o.dry_run:
                text = self.board.run(identity_step, f"cat {ACTUATOR_CONFIG}").stdout
                with tempfile.NamedTemporaryFile("w", suffix=".yaml", delete=False) as f:
                    f.write(text)
                try:
                    config_hash = hashlib.sha256(text.encode()).hexdigest()
                    table_hash = table_hash_of(Path(f.name))
                finally:
                    os.unlink(f.name)
        if o.dry_run:
            return None
        remaining = max(5.0, o.timeout_s - (time.monotonic() - t0))
        try:
            info = self.build_info if version_is_new else (self.previous or {})
            ident = wait_identity(o, Expected(version, table_hash, config_hash, info.get("git_describe", ""),
                                              info.get("git_commit", ""), table_sha256), remaining, identity_step)
        except FlashError as e:
            state = self.board.run(identity_step, f"systemctl is-active {SERVICE}", check=False, timeout=60).stdout.strip()
            if state != "active":
                raise FlashError(identity_step, f"{SERVICE} started, then became {state or 'unknown'} before its "
                                 f"identity showed the package{self.journal()}",
                                 "its last lines above say why (a watchdog timeout: the loop stalled or faulted)") from None
            e.args = (e.args[0] + self.journal(),)
            raise
        self.say(f"      identity: {describe_identity(ident)}")
        # Still active (a watchdog or a late fault shows here, not only at start).
        self.wait_active(identity_step, 5.0)
        return ident

    def wait_active(self, step: str, timeout_s: float) -> None:
        deadline = time.monotonic() + timeout_s
        state = ""
        while True:
            r = self.board.run(step, f"systemctl is-active {SERVICE}", check=False, timeout=60)
            state = r.stdout.strip()
            if state == "active":
                return
            if state == "failed" or time.monotonic() > deadline:
                break
            time.sleep(0.5)
        raise FlashError(step, f"{SERVICE} is {state or 'unknown'}, not active{self.journal()}",
                         f"see systemctl status {SERVICE} and journalctl -u vsa-firmware on the board")

    def journal(self) -> str:
        if self.opts.dry_run:
            return ""
        r = self.board.run("journal", f"journalctl -u {SERVICE} -n 16 --no-pager 2>&1 | tail -n 16", check=False,
                           timeout=60)
        text = "\n        ".join(l for l in r.stdout.splitlines() if l.strip())
        return f"\n      the service's last lines:\n        {text}" if text else ""

    def rollback(self, failure: FlashError) -> None:
        o = self.opts
        if not self.previous:
            self.say(f"roll-back: nothing kept by an earlier flash on {o.host}: stopping {SERVICE}")
            self.board.run("roll-back", f"systemctl stop {SERVICE}", check=False)
            failure.remedy = (failure.remedy + "; " if failure.remedy else "") + \
                f"the board has no good package to go back to: {SERVICE} is stopped"
            return
        prev = self.previous
        self.say(f"roll-back: reinstall {prev['version']} ({prev['deb']}) and its config and spring table")
        # The spring table goes back with the config it was kept with (none kept: none, the compiled-in).
        prev_table = f"{STATE_DIR}/{prev['version']}.spring_table.bin"
        before_table = f"{STATE_DIR}/before-flash.spring_table.bin"
        try:
            self.remote("roll-back", f"DEBIAN_FRONTEND=noninteractive dpkg -i --force-confold --force-downgrade "
                        f"{prev['deb']} && if [ -f {prev['config']} ]; then install -m 0644 {prev['config']} "
                        f"{ACTUATOR_CONFIG} && if [ -f {prev_table} ]; then install -m 0644 {prev_table} "
                        f"{SPRING_TABLE}; else rm -f {SPRING_TABLE}; fi; "
                        f"elif [ -f {STATE_DIR}/before-flash.actuator.yaml ]; then "
                        f"install -m 0644 {STATE_DIR}/before-flash.actuator.yaml {ACTUATOR_CONFIG} && "
                        f"if [ -f {before_table} ]; then install -m 0644 {before_table} {SPRING_TABLE}; "
                        f"else rm -f {SPRING_TABLE}; fi; fi", timeout=600)
            ident = self.restart_and_confirm(prev["version"], "", "", "roll-back", "roll-back")
        except FlashError as e:
            self.say(f"roll-back FAILED too: {e}")
            failure.remedy = (failure.remedy + "; " if failure.remedy else "") + \
                f"and the roll-back to {prev['version']} failed: log in and look (journalctl -u vsa-firmware)"
            return
        self.say(f"roll-back: {prev['version']} runs again ({describe_identity(ident)})")
        failure.remedy = (failure.remedy + "; " if failure.remedy else "") + \
            f"the board runs the previous {prev['version']} again"


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The options of vsa flash (main's parser and vsa_host.cli's subparser)."""
    p.add_argument("--board", required=True, metavar="[USER@]HOST", help="the board, as ssh reaches it")
    p.add_argument("--arch", default="arm64", choices=ARCHES, help="the board's Debian architecture (default arm64)")
    p.add_argument("--config", type=Path, metavar="FILE",
                   help=f"install this actuator config as {ACTUATOR_CONFIG}, its spring table as {SPRING_TABLE}")
    p.add_argument("--spring-table", type=Path, metavar="FILE",
                   help=f"with --config: ship this table file as {SPRING_TABLE} instead of the config's nominal "
                        "one (the identified table of vsa calibrate spring; checked against the config first)")
    p.add_argument("--deb", type=Path, metavar="FILE", help="this package instead of building one")
    p.add_argument("--actuator", default="", metavar="NAME", help="the actuator's name (its channels' prefix)")
    p.add_argument("--dry-run", action="store_true", help="print the steps and commands, do nothing")
    p.add_argument("--lcm-url", default=DEFAULT_URL, metavar="URL", help=f"LCM to hear the board on (default {DEFAULT_URL})")
    p.add_argument("--timeout", type=float, default=60.0, metavar="S",
                   help="longest wait for the service and its identity [s] (default 60)")
    p.add_argument("--ssh-option", action="append", default=[], metavar="OPT",
                   help="an ssh -o option, e.g. IdentityFile=~/.ssh/board (repeatable)")


def options_from(a: argparse.Namespace, p: argparse.ArgumentParser) -> Options:
    """The Options of parsed arguments A, or p.error."""
    if a.actuator and not NAME_RE.match(a.actuator):
        p.error(f"--actuator {a.actuator!r}: 1..32 characters of a-z 0-9 _ -, starting with a letter")
    if a.timeout <= 0:
        p.error(f"--timeout {a.timeout}: a number of seconds > 0")
    url = urlparse(a.lcm_url)
    ttl = parse_qs(url.query).get("ttl", ["0"])[0]
    if url.scheme != "udpm" or ttl not in ("0", "1"):
        p.error(f"--lcm-url {a.lcm_url!r}: a udpm:// URL with ttl=0 or ttl=1 (the board's link only)")
    if a.config is not None and not a.config.is_file():
        p.error(f"--config {a.config}: no such file")
    if a.spring_table is not None and a.config is None:
        p.error("--spring-table: needs --config (the table is held to the config it ships with)")
    if a.spring_table is not None and not a.spring_table.is_file():
        p.error(f"--spring-table {a.spring_table}: no such file")
    if not re.match(r"^([A-Za-z0-9._-]+@)?[A-Za-z0-9.:_-]+$", a.board):
        p.error(f"--board {a.board!r}: [USER@]HOST")
    return Options(board=a.board, arch=a.arch, config=a.config, deb=a.deb, actuator=a.actuator,
                   dry_run=a.dry_run, lcm_url=a.lcm_url, timeout_s=a.timeout, ssh_options=a.ssh_option,
                   spring_table=a.spring_table)


def run(opts: Options) -> int:
    """Flash with OPTS: 0, or 1 after a failed step (rolled back)."""
    try:
        return Flash(opts).run()
    except FlashError as e:
        _log.error(f"step {e}")
        return 1


register, main = command.subcommand(
    "flash", help="install the firmware package on a board over ssh, confirm its identity", add_arguments=add_arguments,
    run=lambda args, p, argv: run(options_from(args, p)), description=__doc__.split("\n\n")[0],
    epilog=__doc__.split("\n\n", 2)[2], formatter_class=argparse.RawDescriptionHelpFormatter)


if __name__ == "__main__":
    sys.exit(main())
