// SPDX-License-Identifier: Apache-2.0
#pragma once

// The operator link's LCM channels (Python: vsa_host.lcm_util.CHANNELS). The plant link's are in
// vsa/hal/sim/plant_wire.h. A named actuator's are prefixed: vsa::ChannelName(name, base).
#include "vsa/lcmtypes/channel_name.h"

namespace vsa::lcm_bridge {

inline constexpr const char* kCommandChannel = "VSA_COMMAND";      ///< actuator_command_t
inline constexpr const char* kTelemetryChannel = "VSA_TELEMETRY";  ///< telemetry_t
inline constexpr const char* kEventChannel = "VSA_EVENTS";         ///< event_t
inline constexpr const char* kIdentityChannel = "VSA_IDENTITY";    ///< identity_t
inline constexpr const char* kIdentityRequestChannel = "VSA_IDENTITY_REQUEST";  ///< identity_request_t

}  // namespace vsa::lcm_bridge
