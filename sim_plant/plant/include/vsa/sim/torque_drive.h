// SPDX-License-Identifier: Apache-2.0
#pragma once

// The plant's drive model: what an ODrive axis does between the bus and the motor's torque. Both
// front ends (the LCM server and the CAN drive emulator) drive the plant through it, so sim, vcan
// and a board see the same limits. Modelled on ODrive 0.6's controller, which runs once per current
// measurement (8 kHz):
//  - torque mode: the input torque, clamped to the torque (current) limit; with the torque-mode
//    velocity limit (enable_torque_mode_vel_limit, on by default in ODrive) the torque is also kept
//    inside [(-vel_limit - v) vel_gain, (vel_limit - v) vel_gain]: full torque well below the limit,
//    rolled off proportionally near it and braking beyond it, so |v| settles at vel_limit.
//  - position mode (passthrough input): the cascade pos_gain -> velocity setpoint (plus the velocity
//    feed-forward, clamped to vel_limit) -> PI on velocity (vel_gain, vel_integrator_gain) -> torque
//    (plus the torque feed-forward), clamped to the torque limit; while clamped the integrator decays.
//  - overspeed: |v| > vel_limit_tolerance * vel_limit raises VELOCITY_LIMIT_VIOLATION and the drive
//    disarms (zero torque) until its errors are cleared.
// The torque then reaches the shaft through a first-order lag (the current loop), integrated exactly.

#include <cstdint>
#include <limits>

namespace vsa::sim {

/// Error bits a drive model raises: the values of ODrive's Error flags, so that front ends can pass
/// them on as they are (CAN Simple Axis_Error, the sim wire's drive_error).
enum DriveErrorBit : std::uint32_t {
  kDriveErrorVelocityLimitViolation = 0x8000u,  ///< ODrive VELOCITY_LIMIT_VIOLATION (overspeed)
  kDriveErrorWatchdogTimerExpired = 0x1000000u, ///< ODrive WATCHDOG_TIMER_EXPIRED
};

/// Torques a drive applies over one substep of length h: at its start, middle and end (the RK4
/// stages), exact for the first-order lag.
struct DriveStages {
  double start_Nm = 0.0;
  double mid_Nm = 0.0;
  double end_Nm = 0.0;
};

/// A drive's configuration: its limits (Set_Limits on CAN), gains (Set_Pos_Gain, Set_Vel_Gains) and
/// timing. Units are the shaft's: rad, rad/s, N·m (ODrive's turns convert at the bus).
struct DriveModelConfig {
  double torque_limit_Nm = 0.0;                                          ///< current limit * torque constant
  double vel_limit_rad_per_s = std::numeric_limits<double>::infinity();  ///< ODrive controller.config.vel_limit
  double vel_gain_Nm_per_rad_per_s = 0.0;      ///< vel_gain: the velocity loop, and the torque-mode roll-off
  double vel_integrator_gain_Nm_per_rad = 0.0; ///< vel_integrator_gain (position mode)
  double pos_gain_per_s = 0.0;                 ///< pos_gain, (rad/s) per rad (position mode)
  double vel_limit_tolerance = 0.0;            ///< overspeed error past this * vel_limit; 0 = off
  double lag_s = 0.0;                          ///< current-loop time constant; 0 = none
  double controller_rate_hz = 0.0;             ///< controller updates per second; 0 = every substep
};

/// A drive's command watchdog (ODrive axis.config.watchdog_timeout with enable_watchdog): fed by
/// every input; expired once none came for longer than the timeout, and the drive then idles with
/// WATCHDOG_TIMER_EXPIRED. Time is the front end's (µs): the bus's receipt times, or plant time.
class DriveWatchdog {
 public:
  /// `timeout_s` <= 0: never expires.
  explicit DriveWatchdog(double timeout_s)
      : timeout_us_(timeout_s > 0.0 ? static_cast<std::uint64_t>(timeout_s * 1e6 + 0.5) : 0) {}
  void Feed(std::uint64_t now_us) { last_feed_us_ = now_us; }
  bool Expired(std::uint64_t now_us) const {
    return timeout_us_ != 0 && now_us > last_feed_us_ && now_us - last_feed_us_ > timeout_us_;
  }
  /// The first time at which Expired() holds (unless fed before); max when it never expires.
  std::uint64_t ExpiryUs() const {
    return timeout_us_ != 0 ? last_feed_us_ + timeout_us_ + 1 : std::numeric_limits<std::uint64_t>::max();
  }
  bool enabled() const { return timeout_us_ != 0; }

 private:
  std::uint64_t timeout_us_;
  std::uint64_t last_feed_us_ = 0;
};

/// What a drive is told to do (the latest input on the bus).
enum class DriveMode : std::uint8_t { kTorque, kPosition };

class TorqueDrive {
 public:
  /// A torque source with no velocity limit, its controller run every substep.
  TorqueDrive(double torque_limit_Nm, double lag_s);
  explicit TorqueDrive(const DriveModelConfig& config);

  /// Torque mode: the input torque for the coming substeps (Set_Input_Torque). Disabled, or given a
  /// non-finite command, it applies zero torque at once (the bridge is off); enabling clears errors.
  void Command(double torque_Nm, bool enable);
  /// Position mode: position, velocity feed-forward and torque feed-forward (Set_Input_Pos).
  void CommandPosition(double pos_rad, double vel_ff_rad_per_s, double torque_ff_Nm, bool enable);
  /// New limits from now on (Set_Limits); non-finite or non-positive values are ignored.
  void SetLimits(double vel_limit_rad_per_s, double torque_limit_Nm);
  /// New gains from now on (Set_Pos_Gain, Set_Vel_Gains); negative or non-finite values are ignored.
  void SetGains(double pos_gain_per_s, double vel_gain_Nm_per_rad_per_s, double vel_integrator_gain_Nm_per_rad);
  /// Substep length from now on (precomputes the lag's decay factors).
  void SetSubstep(double h_s);
  /// Stage torques of the next substep, the controller run (when due) on the shaft's position and
  /// velocity at its start; leaves the drive at its end.
  DriveStages Advance(double position_rad = 0.0, double velocity_rad_per_s = 0.0);
  /// Errors cleared: the drive applies its input again.
  void ClearErrors();
  /// Back to rest: zero torque, disabled, no errors, integrator empty (limits and gains kept).
  void Reset();

  double applied_Nm() const { return applied_Nm_; }
  /// The torque the controller asks of the current loop (after every limit).
  double target_Nm() const { return target_Nm_; }
  /// DriveErrorBit flags; non-zero: disarmed.
  std::uint32_t error() const { return error_; }
  DriveMode mode() const { return mode_; }
  const DriveModelConfig& config() const { return config_; }

 private:
  void Update(double position_rad, double velocity_rad_per_s, double dt_s);
  void Disarm();
  bool active() const { return enabled_ && error_ == 0; }

  DriveModelConfig config_;
  double decay_half_ = 0.0;  ///< exp(-h / (2 lag))
  double decay_full_ = 0.0;  ///< exp(-h / lag)
  double substep_s_ = 0.0;
  double since_update_s_ = 0.0;

  DriveMode mode_ = DriveMode::kTorque;
  bool enabled_ = false;
  bool fresh_ = false;  ///< an input arrived since the last substep: run the controller at once
  double input_torque_Nm_ = 0.0;
  double input_pos_rad_ = 0.0;
  double input_vel_rad_per_s_ = 0.0;
  double integrator_Nm_ = 0.0;
  std::uint32_t error_ = 0;
  double target_Nm_ = 0.0;
  double applied_Nm_ = 0.0;
};

}  // namespace vsa::sim
