# SPDX-License-Identifier: Apache-2.0
"""A session's LCM link to the firmware: actuator commands with strictly increasing sequence
numbers, the last one repeated as a heartbeat (so that the firmware's command watchdog does not
take over), and the telemetry, events and (with the LCM plant) the plant's true state collected.
Waiting is on LCM's file descriptor (no sleeps). Commands are built, numbered and their answers
read by vsa_host.actuator (command_message, SequenceCounter, apply_answer): the one path of every
host tool's commands."""
from __future__ import annotations

import time

from . import lcm_util, telemetry
from .actuator import ONE_SHOT_MODES, CommandResult, SequenceCounter, apply_answer, command_message, encode_command  # noqa: F401

PUMP_BATCH = 1000


class LcmLink:
    """Commands out, telemetry/events/state in, over one lcm.LCM.

    clock (a vsa_host.timebase clock) gives the firmware time heartbeats are paced in;
    pump_batch bounds the messages handled per pump after the first (None: all that are queued);
    key signs every command (vsa_host.signing; None: unsigned). actuator: the config's name; the
    channels given (and messages() asked for) are the base names, the link prefixes them."""

    def __init__(self, lc, channels: list[str], clock, heartbeat_s: float, pump_batch: int | None = PUMP_BATCH,
                 key: bytes | None = None, actuator: str = ""):
        self.lc = lc
        self.actuator = actuator
        self.key = key  # the command key: every command is signed with it (None: unsigned)
        self.clock = clock
        self.heartbeat_s = heartbeat_s
        self.pump_batch = pump_batch
        self.recorder = lcm_util.Recorder(lc, [lcm_util.channel(c, actuator) for c in channels])
        self.commands: list[CommandResult] = []   # every command sent, heartbeats included
        self.heartbeats = 0
        self.results: dict[int, CommandResult] = {}
        self.telemetry_count = 0
        self.last_telemetry_wall = time.monotonic()
        self._sequence = SequenceCounter()
        self._last: tuple[int, dict] | None = None  # mode value and fields to repeat
        self._last_sent_s = 0.0
        self._events_seen = 0
        self._closed = False

    # ------------------------------------------------------------------ messages
    def messages(self, channel: str) -> list:
        """The messages of the base channel `channel` (e.g. lcm_util.TELEMETRY) of this actuator."""
        return self.recorder.messages.get(lcm_util.channel(channel, self.actuator), [])

    @property
    def telemetry_messages(self) -> list:
        return self.messages(lcm_util.TELEMETRY)

    @property
    def latest(self):
        """The latest telemetry_t (None before the first)."""
        msgs = self.telemetry_messages
        return msgs[-1] if msgs else None

    @property
    def now_s(self) -> float:
        return self.clock.now_s(self.telemetry_messages)

    # ------------------------------------------------------------------ commands
    def send(self, mode_value: int, fields: dict, heartbeat: bool = False) -> CommandResult:
        """Publishes one actuator_command_t with the next sequence number; not a heartbeat, it is
        also what later heartbeats repeat."""
        seq = self._sequence.next()
        msg = command_message(seq, mode_value, key=self.key, **fields)
        self.lc.publish(lcm_util.channel(lcm_util.COMMAND, self.actuator), encode_command(msg))
        result = CommandResult(seq, telemetry.mode_name(mode_value), fields, heartbeat=heartbeat)
        self.commands.append(result)
        self._last_sent_s = self.now_s
        if heartbeat:
            self.heartbeats += 1
        elif result.mode in ONE_SHOT_MODES:
            self._last = None  # a homing or a zero is not repeated: nothing is, until the next command
        else:
            self._last = (mode_value, dict(fields))
        return result

    # ------------------------------------------------------------------ handling
    def pump(self, timeout_s: float) -> None:
        """Waits up to timeout_s for a message, handles what is queued, then the bookkeeping once."""
        # Everything already queued in one go: a lockstep run sends a few thousand messages a
        # second, and a backlog here would make this side act on old news.
        if self.lc.handle_timeout(max(1, int(timeout_s * 1000))) > 0:
            self._handle_queued()
        self.after_messages()

    def drain(self, timeout_s: float) -> None:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline and self.lc.handle_timeout(10) > 0:
            pass
        self.after_messages()

    def _handle_queued(self) -> None:
        if self.pump_batch is None:
            while self.lc.handle_timeout(0) > 0:
                pass
            return
        for _ in range(self.pump_batch):
            if self.lc.handle_timeout(0) <= 0:
                break

    def after_messages(self) -> None:
        """Notes new telemetry, matches command answers on VSA_EVENTS, sends a heartbeat when due."""
        if self.pump_batch is None:
            self._handle_queued()
        tel = self.telemetry_messages
        if len(tel) != self.telemetry_count:
            self.telemetry_count = len(tel)
            self.last_telemetry_wall = time.monotonic()
        events = self.messages(lcm_util.EVENTS)
        kind_command = lcm_util.types().event_t.KIND_COMMAND
        kind_link = lcm_util.types().event_t.KIND_LINK_REFUSAL
        for i in range(self._events_seen, len(events)):
            ev = events[i]
            if ev.kind not in (kind_link, kind_command):
                continue
            pending = next((c for c in reversed(self.commands) if c.sequence == ev.command_sequence), None)
            # The command receiver's refusal (a key problem) is also an answer, unless one came.
            if pending is not None and (ev.kind == kind_command or pending.sequence not in self.results):
                self.results[pending.sequence] = apply_answer(pending, ev)
        self._events_seen = len(events)
        if self.heartbeat_s > 0 and self._last is not None and self.now_s - self._last_sent_s >= self.heartbeat_s:
            self.send(*self._last, heartbeat=True)

    def close(self) -> None:
        """Unsubscribes (the messages stay). Safe to call twice."""
        if not self._closed:
            self.recorder.close()
            self._closed = True

    @property
    def closed(self) -> bool:
        return self._closed
