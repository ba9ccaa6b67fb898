# SPDX-License-Identifier: Apache-2.0
"""vsa margins: a long run of mixed, seeded motion against the simulated plant, and what it left of
each plausibility threshold (docs/design.md, Plausibility: zero false alarms, and by how much).

    vsa margins [--minutes 10] [--seed 1] [--config A.yaml] [--sim-config S.yaml] [--spring-table FILE]
                [--out DIR] [--json]

One lockstep session (deterministic: the same seed, the same run) drives a script drawn from the
seed: free moves across the link's range at stiffnesses across the travel, contact with a wall and
presses against it in torque mode, stiffness changes, stiffness sweeps. Every fault ends it as a
failure. At its end it prints, per residual, its peak over the run against its threshold (the
ratio, and the margin left, 1 - ratio):

  reading_age         reading_age_s / control.reading_age_max_s
  encoder_noise_*     encoder_noise_rad[shaft] / control.encoder_noise_max_<shaft>_rad (0: not judged)
  torque_residual     |torque_residual_Nm| / (torque_residual_Nm + torque_residual_fraction |T|)
  stiffness_ratio     |stiffness_ratio - 1| / control.stiffness_margin, where the ratio was judged
                      (|T| >= stiffness_min_torque_Nm; armed or not)

Telemetry is sampled at the session's rate (200 Hz unless --telemetry-hz): the residuals are
low-passed (the noise over 20 ms, the torque residual at 50 Hz), so a peak between samples is
missed by little; a fault is never missed (its bit stays set). Exit status 0 no fault, 1 a fault
or a failed run, 2 bad arguments.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import math
import random
import sys
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from . import command, log, netns, script
from .options import SIM_CONFIG
from .paths import DEFAULT_CONFIG
from .session import Session, SessionError, SessionOptions
from .telemetry import fault_names

_log = log.get("margins")

SCRIPT_START_S = 0.05
WALL_RAD = 0.5
SHAFTS = ("motor1", "motor2", "link")


@dataclass
class Residual:
    """One plausibility residual's peak ratio to its threshold over a run."""

    name: str
    threshold: str          # what it is compared with, in words
    ratio: Callable[[object], float] | None = field(default=None, repr=False)  # sample -> ratio; None: not judged
    peak_ratio: float = 0.0
    at_s: float = 0.0       # session time of the peak

    @property
    def judged(self) -> bool:
        return self.ratio is not None

    @property
    def margin(self) -> float:
        return 1.0 - self.peak_ratio

    def see(self, ratio: float, t_s: float) -> None:
        if math.isfinite(ratio) and ratio > self.peak_ratio:
            self.peak_ratio, self.at_s = ratio, t_s


@dataclass
class SoakReport:
    seed: int
    duration_s: float
    steps: int
    samples: int = 0
    faults: list = field(default_factory=list)
    first_fault_s: float | None = None
    stiffness_check_armed: bool = False
    residuals: list = field(default_factory=list)

    def as_dict(self) -> dict:
        return {"seed": self.seed, "duration_s": self.duration_s, "steps": self.steps, "samples": self.samples,
                "faults": self.faults, "first_fault_s": self.first_fault_s,
                "stiffness_check_armed": self.stiffness_check_armed,
                "residuals": {r.name: {"peak_ratio": r.peak_ratio, "margin": r.margin, "at_s": r.at_s,
                                       "judged": r.judged, "threshold": r.threshold} for r in self.residuals}}


def soak_steps(seed: int, duration_s: float, k_min: float = 30.0, k_max: float = 400.0) -> list[script.Step]:
    """A script of DURATION_S [s] drawn from SEED: each segment one of a free move, a wall press, a
    stiffness change or a stiffness sweep, with its values drawn uniformly (stiffness log-uniform
    in [K_MIN, K_MAX])."""
    if not duration_s > 0:
        raise ValueError(f"soak duration {duration_s} s: must be > 0")
    rng = random.Random(seed)
    pos = lambda eq, k: {"equilibrium_rad": round(eq, 4), "stiffness_Nm_per_rad": round(k, 1)}  # noqa: E731
    k_of = lambda: math.exp(rng.uniform(math.log(k_min), math.log(k_max)))  # noqa: E731
    steps: list[script.Step] = [script.Step(SCRIPT_START_S, "position", pos(0.0, k_min), "start")]
    t, eq, k = SCRIPT_START_S + 1.0, 0.0, k_min
    while t < duration_s:
        kind = rng.choices(("move", "press", "stiffness", "sweep"), weights=(5, 2, 2, 1))[0]
        if kind == "move":
            eq, k = rng.uniform(-0.45, 0.45), k_of()
            steps.append(script.Step(t, "position", pos(eq, k), "move"))
            t += rng.uniform(0.8, 2.0)
        elif kind == "stiffness":
            k = k_of()
            steps.append(script.Step(t, "position", pos(eq, k), "stiffness"))
            t += rng.uniform(0.8, 1.5)
        elif kind == "press":
            k = k_of()
            steps.append(script.Step(t, "position", pos(WALL_RAD + 0.03, k), "press: meet wall"))
            t += 1.2
            torque = rng.uniform(1.0, 6.0)
            steps.append(script.Step(t, "torque", {"stiffness_Nm_per_rad": round(k, 1), "torque_Nm": round(torque, 2)},
                                     "press: torque"))
            t += rng.uniform(1.0, 1.5)
            eq = rng.uniform(-0.3, 0.3)
            steps.append(script.Step(t, "position", pos(eq, k), "press: release"))
            t += 1.5
        else:
            lo = math.exp(rng.uniform(math.log(k_min), math.log(100.0)))
            hi = math.exp(rng.uniform(math.log(150.0), math.log(k_max)))
            period = rng.uniform(2.0, 4.0)
            steps.append(script.Step(t, "sweep", {"sweep_k_min_Nm_per_rad": round(lo, 1),
                                                  "sweep_k_max_Nm_per_rad": round(hi, 1),
                                                  "sweep_period_s": round(period, 2)}, "sweep"))
            t += period
            k = lo
            steps.append(script.Step(t, "position", pos(eq, k), "after sweep"))
            t += 1.0
    return [s for s in steps if s.t_s < duration_s]


def residuals_of(control: dict) -> list[Residual]:
    """The residuals an actuator config's control section judges, each with its ratio to its
    threshold (a function of a telemetry sample; nan where a sample does not judge it)."""
    age_max = float(control["reading_age_max_s"])
    out = [Residual("reading_age", f"control.reading_age_max_s {age_max:g} s", lambda m: m.reading_age_s / age_max)]
    for i, shaft in enumerate(SHAFTS):
        bound = float(control[f"encoder_noise_max_{shaft}_rad"])
        out.append(Residual(f"encoder_noise_{shaft}", f"control.encoder_noise_max_{shaft}_rad {bound:g} rad",
                            (lambda m, i=i, b=bound: m.encoder_noise_rad[i] / b) if bound > 0 else None))
    base, frac = float(control["torque_residual_Nm"]), float(control["torque_residual_fraction"])
    out.append(Residual("torque_residual", f"control.torque_residual_Nm {base:g} N m + {frac:g} |T|",
                        lambda m: abs(m.torque_residual_Nm) / (base + frac * abs(m.tau_spring_Nm))))
    margin = float(control["stiffness_margin"])
    out.append(Residual("stiffness_ratio", f"control.stiffness_margin {margin:g} (|ratio - 1| where judged)",
                        lambda m: abs(m.stiffness_ratio - 1.0) / margin if m.stiffness_judged else float("nan")))
    return out


def evaluate(messages, control: dict, time_of, report: SoakReport) -> None:
    """Fills REPORT from the telemetry MESSAGES (telemetry_t, in order); TIME_OF(sample) is its time."""
    residuals = residuals_of(control)
    judged = [r for r in residuals if r.judged]
    seen = 0
    for m in messages:
        t_s = time_of(m)
        report.samples += 1
        if m.faults and report.first_fault_s is None:
            report.first_fault_s = t_s
        seen |= m.faults
        report.stiffness_check_armed |= bool(m.stiffness_check_armed)
        for r in judged:
            r.see(r.ratio(m), t_s)
    report.faults = fault_names(seen)
    report.residuals = residuals


def run_soak(options: SessionOptions, seed: int, duration_s: float) -> SoakReport:
    steps = soak_steps(seed, duration_s)
    report = SoakReport(seed, duration_s, len(steps))
    opts = dataclasses.replace(options, script=steps, script_end_s=duration_s, lockstep_watchdog_s=None,
                               wall_angle_rad=WALL_RAD)
    with Session(opts) as s:
        for i, step in enumerate(steps):
            result = s.wait_script(i)
            if result.refused:
                latest = s.latest
                raise SessionError(f"step {i} ({step.label} at {step.t_s:.2f} s) refused: {result.reason_name}"
                                   + (f"; faults {', '.join(fault_names(latest.faults))}" if latest and latest.faults
                                      else ""))
        s.wait(max(0.0, duration_s - s.now_s))
        evaluate(s.telemetry_samples(), s.actuator_config["control"], s.sample_time_s, report)
    return report


def format_report(r: SoakReport) -> str:
    lines = [f"margins: {r.duration_s:g} s of seed {r.seed} ({r.steps} commands, {r.samples} telemetry samples): "
             + ("no fault" if not r.faults else f"FAULTS {', '.join(r.faults)} (first at {r.first_fault_s:.3f} s)")
             + ("; the stiffness check armed" if r.stiffness_check_armed else "; the stiffness check not armed"),
             f"  {'residual':24s} {'peak/threshold':>14s} {'margin':>8s} {'at [s]':>9s}  threshold"]
    for x in r.residuals:
        if not x.judged:
            lines.append(f"  {x.name:24s} {'not judged':>14s} {'':>8s} {'':>9s}  {x.threshold}")
        else:
            lines.append(f"  {x.name:24s} {x.peak_ratio:14.3f} {x.margin * 100:7.1f}% {x.at_s:9.3f}  {x.threshold}")
    return "\n".join(lines)


def add_arguments(ap: argparse.ArgumentParser) -> None:
    ap.add_argument("--minutes", type=float, default=10.0, help="firmware time of the run [min] (default 10)")
    ap.add_argument("--seed", type=int, default=1, help="draws the script (an integer; default 1)")
    ap.add_argument("--config", type=Path, default=DEFAULT_CONFIG, metavar="A.yaml", help="actuator config")
    ap.add_argument("--sim-config", type=Path, default=SIM_CONFIG, metavar="S.yaml", help="plant sim config")
    ap.add_argument("--spring-table", type=Path, default=None, metavar="FILE",
                    help="the firmware runs this spring table file (an identified one arms the stiffness check)")
    ap.add_argument("--telemetry-hz", type=float, default=200.0, help="telemetry rate the residuals are sampled at")
    ap.add_argument("--out", type=Path, default=Path("margins-out"), help="the session's logs go under OUT/logs")
    ap.add_argument("--json", action="store_true", help="one JSON object instead of the table")
    ap.add_argument("--no-netns", action="store_true", help="use the current network namespace")


def run(args: argparse.Namespace, ap: argparse.ArgumentParser, argv: list[str]) -> int:
    if not (args.minutes > 0 and math.isfinite(args.minutes)):
        ap.error(f"--minutes {args.minutes}: must be a number > 0")
    for name in ("config", "sim_config", "spring_table"):
        if getattr(args, name) is not None and not getattr(args, name).is_file():
            ap.error(f"--{name.replace('_', '-')} {getattr(args, name)}: no such file")
    private = not args.no_netns
    if private:
        netns.ensure_private(["-m", "vsa_host.margins", *argv])
    options = SessionOptions(clock="lockstep", config=args.config, sim_config=args.sim_config,
                             private_netns=private, log_dir=args.out / "logs", telemetry_rate_hz=args.telemetry_hz,
                             firmware_args=["--spring-table", str(args.spring_table)] if args.spring_table else [])
    try:
        report = run_soak(options, args.seed, args.minutes * 60.0)
    except (SessionError, ValueError) as e:
        _log.error(str(e))
        return 1
    print(json.dumps(report.as_dict()) if args.json else format_report(report))
    return 1 if report.faults else 0


register, main = command.subcommand("margins", help="a long seeded run (a soak): no fault, and the margin "
                                    "left to each plausibility threshold", add_arguments=add_arguments, run=run,
                                    description=__doc__.split("\n\n")[0],
                                    epilog="Exit status 0 no fault, 1 a fault or a failed run, 2 bad arguments.")


if __name__ == "__main__":
    sys.exit(main())
