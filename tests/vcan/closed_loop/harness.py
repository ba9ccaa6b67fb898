# SPDX-License-Identifier: Apache-2.0
"""The vcan closed-loop tier's test harness: bus constants, fault injection through the drives'
test-control channel (vsa_can_drives --control-stdin), a killed firmware, and a heartbeat
listener. Every wait is bounded (WAIT_S unless told)."""
from __future__ import annotations

import signal
import socket
import struct
import time

from vsa_host import lcm_util
from vsa_host.plants import parse_drive_stats
from vsa_host.session import Session, SessionError

IFACE = "vcan0"
WAIT_S = 60.0  # bound on any wall-clock wait: the VM is slow and freezes now and then
HEARTBEAT = 0x01
# ODrive axis states and error bits (hal/socketcan/include/vsa/can/odrive_protocol.h).
AXIS_IDLE, AXIS_CLOSED_LOOP = 1, 8
ERROR_WATCHDOG_TIMER_EXPIRED = 0x1000000


def telemetry_t():
    return lcm_util.types().telemetry_t


def drives_control(session: Session, line: str, timeout_s: float = 30.0) -> str:
    """Sends one control line to the drives (silence/resume/error/fault/repair TARGET ...) and waits
    for its "ok"."""
    drives = session.plant.drives
    drives.proc.stdin.write((line + "\n").encode())
    drives.proc.stdin.flush()
    return drives.expect("ok", timeout_s)


def drives_stats(session: Session, timeout_s: float = 30.0) -> dict:
    """The drives' "stats" answer, parsed (plants.parse_drive_stats)."""
    drives = session.plant.drives
    drives.proc.stdin.write(b"stats\n")
    drives.proc.stdin.flush()
    return parse_drive_stats(drives.expect("stats", timeout_s))


def kill_firmware(session: Session, timeout_s: float = WAIT_S) -> int | None:
    """SIGKILL to the firmware (by its PID): no Stop frames, no goodbye. Returns its status; the
    session no longer watches or stops it."""
    child = session.supervisor.find("vsa_firmware")
    if child is None or not child.alive():
        raise SessionError("the firmware is not running")
    child.proc.send_signal(signal.SIGKILL)
    child.proc.wait(timeout=timeout_s)
    session.supervisor.forget(child)
    session.exit_codes["vsa_firmware"] = child.proc.returncode
    return child.proc.returncode


class HeartbeatListener:
    """A CAN_RAW socket on the interface receiving the nodes' heartbeats (node << 5 | 0x01)."""

    def __init__(self, iface: str = IFACE):
        self.sock = socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW)
        # One filter: command id 0x01 of any node (the low five bits of the standard id).
        self.sock.setsockopt(socket.SOL_CAN_RAW, socket.CAN_RAW_FILTER,
                             struct.pack("=II", HEARTBEAT, 0x1F | socket.CAN_EFF_FLAG | socket.CAN_RTR_FLAG))
        self.sock.bind((iface,))

    def wait(self, done, timeout_s: float, what: str) -> dict[int, tuple[int, int]]:
        """Reads heartbeats until done({node: (axis_error, axis_state)}) holds; TimeoutError naming what."""
        latest: dict[int, tuple[int, int]] = {}
        deadline = time.monotonic() + timeout_s
        while not done(latest):
            left = deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError(f"no heartbeats showing {what} within {timeout_s:g} s (latest: {latest})")
            self.sock.settimeout(left)
            try:
                frame = self.sock.recv(16)
            except socket.timeout:
                continue
            can_id, length = struct.unpack_from("=IB", frame)
            if length >= 5:
                error, state = struct.unpack_from("<IB", frame, 8)
                latest[can_id >> 5] = (error, state)
        return latest

    def close(self) -> None:
        self.sock.close()
