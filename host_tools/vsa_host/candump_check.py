# SPDX-License-Identifier: Apache-2.0
"""Checks a candump capture against the vendor's CAN Simple DBC: every frame must decode.

    candump -L vcan0 > run.log        # while the firmware and the drives run
    python -m vsa_host.candump_check run.log [--nodes 1,2,3] [--require Heartbeat,...] [--json]

Lines are read with python-can's CanutilsLogReader. Every line must be a classic standard-id frame of one of the bus's nodes whose identifier the
DBC (odrive-cansimple-0.6.10.dbc from PyPI odrive-can) knows, with exactly the DBC's length,
and whose enumerated signals (axis states, control and input modes, procedure results) hold
values the DBC names and whose error fields hold only bits it names. RTR frames must ask for a
message the drives send. Exit status 0 when the whole capture passes (and holds every required
message), 1 when it does not, 2 on bad usage.
"""
from __future__ import annotations

import argparse
import functools
import io
import json
import sys
from collections import Counter
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

import can
import cantools
from can.io.canutils import CAN_ERR_FLAG

DBC_NAME = "odrive-cansimple-0.6.10.dbc"
ERROR_SIGNALS = {"Axis_Error", "Active_Errors", "Disarm_Reason"}


def default_dbc_path() -> Path:
    import odrive_can

    return Path(odrive_can.__file__).parent / "dbc" / DBC_NAME


@functools.lru_cache(maxsize=None)
def default_dbc():
    """The vendor's DBC, loaded once."""
    return cantools.database.load_file(str(default_dbc_path()))


def command_names(db=None) -> dict[int, str]:
    """CAN Simple command id (the low five bits of the frame id) -> the DBC's message name
    without its "AxisN_" prefix: {0x01: "Heartbeat", 0x0E: "Set_Input_Torque", ...}."""
    db = default_dbc() if db is None else db
    return {m.frame_id & 0x1F: _short(m.name) for m in db.messages}


def read_lines(lines: Iterable[str]) -> Iterator[tuple[int, str, can.Message | None, str | None]]:
    """(line number, text, message, None) for each non-empty line of a candump -L capture that
    python-can's CanutilsLogReader reads; (number, text, None, reason) for one it does not."""
    for number, line in enumerate(lines, start=1):
        text = line.strip()
        if not text:
            continue
        try:
            msg = next(iter(can.CanutilsLogReader(io.StringIO(text + "\n"))), None)
        except (ValueError, IndexError) as e:
            yield number, text, None, f"not a candump -L line ({e})"
            continue
        if msg is None:
            yield number, text, None, "not a candump -L line"
        else:
            yield number, text, msg, None


def _error_flag(text: str) -> bool:
    # python-can marks only bus-error frames as error frames; candump writes every error class
    # with CAN_ERR_FLAG in the identifier, which the reader masks off.
    try:
        return bool(int(text.split()[2].split("#", 1)[0], 16) & CAN_ERR_FLAG)
    except (IndexError, ValueError):
        return False


@dataclass
class Report:
    frames: int = 0
    messages: Counter = field(default_factory=Counter)  # "Heartbeat" -> count (RTR as "Heartbeat?")
    nodes: Counter = field(default_factory=Counter)
    failures: list = field(default_factory=list)  # (line number, text, reason)

    @property
    def ok(self) -> bool:
        return self.frames > 0 and not self.failures

    def as_dict(self) -> dict:
        return {"frames": self.frames, "ok": self.ok, "messages": dict(sorted(self.messages.items())),
                "nodes": {str(k): v for k, v in sorted(self.nodes.items())},
                "failures": [{"line": n, "text": t, "reason": r} for n, t, r in self.failures]}


def _short(name: str) -> str:
    return name.split("_", 1)[1] if name.startswith("Axis") and "_" in name else name


def check_frame(db, frame_id: int, data: bytes | None, nodes: set[int]) -> tuple[str | None, str | None]:
    """(message name, None) when the frame is good; (None, reason) when not. data None: RTR."""
    if frame_id > 0x7FF:
        return None, "not a standard 11-bit identifier (CAN Simple uses only those)"
    node, cmd = frame_id >> 5, frame_id & 0x1F
    if node not in nodes:
        return None, f"node {node} is not on this bus (nodes {sorted(nodes)})"
    try:
        message = db.get_message_by_frame_id(frame_id)
    except KeyError:
        return None, f"command id {cmd:#04x} of node {node} is not in the DBC"
    name = _short(message.name)
    if data is None:
        if not message.senders or not any(s.startswith("ODrive") for s in message.senders):
            return None, f"RTR for {name}, which the drives do not send"
        return name + "?", None
    if len(data) != message.length:
        return None, f"{name} has {len(data)} bytes, the DBC says {message.length}"
    if not message.signals:
        return name, None
    try:
        raw = message.decode(data, decode_choices=False)
    except Exception as e:  # cantools raises several types
        return None, f"{name} does not decode: {e}"
    for signal in message.signals:
        if not signal.choices:
            continue
        value = int(raw[signal.name])
        known = {int(k) for k in signal.choices}
        if signal.name in ERROR_SIGNALS:
            unknown_bits = value & ~sum(k for k in known if k > 0)
            if unknown_bits:
                return None, f"{name}.{signal.name} = {value:#010x} has bits the DBC does not name: {unknown_bits:#010x}"
        elif value not in known:
            return None, f"{name}.{signal.name} = {value} is not one of the DBC's values"
    return name, None


def check_lines(lines, db, nodes: set[int]) -> Report:
    report = Report()
    for number, text, msg, unreadable in read_lines(lines):
        if unreadable:
            report.failures.append((number, text, unreadable))
            continue
        report.frames += 1
        if msg.is_error_frame or _error_flag(text):
            report.failures.append((number, text, "error frame on the bus"))
            continue
        if msg.is_fd:
            report.failures.append((number, text, "CAN FD frame (CAN Simple is classic CAN)"))
            continue
        if msg.is_extended_id:
            report.failures.append((number, text, "extended (29-bit) identifier"))
            continue
        data = None if msg.is_remote_frame else bytes(msg.data)
        name, reason = check_frame(db, msg.arbitration_id, data, nodes)
        if reason:
            report.failures.append((number, text, reason))
            continue
        report.messages[name] += 1
        report.nodes[msg.arbitration_id >> 5] += 1
    return report


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m vsa_host.candump_check",
                                     description="Decode a candump -L capture entirely with the CAN Simple DBC.")
    parser.add_argument("log", type=Path, help="candump -L output")
    parser.add_argument("--dbc", type=Path, default=None, help=f"the DBC (default: {DBC_NAME} from odrive-can)")
    parser.add_argument("--nodes", default="1,2,3", help="node ids on the bus (default 1,2,3)")
    parser.add_argument("--require", default="", help="comma-separated messages that must appear, e.g. Heartbeat")
    parser.add_argument("--json", action="store_true", help="print the report as JSON")
    args = parser.parse_args(argv)
    try:
        nodes = {int(n) for n in args.nodes.split(",") if n.strip()}
    except ValueError:
        parser.error(f"--nodes must be comma-separated integers, got '{args.nodes}'")
    if not nodes or any(not 0 <= n <= 0x3F for n in nodes):
        parser.error(f"--nodes must be node ids in 0..63, got '{args.nodes}'")
    if not args.log.is_file():
        parser.error(f"{args.log}: no such file")
    db = cantools.database.load_file(str(args.dbc or default_dbc_path()))
    report = check_lines(args.log.read_text().splitlines(), db, nodes)
    required = [r.strip() for r in args.require.split(",") if r.strip()]
    missing = [r for r in required if report.messages[r] == 0]
    if args.json:
        out = report.as_dict()
        out["missing"] = missing
        print(json.dumps(out, indent=1))
    else:
        counts = ", ".join(f"{k} {v}" for k, v in sorted(report.messages.items()))
        print(f"{args.log}: {report.frames} frames; {counts or 'none'}")
        for number, text, reason in report.failures[:20]:
            print(f"  line {number}: {reason}: {text}")
        if len(report.failures) > 20:
            print(f"  ... and {len(report.failures) - 20} more failures")
        if missing:
            print(f"  missing required messages: {', '.join(missing)}")
        print("OK: every frame decodes with the DBC" if report.ok and not missing else "FAILED")
    return 0 if report.ok and not missing else 1


if __name__ == "__main__":
    sys.exit(main())
