// SPDX-License-Identifier: Apache-2.0
// Commands: validation (refuse or clamp, with a reason) and their effect on the mode.
#include <algorithm>
#include <cmath>

#include "vsa/control/controller.h"

namespace vsa {
namespace {

bool AllFinite(const ActuatorCommand& c) {
  const double values[] = {c.equilibrium_rad,        c.stiffness_Nm_per_rad,   c.torque_Nm,
                           c.sweep_k_min_Nm_per_rad, c.sweep_k_max_Nm_per_rad, c.sweep_period_s};
  return std::all_of(std::begin(values), std::end(values), [](double v) { return std::isfinite(v); });
}

// Clamps *value into [lo, hi]; the first clamp of a command names its reason.
void Clamp(double* value, double lo, double hi, CommandReason why, CommandReason* reason) {
  const double clamped = std::clamp(*value, lo, hi);
  if (clamped != *value && *reason == CommandReason::kAccepted) *reason = why;
  *value = clamped;
}

}  // namespace

CommandReason Controller::Submit(const ActuatorCommand& command, std::uint64_t now_us) {
  status_.last_command_sequence = command.sequence;
  status_.last_command_utime = now_us;
  ActuatorCommand clamped = command;
  const CommandReason reason = Check(command, &clamped);
  status_.last_command_reason = reason;
  if (IsRefusal(reason)) {
    ++status_.commands_refused;
    return reason;
  }
  ++status_.commands_accepted;
  if (reason != CommandReason::kAccepted) ++status_.commands_clamped;
  have_sequence_ = true;
  last_sequence_ = command.sequence;
  silence_s_ = 0.0;
  status_.watchdog_tripped = false;
  Apply(clamped);
  return reason;
}

CommandReason Controller::Check(const ActuatorCommand& command, ActuatorCommand* c) {
  if (!AllFinite(command)) return CommandReason::kNotFinite;
  if (command.mode >= kModeCount) return CommandReason::kUnknownMode;
  // Sequence numbers wrap; after the watchdog tripped any sequence starts a new session.
  const auto ahead = static_cast<std::int32_t>(command.sequence - last_sequence_);
  if (have_sequence_ && !status_.watchdog_tripped && ahead <= 0) return CommandReason::kStaleSequence;
  if (command.clear_faults) {
    status_.faults = config_ok_ ? std::uint32_t{0} : std::uint32_t{kFaultConfig};
    for (std::uint32_t& bits : status_.drive_error) bits = 0;
    monitor_.Restart();
    plausibility_.Restart();
  }
  if (status_.faults != 0) return CommandReason::kFaulted;

  const auto mode = static_cast<Mode>(command.mode);
  if (mode == Mode::kIdle) return CommandReason::kAccepted;
  if (!have_estimate_) return CommandReason::kInvalidInState;
  if (mode == Mode::kHome) return CommandReason::kAccepted;
  if (mode == Mode::kZero) {
    if (status_.mode != Mode::kIdle) return CommandReason::kInvalidInState;
    const double rest = config_.control.zero_rest_speed_rad_per_s;
    if (!(std::fabs(status_.dq_m1_rad_per_s) < rest && std::fabs(status_.dq_l_rad_per_s) < rest)) {
      return CommandReason::kNotAtRest;
    }
    return CommandReason::kAccepted;
  }
  if (!status_.homed || status_.mode == Mode::kHome) return CommandReason::kNotHomed;
  if (status_.mode == Mode::kIdle && (mode == Mode::kTorque || mode == Mode::kSweep)) {
    return CommandReason::kInvalidInState;
  }

  CommandReason reason = CommandReason::kAccepted;
  const double k_lo = status_.k_lo_Nm_per_rad;
  const double k_hi = status_.k_hi_Nm_per_rad;
  switch (mode) {
    case Mode::kPosition:
      Clamp(&c->equilibrium_rad, config_.link.position_min_rad, config_.link.position_max_rad,
            CommandReason::kEquilibriumOutOfRange, &reason);
      Clamp(&c->stiffness_Nm_per_rad, k_lo, k_hi, CommandReason::kStiffnessOutOfRange, &reason);
      break;
    case Mode::kTorque: {
      Clamp(&c->stiffness_Nm_per_rad, k_lo, k_hi, CommandReason::kStiffnessOutOfRange, &reason);
      const double torque_max = TorqueMax(c->stiffness_Nm_per_rad);
      Clamp(&c->torque_Nm, -torque_max, torque_max, CommandReason::kTorqueOutOfRange, &reason);
      break;
    }
    case Mode::kSweep: {
      const ControlConfig& k = config_.control;
      if (!(command.sweep_period_s >= k.sweep_period_min_s && command.sweep_period_s <= k.sweep_period_max_s)) {
        return CommandReason::kSweepPeriodOutOfRange;
      }
      Clamp(&c->sweep_k_min_Nm_per_rad, k_lo, k_hi, CommandReason::kStiffnessOutOfRange, &reason);
      Clamp(&c->sweep_k_max_Nm_per_rad, k_lo, k_hi, CommandReason::kStiffnessOutOfRange, &reason);
      if (!(c->sweep_k_min_Nm_per_rad < c->sweep_k_max_Nm_per_rad)) return CommandReason::kSweepRangeInvalid;
      break;
    }
    case Mode::kIdle:
    case Mode::kHold:
    case Mode::kHome:
    case Mode::kZero:
      break;
  }
  return reason;
}

void Controller::Apply(const ActuatorCommand& c) {
  const auto mode = static_cast<Mode>(c.mode);
  const bool was_torque = status_.mode == Mode::kTorque;
  if (mode == Mode::kHome) {
    // Repeated while homing (a heartbeat): homing goes on.
    if (status_.mode != Mode::kHome) StartHoming();
    return;
  }
  if (mode == Mode::kZero) {
    // Here the link reads 0 and the deflection 0; the estimate follows from the next feedback.
    status_.motor1_zero_rad = raw_q_m1_rad_;
    status_.link_zero_rad = raw_q_l_rad_;
    ++status_.calibrations;
    load_observer_.Reset();  // it was fed the torque of the old zeros' deflection
    return;
  }
  Enter(mode);
  switch (mode) {
    case Mode::kPosition:
      equilibrium_target_rad_ = c.equilibrium_rad;
      stiffness_target_ = c.stiffness_Nm_per_rad;
      break;
    case Mode::kTorque:
      stiffness_target_ = c.stiffness_Nm_per_rad;
      torque_target_Nm_ = c.torque_Nm;
      // Newton's start: the linear guess on entering, last cycle's answer after that.
      if (!was_torque && status_.k_Nm_per_rad > 0.0) delta_torque_rad_ = -c.torque_Nm / status_.k_Nm_per_rad;
      break;
    case Mode::kSweep:
      sweep_k_min_ = c.sweep_k_min_Nm_per_rad;
      sweep_k_max_ = c.sweep_k_max_Nm_per_rad;
      sweep_period_s_ = c.sweep_period_s;
      break;
    case Mode::kIdle:
    case Mode::kHold:
    case Mode::kHome:
    case Mode::kZero:
      break;
  }
}

}  // namespace vsa
