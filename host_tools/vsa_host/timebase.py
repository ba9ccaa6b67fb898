# SPDX-License-Identifier: Apache-2.0
"""A session's time axis, from its telemetry: where t_s, now_s and a command's time come from.

FirmwareClock: the firmware's clock in each telemetry_t (utime): simulated time in lockstep (the
plant advances one control period per motor command), the board's monotonic clock in real time.
CycleClock: control cycles times the control period: the plant's time when it is stepped once
per cycle whatever clock the firmware's loop runs on (the CAN drives in lockstep).
Both put t_s = 0 at the first telemetry sample. state_on_firmware_time puts the plant's true
state on the telemetry's axis.
"""
from __future__ import annotations

import numpy as np

from . import telemetry


class FirmwareClock:
    """Times from telemetry_t.utime (and an event's utime for a command)."""

    def now_s(self, msgs: list) -> float:
        return msgs[-1].utime * 1e-6 if msgs else 0.0

    def elapsed_s(self, msgs: list) -> float:
        return (msgs[-1].utime - msgs[0].utime) * 1e-6 if msgs else 0.0

    def time_of(self, result, msgs: list) -> float:
        return (result.utime_us - msgs[0].utime) * 1e-6 if msgs else 0.0

    def columns(self, msgs: list) -> telemetry.Columns:
        return telemetry.columns(msgs)


class CycleClock:
    """Times from telemetry_t.cycle x period_s (and an event's cycle for a command)."""

    def __init__(self, period_s: float):
        self.period_s = period_s

    def now_s(self, msgs: list) -> float:
        return msgs[-1].cycle * self.period_s if msgs else 0.0

    def elapsed_s(self, msgs: list) -> float:
        return (msgs[-1].cycle - msgs[0].cycle) * self.period_s if msgs else 0.0

    def time_of(self, result, msgs: list) -> float:
        return (result.cycle - msgs[0].cycle) * self.period_s if msgs else 0.0

    def columns(self, msgs: list) -> telemetry.Columns:
        cols = telemetry.columns(msgs)
        if len(cols.get("t_s", ())):
            cols["t_s"] = (cols["cycle"] - cols["cycle"][0]) * self.period_s
        return cols


def state_on_firmware_time(state: telemetry.Columns, tel: telemetry.Columns) -> telemetry.Columns:
    """Plant-state columns with t_s on the telemetry's axis: mapped through the control cycle
    (in lockstep the two clocks agree; in real time they start at different moments)."""
    if not len(state.get("t_s", ())) or not len(tel.get("t_s", ())):
        return state
    out = dict(state)
    out["t_s"] = _interp_extrapolate(state["cycle"], tel["cycle"], tel["t_s"])
    return out


def _interp_extrapolate(x, xp, fp):
    if len(xp) < 2:
        return np.full(len(x), fp[0])
    slope = (fp[-1] - fp[0]) / (xp[-1] - xp[0]) if xp[-1] != xp[0] else 0.0
    y = np.interp(x, xp, fp)
    y = np.where(x < xp[0], fp[0] + (x - xp[0]) * slope, y)
    return np.where(x > xp[-1], fp[-1] + (x - xp[-1]) * slope, y)
