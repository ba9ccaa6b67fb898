# SPDX-License-Identifier: Apache-2.0
"""vsa_host.plot on synthetic telemetry (no processes): every PNG written, idle setpoints masked,
phases shaded; an empty run refused."""
from __future__ import annotations

import numpy as np
import pytest

from test_session_helpers import assert_pngs, png_size
from vsa_host import plot, telemetry


def synthetic(n: int = 400, seed: int = 7) -> telemetry.Columns:
    rng = np.random.default_rng(seed)
    t = np.arange(n) * 0.005
    names = telemetry.lcm_util.types().telemetry_t.__slots__
    cols = {name: np.zeros(n) for name in names if name != "drive_error"}
    cols.update({"t_s": t, "utime": t * 1e6, "cycle": np.arange(n) * 5.0, "enabled": (t > 0.2) * 1.0,
                 "q_m1_rad": 0.3 * (1 - np.exp(-t)), "q_l_rad": 0.3 * (1 - np.exp(-t)) + 1e-3 * rng.standard_normal(n),
                 "equilibrium_ref_rad": 0.3 * (1 - np.exp(-t)), "equilibrium_target_rad": np.full(n, 0.3),
                 "k_Nm_per_rad": np.full(n, 80.0), "stiffness_ref_Nm_per_rad": np.full(n, 80.0),
                 "stiffness_target_Nm_per_rad": np.full(n, 80.0), "k_lo_Nm_per_rad": np.full(n, 21.6),
                 "k_hi_Nm_per_rad": np.full(n, 1066.0), "delta_max_rad": np.full(n, 0.1),
                 "x_r_m": np.full(n, 0.03), "x_r_ref_m": np.full(n, 0.03), "period_s": np.full(n, 1e-3),
                 "read_s": np.full(n, 5e-5), "motor2_drawn_J": np.cumsum(np.full(n, 1e-5))})
    cols["delta_rad"] = cols["q_l_rad"] - cols["q_m1_rad"]
    return cols


def test_timeseries_writes_every_plot(tmp_path):
    spans = [plot.Span(0.0, 1.0, "first"), plot.Span(1.0, 2.0, "second")]
    paths = plot.timeseries(synthetic(), None, tmp_path, spans, title="synthetic")
    assert [p.name for p in paths] == [f"{name}.png" for name in plot.PLOTS]
    drawn = assert_pngs(tmp_path, [p.name for p in paths])
    # What synthetic() holds: the link rises as 0.3 (1 - exp(-t)) (+ 1 mrad noise) to t = 1.995 s, k is
    # 80 N·m/rad throughout, and the roller reference is masked (NaN) until enabled at t > 0.2 s.
    link = drawn["positions.png"]["link q_l"]
    assert link["points"] == 400 and link["x_last"] == pytest.approx(399 * 0.005)
    assert link["y_max"] == pytest.approx(0.3 * (1 - np.exp(-1.995)), abs=0.005)
    k = drawn["stiffness.png"]["estimated k (firmware's table)"]
    assert k["y_min"] == k["y_max"] == 80.0
    ref = drawn["positions.png"]["roller reference x_r,ref"]
    assert ref["points"] == 400 - 41 and ref["x_first"] == pytest.approx(0.205)  # samples 0..40 are idle
    assert drawn["motor2_energy.png"]["drawn ∫max(P_el, 0)"]["y_last"] == pytest.approx(399 * 1e-5)
    assert png_size(paths[0])[0] == int(plot.WIDTH_IN * plot.DPI)


def test_setpoints_are_masked_while_idle():
    cols = synthetic()
    masked = plot._active(cols, "x_r_ref_m")
    assert np.isnan(masked[cols["t_s"] <= 0.2]).all() and not np.isnan(masked[cols["t_s"] > 0.2]).any()


def test_timeseries_refuses_an_empty_run(tmp_path):
    with pytest.raises(ValueError, match="no telemetry samples"):
        plot.timeseries({"t_s": np.zeros(0)}, None, tmp_path)
