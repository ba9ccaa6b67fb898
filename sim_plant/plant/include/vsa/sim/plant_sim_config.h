// SPDX-License-Identifier: Apache-2.0
#pragma once

// The plant simulator's own config (config/sim_plant.yaml): integrator, drives,
// sensors, spring truth, contacts, initial state and environment. The actuator itself (masses,
// spring geometry, limits, encoders) comes from the actuator config; this file adds only what a
// simulation needs beyond it. Fields are described once, in Visit(), as in actuator_config.h.

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "vsa/config/actuator_config.h"
#include "vsa/config/field_rule.h"

namespace vsa::sim {

/// Capacity of a scripted torque profile.
inline constexpr int kMaxTorquePoints = 64;

namespace config_keys {
// "point_0" ... "point_63", and the dotted paths of their times, as static strings: the YAML
// reader and ConfigError take `const char*` names.
template <std::size_t N> struct Key {
  std::array<char, N> text{};
  constexpr const char* c_str() const { return text.data(); }
};
template <std::size_t N> constexpr Key<N> Indexed(const char* prefix, int index, const char* suffix) {
  Key<N> key;
  std::size_t at = 0;
  for (const char* p = prefix; *p != '\0'; ++p) key.text[at++] = *p;
  if (index >= 10) key.text[at++] = static_cast<char>('0' + index / 10);
  key.text[at++] = static_cast<char>('0' + index % 10);
  for (const char* p = suffix; *p != '\0'; ++p) key.text[at++] = *p;
  return key;
}
template <std::size_t N>
constexpr std::array<Key<N>, kMaxTorquePoints> IndexedKeys(const char* prefix, const char* suffix) {
  std::array<Key<N>, kMaxTorquePoints> keys{};
  for (int i = 0; i < kMaxTorquePoints; ++i) keys[i] = Indexed<N>(prefix, i, suffix);
  return keys;
}
inline constexpr auto kPoint = IndexedKeys<12>("point_", "");
inline constexpr auto kPointTime = IndexedKeys<48>("environment.torque_profile.point_", ".t_s");
}  // namespace config_keys

/// The fixed-step RK4 integrator.
struct IntegratorConfig {
  double substep_hz = 10000.0;  ///< RK4 substeps per simulated second, inside each Step()

  template <typename V> void Visit(V& v) { v.Field("substep_hz", &substep_hz, FieldRule::kPositive); }
};

/// The drives' own configuration (sim_plant/plant/torque_drive.h), as it is saved in a real ODrive.
/// Limits come from the actuator config (torque_limit_Nm, speed_limit_rad_per_s) and, on CAN, from
/// the master's Set_Limits at bring-up; gains from here, or from the master's Set_Pos_Gain and
/// Set_Vel_Gains.
struct DriveSimConfig {
  double lag_s = 0.2e-3;                ///< first-order time constant of the current loop; 0 = none
  double controller_rate_hz = 8000.0;   ///< the drives' controller updates (ODrive: 8 kHz)
  double vel_limit_tolerance = 1.2;     ///< overspeed error past this * vel_limit (enable_overspeed_error)
  double motor1_vel_gain_Nm_per_rad_per_s = 5.0;   ///< vel_gain: also the torque-mode speed roll-off
  double motor2_vel_gain_Nm_per_rad_per_s = 2.0e-3;
  double motor2_pos_gain_per_s = 156.25;           ///< pos_gain, (rad/s) per rad (position mode)
  double motor2_vel_integrator_gain_Nm_per_rad = 0.05;
  double watchdog_timeout_s = 0.1;      ///< LCM front end, real time: no motor command for this long
                                        ///< and the drives idle (WATCHDOG_TIMER_EXPIRED); 0 = off

  template <typename V> void Visit(V& v) {
    v.Field("lag_s", &lag_s, FieldRule::kNonNegative);
    v.Field("controller_rate_hz", &controller_rate_hz, FieldRule::kNonNegative);
    v.Field("vel_limit_tolerance", &vel_limit_tolerance, FieldRule::kNonNegative);
    v.Field("motor1_vel_gain_Nm_per_rad_per_s", &motor1_vel_gain_Nm_per_rad_per_s, FieldRule::kNonNegative);
    v.Field("motor2_vel_gain_Nm_per_rad_per_s", &motor2_vel_gain_Nm_per_rad_per_s, FieldRule::kNonNegative);
    v.Field("motor2_pos_gain_per_s", &motor2_pos_gain_per_s, FieldRule::kNonNegative);
    v.Field("motor2_vel_integrator_gain_Nm_per_rad", &motor2_vel_integrator_gain_Nm_per_rad, FieldRule::kNonNegative);
    v.Field("watchdog_timeout_s", &watchdog_timeout_s, FieldRule::kNonNegative);
  }
};

/// What Sense() adds to the truth: noise (seeded), latency. Quantisation comes from the encoders.
struct SensorSimConfig {
  int seed = 1;                                   ///< of the Gaussian noise; same seed, same noise
  double position_noise_counts = 0.0;             ///< std, added before quantisation, in counts
  double motor1_velocity_noise_rad_per_s = 0.0;   ///< std of the drive's velocity estimate
  double motor2_velocity_noise_rad_per_s = 0.0;
  double link_velocity_noise_rad_per_s = 0.0;
  double feedback_latency_s = 0.0;                ///< a whole number of substeps, <= kMaxLatency
  int motor2_encoder_absolute = 1;                ///< 1: motor 2 reports its position in the ball
                                                  ///< screw's frame (x_r = lead / 2 pi q_m2 +
                                                  ///< home_offset_m); 0: incremental, counting from
                                                  ///< 0 wherever the screw stands at Reset()
  int encoder_offset_seed = 0;                    ///< 0: motor 1's and the link's encoders read 0
                                                  ///< at q = 0; n >= 1: each reads with its own
                                                  ///< offset, drawn uniformly in (-pi, pi] (seeded)

  template <typename V> void Visit(V& v) {
    v.Field("seed", &seed, FieldRule::kCount);
    v.Field("position_noise_counts", &position_noise_counts, FieldRule::kNonNegative);
    v.Field("motor1_velocity_noise_rad_per_s", &motor1_velocity_noise_rad_per_s, FieldRule::kNonNegative);
    v.Field("motor2_velocity_noise_rad_per_s", &motor2_velocity_noise_rad_per_s, FieldRule::kNonNegative);
    v.Field("link_velocity_noise_rad_per_s", &link_velocity_noise_rad_per_s, FieldRule::kNonNegative);
    v.Field("feedback_latency_s", &feedback_latency_s, FieldRule::kNonNegative);
    v.Field("motor2_encoder_absolute", &motor2_encoder_absolute, FieldRule::kNonNegative);
    v.Field("encoder_offset_seed", &encoder_offset_seed, FieldRule::kNonNegative);
  }
};

/// Which spring law is the plant's truth (`SpringSimConfig::model`).
enum class SpringTruth : int {
  kElasticaTable = 1,    ///< large-deflection elastica, tabulated at construction (the default)
  kSmallDeflection = 2,  ///< closed-form Euler-Bernoulli law (tests, or when the elastica is absent)
};

/// Largest `spring.truth_roller_offset_m`: a roller misplaced by more than this is a mechanism
/// that was assembled wrong, not a tolerance (one turn of the default 2 mm/rev screw).
inline constexpr double kMaxTruthRollerOffset_m = 0.002;

/// The plant's spring truth and the resolution of its construction-time table. The default
/// 161 x 257 grid (1.7 MB) follows its law within 4e-5 in T and 2e-4 in k (tabulated_spring_test)
/// and is built from the elastica in 55-90 ms (bench/plant_bench.cpp, BM_ElasticaTableBuild).
/// The truth_* fields make the real spring differ from the nominal one the firmware's table is
/// made from (vsa/sim/spring_truth.h draws them): truth_seed 0 is the nominal spring, bit for bit.
struct SpringSimConfig {
  int model = 1;                  ///< a SpringTruth value
  int table_x_r_points = 161;     ///< grid over the whole roller travel
  int table_delta_points = 257;   ///< grid over |delta| in [0, range * stress-limited deflection]
  double table_delta_range = 2.0; ///< table reach as a multiple of the stress-limited deflection
  int truth_seed = 0;             ///< 0: the nominal spring; n >= 1: the draws below, seeded with n
  double truth_eh3_spread = 0.0;  ///< E h^3 of the leaves (their stiffness) drawn as nominal times
                                  ///< a factor uniform in 1 +- this; in [0, 1)
  double truth_leaf_spread = 0.0; ///< each leaf's E h^3 then drawn around that factor, times 1 +-
                                  ///< this (uniform, relative); in [0, 1)
  double truth_roller_offset_m = 0.0;  ///< where the rollers stand relative to where the screw
                                       ///< says: drawn uniform in +- this; in [0, 2 mm]
  double leaf_break_s = 0.0;      ///< plant time after Reset() at which leaves break; 0: never
  int leaf_break_count = 1;       ///< how many then carry nothing: T, k, F_ax scale by (n - this) / n;
                                  ///< in [1, actuator spring.n_leaves]

  template <typename V> void Visit(V& v) {
    v.Field("model", &model, FieldRule::kCount);
    v.Field("table_x_r_points", &table_x_r_points, FieldRule::kCount);
    v.Field("table_delta_points", &table_delta_points, FieldRule::kCount);
    v.Field("table_delta_range", &table_delta_range, FieldRule::kPositive);
    // Ranges checked in CheckPlantSimConfig, whose message names both ends.
    v.Field("truth_seed", &truth_seed, FieldRule::kNonNegative);
    v.Field("truth_eh3_spread", &truth_eh3_spread, FieldRule::kAny);
    v.Field("truth_leaf_spread", &truth_leaf_spread, FieldRule::kAny);
    v.Field("truth_roller_offset_m", &truth_roller_offset_m, FieldRule::kAny);
    v.Field("leaf_break_s", &leaf_break_s, FieldRule::kAny);
    v.Field("leaf_break_count", &leaf_break_count, FieldRule::kCount);
  }
};

/// Ball-screw friction smoothing and the hard end stops (stiff, damped, one-sided contacts).
struct MechanismSimConfig {
  double screw_smoothing_rad_per_s = 1.0;          ///< motor-2 speed over which the screw's loss
                                                   ///< switches between driving and back-driving
  double roller_stop_stiffness_N_per_m = 1.0e8;    ///< at spring.x_r_min_m / x_r_max_m
  double roller_stop_damping_Ns_per_m = 5.0e4;
  double link_stop_stiffness_Nm_per_rad = 1.0e4;   ///< at link.position_min_rad / max_rad
  double link_stop_damping_Nms_per_rad = 5.0;

  template <typename V> void Visit(V& v) {
    v.Field("screw_smoothing_rad_per_s", &screw_smoothing_rad_per_s, FieldRule::kPositive);
    v.Field("roller_stop_stiffness_N_per_m", &roller_stop_stiffness_N_per_m, FieldRule::kPositive);
    v.Field("roller_stop_damping_Ns_per_m", &roller_stop_damping_Ns_per_m, FieldRule::kNonNegative);
    v.Field("link_stop_stiffness_Nm_per_rad", &link_stop_stiffness_Nm_per_rad, FieldRule::kPositive);
    v.Field("link_stop_damping_Nms_per_rad", &link_stop_damping_Nms_per_rad, FieldRule::kNonNegative);
  }
};

/// The state Reset() starts from: everything at rest.
struct InitialStateConfig {
  double x_r_m = 0.035;     ///< roller position (sets q_m2 through the ball screw)
  double motor1_rad = 0.0;  ///< q_m1, at the gearbox output
  double link_rad = 0.0;    ///< q_l
  int x_r_seed = 0;         ///< 0: the roller starts at x_r_m; n >= 1: at an x_r drawn uniformly
                            ///< in the travel [spring.x_r_min_m, spring.x_r_max_m], seeded with n
                            ///< (InitialRollerPosition_m: the same start everywhere for one seed)

  template <typename V> void Visit(V& v) {
    v.Field("x_r_m", &x_r_m, FieldRule::kPositive);
    v.Field("motor1_rad", &motor1_rad, FieldRule::kAny);
    v.Field("link_rad", &link_rad, FieldRule::kAny);
    v.Field("x_r_seed", &x_r_seed, FieldRule::kNonNegative);
  }
};

/// What the link meets (`EnvironmentConfig::kind`).
enum class EnvironmentKind : int {
  kFree = 1,           ///< nothing: tau_env = 0
  kWall = 2,           ///< a one-sided penalty contact at wall.angle_rad
  kTorqueProfile = 3,  ///< a scripted external torque, piecewise linear in plant time
};

/// A rigid-ish wall: penalty stiffness and damping, pushes only, never pulls.
struct WallConfig {
  double angle_rad = 0.5;               ///< the link touches the wall here
  double direction = 1.0;               ///< +1: blocks q_l above angle_rad; -1: blocks below
  double stiffness_Nm_per_rad = 2000.0;
  double damping_Nms_per_rad = 1.0;

  template <typename V> void Visit(V& v) {
    v.Field("angle_rad", &angle_rad, FieldRule::kAny);
    v.Field("direction", &direction, FieldRule::kAny);
    v.Field("stiffness_Nm_per_rad", &stiffness_Nm_per_rad, FieldRule::kPositive);
    v.Field("damping_Nms_per_rad", &damping_Nms_per_rad, FieldRule::kNonNegative);
  }
};

/// One point of a torque profile.
struct TorquePoint {
  double t_s = 0.0;        ///< plant time since Reset()
  double torque_Nm = 0.0;  ///< external torque on the link at t_s

  template <typename V> void Visit(V& v) {
    v.Field("t_s", &t_s, FieldRule::kAny);
    v.Field("torque_Nm", &torque_Nm, FieldRule::kAny);
  }
};

/// A piecewise-linear external torque on the link; held constant before the first and after
/// the last point. In YAML: `point_count: N` then `point_0` ... `point_<N-1>`, times increasing.
struct TorqueProfileConfig {
  int point_count = 1;
  std::array<TorquePoint, kMaxTorquePoints> points{};

  template <typename V> void Visit(V& v) {
    v.Field("point_count", &point_count, FieldRule::kCount);
    const int n = point_count < kMaxTorquePoints ? point_count : kMaxTorquePoints;
    for (int i = 0; i < n; ++i) v.Section(config_keys::kPoint[i].c_str(), &points[i]);
  }
};

/// The link's environment; set from the config and at run time (Plant::SetEnvironment).
struct EnvironmentConfig {
  int kind = 1;  ///< an EnvironmentKind value
  WallConfig wall;
  TorqueProfileConfig torque_profile;

  template <typename V> void Visit(V& v) {
    v.Field("kind", &kind, FieldRule::kCount);
    v.Section("wall", &wall);
    v.Section("torque_profile", &torque_profile);
  }
};

/// The whole sim config: one YAML file.
struct PlantSimConfig {
  IntegratorConfig integrator;
  DriveSimConfig drives;
  SensorSimConfig sensors;
  SpringSimConfig spring;
  MechanismSimConfig mechanism;
  InitialStateConfig initial;
  EnvironmentConfig environment;

  template <typename V> void Visit(V& v) {
    v.Section("integrator", &integrator);
    v.Section("drives", &drives);
    v.Section("sensors", &sensors);
    v.Section("spring", &spring);
    v.Section("mechanism", &mechanism);
    v.Section("initial", &initial);
    v.Section("environment", &environment);
  }
};

/// Largest feedback latency the sensor ring buffer holds, in substeps.
inline constexpr int kMaxLatencySubsteps = 512;
/// Contacts must satisfy sqrt(K/J) * h <= this and (c/J) * h <= this (RK4 stays accurate).
inline constexpr double kMaxContactStepProduct = 1.0;

/// Cross-field checks of the environment; `field` is its dotted path from the file's root.
/// `link_inertia_kgm2` and `substep_hz` bound the wall's stiffness and damping.
ConfigError CheckEnvironment(const EnvironmentConfig& environment, double link_inertia_kgm2, double substep_hz);

/// Cross-field checks of the whole sim config against the actuator it simulates (field rules
/// are the reader's job): kinds known, latency a whole number of substeps, the initial roller
/// inside travel, contacts not too stiff for the substep, profile times increasing, ...
ConfigError CheckPlantSimConfig(const PlantSimConfig& sim, const ActuatorConfig& actuator);

/// Where Reset(initial) puts the roller in the travel [x_r_min_m, x_r_max_m]: initial.x_r_m when
/// initial.x_r_seed is 0, else x_r_min_m + u (x_r_max_m - x_r_min_m) with u the first uniform
/// draw, in (0, 1], of GaussianNoise seeded with x_r_seed (integer arithmetic: the same start for
/// one seed on every machine and standard library). x_r_seed must be >= 0.
double InitialRollerPosition_m(const InitialStateConfig& initial, double x_r_min_m, double x_r_max_m);

}  // namespace vsa::sim
