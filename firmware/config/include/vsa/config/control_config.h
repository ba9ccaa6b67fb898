// SPDX-License-Identifier: Apache-2.0
#pragma once

#include "vsa/config/field_rule.h"

namespace vsa {

/// ControlConfig::roller_servo values.
inline constexpr int kRollerServoInHost = 1;
inline constexpr int kRollerServoInDrive = 2;

/// The firmware's control cycle: rates, loops, limits, watchdogs. Defaults tuned against the
/// simulated default actuator (tests/closed_loop); cross-field rules in CheckControlConfig
/// (vsa/control/controller.h).
struct ControlConfig {
  double rate_hz = 1000.0;              ///< control cycle rate
  double telemetry_rate_hz = 1000.0;    ///< telemetry publication rate (a divisor of rate_hz)
  double command_watchdog_s = 0.5;      ///< command silence before the watchdog action
  double feedback_timeout_s = 0.003;    ///< feedback silence before a latched fault
  int watchdog_mode = 1;                ///< the Mode entered on command silence: 1 hold, 0 idle
  double drive_ready_timeout_s = 0.1;   ///< drives may report not-ready this long after enabling

  // Equilibrium (motor 1) setpoint: rate- and acceleration-limited, then smoothed.
  double equilibrium_speed_rad_per_s = 5.0;
  double equilibrium_accel_rad_per_s2 = 100.0;
  double equilibrium_smoothing_rad_per_s = 40.0;  ///< critically damped filter; bounds the jerk

  // Motor 1: LQR weights by Bryson's rule (the size of each state that costs as much as
  // lqr_torque_Nm of torque), gain-scheduled over the stiffness.
  double lqr_motor_error_rad = 0.01;
  double lqr_motor_speed_rad_per_s = 1.0;
  double lqr_link_error_rad = 0.01;
  double lqr_link_speed_rad_per_s = 1.0;
  double lqr_integral_rad_s = 0.0005;
  double lqr_torque_Nm = 2.0;
  double motor1_integral_limit_Nm = 50.0;  ///< anti-windup: bound on the integral's torque share
  double motor1_feedback_latency_s = 0.001;  ///< motor 1's loop delay the LQR is designed for: the
                                             ///< feedback's age plus the transport to the drive
                                             ///< (at most 4 periods)
  double speed_foldback_fraction = 0.98;   ///< torque folds back from this fraction of a speed limit
  double link_load_observer_hz = 20.0;     ///< bandwidth of the link's external-torque estimate;
                                           ///< 0 = off (the integral alone then takes the load)

  // Stiffness (motor 2): slew of the stiffness setpoint, then the roller's motion profile.
  double stiffness_slew_Nm_per_rad_per_s = 20000.0;
  double roller_speed_fraction = 0.97;   ///< profile speed, of motor 2's speed limit
  double roller_torque_fraction = 0.95;  ///< profile acceleration uses this fraction of motor 2's
                                         ///< torque limit, less the spring's disturbance
  double motor2_bandwidth_rad_per_s = 250.0;
  double motor2_damping_ratio = 0.8;
  int roller_servo = 2;                  ///< where motor 2's position loop closes: 1 host (torque
                                         ///< commands every cycle), 2 drive (its position mode: target,
                                         ///< velocity and torque feed-forward; gains from the bandwidth)
  double roller_delta_filter_hz = 20.0;  ///< low-pass on the deflection the inverse x_r(k, delta)
                                         ///< sees; 0 = off
  double roller_target_deadband_m = 5.0e-6;  ///< a steady stiffness's roller target moves only
                                             ///< when the wanted x_r leaves this band

  // Limits and latched faults.
  double deflection_use_fraction = 0.9;  ///< setpoints keep |delta| within this share of delta_max
  double deflection_fault_margin = 0.1;  ///< fault past (1 + margin) delta_max
  double roller_fault_margin_m = 0.001;  ///< fault with x_r this far outside its travel
  double link_fault_margin_rad = 0.1;    ///< fault with q_l this far outside its range
  double overspeed_fault_margin = 0.2;   ///< fault past (1 + margin) times a speed limit
  double sweep_period_min_s = 0.5;       ///< stiffness sweep periods accepted
  double sweep_period_max_s = 3600.0;
  double zero_rest_speed_rad_per_s = 0.05;  ///< the zero command: motor 1 and the link slower than this
  double jam_error_m = 0.001;       ///< screw jam: the roller this far behind its servo's reference,
  double jam_time_s = 0.05;         ///<   motor 2 still (below 5 % of its speed limit), this long
  // The plausibility residuals (PlausibilityMonitor, docs/design.md Plausibility).
  double reading_age_max_s = 0.0015;         ///< a fresh reading older than usual by more than this,
  double reading_age_time_s = 0.02;          ///<   this long: fault reading_age
  double encoder_noise_window_s = 0.02;      ///< the innovations' mean square over this window
  double encoder_noise_max_motor1_rad = 0.001;  ///< above: fault encoder_noise (rms, per encoder)
  double encoder_noise_max_motor2_rad = 0.0;  ///< 0: not judged (see the YAML)
  double encoder_noise_max_link_rad = 0.001;
  double torque_residual_Nm = 0.5;           ///< motor 1's residual beyond this + fraction * |T|,
  double torque_residual_fraction = 0.3;
  double torque_residual_time_s = 0.01;      ///<   this long: fault torque_residual (encoder_stuck
  double torque_residual_hz = 50.0;          ///<   with a frozen reading); its low-pass
  double encoder_stuck_time_s = 0.01;        ///< a reading unchanged this long counts as frozen
  double stiffness_min_torque_Nm = 2.0;      ///< the stiffness ratio judged only where |T| >= this
  double stiffness_ratio_tau_s = 0.05;       ///< its low-pass time constant
  double stiffness_margin = 0.06;            ///< |ratio - 1| beyond this for stiffness_time_s:
  double stiffness_time_s = 0.05;            ///<   fault stiffness_mismatch (while armed)
  int stiffness_check_nominal_table = 0;     ///< 1: armed on the nominal table too; 0: only on an identified one

  template <typename V> void Visit(V& v) {
    v.Field("rate_hz", &rate_hz, FieldRule::kPositive);
    v.Field("telemetry_rate_hz", &telemetry_rate_hz, FieldRule::kPositive);
    v.Field("command_watchdog_s", &command_watchdog_s, FieldRule::kPositive);
    v.Field("feedback_timeout_s", &feedback_timeout_s, FieldRule::kPositive);
    v.Field("watchdog_mode", &watchdog_mode, FieldRule::kNonNegative);
    v.Field("drive_ready_timeout_s", &drive_ready_timeout_s, FieldRule::kNonNegative);
    v.Field("equilibrium_speed_rad_per_s", &equilibrium_speed_rad_per_s, FieldRule::kPositive);
    v.Field("equilibrium_accel_rad_per_s2", &equilibrium_accel_rad_per_s2, FieldRule::kPositive);
    v.Field("equilibrium_smoothing_rad_per_s", &equilibrium_smoothing_rad_per_s, FieldRule::kNonNegative);
    v.Field("lqr_motor_error_rad", &lqr_motor_error_rad, FieldRule::kPositive);
    v.Field("lqr_motor_speed_rad_per_s", &lqr_motor_speed_rad_per_s, FieldRule::kPositive);
    v.Field("lqr_link_error_rad", &lqr_link_error_rad, FieldRule::kPositive);
    v.Field("lqr_link_speed_rad_per_s", &lqr_link_speed_rad_per_s, FieldRule::kPositive);
    v.Field("lqr_integral_rad_s", &lqr_integral_rad_s, FieldRule::kPositive);
    v.Field("lqr_torque_Nm", &lqr_torque_Nm, FieldRule::kPositive);
    v.Field("motor1_integral_limit_Nm", &motor1_integral_limit_Nm, FieldRule::kNonNegative);
    v.Field("motor1_feedback_latency_s", &motor1_feedback_latency_s, FieldRule::kNonNegative);
    v.Field("speed_foldback_fraction", &speed_foldback_fraction, FieldRule::kFraction);
    v.Field("link_load_observer_hz", &link_load_observer_hz, FieldRule::kNonNegative);
    v.Field("stiffness_slew_Nm_per_rad_per_s", &stiffness_slew_Nm_per_rad_per_s, FieldRule::kPositive);
    v.Field("roller_speed_fraction", &roller_speed_fraction, FieldRule::kFraction);
    v.Field("roller_torque_fraction", &roller_torque_fraction, FieldRule::kFraction);
    v.Field("motor2_bandwidth_rad_per_s", &motor2_bandwidth_rad_per_s, FieldRule::kPositive);
    v.Field("motor2_damping_ratio", &motor2_damping_ratio, FieldRule::kPositive);
    v.Field("roller_servo", &roller_servo, FieldRule::kCount);
    v.Field("roller_delta_filter_hz", &roller_delta_filter_hz, FieldRule::kNonNegative);
    v.Field("roller_target_deadband_m", &roller_target_deadband_m, FieldRule::kNonNegative);
    v.Field("deflection_use_fraction", &deflection_use_fraction, FieldRule::kFraction);
    v.Field("deflection_fault_margin", &deflection_fault_margin, FieldRule::kNonNegative);
    v.Field("roller_fault_margin_m", &roller_fault_margin_m, FieldRule::kNonNegative);
    v.Field("link_fault_margin_rad", &link_fault_margin_rad, FieldRule::kNonNegative);
    v.Field("overspeed_fault_margin", &overspeed_fault_margin, FieldRule::kNonNegative);
    v.Field("sweep_period_min_s", &sweep_period_min_s, FieldRule::kPositive);
    v.Field("sweep_period_max_s", &sweep_period_max_s, FieldRule::kPositive);
    v.Field("zero_rest_speed_rad_per_s", &zero_rest_speed_rad_per_s, FieldRule::kPositive);
    v.Field("jam_error_m", &jam_error_m, FieldRule::kPositive);
    v.Field("jam_time_s", &jam_time_s, FieldRule::kPositive);
    v.Field("reading_age_max_s", &reading_age_max_s, FieldRule::kPositive);
    v.Field("reading_age_time_s", &reading_age_time_s, FieldRule::kPositive);
    v.Field("encoder_noise_window_s", &encoder_noise_window_s, FieldRule::kPositive);
    v.Field("encoder_noise_max_motor1_rad", &encoder_noise_max_motor1_rad, FieldRule::kPositive);
    v.Field("encoder_noise_max_motor2_rad", &encoder_noise_max_motor2_rad, FieldRule::kNonNegative);
    v.Field("encoder_noise_max_link_rad", &encoder_noise_max_link_rad, FieldRule::kPositive);
    v.Field("torque_residual_Nm", &torque_residual_Nm, FieldRule::kPositive);
    v.Field("torque_residual_fraction", &torque_residual_fraction, FieldRule::kNonNegative);
    v.Field("torque_residual_time_s", &torque_residual_time_s, FieldRule::kPositive);
    v.Field("torque_residual_hz", &torque_residual_hz, FieldRule::kPositive);
    v.Field("encoder_stuck_time_s", &encoder_stuck_time_s, FieldRule::kPositive);
    v.Field("stiffness_min_torque_Nm", &stiffness_min_torque_Nm, FieldRule::kPositive);
    v.Field("stiffness_ratio_tau_s", &stiffness_ratio_tau_s, FieldRule::kPositive);
    v.Field("stiffness_margin", &stiffness_margin, FieldRule::kPositive);
    v.Field("stiffness_time_s", &stiffness_time_s, FieldRule::kPositive);
    v.Field("stiffness_check_nominal_table", &stiffness_check_nominal_table, FieldRule::kNonNegative);
  }
};

}  // namespace vsa
