// SPDX-License-Identifier: Apache-2.0
// Stable, human-readable names of the control core's enums (telemetry, CLI, logs).
#include "vsa/control/command.h"
#include "vsa/control/status.h"

namespace vsa {

const char* ModeName(Mode mode) {
  switch (mode) {
    case Mode::kIdle: return "idle";
    case Mode::kHold: return "hold";
    case Mode::kPosition: return "position";
    case Mode::kTorque: return "torque";
    case Mode::kSweep: return "sweep";
    case Mode::kHome: return "home";
    case Mode::kZero: return "zero";
  }
  return "unknown";
}

const char* CommandReasonName(CommandReason reason) {
  switch (reason) {
    case CommandReason::kAccepted: return "accepted";
    case CommandReason::kNotFinite: return "not_finite";
    case CommandReason::kUnknownMode: return "unknown_mode";
    case CommandReason::kStaleSequence: return "stale_sequence";
    case CommandReason::kStiffnessOutOfRange: return "stiffness_out_of_range";
    case CommandReason::kEquilibriumOutOfRange: return "equilibrium_out_of_range";
    case CommandReason::kTorqueOutOfRange: return "torque_out_of_range";
    case CommandReason::kFaulted: return "faulted";
    case CommandReason::kInvalidInState: return "invalid_in_state";
    case CommandReason::kSweepRangeInvalid: return "sweep_range_invalid";
    case CommandReason::kSweepPeriodOutOfRange: return "sweep_period_out_of_range";
    case CommandReason::kNotHomed: return "not_homed";
    case CommandReason::kNotAtRest: return "not_at_rest";
  }
  return "unknown";
}

bool IsRefusal(CommandReason reason) {
  switch (reason) {
    case CommandReason::kAccepted:
    case CommandReason::kStiffnessOutOfRange:
    case CommandReason::kEquilibriumOutOfRange:
    case CommandReason::kTorqueOutOfRange:
      return false;
    default:
      return true;
  }
}

const char* FaultBitName(std::uint32_t bit) {
  switch (bit) {
    case kFaultFeedbackTimeout: return "feedback_timeout";
    case kFaultDrive: return "drive";
    case kFaultBus: return "bus";
    case kFaultDeflectionLimit: return "deflection_limit";
    case kFaultRollerTravel: return "roller_travel";
    case kFaultLinkRange: return "link_range";
    case kFaultOverspeed: return "overspeed";
    case kFaultBadFeedback: return "bad_feedback";
    case kFaultConfig: return "config";
    case kFaultHoming: return "homing";
    case kFaultScrewJam: return "screw_jam";
    case kFaultEncoderStuck: return "encoder_stuck";
    case kFaultEncoderNoise: return "encoder_noise";
    case kFaultTorqueResidual: return "torque_residual";
    case kFaultReadingAge: return "reading_age";
    case kFaultStiffnessMismatch: return "stiffness_mismatch";
    default: return "unknown";
  }
}

}  // namespace vsa
