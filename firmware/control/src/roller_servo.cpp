// SPDX-License-Identifier: Apache-2.0
#include "vsa/control/roller_servo.h"

#include <algorithm>
#include <cmath>

#include "vsa/control/motor1_loop.h"

namespace vsa {

RollerServo::RollerServo(const ActuatorConfig& c)
    : inertia_kgm2_(c.motor2.inertia_kgm2),
      damping_Nms_per_rad_(c.motor2.damping_Nms_per_rad),
      torque_limit_Nm_(c.motor2.torque_limit_Nm),
      speed_limit_rad_per_s_(c.motor2.speed_limit_rad_per_s),
      profile_speed_rad_per_s_(c.control.roller_speed_fraction * c.motor2.speed_limit_rad_per_s),
      accel_torque_Nm_(c.control.roller_torque_fraction * c.motor2.torque_limit_Nm),
      kp_Nm_per_rad_(c.motor2.inertia_kgm2 * c.control.motor2_bandwidth_rad_per_s *
                     c.control.motor2_bandwidth_rad_per_s),
      kd_Nms_per_rad_(2.0 * c.control.motor2_damping_ratio * c.control.motor2_bandwidth_rad_per_s *
                      c.motor2.inertia_kgm2),
      foldback_fraction_(c.control.speed_foldback_fraction) {}

void RollerServo::Reset(double q_m2_rad) { profile_.Reset(q_m2_rad); }

double RollerServo::Update(double target, double q_m2, double dq_m2, double tau_back, double dt_s) {
  // The profile may only plan with what the torque limit leaves after holding off the spring and
  // the damping at full speed; a tenth of the budget stays even against the largest disturbance.
  const double damping_at_speed = damping_Nms_per_rad_ * profile_speed_rad_per_s_;
  const double budget = std::max(accel_torque_Nm_ - std::fabs(tau_back) - damping_at_speed,
                                 0.1 * accel_torque_Nm_);
  const ShaperLimits limits{profile_speed_rad_per_s_, budget / inertia_kgm2_, 0.0};
  profile_.Step(target, dt_s, limits);

  feedforward_Nm_ = std::clamp(inertia_kgm2_ * profile_.acceleration() + damping_Nms_per_rad_ * profile_.velocity() -
                                    tau_back, -torque_limit_Nm_, torque_limit_Nm_);
  const double torque = inertia_kgm2_ * profile_.acceleration() +
                        damping_Nms_per_rad_ * profile_.velocity() - tau_back +
                        kp_Nm_per_rad_ * (profile_.position() - q_m2) +
                        kd_Nms_per_rad_ * (profile_.velocity() - dq_m2);
  double lo = 0.0, hi = 0.0;
  SpeedFoldback(torque_limit_Nm_, speed_limit_rad_per_s_, foldback_fraction_, dq_m2, &lo, &hi);
  return std::clamp(torque, lo, hi);
}

}  // namespace vsa
