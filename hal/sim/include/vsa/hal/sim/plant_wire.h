// SPDX-License-Identifier: Apache-2.0
#pragma once

// The sim backend's wire to the plant simulator over LCM: its channels, and the translation of
// the control core's ports (vsa/control/io.h) to and from those messages. Like a CAN codec, both
// sides use it: the sim HAL, and the plant's LCM front end (sim_plant/lcm_server). No allocation.

#include <cstdint>

#include <vsa_lcm/motor_command_t.hpp>
#include <vsa_lcm/plant_feedback_t.hpp>

#include "vsa/control/io.h"

namespace vsa::lcm_bridge {

inline constexpr const char* kMotorCommandChannel = "VSA_MOTOR_COMMAND";    ///< motor_command_t
inline constexpr const char* kPlantFeedbackChannel = "VSA_PLANT_FEEDBACK";  ///< plant_feedback_t

/// Firmware -> plant. `cycle` counts control cycles from 1; `utime_us` is the firmware's clock.
vsa_lcm::motor_command_t ToLcm(const MotorCommand& command, std::int64_t cycle, std::int64_t utime_us);
MotorCommand FromLcm(const vsa_lcm::motor_command_t& message);

/// Plant -> firmware. `cycle` is the motor command the feedback answers (0: none yet).
vsa_lcm::plant_feedback_t ToLcm(const Feedback& feedback, std::int64_t cycle);
Feedback FromLcm(const vsa_lcm::plant_feedback_t& message);

}  // namespace vsa::lcm_bridge
