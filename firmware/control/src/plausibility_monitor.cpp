// SPDX-License-Identifier: Apache-2.0
#include "vsa/control/plausibility_monitor.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "vsa/control/status.h"

namespace vsa {

namespace {

constexpr int kMotor1 = 0;
constexpr int kLink = 2;

}  // namespace

PlausibilityMonitor::PlausibilityMonitor(const PlausibilityLimits& limits)
    : limits_(limits),
      noise_alpha_(1.0 - std::exp(-limits.period_s / limits.noise_window_s)),
      residual_alpha_(1.0 - std::exp(-2.0 * std::numbers::pi * limits.residual_hz * limits.period_s)),
      inertia_per_period_(limits.motor1_inertia_kgm2 / limits.period_s),
      ratio_alpha_(1.0 - std::exp(-limits.period_s / limits.stiffness_tau_s)) {}

void PlausibilityMonitor::Restart() {
  age_over_s_ = 0.0;
  for (int i = 0; i < 3; ++i) {
    noise_ms_[i] = 0.0;
    noise_rms_rad_[i] = 0.0;
  }
  torque_primed_ = false;
  residual_Nm_ = 0.0;
  residual_over_s_ = 0.0;
  measured_lp_Nm_ = 0.0;
  model_lp_Nm_ = 0.0;
  ratio_ = 1.0;
  ratio_judged_ = false;
  ratio_over_s_ = 0.0;
  suspect_ = -1;
  holdoff_s_ = 0.0;
}

std::uint32_t PlausibilityMonitor::Update(const PlausibilityInput& in) {
  clock_s_ += in.period_s;
  const double max_gap_s = 1.5 * limits_.period_s;
  if (in.period_s > kStallPeriods * limits_.period_s) {
    holdoff_s_ = kStallHoldoff_s;
  } else if (holdoff_s_ > 0.0) {
    holdoff_s_ = std::max(0.0, holdoff_s_ - in.period_s);
  }
  const bool was_fresh = last_fresh_;
  last_fresh_ = in.fresh;
  ratio_judged_ = false;
  if (!in.fresh) {
    // Nothing new to judge; a reading that does not come is FeedbackMonitor's to time out.
    for (double& s : unchanged_s_) s += in.period_s;
    return 0;
  }
  // The first reading only starts the history: a sensor's start-up (a latency line filled with
  // its first sample) must not set the baseline of the reading age.
  const bool after_stall = holdoff_s_ > 0.0;
  std::uint32_t faults = have_reading_ && clock_comparable_ ? CheckAge(in) : 0u;
  if (after_stall) {
    // The readings queued while the loop did not run come late by what it stalled: not judged.
    age_over_s_ = 0.0;
    faults = 0;
  }
  const double gap_s = in.utime > last_utime_ ? static_cast<double>(in.utime - last_utime_) * 1e-6 : 0.0;
  const bool consecutive = have_reading_ && was_fresh && !in.skipped && in.period_s <= max_gap_s &&
                           (!clock_comparable_ || gap_s <= max_gap_s);
  if (have_reading_) {
    for (int i = 0; i < 3; ++i) unchanged_s_[i] = in.q_rad[i] == last_q_[i] ? unchanged_s_[i] + in.period_s : 0.0;
  }
  if (consecutive && !after_stall) faults |= CheckNoise(in);
  if (!consecutive) torque_primed_ = false;  // the next pair starts the residual's difference again
  if (after_stall) {
    PlausibilityInput held = in;
    held.judge_torque = false;  // its windows start again once the hold-off is over
    faults |= CheckTorque(held);
  } else {
    faults |= CheckTorque(in);
  }
  have_reading_ = true;
  last_utime_ = in.utime;
  for (int i = 0; i < 3; ++i) {
    last_q_[i] = in.q_rad[i];
    last_dq_[i] = in.dq_rad_per_s[i];
  }
  return faults;
}

std::uint32_t PlausibilityMonitor::CheckAge(const PlausibilityInput& in) {
  // The offset between the core's clock and the reading's: constant for readings as fresh as they
  // come (whatever the two clocks' epochs), larger by what a reading is late.
  const double offset_s = clock_s_ - static_cast<double>(in.utime) * 1e-6;
  age_baseline_s_ = have_baseline_ ? std::min(offset_s, age_baseline_s_ + kAgeBaselineCreep * in.period_s) : offset_s;
  have_baseline_ = true;
  age_excess_s_ = offset_s - age_baseline_s_;
  age_over_s_ = age_excess_s_ > limits_.age_max_s ? age_over_s_ + in.period_s : 0.0;
  return age_over_s_ >= limits_.age_time_s ? std::uint32_t{kFaultReadingAge} : 0u;
}

// Over one nominal period: the readings are consecutive (Update).
std::uint32_t PlausibilityMonitor::CheckNoise(const PlausibilityInput& in) {
  const double dt_s = limits_.period_s;
  const double alpha = noise_alpha_;
  std::uint32_t faults = 0;
  for (int i = 0; i < 3; ++i) {
    const double bound = limits_.noise_max_rad[i];
    if (bound <= 0.0) continue;  // not judged (control.encoder_noise_max_*_rad 0)
    const double e = in.q_rad[i] - last_q_[i] - 0.5 * dt_s * (in.dq_rad_per_s[i] + last_dq_[i]);
    const double e2 = std::min(e * e, 9.0 * bound * bound);
    noise_ms_[i] += alpha * (e2 - noise_ms_[i]);
    noise_rms_rad_[i] = std::sqrt(noise_ms_[i]);
    if (noise_rms_rad_[i] <= bound) continue;
    // A position that does not change while its velocity says it moves is a frozen encoder, not
    // a noisy one: named so once it has been frozen for stuck_time_s.
    const bool frozen = unchanged_s_[i] > 0.0;
    if (frozen && unchanged_s_[i] < limits_.stuck_time_s) continue;
    faults |= frozen ? kFaultEncoderStuck : kFaultEncoderNoise;
    if (suspect_ < 0) suspect_ = i;
  }
  return faults;
}

std::uint32_t PlausibilityMonitor::CheckTorque(const PlausibilityInput& in) {
  if (!in.judge_torque) {
    torque_primed_ = false;
    residual_Nm_ = 0.0;
    residual_over_s_ = 0.0;
    measured_lp_Nm_ = 0.0;
    model_lp_Nm_ = 0.0;
    return 0;
  }
  const double v = in.dq_rad_per_s[kMotor1];
  std::uint32_t stiffness = 0;
  if (torque_primed_) {
    // Trapezoidal in the torques and the speed, as LinkLoadObserver: a ringing spring balances out.
    const double measured = inertia_per_period_ * (v - last_v1_) +
                            0.5 * limits_.motor1_damping_Nms_per_rad * (v + last_v1_) -
                            0.5 * (in.motor1_torque_Nm + last_tau_);
    const double model = 0.5 * (in.tau_spring_Nm + last_spring_);
    const double r = measured - model;
    residual_Nm_ += residual_alpha_ * (r - residual_Nm_);
    stiffness = CheckStiffness(in, measured, model);
  }
  torque_primed_ = true;
  last_v1_ = v;
  last_tau_ = in.motor1_torque_Nm;
  last_spring_ = in.tau_spring_Nm;
  const double bound = limits_.residual_Nm + limits_.residual_fraction * std::fabs(in.tau_spring_Nm);
  residual_over_s_ = std::fabs(residual_Nm_) > bound ? residual_over_s_ + in.period_s : 0.0;
  if (residual_over_s_ < limits_.residual_time_s) return stiffness;
  for (int i : {kLink, kMotor1}) {
    if (unchanged_s_[i] >= limits_.stuck_time_s) {
      if (suspect_ < 0) suspect_ = i;
      return kFaultEncoderStuck;
    }
  }
  return kFaultTorqueResidual;
}

// The spring's torque as motor 1 feels it (+T, docs/design.md Units and signs) over the table's,
// both through the residual's low-pass (so a ringing spring shows in both alike), judged where the
// table's is large enough that the drive's torque noise does not dominate the ratio.
std::uint32_t PlausibilityMonitor::CheckStiffness(const PlausibilityInput& in, double measured_Nm, double model_Nm) {
  measured_lp_Nm_ += residual_alpha_ * (measured_Nm - measured_lp_Nm_);
  model_lp_Nm_ += residual_alpha_ * (model_Nm - model_lp_Nm_);
  if (!(std::fabs(model_lp_Nm_) >= limits_.stiffness_min_torque_Nm)) return 0;  // held, its window too
  ratio_judged_ = true;
  ratio_ += ratio_alpha_ * (measured_lp_Nm_ / model_lp_Nm_ - ratio_);
  if (!in.stiffness_armed) {
    ratio_over_s_ = 0.0;
    return 0;
  }
  ratio_over_s_ = std::fabs(ratio_ - 1.0) > limits_.stiffness_margin ? ratio_over_s_ + in.period_s : 0.0;
  return ratio_over_s_ >= limits_.stiffness_time_s ? std::uint32_t{kFaultStiffnessMismatch} : 0u;
}

}  // namespace vsa
