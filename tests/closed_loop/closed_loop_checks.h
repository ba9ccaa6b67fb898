// SPDX-License-Identifier: Apache-2.0
#pragma once

// The procedures of the stiffness step test (stiffness_change_test.cpp) and of the latency grid
// (latency_grid_test.cpp) on a rig the caller builds, so that another rig (another plant's truth,
// another table: perturbed_spring_test.cpp) runs the same checks with the same steps, records and
// bounds; settle time and overshoot from step_metrics.h.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "closed_loop_rig.h"
#include "step_metrics.h"

namespace vsa::testing {

/// Seconds from the command until the plant's true stiffness is within `tol` of the target (the
/// request clamped to the controller's achievable range); -1 when not within 2 s.
inline double StiffnessChangeTime(ClosedLoopRig& rig, double from_k, double to_k, double tol = 0.02) {
  rig.EnableAt(from_k);
  rig.Position(0.0, to_k);
  const double target = rig.status().k_hi_Nm_per_rad < to_k ? rig.status().k_hi_Nm_per_rad
                        : rig.status().k_lo_Nm_per_rad > to_k ? rig.status().k_lo_Nm_per_rad
                                                               : to_k;
  for (int i = 1; i <= ClosedLoopRig::Cycles(2.0); ++i) {
    rig.Tick();
    if (std::fabs(rig.truth().k_Nm_per_rad - target) <= tol * target) return i * ClosedLoopRig::kDt_s;
  }
  return -1.0;
}

/// The latency grid's step: 0.5 rad of equilibrium, recorded for 1.2 s.
inline constexpr double kLatencyStep_rad = 0.5;
inline constexpr double kLatencyRecord_s = 1.2;

struct LatencyCell {
  double plant_latency_s;
  double design_latency_s;
  double k_Nm_per_rad;
};

struct LatencyCellResult {
  double settle_s = -1.0;
  double overshoot = 0.0;        // of the step
  double late_error_rad = 0.0;   // largest |q_l - target| over the record's last 0.4 s
  double peak_torque_Nm = 0.0;   // largest |motor 1 torque| after the command
  double k_Nm_per_rad = 0.0;
  std::uint32_t faults = 0;
  // The stiffness check over the record: the cycles it judged and its largest |ratio - 1|.
  int stiffness_judged_cycles = 0;
  double stiffness_ratio_error = 0.0;
};

/// The cell's actuator and plant on top of the given ones: the LQR designed for
/// design_latency_s, the plant's feedback plant_latency_s late (its sensors repeat their first
/// sample for the latency: no feedback timeout for that).
inline void ConfigureLatencyCell(const LatencyCell& cell, ActuatorConfig* actuator, sim::PlantSimConfig* sim) {
  actuator->control.motor1_feedback_latency_s = cell.design_latency_s;
  actuator->control.feedback_timeout_s = 0.01;
  sim->sensors.feedback_latency_s = cell.plant_latency_s;
}

/// Enables at the cell's stiffness (clamped to the achievable range), waits, steps the equilibrium
/// and records the link's true angle.
inline LatencyCellResult RunLatencyStep(ClosedLoopRig& rig, double k_Nm_per_rad, bool expect_clean = true) {
  LatencyCellResult r;
  EXPECT_TRUE(rig.dut_.config_ok());
  rig.Cycle();
  const double k = std::clamp(k_Nm_per_rad, rig.status().k_lo_Nm_per_rad, rig.status().k_hi_Nm_per_rad);
  rig.EnableAt(k);
  rig.Run(0.3);  // the latency's ring filled, the roller there
  const double start = rig.truth().q_l_rad;
  // The range as it is now: k_lo and k_hi follow the deflection, so a request clamped to an end
  // of the first cycle's range may lie a hair outside it here (an identified table's k_lo, where
  // the grid's 22 N m/rad is below it; for the nominal table 22 is inside, and this changes nothing).
  const double k_step = std::clamp(k, rig.status().k_lo_Nm_per_rad, rig.status().k_hi_Nm_per_rad);
  const CommandReason why = rig.Position(kLatencyStep_rad, k_step);
  EXPECT_TRUE(why == CommandReason::kAccepted || (why == CommandReason::kStiffnessOutOfRange && !expect_clean))
      << CommandReasonName(why);
  std::vector<double> t, q;
  const int n = ClosedLoopRig::Cycles(kLatencyRecord_s);
  for (int i = 1; i <= n; ++i) {
    const MotorCommand c = rig.Tick();
    t.push_back(i * ClosedLoopRig::kDt_s);
    q.push_back(rig.truth().q_l_rad);
    r.peak_torque_Nm = std::fmax(r.peak_torque_Nm, std::fabs(c.motor1_torque_Nm));
    if (t.back() > kLatencyRecord_s - 0.4) {
      r.late_error_rad = std::fmax(r.late_error_rad, std::fabs(q.back() - kLatencyStep_rad));
    }
    if (rig.status().stiffness_judged) ++r.stiffness_judged_cycles;
    r.stiffness_ratio_error = std::fmax(r.stiffness_ratio_error, std::fabs(rig.status().stiffness_ratio - 1.0));
  }
  r.settle_s = SettleTime(t, q, start, kLatencyStep_rad, 0.02);
  r.overshoot = Overshoot(q, start, kLatencyStep_rad);
  r.k_Nm_per_rad = rig.status().k_Nm_per_rad;
  r.faults = rig.status().faults;
  return r;
}

/// The grid's bounds: no fault, settled to 2 % within 0.35 s, overshoot at most 2 %, still inside
/// the band at the end.
inline void ExpectStableAndSettled(const LatencyCellResult& r) {
  EXPECT_EQ(r.faults, 0u);
  EXPECT_GT(r.settle_s, 0.0) << "never settled (or unstable)";
  EXPECT_LE(r.settle_s, 0.35);
  EXPECT_LE(r.overshoot, 0.02);
  EXPECT_LT(r.late_error_rad, 0.02 * kLatencyStep_rad);
}

}  // namespace vsa::testing
