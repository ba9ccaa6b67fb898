// SPDX-License-Identifier: Apache-2.0
#include "vsa/control/gain_schedule.h"

#include <Eigen/LU>
#include <cmath>

namespace vsa {
namespace {

using Mat5 = Eigen::Matrix<double, 5, 5>;

// exp(m) by scaling and squaring with a Taylor series: the design model's eigenvalues times dt are
// below 1 rad, so a few squarings and 12 terms reach double precision.
Mat5 Expm(const Mat5& m) {
  const double norm = m.cwiseAbs().rowwise().sum().maxCoeff();
  int squarings = 0;
  double scale = 1.0;
  while (norm * scale > 0.25 && squarings < 40) {
    scale *= 0.5;
    ++squarings;
  }
  const Mat5 a = m * scale;
  Mat5 term = Mat5::Identity();
  Mat5 sum = Mat5::Identity();
  for (int i = 1; i <= 12; ++i) {
    term = term * a / static_cast<double>(i);
    sum += term;
  }
  for (int i = 0; i < squarings; ++i) sum = sum * sum;
  return sum;
}

}  // namespace

int DelayStates(double delay_s, double dt_s) {
  if (!std::isfinite(delay_s) || !(delay_s >= 0.0) || !std::isfinite(dt_s) || !(dt_s > 0.0)) return -1;
  const double periods = delay_s / dt_s;
  if (periods > kMaxDelayPeriods + 1e-9) return -1;
  const int whole = static_cast<int>(std::floor(periods + 1e-9));
  return periods - whole > 1e-9 ? whole + 1 : whole;
}

bool DelayedTwoMassModel(const TwoMassParams& p, double k, double dt_s, double delay_s, LqrA* a, LqrB* b) {
  const int in_flight = DelayStates(delay_s, dt_s);
  if (in_flight < 0) return false;
  const int n = kMeasuredStates + in_flight;
  // Continuous mechanical part, states [e_m, de_m, e_l, de_l] and input u, as one block for the ZOH.
  Mat5 m = Mat5::Zero();
  m(0, 1) = 1.0;
  m(1, 0) = -k / p.motor_inertia_kgm2;
  m(1, 1) = -p.motor_damping_Nms_per_rad / p.motor_inertia_kgm2;
  m(1, 2) = k / p.motor_inertia_kgm2;
  m(1, 4) = 1.0 / p.motor_inertia_kgm2;
  m(2, 3) = 1.0;
  m(3, 0) = k / p.link_inertia_kgm2;
  m(3, 2) = -k / p.link_inertia_kgm2;
  m(3, 3) = -p.link_damping_Nms_per_rad / p.link_inertia_kgm2;
  // The delay is `whole` periods plus `frac_s`: over a period the plant feels the torque sent
  // whole + 1 periods ago for frac_s, then the one sent `whole` periods ago.
  const int whole = static_cast<int>(std::floor(delay_s / dt_s + 1e-9));
  const double frac_s = in_flight > whole ? delay_s - whole * dt_s : 0.0;
  const Mat5 period = Expm(m * dt_s);
  const Mat5 late = Expm(m * (dt_s - frac_s));
  const Mat5 early = Expm(m * frac_s);
  const Eigen::Matrix<double, 4, 1> newer = late.block<4, 1>(0, 4);
  const Eigen::Matrix<double, 4, 1> older = late.topLeftCorner<4, 4>() * early.block<4, 1>(0, 4);

  *a = LqrA::Zero(n, n);
  *b = LqrB::Zero(n);
  a->topLeftCorner(4, 4) = period.topLeftCorner<4, 4>();
  // Column of the torque sent j periods ago: the input itself for j = 0, else in-flight state j.
  const auto into = [&](int j, const Eigen::Matrix<double, 4, 1>& g) {
    if (j == 0) b->head(4) += g;
    else a->block(0, kMeasuredStates + j - 1, 4, 1) += g;
  };
  into(whole, newer);
  if (frac_s > 0.0) into(whole + 1, older);
  (*a)(4, 0) = dt_s;
  (*a)(4, 4) = 1.0;
  // The torques in flight shift by one each period; the newest is this period's input.
  if (in_flight > 0) (*b)(kMeasuredStates) = 1.0;
  for (int j = 1; j < in_flight; ++j) (*a)(kMeasuredStates + j, kMeasuredStates + j - 1) = 1.0;
  // What is sent is the LQR's share v plus the feedforward, -k (e_l - e_m) about the reference:
  // x+ = a x + b (v - k (x3 - x1)).
  a->col(0) += k * (*b);
  a->col(2) -= k * (*b);
  return a->allFinite() && b->allFinite();
}

bool SolveDiscreteLqr(const LqrA& a, const LqrB& b, const LqrWeights& w, LqrGain* gain) {
  const Eigen::Index n = a.rows();
  *gain = LqrGain::Zero(n);
  if (n < kMeasuredStates || a.cols() != n || b.rows() != n) return false;
  const auto inv_sq = [](double size) { return 1.0 / (size * size); };
  LqrA q = LqrA::Zero(n, n);
  q(0, 0) = inv_sq(w.motor_error_rad);
  q(1, 1) = inv_sq(w.motor_speed_rad_per_s);
  q(2, 2) = inv_sq(w.link_error_rad);
  q(3, 3) = inv_sq(w.link_speed_rad_per_s);
  q(4, 4) = inv_sq(w.integral_rad_s);
  const double r = inv_sq(w.torque_Nm);

  // Structured doubling (Chu et al., 2004): H_k converges quadratically to the Riccati solution.
  LqrA ak = a;
  LqrA gk = b * b.transpose() / r;
  LqrA hk = q;
  const LqrA eye = LqrA::Identity(n, n);
  bool converged = false;
  for (int it = 0; it < 60 && !converged; ++it) {
    const Eigen::PartialPivLU<LqrA> w_lu(eye + gk * hk);
    const LqrA w_inv_a = w_lu.solve(ak);
    const LqrA w_inv_g = w_lu.solve(gk);
    const LqrA h_next = hk + ak.transpose() * hk * w_inv_a;
    gk = gk + ak * w_inv_g * ak.transpose();
    ak = ak * w_inv_a;
    const double change = (h_next - hk).cwiseAbs().maxCoeff();
    converged = change <= 1e-12 * h_next.cwiseAbs().maxCoeff();
    hk = h_next;
    if (!hk.allFinite()) return false;
  }
  if (!converged) return false;
  const LqrA p = 0.5 * (hk + hk.transpose());
  const double denom = r + (b.transpose() * p * b)(0, 0);
  *gain = (b.transpose() * p * a) / denom;
  return gain->allFinite();
}

GainSchedule::GainSchedule(const TwoMassParams& params, const LqrWeights& weights, double k_min,
                           double k_max, double dt_s, double delay_s)
    : k_min_(k_min), k_max_(k_max) {
  const int in_flight = DelayStates(delay_s, dt_s);
  states_ = kMeasuredStates + (in_flight > 0 ? in_flight : 0);
  for (LqrGain& g : gains_) g = LqrGain::Zero(states_);
  ok_ = std::isfinite(k_min) && std::isfinite(k_max) && k_min > 0.0 && k_max > k_min &&
        std::isfinite(dt_s) && dt_s > 0.0 && in_flight >= 0;
  if (!ok_) return;
  log_k_min_ = std::log(k_min);
  const double log_step = (std::log(k_max) - log_k_min_) / (kPoints - 1);
  inv_log_step_ = 1.0 / log_step;
  for (int i = 0; i < kPoints; ++i) {
    LqrA a;
    LqrB b;
    ok_ = DelayedTwoMassModel(params, std::exp(log_k_min_ + log_step * i), dt_s, delay_s, &a, &b) && ok_;
    ok_ = ok_ && SolveDiscreteLqr(a, b, weights, &gains_[static_cast<std::size_t>(i)]);
  }
}

LqrGain GainSchedule::At(double k) const {
  if (!(k > k_min_)) return gains_.front();
  if (!(k < k_max_)) return gains_.back();
  const double s = (std::log(k) - log_k_min_) * inv_log_step_;
  const int i = static_cast<int>(s);
  if (i >= kPoints - 1) return gains_.back();
  const double f = s - i;
  const auto lo = static_cast<std::size_t>(i);
  return (1.0 - f) * gains_[lo] + f * gains_[lo + 1];
}

}  // namespace vsa
