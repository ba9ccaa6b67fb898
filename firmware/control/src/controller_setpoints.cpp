// SPDX-License-Identifier: Apache-2.0
// Mode logic and setpoint shaping: what the loops are asked to follow.
#include <algorithm>
#include <cmath>
#include <numbers>

#include "vsa/control/command_limits.h"
#include "vsa/control/controller.h"

namespace vsa {

void Controller::Enter(Mode mode) {
  const Mode from = status_.mode;
  status_.mode = mode;
  jam_.Reset();
  // Leaving homing before it ended (idle, a fault) leaves the screw not homed.
  if (from == Mode::kHome && mode != Mode::kHome && status_.homing_phase != HomingPhase::kFailed) {
    status_.homing_phase = HomingPhase::kNone;
  }
  if (mode == Mode::kIdle) {
    delta_torque_rad_ = 0.0;
    delta_accel_rad_ = 0.0;
    return;
  }
  if (from == Mode::kIdle) {
    // Enabling: every setpoint starts where the actuator is, at rest.
    equilibrium_.Reset(status_.q_m1_rad);
    double k = status_.k_Nm_per_rad;
    ClampStiffness(&k);
    status_.stiffness_ref_Nm_per_rad = k;
    status_.x_r_ref_m = std::clamp(status_.x_r_m, config_.spring.x_r_min_m, config_.spring.x_r_max_m);
    roller_.Reset(status_.q_m2_rad);
    roller_target_.Reset(status_.delta_rad, status_.x_r_ref_m);
    motor1_.Reset();
    delta_torque_rad_ = 0.0;
    delta_accel_rad_ = 0.0;
  }
  const double rest = equilibrium_.StoppingPoint(config_.control.equilibrium_accel_rad_per_s2);
  if (mode == Mode::kHold) {
    equilibrium_target_rad_ = rest;
    stiffness_target_ = status_.stiffness_ref_Nm_per_rad;
  } else if (mode == Mode::kSweep && from != Mode::kSweep) {
    // A sweep command repeated (as a heartbeat) or retuned keeps the sweep going.
    equilibrium_target_rad_ = rest;
    sweep_phase_s_ = 0.0;
  }
  if (mode != Mode::kTorque) delta_torque_rad_ = 0.0;
}

void Controller::RunWatchdog(double dt_s) {
  // Homing is one procedure with its own timeout: command silence does not interrupt it.
  if (status_.mode == Mode::kIdle || status_.mode == Mode::kHome) {
    silence_s_ = 0.0;
    return;
  }
  silence_s_ += dt_s;
  if (status_.watchdog_tripped || silence_s_ <= config_.control.command_watchdog_s) return;
  status_.watchdog_tripped = true;
  const auto action = static_cast<Mode>(config_.control.watchdog_mode);
  if (status_.mode != action) Enter(action);
}

void Controller::ClampStiffness(double* k) const {
  *k = std::clamp(*k, status_.k_lo_Nm_per_rad, status_.k_hi_Nm_per_rad);
}

double Controller::SweepStiffness() const {
  // Geometric in k (the roller moves roughly evenly: x_r ~ k^(-1/3)), cosine in time.
  const double s = 0.5 * (1.0 - std::cos(2.0 * std::numbers::pi * sweep_phase_s_ / sweep_period_s_));
  return sweep_k_min_ * std::pow(sweep_k_max_ / sweep_k_min_, s);
}

// The host tools' torque limit is the same function (vsa_model --command-limits).
double Controller::TorqueMax(double k_Nm_per_rad) const {
  return CommandTorqueMax(spring_, deflection_limit_, k_Nm_per_rad);
}

double Controller::TorqueMaxAt(double x_r_m) const {
  return CommandTorqueMaxAt(spring_, deflection_limit_, x_r_m);
}

double Controller::DeflectionForTorque(double torque_Nm) {
  // The link gets -T(delta): solve T(delta, x_r) = -torque by Newton from last cycle's answer,
  // within the usable deflection at the present roller position.
  const double x_r = std::clamp(status_.x_r_m, config_.spring.x_r_min_m, config_.spring.x_r_max_m);
  const double usable = deflection_limit_.UsableDeflection_rad(x_r);
  double delta = std::clamp(delta_torque_rad_, -usable, usable);
  for (int i = 0; i < 3; ++i) {
    const SpringState s = spring_.Evaluate(delta, x_r);
    if (!s.valid || !(s.k_Nm_per_rad > 0.0)) break;
    delta = std::clamp(delta - (s.tau_Nm + torque_Nm) / s.k_Nm_per_rad, -usable, usable);
  }
  return delta;
}

void Controller::ShapeSetpoints(double dt_s) {
  ControllerStatus& s = status_;
  const ControlConfig& c = config_.control;
  const SpringConfig& travel = config_.spring;

  // Stiffness: target, clamped to what the deflection allows now, slew-limited.
  double k_target = stiffness_target_;
  if (s.mode == Mode::kSweep) {
    k_target = SweepStiffness();
    sweep_phase_s_ = std::fmod(sweep_phase_s_ + dt_s, sweep_period_s_);
  }
  ClampStiffness(&k_target);
  s.stiffness_target_Nm_per_rad = k_target;
  const double k_step = c.stiffness_slew_Nm_per_rad_per_s * dt_s;
  s.stiffness_ref_Nm_per_rad =
      std::clamp(k_target, s.stiffness_ref_Nm_per_rad - k_step, s.stiffness_ref_Nm_per_rad + k_step);

  // The roller position for it at the present (low-passed) deflection; never stiffer than |delta|
  // allows. A steady stiffness keeps its roller target while the wanted position stays in the
  // deadband: encoder counts in delta must not become roller moves.
  const double delta_rad = roller_target_.FilterDeflection(s.delta_rad, dt_s);
  const SpringInverse inverse = spring_.InverseStiffness(s.stiffness_ref_Nm_per_rad, delta_rad);
  double x_r_wanted = roller_target_.target_m();
  if (inverse.valid) {
    x_r_wanted = inverse.x_r_m;
  } else if (inverse.x_r_nearest_m > 0.0) {
    x_r_wanted = inverse.x_r_nearest_m;
  }
  const double x_r_lo = std::min(std::max(travel.x_r_min_m, s.x_r_lo_m), travel.x_r_max_m);
  x_r_wanted = std::clamp(x_r_wanted, x_r_lo, travel.x_r_max_m);
  const bool steady = s.mode != Mode::kSweep && stiffness_target_ == last_stiffness_target_ &&
                      s.stiffness_ref_Nm_per_rad == k_target;
  last_stiffness_target_ = stiffness_target_;
  s.x_r_ref_m = std::clamp(roller_target_.Update(x_r_wanted, steady, dt_s), x_r_lo, travel.x_r_max_m);

  // Equilibrium: torque mode puts it the torque's deflection behind the link.
  double target = equilibrium_target_rad_;
  if (s.mode == Mode::kTorque) {
    delta_torque_rad_ = DeflectionForTorque(torque_target_Nm_);
    target = s.q_l_rad - delta_torque_rad_;
  }
  target = std::clamp(target, config_.link.position_min_rad, config_.link.position_max_rad);
  s.equilibrium_target_rad = target;
  equilibrium_.Step(target, dt_s,
                    {c.equilibrium_speed_rad_per_s, c.equilibrium_accel_rad_per_s2,
                     c.equilibrium_smoothing_rad_per_s});
  s.equilibrium_ref_rad = equilibrium_.position();

  // Accelerating the link takes a deflection: motor 1 leads by (J_l a + b_l v) / k.
  delta_accel_rad_ = 0.0;
  if (s.mode != Mode::kTorque && s.k_Nm_per_rad > 0.0) {
    delta_accel_rad_ = -(config_.link.inertia_kgm2 * equilibrium_.acceleration() +
                         config_.link.damping_Nms_per_rad * equilibrium_.velocity()) /
                       s.k_Nm_per_rad;
  }
  s.delta_ref_rad = s.mode == Mode::kTorque ? delta_torque_rad_ : delta_accel_rad_;
  s.torque_max_Nm = TorqueMaxAt(s.x_r_ref_m);
  s.torque_ref_Nm = 0.0;
  if (s.mode == Mode::kTorque) {
    const double x_r = std::clamp(s.x_r_m, travel.x_r_min_m, travel.x_r_max_m);
    const SpringState at = spring_.Evaluate(delta_torque_rad_, x_r);
    s.torque_ref_Nm = at.valid ? -at.tau_Nm : 0.0;
  }
}

}  // namespace vsa
