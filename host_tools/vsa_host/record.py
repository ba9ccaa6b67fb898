# SPDX-License-Identifier: Apache-2.0
"""Record the LCM bus to a log file (lcm-logger underneath).

    python -m vsa_host.record [--out FILE] [--duration S] [--channels REGEX | --actuator NAME]
                                                                          (host_tools/vsa record)

Runs the lcm wheel's real lcm-logger binary (the venv's bin/lcm-logger is a Python wrapper that
would not pass a signal on), in its own process group, until Ctrl-C or --duration seconds of wall
time; then stops it by its PID with SIGINT and prints what the log holds per channel. Joins the
running session's network namespace like vsa ctl (--netns PID, --no-netns). --actuator NAME
records exactly that actuator's channels (NAME/VSA_..., lcm_util.actuator_channels_regex).
"""
from __future__ import annotations

import argparse
import os
import shutil
import signal
import subprocess
import sys
import time
from datetime import datetime
from pathlib import Path

from .paths import ROOT

DEFAULT_DIR = ROOT / "out" / "logs"


class RecordError(RuntimeError):
    """lcm-logger is missing or did not run; the message says why."""


def logger_binary() -> Path:
    """The real lcm-logger of the venv's lcm wheel."""
    import lcm

    path = Path(lcm.__file__).parent.parent / "bin" / "lcm-logger"
    if not path.exists():
        raise RecordError(f"{path} not found: the lcm wheel (host_tools/requirements.txt) ships it")
    return path


LOGGER_RECV_BUF = 4 * 1024 * 1024  # bytes; the kernel caps it at net.core.rmem_max
LOGGER_RT_PRIORITY = 5             # SCHED_FIFO as root: a lockstep run outpaces a logger that waits for a CPU


def _with_recv_buf(url: str, size: int) -> str:
    if not url.startswith("udpm://"):
        return url
    base, _, query = url.partition("?")
    params = [p for p in query.split("&") if p and not p.startswith("recv_buf_size=")]
    return base + "?" + "&".join(params + [f"recv_buf_size={size}"])


def logger_argv(path: Path, lcm_url: str, channels: str = ".*") -> list[str]:
    """lcm-logger's argv: a larger receive buffer, and (as root) a real-time priority so that it
    keeps up with a lockstep run on a busy machine; it only blocks on its socket."""
    argv = [str(logger_binary()), "--force", "--quiet", f"--lcm-url={_with_recv_buf(lcm_url, LOGGER_RECV_BUF)}",
            f"--channel={channels}", str(path)]
    chrt = shutil.which("chrt")
    if os.geteuid() == 0 and chrt is not None:
        argv = [chrt, "--fifo", str(LOGGER_RT_PRIORITY), *argv]
    return argv


class LcmLogger:
    """lcm-logger writing `path` until stop()."""

    def __init__(self, path: Path, lcm_url: str, channels: str = ".*"):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.proc = subprocess.Popen(logger_argv(self.path, lcm_url, channels), stdin=subprocess.DEVNULL,
                                     stderr=subprocess.PIPE, start_new_session=True)

    def alive(self) -> bool:
        return self.proc.poll() is None

    def stop(self, timeout_s: float = 5.0) -> int:
        """SIGINT to the logger's PID (it flushes and closes the file), SIGKILL if it hangs."""
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
            try:
                self.proc.wait(timeout=timeout_s)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        return self.proc.returncode


def default_path() -> Path:
    return DEFAULT_DIR / datetime.now().strftime("vsa-%Y%m%d-%H%M%S.lcmlog")


def main(argv: list[str] | None = None) -> int:
    from . import attach, log2csv

    argv = list(sys.argv[1:] if argv is None else argv)
    ap = argparse.ArgumentParser(prog="vsa record", description="Record the LCM bus to a log (lcm-logger).")
    ap.add_argument("--out", type=Path, help="the log file (default: out/logs/vsa-DATE-TIME.lcmlog)")
    ap.add_argument("--duration", type=float, help="stop after this many seconds of wall time (default: Ctrl-C)")
    ap.add_argument("--channels", default=None, help="channel regex (default: all)")
    attach.add_arguments(ap, actuator=True)
    args = ap.parse_args(argv)
    if args.actuator and args.channels is not None:
        ap.error("--channels and --actuator exclude each other (--actuator NAME records NAME's channels)")
    if args.actuator:
        from . import lcm_util

        args.channels = lcm_util.actuator_channels_regex(args.actuator)
    elif args.channels is None:
        args.channels = ".*"
    if args.duration is not None and not args.duration > 0:
        ap.error(f"--duration {args.duration}: must be > 0 seconds")
    try:
        url, _ = attach.reach("vsa_host.record", argv, args, "vsa record")
        path = args.out or default_path()
        logger = LcmLogger(path, url, args.channels)
    except (attach.AttachError, RecordError) as e:
        print(f"vsa record: error: {e}", file=sys.stderr)
        return 2
    print(f"vsa record: logging {args.channels} on {url} to {path} (pid {logger.proc.pid}); "
          + (f"{args.duration:g} s" if args.duration else "Ctrl-C stops"), file=sys.stderr)
    try:
        deadline = time.monotonic() + args.duration if args.duration else None
        while logger.alive() and (deadline is None or time.monotonic() < deadline):
            try:
                logger.proc.wait(timeout=0.2 if deadline is None else max(0.01, min(0.2, deadline - time.monotonic())))
            except subprocess.TimeoutExpired:
                pass
    except KeyboardInterrupt:
        pass
    if not logger.alive():
        err = logger.proc.stderr.read().decode(errors="replace").strip()
        print(f"vsa record: error: lcm-logger exited with status {logger.proc.returncode}: {err}", file=sys.stderr)
        return 1
    logger.stop()
    counts = log2csv.count_messages(path)
    total = sum(counts.values())
    print(f"vsa record: {path}: {total} messages" + "".join(f"\n  {c}: {n}" for c, n in sorted(counts.items())))
    return 0


if __name__ == "__main__":
    sys.exit(main())


def merge_into(log_path: Path, extra: Path, channels: tuple[str, ...] | None = None) -> int:
    """Adds the events of the LCM log `extra` (those on `channels`, or all) to `log_path`
    (rewritten in timestamp order; the added ones first on a tie); returns how many were added.
    A scripted session's commands never cross the bus (the firmware reads them, --replay): merged
    into its recording (which has the firmware's own events), they make it replayable like any other."""
    import lcm

    def read(path: Path) -> list:
        log = lcm.EventLog(str(path), "r")
        try:
            return [(e.timestamp, e.channel, bytes(e.data)) for e in log]
        finally:
            log.close()

    added = [e for e in read(extra) if channels is None or e[1] in channels]
    events = sorted([(t, 0, c, d) for t, c, d in added] + [(t, 1, c, d) for t, c, d in read(log_path)],
                    key=lambda e: (e[0], e[1]))
    tmp = Path(str(log_path) + ".merging")
    out = lcm.EventLog(str(tmp), "w", overwrite=True)
    try:
        for t, _, channel, data in events:
            out.write_event(t, channel, data)
    finally:
        out.close()
    tmp.replace(log_path)
    return len(added)
