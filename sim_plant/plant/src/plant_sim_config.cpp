// SPDX-License-Identifier: Apache-2.0
#include "vsa/sim/plant_sim_config.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>

#include "vsa/sim/gaussian_noise.h"

namespace vsa::sim {
namespace {

// sqrt(K/J) * h and (c/J) * h: how hard a contact is for one RK4 substep.
bool TooStiff(double stiffness, double inertia, double substep_hz) {
  return std::sqrt(stiffness / inertia) / substep_hz > kMaxContactStepProduct;
}
bool TooDamped(double damping, double inertia, double substep_hz) {
  return damping / inertia / substep_hz > kMaxContactStepProduct;
}

}  // namespace

ConfigError CheckEnvironment(const EnvironmentConfig& e, double link_inertia_kgm2, double substep_hz) {
  if (e.kind < static_cast<int>(EnvironmentKind::kFree) || e.kind > static_cast<int>(EnvironmentKind::kTorqueProfile)) {
    return {"environment.kind", "must be 1 (free link), 2 (wall) or 3 (torque profile)"};
  }
  if (e.wall.direction != 1.0 && e.wall.direction != -1.0) {
    return {"environment.wall.direction", "must be 1 (wall blocks the link above angle_rad) or -1 (below)"};
  }
  if (TooStiff(e.wall.stiffness_Nm_per_rad, link_inertia_kgm2, substep_hz)) {
    return {"environment.wall.stiffness_Nm_per_rad",
            "too stiff for the integrator: needs sqrt(stiffness / link inertia) <= integrator.substep_hz"};
  }
  if (TooDamped(e.wall.damping_Nms_per_rad, link_inertia_kgm2, substep_hz)) {
    return {"environment.wall.damping_Nms_per_rad",
            "too damped for the integrator: needs damping / link inertia <= integrator.substep_hz"};
  }
  const TorqueProfileConfig& p = e.torque_profile;
  if (p.point_count > kMaxTorquePoints) {
    return {"environment.torque_profile.point_count", "must be at most 64 points"};
  }
  for (int i = 1; i < p.point_count; ++i) {
    if (!(p.points[i].t_s > p.points[i - 1].t_s)) {
      return {config_keys::kPointTime[i].c_str(), "times must increase strictly from point to point"};
    }
  }
  return {};
}

ConfigError CheckPlantSimConfig(const PlantSimConfig& sim, const ActuatorConfig& actuator) {
  const double hz = sim.integrator.substep_hz;
  const double latency_substeps = sim.sensors.feedback_latency_s * hz;
  if (std::abs(latency_substeps - std::round(latency_substeps)) > 1e-6) {
    return {"sensors.feedback_latency_s", "must be a whole number of substeps (a multiple of 1 / integrator.substep_hz)"};
  }
  if (std::round(latency_substeps) > kMaxLatencySubsteps) {
    return {"sensors.feedback_latency_s", "must be at most 512 substeps (512 / integrator.substep_hz)"};
  }
  if (sim.sensors.motor2_encoder_absolute != 0 && sim.sensors.motor2_encoder_absolute != 1) {
    return {"sensors.motor2_encoder_absolute",
            "must be 1 (absolute: in the ball screw's frame) or 0 (incremental: 0 where the screw stands at Reset)"};
  }
  if (sim.spring.model != static_cast<int>(SpringTruth::kElasticaTable) &&
      sim.spring.model != static_cast<int>(SpringTruth::kSmallDeflection)) {
    return {"spring.model", "must be 1 (elastica table, the truth) or 2 (small-deflection closed form)"};
  }
  if (sim.spring.table_x_r_points < 2 || sim.spring.table_x_r_points > 4096) {
    return {"spring.table_x_r_points", "must be an integer in [2, 4096]"};
  }
  if (sim.spring.table_delta_points < 2 || sim.spring.table_delta_points > 4096) {
    return {"spring.table_delta_points", "must be an integer in [2, 4096]"};
  }
  // A spread of 1 or more could draw a leaf with no stiffness, or a negative one.
  if (!(sim.spring.truth_eh3_spread >= 0.0 && sim.spring.truth_eh3_spread < 1.0)) {
    return {"spring.truth_eh3_spread",
            "must be in [0, 1): the leaves' E h^3 is nominal times a factor drawn uniformly in 1 +- this"};
  }
  if (!(sim.spring.truth_leaf_spread >= 0.0 && sim.spring.truth_leaf_spread < 1.0)) {
    return {"spring.truth_leaf_spread",
            "must be in [0, 1): each leaf's E h^3 is the drawn factor times 1 +- this (uniform)"};
  }
  if (!(sim.spring.truth_roller_offset_m >= 0.0 && sim.spring.truth_roller_offset_m <= kMaxTruthRollerOffset_m)) {
    return {"spring.truth_roller_offset_m",
            "must be in [0, 0.002] m: the rollers' offset from where the screw says is drawn uniformly in +- this"};
  }
  if (!(std::isfinite(sim.spring.leaf_break_s) && sim.spring.leaf_break_s >= 0.0)) {
    return {"spring.leaf_break_s", "must be a finite number >= 0 (s of plant time after start; 0: no leaf breaks)"};
  }
  if (!(sim.spring.leaf_break_count >= 1 && sim.spring.leaf_break_count <= actuator.spring.n_leaves)) {
    return {"spring.leaf_break_count",
            "must be a whole number in [1, spring.n_leaves of the actuator config]: the leaves that break"};
  }
  // The truth is evaluated at x_r + offset: the roller must stay on the leaf (x_r < L) and off the
  // clamp at both ends of the travel.
  if (sim.spring.truth_roller_offset_m > 0.0 &&
      !(actuator.spring.x_r_max_m + sim.spring.truth_roller_offset_m < actuator.spring.length_m &&
        actuator.spring.x_r_min_m - sim.spring.truth_roller_offset_m > 0.0)) {
    return {"spring.truth_roller_offset_m",
            "must keep the rollers on the leaves: needs spring.x_r_max_m + this < spring.length_m and "
            "spring.x_r_min_m - this > 0 (actuator config)"};
  }
  // The roller's stops act on motor 2's inertia reflected through the screw, J / (lead / 2 pi)^2.
  const double screw_m_per_rad = actuator.ball_screw.lead_m_per_rev / (2.0 * std::numbers::pi);
  const double roller_mass_kg = actuator.motor2.inertia_kgm2 / (screw_m_per_rad * screw_m_per_rad);
  const MechanismSimConfig& m = sim.mechanism;
  if (TooStiff(m.roller_stop_stiffness_N_per_m, roller_mass_kg, hz)) {
    return {"mechanism.roller_stop_stiffness_N_per_m",
            "too stiff for the integrator: needs sqrt(stiffness / reflected motor-2 mass) <= integrator.substep_hz"};
  }
  if (TooDamped(m.roller_stop_damping_Ns_per_m, roller_mass_kg, hz)) {
    return {"mechanism.roller_stop_damping_Ns_per_m",
            "too damped for the integrator: needs damping / reflected motor-2 mass <= integrator.substep_hz"};
  }
  if (TooStiff(m.link_stop_stiffness_Nm_per_rad, actuator.link.inertia_kgm2, hz)) {
    return {"mechanism.link_stop_stiffness_Nm_per_rad",
            "too stiff for the integrator: needs sqrt(stiffness / link inertia) <= integrator.substep_hz"};
  }
  if (TooDamped(m.link_stop_damping_Nms_per_rad, actuator.link.inertia_kgm2, hz)) {
    return {"mechanism.link_stop_damping_Nms_per_rad",
            "too damped for the integrator: needs damping / link inertia <= integrator.substep_hz"};
  }
  if (sim.initial.x_r_m < actuator.spring.x_r_min_m || sim.initial.x_r_m > actuator.spring.x_r_max_m) {
    return {"initial.x_r_m", "must lie in the roller travel [spring.x_r_min_m, spring.x_r_max_m] of the actuator"};
  }
  if (sim.initial.x_r_seed < 0) {
    return {"initial.x_r_seed",
            "must be an integer >= 0 (0: start at initial.x_r_m; n >= 1: a start drawn in the roller travel, "
            "seeded with n)"};
  }
  if (sim.initial.link_rad < actuator.link.position_min_rad || sim.initial.link_rad > actuator.link.position_max_rad) {
    return {"initial.link_rad", "must lie in the link range [link.position_min_rad, link.position_max_rad] of the actuator"};
  }
  return CheckEnvironment(sim.environment, actuator.link.inertia_kgm2, hz);
}

double InitialRollerPosition_m(const InitialStateConfig& initial, double x_r_min_m, double x_r_max_m) {
  if (initial.x_r_seed <= 0) return initial.x_r_m;
  GaussianNoise draw(static_cast<std::uint64_t>(initial.x_r_seed));
  const double offset_m = draw.Uniform() * (x_r_max_m - x_r_min_m);
  return std::min(x_r_min_m + offset_m, x_r_max_m);  // u = 1 lands on x_r_max_m, up to round-off
}

}  // namespace vsa::sim
