// SPDX-License-Identifier: Apache-2.0
// The cycle: construction, Update, estimation, faults, loops and energy.
#include "vsa/control/controller.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace vsa {
namespace {
// Homing's back-off is over when motor 2 moves slower than this fraction of the approach speed.
constexpr double kHomingRestFraction = 0.002;
// A jam: motor 2 slower than this fraction of its speed limit while the roller lags its reference.
constexpr double kJamStillFraction = 0.05;
}  // namespace

ConfigError CheckControlConfig(const ActuatorConfig& c) {
  const ConfigError actuator = CheckConsistency(c);
  if (!actuator.ok()) return actuator;
  const ControlConfig& k = c.control;
  if (k.watchdog_mode != static_cast<int>(Mode::kIdle) && k.watchdog_mode != static_cast<int>(Mode::kHold)) {
    return {"control.watchdog_mode", "must be 1 (hold) or 0 (idle)"};
  }
  if (k.sweep_period_min_s >= k.sweep_period_max_s) {
    return {"control.sweep_period_min_s", "must be < sweep_period_max_s"};
  }
  if (DelayStates(k.motor1_feedback_latency_s, 1.0 / k.rate_hz) < 0) {
    return {"control.motor1_feedback_latency_s", "must be at most 4 control periods (4 / rate_hz)"};
  }
  if (k.stiffness_check_nominal_table != 0 && k.stiffness_check_nominal_table != 1) {
    return {"control.stiffness_check_nominal_table", "must be 1 (the nominal table trusted) or 0 (only an identified one)"};
  }
  if (k.feedback_timeout_s * k.rate_hz < 1.0 - 1e-9) {
    return {"control.feedback_timeout_s", "must be at least one period, 1 / rate_hz"};
  }
  return {};
}

namespace {

PlausibilityLimits PlausibilityLimitsFor(const ActuatorConfig& config) {
  const ControlConfig& c = config.control;
  PlausibilityLimits l;
  l.period_s = 1.0 / c.rate_hz;
  l.age_max_s = c.reading_age_max_s;
  l.age_time_s = c.reading_age_time_s;
  l.noise_window_s = c.encoder_noise_window_s;
  l.noise_max_rad[0] = c.encoder_noise_max_motor1_rad;
  l.noise_max_rad[1] = c.encoder_noise_max_motor2_rad;
  l.noise_max_rad[2] = c.encoder_noise_max_link_rad;
  l.residual_Nm = c.torque_residual_Nm;
  l.residual_fraction = c.torque_residual_fraction;
  l.residual_time_s = c.torque_residual_time_s;
  l.residual_hz = c.torque_residual_hz;
  l.stuck_time_s = c.encoder_stuck_time_s;
  l.motor1_inertia_kgm2 = config.motor1.inertia_kgm2;
  l.motor1_damping_Nms_per_rad = config.motor1.damping_Nms_per_rad;
  l.stiffness_min_torque_Nm = c.stiffness_min_torque_Nm;
  l.stiffness_tau_s = c.stiffness_ratio_tau_s;
  l.stiffness_margin = c.stiffness_margin;
  l.stiffness_time_s = c.stiffness_time_s;
  return l;
}

}  // namespace

Controller::Controller(const ActuatorConfig& config, const SpringModel& spring)
    : config_(config),
      spring_(spring),
      config_ok_(CheckControlConfig(config).ok()),
      nominal_period_s_(1.0 / config.control.rate_hz),
      rad_per_m_(2.0 * std::numbers::pi / config.ball_screw.lead_m_per_rev),
      deflection_limit_(spring, config.spring.x_r_min_m, config.spring.x_r_max_m,
                        config.control.deflection_use_fraction),
      motor1_(config),
      load_observer_(config.link.inertia_kgm2, config.link.damping_Nms_per_rad,
                     config.control.link_load_observer_hz),
      roller_(config),
      roller_target_(config.control.roller_delta_filter_hz, config.control.roller_target_deadband_m),
      monitor_(config.control.feedback_timeout_s, config.control.drive_ready_timeout_s),
      energy1_(config.motor1.torque_constant_Nm_per_A, config.motor1.winding_resistance_Ohm),
      energy2_(config.motor2.torque_constant_Nm_per_A, config.motor2.winding_resistance_Ohm),
      homing_(config),
      jam_(config.control.jam_error_m, config.control.jam_time_s,
           kJamStillFraction * config.motor2.speed_limit_rad_per_s),
      plausibility_(PlausibilityLimitsFor(config)),
      backoff_rest_(config.homing.stall_time_s, kHomingRestFraction * config.homing.speed_m_per_s * rad_per_m_) {
  config_ok_ = config_ok_ && motor1_.ok();
  if (!config_ok_) status_.faults |= kFaultConfig;
  status_.homed = config.homing.required == 0;
  status_.screw_offset_m = config.ball_screw.home_offset_m;
  SetSpringTableIdentified(false);
}

void Controller::SetSpringTableIdentified(bool identified) {
  status_.stiffness_check_armed = identified || config_.control.stiffness_check_nominal_table != 0;
}

bool Controller::SetCalibration(const Calibration& c) {
  if (status_.cycle != 0) return false;
  status_.motor1_zero_rad = c.motor1_zero_rad;
  status_.link_zero_rad = c.link_zero_rad;
  if (c.screw_homed && config_.homing.required == 0) status_.screw_offset_m = c.screw_offset_m;
  return true;
}

MotorCommand Controller::Update(const Feedback& feedback, double dt_s) {
  ++status_.cycle;
  // A period that is not a number is replaced by the nominal one; a long one (an overrun) counts in
  // full for the timeouts but the loops integrate at most four nominal periods of it.
  const bool good_period = std::isfinite(dt_s) && dt_s > 0.0;
  if (!good_period) ++status_.bad_periods;
  const double period_s = good_period ? dt_s : nominal_period_s_;
  const double loop_dt_s = std::min(period_s, 4.0 * nominal_period_s_);
  status_.period_s = period_s;

  const FeedbackCheck check = monitor_.Check(feedback, period_s, status_.enabled);
  if (!check.fresh) ++status_.stale_feedback_cycles;
  status_.health = feedback.health;
  for (int i = 0; i < 3; ++i) status_.drive_error[i] |= feedback.drive_error[i];
  if (check.finite) {
    Estimate(feedback);
    load_observer_.Update(status_.tau_spring_Nm, status_.dq_l_rad_per_s, loop_dt_s);
    status_.tau_ext_Nm = load_observer_.torque_Nm();
    MeterEnergy(period_s);  // the torque was applied for the whole period, however long
    status_.faults |= PlausibilityFaults(feedback, check, period_s);
  }
  status_.faults |= check.faults | (have_estimate_ ? LimitFaults() : 0u) | (config_ok_ ? std::uint32_t{0} : std::uint32_t{kFaultConfig});
  if (status_.faults != 0 && status_.mode != Mode::kIdle) Enter(Mode::kIdle);
  if (config_.homing.at_startup != 0 && !startup_homing_done_ && have_estimate_ && status_.faults == 0 &&
      status_.mode == Mode::kIdle) {
    startup_homing_done_ = true;
    StartHoming();
  }
  RunWatchdog(period_s);

  MotorCommand out;  // idle: zero torque, disabled
  if (status_.mode == Mode::kHome) {
    out = RunHoming(loop_dt_s);
  } else if (status_.mode != Mode::kIdle) {
    ShapeSetpoints(loop_dt_s);
    out = RunLoops(loop_dt_s);
  }
  applied_torque1_Nm_ = out.motor1_torque_Nm;
  applied_torque2_Nm_ = out.motor2_torque_Nm;
  status_.enabled = out.enable;
  status_.motor1_torque_Nm = out.motor1_torque_Nm;
  status_.motor2_torque_Nm = out.motor2_torque_Nm;
  return out;
}

void Controller::Estimate(const Feedback& fb) {
  ControllerStatus& s = status_;
  raw_q_m1_rad_ = fb.motor1.position_rad;
  raw_q_l_rad_ = fb.link.position_rad;
  s.q_m1_rad = fb.motor1.position_rad - s.motor1_zero_rad;
  s.dq_m1_rad_per_s = fb.motor1.velocity_rad_per_s;
  s.q_m2_rad = fb.motor2.position_rad;
  s.dq_m2_rad_per_s = fb.motor2.velocity_rad_per_s;
  s.q_l_rad = fb.link.position_rad - s.link_zero_rad;
  s.dq_l_rad_per_s = fb.link.velocity_rad_per_s;
  s.delta_rad = s.q_l_rad - s.q_m1_rad;
  s.x_r_m = s.q_m2_rad / rad_per_m_ + s.screw_offset_m;
  if (!have_estimate_) {
    prev_dq_m1_ = s.dq_m1_rad_per_s;
    prev_dq_m2_ = s.dq_m2_rad_per_s;
  }
  have_estimate_ = true;

  // The spring model answers only inside its domain: evaluate at the nearest point of it (the
  // roller inside its travel, |delta| inside the stress limit) so the loops always have an estimate;
  // being outside is the limit checks' business.
  // Not homed, the roller may stand anywhere: the limits take it at its stiffest.
  const double x_r = s.homed ? std::clamp(s.x_r_m, config_.spring.x_r_min_m, config_.spring.x_r_max_m)
                             : config_.spring.x_r_min_m;
  s.delta_max_rad = spring_.DeltaMax(x_r);
  const double reach = 0.999 * s.delta_max_rad;
  const double delta = std::clamp(s.delta_rad, -reach, reach);
  const SpringState state = spring_.Evaluate(delta, x_r);
  if (state.valid) {
    // Beyond the reach, extend T linearly with the last stiffness: the feedforward keeps up.
    s.tau_spring_Nm = state.tau_Nm + state.k_Nm_per_rad * (s.delta_rad - delta);
    s.k_Nm_per_rad = state.k_Nm_per_rad;
    s.tau_d_Nm = state.tau_d_Nm;
  }
  s.x_r_lo_m = std::max(deflection_limit_.RollerMin_m(s.delta_rad), config_.spring.x_r_min_m);
  const double x_r_lo = std::min(s.x_r_lo_m, config_.spring.x_r_max_m);
  const double soft_reach = 0.999 * spring_.DeltaMax(config_.spring.x_r_max_m);
  const double stiff_reach = deflection_limit_.UsableDeflection_rad(x_r_lo);
  const SpringState soft =
      spring_.Evaluate(std::clamp(s.delta_rad, -soft_reach, soft_reach), config_.spring.x_r_max_m);
  const SpringState stiff = spring_.Evaluate(std::clamp(s.delta_rad, -stiff_reach, stiff_reach), x_r_lo);
  if (soft.valid) s.k_lo_Nm_per_rad = soft.k_Nm_per_rad;
  if (stiff.valid) s.k_hi_Nm_per_rad = stiff.k_Nm_per_rad;
  s.k_hi_Nm_per_rad = std::max(s.k_hi_Nm_per_rad, s.k_lo_Nm_per_rad);
}

// The sensors doubted (docs/design.md, Plausibility). Motor 1's equation is judged only where the
// model's T is meant: homed and zeroed (no fault latched), both drives in closed loop, in a mode
// that runs the loops (homing moves the roller the table is read at).
std::uint32_t Controller::PlausibilityFaults(const Feedback& fb, const FeedbackCheck& check, double period_s) {
  ControllerStatus& s = status_;
  PlausibilityInput in;
  in.period_s = period_s;
  in.fresh = check.fresh;
  in.skipped = fb.readings_skipped;
  in.utime = fb.utime;
  const AxisFeedback* axes[3] = {&fb.motor1, &fb.motor2, &fb.link};
  for (int i = 0; i < 3; ++i) {
    in.q_rad[i] = axes[i]->position_rad;
    in.dq_rad_per_s[i] = axes[i]->velocity_rad_per_s;
  }
  in.motor1_torque_Nm = fb.motor1_torque_Nm;
  in.tau_spring_Nm = s.tau_spring_Nm;
  in.judge_torque = s.homed && s.faults == 0 && s.enabled && (s.health & kHealthDriveNotReady) == 0 &&
                    s.mode != Mode::kIdle && s.mode != Mode::kHome;
  in.stiffness_armed = s.stiffness_check_armed;
  const std::uint32_t faults = plausibility_.Update(in);
  s.reading_age_s = plausibility_.age_excess_s();
  for (int i = 0; i < 3; ++i) s.encoder_noise_rad[i] = plausibility_.noise_rms_rad(i);
  s.torque_residual_Nm = plausibility_.residual_Nm();
  s.suspect_shaft = plausibility_.suspect_shaft();
  s.stiffness_ratio = plausibility_.stiffness_ratio();
  s.stiffness_estimate_Nm_per_rad = s.stiffness_ratio * s.k_Nm_per_rad;
  s.stiffness_judged = plausibility_.stiffness_judged();
  // After a fault the drives are off and the actuator may hit its stops: the first fault names
  // the cause, what the sensors see after it is its consequence (also in the cycle a drive's
  // error or a lost feedback first shows: the stall that tripped a drive's watchdog moved it).
  return (s.faults | check.faults) == 0 ? faults : 0u;
}

std::uint32_t Controller::LimitFaults() const {
  const ControllerStatus& s = status_;
  const ControlConfig& c = config_.control;
  std::uint32_t faults = 0;
  if (std::fabs(s.delta_rad) > (1.0 + c.deflection_fault_margin) * s.delta_max_rad) {
    faults |= kFaultDeflectionLimit;
  }
  if (s.homed && (s.x_r_m < config_.spring.x_r_min_m - c.roller_fault_margin_m ||
                  s.x_r_m > config_.spring.x_r_max_m + c.roller_fault_margin_m)) {
    faults |= kFaultRollerTravel;
  }
  if (s.q_l_rad < config_.link.position_min_rad - c.link_fault_margin_rad ||
      s.q_l_rad > config_.link.position_max_rad + c.link_fault_margin_rad) {
    faults |= kFaultLinkRange;
  }
  const double over = 1.0 + c.overspeed_fault_margin;
  if (std::fabs(s.dq_m1_rad_per_s) > over * config_.motor1.speed_limit_rad_per_s ||
      std::fabs(s.dq_m2_rad_per_s) > over * config_.motor2.speed_limit_rad_per_s) {
    faults |= kFaultOverspeed;
  }
  return faults;
}

MotorCommand Controller::RunLoops(double dt_s) {
  ControllerStatus& s = status_;
  Motor1Input in;
  in.q_m1_rad = s.q_m1_rad;
  in.dq_m1_rad_per_s = s.dq_m1_rad_per_s;
  in.q_l_rad = s.q_l_rad;
  in.dq_l_rad_per_s = s.dq_l_rad_per_s;
  in.k_Nm_per_rad = s.k_Nm_per_rad;
  in.tau_spring_Nm = s.tau_spring_Nm;
  // Motor 1 follows r - delta_accel (it leads the link by what accelerating the link takes); the
  // link follows r, displaced by what the external load deflects the spring. In torque mode r
  // itself sits the torque's deflection behind the link.
  const double r = equilibrium_.position();
  const double dr = equilibrium_.velocity();
  in.r_m_rad = r - delta_accel_rad_;
  in.dr_m_rad_per_s = dr;
  in.ddr_m_rad_per_s2 = equilibrium_.acceleration();
  in.r_l_rad = r + (s.k_Nm_per_rad > 0.0 ? s.tau_ext_Nm / s.k_Nm_per_rad : 0.0);
  in.dr_l_rad_per_s = dr;
  if (s.mode == Mode::kTorque) {
    // The link is held by what it pushes on: no link position error, only its motion is damped.
    in.r_l_rad = s.q_l_rad;
    in.dr_l_rad_per_s = 0.0;
  }

  MotorCommand out;
  out.enable = true;
  out.motor1_torque_Nm = motor1_.Update(in, dt_s);
  DriveRoller(s.x_r_ref_m, dt_s, &out);
  // Judged only with the drives in closed loop: a drive not (yet) running does not move either,
  // and that is the bus fault's (drive_ready_timeout_s) to say.
  if ((s.health & kHealthDriveNotReady) != 0) {
    jam_.Reset();
  } else if (jam_.Update((roller_.reference_rad() - s.q_m2_rad) / rad_per_m_, s.q_m2_rad, dt_s)) {
    // The screw does not follow its servo (docs/design.md, Plausibility): drives off.
    status_.faults |= kFaultScrewJam;
    Enter(Mode::kIdle);
    return MotorCommand{};
  }
  if (!std::isfinite(out.motor1_torque_Nm) || !std::isfinite(out.motor2_torque_Nm)) {
    // Cannot happen with finite feedback and a valid config; never let it reach the drives.
    status_.faults |= kFaultBadFeedback;
    Enter(Mode::kIdle);
    return MotorCommand{};
  }
  return out;
}

// Motor 2 towards the roller position x_r_target_m, by the roller servo in its configured place.
// Returns the shaft angle it drives to.
double Controller::DriveRoller(double x_r_target_m, double dt_s, MotorCommand* out) {
  const ControllerStatus& s = status_;
  const double q_m2_target = (x_r_target_m - s.screw_offset_m) * rad_per_m_;
  // The bent leaves push the rollers towards +x_r: the screw back-drives motor 2 along +q_m2.
  const double tau_back = config_.ball_screw.efficiency * s.tau_d_Nm;
  out->motor2_torque_Nm = roller_.Update(q_m2_target, s.q_m2_rad, s.dq_m2_rad_per_s, tau_back, dt_s);
  if (config_.control.roller_servo == kRollerServoInDrive) {
    // The drive closes the roller loop on the profile, with the model's torque as feed-forward.
    out->motor2_mode = Motor2Mode::kPosition;
    out->motor2_pos_rad = roller_.reference_rad();
    out->motor2_vel_ff_rad_per_s = roller_.reference_speed_rad_per_s();
    out->motor2_torque_Nm = roller_.feedforward_Nm();
  }
  return q_m2_target;
}

// Homing (docs/design.md, Homing): motor 1 at zero torque (the spring unloaded, the link free),
// motor 2 in its torque mode toward the stop; then the offset, and the roller servo backs off.
void Controller::StartHoming() {
  homing_return_ = status_.mode == Mode::kIdle ? Mode::kIdle : Mode::kHold;
  Enter(Mode::kHome);
  status_.homed = false;
  status_.homing_phase = HomingPhase::kApproach;
  homing_s_ = 0.0;
  backoff_rest_.Reset();
  homing_.Start(status_.q_m2_rad);
}

MotorCommand Controller::RunHoming(double dt_s) {
  ControllerStatus& s = status_;
  homing_s_ += dt_s;
  MotorCommand out;
  out.enable = true;
  if (homing_s_ > config_.homing.timeout_s) {
    EndHoming(false);
    return MotorCommand{};
  }
  if (s.homing_phase == HomingPhase::kApproach) {
    out.motor2_torque_Nm = homing_.Update(s.q_m2_rad, s.dq_m2_rad_per_s, dt_s);
    if (homing_.overran()) {
      EndHoming(false);
      return MotorCommand{};
    }
    if (!homing_.found()) return out;
    // The stop: the offset puts it at homing.stop_x_r_m; the roller servo takes over from here.
    s.screw_offset_m = homing_.offset_m();
    s.x_r_m = s.q_m2_rad / rad_per_m_ + s.screw_offset_m;
    s.homing_phase = HomingPhase::kBackoff;
    backoff_x_r_m_ = config_.homing.stop_x_r_m - config_.homing.direction * config_.homing.backoff_m;
    roller_.Reset(s.q_m2_rad);
  }
  s.x_r_ref_m = backoff_x_r_m_;
  const double q_m2_target = DriveRoller(backoff_x_r_m_, dt_s, &out);
  // Backed off: the profile has arrived and the roller is there, at rest for homing.stall_time_s
  // judged by the angle it moved in that window (the velocity estimate is too noisy for a speed
  // this low): the drives may go idle only once motor 2 has stopped, or the screw coasts on.
  const bool arrived = roller_.reference_rad() == q_m2_target && roller_.reference_speed_rad_per_s() == 0.0;
  if (!backoff_rest_.Update(arrived && std::fabs(s.x_r_m - backoff_x_r_m_) < 2.0e-5, s.q_m2_rad, dt_s)) {
    return out;
  }
  EndHoming(true);
  if (s.mode == Mode::kIdle) return MotorCommand{};
  return out;
}

void Controller::EndHoming(bool homed) {
  ControllerStatus& s = status_;
  s.homed = homed;
  s.homing_phase = homed ? HomingPhase::kNone : HomingPhase::kFailed;
  if (!homed) {
    s.faults |= kFaultHoming;
    Enter(Mode::kIdle);
    return;
  }
  ++s.calibrations;
  // Ending as if enabled anew: every setpoint from where the actuator now is.
  Enter(Mode::kIdle);
  if (homing_return_ != Mode::kIdle) Enter(homing_return_);
}

void Controller::MeterEnergy(double dt_s) {
  ControllerStatus& s = status_;
  energy1_.Add(applied_torque1_Nm_, 0.5 * (prev_dq_m1_ + s.dq_m1_rad_per_s), dt_s);
  energy2_.Add(applied_torque2_Nm_, 0.5 * (prev_dq_m2_ + s.dq_m2_rad_per_s), dt_s);
  prev_dq_m1_ = s.dq_m1_rad_per_s;
  prev_dq_m2_ = s.dq_m2_rad_per_s;
  const MotorEnergy& e1 = energy1_.energy();
  const MotorEnergy& e2 = energy2_.energy();
  s.motor1_power_W = e1.power_W;
  s.motor1_electrical_W = e1.electrical_W;
  s.motor1_work_J = e1.work_J;
  s.motor1_energy_J = e1.energy_J;
  s.motor1_drawn_J = e1.drawn_J;
  s.motor2_power_W = e2.power_W;
  s.motor2_electrical_W = e2.electrical_W;
  s.motor2_work_J = e2.work_J;
  s.motor2_energy_J = e2.energy_J;
  s.motor2_drawn_J = e2.drawn_J;
}

}  // namespace vsa
