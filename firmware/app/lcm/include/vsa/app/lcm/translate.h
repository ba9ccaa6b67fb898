// SPDX-License-Identifier: Apache-2.0
#pragma once

// The operator link's translators: the firmware's plain structs <-> generated vsa_lcm types
// (commands in, telemetry and events out). The plant link's are in vsa/hal/sim/plant_wire.h.
// No allocation: every message is fixed-size.

#include <cstdint>

#include <vsa_lcm/actuator_command_t.hpp>
#include <vsa_lcm/event_t.hpp>
#include <vsa_lcm/telemetry_t.hpp>

#include "vsa/control/command.h"
#include "vsa/control/status.h"
#include "vsa/app/lcm/telemetry.h"

namespace vsa::lcm_bridge {

/// Operator -> firmware. A mode outside 0..255 becomes 255 and a sequence outside the uint32
/// range becomes 0, so the controller refuses them (unknown mode, stale sequence).
vsa_lcm::actuator_command_t ToLcm(const ActuatorCommand& command);
ActuatorCommand FromLcm(const vsa_lcm::actuator_command_t& message);

/// Firmware -> world.
vsa_lcm::telemetry_t ToLcm(const TelemetrySample& sample);
TelemetrySample FromLcm(const vsa_lcm::telemetry_t& message);

vsa_lcm::event_t ToLcm(const Event& event);
Event FromLcm(const vsa_lcm::event_t& message);

}  // namespace vsa::lcm_bridge
