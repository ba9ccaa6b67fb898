// SPDX-License-Identifier: Apache-2.0
#pragma once

#include "vsa/config/actuator_config.h"
#include "vsa/control/setpoint_shaper.h"

namespace vsa {

/// Motor 2: moves the rollers to a target shaft angle along a motion profile within motor 2's speed
/// and torque limits, with the spring's back-driving torque as feedforward. The profile's
/// acceleration is what the torque limit leaves after that feedforward.
class RollerServo {
 public:
  explicit RollerServo(const ActuatorConfig& config);

  /// Starts the profile at rest at the measured shaft angle.
  void Reset(double q_m2_rad);
  /// One cycle towards q_m2_target_rad. tau_back_Nm: the torque the spring is putting on motor 2
  /// (positive along +q_m2). Returns the torque to command.
  double Update(double q_m2_target_rad, double q_m2_rad, double dq_m2_rad_per_s, double tau_back_Nm,
                double dt_s);
  /// The profile's setpoint.
  double reference_rad() const { return profile_.position(); }
  double reference_speed_rad_per_s() const { return profile_.velocity(); }
  /// The last Update's model feed-forward: J a + b v of the profile less the spring's torque. With
  /// the roller servo in the drive this is the torque feed-forward the drive adds to its own loop.
  double feedforward_Nm() const { return feedforward_Nm_; }

 private:
  SetpointShaper profile_;
  double inertia_kgm2_;
  double damping_Nms_per_rad_;
  double torque_limit_Nm_;
  double speed_limit_rad_per_s_;
  double profile_speed_rad_per_s_;
  double accel_torque_Nm_;      // torque budget of the profile before the feedforward
  double kp_Nm_per_rad_;
  double kd_Nms_per_rad_;
  double foldback_fraction_;
  double feedforward_Nm_ = 0.0;
};

}  // namespace vsa
