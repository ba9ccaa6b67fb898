// SPDX-License-Identifier: Apache-2.0
#pragma once

// The plant: Eq. (1) for motor 1, motor 2 and the link with the restoring spring of docs/design.md (Units and signs),
// the ball screw and its losses, hard end stops, torque-source drives, the environment and the
// sensors. In-process API with ports of its own (plant_io.h); the LCM and CAN front ends wrap it
// and translate. No allocation after construction.

#include <Eigen/Core>
#include <cstdint>

#include "vsa/config/actuator_config.h"
#include "vsa/sim/environment.h"
#include "vsa/sim/plant_io.h"
#include "vsa/sim/plant_sim_config.h"
#include "vsa/sim/plant_spring.h"
#include "vsa/sim/sensor_model.h"
#include "vsa/sim/torque_drive.h"

namespace vsa::sim {

/// The true state of the plant after the last Step() (or Reset()), and the loads acting on it.
struct PlantState {
  double time_s = 0.0;  ///< plant time since Reset()
  std::uint64_t substeps = 0;  ///< RK4 substeps since Reset()

  double q_m1_rad = 0.0, dq_m1_rad_per_s = 0.0;  ///< motor 1 at the gearbox output
  double q_m2_rad = 0.0, dq_m2_rad_per_s = 0.0;  ///< motor 2's shaft (the ball screw)
  double q_l_rad = 0.0, dq_l_rad_per_s = 0.0;    ///< the link
  double x_r_m = 0.0, dx_r_m_per_s = 0.0;        ///< roller position from the clamp
  double delta_rad = 0.0;                        ///< q_l - q_m1

  double tau_spring_Nm = 0.0;  ///< T(delta, x_r): +T on motor 1, -T on the link
  double k_Nm_per_rad = 0.0;   ///< dT/ddelta
  double F_ax_N = 0.0;         ///< the leaves' axial force on the rollers, towards +x_r
  double phi_rad = 0.0;        ///< leaf slope at the roller
  double F_leaf_N = 0.0;       ///< force on one leaf
  double tau_screw_Nm = 0.0;   ///< F_ax through the ball screw onto motor 2, with its losses
  double tau_roller_stop_Nm = 0.0;  ///< the roller's end stops, onto motor 2
  double tau_link_stop_Nm = 0.0;    ///< the link's range stops, onto the link
  double tau_env_Nm = 0.0;          ///< the environment, onto the link

  double motor1_torque_Nm = 0.0;  ///< applied by drive 1 (after saturation and lag)
  double motor2_torque_Nm = 0.0;  ///< applied by drive 2
};

/// Loads a fault puts on the plant (plant_faults.h); none by default.
struct PlantDisturbance {
  double link_torque_Nm = 0.0;  ///< an impact: added to the environment's torque on the link
  bool screw_jammed = false;    ///< the ball screw seized: motor 2's shaft held where it was
  int broken_leaves = 0;        ///< leaves broken (carry nothing), besides spring.leaf_break_*'s
};

/// The simulated actuator. Step() integrates Eq. (1) with fixed-step RK4:
///   J_m1 q_m1'' + b_m1 q_m1' = tau_m1 + T
///   J_m2 q_m2'' + b_m2 q_m2' = tau_m2 + tau_screw + tau_roller_stop
///   J_l  q_l''  + b_l  q_l'  = -T + tau_env + tau_link_stop
/// with delta = q_l - q_m1 and x_r = lead / (2 pi) q_m2 + home_offset_m. The screw passes the
/// leaves' axial force F_ax to motor 2 as F_ax lead / (2 pi) * e: e = efficiency while the spring
/// back-drives the motor (q_m2' F_ax > 0), 1 / efficiency while the motor drives against it
/// (losses always oppose the motion), blended smoothly over mechanism.screw_smoothing_rad_per_s.
class Plant {
 public:
  /// The configs must have passed CheckConsistency / CheckPlantSimConfig; `spring` must outlive
  /// the plant. Starts at sim.initial (Reset()).
  Plant(const ActuatorConfig& actuator, const PlantSimConfig& sim, const PlantSpring& spring);

  /// Everything at rest at `initial`, time 0, drives off, sensor history and noise restarted. The
  /// roller starts at InitialRollerPosition_m(initial, ...): initial.x_r_m, or with x_r_seed n >= 1
  /// at a seeded draw in its travel. An incremental motor-2 encoder (sensors.motor2_encoder_absolute
  /// 0) reads 0 here. Refused (state unchanged) when initial.x_r_m is outside the roller's travel,
  /// x_r_seed negative or the link outside its range.
  ConfigError Reset(const InitialStateConfig& initial);

  /// Advances the plant by dt_s holding `command`: ceil(dt_s * substep_hz) equal RK4 substeps.
  /// dt_s <= 0 or not finite does nothing. No allocation. Motor 2's position-mode target is in its
  /// encoder's frame, as Sense() reports it (the drive closes the loop on its own encoder).
  void Step(double dt_s, const DriveInput& command);

  /// The sensors as the hardware reports them (see SensorModel): quantised, noisy, delayed; motor
  /// 2's position relative to motor2_encoder_origin_rad().
  SensorReadings Sense();

  /// The true state after the last Step() (q_m2 and x_r in the ball screw's own frame, whatever
  /// the encoder reports).
  const PlantState& state() const { return state_; }
  /// The true q_m2 at which motor 2's encoder reads 0: 0 when it is absolute, the q_m2 of the
  /// last Reset() when incremental.
  double motor2_encoder_origin_rad() const { return sensors_.motor2_origin_rad(); }

  /// Changes what the link meets, from the next substep on. Refused (unchanged) when
  /// CheckEnvironment fails; the error's field is a path like "environment.wall.direction".
  ConfigError SetEnvironment(const EnvironmentConfig& environment);
  const EnvironmentConfig& environment() const { return environment_.config(); }

  /// A fault's loads, from the next substep on (a jam holds motor 2 where it is now).
  void SetDisturbance(const PlantDisturbance& disturbance);
  const PlantDisturbance& disturbance() const { return disturbance_; }

  /// Drive limits from now on (CAN Simple Set_Limits): motor 0 or 1; the current limit becomes a
  /// torque limit through the actuator's torque constant. Invalid values are ignored.
  void SetDriveLimits(int motor, double vel_limit_rad_per_s, double current_limit_A);
  /// Drive gains from now on (Set_Pos_Gain, Set_Vel_Gains), in the shaft's units.
  void SetDriveGains(int motor, double pos_gain_per_s, double vel_gain_Nm_per_rad_per_s,
                     double vel_integrator_gain_Nm_per_rad);
  /// A drive's DriveErrorBit flags (non-zero: it disarmed; enabling again, or ClearDriveErrors,
  /// clears them).
  std::uint32_t drive_error(int motor) const;
  void ClearDriveErrors(int motor);
  const TorqueDrive& drive(int motor) const;

  const PlantSpring& spring() const { return spring_; }
  /// Nominal substep length, 1 / substep_hz.
  double substep_s() const { return 1.0 / substep_hz_; }
  /// The share of the spring's torque the unbroken leaves carry at plant time t_s: 1 until a
  /// leaf breaks (spring.leaf_break_s, or a leaf_break fault), then (n - broken) / n, at least 0.
  double SpringShare(double t_s) const;

 private:
  using Vector6 = Eigen::Matrix<double, 6, 1>;
  // The loads at one state, for reporting.
  struct Loads {
    PlantSpringForces spring;
    double tau_screw_Nm = 0.0, tau_roller_stop_Nm = 0.0, tau_link_stop_Nm = 0.0, tau_env_Nm = 0.0;
  };

  Vector6 Derivative(double t_s, const Vector6& x, double tau_m1_Nm, double tau_m2_Nm, Loads* loads) const;
  double ScrewTorque_Nm(double F_ax_N, double dq_m2_rad_per_s) const;
  double RollerStop_N(double x_r_m, double dx_r_m_per_s) const;
  double LinkStop_Nm(double q_l_rad, double dq_l_rad_per_s) const;
  void Substep(double h_s);
  SensorSample Sample() const;
  void Publish();

  const PlantSpring& spring_;
  // Actuator constants.
  double J_m1_, b_m1_, J_m2_, b_m2_, J_l_, b_l_;
  double screw_m_per_rad_, home_offset_m_;
  double screw_loss_mean_, screw_loss_half_span_, screw_smoothing_rad_per_s_;
  double x_r_min_m_, x_r_max_m_, link_min_rad_, link_max_rad_;
  double roller_stop_N_per_m_, roller_stop_Ns_per_m_, link_stop_Nm_per_rad_, link_stop_Nms_per_rad_;
  double substep_hz_;
  double torque_constant_Nm_per_A_[2];
  int n_leaves_;
  double leaf_break_s_;     // 0: never
  int leaf_break_count_;

  TorqueDrive& mutable_drive(int motor);
  TorqueDrive drive1_, drive2_;
  Environment environment_;
  SensorModel sensors_;

  Vector6 x_ = Vector6::Zero();  // q_m1, dq_m1, q_m2, dq_m2, q_l, dq_l
  double time_s_ = 0.0;
  std::uint64_t substeps_ = 0;
  double substep_s_ = -1.0;  // current h: the drives' decay factors and the clock use it
  double clock_origin_s_ = 0.0;
  std::uint64_t clock_substeps_ = 0;
  PlantState state_;
  PlantDisturbance disturbance_;
  double jam_q_m2_rad_ = 0.0;
};

}  // namespace vsa::sim
