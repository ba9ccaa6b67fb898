// SPDX-License-Identifier: Apache-2.0
#pragma once

// One emulated ODrive axis (firmware 0.6.x, CAN Simple), as pure logic: frames in, frames out,
// time passed in. What it answers is what a real drive would put on the bus.

#include <cstdint>

#include "vsa/can/can_bus_config.h"
#include "vsa/can/can_frame.h"
#include "vsa/can/odrive_codec.h"
#include "vsa/sim/plant_io.h"
#include "vsa/sim/torque_drive.h"

namespace vsa {

/// The frames one emulator step wants sent.
using DriveFrames = CanFrameList<32>;

/// An ODrive axis on the bus. States, as the bus sees them (Heartbeat Axis_State):
///  - IDLE: power stage off, torque input ignored. Where it starts, and where it falls back on
///    Estop (ESTOP_REQUESTED), on the watchdog (WATCHDOG_TIMER_EXPIRED: no Set_Input_Torque for
///    drives.watchdog_timeout_s while in closed loop) and on an axis error.
///  - CLOSED_LOOP_CONTROL: applies the latest Set_Input_Torque (TORQUE_CONTROL), or the latest
///    Set_Input_Pos with its feed-forwards (POSITION_CONTROL: the drive model's cascade; entering
///    closed loop holds the position where it is). Entered on Set_Axis_State(8) only with
///    Control_Mode TORQUE_CONTROL or POSITION_CONTROL and Input_Mode PASSTHROUGH (the default
///    modes are POSITION_CONTROL / PASSTHROUGH), no active error, and a motor on this axis; otherwise the
///    request is refused: the axis stays idle with the active errors, or BAD_CONFIG, in
///    disarm_reason and Procedure_Result INVALID_STATE.
/// Heartbeat Axis_Error is active_errors | disarm_reason; Clear_Errors clears both.
/// Set_Limits (finite, positive values; others ignored) is kept for the drive model (limits()),
/// which the bank applies to the plant's drive.
/// Calibration requests (FULL_CALIBRATION_SEQUENCE, MOTOR_CALIBRATION, ENCODER_OFFSET_CALIBRATION)
/// succeed at once (the emulated axis is calibrated). RTR requests for Heartbeat, Get_Error,
/// Get_Encoder_Estimates, Get_Torques and Get_Version are answered. Anything else (other
/// commands, wrong lengths, non-finite torques, unknown modes) is ignored and counted.
class OdriveAxisEmulator {
 public:
  OdriveAxisEmulator(std::uint8_t node_id, bool has_motor, const CanDrivesConfig& drives);

  /// Power-on at `now_us`: idle, default controller modes, no errors; first heartbeat due now.
  void Reset(std::uint64_t now_us);

  /// A frame whose identifier carries this node id. False when it was ignored (counted).
  bool OnFrame(const CanFrame& frame, std::uint64_t now_us, DriveFrames* out);
  /// Time-driven behaviour at `now_us`: the watchdog, and the heartbeat when it is due.
  void Tick(std::uint64_t now_us, DriveFrames* out);
  /// When Tick() next has something to do (heartbeat or watchdog expiry), µs.
  std::uint64_t NextDeadlineUs() const;

  /// The latest measurement of this axis' shaft and the torque its motor applies.
  void SetMeasurement(const sim::ShaftReading& axis, double applied_torque_Nm);
  /// Appends the cyclic Get_Encoder_Estimates / Get_Torques frames (from the latest measurement).
  void PushEstimates(DriveFrames* out) const;
  void PushTorques(DriveFrames* out) const;

  /// Raises `bits` (AxisErrorBit) as active errors: the axis disarms with them as its reason.
  /// Clear_Errors clears them (a transient fault).
  void InjectError(std::uint32_t bits);
  /// A fault that persists (a supply off, a broken phase): `bits` stay active through
  /// Clear_Errors until set to 0. Closed-loop requests are refused while any error is active.
  void SetPersistentError(std::uint32_t bits);

  /// The torque the motor is asked to apply: the input torque (in position control the torque
  /// feed-forward) in closed loop, else 0.
  double torque_setpoint_Nm() const;
  bool position_control() const { return control_mode_ == odrive::ControlMode::kPosition; }
  /// Position control: the latest Set_Input_Pos in the shaft's units (rad, rad/s).
  double input_pos_rad() const { return input_pos_rad_; }
  double input_vel_rad_per_s() const { return input_vel_rad_per_s_; }
  /// Set_Input_Pos frames accepted (cumulative).
  std::uint32_t pos_inputs() const { return pos_inputs_; }
  /// The latest Set_Pos_Gain / Set_Vel_Gains (ODrive's units; -1 until one arrives) and how many
  /// arrived (cumulative).
  float pos_gain() const { return pos_gain_; }
  const odrive::SetVelGains& vel_gains() const { return vel_gains_; }
  std::uint32_t gains_received() const { return gains_received_; }
  bool closed_loop() const { return state_ == odrive::AxisState::kClosedLoopControl; }
  odrive::AxisState state() const { return state_; }
  std::uint32_t axis_error() const { return active_errors_ | disarm_reason_; }
  std::uint8_t node_id() const { return node_id_; }
  bool has_motor() const { return has_motor_; }
  /// Set_Input_Torque frames accepted (cumulative): the lockstep front end pairs them.
  std::uint32_t torque_inputs() const { return torque_inputs_; }
  std::uint32_t frames_ignored() const { return frames_ignored_; }
  /// The latest Set_Limits (zero until one arrives) and how many were accepted (cumulative).
  const odrive::SetLimits& limits() const { return limits_; }
  std::uint32_t limits_received() const { return limits_received_; }

 private:
  odrive::Heartbeat MakeHeartbeat() const;
  void Disarm(std::uint32_t reason);
  void RequestState(std::uint32_t requested);
  bool Answer(const CanFrame& request, DriveFrames* out);
  bool Ignore();

  std::uint8_t node_id_;
  bool has_motor_;
  std::uint64_t heartbeat_period_us_;
  sim::DriveWatchdog watchdog_;

  odrive::AxisState state_ = odrive::AxisState::kIdle;
  odrive::ControlMode control_mode_ = odrive::ControlMode::kPosition;
  odrive::InputMode input_mode_ = odrive::InputMode::kPassthrough;
  std::uint8_t procedure_result_ = 0;
  std::uint32_t active_errors_ = 0;
  std::uint32_t disarm_reason_ = 0;
  std::uint32_t persistent_errors_ = 0;
  float input_torque_Nm_ = 0.0f;
  std::uint64_t next_heartbeat_us_ = 0;
  sim::ShaftReading measurement_;
  double applied_torque_Nm_ = 0.0;
  std::uint32_t torque_inputs_ = 0;
  std::uint32_t frames_ignored_ = 0;
  odrive::SetLimits limits_;
  std::uint32_t limits_received_ = 0;
  double input_vel_scale_;
  double input_torque_scale_;
  double input_pos_rad_ = 0.0;
  double input_vel_rad_per_s_ = 0.0;
  std::uint32_t pos_inputs_ = 0;
  float pos_gain_ = -1.0f;                     // -1: never set (the drive model keeps its own)
  odrive::SetVelGains vel_gains_{-1.0f, -1.0f};
  std::uint32_t gains_received_ = 0;
};

}  // namespace vsa
