// SPDX-License-Identifier: Apache-2.0
#include "vsa/can_drives/odrive_axis_emulator.h"

#include <cmath>

namespace vsa {
namespace {

using odrive::AxisState;
using odrive::Cmd;
using odrive::DecodeStatus;

constexpr double kTwoPi = 6.283185307179586;

std::uint64_t PeriodUs(double rate_hz) {
  return rate_hz > 0.0 ? static_cast<std::uint64_t>(std::llround(1e6 / rate_hz)) : 0;
}

// What Get_Version reports: an ODrive Pro (hardware 4.4.58) on firmware 0.6.10.
constexpr odrive::Version kVersion{2, 4, 4, 58, 0, 6, 10, 0};

}  // namespace

OdriveAxisEmulator::OdriveAxisEmulator(std::uint8_t node_id, bool has_motor, const CanDrivesConfig& drives)
    : node_id_(node_id),
      has_motor_(has_motor),
      heartbeat_period_us_(PeriodUs(drives.heartbeat_rate_hz)),
      watchdog_(drives.watchdog_timeout_s),
      input_vel_scale_(drives.input_vel_scale),
      input_torque_scale_(drives.input_torque_scale) {}

void OdriveAxisEmulator::Reset(std::uint64_t now_us) {
  state_ = AxisState::kIdle;
  control_mode_ = odrive::ControlMode::kPosition;
  input_mode_ = odrive::InputMode::kPassthrough;
  procedure_result_ = static_cast<std::uint8_t>(odrive::ProcedureResult::kSuccess);
  active_errors_ = persistent_errors_;
  disarm_reason_ = persistent_errors_;
  input_torque_Nm_ = 0.0f;
  input_pos_rad_ = input_vel_rad_per_s_ = 0.0;
  watchdog_.Feed(now_us);
  next_heartbeat_us_ = now_us;
}

bool OdriveAxisEmulator::Ignore() {
  ++frames_ignored_;
  return false;
}

odrive::Heartbeat OdriveAxisEmulator::MakeHeartbeat() const {
  odrive::Heartbeat hb;
  hb.axis_error = axis_error();
  hb.axis_state = static_cast<std::uint8_t>(state_);
  hb.procedure_result = procedure_result_;
  hb.trajectory_done = true;  // no trajectory in torque control
  return hb;
}

void OdriveAxisEmulator::Disarm(std::uint32_t reason) {
  state_ = AxisState::kIdle;
  disarm_reason_ |= reason;
  input_torque_Nm_ = 0.0f;
}

void OdriveAxisEmulator::InjectError(std::uint32_t bits) {
  active_errors_ |= bits;
  Disarm(bits);
}

void OdriveAxisEmulator::SetPersistentError(std::uint32_t bits) {
  persistent_errors_ = bits;
  if (bits != 0) InjectError(bits);
}

void OdriveAxisEmulator::RequestState(std::uint32_t requested) {
  switch (static_cast<AxisState>(requested)) {
    case AxisState::kIdle:
      state_ = AxisState::kIdle;
      input_torque_Nm_ = 0.0f;
      procedure_result_ = static_cast<std::uint8_t>(odrive::ProcedureResult::kSuccess);
      return;
    case AxisState::kClosedLoopControl:
      if (has_motor_ && active_errors_ == 0 &&
          (control_mode_ == odrive::ControlMode::kTorque || control_mode_ == odrive::ControlMode::kPosition) &&
          input_mode_ == odrive::InputMode::kPassthrough) {
        if (state_ != AxisState::kClosedLoopControl && position_control()) {
          // Entering closed loop in position control holds where the shaft is.
          input_pos_rad_ = measurement_.position_rad;
          input_vel_rad_per_s_ = 0.0;
          input_torque_Nm_ = 0.0f;
        }
        state_ = AxisState::kClosedLoopControl;
        procedure_result_ = static_cast<std::uint8_t>(odrive::ProcedureResult::kSuccess);
        return;
      }
      procedure_result_ = static_cast<std::uint8_t>(odrive::ProcedureResult::kInvalidState);
      Disarm(active_errors_ != 0 ? active_errors_ : odrive::kErrorBadConfig);
      return;
    case AxisState::kFullCalibrationSequence:
    case AxisState::kMotorCalibration:
    case AxisState::kEncoderOffsetCalibration:
      state_ = AxisState::kIdle;
      procedure_result_ = static_cast<std::uint8_t>(odrive::ProcedureResult::kSuccess);
      return;
    default:
      procedure_result_ = static_cast<std::uint8_t>(odrive::ProcedureResult::kInvalidState);
      return;
  }
}

bool OdriveAxisEmulator::Answer(const CanFrame& request, DriveFrames* out) {
  switch (static_cast<Cmd>(odrive::CmdOf(request.id))) {
    case Cmd::kHeartbeat: out->Push(odrive::Encode(node_id_, MakeHeartbeat())); return true;
    case Cmd::kGetError:
      out->Push(odrive::Encode(node_id_, odrive::ErrorStatus{active_errors_, disarm_reason_}));
      return true;
    case Cmd::kGetEncoderEstimates: PushEstimates(out); return true;
    case Cmd::kGetTorques: PushTorques(out); return true;
    case Cmd::kGetVersion: out->Push(odrive::Encode(node_id_, kVersion)); return true;
    default: return Ignore();
  }
}

bool OdriveAxisEmulator::OnFrame(const CanFrame& frame, std::uint64_t now_us, DriveFrames* out) {
  if ((frame.id & (kCanEffFlag | kCanErrFlag)) != 0 || odrive::NodeOf(frame.id) != node_id_) return Ignore();
  if ((frame.id & kCanRtrFlag) != 0) return Answer(frame, out);
  switch (static_cast<Cmd>(odrive::CmdOf(frame.id))) {
    case Cmd::kSetInputTorque: {
      odrive::SetInputTorque m;
      if (odrive::Decode(frame, &m) != DecodeStatus::kOk || !std::isfinite(m.torque_Nm)) return Ignore();
      watchdog_.Feed(now_us);
      ++torque_inputs_;
      if (closed_loop()) input_torque_Nm_ = m.torque_Nm;
      return true;
    }
    case Cmd::kSetInputPos: {
      odrive::SetInputPos m;
      if (odrive::Decode(frame, &m) != DecodeStatus::kOk || !std::isfinite(m.input_pos_rev) || !has_motor_) {
        return Ignore();
      }
      watchdog_.Feed(now_us);
      ++pos_inputs_;
      if (closed_loop()) {
        input_pos_rad_ = static_cast<double>(m.input_pos_rev) * kTwoPi;
        input_vel_rad_per_s_ = m.vel_ff_counts / input_vel_scale_ * kTwoPi;
        input_torque_Nm_ = static_cast<float>(m.torque_ff_counts / input_torque_scale_);
      }
      return true;
    }
    case Cmd::kSetPosGain: {
      odrive::SetPosGain m;
      if (odrive::Decode(frame, &m) != DecodeStatus::kOk || !has_motor_ || !(m.pos_gain >= 0.0f) ||
          !std::isfinite(m.pos_gain)) {
        return Ignore();
      }
      pos_gain_ = m.pos_gain;
      ++gains_received_;
      return true;
    }
    case Cmd::kSetVelGains: {
      odrive::SetVelGains m;
      if (odrive::Decode(frame, &m) != DecodeStatus::kOk || !has_motor_ || !(m.vel_gain >= 0.0f) ||
          !(m.vel_integrator_gain >= 0.0f) || !std::isfinite(m.vel_gain) || !std::isfinite(m.vel_integrator_gain)) {
        return Ignore();
      }
      vel_gains_ = m;
      ++gains_received_;
      return true;
    }
    case Cmd::kSetAxisState: {
      odrive::SetAxisState m;
      if (odrive::Decode(frame, &m) != DecodeStatus::kOk) return Ignore();
      const bool was_closed = closed_loop();
      RequestState(m.requested_state);
      if (!was_closed && closed_loop()) watchdog_.Feed(now_us);  // entering closed loop arms the watchdog afresh
      return true;
    }
    case Cmd::kSetControllerMode: {
      odrive::SetControllerMode m;
      if (odrive::Decode(frame, &m) != DecodeStatus::kOk) return Ignore();
      if (m.control_mode > static_cast<std::uint32_t>(odrive::ControlMode::kPosition) ||
          m.input_mode > static_cast<std::uint32_t>(odrive::InputMode::kTuning)) {
        return Ignore();
      }
      control_mode_ = static_cast<odrive::ControlMode>(m.control_mode);
      input_mode_ = static_cast<odrive::InputMode>(m.input_mode);
      return true;
    }
    case Cmd::kSetLimits: {
      odrive::SetLimits m;
      if (odrive::Decode(frame, &m) != DecodeStatus::kOk || !has_motor_ || !(m.velocity_limit_rev_per_s > 0.0f) ||
          !(m.current_limit_A > 0.0f) || !std::isfinite(m.current_limit_A)) {
        return Ignore();
      }
      limits_ = m;
      ++limits_received_;
      return true;
    }
    case Cmd::kClearErrors: {
      odrive::ClearErrors m;
      if (odrive::Decode(frame, &m) != DecodeStatus::kOk) return Ignore();
      active_errors_ = persistent_errors_;
      disarm_reason_ = persistent_errors_;
      procedure_result_ = static_cast<std::uint8_t>(odrive::ProcedureResult::kSuccess);
      return true;
    }
    case Cmd::kEstop: {
      odrive::Estop m;
      if (odrive::Decode(frame, &m) != DecodeStatus::kOk) return Ignore();
      Disarm(odrive::kErrorEstopRequested);
      return true;
    }
    default:
      return Ignore();  // drive -> host messages of another drive, or commands not emulated
  }
}

void OdriveAxisEmulator::Tick(std::uint64_t now_us, DriveFrames* out) {
  if (closed_loop() && watchdog_.Expired(now_us)) {
    Disarm(odrive::kErrorWatchdogTimerExpired);
  }
  if (heartbeat_period_us_ != 0 && now_us >= next_heartbeat_us_) {
    out->Push(odrive::Encode(node_id_, MakeHeartbeat()));
    next_heartbeat_us_ += heartbeat_period_us_;
    if (next_heartbeat_us_ <= now_us) next_heartbeat_us_ = now_us + heartbeat_period_us_;  // fell behind
  }
}

std::uint64_t OdriveAxisEmulator::NextDeadlineUs() const {
  std::uint64_t next = next_heartbeat_us_;
  if (closed_loop()) {
    const std::uint64_t expiry = watchdog_.ExpiryUs();
    if (expiry < next) next = expiry;
  }
  return next;
}

void OdriveAxisEmulator::SetMeasurement(const sim::ShaftReading& axis, double applied_torque_Nm) {
  measurement_ = axis;
  applied_torque_Nm_ = applied_torque_Nm;
}

void OdriveAxisEmulator::PushEstimates(DriveFrames* out) const {
  const odrive::EncoderEstimates estimates{static_cast<float>(measurement_.position_rad / kTwoPi),
                                           static_cast<float>(measurement_.velocity_rad_per_s / kTwoPi)};
  out->Push(odrive::Encode(node_id_, estimates));
}

void OdriveAxisEmulator::PushTorques(DriveFrames* out) const {
  out->Push(odrive::Encode(node_id_, odrive::Torques{static_cast<float>(torque_setpoint_Nm()),
                                                      static_cast<float>(applied_torque_Nm_)}));
}

double OdriveAxisEmulator::torque_setpoint_Nm() const {
  return closed_loop() ? static_cast<double>(input_torque_Nm_) : 0.0;
}

}  // namespace vsa
