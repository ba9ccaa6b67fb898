// SPDX-License-Identifier: Apache-2.0
#pragma once

// What an operator may command, in one place: the controller checks commands against it and the
// host tools ask for it (vsa_model --command-limits) instead of deriving it again. Portable: no
// heap, no exceptions, no OS.

#include "vsa/config/actuator_config.h"
#include "vsa/control/deflection_limit.h"
#include "vsa/spring/spring_model.h"

namespace vsa {

/// The operator's command limits of an actuator at rest (delta = 0). The controller clamps the
/// equilibrium, the stiffness and the torque to them and refuses a sweep period outside its range;
/// away from delta = 0 it narrows the stiffness range further (ControllerStatus::k_lo/k_hi).
struct CommandLimits {
  double k_min_Nm_per_rad = 0.0;         ///< k(delta = 0) with the rollers at x_r_max (softest)
  double k_max_Nm_per_rad = 0.0;         ///< k(delta = 0) with the rollers at x_r_min (stiffest)
  double x_r_min_m = 0.0;                ///< roller travel (spring.x_r_min_m, x_r_max_m)
  double x_r_max_m = 0.0;
  double equilibrium_min_rad = 0.0;      ///< link.position_min_rad
  double equilibrium_max_rad = 0.0;      ///< link.position_max_rad
  double sweep_period_min_s = 0.0;       ///< control.sweep_period_min_s
  double sweep_period_max_s = 0.0;       ///< control.sweep_period_max_s
  double deflection_use_fraction = 0.0;  ///< control.deflection_use_fraction
  double stiffness_Nm_per_rad = 0.0;     ///< the stiffness torque_max_Nm is for, inside k_min..k_max
  double torque_max_Nm = 0.0;            ///< |torque| torque mode allows at that stiffness
};

/// The limits of `config` with `spring` as the estimate (the firmware's table), and the torque
/// limit at stiffness `k_Nm_per_rad` (clamped into k_min..k_max first, as the controller does at
/// delta = 0; 0 or less: at k_min). Construction-time cost (tabulates a DeflectionLimit).
CommandLimits ComputeCommandLimits(const ActuatorConfig& config, const SpringModel& spring, double k_Nm_per_rad);

/// |torque| torque mode allows at stiffness k: |T| at the usable deflection of the roller position
/// that gives k at delta = 0 (the nearest one when k is out of reach). `limit` is the controller's.
double CommandTorqueMax(const SpringModel& spring, const DeflectionLimit& limit, double k_Nm_per_rad);
/// The same at a roller position.
double CommandTorqueMaxAt(const SpringModel& spring, const DeflectionLimit& limit, double x_r_m);

}  // namespace vsa
