# SPDX-License-Identifier: Apache-2.0
"""Step metrics of a recorded response, with one definition used by the demo, the experiments and
the tests (positions and stiffnesses alike).

Settle time: the step goes from `start` to `target`; its band is tol·|target − start|. The settle
time is the first sample time after which |x − target| stays within the band to the end of the
record (the sample after the last one outside it; the first sample if none is outside). None when
the record ends outside the band (it never settled). Times are the record's own (pass times from
the command to get a time from the command).

Overshoot: the largest excursion beyond the target, in the direction of the step, as a fraction
of |target − start| (0 when it never passes the target).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def settle_time(t_s, x, start: float, target: float, tol: float) -> float | None:
    """The first time after which |x − target| <= tol·|target − start| holds to the end; None if
    the record is empty or ends outside the band. A zero step (target == start) has a zero band."""
    t_s, x = np.asarray(t_s, dtype=float), np.asarray(x, dtype=float)
    if len(t_s) != len(x):
        raise ValueError(f"settle_time: {len(t_s)} times but {len(x)} values")
    if not len(t_s):
        return None
    outside = np.abs(x - target) > tol * abs(target - start)
    if outside[-1]:
        return None
    idx = np.nonzero(outside)[0]
    return float(t_s[idx[-1] + 1]) if len(idx) else float(t_s[0])


def overshoot(x, start: float, target: float) -> float:
    """The largest excursion beyond target, away from start, as a fraction of |target − start|."""
    x = np.asarray(x, dtype=float)
    step = target - start
    if not len(x) or step == 0.0:
        return 0.0
    return float(max(0.0, np.max((x - target) * np.sign(step)))) / abs(step)


@dataclass
class StepResult:
    settle_s: float | None  # settle_time(): None when it never settled
    overshoot: float        # overshoot(): a fraction of the step
    final_error: float      # the last sample minus the target (NaN for an empty record)


def step_response(t_s, x, start: float, target: float, tol: float = 0.02) -> StepResult:
    """Settle time (tol of the step) and overshoot of x over t_s."""
    x = np.asarray(x, dtype=float)
    return StepResult(settle_time(t_s, x, start, target, tol), overshoot(x, start, target),
                      float(x[-1] - target) if len(x) else float("nan"))
