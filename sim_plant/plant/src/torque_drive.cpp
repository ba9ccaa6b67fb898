// SPDX-License-Identifier: Apache-2.0
#include "vsa/sim/torque_drive.h"

#include <algorithm>
#include <cmath>

namespace vsa::sim {
namespace {

// While the torque is clamped, ODrive lets the velocity integrator decay by this factor per update.
constexpr double kIntegratorDecay = 0.99;

DriveModelConfig TorqueSource(double torque_limit_Nm, double lag_s) {
  DriveModelConfig c;
  c.torque_limit_Nm = torque_limit_Nm;
  c.lag_s = lag_s;
  return c;
}

}  // namespace

TorqueDrive::TorqueDrive(double torque_limit_Nm, double lag_s) : TorqueDrive(TorqueSource(torque_limit_Nm, lag_s)) {}

TorqueDrive::TorqueDrive(const DriveModelConfig& config) : config_(config) {}

void TorqueDrive::Disarm() {
  target_Nm_ = 0.0;
  applied_Nm_ = 0.0;
  integrator_Nm_ = 0.0;
}

void TorqueDrive::Command(double torque_Nm, bool enable) {
  if (enable && !enabled_) ClearErrors();  // arming clears, as the master's Clear_Errors does
  mode_ = DriveMode::kTorque;
  enabled_ = enable && std::isfinite(torque_Nm);
  if (!active()) {
    input_torque_Nm_ = 0.0;
    Disarm();
    return;
  }
  input_torque_Nm_ = torque_Nm;
  fresh_ = true;
  // Without a velocity limit the torque limit is the whole controller: it holds at once. With one,
  // the next update (which needs the shaft's speed) sets the target.
  const bool vel_limited = std::isfinite(config_.vel_limit_rad_per_s) && config_.vel_gain_Nm_per_rad_per_s > 0.0;
  if (!vel_limited) target_Nm_ = std::clamp(torque_Nm, -config_.torque_limit_Nm, config_.torque_limit_Nm);
}

void TorqueDrive::CommandPosition(double pos_rad, double vel_ff_rad_per_s, double torque_ff_Nm, bool enable) {
  if (enable && !enabled_) ClearErrors();
  if (mode_ != DriveMode::kPosition) integrator_Nm_ = 0.0;
  mode_ = DriveMode::kPosition;
  enabled_ = enable && std::isfinite(pos_rad) && std::isfinite(vel_ff_rad_per_s) && std::isfinite(torque_ff_Nm);
  if (!active()) {
    Disarm();
    return;
  }
  fresh_ = true;
  input_pos_rad_ = pos_rad;
  input_vel_rad_per_s_ = vel_ff_rad_per_s;
  input_torque_Nm_ = torque_ff_Nm;
}

void TorqueDrive::SetLimits(double vel_limit_rad_per_s, double torque_limit_Nm) {
  if (vel_limit_rad_per_s > 0.0 && !std::isnan(vel_limit_rad_per_s)) config_.vel_limit_rad_per_s = vel_limit_rad_per_s;
  if (torque_limit_Nm > 0.0 && std::isfinite(torque_limit_Nm)) config_.torque_limit_Nm = torque_limit_Nm;
}

void TorqueDrive::SetGains(double pos_gain_per_s, double vel_gain_Nm_per_rad_per_s, double vel_integrator_gain_Nm_per_rad) {
  auto ok = [](double g) { return g >= 0.0 && std::isfinite(g); };
  if (ok(pos_gain_per_s)) config_.pos_gain_per_s = pos_gain_per_s;
  if (ok(vel_gain_Nm_per_rad_per_s)) config_.vel_gain_Nm_per_rad_per_s = vel_gain_Nm_per_rad_per_s;
  if (ok(vel_integrator_gain_Nm_per_rad)) config_.vel_integrator_gain_Nm_per_rad = vel_integrator_gain_Nm_per_rad;
}

void TorqueDrive::SetSubstep(double h_s) {
  substep_s_ = h_s;
  decay_half_ = config_.lag_s > 0.0 ? std::exp(-0.5 * h_s / config_.lag_s) : 0.0;
  decay_full_ = config_.lag_s > 0.0 ? std::exp(-h_s / config_.lag_s) : 0.0;
}

void TorqueDrive::Update(double position_rad, double velocity_rad_per_s, double dt_s) {
  const double t_lim = config_.torque_limit_Nm;
  const double v_lim = config_.vel_limit_rad_per_s;
  const double kv = config_.vel_gain_Nm_per_rad_per_s;
  if (config_.vel_limit_tolerance > 0.0 && std::isfinite(v_lim) &&
      std::abs(velocity_rad_per_s) > config_.vel_limit_tolerance * v_lim) {
    error_ |= kDriveErrorVelocityLimitViolation;
    Disarm();
    return;
  }
  double torque = 0.0;
  if (mode_ == DriveMode::kTorque) {
    torque = std::clamp(input_torque_Nm_, -t_lim, t_lim);
    if (std::isfinite(v_lim) && kv > 0.0) {
      torque = std::clamp(torque, (-v_lim - velocity_rad_per_s) * kv, (v_lim - velocity_rad_per_s) * kv);
    }
    target_Nm_ = std::clamp(torque, -t_lim, t_lim);
    return;
  }
  // Position mode: the setpoints are clamped to their limits first, as ODrive does.
  const double vel_sp = std::clamp(input_vel_rad_per_s_, -v_lim, v_lim);
  const double torque_sp = std::clamp(input_torque_Nm_, -t_lim, t_lim);
  const double vel_des = std::clamp(vel_sp + config_.pos_gain_per_s * (input_pos_rad_ - position_rad), -v_lim, v_lim);
  const double v_err = vel_des - velocity_rad_per_s;
  torque = torque_sp + kv * v_err + integrator_Nm_;
  const bool limited = torque > t_lim || torque < -t_lim;
  target_Nm_ = std::clamp(torque, -t_lim, t_lim);
  if (limited) {
    integrator_Nm_ *= kIntegratorDecay;
  } else {
    integrator_Nm_ += config_.vel_integrator_gain_Nm_per_rad * dt_s * v_err;
  }
}

DriveStages TorqueDrive::Advance(double position_rad, double velocity_rad_per_s) {
  if (active()) {
    if (!(config_.controller_rate_hz > 0.0)) {
      Update(position_rad, velocity_rad_per_s, substep_s_);
    } else if (fresh_) {
      // A new input is acted on at once (the next current measurement), then at the rate.
      since_update_s_ = 0.0;
      Update(position_rad, velocity_rad_per_s, 1.0 / config_.controller_rate_hz);
    } else {
      // The controller runs on its own clock; the substep that reaches an update runs it.
      const double period_s = 1.0 / config_.controller_rate_hz;
      since_update_s_ += substep_s_;
      if (since_update_s_ >= period_s * (1.0 - 1e-9)) {
        since_update_s_ = std::fmod(since_update_s_, period_s);
        if (since_update_s_ > period_s * (1.0 - 1e-9)) since_update_s_ = 0.0;
        Update(position_rad, velocity_rad_per_s, period_s);
      }
    }
  }
  fresh_ = false;
  // tau(s) = target + (tau(0) - target) exp(-s / lag) while the target is held.
  const double gap = applied_Nm_ - target_Nm_;
  DriveStages stages;
  stages.start_Nm = config_.lag_s > 0.0 ? applied_Nm_ : target_Nm_;
  stages.mid_Nm = target_Nm_ + gap * decay_half_;
  stages.end_Nm = target_Nm_ + gap * decay_full_;
  applied_Nm_ = stages.end_Nm;
  return stages;
}

void TorqueDrive::ClearErrors() { error_ = 0; }

void TorqueDrive::Reset() {
  enabled_ = false;
  mode_ = DriveMode::kTorque;
  input_torque_Nm_ = input_pos_rad_ = input_vel_rad_per_s_ = 0.0;
  error_ = 0;
  since_update_s_ = 0.0;
  Disarm();
}

}  // namespace vsa::sim
