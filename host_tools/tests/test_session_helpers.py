# SPDX-License-Identifier: Apache-2.0
"""Helpers of the host tools' multi-process tests (no tests here): running a tool, a demo that
keeps running, PNG checks. Every LCM run makes its own private network namespace."""
from __future__ import annotations

import os
import re
import shutil
import signal
import struct
import subprocess
import sys
import threading
from pathlib import Path

import pytest

PY = sys.executable


def require_private_netns() -> None:
    """Multicast LCM may only run in a private network namespace: root, or user namespaces."""
    if os.geteuid() == 0:
        return
    if shutil.which("unshare") and subprocess.run(["unshare", "-rn", "true"], capture_output=True).returncode == 0:
        pytest.skip("not root: the tools run in the current namespace (--no-netns), which these tests must not use")
    pytest.skip("needs root for a private network namespace (multicast LCM must not leave this host)")


def run_tool(module: str, *args: str, timeout: float = 240.0, env: dict | None = None) -> subprocess.CompletedProcess:
    """python -m vsa_host.<module> args..., text output captured."""
    return subprocess.run([PY, "-m", f"vsa_host.{module}", *args], capture_output=True, text=True, timeout=timeout,
                          env=env)


def png_size(path: Path) -> tuple[int, int]:
    with open(path, "rb") as f:
        head = f.read(24)
    assert head[:8] == b"\x89PNG\r\n\x1a\n", f"{path} is not a PNG"
    return struct.unpack(">II", head[16:24])


def assert_pngs(folder: Path, names: list[str], curves: bool = True) -> dict[str, dict[str, dict]]:
    """Each PNG exists at a plot's size; with curves, its .curves.csv (vsa_host.plot.write_curves)
    lists curves with points. Returns {png name: {curve label: its row}} for checks of what was
    plotted (empty without curves: then check the data file the plot was drawn from)."""
    from vsa_host import plot

    out = {}
    for name in names:
        path = folder / name
        assert path.exists(), f"{name} not written (have: {sorted(p.name for p in folder.glob('*.png'))})"
        w, h = png_size(path)
        assert w >= 600 and h >= 300, f"{name} is {w}x{h}"
        if curves:
            rows = plot.read_curves(path)
            assert any(r["points"] > 0 for r in rows), f"{name}: no curve has points: {rows}"
            out[name] = {r["curve"]: r for r in rows}
    return out


class KeepRunningDemo:
    """`vsa demo --short --keep-running` in the background; .netns_pid once plant and firmware
    are up after the script. Stops it with SIGTERM (by PID) on exit."""

    READY = re.compile(r"private network namespace of pid (\d+)")

    def __init__(self, out: Path, timeout_s: float = 180.0, args: tuple[str, ...] = ()):
        self.out = out
        self.args = tuple(args)  # more of vsa demo's options (--key FILE)
        self.timeout_s = timeout_s
        self.stderr: list[str] = []
        self.netns_pid: int | None = None

    def __enter__(self) -> "KeepRunningDemo":
        self.proc = subprocess.Popen([PY, "-m", "vsa_host.demo", "--short", "--keep-running", "--no-plots",
                                      "--out", str(self.out), *self.args], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                     text=True)
        ready = threading.Event()

        def read() -> None:
            for line in self.proc.stderr:
                self.stderr.append(line)
                m = self.READY.search(line)
                if m:
                    self.netns_pid = int(m.group(1))
                    ready.set()
            ready.set()

        threading.Thread(target=read, daemon=True).start()
        if not ready.wait(self.timeout_s) or self.netns_pid is None:
            self.__exit__()
            raise AssertionError("the demo did not keep running:\n" + "".join(self.stderr))
        return self

    def __exit__(self, *exc) -> None:
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
