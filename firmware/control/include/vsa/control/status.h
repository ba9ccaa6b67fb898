// SPDX-License-Identifier: Apache-2.0
#pragma once

#include <cstdint>

#include "vsa/control/command.h"
#include "vsa/control/homing.h"

namespace vsa {

/// Latched faults (bits of ControllerStatus::faults). Cleared only by clear_faults. While any is
/// latched the drives are disabled (MotorCommand::enable = false, zero torque) and the mode is idle.
enum FaultBit : std::uint32_t {
  kFaultFeedbackTimeout = 1u << 0,  ///< no fresh feedback for control.feedback_timeout_s
  kFaultDrive = 1u << 1,            ///< a drive reported an error (see Feedback::drive_error)
  kFaultBus = 1u << 2,              ///< bus error / drives not ready while enabled
  kFaultDeflectionLimit = 1u << 3,  ///< |delta| beyond the stress-limited deflection (with margin)
  kFaultRollerTravel = 1u << 4,     ///< roller outside its travel
  kFaultLinkRange = 1u << 5,        ///< link outside its range
  kFaultOverspeed = 1u << 6,        ///< a motor beyond its speed limit (with margin)
  kFaultBadFeedback = 1u << 7,      ///< NaN / Inf in feedback
  kFaultConfig = 1u << 8,           ///< the config was refused at construction (not clearable)
  kFaultHoming = 1u << 9,           ///< homing met no end stop within the travel, or ran out of time
  kFaultScrewJam = 1u << 10,        ///< the roller far behind its servo's reference, motor 2 still
  kFaultEncoderStuck = 1u << 11,    ///< motor 1's torque off the model with motor 1's or the link's reading frozen
  kFaultEncoderNoise = 1u << 12,    ///< an encoder's innovation against its velocity above its bound
  kFaultTorqueResidual = 1u << 13,  ///< motor 1's reported torque off what its equation with T needs
  kFaultReadingAge = 1u << 14,      ///< fresh readings older than usual for control.reading_age_time_s
  kFaultStiffnessMismatch = 1u << 15,  ///< the spring's torque off its table's by a ratio (a broken leaf)
};
/// "feedback_timeout", "drive", ... for one bit; "unknown" otherwise.
const char* FaultBitName(std::uint32_t bit);

/// Everything the core knows after a cycle; published as telemetry (decimated), field for field.
struct ControllerStatus {
  std::uint64_t cycle = 0;
  Mode mode = Mode::kIdle;
  std::uint32_t faults = 0;               ///< FaultBit, latched
  std::uint32_t health = 0;               ///< last Feedback::health
  std::uint32_t drive_error[3] = {0, 0, 0};  ///< drive error bits seen since faults were cleared
  CommandReason last_command_reason = CommandReason::kAccepted;
  std::uint32_t last_command_sequence = 0;
  std::uint32_t commands_refused = 0;
  bool watchdog_tripped = false;          ///< command silence: acting per config (hold)

  // Estimates from feedback and the spring table.
  double q_m1_rad = 0.0, dq_m1_rad_per_s = 0.0;
  double q_m2_rad = 0.0, dq_m2_rad_per_s = 0.0;
  double q_l_rad = 0.0, dq_l_rad_per_s = 0.0;
  double delta_rad = 0.0;                 ///< q_l - q_m1
  double x_r_m = 0.0;                     ///< roller position
  double k_Nm_per_rad = 0.0;              ///< estimated stiffness
  double tau_spring_Nm = 0.0;             ///< T(delta, x_r): the spring's torque on motor 1 (link gets -T)
  double tau_d_Nm = 0.0;                  ///< disturbance torque on motor 2
  double delta_max_rad = 0.0;             ///< stress-limited deflection at x_r

  // Setpoints after shaping.
  double equilibrium_ref_rad = 0.0;
  double stiffness_ref_Nm_per_rad = 0.0;  ///< commanded (after clamping and slew limiting)
  double x_r_ref_m = 0.0;                 ///< from the inverse table
  double torque_ref_Nm = 0.0;

  // Outputs and energy.
  double motor1_torque_Nm = 0.0, motor2_torque_Nm = 0.0;
  double motor1_power_W = 0.0, motor2_power_W = 0.0;                  ///< mechanical, tau * omega
  double motor1_electrical_W = 0.0, motor2_electrical_W = 0.0;        ///< + (tau/K_t)^2 R
  double motor1_work_J = 0.0, motor2_work_J = 0.0;                    ///< integrated mechanical
  double motor1_energy_J = 0.0, motor2_energy_J = 0.0;                ///< integrated electrical

  // Added after the first contract (appended; nothing above renamed).
  bool enabled = false;                   ///< the drives are commanded on
  std::uint32_t commands_accepted = 0;    ///< accepted, clamped or not
  std::uint32_t commands_clamped = 0;     ///< accepted with a field clamped
  std::uint64_t last_command_utime = 0;   ///< receiver's clock (Submit's now_us) of the last command
  double period_s = 0.0;                  ///< the period this cycle ran with
  std::uint32_t bad_periods = 0;          ///< periods passed in that were not finite or not > 0
  std::uint32_t stale_feedback_cycles = 0;///< cycles without fresh feedback (cumulative)
  double equilibrium_target_rad = 0.0;    ///< where the equilibrium setpoint is heading
  double stiffness_target_Nm_per_rad = 0.0;  ///< where the stiffness setpoint is heading
  double delta_ref_rad = 0.0;             ///< deflection motor 1 is asked for (torque mode, accel.)
  double x_r_lo_m = 0.0;                  ///< stiffest roller position the current |delta| allows
  double k_lo_Nm_per_rad = 0.0;           ///< achievable stiffness range at the current deflection
  double k_hi_Nm_per_rad = 0.0;
  double torque_max_Nm = 0.0;             ///< |torque| kTorque may ask for at stiffness_ref
  double tau_ext_Nm = 0.0;                ///< estimated external torque on the link (LinkLoadObserver)
  double motor1_drawn_J = 0.0, motor2_drawn_J = 0.0;  ///< integral of max(electrical, 0)
  bool homed = false;                     ///< the ball screw's zero is known (homed, or homing.required 0)
  HomingPhase homing_phase = HomingPhase::kNone;
  double screw_offset_m = 0.0;            ///< x_r at q_m2 = 0 in use: ball_screw.home_offset_m or homed
  double motor1_zero_rad = 0.0;           ///< encoder zeros (the zero command): subtracted from the
  double link_zero_rad = 0.0;             ///< raw readings before anything else sees them
  std::uint32_t calibrations = 0;         ///< zero commands taken and homings ended (the app keeps each)
  // The plausibility residuals (PlausibilityMonitor) and the shaft a sensor fault names.
  double reading_age_s = 0.0;             ///< how much older than usual the reading is
  double encoder_noise_rad[3] = {0.0, 0.0, 0.0};  ///< rms innovation: motor1, motor2, link
  double torque_residual_Nm = 0.0;        ///< motor 1's equation's residual (low-passed)
  std::int32_t suspect_shaft = -1;        ///< encoder_stuck / encoder_noise: 0 motor1, 1 motor2, 2 link
  // The online stiffness (PlausibilityMonitor): the spring's torque from motor 1's equation over
  // the table's T, low-passed; judged only where |T| >= control.stiffness_min_torque_Nm.
  double stiffness_ratio = 1.0;           ///< measured / table (1 until judged, held while not)
  double stiffness_estimate_Nm_per_rad = 0.0;  ///< stiffness_ratio * k_Nm_per_rad
  bool stiffness_judged = false;          ///< the ratio was judged this cycle
  bool stiffness_check_armed = false;     ///< stiffness_mismatch can latch (table identified, or trusted)

  /// Every field once, in declaration order: `v.Field("name", &member)`. One list for every
  /// walker: the LCM telemetry translators (firmware/app/lcm), the tests that check each field
  /// crosses the wire, printers. A new field goes here too, and into telemetry_t.lcm by the same
  /// name (a test compares the two lists).
  template <typename V> void Visit(V& v) {
    v.Field("cycle", &cycle);
    v.Field("mode", &mode);
    v.Field("faults", &faults);
    v.Field("health", &health);
    v.Field("drive_error", &drive_error);
    v.Field("last_command_reason", &last_command_reason);
    v.Field("last_command_sequence", &last_command_sequence);
    v.Field("commands_refused", &commands_refused);
    v.Field("watchdog_tripped", &watchdog_tripped);
    v.Field("q_m1_rad", &q_m1_rad);
    v.Field("dq_m1_rad_per_s", &dq_m1_rad_per_s);
    v.Field("q_m2_rad", &q_m2_rad);
    v.Field("dq_m2_rad_per_s", &dq_m2_rad_per_s);
    v.Field("q_l_rad", &q_l_rad);
    v.Field("dq_l_rad_per_s", &dq_l_rad_per_s);
    v.Field("delta_rad", &delta_rad);
    v.Field("x_r_m", &x_r_m);
    v.Field("k_Nm_per_rad", &k_Nm_per_rad);
    v.Field("tau_spring_Nm", &tau_spring_Nm);
    v.Field("tau_d_Nm", &tau_d_Nm);
    v.Field("delta_max_rad", &delta_max_rad);
    v.Field("equilibrium_ref_rad", &equilibrium_ref_rad);
    v.Field("stiffness_ref_Nm_per_rad", &stiffness_ref_Nm_per_rad);
    v.Field("x_r_ref_m", &x_r_ref_m);
    v.Field("torque_ref_Nm", &torque_ref_Nm);
    v.Field("motor1_torque_Nm", &motor1_torque_Nm);
    v.Field("motor2_torque_Nm", &motor2_torque_Nm);
    v.Field("motor1_power_W", &motor1_power_W);
    v.Field("motor2_power_W", &motor2_power_W);
    v.Field("motor1_electrical_W", &motor1_electrical_W);
    v.Field("motor2_electrical_W", &motor2_electrical_W);
    v.Field("motor1_work_J", &motor1_work_J);
    v.Field("motor2_work_J", &motor2_work_J);
    v.Field("motor1_energy_J", &motor1_energy_J);
    v.Field("motor2_energy_J", &motor2_energy_J);
    v.Field("enabled", &enabled);
    v.Field("commands_accepted", &commands_accepted);
    v.Field("commands_clamped", &commands_clamped);
    v.Field("last_command_utime", &last_command_utime);
    v.Field("period_s", &period_s);
    v.Field("bad_periods", &bad_periods);
    v.Field("stale_feedback_cycles", &stale_feedback_cycles);
    v.Field("equilibrium_target_rad", &equilibrium_target_rad);
    v.Field("stiffness_target_Nm_per_rad", &stiffness_target_Nm_per_rad);
    v.Field("delta_ref_rad", &delta_ref_rad);
    v.Field("x_r_lo_m", &x_r_lo_m);
    v.Field("k_lo_Nm_per_rad", &k_lo_Nm_per_rad);
    v.Field("k_hi_Nm_per_rad", &k_hi_Nm_per_rad);
    v.Field("torque_max_Nm", &torque_max_Nm);
    v.Field("tau_ext_Nm", &tau_ext_Nm);
    v.Field("motor1_drawn_J", &motor1_drawn_J);
    v.Field("motor2_drawn_J", &motor2_drawn_J);
    v.Field("homed", &homed);
    v.Field("homing_phase", &homing_phase);
    v.Field("screw_offset_m", &screw_offset_m);
    v.Field("motor1_zero_rad", &motor1_zero_rad);
    v.Field("link_zero_rad", &link_zero_rad);
    v.Field("calibrations", &calibrations);
    v.Field("reading_age_s", &reading_age_s);
    v.Field("encoder_noise_rad", &encoder_noise_rad);
    v.Field("torque_residual_Nm", &torque_residual_Nm);
    v.Field("suspect_shaft", &suspect_shaft);
    v.Field("stiffness_ratio", &stiffness_ratio);
    v.Field("stiffness_estimate_Nm_per_rad", &stiffness_estimate_Nm_per_rad);
    v.Field("stiffness_judged", &stiffness_judged);
    v.Field("stiffness_check_armed", &stiffness_check_armed);
  }
};

}  // namespace vsa
