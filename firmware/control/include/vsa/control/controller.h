// SPDX-License-Identifier: Apache-2.0
#pragma once

// The control core: one fixed-step cycle, portable (no OS, no heap after construction,
// no exceptions). The application runs: hal.Read(&fb); cmd = core.Update(fb, dt); hal.Write(cmd).

#include <cstdint>

#include "vsa/config/actuator_config.h"
#include "vsa/control/command.h"
#include "vsa/control/deflection_limit.h"
#include "vsa/control/energy_meter.h"
#include "vsa/control/feedback_monitor.h"
#include "vsa/control/homing.h"
#include "vsa/control/screw_jam_monitor.h"
#include "vsa/control/still_window.h"
#include "vsa/control/link_load_observer.h"
#include "vsa/control/motor1_loop.h"
#include "vsa/control/plausibility_monitor.h"
#include "vsa/control/roller_servo.h"
#include "vsa/control/roller_target.h"
#include "vsa/control/setpoint_shaper.h"
#include "vsa/control/status.h"
#include "vsa/control/io.h"
#include "vsa/spring/spring_model.h"

namespace vsa {

/// Cross-field checks of the control section (field rules are the reader's), and the actuator's.
ConfigError CheckControlConfig(const ActuatorConfig& config);

/// What a calibration of the actuator found and the board keeps (the app's calibration file):
/// the encoder zeros, and the ball screw's homed offset where its encoder is absolute.
struct Calibration {
  double motor1_zero_rad = 0.0;
  double link_zero_rad = 0.0;
  bool screw_homed = false;      ///< screw_offset_m was found by homing
  double screw_offset_m = 0.0;   ///< x_r at q_m2 = 0
};

/// The VSA's controller. Each Update is one cycle, in this order:
///   read feedback -> estimate (delta = q_l - q_m1, x_r, k, T, tau_d, delta_max from the spring
///   model) -> faults and limits -> watchdog -> mode logic and setpoint shaping -> motor 1 loop
///   (equilibrium) and motor 2 loop (roller) -> torques -> energy and status.
/// Modes and the commands each accepts: see vsa::Mode. Faults: see vsa::FaultBit.
/// Submit and Update are called from the same thread (the control loop), Submit between Updates.
class Controller {
 public:
  /// `spring` is the real-time spring estimate (the SpringTable), kept by reference: it must
  /// outlive the controller. A config CheckControlConfig refuses latches kFaultConfig for good.
  Controller(const ActuatorConfig& config, const SpringModel& spring);

  /// Validates an operator's command against the current state and applies it; the reason is also
  /// in status().last_command_reason. Refused commands change nothing but the counters. now_us:
  /// the receiver's clock, for telemetry; the watchdog counts the periods Update is passed.
  CommandReason Submit(const ActuatorCommand& command, std::uint64_t now_us);

  /// One control cycle with this cycle's feedback and the measured period since the last one.
  /// Never returns NaN; with a latched fault, zero torque and enable = false.
  MotorCommand Update(const Feedback& feedback, double dt_s);

  /// Before the first Update: the zeros, and with homing.required 0 (an absolute screw encoder)
  /// the homed offset. With homing.required 1 a stored offset means nothing after a power cycle
  /// and is ignored. Returns false (changing nothing) once Update has run.
  bool SetCalibration(const Calibration& calibration);
  /// Whether Feedback::utime keeps the pace of the periods passed in (Hal::ReadingsKeepLoopPace):
  /// without it the reading age is not judged (docs/design.md, Plausibility). Default true.
  void SetReadingClockComparable(bool comparable) { plausibility_.SetReadingClockComparable(comparable); }
  /// Whether the spring table was identified on this actuator's spring (a table file of origin
  /// identified) rather than tabulated from the config's nominal spring: stiffness_mismatch is
  /// armed on an identified table, or where control.stiffness_check_nominal_table trusts the
  /// nominal one (docs/design.md, Plausibility). Default false (nominal). Any time.
  void SetSpringTableIdentified(bool identified);

  const ControllerStatus& status() const { return status_; }
  /// False when the config was refused at construction (status().faults has kFaultConfig).
  bool config_ok() const { return config_ok_; }
  const ActuatorConfig& config() const { return config_; }

 private:
  void Estimate(const Feedback& feedback);
  std::uint32_t LimitFaults() const;
  std::uint32_t PlausibilityFaults(const Feedback& feedback, const FeedbackCheck& check, double period_s);
  void RunWatchdog(double dt_s);
  void Enter(Mode mode);
  void ShapeSetpoints(double dt_s);
  double SweepStiffness() const;
  double DeflectionForTorque(double torque_Nm);
  double TorqueMax(double k_Nm_per_rad) const;
  double TorqueMaxAt(double x_r_m) const;
  void ClampStiffness(double* k_Nm_per_rad) const;
  MotorCommand RunLoops(double dt_s);
  double DriveRoller(double x_r_target_m, double dt_s, MotorCommand* out);
  void StartHoming();
  MotorCommand RunHoming(double dt_s);
  void EndHoming(bool homed);
  void MeterEnergy(double dt_s);
  CommandReason Check(const ActuatorCommand& command, ActuatorCommand* clamped);
  void Apply(const ActuatorCommand& command);

  ActuatorConfig config_;
  const SpringModel& spring_;
  bool config_ok_;
  double nominal_period_s_;
  double rad_per_m_;  // motor 2 shaft angle per metre of roller travel
  DeflectionLimit deflection_limit_;
  Motor1Loop motor1_;
  LinkLoadObserver load_observer_;
  RollerServo roller_;
  RollerTarget roller_target_;
  FeedbackMonitor monitor_;
  EnergyMeter energy1_;
  EnergyMeter energy2_;
  SetpointShaper equilibrium_;
  HomingApproach homing_;
  ScrewJamMonitor jam_;
  PlausibilityMonitor plausibility_;
  ControllerStatus status_;

  bool have_estimate_ = false;    // a finite feedback has been seen
  bool have_sequence_ = false;
  std::uint32_t last_sequence_ = 0;
  double silence_s_ = 0.0;        // command silence in an active mode
  double equilibrium_target_rad_ = 0.0;
  double stiffness_target_ = 0.0; // commanded (position, torque) or held
  double last_stiffness_target_ = 0.0;  // stiffness_target_ at the last cycle
  double torque_target_Nm_ = 0.0;
  double delta_torque_rad_ = 0.0; // deflection that gives the torque target (torque mode)
  double delta_accel_rad_ = 0.0;  // deflection the reference's acceleration needs (other modes)
  double sweep_k_min_ = 0.0, sweep_k_max_ = 0.0, sweep_period_s_ = 1.0, sweep_phase_s_ = 0.0;
  double prev_dq_m1_ = 0.0, prev_dq_m2_ = 0.0;          // speeds at the last cycle
  double applied_torque1_Nm_ = 0.0, applied_torque2_Nm_ = 0.0;  // commanded last cycle
  Mode homing_return_ = Mode::kIdle;  // the mode homing ends in
  double homing_s_ = 0.0;             // time homing has run
  double backoff_x_r_m_ = 0.0;        // where the roller backs off to
  StillWindow backoff_rest_;          // the roller there, motor 2 at rest: homed
  bool startup_homing_done_ = false;  // homing.at_startup has started its one homing
  double raw_q_m1_rad_ = 0.0, raw_q_l_rad_ = 0.0;  // the last finite feedback, before the zeros
};

}  // namespace vsa
