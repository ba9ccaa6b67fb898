// SPDX-License-Identifier: Apache-2.0
#include "vsa/app/lcm/translate.h"

#include <cstdint>
#include <limits>
#include <type_traits>

#include "vsa/control/io.h"

namespace vsa::lcm_bridge {
namespace {

using vsa_lcm::actuator_command_t;
using vsa_lcm::event_t;
using vsa_lcm::telemetry_t;

// The .lcm constants mirror the C++ enums; these keep them from drifting apart.
constexpr bool Same(std::int64_t lcm_value, std::int64_t cpp_value) { return lcm_value == cpp_value; }
template <typename E> constexpr std::int64_t Int(E value) { return static_cast<std::int64_t>(value); }
static_assert(Same(actuator_command_t::MODE_IDLE, Int(Mode::kIdle)));
static_assert(Same(actuator_command_t::MODE_HOLD, Int(Mode::kHold)));
static_assert(Same(actuator_command_t::MODE_POSITION, Int(Mode::kPosition)));
static_assert(Same(actuator_command_t::MODE_TORQUE, Int(Mode::kTorque)));
static_assert(Same(actuator_command_t::MODE_SWEEP, Int(Mode::kSweep)));
static_assert(Same(actuator_command_t::MODE_HOME, Int(Mode::kHome)));
static_assert(Same(actuator_command_t::MODE_ZERO, Int(Mode::kZero)));
static_assert(kModeCount == 7, "a new Mode needs its MODE_* in actuator_command_t.lcm");
static_assert(Same(telemetry_t::REASON_ACCEPTED, Int(CommandReason::kAccepted)));
static_assert(Same(telemetry_t::REASON_NOT_FINITE, Int(CommandReason::kNotFinite)));
static_assert(Same(telemetry_t::REASON_UNKNOWN_MODE, Int(CommandReason::kUnknownMode)));
static_assert(Same(telemetry_t::REASON_STALE_SEQUENCE, Int(CommandReason::kStaleSequence)));
static_assert(Same(telemetry_t::REASON_STIFFNESS_OUT_OF_RANGE, Int(CommandReason::kStiffnessOutOfRange)));
static_assert(Same(telemetry_t::REASON_EQUILIBRIUM_OUT_OF_RANGE, Int(CommandReason::kEquilibriumOutOfRange)));
static_assert(Same(telemetry_t::REASON_TORQUE_OUT_OF_RANGE, Int(CommandReason::kTorqueOutOfRange)));
static_assert(Same(telemetry_t::REASON_FAULTED, Int(CommandReason::kFaulted)));
static_assert(Same(telemetry_t::REASON_INVALID_IN_STATE, Int(CommandReason::kInvalidInState)));
static_assert(Same(telemetry_t::REASON_SWEEP_RANGE_INVALID, Int(CommandReason::kSweepRangeInvalid)));
static_assert(Same(telemetry_t::REASON_SWEEP_PERIOD_OUT_OF_RANGE, Int(CommandReason::kSweepPeriodOutOfRange)));
static_assert(Same(telemetry_t::REASON_NOT_HOMED, Int(CommandReason::kNotHomed)));
static_assert(Same(telemetry_t::REASON_NOT_AT_REST, Int(CommandReason::kNotAtRest)));
static_assert(kCommandReasonCount == 13, "a new CommandReason needs its REASON_* in telemetry_t.lcm");
static_assert(Same(telemetry_t::FAULT_FEEDBACK_TIMEOUT, kFaultFeedbackTimeout));
static_assert(Same(telemetry_t::FAULT_DRIVE, kFaultDrive));
static_assert(Same(telemetry_t::FAULT_BUS, kFaultBus));
static_assert(Same(telemetry_t::FAULT_DEFLECTION_LIMIT, kFaultDeflectionLimit));
static_assert(Same(telemetry_t::FAULT_ROLLER_TRAVEL, kFaultRollerTravel));
static_assert(Same(telemetry_t::FAULT_LINK_RANGE, kFaultLinkRange));
static_assert(Same(telemetry_t::FAULT_OVERSPEED, kFaultOverspeed));
static_assert(Same(telemetry_t::FAULT_BAD_FEEDBACK, kFaultBadFeedback));
static_assert(Same(telemetry_t::FAULT_CONFIG, kFaultConfig));
static_assert(Same(telemetry_t::FAULT_HOMING, kFaultHoming));
static_assert(Same(telemetry_t::FAULT_SCREW_JAM, kFaultScrewJam));
static_assert(Same(telemetry_t::FAULT_ENCODER_STUCK, kFaultEncoderStuck));
static_assert(Same(telemetry_t::FAULT_ENCODER_NOISE, kFaultEncoderNoise));
static_assert(Same(telemetry_t::FAULT_TORQUE_RESIDUAL, kFaultTorqueResidual));
static_assert(Same(telemetry_t::FAULT_READING_AGE, kFaultReadingAge));
static_assert(Same(telemetry_t::FAULT_STIFFNESS_MISMATCH, kFaultStiffnessMismatch));
static_assert(Same(telemetry_t::HOMING_NONE, Int(HomingPhase::kNone)));
static_assert(Same(telemetry_t::HOMING_APPROACH, Int(HomingPhase::kApproach)));
static_assert(Same(telemetry_t::HOMING_BACKOFF, Int(HomingPhase::kBackoff)));
static_assert(Same(telemetry_t::HOMING_FAILED, Int(HomingPhase::kFailed)));
static_assert(Same(telemetry_t::HEALTH_FEEDBACK_STALE, kHealthFeedbackStale));
static_assert(Same(telemetry_t::HEALTH_FEEDBACK_LOST, kHealthFeedbackLost));
static_assert(Same(telemetry_t::HEALTH_DRIVE_FAULT, kHealthDriveFault));
static_assert(Same(telemetry_t::HEALTH_DRIVE_NOT_READY, kHealthDriveNotReady));
static_assert(Same(telemetry_t::HEALTH_BUS_ERROR, kHealthBusError));
static_assert(Same(telemetry_t::HEALTH_TX_OVERRUN, kHealthTxOverrun));
static_assert(Same(event_t::KIND_FAULTS, Int(EventKind::kFaults)));
static_assert(Same(event_t::KIND_COMMAND, Int(EventKind::kCommand)));
static_assert(Same(event_t::KIND_LINK_REFUSAL, Int(EventKind::kLinkRefusal)));
static_assert(Same(event_t::LINK_UNDECODABLE, Int(LinkRefusal::kUndecodable)));
static_assert(Same(event_t::LINK_UNSIGNED, Int(LinkRefusal::kUnsigned)));
static_assert(Same(event_t::LINK_BAD_TAG, Int(LinkRefusal::kBadTag)));
static_assert(Same(event_t::LINK_REPLAYED, Int(LinkRefusal::kReplayed)));
static_assert(Same(event_t::LINK_EXPIRED, Int(LinkRefusal::kExpired)));
static_assert(Same(event_t::LINK_SEQUENCE_OUT_OF_RANGE, Int(LinkRefusal::kSequenceOutOfRange)));
static_assert(kLinkRefusalCount == 7, "a new LinkRefusal needs its LINK_* in event_t.lcm");

// LCM has only signed integers: unsigned fields travel as their bits.
std::int32_t Bits(std::uint32_t value) { return static_cast<std::int32_t>(value); }
std::uint32_t Bits(std::int32_t value) { return static_cast<std::uint32_t>(value); }

std::uint32_t SequenceFromLcm(std::int64_t sequence) {
  if (sequence < 0 || sequence > std::numeric_limits<std::uint32_t>::max()) return 0;
  return static_cast<std::uint32_t>(sequence);
}

Mode ModeFromLcm(std::int32_t mode) {
  if (mode < 0 || mode >= kModeCount) return Mode::kIdle;
  return static_cast<Mode>(mode);
}

LinkRefusal LinkRefusalFromLcm(std::int32_t why) {
  if (why < 0 || why >= kLinkRefusalCount) return LinkRefusal::kNone;
  return static_cast<LinkRefusal>(why);
}

CommandReason ReasonFromLcm(std::int32_t reason) {
  if (reason < 0 || reason >= kCommandReasonCount) return CommandReason::kInvalidInState;
  return static_cast<CommandReason>(reason);
}

}  // namespace

vsa_lcm::actuator_command_t ToLcm(const ActuatorCommand& command) {
  actuator_command_t out{};
  out.utime = static_cast<std::int64_t>(command.utime);
  out.sequence = command.sequence;
  out.mode = command.mode;
  out.equilibrium_rad = command.equilibrium_rad;
  out.stiffness_Nm_per_rad = command.stiffness_Nm_per_rad;
  out.torque_Nm = command.torque_Nm;
  out.sweep_k_min_Nm_per_rad = command.sweep_k_min_Nm_per_rad;
  out.sweep_k_max_Nm_per_rad = command.sweep_k_max_Nm_per_rad;
  out.sweep_period_s = command.sweep_period_s;
  out.clear_faults = command.clear_faults ? 1 : 0;
  return out;
}

ActuatorCommand FromLcm(const vsa_lcm::actuator_command_t& message) {
  ActuatorCommand out;
  out.utime = static_cast<std::uint64_t>(message.utime);
  out.sequence = SequenceFromLcm(message.sequence);
  out.mode = (message.mode >= 0 && message.mode <= 255) ? static_cast<std::uint8_t>(message.mode)
                                                         : std::uint8_t{255};
  out.equilibrium_rad = message.equilibrium_rad;
  out.stiffness_Nm_per_rad = message.stiffness_Nm_per_rad;
  out.torque_Nm = message.torque_Nm;
  out.sweep_k_min_Nm_per_rad = message.sweep_k_min_Nm_per_rad;
  out.sweep_k_max_Nm_per_rad = message.sweep_k_max_Nm_per_rad;
  out.sweep_period_s = message.sweep_period_s;
  out.clear_faults = message.clear_faults != 0;
  return out;
}

namespace {

// Telemetry, both ways, from one list: status and loop statistics field for field (names as in
// ControllerStatus::Visit and LoopStats, which the translate test holds this list to).
template <typename Sample, typename Message, typename Op> void WalkTelemetry(Sample& t, Message& m, Op&& op) {
  auto& s = t.status;
  auto& l = t.loop;
  op(t.utime_us, m.utime);
  op(s.cycle, m.cycle);
  op(s.mode, m.mode);
  op(s.faults, m.faults);
  op(s.health, m.health);
  for (int i = 0; i < 3; ++i) op(s.drive_error[i], m.drive_error[i]);
  op(s.last_command_reason, m.last_command_reason);
  op(s.last_command_sequence, m.last_command_sequence);
  op(s.commands_refused, m.commands_refused);
  op(s.watchdog_tripped, m.watchdog_tripped);
  op(s.q_m1_rad, m.q_m1_rad);
  op(s.dq_m1_rad_per_s, m.dq_m1_rad_per_s);
  op(s.q_m2_rad, m.q_m2_rad);
  op(s.dq_m2_rad_per_s, m.dq_m2_rad_per_s);
  op(s.q_l_rad, m.q_l_rad);
  op(s.dq_l_rad_per_s, m.dq_l_rad_per_s);
  op(s.delta_rad, m.delta_rad);
  op(s.x_r_m, m.x_r_m);
  op(s.k_Nm_per_rad, m.k_Nm_per_rad);
  op(s.tau_spring_Nm, m.tau_spring_Nm);
  op(s.tau_d_Nm, m.tau_d_Nm);
  op(s.delta_max_rad, m.delta_max_rad);
  op(s.equilibrium_ref_rad, m.equilibrium_ref_rad);
  op(s.stiffness_ref_Nm_per_rad, m.stiffness_ref_Nm_per_rad);
  op(s.x_r_ref_m, m.x_r_ref_m);
  op(s.torque_ref_Nm, m.torque_ref_Nm);
  op(s.motor1_torque_Nm, m.motor1_torque_Nm);
  op(s.motor2_torque_Nm, m.motor2_torque_Nm);
  op(s.motor1_power_W, m.motor1_power_W);
  op(s.motor2_power_W, m.motor2_power_W);
  op(s.motor1_electrical_W, m.motor1_electrical_W);
  op(s.motor2_electrical_W, m.motor2_electrical_W);
  op(s.motor1_work_J, m.motor1_work_J);
  op(s.motor2_work_J, m.motor2_work_J);
  op(s.motor1_energy_J, m.motor1_energy_J);
  op(s.motor2_energy_J, m.motor2_energy_J);
  op(s.enabled, m.enabled);
  op(s.commands_accepted, m.commands_accepted);
  op(s.commands_clamped, m.commands_clamped);
  op(s.last_command_utime, m.last_command_utime);
  op(s.period_s, m.period_s);
  op(s.bad_periods, m.bad_periods);
  op(s.stale_feedback_cycles, m.stale_feedback_cycles);
  op(s.equilibrium_target_rad, m.equilibrium_target_rad);
  op(s.stiffness_target_Nm_per_rad, m.stiffness_target_Nm_per_rad);
  op(s.delta_ref_rad, m.delta_ref_rad);
  op(s.x_r_lo_m, m.x_r_lo_m);
  op(s.k_lo_Nm_per_rad, m.k_lo_Nm_per_rad);
  op(s.k_hi_Nm_per_rad, m.k_hi_Nm_per_rad);
  op(s.torque_max_Nm, m.torque_max_Nm);
  op(s.tau_ext_Nm, m.tau_ext_Nm);
  op(s.motor1_drawn_J, m.motor1_drawn_J);
  op(s.motor2_drawn_J, m.motor2_drawn_J);
  op(s.homed, m.homed);
  op(s.homing_phase, m.homing_phase);
  op(s.screw_offset_m, m.screw_offset_m);
  op(s.motor1_zero_rad, m.motor1_zero_rad);
  op(s.link_zero_rad, m.link_zero_rad);
  op(s.calibrations, m.calibrations);
  op(s.reading_age_s, m.reading_age_s);
  for (int i = 0; i < 3; ++i) op(s.encoder_noise_rad[i], m.encoder_noise_rad[i]);
  op(s.torque_residual_Nm, m.torque_residual_Nm);
  op(s.suspect_shaft, m.suspect_shaft);
  op(s.stiffness_ratio, m.stiffness_ratio);
  op(s.stiffness_estimate_Nm_per_rad, m.stiffness_estimate_Nm_per_rad);
  op(s.stiffness_judged, m.stiffness_judged);
  op(s.stiffness_check_armed, m.stiffness_check_armed);
  op(l.read_s, m.read_s);
  op(l.compute_s, m.compute_s);
  op(l.compute_max_s, m.compute_max_s);
  op(l.lateness_s, m.lateness_s);
  op(l.lateness_max_s, m.lateness_max_s);
  op(l.overruns, m.overruns);
  op(l.telemetry_dropped, m.telemetry_dropped);
  op(l.commands_dropped, m.commands_dropped);
  op(l.events_dropped, m.events_dropped);
  op(l.commands_signed, m.commands_signed);
  op(l.commands_undecodable, m.commands_undecodable);
  op(l.commands_unsigned, m.commands_unsigned);
  op(l.commands_bad_tag, m.commands_bad_tag);
  op(l.commands_replayed, m.commands_replayed);
  op(l.commands_expired, m.commands_expired);
  op(l.commands_sequence_out_of_range, m.commands_sequence_out_of_range);
}

// One field, firmware -> LCM: LCM has only signed integers (unsigned values travel as their bits
// for 32-bit fields, as values for 64-bit ones), enums as their value, bools as 0/1.
template <typename To, typename From> To ToWire(From value) {
  if constexpr (std::is_same_v<From, bool>) {
    return value ? 1 : 0;
  } else {
    return static_cast<To>(value);
  }
}

// One field, LCM -> firmware: enums and sequence numbers outside their range become values the
// receiver refuses or recognises as unknown.
template <typename To, typename From> To FromWire(From value) {
  if constexpr (std::is_same_v<To, bool>) {
    return value != 0;
  } else if constexpr (std::is_same_v<To, Mode>) {
    return ModeFromLcm(value);
  } else if constexpr (std::is_same_v<To, CommandReason>) {
    return ReasonFromLcm(value);
  } else if constexpr (std::is_same_v<To, HomingPhase>) {
    return value >= 0 && value <= static_cast<std::int32_t>(HomingPhase::kFailed) ? static_cast<HomingPhase>(value)
                                                                                 : HomingPhase::kNone;
  } else {
    return static_cast<To>(value);
  }
}

}  // namespace

vsa_lcm::telemetry_t ToLcm(const TelemetrySample& sample) {
  telemetry_t out{};
  WalkTelemetry(sample, out, [](const auto& field, auto& wire) { wire = ToWire<std::remove_reference_t<decltype(wire)>>(field); });
  return out;
}

TelemetrySample FromLcm(const vsa_lcm::telemetry_t& message) {
  TelemetrySample out;
  WalkTelemetry(out, message, [](auto& field, const auto& wire) { field = FromWire<std::remove_reference_t<decltype(field)>>(wire); });
  return out;
}

vsa_lcm::event_t ToLcm(const Event& event) {
  event_t out{};
  out.utime = static_cast<std::int64_t>(event.utime_us);
  out.cycle = static_cast<std::int64_t>(event.cycle);
  out.kind = static_cast<std::int32_t>(event.kind);
  out.faults = Bits(event.faults);
  out.faults_raised = Bits(event.faults_raised);
  out.health = Bits(event.health);
  for (int i = 0; i < 3; ++i) out.drive_error[i] = Bits(event.drive_error[i]);
  out.command_sequence = event.command_sequence;
  out.command_mode = event.command_mode;
  out.command_reason = static_cast<std::int32_t>(event.command_reason);
  out.link_refusal = static_cast<std::int32_t>(event.link_refusal);
  return out;
}

Event FromLcm(const vsa_lcm::event_t& m) {
  Event out;
  out.utime_us = static_cast<std::uint64_t>(m.utime);
  out.cycle = static_cast<std::uint64_t>(m.cycle);
  out.kind = m.kind == event_t::KIND_COMMAND        ? EventKind::kCommand
             : m.kind == event_t::KIND_LINK_REFUSAL ? EventKind::kLinkRefusal
                                                    : EventKind::kFaults;
  out.faults = Bits(m.faults);
  out.faults_raised = Bits(m.faults_raised);
  out.health = Bits(m.health);
  for (int i = 0; i < 3; ++i) out.drive_error[i] = Bits(m.drive_error[i]);
  out.command_sequence = SequenceFromLcm(m.command_sequence);
  out.command_mode = (m.command_mode >= 0 && m.command_mode <= 255) ? static_cast<std::uint8_t>(m.command_mode)
                                                                   : std::uint8_t{255};
  out.command_reason = ReasonFromLcm(m.command_reason);
  out.link_refusal = LinkRefusalFromLcm(m.link_refusal);
  return out;
}

}  // namespace vsa::lcm_bridge
