// SPDX-License-Identifier: Apache-2.0
#include "vsa/can/odrive_master.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstring>

namespace vsa {
namespace {

using odrive::AxisState;
using odrive::Cmd;
using odrive::DecodeStatus;

constexpr double kTwoPi = 6.283185307179586;
constexpr std::uint8_t kClosedLoop = static_cast<std::uint8_t>(AxisState::kClosedLoopControl);

// A drive that has answered the request with this many heartbeats, still idle and in error,
// refused it: bring-up fails at once instead of waiting out its timeout. Two, not one: the first
// heartbeat after the request may have been queued in the drive before it saw the request.
constexpr std::uint32_t kHeartbeatsToRefuse = 2;

bool Finite(float a, float b) { return std::isfinite(a) && std::isfinite(b); }

float FiniteOrZero(double torque_Nm) { return std::isfinite(torque_Nm) ? static_cast<float>(torque_Nm) : 0.0f; }

constexpr odrive::SetControllerMode kTorqueMode{static_cast<std::uint32_t>(odrive::ControlMode::kTorque),
                                                static_cast<std::uint32_t>(odrive::InputMode::kPassthrough)};
constexpr odrive::SetControllerMode kPositionMode{static_cast<std::uint32_t>(odrive::ControlMode::kPosition),
                                                  static_cast<std::uint32_t>(odrive::InputMode::kPassthrough)};

}  // namespace

const char* CanNodeName(int index) {
  switch (index) {
    case kMotor1Node: return "motor1";
    case kMotor2Node: return "motor2";
    case kLinkNode: return "link";
    default: return "?";
  }
}

OdriveMaster::OdriveMaster(const CanBusConfig& config, const CanDriveSetup& setup, const DriveCheckPlan& plan)
    : config_(config),
      setup_(setup),
      plan_(plan),
      motor2_every_cycles_(static_cast<std::uint64_t>(
          std::max(1LL, std::llround(setup.control_rate_hz / config.master.motor2_command_rate_hz)))),
      motor2_estimate_every_cycles_(static_cast<std::uint64_t>(
          std::max(1LL, std::llround(setup.control_rate_hz / config.drives.motor2_encoder_rate_hz)))) {
  nodes_[kMotor1Node].node_id = static_cast<std::uint8_t>(config.nodes.motor1_node_id);
  nodes_[kMotor2Node].node_id = static_cast<std::uint8_t>(config.nodes.motor2_node_id);
  nodes_[kLinkNode].node_id = static_cast<std::uint8_t>(config.nodes.link_node_id);
  nodes_[kMotor1Node].is_motor = true;
  nodes_[kMotor2Node].is_motor = true;
}

int OdriveMaster::IndexOf(std::uint8_t node_id) const {
  for (int i = 0; i < kCanNodeCount; ++i) {
    if (nodes_[i].node_id == node_id) return i;
  }
  return -1;
}

void OdriveMaster::OnFrame(const CanFrame& frame, std::uint64_t now_us) {
  const bool data_frame = (frame.id & (kCanEffFlag | kCanErrFlag | kCanRtrFlag)) == 0;
  const int index = data_frame ? IndexOf(odrive::NodeOf(frame.id)) : -1;
  if (index < 0) {
    ++frames_ignored_;
    return;
  }
  CanNodeView& n = nodes_[index];
  bool accepted = false;
  switch (static_cast<Cmd>(odrive::CmdOf(frame.id))) {
    case Cmd::kHeartbeat:
      accepted = odrive::Decode(frame, &n.heartbeat) == DecodeStatus::kOk;
      if (accepted) {
        ++n.heartbeats;
        n.heartbeat_us = now_us;
        if (closed_loop_requested_ && n.heartbeats > heartbeats_at_request_[index] &&
            n.heartbeat.axis_state == kClosedLoop) {
          confirmed_[index] = true;
        }
      }
      break;
    case Cmd::kGetEncoderEstimates: {
      // A NaN or infinite estimate is malformed: ignored (the feedback goes stale, then lost),
      // never passed on to the controller.
      odrive::EncoderEstimates estimate;
      accepted = odrive::Decode(frame, &estimate) == DecodeStatus::kOk &&
                 Finite(estimate.pos_rev, estimate.vel_rev_per_s);
      if (accepted) {
        n.estimate = estimate;
        ++n.estimates;
        n.estimate_us = now_us;
        n.estimate_fresh = true;
      }
      break;
    }
    case Cmd::kGetTorques: {
      odrive::Torques torques;
      accepted = odrive::Decode(frame, &torques) == DecodeStatus::kOk &&
                 Finite(torques.torque_target_Nm, torques.torque_estimate_Nm);
      if (accepted) {
        n.torques = torques;
        ++n.torques_received;
      }
      break;
    }
    case Cmd::kGetVersion:
      accepted = odrive::Decode(frame, &n.version) == DecodeStatus::kOk;
      if (accepted) ++n.versions;
      break;
    case Cmd::kTxSdo:
      accepted = odrive::Decode(frame, &n.sdo) == DecodeStatus::kOk;
      if (accepted) ++n.sdo_replies;
      break;
    case Cmd::kGetError:
      accepted = odrive::Decode(frame, &n.error_status) == DecodeStatus::kOk;
      if (accepted) {
        ++n.error_reports;
        n.heartbeats_at_error_report = n.heartbeats;
      }
      break;
    default:
      break;  // host -> drive traffic of another master, or commands we do not use
  }
  if (accepted) {
    ++frames_accepted_;
  } else {
    ++frames_ignored_;
  }
}

bool OdriveMaster::Expired(std::uint64_t since_us, std::uint64_t now_us, double timeout_s) const {
  return now_us > since_us && static_cast<double>(now_us - since_us) * 1e-6 > timeout_s;
}

void OdriveMaster::PushTorques(double motor1_torque_Nm, double motor2_torque_Nm, Frames* out) {
  out->Push(odrive::Encode(nodes_[kMotor1Node].node_id, odrive::SetInputTorque{FiniteOrZero(motor1_torque_Nm)}));
  out->Push(odrive::Encode(nodes_[kMotor2Node].node_id, odrive::SetInputTorque{FiniteOrZero(motor2_torque_Nm)}));
}

void OdriveMaster::PushLimits(Frames* out) {
  for (int i = 0; i < 2; ++i) {
    const odrive::SetLimits limits{setup_.vel_limit_rev_per_s[i], setup_.current_limit_A[i]};
    if (limits.velocity_limit_rev_per_s > 0.0f && limits.current_limit_A > 0.0f) {
      out->Push(odrive::Encode(nodes_[i == 0 ? kMotor1Node : kMotor2Node].node_id, limits));
    }
  }
}

void OdriveMaster::RequestClosedLoop(std::uint64_t now_us, Frames* out) {
  for (const CanNodeView& n : nodes_) out->Push(odrive::Encode(n.node_id, odrive::ClearErrors{}));
  // Limits first: a drive must never run without them (a host stall then costs bounded motion).
  PushLimits(out);
  const odrive::SetAxisState closed_loop{static_cast<std::uint32_t>(AxisState::kClosedLoopControl)};
  out->Push(odrive::Encode(nodes_[kMotor1Node].node_id, kTorqueMode));
  // Motor 2 in the mode of the config (entering closed loop in position control holds the
  // position where it is until the first Set_Input_Pos); a command may switch it (Command).
  PushMotor2Mode(setup_.motor2_position_mode ? Motor2Mode::kPosition : Motor2Mode::kTorque, out);
  motor2_countdown_ = 0;
  for (const CanNodeView& n : nodes_) {
    if (n.is_motor) out->Push(odrive::Encode(n.node_id, closed_loop));
  }
  // Ask for a heartbeat now rather than at the drive's next period: it confirms the switch.
  for (const CanNodeView& n : nodes_) out->Push(odrive::EncodeRequest(n.node_id, Cmd::kHeartbeat));
  closed_loop_requested_ = true;
  request_us_ = now_us;
  for (int i = 0; i < kCanNodeCount; ++i) {
    heartbeats_at_request_[i] = nodes_[i].heartbeats;
    estimates_at_request_[i] = nodes_[i].estimates;
    confirmed_[i] = false;
  }
}

// Motor 2's drive into `mode`, with passthrough input: position control with the roller servo's
// gains (Set_Pos_Gain, Set_Vel_Gains, then Set_Controller_Mode), or torque control. ODrive (0.5.x
// source, Controller::control_mode_updated from the Set_Controller_Mode handler) sets input_pos
// and pos_setpoint to the position estimate on a switch to position control, in closed loop too:
// the drive holds where it is until the next Set_Input_Pos, it does not return to a target from
// before. A switch to torque control keeps the latest input torque until the next Set_Input_Torque.
void OdriveMaster::PushMotor2Mode(Motor2Mode mode, Frames* out) {
  const std::uint8_t id = nodes_[kMotor2Node].node_id;
  if (mode == Motor2Mode::kPosition) {
    out->Push(odrive::Encode(id, odrive::SetPosGain{setup_.motor2_pos_gain}));
    out->Push(odrive::Encode(id, odrive::SetVelGains{setup_.motor2_vel_gain, setup_.motor2_vel_integrator_gain}));
    out->Push(odrive::Encode(id, kPositionMode));
  } else {
    out->Push(odrive::Encode(id, kTorqueMode));
  }
  motor2_drive_mode_ = mode;
}

// Errors reported before our latest Clear_Errors are superseded, one rule for both: a Get_Error
// counts once it came after a heartbeat later than the Clear_Errors. With a closed-loop request the
// drive's answer is its next heartbeat (asked for by RTR after the Clear_Errors): until it comes,
// nothing shows; while idle (ClearDriveErrorsWhileIdle) the latest heartbeat shows as it is.
std::uint32_t OdriveMaster::ReportedError(int index) const {
  const CanNodeView& n = nodes_[index];
  const std::uint32_t since = closed_loop_requested_ ? heartbeats_at_request_[index] : cleared_at_heartbeat_[index];
  if (closed_loop_requested_ && n.heartbeats <= since) return 0u;
  std::uint32_t bits = n.heartbeat.axis_error;
  if (n.error_reports != 0 && (since == 0 || n.heartbeats_at_error_report > since)) {
    bits |= n.error_status.active_errors | n.error_status.disarm_reason;
  }
  return bits;
}

bool OdriveMaster::Confirmed(int index) const {
  const CanNodeView& n = nodes_[index];
  if (n.heartbeats <= heartbeats_at_request_[index]) return false;  // no heartbeat since the request
  if (n.heartbeat.axis_error != 0) return false;
  if (n.is_motor && n.heartbeat.axis_state != kClosedLoop) return false;
  return n.estimates > estimates_at_request_[index];
}

void OdriveMaster::BeginBringup(std::uint64_t now_us) {
  phase_ = Phase::kWaitHeartbeats;
  bringup_start_us_ = now_us;
  last_feed_us_ = now_us;
  failure_[0] = '\0';
}

// "node N (name): what", with the bring-up timeout when that is what ended it, and the drive's
// error and state where they tell why.
OdriveMaster::BringupStatus OdriveMaster::Fail(int index, const char* what, bool with_state, bool timed_out) {
  const CanNodeView& n = nodes_[index];
  int len = std::snprintf(failure_, sizeof failure_, "node %d (%s): %s", static_cast<int>(n.node_id),
                          CanNodeName(index), what);
  if (timed_out && len > 0 && static_cast<std::size_t>(len) < sizeof failure_) {
    len += std::snprintf(failure_ + len, sizeof failure_ - static_cast<std::size_t>(len), " [bring-up timeout %.3g s]",
                         config_.master.bringup_timeout_s);
  }
  if (with_state && len > 0 && static_cast<std::size_t>(len) < sizeof failure_) {
    std::snprintf(failure_ + len, sizeof failure_ - static_cast<std::size_t>(len),
                  "; axis error 0x%08x (%s), state %s", static_cast<unsigned>(n.heartbeat.axis_error),
                  odrive::FirstErrorName(n.heartbeat.axis_error), odrive::AxisStateName(n.heartbeat.axis_state));
  }
  phase_ = Phase::kFailed;
  return BringupStatus::kFailed;
}

OdriveMaster::BringupStatus OdriveMaster::StepBringup(std::uint64_t now_us, Frames* out) {
  const bool timed_out = Expired(bringup_start_us_, now_us, config_.master.bringup_timeout_s);
  switch (phase_) {
    case Phase::kIdle:
      BeginBringup(now_us);
      return StepBringup(now_us, out);
    case Phase::kWaitHeartbeats:
      for (int i = 0; i < kCanNodeCount; ++i) {
        if (nodes_[i].heartbeats == 0) {
          if (!timed_out) return BringupStatus::kRunning;
          return Fail(i, "no heartbeat (check wiring, node id and bitrate)", false);
        }
      }
      if (!plan_.enabled) {
        StartClosedLoop(now_us, out);
        return BringupStatus::kRunning;
      }
      for (int i = 0; i < kCanNodeCount; ++i) versions_at_ask_[i] = nodes_[i].versions;
      mismatches_ = 0;
      for (const CanNodeView& n : nodes_) out->Push(odrive::EncodeRequest(n.node_id, Cmd::kGetVersion));
      version_asked_us_ = now_us;
      phase_ = Phase::kCheckVersion;
      return BringupStatus::kRunning;
    case Phase::kCheckVersion: return StepVersionCheck(now_us, timed_out, out);
    case Phase::kCheckSettings: return StepSettingsCheck(now_us, timed_out, out);
    case Phase::kWaitClosedLoop: {
      // Feed the drives' watchdogs while they switch.
      if (Expired(last_feed_us_, now_us, config_.drives.watchdog_timeout_s * 0.25)) {
        PushTorques(0.0, 0.0, out);
        last_feed_us_ = now_us;
      }
      bool all = true;
      for (int i = 0; i < kCanNodeCount; ++i) {
        if (Confirmed(i)) continue;
        all = false;
        const CanNodeView& n = nodes_[i];
        const std::uint32_t since = n.heartbeats - heartbeats_at_request_[i];
        if (n.is_motor && since >= kHeartbeatsToRefuse && n.heartbeat.axis_error != 0 &&
            n.heartbeat.axis_state != kClosedLoop) {
          return Fail(i, "refused closed loop", true, false);
        }
        if (!n.is_motor && since >= kHeartbeatsToRefuse && n.heartbeat.axis_error != 0) {
          return Fail(i, "still reports an error after Clear_Errors", true, false);
        }
        if (timed_out) {
          if (since == 0) return Fail(i, "no heartbeat since the closed-loop request", false);
          if (n.estimates == estimates_at_request_[i]) {
            return Fail(i, "no encoder estimates (check encoder_msg_rate_ms)", false);
          }
          return Fail(i, "not ready in time", true);
        }
      }
      if (!all) return BringupStatus::kRunning;
      phase_ = Phase::kDone;
      return BringupStatus::kDone;
    }
    case Phase::kDone: return BringupStatus::kDone;
    case Phase::kFailed: return BringupStatus::kFailed;
  }
  return BringupStatus::kFailed;
}

void OdriveMaster::StartClosedLoop(std::uint64_t now_us, Frames* out) {
  RequestClosedLoop(now_us, out);
  PushTorques(0.0, 0.0, out);
  last_feed_us_ = now_us;
  phase_ = Phase::kWaitClosedLoop;
}

// An unanswered request is asked again after this long (a frame lost on a busy bus).
constexpr double kAskAgainS = 0.05;

OdriveMaster::BringupStatus OdriveMaster::StepVersionCheck(std::uint64_t now_us, bool timed_out, Frames* out) {
  bool all = true;
  for (int i = 0; i < kCanNodeCount; ++i) {
    const CanNodeView& n = nodes_[i];
    if (n.versions > versions_at_ask_[i]) {
      char why[200];
      if (!DriveVersionMatches(plan_, n.version, why, sizeof why)) return Fail(i, why, false, false);
      continue;
    }
    all = false;
    if (timed_out) return Fail(i, "no answer to Get_Version", false);
  }
  if (!all) {
    if (Expired(version_asked_us_, now_us, kAskAgainS)) {
      for (int i = 0; i < kCanNodeCount; ++i) {
        if (nodes_[i].versions == versions_at_ask_[i]) out->Push(odrive::EncodeRequest(nodes_[i].node_id, Cmd::kGetVersion));
      }
      version_asked_us_ = now_us;
    }
    return BringupStatus::kRunning;
  }
  // The velocity limits are among the settings read back: set them first (the drives are idle).
  PushLimits(out);
  for (int i = 0; i < kCanNodeCount; ++i) {
    reading_[i] = NextCheck(i, -1);
    if (reading_[i] >= 0) SendRead(i, now_us, out);
  }
  phase_ = Phase::kCheckSettings;
  return BringupStatus::kRunning;
}

int OdriveMaster::NextCheck(int index, int after) const {
  for (int k = after + 1; k < plan_.count; ++k) {
    if (plan_.items[k].setting.node_index == index) return k;
  }
  return -1;
}

void OdriveMaster::SendRead(int index, std::uint64_t now_us, Frames* out) {
  odrive::RxSdo read;
  read.opcode = odrive::RxSdo::kRead;
  read.endpoint_id = plan_.items[reading_[index]].endpoint_id;
  out->Push(odrive::Encode(nodes_[index].node_id, read));
  read_sent_us_[index] = now_us;
  sdo_at_read_[index] = nodes_[index].sdo_replies;
}

// The first setting that differs is named; the check reads on, and the refusal counts the others.
void OdriveMaster::NoteMismatch(int index, const DriveSettingCheck& check, double actual) {
  if (mismatches_++ != 0) return;
  std::snprintf(failure_, sizeof failure_, "node %d (%s): %s is %.9g, the firmware needs %.9g (%s)",
                static_cast<int>(nodes_[index].node_id), CanNodeName(index), check.setting.path, actual,
                HeldEndpointValue(check.type, check.setting.value),
                check.setting.source);
}

OdriveMaster::BringupStatus OdriveMaster::FailSettings() {
  const std::size_t len = std::strlen(failure_);
  if (mismatches_ > 1) {
    std::snprintf(failure_ + len, sizeof failure_ - len, ", and %d more setting(s) differ: vsa_drives check lists "
                  "them, vsa_drives apply sets them", mismatches_ - 1);
  } else {
    std::snprintf(failure_ + len, sizeof failure_ - len, ": vsa_drives apply sets it");
  }
  phase_ = Phase::kFailed;
  return BringupStatus::kFailed;
}

OdriveMaster::BringupStatus OdriveMaster::StepSettingsCheck(std::uint64_t now_us, bool timed_out, Frames* out) {
  bool all = true;
  for (int i = 0; i < kCanNodeCount; ++i) {
    while (reading_[i] >= 0) {
      const DriveSettingCheck& check = plan_.items[reading_[i]];
      const CanNodeView& n = nodes_[i];
      if (n.sdo_replies > sdo_at_read_[i] && n.sdo.endpoint_id == check.endpoint_id) {
        const double actual = DecodeEndpointValue(check.type, n.sdo.value_bits);
        if (!EndpointValueMatches(check.type, check.setting.value, actual)) NoteMismatch(i, check, actual);
        reading_[i] = NextCheck(i, reading_[i]);
        if (reading_[i] >= 0) SendRead(i, now_us, out);
        continue;
      }
      if (timed_out) {
        char what[200];
        std::snprintf(what, sizeof what, "no answer to the read of %s (endpoint %u of %d.%d.%d's endpoint file)",
                      check.setting.path, static_cast<unsigned>(check.endpoint_id), plan_.fw_major, plan_.fw_minor,
                      plan_.fw_revision);
        return Fail(i, what, false);
      }
      if (Expired(read_sent_us_[i], now_us, kAskAgainS)) SendRead(i, now_us, out);
      break;
    }
    if (reading_[i] >= 0) all = false;
  }
  if (!all) return BringupStatus::kRunning;
  if (mismatches_ != 0) return FailSettings();
  StartClosedLoop(now_us, out);
  return BringupStatus::kRunning;
}

// Motor 2's estimates come at their own (lower) rate with the roller servo in the drive: a cycle
// without one is stale once an estimate is late by one of their periods (counted in cycles, Fill
// runs once a cycle, so lockstep is exact): at the control rate that is the first cycle without.
bool OdriveMaster::Motor2Fresh() const {
  const CanNodeView& n = nodes_[kMotor2Node];
  if (n.estimate_fresh) return true;
  if (!setup_.motor2_position_mode || n.estimates == 0) return false;
  return fills_since_motor2_estimate_ + 2 < 2 * motor2_estimate_every_cycles_;
}

bool OdriveMaster::HaveFreshEstimates() const {
  for (int i = 0; i < kCanNodeCount; ++i) {
    if (i == kMotor2Node && setup_.motor2_position_mode) continue;  // it does not pace the cycle
    if (!nodes_[i].estimate_fresh) return false;
  }
  return true;
}

void OdriveMaster::Fill(std::uint64_t now_us, Feedback* fb) {
  AxisFeedback* axes[kCanNodeCount] = {&fb->motor1, &fb->motor2, &fb->link};
  std::uint32_t health = 0;
  std::uint64_t measured_us = 0;
  fb->readings_skipped = false;
  for (int i = 0; i < kCanNodeCount; ++i) {
    CanNodeView& n = nodes_[i];
    axes[i]->position_rad = static_cast<double>(n.estimate.pos_rev) * kTwoPi;
    axes[i]->velocity_rad_per_s = static_cast<double>(n.estimate.vel_rev_per_s) * kTwoPi;
    if (i == kMotor2Node) {
      if (!Motor2Fresh()) health |= kHealthFeedbackStale;
      fills_since_motor2_estimate_ = n.estimate_fresh ? 0 : fills_since_motor2_estimate_ + 1;
    } else if (!n.estimate_fresh) {
      health |= kHealthFeedbackStale;
    } else if (n.estimates_at_fill != 0 && n.estimates - n.estimates_at_fill > 1) {
      // A drive sends its estimates at a fixed rate, the control rate: more than one since the
      // last cycle and the one used is not the next after the last (this side was late). The
      // first cycle (after the bring-up's) has no last one.
      fb->readings_skipped = true;
    }
    n.estimates_at_fill = n.estimates;
    const double timeout_s = config_.master.heartbeat_timeout_s;
    if (n.estimates == 0 || Expired(n.estimate_us, now_us, timeout_s) || n.heartbeats == 0 ||
        Expired(n.heartbeat_us, now_us, timeout_s)) {
      health |= kHealthFeedbackLost;
    }
    fb->drive_error[i] = ReportedError(i);
    if (fb->drive_error[i] != 0) health |= kHealthDriveFault;
    if (n.is_motor && closed_loop_requested_ && n.heartbeat.axis_state != kClosedLoop &&
        (confirmed_[i] || Expired(request_us_, now_us, config_.master.bringup_timeout_s))) {
      health |= kHealthDriveNotReady;
    }
    if (n.estimate_us > measured_us) measured_us = n.estimate_us;
    n.estimate_fresh = false;
  }
  fb->motor1_torque_Nm = static_cast<double>(nodes_[kMotor1Node].torques.torque_estimate_Nm);
  fb->motor2_torque_Nm = static_cast<double>(nodes_[kMotor2Node].torques.torque_estimate_Nm);
  fb->utime = measured_us != 0 ? measured_us : now_us;
  fb->health = health;
  fb->frames_ignored = frames_ignored_;
}

void OdriveMaster::Command(const MotorCommand& command, std::uint64_t now_us, Frames* out) {
  if (command.enable && !closed_loop_requested_) {
    RequestClosedLoop(now_us, out);
  } else if (!command.enable && closed_loop_requested_) {
    const odrive::SetAxisState idle{static_cast<std::uint32_t>(AxisState::kIdle)};
    for (const CanNodeView& n : nodes_) {
      if (n.is_motor) out->Push(odrive::Encode(n.node_id, idle));
    }
    closed_loop_requested_ = false;
  }
  if (!command.enable) {
    PushTorques(0.0, 0.0, out);
    ClearDriveErrorsWhileIdle(out);
    return;
  }
  if (command.motor2_mode != motor2_drive_mode_) {
    // The command wants motor 2 in the other mode (homing drives it in torque with the roller
    // servo in the drive, then hands it back): switch the drive, then this cycle's input in the
    // new mode, a position target at once (the drive holds its estimate until it arrives).
    PushMotor2Mode(command.motor2_mode, out);
    motor2_countdown_ = 0;
  }
  if (motor2_drive_mode_ == Motor2Mode::kPosition) {
    out->Push(odrive::Encode(nodes_[kMotor1Node].node_id, odrive::SetInputTorque{FiniteOrZero(command.motor1_torque_Nm)}));
    if (motor2_countdown_ == 0) {
      PushMotor2Position(command, out);
      motor2_countdown_ = motor2_every_cycles_;
    }
    --motor2_countdown_;
  } else {
    PushTorques(command.motor1_torque_Nm, command.motor2_torque_Nm, out);
  }
}

void OdriveMaster::PushMotor2Position(const MotorCommand& command, Frames* out) {
  const std::uint8_t id = nodes_[kMotor2Node].node_id;
  if (command.motor2_mode != Motor2Mode::kPosition || !std::isfinite(command.motor2_pos_rad)) {
    // No target this cycle (a non-finite one; Command switches the drive for a torque command):
    // keep the drive's own target, with the torque as feed-forward.
    out->Push(odrive::Encode(id, odrive::SetInputTorque{FiniteOrZero(command.motor2_torque_Nm)}));
    return;
  }
  odrive::SetInputPos m;
  m.input_pos_rev = static_cast<float>(command.motor2_pos_rad / kTwoPi);
  m.vel_ff_counts = odrive::ToFeedForwardCounts(command.motor2_vel_ff_rad_per_s / kTwoPi, config_.drives.input_vel_scale);
  m.torque_ff_counts = odrive::ToFeedForwardCounts(command.motor2_torque_Nm, config_.drives.input_torque_scale);
  out->Push(odrive::Encode(id, m));
}

// A drive keeps its error until it is told Clear_Errors. While the controller has the drives
// disabled (a latched fault, or idle) a passing error is cleared at the drive, once per heartbeat
// that reports it, so that the operator's clear_faults can succeed; the controller keeps its own
// latched fault with the bits, and an error that persists comes back in the next heartbeat.
void OdriveMaster::ClearDriveErrorsWhileIdle(Frames* out) {
  for (int i = 0; i < kCanNodeCount; ++i) {
    const CanNodeView& n = nodes_[i];
    if (ReportedError(i) == 0 || n.heartbeats <= cleared_at_heartbeat_[i]) continue;
    out->Push(odrive::Encode(n.node_id, odrive::ClearErrors{}));
    cleared_at_heartbeat_[i] = n.heartbeats;
  }
}

void OdriveMaster::StopFrames(Frames* out) {
  PushTorques(0.0, 0.0, out);
  const odrive::SetAxisState idle{static_cast<std::uint32_t>(AxisState::kIdle)};
  for (const CanNodeView& n : nodes_) {
    if (n.is_motor) out->Push(odrive::Encode(n.node_id, idle));
  }
  closed_loop_requested_ = false;
}

void OdriveMaster::EstopFrames(Frames* out) {
  for (const CanNodeView& n : nodes_) {
    if (n.is_motor) out->Push(odrive::Encode(n.node_id, odrive::Estop{}));
  }
  closed_loop_requested_ = false;
}

}  // namespace vsa
