# SPDX-License-Identifier: Apache-2.0
"""vsa_host.metrics: settle time and overshoot on hand-worked arrays (each expectation is
arithmetic on the row, never the code's own output)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from vsa_host import metrics

T = [0.0, 0.1, 0.2, 0.3, 0.4]

# (what, t, x, start, target, tol, expected settle time)
SETTLE_CASES = [
    # step 0 -> 1, band 0.1: outside at 0.0 (|0 - 1| = 1), 0.1 (0.5), 0.3 (0.15); inside from 0.4.
    ("rise, back out, in again", T, [0.0, 0.5, 0.95, 1.15, 1.02], 0.0, 1.0, 0.1, 0.4),
    # the same with band 0.2: 1.15 is inside (0.15 <= 0.2), 0.95 inside, so in from 0.2.
    ("a wider band", T, [0.0, 0.5, 0.95, 1.15, 1.02], 0.0, 1.0, 0.2, 0.2),
    # a step down 0.5 -> 0.0, band 2 % of 0.5 = 0.01: 0.012 at 0.2 is outside, 0.009 inside.
    ("a step down to zero", T, [0.5, 0.2, 0.012, 0.009, -0.005], 0.5, 0.0, 0.02, 0.3),
    # stiffness 30 -> 250 N·m/rad, band 5 % of 220 = 11: 240 is inside (10 <= 11), 238 outside (12).
    ("stiffness up, band of the step", T, [30.0, 200.0, 238.0, 240.0, 251.0], 30.0, 250.0, 0.05, 0.3),
    # 250 -> 30, band 11: 41.5 outside (11.5), 40.0 inside (10); the band is the step's, not 5 % of 30.
    ("stiffness down, band of the step", T, [250.0, 90.0, 41.5, 40.0, 31.0], 250.0, 30.0, 0.05, 0.3),
    # inside from the first sample: the first sample's time.
    ("never outside", T, [1.0, 1.01, 0.99, 1.0, 1.0], 0.0, 1.0, 0.02, 0.0),
    # times not from zero: the record's own times come back.
    ("times of the record", [2.0, 2.5, 3.0], [0.0, 0.99, 1.0], 0.0, 1.0, 0.02, 2.5),
    # ends outside: never settled.
    ("ends outside", T, [0.0, 0.5, 0.99, 1.0, 0.9], 0.0, 1.0, 0.02, None),
    ("empty record", [], [], 0.0, 1.0, 0.02, None),
]


@pytest.mark.parametrize("what,t,x,start,target,tol,expected", SETTLE_CASES, ids=[c[0] for c in SETTLE_CASES])
def test_settle_time(what, t, x, start, target, tol, expected):
    got = metrics.settle_time(np.array(t), np.array(x), start, target, tol)
    if expected is None:
        assert got is None, what
    else:
        assert got == pytest.approx(expected), what


# (what, x, start, target, expected overshoot as a fraction of the step)
OVERSHOOT_CASES = [
    ("6 % over on the way up", [0.0, 0.4, 0.53, 0.5], 0.0, 0.5, 0.03 / 0.5),
    ("never past the target", [0.0, 0.3, 0.49, 0.5], 0.0, 0.5, 0.0),
    ("below the target on a step down", [0.5, 0.1, -0.02, 0.0], 0.5, 0.0, 0.02 / 0.5),
    ("above the start does not count", [0.0, -0.1, 0.5], 0.0, 0.5, 0.0),
    ("a zero step", [1.0, 1.2], 1.0, 1.0, 0.0),
]


@pytest.mark.parametrize("what,x,start,target,expected", OVERSHOOT_CASES, ids=[c[0] for c in OVERSHOOT_CASES])
def test_overshoot(what, x, start, target, expected):
    assert metrics.overshoot(np.array(x), start, target) == pytest.approx(expected), what


def test_step_response_gathers_the_three():
    r = metrics.step_response(T, [0.0, 0.4, 0.53, 0.505, 0.502], 0.0, 0.5, tol=0.02)
    # band 0.01: 0.53 is outside (0.03), 0.505 inside: settled at 0.3; overshoot 0.03 / 0.5; final +0.002.
    assert r.settle_s == pytest.approx(0.3)
    assert r.overshoot == pytest.approx(0.06)
    assert r.final_error == pytest.approx(0.002)
    assert math.isnan(metrics.step_response([], [], 0.0, 0.5).final_error)


def test_settle_time_refuses_arrays_of_different_lengths():
    with pytest.raises(ValueError, match="3 times but 2 values"):
        metrics.settle_time([0.0, 0.1, 0.2], [0.0, 1.0], 0.0, 1.0, 0.02)
