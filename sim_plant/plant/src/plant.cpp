// SPDX-License-Identifier: Apache-2.0
#include "vsa/sim/plant.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace vsa::sim {
namespace {
enum Index { kQm1 = 0, kDqm1, kQm2, kDqm2, kQl, kDql };

// One drive as configured: the actuator's limits, the sim's gains and timing.
DriveModelConfig DriveFor(const MotorConfig& motor, const DriveSimConfig& drives, double vel_gain_Nm_per_rad_per_s,
                          double pos_gain_per_s = 0.0, double vel_integrator_gain_Nm_per_rad = 0.0) {
  DriveModelConfig c;
  c.pos_gain_per_s = pos_gain_per_s;
  c.vel_integrator_gain_Nm_per_rad = vel_integrator_gain_Nm_per_rad;
  c.torque_limit_Nm = motor.torque_limit_Nm;
  c.vel_limit_rad_per_s = motor.speed_limit_rad_per_s;
  c.vel_gain_Nm_per_rad_per_s = vel_gain_Nm_per_rad_per_s;
  c.vel_limit_tolerance = drives.vel_limit_tolerance;
  c.lag_s = drives.lag_s;
  c.controller_rate_hz = drives.controller_rate_hz;
  return c;
}
}  // namespace

Plant::Plant(const ActuatorConfig& actuator, const PlantSimConfig& sim, const PlantSpring& spring)
    : spring_(spring),
      J_m1_(actuator.motor1.inertia_kgm2),
      b_m1_(actuator.motor1.damping_Nms_per_rad),
      J_m2_(actuator.motor2.inertia_kgm2),
      b_m2_(actuator.motor2.damping_Nms_per_rad),
      J_l_(actuator.link.inertia_kgm2),
      b_l_(actuator.link.damping_Nms_per_rad),
      screw_m_per_rad_(actuator.ball_screw.lead_m_per_rev / (2.0 * std::numbers::pi)),
      home_offset_m_(actuator.ball_screw.home_offset_m),
      // Loss factor e between `efficiency` (back-driven) and 1 / efficiency (driving the load).
      screw_loss_mean_(0.5 * (actuator.ball_screw.efficiency + 1.0 / actuator.ball_screw.efficiency)),
      screw_loss_half_span_(0.5 * (1.0 / actuator.ball_screw.efficiency - actuator.ball_screw.efficiency)),
      screw_smoothing_rad_per_s_(sim.mechanism.screw_smoothing_rad_per_s),
      x_r_min_m_(actuator.spring.x_r_min_m),
      x_r_max_m_(actuator.spring.x_r_max_m),
      link_min_rad_(actuator.link.position_min_rad),
      link_max_rad_(actuator.link.position_max_rad),
      roller_stop_N_per_m_(sim.mechanism.roller_stop_stiffness_N_per_m),
      roller_stop_Ns_per_m_(sim.mechanism.roller_stop_damping_Ns_per_m),
      link_stop_Nm_per_rad_(sim.mechanism.link_stop_stiffness_Nm_per_rad),
      link_stop_Nms_per_rad_(sim.mechanism.link_stop_damping_Nms_per_rad),
      substep_hz_(sim.integrator.substep_hz),
      torque_constant_Nm_per_A_{actuator.motor1.torque_constant_Nm_per_A, actuator.motor2.torque_constant_Nm_per_A},
      n_leaves_(actuator.spring.n_leaves),
      leaf_break_s_(sim.spring.leaf_break_s),
      leaf_break_count_(sim.spring.leaf_break_count),
      drive1_(DriveFor(actuator.motor1, sim.drives, sim.drives.motor1_vel_gain_Nm_per_rad_per_s)),
      drive2_(DriveFor(actuator.motor2, sim.drives, sim.drives.motor2_vel_gain_Nm_per_rad_per_s,
                       sim.drives.motor2_pos_gain_per_s, sim.drives.motor2_vel_integrator_gain_Nm_per_rad)),
      environment_(sim.environment),
      sensors_(actuator.encoders, sim.sensors, sim.integrator.substep_hz) {
  Reset(sim.initial);
}

ConfigError Plant::Reset(const InitialStateConfig& initial) {
  if (!(initial.x_r_m >= x_r_min_m_ && initial.x_r_m <= x_r_max_m_)) {
    return {"initial.x_r_m", "must lie in the roller travel [spring.x_r_min_m, spring.x_r_max_m]"};
  }
  if (initial.x_r_seed < 0) {
    return {"initial.x_r_seed", "must be an integer >= 0 (0: start at initial.x_r_m; n >= 1: a seeded start)"};
  }
  if (!(initial.link_rad >= link_min_rad_ && initial.link_rad <= link_max_rad_)) {
    return {"initial.link_rad", "must lie in the link range [link.position_min_rad, link.position_max_rad]"};
  }
  if (!std::isfinite(initial.motor1_rad)) return {"initial.motor1_rad", "must be a finite number"};
  x_ = Vector6::Zero();
  x_[kQm1] = initial.motor1_rad;
  x_[kQm2] = (InitialRollerPosition_m(initial, x_r_min_m_, x_r_max_m_) - home_offset_m_) / screw_m_per_rad_;
  x_[kQl] = initial.link_rad;
  time_s_ = 0.0;
  substeps_ = 0;
  clock_origin_s_ = 0.0;
  clock_substeps_ = 0;
  drive1_.Reset();
  drive2_.Reset();
  disturbance_ = PlantDisturbance{};
  sensors_.Reset(Sample());
  Publish();
  return {};
}

ConfigError Plant::SetEnvironment(const EnvironmentConfig& environment) {
  const ConfigError error = CheckEnvironment(environment, J_l_, substep_hz_);
  if (error.ok()) environment_.Set(environment);
  return error;
}

double Plant::ScrewTorque_Nm(double F_ax_N, double dq_m2_rad_per_s) const {
  // Positive when the leaves back-drive the screw (the nut moves with F_ax): less reaches the motor.
  const double along_rad_per_s = F_ax_N >= 0.0 ? dq_m2_rad_per_s : -dq_m2_rad_per_s;
  const double back_driving = std::tanh(along_rad_per_s / screw_smoothing_rad_per_s_);
  const double loss = screw_loss_mean_ - screw_loss_half_span_ * back_driving;
  return F_ax_N * screw_m_per_rad_ * loss;
}

namespace {
// A pair of end stops at lo and hi: a one-sided, damped contact; the damping may cancel the push
// but never pull.
double EndStop(double x, double dx, double lo, double hi, double stiffness, double damping) {
  if (x < lo) return std::max(0.0, stiffness * (lo - x) - damping * dx);
  if (x > hi) return std::min(0.0, -stiffness * (x - hi) - damping * dx);
  return 0.0;
}
}  // namespace

double Plant::RollerStop_N(double x_r_m, double dx_r_m_per_s) const {
  return EndStop(x_r_m, dx_r_m_per_s, x_r_min_m_, x_r_max_m_, roller_stop_N_per_m_, roller_stop_Ns_per_m_);
}

double Plant::LinkStop_Nm(double q_l_rad, double dq_l_rad_per_s) const {
  return EndStop(q_l_rad, dq_l_rad_per_s, link_min_rad_, link_max_rad_, link_stop_Nm_per_rad_,
                 link_stop_Nms_per_rad_);
}

Plant::Vector6 Plant::Derivative(double t_s, const Vector6& x, double tau_m1_Nm, double tau_m2_Nm, Loads* loads) const {
  const double delta_rad = x[kQl] - x[kQm1];
  const double x_r_m = screw_m_per_rad_ * x[kQm2] + home_offset_m_;
  const double dx_r_m_per_s = screw_m_per_rad_ * x[kDqm2];
  PlantSpringForces spring = spring_.Evaluate(delta_rad, x_r_m);
  if (const double share = SpringShare(t_s); share != 1.0) {
    // A broken leaf carries nothing; the others bend as before (the roller sets their y), so the
    // torque, stiffness and axial force scale with the leaves left, the leaf force and slope do not.
    spring.tau_Nm *= share;
    spring.k_Nm_per_rad *= share;
    spring.F_ax_N *= share;
  }
  const double tau_screw_Nm = ScrewTorque_Nm(spring.F_ax_N, x[kDqm2]);
  const double tau_roller_stop_Nm = RollerStop_N(x_r_m, dx_r_m_per_s) * screw_m_per_rad_;
  const double tau_link_stop_Nm = LinkStop_Nm(x[kQl], x[kDql]);
  const double tau_env_Nm = environment_.Torque_Nm(t_s, x[kQl], x[kDql]) + disturbance_.link_torque_Nm;

  Vector6 dx;
  dx[kQm1] = x[kDqm1];
  dx[kDqm1] = (tau_m1_Nm + spring.tau_Nm - b_m1_ * x[kDqm1]) / J_m1_;
  dx[kQm2] = x[kDqm2];
  dx[kDqm2] = (tau_m2_Nm + tau_screw_Nm + tau_roller_stop_Nm - b_m2_ * x[kDqm2]) / J_m2_;
  dx[kQl] = x[kDql];
  dx[kDql] = (-spring.tau_Nm + tau_env_Nm + tau_link_stop_Nm - b_l_ * x[kDql]) / J_l_;
  if (loads != nullptr) {
    *loads = Loads{spring, tau_screw_Nm, tau_roller_stop_Nm, tau_link_stop_Nm, tau_env_Nm};
  }
  return dx;
}

void Plant::Substep(double h_s) {
  const DriveStages m1 = drive1_.Advance(x_[kQm1], x_[kDqm1]);
  // Drive 2 closes its position loop on its own encoder: in that encoder's frame.
  const DriveStages m2 = drive2_.Advance(x_[kQm2] - sensors_.motor2_origin_rad(), x_[kDqm2]);
  const double half = 0.5 * h_s;
  const Vector6 k1 = Derivative(time_s_, x_, m1.start_Nm, m2.start_Nm, nullptr);
  const Vector6 k2 = Derivative(time_s_ + half, x_ + half * k1, m1.mid_Nm, m2.mid_Nm, nullptr);
  const Vector6 k3 = Derivative(time_s_ + half, x_ + half * k2, m1.mid_Nm, m2.mid_Nm, nullptr);
  const Vector6 k4 = Derivative(time_s_ + h_s, x_ + h_s * k3, m1.end_Nm, m2.end_Nm, nullptr);
  x_ += (h_s / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  if (disturbance_.screw_jammed) {
    x_[kQm2] = jam_q_m2_rad_;
    x_[kDqm2] = 0.0;
  }
  ++substeps_;
  // Counted from the last change of h, so the clock does not drift by round-off.
  ++clock_substeps_;
  time_s_ = clock_origin_s_ + static_cast<double>(clock_substeps_) * h_s;
  sensors_.Record(Sample());
}

void Plant::Step(double dt_s, const DriveInput& command) {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) return;
  // Equal substeps no longer than the nominal one; exactly the nominal one when dt_s is a whole
  // number of them (up to dt_s's round-off).
  const double ratio = dt_s * substep_hz_;
  const double whole = std::round(ratio);
  const bool nominal = whole >= 1.0 && std::abs(ratio - whole) <= 1e-9 * whole;
  const double n = nominal ? whole : std::ceil(ratio);
  const double h_s = nominal ? 1.0 / substep_hz_ : dt_s / n;
  if (h_s != substep_s_) {
    drive1_.SetSubstep(h_s);
    drive2_.SetSubstep(h_s);
    substep_s_ = h_s;
    clock_origin_s_ = time_s_;
    clock_substeps_ = 0;
  }
  drive1_.Command(command.motor1_torque_Nm, command.enable);
  if (command.motor2_mode == DriveMode::kPosition) {
    drive2_.CommandPosition(command.motor2_pos_rad, command.motor2_vel_ff_rad_per_s, command.motor2_torque_Nm,
                            command.enable);
  } else {
    drive2_.Command(command.motor2_torque_Nm, command.enable);
  }
  for (int i = 0; i < static_cast<int>(n); ++i) Substep(h_s);
  Publish();
}

SensorReadings Plant::Sense() { return sensors_.Sense(); }

TorqueDrive& Plant::mutable_drive(int motor) { return motor == 0 ? drive1_ : drive2_; }
const TorqueDrive& Plant::drive(int motor) const { return motor == 0 ? drive1_ : drive2_; }

void Plant::SetDriveLimits(int motor, double vel_limit_rad_per_s, double current_limit_A) {
  if (motor != 0 && motor != 1) return;
  mutable_drive(motor).SetLimits(vel_limit_rad_per_s, current_limit_A * torque_constant_Nm_per_A_[motor]);
}

void Plant::SetDriveGains(int motor, double pos_gain_per_s, double vel_gain_Nm_per_rad_per_s,
                          double vel_integrator_gain_Nm_per_rad) {
  if (motor != 0 && motor != 1) return;
  mutable_drive(motor).SetGains(pos_gain_per_s, vel_gain_Nm_per_rad_per_s, vel_integrator_gain_Nm_per_rad);
}

std::uint32_t Plant::drive_error(int motor) const { return motor == 0 || motor == 1 ? drive(motor).error() : 0u; }

void Plant::ClearDriveErrors(int motor) {
  if (motor == 0 || motor == 1) mutable_drive(motor).ClearErrors();
}

double Plant::SpringShare(double t_s) const {
  int broken = disturbance_.broken_leaves;
  if (leaf_break_s_ > 0.0 && t_s >= leaf_break_s_) broken += leaf_break_count_;
  if (broken <= 0) return 1.0;
  return broken >= n_leaves_ ? 0.0 : static_cast<double>(n_leaves_ - broken) / static_cast<double>(n_leaves_);
}

void Plant::SetDisturbance(const PlantDisturbance& disturbance) {
  if (disturbance.screw_jammed && !disturbance_.screw_jammed) jam_q_m2_rad_ = x_[kQm2];
  disturbance_ = disturbance;
}

SensorSample Plant::Sample() const {
  SensorSample s;
  s.time_s = time_s_;
  s.q_m1_rad = x_[kQm1];
  s.dq_m1_rad_per_s = x_[kDqm1];
  s.q_m2_rad = x_[kQm2];
  s.dq_m2_rad_per_s = x_[kDqm2];
  s.q_l_rad = x_[kQl];
  s.dq_l_rad_per_s = x_[kDql];
  s.motor1_torque_Nm = drive1_.applied_Nm();
  s.motor2_torque_Nm = drive2_.applied_Nm();
  return s;
}

void Plant::Publish() {
  Loads loads;
  Derivative(time_s_, x_, drive1_.applied_Nm(), drive2_.applied_Nm(), &loads);
  PlantState& s = state_;
  s.time_s = time_s_;
  s.substeps = substeps_;
  s.q_m1_rad = x_[kQm1];
  s.dq_m1_rad_per_s = x_[kDqm1];
  s.q_m2_rad = x_[kQm2];
  s.dq_m2_rad_per_s = x_[kDqm2];
  s.q_l_rad = x_[kQl];
  s.dq_l_rad_per_s = x_[kDql];
  s.x_r_m = screw_m_per_rad_ * x_[kQm2] + home_offset_m_;
  s.dx_r_m_per_s = screw_m_per_rad_ * x_[kDqm2];
  s.delta_rad = x_[kQl] - x_[kQm1];
  s.tau_spring_Nm = loads.spring.tau_Nm;
  s.k_Nm_per_rad = loads.spring.k_Nm_per_rad;
  s.F_ax_N = loads.spring.F_ax_N;
  s.phi_rad = loads.spring.phi_rad;
  s.F_leaf_N = loads.spring.F_leaf_N;
  s.tau_screw_Nm = loads.tau_screw_Nm;
  s.tau_roller_stop_Nm = loads.tau_roller_stop_Nm;
  s.tau_link_stop_Nm = loads.tau_link_stop_Nm;
  s.tau_env_Nm = loads.tau_env_Nm;
  s.motor1_torque_Nm = drive1_.applied_Nm();
  s.motor2_torque_Nm = drive2_.applied_Nm();
}

}  // namespace vsa::sim
