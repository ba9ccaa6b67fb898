// SPDX-License-Identifier: Apache-2.0
#include "vsa/control/motor1_loop.h"

#include <algorithm>
#include <cmath>

#include "vsa/spring/spring_model.h"

namespace vsa {
namespace {

TwoMassParams TwoMassFromConfig(const ActuatorConfig& c) {
  return {c.motor1.inertia_kgm2, c.motor1.damping_Nms_per_rad, c.link.inertia_kgm2,
          c.link.damping_Nms_per_rad};
}

LqrWeights WeightsFromConfig(const ControlConfig& c) {
  return {c.lqr_motor_error_rad, c.lqr_motor_speed_rad_per_s, c.lqr_link_error_rad,
          c.lqr_link_speed_rad_per_s, c.lqr_integral_rad_s,     c.lqr_torque_Nm};
}

// The small-deflection stiffness at delta = 0 (Eq. 9): the schedule's grid spans the travel with
// some room either side, as the table's k differs a little from it.
double SmallK(const SpringParams& p, double x_r_m) {
  return 3.0 * p.n_leaves * p.E_Pa * p.I_m4() * p.r_m * p.r_m / (x_r_m * x_r_m * x_r_m);
}

}  // namespace

void SpeedFoldback(double limit, double speed_limit, double fraction, double omega, double* lo, double* hi) {
  const double start = fraction * speed_limit;
  const double span = std::max(speed_limit - start, 1e-9);
  const double scale = std::clamp((speed_limit - std::fabs(omega)) / span, 0.0, 1.0);
  *lo = -limit;
  *hi = limit;
  if (omega > start) *hi = limit * scale;
  if (omega < -start) *lo = -limit * scale;
}

Motor1Loop::Motor1Loop(const ActuatorConfig& c)
    : schedule_(TwoMassFromConfig(c), WeightsFromConfig(c.control),
                0.5 * SmallK(SpringParamsFromConfig(c), c.spring.x_r_max_m),
                2.0 * SmallK(SpringParamsFromConfig(c), c.spring.x_r_min_m), 1.0 / c.control.rate_hz,
                c.control.motor1_feedback_latency_s),
      inertia_kgm2_(c.motor1.inertia_kgm2),
      damping_Nms_per_rad_(c.motor1.damping_Nms_per_rad),
      torque_limit_Nm_(c.motor1.torque_limit_Nm),
      speed_limit_rad_per_s_(c.motor1.speed_limit_rad_per_s),
      foldback_fraction_(c.control.speed_foldback_fraction),
      integral_limit_Nm_(c.control.motor1_integral_limit_Nm) {}

double Motor1Loop::Update(const Motor1Input& in, double dt_s) {
  const LqrGain gain = schedule_.At(in.k_Nm_per_rad);
  const int in_flight = schedule_.states() - kMeasuredStates;
  const double e_m = in.q_m1_rad - in.r_m_rad;
  const double e_l = in.q_l_rad - in.r_l_rad;
  LqrState x = LqrState::Zero(schedule_.states());
  x(0) = e_m;
  x(1) = in.dq_m1_rad_per_s - in.dr_m_rad_per_s;
  x(2) = e_l;
  x(3) = in.dq_l_rad_per_s - in.dr_l_rad_per_s;
  x(4) = integral_rad_s_;
  for (int j = 0; j < in_flight; ++j) x(kMeasuredStates + j) = in_flight_[static_cast<std::size_t>(j)];
  const double feedforward = -in.tau_spring_Nm + inertia_kgm2_ * in.ddr_m_rad_per_s2 +
                             damping_Nms_per_rad_ * in.dr_m_rad_per_s;
  const double raw = feedforward - (gain * x)(0, 0);
  double lo = 0.0, hi = 0.0;
  SpeedFoldback(torque_limit_Nm_, speed_limit_rad_per_s_, foldback_fraction_, in.dq_m1_rad_per_s, &lo, &hi);
  const double torque = std::clamp(raw, lo, hi);

  // The torque sent, as the design model holds it: less the feedforward about the reference
  // (-T linearised: -k (e_l - e_m)), so a limited torque is remembered as what it was.
  for (int j = in_flight - 1; j > 0; --j) {
    in_flight_[static_cast<std::size_t>(j)] = in_flight_[static_cast<std::size_t>(j - 1)];
  }
  if (in_flight > 0) in_flight_[0] = torque - feedforward - in.k_Nm_per_rad * (e_l - e_m);

  // Integrate unless the output is pinned and the error would pin it harder (u = -K5 z).
  const double k5 = gain(0, 4);
  const bool pinned_hi = raw >= hi && k5 * e_m < 0.0;
  const bool pinned_lo = raw <= lo && k5 * e_m > 0.0;
  if (!pinned_hi && !pinned_lo) integral_rad_s_ += e_m * dt_s;
  if (std::fabs(k5) > 0.0) {
    const double bound = integral_limit_Nm_ / std::fabs(k5);
    integral_rad_s_ = std::clamp(integral_rad_s_, -bound, bound);
  }
  return torque;
}

}  // namespace vsa
