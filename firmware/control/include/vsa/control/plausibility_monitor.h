// SPDX-License-Identifier: Apache-2.0
#pragma once

// The sensors doubted (docs/design.md, Plausibility): model-based residuals that the limit checks
// cannot see, each with its own fault. Pure logic, no heap, a fixed cost per cycle.
//   reading age      a fresh reading older than usual (its utime against the core's clock, over
//                    the smallest offset seen, which follows a slow growth at kAgeBaselineCreep)
//                    by more than age_max_s, for age_time_s: kFaultReadingAge
//   (noise and torque residual difference consecutive readings only, over the nominal period:
//   fresh on two cycles in a row, neither the cycle nor, where their clock is comparable, the
//   readings more than 1.5 periods apart; a late wake-up or a plant catching up is skipped)
//   encoder noise    each encoder's innovation against its own drive's velocity,
//                    e = q_k - q_k-1 - dt (v_k + v_k-1) / 2, its mean square over noise_window_s
//                    (each e^2 clipped at 9 bounds^2: one spike, two innovations, cannot trip
//                    it) above noise_max^2: kFaultEncoderNoise; kFaultEncoderStuck when the
//                    position has not changed for stuck_time_s (its velocity says it moves)
//   torque residual  motor 1's own equation, J q'' + b q' = tau_m1 + T, with the torque its drive
//                    reports: r = LPF[J dv/dt + b v - tau_m1 - T] beyond residual_Nm +
//                    residual_fraction |T| for residual_time_s: kFaultTorqueResidual, or
//                    kFaultEncoderStuck when motor 1's or the link's reading has not changed for
//                    stuck_time_s then (a frozen encoder makes the model's T wrong, and nothing else
//                    shows it: against a wall the link stands still too, but motor 1's torque
//                    then matches T)
//   stiffness ratio  the spring's torque motor 1's equation says, J dv/dt + b v - tau_m1 (low-passed
//                    as the residual), over the table's T (likewise), where |T| (low-passed) is at
//                    least stiffness_min_torque_Nm; that ratio low-passed with stiffness_tau_s:
//                    ratio() (1 after Restart, held while not judged). Armed (the table identified,
//                    or its nominal spring trusted), |ratio - 1| beyond stiffness_margin for
//                    stiffness_time_s (counted while judged only): kFaultStiffnessMismatch

#include <cstdint>

namespace vsa {

struct PlausibilityLimits {
  double period_s = 0.001;  ///< the nominal control period: readings further apart are not differenced
  double age_max_s = 0.0015;
  double age_time_s = 0.02;
  double noise_window_s = 0.02;
  double noise_max_rad[3] = {0.001, 0.0, 0.001};  ///< motor1, motor2, link; 0: not judged
  double residual_Nm = 0.5;
  double residual_fraction = 0.3;
  double residual_time_s = 0.01;
  double residual_hz = 50.0;
  double stuck_time_s = 0.01;
  double motor1_inertia_kgm2 = 0.0;
  double motor1_damping_Nms_per_rad = 0.0;
  double stiffness_min_torque_Nm = 2.0;  ///< the ratio judged only where |T| is at least this
  double stiffness_tau_s = 0.05;         ///< the ratio's low-pass time constant
  double stiffness_margin = 0.06;        ///< |ratio - 1| beyond this ...
  double stiffness_time_s = 0.05;        ///< ... this long (while judged): kFaultStiffnessMismatch
};

/// One cycle's inputs. Shafts in the order motor1, motor2, link (Feedback's).
struct PlausibilityInput {
  double period_s = 0.0;         ///< this cycle's period (the core's clock advances by it)
  bool fresh = false;            ///< a new reading (FeedbackMonitor's judgement)
  bool skipped = false;          ///< not the next reading after the last (Feedback::readings_skipped)
  std::uint64_t utime = 0;       ///< the reading's own time [us]
  double q_rad[3] = {0, 0, 0};   ///< raw readings (zeros do not matter here)
  double dq_rad_per_s[3] = {0, 0, 0};
  double motor1_torque_Nm = 0.0; ///< what motor 1's drive reports it applies
  double tau_spring_Nm = 0.0;    ///< the model's T(delta, x_r)
  bool judge_torque = false;     ///< the model's T is meant (homed, zeroed, drives in closed loop)
  bool stiffness_armed = false;  ///< the table is meant to be the spring (identified, or trusted nominal)
};

class PlausibilityMonitor {
 public:
  /// How fast the reading-age baseline follows an offset that grows [s per s]: a clock that drifts
  /// or a simulated plant that dropped periods is not a late reading; a delay is (it comes at once).
  static constexpr double kAgeBaselineCreep = 0.001;
  /// After a stall (a cycle longer than kStallPeriods nominal ones: the loop did not run; a late
  /// wake-up of a few periods, common on a loaded machine, is not one) the drives were left alone
  /// for that long: a drive's watchdog may have tripped and idled its motor, whose
  /// error comes with the drive's next heartbeat (ODrive's: 100 ms), and an unheld motor moves as
  /// the spring pushes it. What the sensors say then is the stall's consequence, not a sensor's
  /// fault: the encoder innovation, the torque residual and the stiffness ratio are not judged for
  /// this long after one (the reading age is: a late reading is what it measures).
  static constexpr double kStallHoldoff_s = 0.3;
  static constexpr double kStallPeriods = 10.0;

  explicit PlausibilityMonitor(const PlausibilityLimits& limits);

  /// False where the readings' utime does not keep the loop clock's pace (a backend stamping the
  /// wall clock under a lockstep loop): no reading age then, and readings count as consecutive
  /// by the cycles alone.
  void SetReadingClockComparable(bool comparable) { clock_comparable_ = comparable; }
  /// One cycle; returns the FaultBit values to latch (0: plausible).
  std::uint32_t Update(const PlausibilityInput& in);
  /// After faults are cleared: the windows start again (the reading-age baseline stays).
  void Restart();

  double age_excess_s() const { return age_excess_s_; }
  double noise_rms_rad(int shaft) const { return noise_rms_rad_[shaft]; }
  double residual_Nm() const { return residual_Nm_; }
  /// The spring's measured over its modelled torque (low-passed): 1 until judged, held while not.
  double stiffness_ratio() const { return ratio_; }
  /// Whether the ratio was judged this cycle (|T| large enough, motor 1's equation meant).
  bool stiffness_judged() const { return ratio_judged_; }
  /// The shaft a stuck or noise fault was raised for: 0 motor1, 1 motor2, 2 link; -1 none yet.
  int suspect_shaft() const { return suspect_; }

 private:
  std::uint32_t CheckAge(const PlausibilityInput& in);
  std::uint32_t CheckNoise(const PlausibilityInput& in);
  std::uint32_t CheckTorque(const PlausibilityInput& in);
  std::uint32_t CheckStiffness(const PlausibilityInput& in, double measured_Nm, double model_Nm);

  PlausibilityLimits limits_;
  double noise_alpha_;     // the mean square's weight per period (over the nominal period: no exp a cycle)
  double residual_alpha_;  // the residual's low-pass, likewise
  double inertia_per_period_;  // J_m1 / period
  double ratio_alpha_;         // the stiffness ratio's low-pass, likewise
  bool clock_comparable_ = true;
  bool last_fresh_ = false;
  double clock_s_ = 0.0;
  bool have_baseline_ = false;
  double age_baseline_s_ = 0.0;
  double age_excess_s_ = 0.0;
  double age_over_s_ = 0.0;
  bool have_reading_ = false;
  std::uint64_t last_utime_ = 0;
  double last_q_[3] = {0, 0, 0};
  double last_dq_[3] = {0, 0, 0};
  double noise_ms_[3] = {0, 0, 0};
  double noise_rms_rad_[3] = {0, 0, 0};
  double unchanged_s_[3] = {0, 0, 0};
  bool torque_primed_ = false;
  double last_v1_ = 0.0;
  double last_tau_ = 0.0;
  double last_spring_ = 0.0;
  double residual_Nm_ = 0.0;
  double residual_over_s_ = 0.0;
  double measured_lp_Nm_ = 0.0;  // the spring's torque from motor 1's equation, low-passed
  double model_lp_Nm_ = 0.0;     // the table's T, through the same low-pass
  double ratio_ = 1.0;
  bool ratio_judged_ = false;
  double ratio_over_s_ = 0.0;
  int suspect_ = -1;
  double holdoff_s_ = 0.0;  // left of kStallHoldoff_s after a stalled cycle
};

}  // namespace vsa
