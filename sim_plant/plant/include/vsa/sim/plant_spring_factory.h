// SPDX-License-Identifier: Apache-2.0
#pragma once

#include <memory>
#include <string>

#include "vsa/config/actuator_config.h"
#include "vsa/sim/plant_sim_config.h"
#include "vsa/sim/plant_spring.h"
#include "vsa/sim/spring_truth.h"

namespace vsa::sim {

/// True when this build links the elastica model (vsa::elastica) the plant's truth is built from.
bool ElasticaAvailable();

/// The plant's spring truth as `spring.model` asks:
/// - SpringTruth::kElasticaTable: vsa::ElasticaSpringModel::EvaluateUnlimited (no stress limit: the real
///   spring keeps pushing) sampled on a SpringGrid reaching spring.table_delta_range times the
///   stress-limited deflection, continued linearly where the leaf would need more than its length
///   L to reach the roller;
/// - SpringTruth::kSmallDeflection: the closed-form law, untabulated.
/// The real spring, not the nominal one, as spring.truth_* draw it (DrawSpringTruth): T, k, F_ax and
/// the leaf force times the leaves' mean E h^3 factor, evaluated at x_r + the roller offset
/// (vsa/sim/spring_truth.h says why that is exact); truth_seed 0 is the nominal spring, bit for bit.
/// nullptr, with `error` saying why, when the elastica is not in this build or its table fails.
std::unique_ptr<PlantSpring> MakePlantSpring(const ActuatorConfig& actuator, const SpringSimConfig& spring,
                                             std::string* error);
/// The same with the truth given rather than drawn (tests; the identification work): `truth`'s
/// factors must be finite and > 0, its offset within +- kMaxTruthRollerOffset_m.
std::unique_ptr<PlantSpring> MakePlantSpring(const ActuatorConfig& actuator, const SpringSimConfig& spring,
                                             const SpringTruthPerturbation& truth, std::string* error);

}  // namespace vsa::sim
