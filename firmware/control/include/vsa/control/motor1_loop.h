// SPDX-License-Identifier: Apache-2.0
#pragma once

#include <array>

#include "vsa/config/actuator_config.h"
#include "vsa/control/gain_schedule.h"

namespace vsa {

/// What motor 1's loop sees in one cycle.
struct Motor1Input {
  double q_m1_rad = 0.0, dq_m1_rad_per_s = 0.0;
  double q_l_rad = 0.0, dq_l_rad_per_s = 0.0;
  double k_Nm_per_rad = 0.0;   ///< estimated stiffness: picks the gains
  double tau_spring_Nm = 0.0;  ///< T: the spring's torque on motor 1, cancelled by feedforward
  // References: motor 1 follows r_m, the link r_l (= r_m + the deflection asked for).
  double r_m_rad = 0.0, dr_m_rad_per_s = 0.0, ddr_m_rad_per_s2 = 0.0;
  double r_l_rad = 0.0, dr_l_rad_per_s = 0.0;
};

/// Motor 1: the equilibrium. Torque = -T (the spring's pull on motor 1) + the reference's inertia and
/// damping + LQR on [q_m1 - r_m, dq_m1 - dr_m, q_l - r_l, dq_l - dr_l, integral of (q_m1 - r_m)]
/// and the torques still in flight: the gains are designed for the loop's delay
/// (control.motor1_feedback_latency_s: the feedback's age plus the transport to the drive), with the
/// torques sent in the last ceil(delay / period) cycles as states (vsa/control/gain_schedule.h).
/// The integral acts on motor 1's position, not the link's, so under a steady external torque the
/// link deflects as the physical spring does while motor 1 holds the equilibrium. Torque is limited,
/// and folds back near the speed limit; the integral does not wind up against either.
class Motor1Loop {
 public:
  explicit Motor1Loop(const ActuatorConfig& config);

  bool ok() const { return schedule_.ok(); }
  /// Forgets the integral and the torques in flight (on enabling).
  void Reset() {
    integral_rad_s_ = 0.0;
    in_flight_.fill(0.0);
  }
  /// One cycle: the torque to command.
  double Update(const Motor1Input& in, double dt_s);
  double integral_rad_s() const { return integral_rad_s_; }
  const GainSchedule& schedule() const { return schedule_; }

 private:
  GainSchedule schedule_;
  double inertia_kgm2_;
  double damping_Nms_per_rad_;
  double torque_limit_Nm_;
  double speed_limit_rad_per_s_;
  double foldback_fraction_;
  double integral_limit_Nm_;
  double integral_rad_s_ = 0.0;
  /// The last cycles' torques less their feedforward, newest first (the LQR's delay states).
  std::array<double, kMaxDelayPeriods> in_flight_{};
};

/// The torque range a motor may use at speed omega: the full +-limit below fraction * speed limit,
/// then the torque that would speed it up further folds back linearly to zero at the speed limit.
void SpeedFoldback(double torque_limit_Nm, double speed_limit_rad_per_s, double fraction,
                   double omega_rad_per_s, double* lo_Nm, double* hi_Nm);

}  // namespace vsa
