# SPDX-License-Identifier: Apache-2.0
"""What an operator may ask of the actuator: the firmware's own limits, asked of its C++.

    lim = limits.load()                      # the default actuator
    lim.check_stiffness(300.0)               # ValueError naming the allowed range otherwise

The numbers come from the control core's ComputeCommandLimits (vsa/control/command_limits.h, the
function the controller's checks use) through `vsa model --command-limits [--stiffness K]`, never
derived again here: the stiffness range is the firmware's table's k at delta = 0 over the roller
travel (the firmware narrows it further with the deflection of the moment, and clamps: telemetry
says so), the torque limit the one torque mode clamps to at that stiffness.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

from . import model
from .paths import DEFAULT_CONFIG


def command_limits(config: Path, stiffness_Nm_per_rad: float | None = None) -> dict:
    """The firmware's command limits for `config` as the model CLI's JSON object (ValueError if refused)."""
    args = ["--command-limits", "--config", str(config)]
    if stiffness_Nm_per_rad is not None:
        args += ["--stiffness", repr(float(stiffness_Nm_per_rad))]
    try:
        return json.loads(model._run(args))
    except model.ModelError as e:
        raise ValueError(str(e)) from e


@dataclass(frozen=True)
class Limits:
    config: Path
    k_min_Nm_per_rad: float
    k_max_Nm_per_rad: float
    x_r_min_m: float
    x_r_max_m: float
    equilibrium_min_rad: float
    equilibrium_max_rad: float
    sweep_period_min_s: float
    sweep_period_max_s: float
    deflection_use_fraction: float

    def _finite(self, what: str, value: float) -> None:
        if not math.isfinite(value):
            raise ValueError(f"{what} {value}: must be a finite number")

    def check_stiffness(self, k: float, what: str = "stiffness") -> None:
        self._finite(what, k)
        if not self.k_min_Nm_per_rad <= k <= self.k_max_Nm_per_rad:
            raise ValueError(f"{what} {k:g} N·m/rad is out of range: allowed {self.k_min_Nm_per_rad:.2f} .. "
                             f"{self.k_max_Nm_per_rad:.2f} N·m/rad (the spring at δ = 0 over the roller travel "
                             f"{self.x_r_min_m * 1e3:g}-{self.x_r_max_m * 1e3:g} mm, {self.config.name})")

    def check_equilibrium(self, q: float) -> None:
        self._finite("equilibrium", q)
        if not self.equilibrium_min_rad <= q <= self.equilibrium_max_rad:
            raise ValueError(f"equilibrium {q:g} rad is out of range: allowed {self.equilibrium_min_rad:g} .. "
                             f"{self.equilibrium_max_rad:g} rad (link.position_min_rad/max_rad, {self.config.name})")

    def check_sweep_period(self, period_s: float) -> None:
        self._finite("sweep period", period_s)
        if not self.sweep_period_min_s <= period_s <= self.sweep_period_max_s:
            raise ValueError(f"sweep period {period_s:g} s is out of range: allowed {self.sweep_period_min_s:g} .. "
                             f"{self.sweep_period_max_s:g} s (control.sweep_period_min_s/max_s, {self.config.name})")

    def torque_max_Nm(self, k: float) -> float:
        """|torque| torque mode allows at stiffness k (the firmware's limit: T at deflection_use_fraction
        x delta_max of the roller position for k, k clamped into the range first as the firmware does)."""
        return float(command_limits(self.config, k)["torque_max_Nm"])

    def check_torque(self, torque: float, k: float) -> None:
        self._finite("torque", torque)
        limit = self.torque_max_Nm(k)
        if abs(torque) > limit:
            raise ValueError(f"torque {torque:g} N·m is out of range at stiffness {k:g} N·m/rad: allowed "
                             f"-{limit:.2f} .. {limit:.2f} N·m (the leaves' stress limit: "
                             f"{self.deflection_use_fraction:g} x δ_max at that stiffness)")


def load(config: Path = DEFAULT_CONFIG) -> Limits:
    """The limits of the actuator `config` describes (a ValueError with the config reader's message)."""
    config = Path(config)
    lim = command_limits(config)
    return Limits(config, lim["k_min_Nm_per_rad"], lim["k_max_Nm_per_rad"], lim["x_r_min_m"], lim["x_r_max_m"],
                  lim["equilibrium_min_rad"], lim["equilibrium_max_rad"], lim["sweep_period_min_s"],
                  lim["sweep_period_max_s"], lim["deflection_use_fraction"])
