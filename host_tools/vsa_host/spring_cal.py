# SPDX-License-Identifier: Apache-2.0
"""vsa calibrate spring: identifies the actuator's spring on the actuator itself, without an
external torque sensor (docs/calibration-spring.md).

With the link held against a fixed stop, at a few roller positions across the travel, the link
torque is commanded in torque mode in steps up to a safe fraction of the stress-limited
deflection and back; at rest at each step the deflection (the encoders), the roller position (the
screw) and the torque motor 1's drive holds against the spring are recorded. At rest nothing but
the spring loads motor 1, so its torque is the spring's. Each step is approached from below and
from above and the two are averaged (a Coulomb friction of motor 1's gearbox cancels). The fit is

    T_true(delta, x_r) = c T_nominal(delta, x_r + o)

(least squares over c and o in the relative residual; T_nominal the project's elastica,
evaluated by vsa_table_gen --eval), then vsa_table_gen writes the identified table (origin 2)
with that correction, atomically, only after every check passed:

- the link stayed against the stop (it moved no more than --max-link-motion-rad under torque);
- enough valid points (--min-points), each at rest within --settle-timeout-s;
- the readings at rest are quiet (the deflection's scatter within --max-noise-rad);
- motor 1's drive delivers what it is commanded (its reported torque, which telemetry carries in
  the torque residual, within 0.05 N·m + 2 % of the command at every rest);
- the fit converged (its offset inside the searched range, with a minimum) and its RMS relative
  residual is within --max-residual;
- c and o are plausible (--factor-range, --max-offset-m).

Any refusal names what was wrong and writes nothing.
"""
from __future__ import annotations

import contextlib
import json
import math
import os
import statistics
import subprocess
import tempfile
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

from . import lcm_util, telemetry
from .paths import TABLE_GEN, binary


class SpringCalError(RuntimeError):
    """The identification refused: the message says what was wrong and what is allowed."""


@dataclass
class SpringCalParams:
    """How the identification runs (units in the names)."""

    x_r_points: int = 7                 # roller positions across the travel
    x_r_margin_m: float = 0.001         # kept from each end of the travel
    fractions: tuple = (0.2, 0.3, 0.4, 0.5)  # deflection steps, of the nominal delta_max(x_r)
    overshoot: float = 1.15             # the top step is approached from above from this times it
    contact_fraction: float = 0.1       # the torque that keeps the link on the stop between positions
    direction: int = 1                  # +1: the stop holds the link from moving toward +q_l
    both_directions: bool = False       # a fixture that holds both ways: each sign in turn
    rest_window_s: float = 0.1          # firmware time at rest that is averaged
    rest_speed_rad_per_s: float = 0.005  # motor 1 and the link slower than this (from their positions): at rest
    settle_timeout_s: float = 3.0       # firmware time to come to rest at each step
    max_link_motion_rad: float = 0.02   # the link's travel under torque, from where it met the stop
    max_approach_rad: float = 0.1       # the link's travel to meet the stop under the first contact torque
    approach_rad: float | None = None   # first: position mode to this equilibrium (past the stop), softest
    approach_timeout_s: float = 10.0    # firmware time for the approach
    max_noise_rad: float = 3.5e-4       # rms scatter of the deflection at rest (motor 1 dithering between two
                                        # counts of its 0.38 mrad: at most 0.19 mrad)
    max_residual: float = 0.02          # RMS relative residual of the fit
    max_report_error_Nm: float = 0.05   # motor 1's reported torque against its command at rest: within
    max_report_error: float = 0.02      #   this + this fraction of it
    min_points: int = 12                # averaged points the fit needs
    factor_range: tuple = (0.6, 1.6)    # plausible c
    max_offset_m: float = 0.0015        # plausible |o| (the search covers +-2 mm)

    def check(self) -> None:
        """ValueError naming the bad parameter and what is allowed."""
        if not 3 <= self.x_r_points <= 40:
            raise ValueError(f"x_r_points {self.x_r_points}: allowed 3 to 40 (c and o need several positions)")
        if not self.fractions or not all(0.02 <= f <= 0.8 for f in self.fractions):
            raise ValueError(f"fractions {self.fractions}: each in [0.02, 0.8] of delta_max")
        if self.direction not in (1, -1):
            raise ValueError(f"direction {self.direction}: allowed 1 or -1")
        if not 1.0 <= self.overshoot <= 1.5 or max(self.fractions) * self.overshoot > 0.85:
            raise ValueError(f"overshoot {self.overshoot}: in [1, 1.5], the top step times it at most 0.85 delta_max")
        for name in ("rest_window_s", "rest_speed_rad_per_s", "settle_timeout_s", "max_link_motion_rad",
                     "max_report_error_Nm", "max_report_error",
                     "max_approach_rad", "approach_timeout_s",
                     "max_noise_rad", "max_residual", "max_offset_m", "x_r_margin_m"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"{name} {v}: must be a finite number > 0")
        if self.max_offset_m > 0.002:
            raise ValueError(f"max_offset_m {self.max_offset_m}: at most 0.002 m (the table file's bound)")
        lo, hi = self.factor_range
        if not 0.5 <= lo < hi <= 2.0:
            raise ValueError(f"factor_range {self.factor_range}: within [0.5, 2], low < high")
        if self.min_points < 3:
            raise ValueError(f"min_points {self.min_points}: at least 3")


@dataclass
class Point:
    """One averaged static point: approached from below and from above."""

    delta_rad: float
    x_r_m: float
    tau_Nm: float            # the spring's torque T (on motor 1): the torque motor 1's drive holds (as
                             # commanded; checked against its report), negated
    tau_commanded_Nm: float  # the link torque commanded
    q_l_rad: float
    noise_rad: float         # rms scatter of the deflection at rest (the larger of the two approaches)
    spread_Nm: float         # |T from below - T from above| (friction shows here)
    tau_reported_Nm: float = 0.0  # T from the drive's reported torque (telemetry's torque residual + T)


@dataclass
class Fit:
    stiffness_factor: float
    roller_offset_m: float
    rms: float               # RMS relative residual
    max_residual: float
    points: int
    converged: bool
    curvature: float = 0.0


@dataclass
class Result:
    points: list[Point] = field(default_factory=list)
    fit: Fit | None = None
    out: str = ""
    sha256: str = ""
    source: str = ""
    measure_s: float = 0.0   # firmware time the measurement took


# ---------------------------------------------------------------- the model (vsa_table_gen --eval)
def evaluate(config: Path, points: list[tuple[float, float]], factor: float = 1.0,
             offset_m: float = 0.0) -> list[dict]:
    """The elastica of the config's spring (times factor, at x_r + offset_m) at each (delta, x_r):
    dicts with tau_Nm, k_Nm_per_rad, delta_max_rad, valid. vsa_table_gen computes them."""
    cmd = [str(binary(TABLE_GEN)), "--config", str(config), "--eval", "-"]
    if factor != 1.0 or offset_m != 0.0:
        cmd += ["--stiffness-factor", repr(factor), "--roller-offset-m", repr(offset_m)]
    text = "".join(f"{d!r} {x!r}\n" for d, x in points)
    done = subprocess.run(cmd, input=text, capture_output=True, text=True)
    if done.returncode != 0:
        raise SpringCalError(done.stderr.strip().removeprefix("vsa_table_gen: error: "))
    rows = done.stdout.strip().splitlines()[1:]
    out = []
    for row in rows:
        d, x, tau, k, dmax, valid = row.split(",")
        out.append({"delta_rad": float(d), "x_r_m": float(x), "tau_Nm": float(tau), "k_Nm_per_rad": float(k),
                    "delta_max_rad": float(dmax), "valid": valid.strip() == "1"})
    return out


# ---------------------------------------------------------------- the fit
def _projected(measured: list[float], nominal: list[float]) -> tuple[float, float, float]:
    """(c, rms, max) of the relative residual (T - c Tn) / T, c by weighted least squares."""
    num = sum(tn / t for t, tn in zip(measured, nominal))
    den = sum((tn / t) ** 2 for t, tn in zip(measured, nominal))
    c = num / den if den > 0 else float("nan")
    r = [(t - c * tn) / t for t, tn in zip(measured, nominal)]
    return c, math.sqrt(sum(e * e for e in r) / len(r)), max(abs(e) for e in r)


def fit(config: Path, points: list[Point], search_m: float = 0.002) -> Fit:
    """Least squares over c and o of T = c T_nominal(delta, x_r + o), relative residuals: c in
    closed form for each o, o by a scan over +-search_m refined twice around its best. Converged:
    the best o inside the range (not at its end) with the residual rising on both sides."""
    if not points:
        return Fit(float("nan"), float("nan"), float("inf"), float("inf"), 0, False)
    measured = [p.tau_Nm for p in points]
    x_min = min(p.x_r_m for p in points)

    def scan(offsets: list[float]) -> list[tuple[float, float, float, float]]:
        pts = [(p.delta_rad, p.x_r_m + o) for o in offsets for p in points]
        ev = evaluate(config, pts)
        rows = []
        n = len(points)
        for i, o in enumerate(offsets):
            chunk = ev[i * n:(i + 1) * n]
            if not all(e["valid"] for e in chunk) or x_min + o <= 0:
                rows.append((o, float("nan"), float("inf"), float("inf")))
                continue
            c, rms, worst = _projected(measured, [e["tau_Nm"] for e in chunk])
            rows.append((o, c, rms, worst))
        return rows

    step = search_m / 20.0
    offsets = [-search_m + i * step for i in range(41)]
    rows = scan(offsets)
    best = min(range(len(rows)), key=lambda i: rows[i][2])
    at_edge = best in (0, len(rows) - 1)
    for _ in range(2):
        centre = rows[best][0]
        offsets = [centre - step + i * step / 10.0 for i in range(21)]
        step /= 10.0
        rows = scan(offsets)
        best = min(range(len(rows)), key=lambda i: rows[i][2])
    o, c, rms, worst = rows[best]
    curvature = 0.0
    if 0 < best < len(rows) - 1:
        a, b, d = rows[best - 1][2] ** 2, rows[best][2] ** 2, rows[best + 1][2] ** 2
        curvature = (a - 2 * b + d) / (step * step)
        if curvature > 0:  # the parabola's vertex, within the step
            shift = 0.5 * step * (a - d) / (a - 2 * b + d)
            if abs(shift) < step:
                o2 = o + shift
                ev = evaluate(config, [(p.delta_rad, p.x_r_m + o2) for p in points])
                if all(e["valid"] for e in ev):
                    c2, rms2, worst2 = _projected(measured, [e["tau_Nm"] for e in ev])
                    if rms2 <= rms:
                        o, c, rms, worst = o2, c2, rms2, worst2
    converged = (not at_edge) and curvature > 0 and math.isfinite(c) and math.isfinite(rms)
    return Fit(c, o, rms, worst, len(points), converged, curvature)


def check_fit(f: Fit, params: SpringCalParams) -> None:
    """SpringCalError when the fit is not to be trusted, naming why and the bound."""
    if f.points < params.min_points:
        raise SpringCalError(f"too few valid points: {f.points}, the fit needs at least {params.min_points} "
                             "(more roller positions or steps: --x-r-points, --fractions)")
    if not f.converged:
        raise SpringCalError(f"the fit did not converge: the roller offset's best {f.roller_offset_m * 1e3:+.3f} mm "
                             "lies at the end of the searched +-2 mm or has no minimum (a spring unlike the "
                             "model, or readings that are not static)")
    if f.rms > params.max_residual:
        raise SpringCalError(f"the fit's RMS residual is {100 * f.rms:.2f} % of the torque, more than the allowed "
                             f"{100 * params.max_residual:.2f} % (--max-residual): noisy readings, friction, or a "
                             "link not held still")
    lo, hi = params.factor_range
    if not lo <= f.stiffness_factor <= hi:
        raise SpringCalError(f"stiffness factor c = {f.stiffness_factor:.4f} is implausible: allowed {lo:g} to {hi:g} "
                             "(--factor-range): check the leaves and the config's spring section")
    if abs(f.roller_offset_m) > params.max_offset_m:
        raise SpringCalError(f"roller offset o = {f.roller_offset_m * 1e3:+.3f} mm is implausible: allowed within "
                             f"+-{params.max_offset_m * 1e3:g} mm (--max-offset-m): check the screw's homing")


# ---------------------------------------------------------------- the measurement
def _recorder(a) -> lcm_util.Recorder:
    """Every telemetry sample the actuator's LCM delivers (its own subscription beside the API's;
    handled as the API polls)."""
    return lcm_util.Recorder(a.lc, [a.channels[lcm_util.TELEMETRY]])


def _samples(rec: lcm_util.Recorder, a) -> lcm_util.Decoded:
    return rec.messages[a.channels[lcm_util.TELEMETRY]]


def _fault_check(t) -> None:
    if t.faults:
        names = telemetry.fault_names(t.faults)
        hint = ""
        if "stiffness_mismatch" in names:
            hint = ("; the firmware judged the running table against the spring it measures: identify with that "
                    "check off (control.stiffness_check_nominal_table: 0 in the config the firmware runs)")
        raise SpringCalError(f"a fault latched during the identification: {', '.join(names)} (vsa ctl clear clears "
                             f"it; nothing was written){hint}")


def settle(a, rec: lcm_util.Recorder, q_contact: float | None, params: SpringCalParams, what: str,
           bound_rad: float | None = None, timeout_s: float | None = None) -> list:
    """Waits (heartbeats going) until motor 1 and the link are at rest over rest_window_s of
    firmware time; returns that window's samples. SpringCalError when the link leaves the stop
    (q_contact given: by more than bound_rad, default max_link_motion_rad), when a fault latches
    or when rest does not come within timeout_s (default settle_timeout_s)."""
    bound_rad = params.max_link_motion_rad if bound_rad is None else bound_rad
    timeout_s = params.settle_timeout_s if timeout_s is None else timeout_s
    samples = _samples(rec, a)
    start_n = len(samples)
    t0 = None
    deadline_wall = time.monotonic() + 30.0 + 10.0 * timeout_s
    window_us = params.rest_window_s * 1e6
    while True:
        a.poll(0.02)
        fresh = samples.since(start_n)
        if not fresh:
            if time.monotonic() > deadline_wall:
                raise SpringCalError(f"{what}: no telemetry")
            continue
        last = fresh[-1]
        _fault_check(last)
        if t0 is None:
            t0 = fresh[0].utime
        if q_contact is not None:
            moved = max(abs(s.q_l_rad - q_contact) for s in fresh)
            if moved > bound_rad:
                option = "--max-link-motion-rad" if bound_rad == params.max_link_motion_rad else "--max-approach-rad"
                raise SpringCalError(
                    f"the link is not against a stop: it moved {moved:.4f} rad while {what} was applied, more than "
                    f"the allowed {bound_rad:g} rad ({option}); hold the link against a fixed stop "
                    "(docs/calibration-spring.md)")
        window = [s for s in fresh if s.utime >= last.utime - window_us]
        drift = _drift(window)
        if last.utime - t0 >= window_us and window[0].utime <= last.utime - 0.9 * window_us and len(window) >= 4 \
                and max(drift) < params.rest_speed_rad_per_s:
            return window
        if last.utime - t0 > timeout_s * 1e6 or time.monotonic() > deadline_wall:
            scatter = _scatter(window)
            if scatter > params.max_noise_rad:  # it never looked at rest because the readings are noisy
                raise SpringCalError(
                    f"the readings at rest are too noisy: the deflection scatters by {scatter * 1e3:.3f} mrad rms "
                    f"({what}), more than the allowed {params.max_noise_rad * 1e3:.3f} mrad (--max-noise-rad)")
            v1, vl = drift
            raise SpringCalError(f"{what}: motor 1 and the link did not come to rest within "
                                 f"{timeout_s:g} s (--settle-timeout-s): over the last "
                                 f"{params.rest_window_s:g} s motor 1 moved at {v1:.3f}, the link at {vl:.3f} rad/s, "
                                 f"at rest below {params.rest_speed_rad_per_s:g} (--rest-speed)")


def _drift(window: list) -> tuple[float, float]:
    """|speed| of motor 1 and of the link over WINDOW from their positions (the means of its two
    halves): noise in the readings averages out, where their velocity estimates would not."""
    n = len(window)
    if n < 4:
        return float("inf"), float("inf")
    first, second = window[:n // 2], window[n - n // 2:]
    dt = (statistics.fmean(s.utime for s in second) - statistics.fmean(s.utime for s in first)) / 1e6
    if dt <= 0:
        return float("inf"), float("inf")
    rate = [abs(statistics.fmean(getattr(s, f) for s in second) - statistics.fmean(getattr(s, f) for s in first)) / dt
            for f in ("q_m1_rad", "q_l_rad")]
    return rate[0], rate[1]


def _stats(window: list) -> dict:
    deltas = [s.delta_rad for s in window]
    return {
        "delta_rad": statistics.fmean(deltas),
        "x_r_m": statistics.fmean(s.x_r_m for s in window),
        # At rest only the spring loads motor 1: its drive holds -T.
        "tau_Nm": -statistics.fmean(s.motor1_torque_Nm for s in window),
        # The drive's own report, as the torque residual holds it (r = -tau_reported - T_table at rest;
        # the residual reads exactly 0 where the firmware does not judge it).
        "tau_reported_Nm": statistics.fmean(s.tau_spring_Nm + s.torque_residual_Nm for s in window),
        "reported": any(s.torque_residual_Nm != 0.0 for s in window),
        "q_l_rad": statistics.fmean(s.q_l_rad for s in window),
        "noise_rad": _scatter(window),
    }


def _scatter(window: list) -> float:
    """The deflection's rms scatter over WINDOW about its straight-line trend (what is left of a
    slow settling is not noise)."""
    n = len(window)
    if n < 3:
        return 0.0
    ts = [(s.utime - window[0].utime) / 1e6 for s in window]
    ds = [s.delta_rad for s in window]
    tm, dm = statistics.fmean(ts), statistics.fmean(ds)
    stt = sum((t - tm) ** 2 for t in ts)
    slope = sum((t - tm) * (d - dm) for t, d in zip(ts, ds)) / stt if stt > 0 else 0.0
    return math.sqrt(sum((d - dm - slope * (t - tm)) ** 2 for t, d in zip(ts, ds)) / n)


def check_ready(t) -> None:
    """SpringCalError unless the actuator can be identified: no fault, homed, zeroed."""
    _fault_check(t)
    if not t.homed:
        raise SpringCalError("the ball screw is not homed: x_r is not known (vsa ctl home, or vsa calibrate --home)")
    if t.calibrations < 1 and t.motor1_zero_rad == 0.0 and t.link_zero_rad == 0.0:
        raise SpringCalError("the encoders are not zeroed: the deflection is not known (vsa calibrate first, the "
                             "link free)")


def measure(a, config: Path, params: SpringCalParams, progress=None) -> tuple[list[Point], float]:
    """Runs the procedure on actuator A (vsa_host.Actuator): the averaged points and the firmware
    time it took [s]. Leaves the actuator in hold at the last contact torque's deflection (when
    anything ends it early, a refusal or not: idle, the spring unloaded)."""
    from .limits import load

    params.check()
    lim = load(config)
    rec = _recorder(a)
    try:
        with drives_off_on_failure(a):
            return _measure(a, rec, config, lim, params, progress)
    finally:
        rec.close()


@contextlib.contextmanager
def drives_off_on_failure(a):
    """Whatever ends the procedure early (a refusal, a command the firmware refused, a timeout, a
    fault, Ctrl-C) turns the drives off: the spring unloads, nothing stays pressed against the stop."""
    try:
        yield
    except BaseException:
        try:
            a.disable()
        except Exception:  # noqa: BLE001 - what ended the procedure is what matters
            pass
        raise


def _measure(a, rec: lcm_util.Recorder, config: Path, lim, params: SpringCalParams, progress) -> tuple[list[Point], float]:
    t = a.telemetry(fresh=True)
    check_ready(t)
    t_start = t.utime
    lo, hi = lim.x_r_min_m + params.x_r_margin_m, lim.x_r_max_m - params.x_r_margin_m
    xs = [lo + (hi - lo) * i / (params.x_r_points - 1) for i in range(params.x_r_points)]
    # The nominal spring at each position: its stiffness at delta = 0 (the command that puts the
    # rollers there) and delta_max; the torque of each step from the nominal too.
    at0 = evaluate(config, [(0.0, x) for x in xs])
    steps = list(params.fractions)
    ladder = steps + [steps[-1] * params.overshoot] + steps[::-1]
    ev = evaluate(config, [(f * e["delta_max_rad"], x) for x, e in zip(xs, at0) for f in ladder])
    contact = evaluate(config, [(params.contact_fraction * e["delta_max_rad"], x) for x, e in zip(xs, at0)])
    a.enable()
    if params.approach_rad is not None:  # to the stop in position mode, at the softest stiffness
        lim.check_equilibrium(params.approach_rad)
        a.position(params.approach_rad, lim.k_min_Nm_per_rad)
        settle(a, rec, None, params, f"the approach to {params.approach_rad:g} rad",
               timeout_s=params.approach_timeout_s)
    points: list[Point] = []
    signs = [params.direction, -params.direction] if params.both_directions else [params.direction]
    for sign in signs:
        q_contact = None
        for j, (x, e0) in enumerate(zip(xs, at0)):
            k = min(max(e0["k_Nm_per_rad"], lim.k_min_Nm_per_rad), lim.k_max_Nm_per_rad)
            tau_c = sign * contact[j]["tau_Nm"]
            a.torque(tau_c, k)
            if q_contact is None:  # meeting the stop: the link may travel up to max_approach_rad
                q_start = a.telemetry(fresh=True).q_l_rad
                window = settle(a, rec, q_start, params, f"the contact torque {tau_c:+.3f} N·m at x_r "
                                f"{x * 1e3:.1f} mm", bound_rad=params.max_approach_rad,
                                timeout_s=params.approach_timeout_s)
                q_contact = _stats(window)["q_l_rad"]
            else:
                settle(a, rec, q_contact, params, f"the contact torque {tau_c:+.3f} N·m at x_r {x * 1e3:.1f} mm")
            row = ev[j * len(ladder):(j + 1) * len(ladder)]
            seen: dict[int, list[dict]] = {}
            for i, (f, e) in enumerate(zip(ladder, row)):
                tau = sign * e["tau_Nm"]
                a.torque(tau, k)
                window = settle(a, rec, q_contact, params, f"{tau:+.3f} N·m at x_r {x * 1e3:.1f} mm")
                s = _stats(window)
                s["tau_commanded_Nm"] = tau
                # Noisy readings first: they make the drive's torque jitter too, so they are the cause to name.
                if s["noise_rad"] > params.max_noise_rad:
                    raise SpringCalError(
                        f"the readings at rest are too noisy: the deflection scatters by "
                        f"{s['noise_rad'] * 1e3:.3f} mrad rms at {tau:+.3f} N·m, x_r {x * 1e3:.1f} mm, more than "
                        f"the allowed {params.max_noise_rad * 1e3:.3f} mrad (--max-noise-rad)")
                off = abs(s["tau_reported_Nm"] - s["tau_Nm"])
                if s["reported"] and off > params.max_report_error_Nm + params.max_report_error * abs(s["tau_Nm"]):
                    raise SpringCalError(
                        f"motor 1's drive reports {-s['tau_reported_Nm']:+.3f} N·m where it was commanded "
                        f"{-s['tau_Nm']:+.3f} N·m ({tau:+.3f} N·m on the link, x_r {x * 1e3:.1f} mm), more apart "
                        f"than {params.max_report_error_Nm:g} N·m + {100 * params.max_report_error:g} %: it does not "
                        "deliver the torque it is told (a current limit, a drive fault, a stale report)")
                if i != len(steps):  # the overshoot is only a way back down
                    seen.setdefault(steps.index(f) if f in steps else -1, []).append(s)
                if progress:
                    progress(f"x_r {s['x_r_m'] * 1e3:6.2f} mm  delta {s['delta_rad'] * 1e3:+8.3f} mrad  "
                             f"T {s['tau_Nm']:+8.4f} N·m  (commanded {-tau:+.3f})")
            for level, pair in sorted(seen.items()):
                if level < 0 or len(pair) != 2:
                    continue
                below, above = pair
                points.append(Point(
                    delta_rad=0.5 * (below["delta_rad"] + above["delta_rad"]),
                    x_r_m=0.5 * (below["x_r_m"] + above["x_r_m"]),
                    tau_Nm=0.5 * (below["tau_Nm"] + above["tau_Nm"]),
                    tau_commanded_Nm=below["tau_commanded_Nm"],
                    q_l_rad=0.5 * (below["q_l_rad"] + above["q_l_rad"]),
                    noise_rad=max(below["noise_rad"], above["noise_rad"]),
                    spread_Nm=abs(below["tau_Nm"] - above["tau_Nm"]),
                    tau_reported_Nm=0.5 * (below["tau_reported_Nm"] + above["tau_reported_Nm"])))
            a.torque(tau_c, k)  # back to the contact torque before the roller moves
            settle(a, rec, q_contact, params, f"the contact torque {tau_c:+.3f} N·m at x_r {x * 1e3:.1f} mm")
    a.hold()
    samples = _samples(rec, a)
    took = (samples[-1].utime - t_start) / 1e6 if samples else 0.0
    return points, took


# ---------------------------------------------------------------- the identified table
def write_table(config: Path, f: Fit, out: Path) -> tuple[str, str]:
    """Writes the identified table to OUT atomically (a temporary file beside it, checked with the
    firmware's loader, then renamed); (sha256 line, source). SpringCalError, OUT untouched."""
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{out.name}.", suffix=".tmp", dir=out.parent)
    os.close(fd)
    try:
        gen = str(binary(TABLE_GEN))
        done = subprocess.run([gen, "--config", str(config), "--table-out", tmp,
                               "--stiffness-factor", repr(f.stiffness_factor),
                               "--roller-offset-m", repr(f.roller_offset_m),
                               "--fit-rms", repr(min(max(f.rms, 0.0), 1.0)), "--fit-points", str(f.points)],
                              capture_output=True, text=True)
        if done.returncode != 0:
            raise SpringCalError("the identified table was not made: " +
                                 done.stderr.strip().removeprefix("vsa_table_gen: error: "))
        check = subprocess.run([gen, "--config", str(config), "--check", tmp], capture_output=True, text=True)
        if check.returncode != 0:
            raise SpringCalError("the identified table does not load: " +
                                 check.stderr.strip().removeprefix("vsa_table_gen: error: "))
        with open(tmp, "rb") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, out)
        line = check.stdout.strip()
        sha = line.rsplit("sha256 ", 1)[-1]
        source = line.split(", from ", 1)[-1].rsplit(", sha256", 1)[0]
        return sha, source
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def identify(a, config: Path, out: Path, params: SpringCalParams, progress=None) -> Result:
    """The whole procedure on actuator A: measure, fit, check, write OUT. SpringCalError (nothing
    written) when any check fails."""
    points, took = measure(a, config, params, progress)
    r = Result(points=points, measure_s=took)
    r.fit = fit(config, points)  # check_fit refuses too few points
    check_fit(r.fit, params)
    r.sha256, r.source = write_table(config, r.fit, out)
    r.out = str(out)
    return r


def result_json(r: Result) -> str:
    return json.dumps({"out": r.out, "sha256": r.sha256, "source": r.source, "measure_s": r.measure_s,
                       "fit": asdict(r.fit) if r.fit else None, "points": [asdict(p) for p in r.points]})
