// SPDX-License-Identifier: Apache-2.0
#pragma once

#include "vsa/sim/plant_sim_config.h"

namespace vsa::testing {

/// The closed-loop tier's plant: the elastica as the truth, quantised encoders, a little below a
/// count of position noise on every encoder and drive-like velocity noise (seeded), free space.
inline sim::PlantSimConfig NoisySimConfig() {
  sim::PlantSimConfig sim;
  sim.spring.model = static_cast<int>(sim::SpringTruth::kElasticaTable);
  sim.sensors.seed = 7;
  sim.sensors.position_noise_counts = 0.3;
  sim.sensors.motor1_velocity_noise_rad_per_s = 0.01;
  sim.sensors.motor2_velocity_noise_rad_per_s = 0.2;
  sim.sensors.link_velocity_noise_rad_per_s = 0.005;
  sim.environment.kind = static_cast<int>(sim::EnvironmentKind::kFree);
  return sim;
}

}  // namespace vsa::testing
