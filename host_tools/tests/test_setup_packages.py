# SPDX-License-Identifier: Apache-2.0
"""The set-up's apt lists bring every program that the tiers and the host tools run.

`host_tools/vsa setup` installs the union of host_tools/setup/apt-packages.txt, host_tools/vm/apt-packages.txt
and host_tools/cross/apt-packages.txt (apt_wanted in host_tools/vsa) on top of a fresh Debian 12 root. A
program that the tiers run but none of those lists brings fails there and only there: CPack's
dpkg-shlibdeps runs `file`, which this machine happened to have and a fresh root does not. PROGRAMS names
each external program with the Debian package its file belongs to, and:
  (a) every such package is in the lists or in the fresh root (MINBASE), itself or through a package
      there that depends on it (PULLED_IN, checked against dpkg's database where both are installed);
      a program run outside the board's tiers does not rely on the cross list (read only for the board);
  (b) a scan of the sources (Python argv lists and shutil.which, shell command words, CMake
      find_program, COMMAND and tool settings) finds no program missing from PROGRAMS or ALLOWED, and
      every entry of PROGRAMS is either found by it or run by a tool (RUN_BY_TOOLS);
  (c) where a program is installed here, `dpkg -S` of its file names the package of PROGRAMS.
Adding a call to a new program: add it to PROGRAMS with its package (`dpkg -S $(which PROG)`) and that
package to host_tools/setup/apt-packages.txt, with a comment naming the tier that needs it.
"""
from __future__ import annotations

import ast
import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
APT_LISTS = (ROOT / "host_tools/setup/apt-packages.txt", ROOT / "host_tools/vm/apt-packages.txt",
             ROOT / "host_tools/cross/apt-packages.txt")

# The fresh root `host_tools/vsa test` starts from: debootstrap --variant=minbase
# --include=ca-certificates,git,python3,python3-venv,python3-pip,sudo,iproute2,util-linux bookworm.
# minbase is Debian 12's Priority: required packages and apt (with its Depends gpgv and
# debian-archive-keyring); the rest is the --include list. (Only packages that hold programs matter here;
# what they depend on in turn is in PULLED_IN where a program needs it.)
MINBASE = frozenset({
    # Priority: required (Debian 12)
    "apt", "base-files", "base-passwd", "bash", "bsdutils", "coreutils", "dash", "debconf", "debianutils",
    "diffutils", "dpkg", "e2fsprogs", "findutils", "grep", "gzip", "hostname", "init-system-helpers",
    "libc-bin", "libpam-modules", "libpam-modules-bin", "libpam-runtime", "login", "mawk", "mount",
    "ncurses-base", "ncurses-bin", "passwd", "perl-base", "sed", "sysvinit-utils", "tar", "tzdata",
    "util-linux",
    # apt's Depends
    "gpgv", "debian-archive-keyring",
    # --include
    "ca-certificates", "git", "python3", "python3-venv", "python3-pip", "sudo", "iproute2",
})

# Every external program the tiers and host tools run -> the Debian package its file belongs to
# (`dpkg -S`; through alternatives and symlinks, the package of the file at the end, or of a link on the
# way). Programs of the venv (lcm-gen, lcm-logger, lcm-spy, pip) and of the build are not here (ALLOWED).
PROGRAMS = {
    # the build and the host tier (host_tools/vsa, CMake, ctest, pytest)
    "bash": "bash",
    "sh": "dash",
    "python3": "python3-minimal",
    "cmake": "cmake",
    "ctest": "cmake",
    "cpack": "cmake",
    "ninja": "ninja-build",
    "ccache": "ccache",
    "c++": "g++-12",  # CMake's default host compilers
    "cc": "gcc-12",
    "git": "git",
    "apt-get": "apt",
    "apt-cache": "apt",
    "dpkg": "dpkg",
    "dpkg-query": "dpkg",
    "dpkg-deb": "dpkg",
    # the Debian package (packaging/, vsa package, test_package.py) and its unit (tests/packaging)
    "file": "file",
    "dpkg-shlibdeps": "dpkg-dev",
    "objdump": "binutils",
    "readelf": "binutils",
    "systemd-analyze": "systemd",
    "strace": "strace",
    "setpriv": "util-linux",
    # LCM in private network namespaces, the tools (demo, record, spy, flash)
    "unshare": "util-linux",
    "nsenter": "util-linux",
    "chrt": "util-linux",
    "flock": "util-linux",
    "ip": "iproute2",
    "java": "openjdk-17-jre-headless",
    "javac": "openjdk-17-jdk-headless",
    "jar": "openjdk-17-jdk-headless",
    "Xvfb": "xvfb",
    "import": "imagemagick-6.q16",
    "xdotool": "xdotool",
    # the sanitizer and fuzz trees (preset host-fuzz: clang)
    "clang++": "clang",
    "llvm-symbolizer": "llvm",
    # the vcan tiers: host_tools/vm/vcan-run and its VM (which runs the host's programs), tests/vcan
    "qemu-system-x86_64": "qemu-system-x86",
    "busybox": "busybox-static",
    "cpio": "cpio",
    "xz": "xz-utils",
    "zstd": "zstd",
    "gzip": "gzip",
    "modinfo": "kmod",
    "ldd": "libc-bin",
    "awk": "mawk",
    "candump": "can-utils",
    "cansend": "can-utils",
    # the cross tier: the aarch64 board (host_tools/cross), the Cortex-M4F (tests/mcu)
    "aarch64-linux-gnu-g++": "g++-aarch64-linux-gnu",
    "aarch64-linux-gnu-gcc": "gcc-aarch64-linux-gnu",
    "qemu-aarch64-static": "qemu-user-static",
    "qemu-system-aarch64": "qemu-system-arm",
    "qemu-img": "qemu-utils",
    "mke2fs": "e2fsprogs",
    "debootstrap": "debootstrap",
    "wget": "wget",
    "gpgv": "gpgv",
    "arm-none-eabi-gcc": "gcc-arm-none-eabi",
    "arm-none-eabi-g++": "gcc-arm-none-eabi",
    "arm-none-eabi-objcopy": "binutils-arm-none-eabi",
    "arm-none-eabi-size": "binutils-arm-none-eabi",
    "qemu-system-arm": "qemu-system-arm",
    # the deploy tier (vsa flash against the test board)
    "ssh": "openssh-client",
    "scp": "openssh-client",
    "ssh-keygen": "openssh-client",
    "mount": "mount",
    "umount": "mount",
    "chroot": "coreutils",
    # the basics every script uses
    **{p: "coreutils" for p in (
        "basename", "cat", "chmod", "cp", "cut", "date", "dirname", "du", "env", "head", "id", "ln", "ls",
        "mkdir", "mkfifo", "mktemp", "mv", "nproc", "od", "paste", "readlink", "realpath", "rm",
        "sha256sum", "sleep", "sort", "tail", "tee", "timeout", "tr", "uname", "wc")},
    "grep": "grep",
    "sed": "sed",
    "find": "findutils",
    "tar": "tar",
}

# Packages of PROGRAMS that are not in the lists themselves: the package in the lists (or MINBASE) whose
# Depends/Pre-Depends bring them in (apt installs with --no-install-recommends: Recommends do not count).
PULLED_IN = {
    "python3-minimal": "python3",
    "g++-12": "build-essential",
    "gcc-12": "build-essential",
    "binutils": "dpkg-dev",
    "openjdk-17-jre-headless": "openjdk-17-jdk",
    "openjdk-17-jdk-headless": "openjdk-17-jdk",
    "imagemagick-6.q16": "imagemagick",
    "gcc-aarch64-linux-gnu": "g++-aarch64-linux-gnu",
    "binutils-arm-none-eabi": "gcc-arm-none-eabi",
    "wget": "debootstrap",
}

# Programs of PROGRAMS that no source of the project names where the scan looks: who runs them.
RUN_BY_TOOLS = {
    "file": "CPack's DEB generator (CPACK_DEBIAN_PACKAGE_SHLIBDEPS, the amd64 package) on each staged file",
    "dpkg-shlibdeps": "CPack's DEB generator (CPACK_DEBIAN_PACKAGE_SHLIBDEPS, the amd64 package)",
    "objdump": "dpkg-shlibdeps",
    "c++": "CMake, the host presets' default C++ compiler",
    "cc": "CMake, the host presets' default C compiler",
    "llvm-symbolizer": "clang's sanitizer runtime (fuzz tier), by that name from PATH, for file:line in reports",
    "wget": "debootstrap (host_tools/cross/sysroot-arm64, the test board), its downloads",
    "gpgv": "debootstrap, the Release file's signature",
    "busybox": "host_tools/vm/vcan-run (find_busybox: the VM's initramfs)",
    "env": "tests/packaging/unit_runtime.py (the strace run's wrapper); guest-init.sh's hostrun (the host's env)",
    "javac": "CMake's FindJava (the lcm types' jar for lcm-spy)",
    "jar": "CMake's FindJava (the lcm types' jar for lcm-spy)",
    "ldd": "host_tools/vm/vcan-run (find_busybox)",
}

# Names the scan finds that are not Debian programs: the project's own, the venv's.
ALLOWED = {
    "lcm-gen": "the lcm wheel's (venv) lcm-gen, an imported CMake target (cmake/VsaLcm.cmake)",
    "vsa_drives": "the project's own (the build's, or the vsa-firmware package's /usr/bin/vsa_drives on a board)",
}

# Shell builtins and keywords (bash and dash): never a program of a package.
SHELL_WORDS = frozenset("""
    . : [ alias bg bind break builtin caller case cd command compgen complete continue declare dirs disown do done
    echo elif else enable esac eval exec exit export false fc fg fi for function getopts hash if in jobs kill let
    local mapfile popd printf pushd pwd read readarray readonly return select set shift shopt source test then
    time trap true type typeset ulimit umask unalias unset until wait while
""".split())


def apt_wanted() -> dict[str, Path]:
    """package -> the list that names it, as apt_wanted in host_tools/vsa reads them (# starts a comment)."""
    wanted: dict[str, Path] = {}
    for path in APT_LISTS:
        for line in path.read_text().splitlines():
            for pkg in line.split("#", 1)[0].split():
                wanted.setdefault(pkg, path)
    return wanted


def provider(pkg: str, available) -> str | None:
    """The package of the lists or MINBASE that brings `pkg`, or None."""
    if pkg in available:
        return pkg
    via = PULLED_IN.get(pkg)
    return via if via in available else None


# ---------------------------------------------------------------------------------------------------- (a)

def test_every_program_s_package_is_in_the_apt_lists_or_the_fresh_root():
    available = set(apt_wanted()) | MINBASE
    missing = [f"{prog}: package {pkg}" + (f" (through {PULLED_IN[pkg]})" if pkg in PULLED_IN else "")
               for prog, pkg in sorted(PROGRAMS.items()) if provider(pkg, available) is None]
    assert not missing, ("programs the tiers run whose package neither the set-up's apt lists "
                         f"({', '.join(str(p.relative_to(ROOT)) for p in APT_LISTS)}) nor the fresh minbase "
                         "root bring:\n  " + "\n  ".join(missing))


def _dpkg_installed() -> tuple[dict[str, set[str]], dict[str, set[str]]]:
    """(package -> the names its Pre-Depends and Depends allow, any alternative; virtual -> providers)
    of the packages installed here."""
    fmt = "${db:Status-Abbrev}\t${Package}\t${Provides}\t${Pre-Depends}, ${Depends}\n"
    out = subprocess.run(["dpkg-query", "-W", "-f", fmt], capture_output=True, text=True, timeout=120).stdout

    def names(field: str) -> set[str]:
        return {re.split(r"[\s(:]", alt.strip(), maxsplit=1)[0]
                for part in field.split(",") for alt in part.split("|") if alt.strip()}

    depends: dict[str, set[str]] = {}
    provides: dict[str, set[str]] = {}
    for line in out.splitlines():
        status, name, prov, deps = (line.split("\t") + ["", "", "", ""])[:4]
        if status.startswith("ii"):
            depends.setdefault(name, set()).update(names(deps))
            for virtual in names(prov):
                provides.setdefault(virtual, set()).add(name)
    return depends, provides


@pytest.mark.skipif(shutil.which("dpkg-query") is None, reason="dpkg-query not found (not Debian)")
def test_pulled_in_packages_come_with_the_listed_package():
    """Where both are installed here, the listed package depends (transitively) on the one it brings."""
    depends, provides = _dpkg_installed()
    wrong, checked = [], 0
    for pkg, via in sorted(PULLED_IN.items()):
        if pkg not in depends or via not in depends:
            continue
        checked += 1
        seen, todo = {via}, [via]
        while todo and pkg not in seen:
            for dep in depends.get(todo.pop(), ()):
                for name in {dep} | provides.get(dep, set()):
                    if name not in seen:
                        seen.add(name)
                        todo.append(name)
        if pkg not in seen:
            wrong.append(f"{pkg}: {via} does not depend on it (Depends/Pre-Depends, transitively)")
    assert not wrong, "PULLED_IN claims that dpkg's database refutes:\n  " + "\n  ".join(wrong)
    print(f"PULLED_IN: {checked} of {len(PULLED_IN)} checked against dpkg's database")


# ---------------------------------------------------------------------------------------------------- (b)
# The scan. Simple on purpose: each pattern catches one way the sources start a program by name.

NAME = r"[A-Za-z][\w.+-]*"
_Q = r"""(['"])"""  # a quote; the pattern's NAME group is followed by the same quote (\1 or \2 ...)

PY_PATTERNS = (
    # subprocess.run(["NAME", ...]), os.execvp("NAME", ...), and the project's argv wrappers
    re.compile(r"(?:\bsubprocess\.\w+|\bos\.(?:exec|spawn)\w*|(?<![.\w])(?:_run|host_side|unshare_command|"
               rf"run_private|private_can_argv))\(\s*[\[(]?\s*{_Q}({NAME})(?:\1|\s)"),
    # supervisor.start("candump", ["candump", ...])
    re.compile(rf"\bstart\(\s*[^,()\[\]]+,\s*\[\s*{_Q}({NAME})\1"),
    # shutil.which("NAME")
    re.compile(rf"\bshutil\.which\(\s*{_Q}({NAME})\1\s*[,)]"),
    # an argv list assigned or returned: cmd = ["NAME", "-option", ...] (also f"--option")
    re.compile(rf"(?:=|\breturn)\s*\[\s*{_Q}({NAME})\1\s*,\s*f?['\"]-"),
    # argv constants: LOOPBACK_SETUP = (("ip", ...), ...)
    re.compile(rf"\b[A-Z_]*(?:SETUP|CMDS|COMMANDS|ARGV)\s*=\s*\(\s*\(\s*{_Q}({NAME})\1"),
)


def _literal_after(text: str, start: int):
    """The Python literal (a parenthesised tuple) that starts at text[start], or None."""
    depth = 0
    for i in range(start, len(text)):
        depth += {"(": 1, ")": -1}.get(text[i], 0)
        if depth == 0:
            try:
                return ast.literal_eval(text[start:i + 1])
            except (ValueError, SyntaxError):
                return None
    return None


def _first_strings(value) -> list[str]:
    """("a", "b") -> [a, b]; (("a", "pkg"), ("b", "pkg")) -> [a, b]."""
    if isinstance(value, str):
        return [value]
    out = []
    for item in value if isinstance(value, (tuple, list)) else ():
        if isinstance(item, str):
            out.append(item)
        elif isinstance(item, (tuple, list)) and item and isinstance(item[0], str):
            out.append(item[0])
    return out


def scan_python(text: str) -> list[tuple[int, str]]:
    """(line, program) of the programs a Python source starts or looks up by name."""
    found = [(m.start(), m.group(2)) for p in PY_PATTERNS for m in p.finditer(text)]
    # `for cmd in (["ip", ...], ...)` whose loop body runs subprocess.<x>(cmd ...)
    for m in re.finditer(rf"\bfor (\w+) in \(\s*\[\s*{_Q}({NAME})\2", text):
        if re.search(rf"subprocess\.\w+\(\s*{m.group(1)}\b", text[m.end():m.end() + 400]):
            found.append((m.start(), m.group(3)))
    # shutil.which(VAR) of `for VAR[, x] in (...)` or `VAR in NAME` with `NAME = (...)`
    for var in set(re.findall(r"\bshutil\.which\(\s*(\w+)\s*\)", text)):
        for m in re.finditer(rf"\bfor {var}\b(?:\s*,\s*\w+)*\s+in\s+(?=\()", text):
            found += [(m.start(), s) for s in _first_strings(_literal_after(text, m.end()))]
        for seq in re.findall(rf"\bfor {var} in (\w+)", text):
            for m in re.finditer(rf"^\s*{seq}\s*=\s*(?=\()", text, re.M):
                found += [(m.start(), s) for s in _first_strings(_literal_after(text, m.end()))]
    # the file's own wrappers whose arguments are the argv (def run(*args): subprocess.run(args ...)):
    # run("NAME", ...)
    for m in re.finditer(r"^def (\w+)\(\*(\w+).*?(?=^\S|\Z)", text, re.M | re.S):
        wrapper, args = m.group(1), m.group(2)
        if re.search(rf"subprocess\.\w+\(\s*(?:{args}\b|\[[^\[\]]*\bfor\s+\w+\s+in\s+{args}\b)", m.group(0)):
            found += [(c.start(), c.group(2))
                      for c in re.finditer(rf"(?<![.\w]){wrapper}\(\s*{_Q}({NAME})\1", text)]
    return sorted({(text.count("\n", 0, pos) + 1, name) for pos, name in found
                   if re.fullmatch(NAME, name)})


_SH_SEP = re.compile(r"\$\(|`|&&|\|\||;;|[;|&(){}!]|\b(?:then|do|else|elif|if|while|until|time)\b")
_SH_WORD = re.compile(r"[a-z][a-z0-9_.+-]*")
_SH_PREFIX = {"exec", "nohup", "builtin", "env"}


def _blank_quotes(line: str) -> str:
    """The line with its "..." and '...' strings emptied and its comment dropped."""
    line = re.sub(r'"(?:[^"\\]|\\.)*"', '""', line)
    line = re.sub(r"'[^']*'", "''", line)
    return re.sub(r"(^|\s)#.*", "", line)


def _substitutions(line: str) -> list[str]:
    """The commands of the line's $(...) substitutions (nested ones too; not $((...)) arithmetic)."""
    subs = []
    for m in re.finditer(r"\$\((?!\()", line):
        depth = 1
        for j in range(m.end(), len(line)):
            depth += {"(": 1, ")": -1}.get(line[j], 0)
            if depth == 0:
                subs.append(line[m.end():j])
                break
    return subs


def _sh_logical_lines(text: str) -> list[tuple[int, str]]:
    """(line, code) of a shell script: quoted strings emptied, comments and heredoc bodies dropped,
    continuations joined. A '...' string over several lines is dropped unless it is an `sh -c` script
    (then its lines are code). Command substitutions inside "..." are kept as code of their own."""
    out: list[tuple[int, str]] = []
    buf, start, heredoc, quote = "", 0, None, None
    for i, raw in enumerate(text.splitlines(), 1):
        if heredoc:
            if raw.strip() == heredoc:
                heredoc = None
            continue
        line = raw
        if quote:  # inside a '...' string that began on an earlier line
            if line.count("'") % 2 == 0:
                if quote == "script":
                    out.append((i, line))
                continue
            head, line = line.split("'", 1)
            if quote == "script":
                out.append((i, head))
            quote = None
        m = re.search(r"<<-?\s*['\"]?(\w+)['\"]?", line)
        if m:
            heredoc = m.group(1)
        line = re.sub(r"\\.", "", line)
        out += [(i, _blank_quotes(sub)) for sub in _substitutions(line)]  # $(...), also inside "..."
        line = _blank_quotes(line)
        if line.count("'") % 2 == 1:  # a '...' string opens here and ends on a later line
            line = line[:line.index("'")]
            quote = "script" if re.search(r"\b(?:sh|bash)\s+-c\s*$", line) else "text"
        if not buf:
            start = i
        if line.endswith("\\"):
            buf += line[:-1] + " "
            continue
        out.append((start, buf + line))
        buf = ""
    return out


def scan_shell(text: str) -> list[tuple[int, str]]:
    """(line, word) of the words a shell script runs as commands (functions and builtins included)."""
    out: list[tuple[int, str]] = []
    case_depth, in_array = 0, False
    for n, line in _sh_logical_lines(text):
        if in_array:  # the rest of a NAME=( ... ) array over several lines
            in_array = ")" not in line
            continue
        line = re.sub(r"\$\{[^{}]*\}", "", line)  # ${...}
        line = re.sub(r"\$\(\([^()]*\)\)", "", line)  # $((...))
        line = re.sub(r"\b\w+\+?=\([^()]*\)", "", line)  # NAME=(...)
        m = re.search(r"\b\w+\+?=\([^)]*$", line)
        if m:
            in_array, line = True, line[:m.start()]
        opened = len(re.findall(r"(?:^|[;&|(\s])case\s", " " + line))
        if case_depth or opened:  # case patterns "PAT)" and "PAT | PAT)" are no commands
            line = re.sub(r"(^|;;|\bin\b)\s*\(?[^\s();|]+(?:\s*\|\s*[^\s();|]+)*\)", r"\1;", line)
        case_depth += opened - len(re.findall(r"\besac\b", line))
        line = line.replace("[[", ";").replace("]]", ";")
        for seg in _SH_SEP.split(line):
            words = seg.split()
            while words and re.match(r"\w+=", words[0]):  # VAR=value before the command
                words = words[1:]
            if words and words[0] in _SH_PREFIX:  # exec CMD, env -i VAR=value CMD
                words = words[1:]
                while words and (words[0].startswith("-") or re.match(r"\w+=", words[0])):
                    words = words[1:]
            if words[:2] == ["command", "-v"]:
                words = words[2:]
            if words and _SH_WORD.fullmatch(words[0]):
                out.append((n, words[0]))
        m = re.search(r"\brequire_tools\s+(.*)", line)
        if m:
            out += [(n, w) for w in m.group(1).split() if _SH_WORD.fullmatch(w)]
    # for t in A B; do command -v "$t" ...
    for m in re.finditer(r"\bfor (\w+) in ([\w .+-]+); do\s+command -v \"?\$\{?\1\b", text):
        out += [(text.count("\n", 0, m.start()) + 1, w) for w in m.group(2).split()]
    return out


def _shell_functions(texts) -> set[str]:
    return {f for t in texts for f in re.findall(r"^\s*(?:function\s+)?([A-Za-z_][\w-]*)\s*\(\)", t, re.M)}


CMAKE_PATTERNS = (
    re.compile(rf"\bfind_program\(\s*\w+\s+(?:NAMES\s+)?({NAME})"),
    re.compile(rf"\bCOMMAND\s+({NAME})(?=[\s)])"),
    re.compile(rf"\bset\(\s*(?:CMAKE_\w*(?:COMPILER|OBJCOPY|SIZE|EMULATOR|LAUNCHER)|_readelf)\s+\"?({NAME})"),
    re.compile(rf'"CMAKE_\w*(?:COMPILER|LAUNCHER)"\s*:\s*"({NAME})"'),  # CMakePresets.json
)


def scan_cmake(text: str) -> list[tuple[int, str]]:
    text = re.sub(r"(^|\s)#.*", r"\1", text)
    return sorted({(text.count("\n", 0, m.start()) + 1, m.group(1)) for p in CMAKE_PATTERNS
                   for m in p.finditer(text)})


SKIP_DIRS = {".venv", "build", "__pycache__", ".git", "vsa_host.egg-info", "corpus"}
# Not scanned: packaging/debian/* runs on the board (dpkg's maintainer scripts; test_package.py runs them
# with stand-ins for adduser, getent, systemctl, deb-systemd-helper); host_tools/vm/guest-init.sh is the
# VM's busybox init (checked on its own below); this file's snippets are the scan's own test cases.
NOT_SCANNED = {ROOT / "packaging/debian/postinst", ROOT / "packaging/debian/prerm", ROOT / "packaging/debian/postrm",
               ROOT / "host_tools/vm/guest-init.sh", Path(__file__).resolve()}
GUEST_INIT = ROOT / "host_tools/vm/guest-init.sh"


def _files(*tops: str):
    for top in tops:
        base = ROOT / top
        paths = [base] if base.is_file() else sorted(base.rglob("*"))
        for p in paths:
            if p.is_file() and not SKIP_DIRS & set(p.relative_to(ROOT).parts) and p not in NOT_SCANNED:
                yield p


def _is_shell(p: Path) -> bool:
    if p.suffix == ".sh":
        return True
    if p.suffix:
        return False
    try:
        first = p.open("rb").readline(200)
    except OSError:
        return False
    return bool(re.match(rb"#!\s*(?:/usr)?/bin/(?:env\s+)?(?:ba|da)?sh\b", first))


def scanned_programs() -> dict[str, list[str]]:
    """program -> where it is run (file:line), over the project's sources."""
    found: dict[str, list[str]] = {}
    files = list(_files("host_tools", "tests", "packaging", "cmake", ".ci", "firmware", "hal", "sim_plant",
                        "CMakeLists.txt", "CMakePresets.json"))
    shells = [p for p in files if _is_shell(p)]
    functions = _shell_functions(p.read_text() for p in shells)
    for p in files:
        if p.suffix == ".py":
            hits = scan_python(p.read_text())
        elif p in shells:
            hits = [(n, w) for n, w in scan_shell(p.read_text()) if w not in SHELL_WORDS and w not in functions]
        elif p.name == "CMakeLists.txt" or p.suffix == ".cmake" or p.name == "CMakePresets.json":
            hits = scan_cmake(p.read_text())
        else:
            continue
        for n, name in hits:
            found.setdefault(name, []).append(f"{p.relative_to(ROOT)}:{n}")
    return found


def test_the_scan_finds_no_program_missing_from_programs():
    found = scanned_programs()
    unknown = {name: where for name, where in found.items() if name not in PROGRAMS and name not in ALLOWED}
    assert not unknown, (
        "programs run by the sources but not in PROGRAMS of host_tools/tests/test_setup_packages.py:\n  "
        + "\n  ".join(f"{name}: run in {', '.join(where[:3])}" for name, where in sorted(unknown.items()))
        + "\nadd each to PROGRAMS with its Debian package (dpkg -S $(which PROG)) and that package to "
          "host_tools/setup/apt-packages.txt (or to ALLOWED if the project or the venv provides it)")
    # Proof the scan sees what it must: programs each of its three languages starts.
    for name, place in (("candump", "host_tools/vsa_host/plants.py"), ("strace", "tests/packaging/unit_runtime.py"),
                        ("java", "host_tools/vsa_host/spy.py"), ("qemu-system-x86_64", "host_tools/vm/vcan-run"),
                        ("cpack", "host_tools/vsa"), ("qemu-system-arm", "tests/mcu/CMakeLists.txt"),
                        ("ssh-keygen", "host_tools/vsa_host/test_board.py"), ("cansend", "host_tools/vm/selftest")):
        assert any(w.startswith(place + ":") for w in found.get(name, [])), f"the scan missed {name} in {place}"


def test_every_entry_of_programs_is_run_by_a_source_or_a_tool():
    found = scanned_programs()
    stale = sorted(p for p in PROGRAMS if p not in found and p not in RUN_BY_TOOLS)
    assert not stale, f"in PROGRAMS, but nothing the scan sees runs them (or say who does in RUN_BY_TOOLS): {stale}"
    assert not set(RUN_BY_TOOLS) - set(PROGRAMS), set(RUN_BY_TOOLS) - set(PROGRAMS)


@pytest.mark.parametrize("snippet, kind, program", [
    ('done = subprocess.run(["newprog", "--x"], capture_output=True)', "py", "newprog"),
    ("p = subprocess.Popen(['newprog'])", "py", "newprog"),
    ('if shutil.which("newprog") is None:', "py", "newprog"),
    ('cmd = ["newprog", "-q", str(path)]', "py", "newprog"),
    ('for tool in ("ssh", "newprog"):\n    if shutil.which(tool) is None:', "py", "newprog"),
    ('set -e\nout="$(cd "$d" && newprog --all)"\n', "sh", "newprog"),
    ('case "$1" in\n  a) newprog -v ;;\nesac\n', "sh", "newprog"),
    ('x=1\nif newprog >/dev/null; then :; fi\n', "sh", "newprog"),
    ("find_program(VSA_NEW newprog REQUIRED)", "cmake", "newprog"),
    ("add_test(NAME t COMMAND newprog ${ARGS})", "cmake", "newprog"),
])
def test_the_scan_catches_a_new_program(snippet, kind, program):
    scan = {"py": scan_python, "sh": scan_shell, "cmake": scan_cmake}[kind]
    assert program in {name for _, name in scan(snippet)}, snippet


def test_the_scan_ignores_arguments_comments_and_text():
    shell = ("# newprog in a comment\necho \"newprog is text\"\ncat <<'EOF'\nnewprog in a heredoc\nEOF\n"
             "case $x in\n  newprog) echo ;;\nesac\nARR=(newprog b)\n")
    assert "newprog" not in {name for _, name in scan_shell(shell)}
    python = 'write_rows(out, ["newprog", "b"])\nap.add_argument("mode", choices=["newprog", "x"])\n'
    assert "newprog" not in {name for _, name in scan_python(python)}


@pytest.mark.skipif(shutil.which("busybox", path="/usr/bin:/bin") is None, reason="no busybox here")
def test_the_vm_init_runs_busybox_applets_and_listed_host_programs():
    """guest-init.sh runs in the VM's busybox initramfs (vcan-run copies the host's busybox-static there):
    its commands must be applets; what it runs in the host's root (hostrun ...) must be in PROGRAMS."""
    text = GUEST_INIT.read_text()
    applets = set(subprocess.run([shutil.which("busybox", path="/usr/bin:/bin"), "--list"], capture_output=True,
                                 text=True, timeout=30).stdout.split())
    functions = _shell_functions([text])
    words = {w for _, w in scan_shell(text) if w not in SHELL_WORDS and w not in functions}
    assert words and not words - applets, f"not busybox applets: {sorted(words - applets)}"
    host = set(re.findall(r"\bhostrun\s+(?:\w+=\S+\s+)*([a-z][\w.+-]*)", text))
    unknown = host - PROGRAMS.keys()
    assert host and not unknown, f"guest-init.sh runs host programs not in PROGRAMS: {sorted(unknown)}"


# ---------------------------------------------------------------------------------------------------- (a) again
# Sources whose programs only the board's tiers run (host_tools/vsa reads host_tools/cross/apt-packages.txt
# only with VSA_BOARD=aarch64: the cross and deploy tiers); all else runs with VSA_SKIP_CROSS=1 too.
BOARD_ONLY_SOURCES = ("host_tools/cross/", "host_tools/vsa_host/test_board.py",
                      "host_tools/vsa_host/board_vm.py", "host_tools/tests/test_board_vm.py",
                      "host_tools/vsa_host/board_systemctl.py",  # runs on the board, with the board's programs
                      "tests/deploy/", "tests/integration/cross_lockstep.sh",
                      "cmake/toolchains/aarch64-linux-gnu.cmake")


def test_programs_outside_the_board_tiers_do_not_need_the_cross_list():
    wanted = apt_wanted()
    without_board = {pkg for pkg, path in wanted.items() if path != APT_LISTS[2]} | MINBASE
    wrong = []
    for name, where in sorted(scanned_programs().items()):
        elsewhere = [w for w in where if not w.startswith(BOARD_ONLY_SOURCES)]
        if elsewhere and name in PROGRAMS and provider(PROGRAMS[name], without_board) is None:
            wrong.append(f"{name} (package {PROGRAMS[name]}): run in {', '.join(elsewhere[:3])}")
    assert not wrong, ("programs that run without the board (VSA_SKIP_CROSS=1, vsa setup) but whose package only "
                       "host_tools/cross/apt-packages.txt brings: add it to host_tools/setup/apt-packages.txt\n  "
                       + "\n  ".join(wrong))


# ---------------------------------------------------------------------------------------------------- (c)
# Only the system's directories: a fresh root has no /usr/local, no pyenv, no venv on PATH.
SYSTEM_PATH = "/usr/sbin:/usr/bin:/sbin:/bin"


def _usrmerge_twin(path: str) -> str:
    """/usr/bin/x <-> /bin/x (and sbin, lib): dpkg's database knows a file under one of them only."""
    for a, b in (("/usr/bin/", "/bin/"), ("/usr/sbin/", "/sbin/"), ("/usr/lib/", "/lib/")):
        if path.startswith(a):
            return b + path[len(a):]
        if path.startswith(b):
            return a + path[len(b):]
    return path


def _candidates(path: str) -> list[str]:
    """The path, each symlink on the way to its file (alternatives too), the file; and their usrmerge twins."""
    seen = [path]
    p = path
    for _ in range(10):
        if not os.path.islink(p):
            break
        p = os.path.normpath(os.path.join(os.path.dirname(p), os.readlink(p)))
        seen.append(p)
    seen.append(os.path.realpath(path))
    return sorted({q for s in seen for q in (s, _usrmerge_twin(s))})


def _dpkg_owners(paths: list[str]) -> dict[str, set[str]]:
    done = subprocess.run(["dpkg", "-S", *paths], capture_output=True, text=True, timeout=300,
                          env=dict(os.environ, LC_ALL="C"))
    owners: dict[str, set[str]] = {}
    for line in done.stdout.splitlines():
        if line.startswith("diversion by "):
            continue
        pkgs, sep, path = line.rpartition(": ")
        if sep:
            owners.setdefault(path, set()).update(p.strip().split(":")[0] for p in pkgs.split(","))
    return owners


@pytest.mark.skipif(shutil.which("dpkg") is None, reason="dpkg not found (not Debian)")
def test_dpkg_names_the_package_of_each_installed_program():
    located = {prog: shutil.which(prog, path=SYSTEM_PATH) for prog in PROGRAMS}
    installed = {prog: _candidates(path) for prog, path in located.items() if path}
    owners = _dpkg_owners(sorted({c for cands in installed.values() for c in cands}))
    wrong = []
    for prog, cands in sorted(installed.items()):
        names = set().union(*(owners.get(c, set()) for c in cands))
        if PROGRAMS[prog] not in names:
            wrong.append(f"{prog} ({located[prog]}): dpkg -S names {sorted(names) or 'no package'}, "
                         f"PROGRAMS says {PROGRAMS[prog]}")
    assert not wrong, "PROGRAMS names the wrong package:\n  " + "\n  ".join(wrong)
    absent = sorted(set(PROGRAMS) - set(installed))
    print(f"dpkg -S: {len(installed)} programs checked; not installed here: {', '.join(absent) or 'none'}")
