// SPDX-License-Identifier: Apache-2.0
#pragma once

// Motor 1's loop: discrete LQR on the linearised two-mass model with the loop's own delay, gain-
// scheduled over the stiffness. All gains are computed at construction (Eigen types of fixed
// maximum size, no heap); a cycle only interpolates.

#include <Eigen/Core>
#include <array>

namespace vsa {

/// Inertias and damping of motor 1 (at the gearbox output) and the link.
struct TwoMassParams {
  double motor_inertia_kgm2 = 0.01;
  double motor_damping_Nms_per_rad = 0.05;
  double link_inertia_kgm2 = 0.005;
  double link_damping_Nms_per_rad = 0.001;
};

/// LQR weights by Bryson's rule: each is the size of that state (or of the torque) that costs 1.
struct LqrWeights {
  double motor_error_rad = 0.01;
  double motor_speed_rad_per_s = 1.0;
  double link_error_rad = 0.01;
  double link_speed_rad_per_s = 1.0;
  double integral_rad_s = 0.0005;
  double torque_Nm = 2.0;
};

/// The longest loop delay the design takes, in control periods (the torques still in flight are
/// states: this many at most).
inline constexpr int kMaxDelayPeriods = 4;  // 4 ms at 1 kHz; more states cost the design stack (on an MCU) as their square
/// The measured states: [q_m1 - r_m, dq_m1 - dr_m, q_l - r_l, dq_l - dr_l, integral of (q_m1 - r_m)].
inline constexpr int kMeasuredStates = 5;
inline constexpr int kMaxLqrStates = kMeasuredStates + kMaxDelayPeriods;

/// State of motor 1's loop: the measured states, then the torques sent but not yet felt in the
/// feedback, newest first (as deviations from what the feedforward alone would send, see
/// DelayedTwoMassModel). Sized at construction: 5 + the delay's periods, rounded up.
using LqrState = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxLqrStates, 1>;
/// u = -K x: the torque on motor 1 on top of the feedforward.
using LqrGain = Eigen::Matrix<double, 1, Eigen::Dynamic, Eigen::RowMajor, 1, kMaxLqrStates>;
using LqrA = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxLqrStates, kMaxLqrStates>;
using LqrB = LqrState;

/// Torques in flight for a loop delay: ceil(delay / dt), or -1 when the delay is negative, not a
/// number or more than kMaxDelayPeriods periods.
int DelayStates(double delay_s, double dt_s);

/// Zero-order-hold discretisation of the design model at stiffness k over dt_s, with the loop's
/// delay: a torque computed from feedback sampled at t acts on the plant from t + delay_s (the
/// feedback's age plus the transport to the drive; sub-period delays split the period). Motor 1 is
/// a damped inertia pulled by the spring (k), driven by the torque sent delay_s earlier; the link
/// is pulled towards motor 1 through k; the integrator is the forward-Euler sum x5 += dt x1. The
/// input is the LQR's share: the loop also sends the feedforward -T(delta) from the same (old)
/// feedback, which the model holds as -k (x3 - x1) at the sample. (a, b) are 5 + DelayStates(delay_s)
/// square; false when the delay is out of range.
bool DelayedTwoMassModel(const TwoMassParams& params, double k_Nm_per_rad, double dt_s, double delay_s,
                         LqrA* a, LqrB* b);

/// Discrete LQR gain for (a, b) and the weights (the torques in flight cost nothing), by the
/// structured doubling algorithm on the Riccati equation. False (and a zero gain) when it does not
/// converge.
bool SolveDiscreteLqr(const LqrA& a, const LqrB& b, const LqrWeights& weights, LqrGain* gain);

/// LQR gains on a log-spaced grid of stiffness, interpolated in log k.
class GainSchedule {
 public:
  static constexpr int kPoints = 28;

  /// Designs the gains for kPoints stiffnesses from k_min to k_max at period dt_s, for a loop
  /// delay of delay_s (see DelayedTwoMassModel).
  GainSchedule(const TwoMassParams& params, const LqrWeights& weights, double k_min_Nm_per_rad,
               double k_max_Nm_per_rad, double dt_s, double delay_s = 0.0);

  /// True when every grid point's design converged, k_min < k_max and the delay is designable.
  bool ok() const { return ok_; }
  /// The gain at stiffness k, linear in log k between grid points, clamped to the grid's ends.
  LqrGain At(double k_Nm_per_rad) const;
  double k_min_Nm_per_rad() const { return k_min_; }
  double k_max_Nm_per_rad() const { return k_max_; }
  /// The number of states: 5 + the torques in flight.
  int states() const { return states_; }
  const LqrGain& GridGain(int i) const { return gains_[static_cast<std::size_t>(i)]; }

 private:
  std::array<LqrGain, kPoints> gains_{};
  double k_min_ = 1.0;
  double k_max_ = 1.0;
  double log_k_min_ = 0.0;
  double inv_log_step_ = 0.0;
  int states_ = kMeasuredStates;
  bool ok_ = false;
};

}  // namespace vsa
