// SPDX-License-Identifier: Apache-2.0
#include "vsa/control/command_limits.h"

#include <algorithm>
#include <cmath>

namespace vsa {

double CommandTorqueMaxAt(const SpringModel& spring, const DeflectionLimit& limit, double x_r_m) {
  if (!(x_r_m > 0.0)) return 0.0;
  const SpringState at_limit = spring.Evaluate(limit.UsableDeflection_rad(x_r_m), x_r_m);
  return at_limit.valid ? std::fabs(at_limit.tau_Nm) : 0.0;
}

double CommandTorqueMax(const SpringModel& spring, const DeflectionLimit& limit, double k_Nm_per_rad) {
  const SpringInverse inverse = spring.InverseStiffness(k_Nm_per_rad, 0.0);
  return CommandTorqueMaxAt(spring, limit, inverse.valid ? inverse.x_r_m : inverse.x_r_nearest_m);
}

CommandLimits ComputeCommandLimits(const ActuatorConfig& config, const SpringModel& spring, double k_Nm_per_rad) {
  const SpringConfig& travel = config.spring;
  const DeflectionLimit limit(spring, travel.x_r_min_m, travel.x_r_max_m, config.control.deflection_use_fraction);
  CommandLimits out;
  out.x_r_min_m = travel.x_r_min_m;
  out.x_r_max_m = travel.x_r_max_m;
  out.equilibrium_min_rad = config.link.position_min_rad;
  out.equilibrium_max_rad = config.link.position_max_rad;
  out.sweep_period_min_s = config.control.sweep_period_min_s;
  out.sweep_period_max_s = config.control.sweep_period_max_s;
  out.deflection_use_fraction = config.control.deflection_use_fraction;
  // The controller's stiffness range (Controller::Estimate) at delta = 0: the softest roller
  // position, and the stiffest one the deflection allows (x_r_min at rest).
  const double x_r_lo = std::min(std::max(limit.RollerMin_m(0.0), travel.x_r_min_m), travel.x_r_max_m);
  const SpringState soft = spring.Evaluate(0.0, travel.x_r_max_m);
  const SpringState stiff = spring.Evaluate(0.0, x_r_lo);
  if (soft.valid) out.k_min_Nm_per_rad = soft.k_Nm_per_rad;
  if (stiff.valid) out.k_max_Nm_per_rad = stiff.k_Nm_per_rad;
  out.k_max_Nm_per_rad = std::max(out.k_max_Nm_per_rad, out.k_min_Nm_per_rad);
  out.stiffness_Nm_per_rad = std::clamp(k_Nm_per_rad, out.k_min_Nm_per_rad, out.k_max_Nm_per_rad);
  out.torque_max_Nm = CommandTorqueMax(spring, limit, out.stiffness_Nm_per_rad);
  return out;
}

}  // namespace vsa
