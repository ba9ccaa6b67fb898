// SPDX-License-Identifier: Apache-2.0
#include "vsa/hal/sim/plant_wire.h"

namespace vsa::lcm_bridge {
namespace {

// LCM has only signed integers: unsigned fields travel as their bits.
std::int32_t Bits(std::uint32_t value) { return static_cast<std::int32_t>(value); }
std::uint32_t Bits(std::int32_t value) { return static_cast<std::uint32_t>(value); }

vsa_lcm::axis_t ToLcm(const AxisFeedback& axis) {
  vsa_lcm::axis_t out{};
  out.position_rad = axis.position_rad;
  out.velocity_rad_per_s = axis.velocity_rad_per_s;
  return out;
}

AxisFeedback FromLcm(const vsa_lcm::axis_t& axis) { return {axis.position_rad, axis.velocity_rad_per_s}; }

}  // namespace

vsa_lcm::motor_command_t ToLcm(const MotorCommand& command, std::int64_t cycle, std::int64_t utime_us) {
  vsa_lcm::motor_command_t out{};
  out.utime = utime_us;
  out.cycle = cycle;
  out.motor1_torque_Nm = command.motor1_torque_Nm;
  out.motor2_torque_Nm = command.motor2_torque_Nm;
  out.enable = command.enable ? 1 : 0;
  out.motor2_mode = static_cast<std::int8_t>(command.motor2_mode);
  out.motor2_pos_rad = command.motor2_pos_rad;
  out.motor2_vel_ff_rad_per_s = command.motor2_vel_ff_rad_per_s;
  return out;
}

MotorCommand FromLcm(const vsa_lcm::motor_command_t& message) {
  MotorCommand out;
  out.motor1_torque_Nm = message.motor1_torque_Nm;
  out.motor2_torque_Nm = message.motor2_torque_Nm;
  out.enable = message.enable != 0;
  // An unknown mode is no position target: torque mode (the plant applies motor2_torque_Nm).
  out.motor2_mode = message.motor2_mode == static_cast<std::int8_t>(Motor2Mode::kPosition) ? Motor2Mode::kPosition
                                                                                            : Motor2Mode::kTorque;
  out.motor2_pos_rad = message.motor2_pos_rad;
  out.motor2_vel_ff_rad_per_s = message.motor2_vel_ff_rad_per_s;
  return out;
}

vsa_lcm::plant_feedback_t ToLcm(const Feedback& feedback, std::int64_t cycle) {
  vsa_lcm::plant_feedback_t out{};
  out.utime = static_cast<std::int64_t>(feedback.utime);
  out.cycle = cycle;
  out.motor1 = ToLcm(feedback.motor1);
  out.motor2 = ToLcm(feedback.motor2);
  out.link = ToLcm(feedback.link);
  out.motor1_torque_Nm = feedback.motor1_torque_Nm;
  out.motor2_torque_Nm = feedback.motor2_torque_Nm;
  out.health = Bits(feedback.health);
  for (int i = 0; i < 3; ++i) out.drive_error[i] = Bits(feedback.drive_error[i]);
  out.frames_ignored = Bits(feedback.frames_ignored);
  return out;
}

Feedback FromLcm(const vsa_lcm::plant_feedback_t& message) {
  Feedback out;
  out.utime = static_cast<std::uint64_t>(message.utime);
  out.motor1 = FromLcm(message.motor1);
  out.motor2 = FromLcm(message.motor2);
  out.link = FromLcm(message.link);
  out.motor1_torque_Nm = message.motor1_torque_Nm;
  out.motor2_torque_Nm = message.motor2_torque_Nm;
  out.health = Bits(message.health);
  for (int i = 0; i < 3; ++i) out.drive_error[i] = Bits(message.drive_error[i]);
  out.frames_ignored = Bits(message.frames_ignored);
  return out;
}

}  // namespace vsa::lcm_bridge
