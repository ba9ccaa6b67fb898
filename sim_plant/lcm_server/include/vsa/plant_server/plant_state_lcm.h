// SPDX-License-Identifier: Apache-2.0
#pragma once

#include <cstdint>

#include <vsa_lcm/plant_state_t.hpp>

#include "vsa/sim/environment.h"
#include "vsa/sim/plant.h"

namespace vsa::plant_server {

inline constexpr const char* kPlantStateChannel = "VSA_PLANT_STATE";  ///< plant_state_t: the truth, for tools

/// The plant's true state as a message; `cycle` counts the motor commands applied so far.
vsa_lcm::plant_state_t ToLcm(const sim::PlantState& state, const sim::EnvironmentConfig& environment,
                             std::int64_t cycle);

}  // namespace vsa::plant_server
