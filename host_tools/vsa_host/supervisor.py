# SPDX-License-Identifier: Apache-2.0
"""The programs a session runs: each in its own process group, its output in a log file, stopped
by its PID (SIGINT, then SIGTERM, then SIGKILL), never by name. A child of a session that is
killed outright dies with it (PR_SET_PDEATHSIG)."""
from __future__ import annotations

import ctypes
import os
import signal
import subprocess
from collections.abc import Callable
from pathlib import Path


class SessionError(RuntimeError):
    """A process died, did not start, or the run stalled; the message says which and shows its log."""


def child_setup(niceness: int) -> Callable[[], None]:
    """The preexec_fn of a child: die with this process, and run at `niceness`."""
    def setup() -> None:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGTERM, 0, 0, 0)
        if niceness:
            os.nice(niceness)
    return setup


class Child:
    """One program: its own process group, stdout and stderr into log_path (stdin closed)."""

    def __init__(self, name: str, argv: list[str], log_path: Path, niceness: int = 0):
        self.name = name
        self.argv = argv
        self.log_path = log_path
        self._log = open(log_path, "wb")
        self.proc = subprocess.Popen(argv, stdin=subprocess.DEVNULL, stdout=self._log, stderr=subprocess.STDOUT,
                                     start_new_session=True, preexec_fn=child_setup(niceness))
        self.pid = self.proc.pid

    def alive(self) -> bool:
        return self.proc.poll() is None

    def tail(self, lines: int = 12) -> str:
        self._log.flush()
        try:
            text = self.log_path.read_text(errors="replace").rstrip().splitlines()
        except OSError:
            return ""
        return "\n".join("    " + line for line in text[-lines:])

    def describe_exit(self) -> str:
        code = self.proc.returncode
        how = f"exited with status {code}" if code is not None and code >= 0 else f"was killed by signal {-code}"
        return f"{self.name} (pid {self.pid}) {how}; its log {self.log_path}:\n{self.tail()}"

    def stop(self, timeout_s: float = 5.0) -> int | None:
        """SIGINT, then SIGTERM, then SIGKILL, each to this PID only, until it exits."""
        for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
            if self.proc.poll() is not None:
                break
            try:
                self.proc.send_signal(sig)
            except ProcessLookupError:
                break
            try:
                self.proc.wait(timeout=timeout_s)
            except subprocess.TimeoutExpired:
                continue
        self._log.close()
        return self.proc.returncode


class Supervisor:
    """The children of one session, stopped in `stop_order` (others after, in start order)."""

    def __init__(self, stop_order: tuple[str, ...] = ()):
        self.children: list[Child] = []
        self.stop_order = stop_order

    def add(self, child: Child) -> Child:
        self.children.append(child)
        return child

    def start(self, name: str, argv: list[str], log_path: Path, niceness: int = 0) -> Child:
        return self.add(Child(name, argv, log_path, niceness))

    def find(self, name: str) -> Child | None:
        return next((c for c in self.children if c.name == name), None)

    def forget(self, child: Child) -> None:
        """No longer watched or stopped (a child the caller ended itself)."""
        self.children.remove(child)

    def pids(self) -> dict[str, int]:
        return {c.name: c.pid for c in self.children}

    def check(self) -> None:
        """SessionError naming the first child that exited, with the tail of its log."""
        for child in self.children:
            if not child.alive():
                raise SessionError(child.describe_exit())

    def wait_any(self, timeout_s: float) -> None:
        """Blocks up to timeout_s per child for one to exit, then check()s."""
        for child in self.children:
            try:
                child.proc.wait(timeout=timeout_s)
            except subprocess.TimeoutExpired:
                continue
        self.check()

    def stop(self) -> dict[str, int | None]:
        """Stops every child (by PID, in stop_order); their exit statuses by name."""
        order = {name: i for i, name in enumerate(self.stop_order)}
        codes = {}
        for child in sorted(self.children, key=lambda c: order.get(c.name, len(order))):
            codes[child.name] = child.stop()
        self.children = [c for c in self.children if c.alive()]
        return codes
