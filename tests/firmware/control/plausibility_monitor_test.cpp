// SPDX-License-Identifier: Apache-2.0
// PlausibilityMonitor: each residual trips on its fault and stays quiet on consistent readings.
#include "vsa/control/plausibility_monitor.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>

#include "vsa/control/status.h"

namespace vsa {
namespace {

constexpr double kDt_s = 0.001;

/// Readings of a consistent motion: motor 1 and the link swing as sines, motor 2 ramps up and
/// down; motor 1's drive reports the torque its equation needs with a spring torque T = 40 delta.
class Motion {
 public:
  explicit Motion(const PlausibilityLimits& limits) : limits_(limits) {}

  PlausibilityInput At(int k) const {
    const double t = k * kDt_s;
    PlausibilityInput in;
    in.period_s = kDt_s;
    in.fresh = true;
    in.utime = static_cast<std::uint64_t>(std::llround(t * 1e6)) + 5'000'000;  // another epoch
    const double w1 = 2.0 * M_PI * 3.0, w2 = 2.0 * M_PI * 1.0;
    in.q_rad[0] = 0.3 * std::sin(w1 * t);
    in.dq_rad_per_s[0] = 0.3 * w1 * std::cos(w1 * t);
    const double a1 = -0.3 * w1 * w1 * std::sin(w1 * t);
    in.q_rad[1] = 40.0 * std::sin(w2 * t);
    in.dq_rad_per_s[1] = 40.0 * w2 * std::cos(w2 * t);
    in.q_rad[2] = 0.25 * std::sin(w1 * t + 0.1);
    in.dq_rad_per_s[2] = 0.25 * w1 * std::cos(w1 * t + 0.1);
    in.tau_spring_Nm = 40.0 * (in.q_rad[2] - in.q_rad[0]);
    in.motor1_torque_Nm = limits_.motor1_inertia_kgm2 * a1 + limits_.motor1_damping_Nms_per_rad * in.dq_rad_per_s[0] -
                          in.tau_spring_Nm;
    in.judge_torque = true;
    return in;
  }

 private:
  PlausibilityLimits limits_;
};

PlausibilityLimits Limits() {
  PlausibilityLimits l;
  l.noise_max_rad[1] = 0.05;  // motor 2 judged too (the shipped config leaves it out)
  l.motor1_inertia_kgm2 = 0.01;
  l.motor1_damping_Nms_per_rad = 0.05;
  return l;
}

/// Cycles until Update returns a fault, at most n; -1 if none did (the faults in *seen).
template <typename Change> int CyclesToFault(PlausibilityMonitor& m, const Motion& motion, int from, int n, Change change,
                                             std::uint32_t* seen) {
  *seen = 0;
  for (int k = from; k < from + n; ++k) {
    PlausibilityInput in = motion.At(k);
    change(k, in);
    if ((*seen = m.Update(in)) != 0) return k - from;
  }
  return -1;
}

TEST(PlausibilityMonitorTest, ConsistentReadingsAreQuietWithTheResidualsFarFromTheirBounds) {
  const PlausibilityLimits limits = Limits();
  PlausibilityMonitor m(limits);
  const Motion motion(limits);
  double noise_max[3] = {0, 0, 0}, residual_max = 0.0, age_max = 0.0;
  for (int k = 0; k < 5000; ++k) {
    ASSERT_EQ(m.Update(motion.At(k)), 0u) << k;
    for (int i = 0; i < 3; ++i) noise_max[i] = std::max(noise_max[i], m.noise_rms_rad(i));
    residual_max = std::max(residual_max, std::fabs(m.residual_Nm()));
    age_max = std::max(age_max, m.age_excess_s());
  }
  for (int i = 0; i < 3; ++i) EXPECT_LT(noise_max[i], 0.05 * limits.noise_max_rad[i]) << i;
  EXPECT_LT(residual_max, 0.05 * limits.residual_Nm);
  EXPECT_LT(age_max, 1e-9);
  EXPECT_EQ(m.suspect_shaft(), -1);
}

TEST(PlausibilityMonitorTest, ANoisyEncoderTripsEncoderNoiseAndNamesItsShaftOneSpikeDoesNot) {
  const PlausibilityLimits limits = Limits();
  const Motion motion(limits);
  std::uint32_t seen = 0;
  {
    PlausibilityMonitor m(limits);
    // One 50 mrad spike on motor 1: clipped, it cannot carry the mean square over the bound.
    EXPECT_EQ(CyclesToFault(m, motion, 0, 500, [](int k, PlausibilityInput& in) { if (k == 200) in.q_rad[0] += 0.05; }, &seen), -1);
  }
  PlausibilityMonitor m(limits);
  std::mt19937 gen(9);
  std::normal_distribution<double> noise(0.0, 0.002);
  ASSERT_EQ(CyclesToFault(m, motion, 0, 200, [](int, PlausibilityInput&) {}, &seen), -1);
  const int cycles = CyclesToFault(m, motion, 200, 200, [&](int, PlausibilityInput& in) { in.q_rad[2] += noise(gen); }, &seen);
  EXPECT_EQ(seen, static_cast<std::uint32_t>(kFaultEncoderNoise));
  EXPECT_GE(cycles, 0);
  EXPECT_LE(cycles, 20);
  EXPECT_EQ(m.suspect_shaft(), 2);
}

TEST(PlausibilityMonitorTest, ReadingsTwoPeriodsOldTripReadingAgeAfterItsTimeOneOldOrADriftDoNot) {
  const PlausibilityLimits limits = Limits();
  const Motion motion(limits);
  std::uint32_t seen = 0;
  auto delayed = [](std::uint64_t us) { return [us](int, PlausibilityInput& in) { in.utime -= us; }; };
  {
    PlausibilityMonitor m(limits);
    ASSERT_EQ(CyclesToFault(m, motion, 0, 100, delayed(0), &seen), -1);
    EXPECT_EQ(CyclesToFault(m, motion, 100, 2000, delayed(1000), &seen), -1);  // 1 ms: under age_max_s
  }
  {
    PlausibilityMonitor m(limits);
    // The reading's clock drifts 0.5 ms a second behind: the baseline follows it.
    EXPECT_EQ(CyclesToFault(m, motion, 0, 10000, [](int k, PlausibilityInput& in) { in.utime -= static_cast<std::uint64_t>(k / 2); }, &seen), -1);
  }
  {
    // Readings on the wall clock under a lockstep loop that runs 20 % fast: their clock falls
    // behind by 0.2 s a second. Not comparable (Hal::ReadingsKeepLoopPace): no age is told.
    PlausibilityMonitor m(limits);
    m.SetReadingClockComparable(false);
    EXPECT_EQ(CyclesToFault(m, motion, 0, 2000, [](int k, PlausibilityInput& in) { in.utime -= static_cast<std::uint64_t>(200 * k); }, &seen), -1);
    EXPECT_EQ(m.age_excess_s(), 0.0);
  }
  PlausibilityMonitor m(limits);
  ASSERT_EQ(CyclesToFault(m, motion, 0, 100, delayed(0), &seen), -1);
  const int cycles = CyclesToFault(m, motion, 100, 100, delayed(2000), &seen);
  EXPECT_EQ(seen, static_cast<std::uint32_t>(kFaultReadingAge));
  EXPECT_EQ(cycles, static_cast<int>(std::lround(limits.age_time_s / kDt_s)) - 1);
  EXPECT_NEAR(m.age_excess_s(), 0.002, 1e-4);
}

TEST(PlausibilityMonitorTest, AMotor1TorqueOffTheModelTripsTorqueResidualOrEncoderStuckWithAFrozenReading) {
  const PlausibilityLimits limits = Limits();
  const Motion motion(limits);
  std::uint32_t seen = 0;
  {
    // The spring stiffer than the model by 80 %: the reported torque answers a larger T.
    PlausibilityMonitor m(limits);
    auto stiffer = [](int, PlausibilityInput& in) { in.motor1_torque_Nm -= 0.8 * in.tau_spring_Nm; };
    EXPECT_GE(CyclesToFault(m, motion, 0, 400, stiffer, &seen), 0);
    EXPECT_EQ(seen, static_cast<std::uint32_t>(kFaultTorqueResidual));
  }
  {
    // Not judged where the model's T is not meant (not homed, drives off, ...).
    PlausibilityMonitor m(limits);
    auto unjudged = [](int, PlausibilityInput& in) { in.motor1_torque_Nm += 5.0; in.judge_torque = false; };
    EXPECT_EQ(CyclesToFault(m, motion, 0, 400, unjudged, &seen), -1);
    EXPECT_EQ(m.residual_Nm(), 0.0);
  }
  // The link's encoder frozen at 100 cycles: the model's deflection goes wrong, the torque does not
  // follow it, and the reading has not changed: encoder_stuck, the link named.
  PlausibilityMonitor m(limits);
  PlausibilityInput frozen = motion.At(100);
  auto stuck = [&](int, PlausibilityInput& in) {
    const double true_spring = in.tau_spring_Nm;
    in.q_rad[2] = frozen.q_rad[2];
    in.dq_rad_per_s[2] = frozen.dq_rad_per_s[2];
    in.tau_spring_Nm = 40.0 * (in.q_rad[2] - in.q_rad[0]);
    (void)true_spring;  // the drive's torque still answers the true spring (Motion's)
  };
  ASSERT_EQ(CyclesToFault(m, motion, 0, 100, [](int, PlausibilityInput&) {}, &seen), -1);
  const int cycles = CyclesToFault(m, motion, 100, 400, stuck, &seen);
  EXPECT_GE(cycles, 0);
  EXPECT_EQ(seen, static_cast<std::uint32_t>(kFaultEncoderStuck));
  EXPECT_EQ(m.suspect_shaft(), 2);
}

TEST(PlausibilityMonitorTest, AGapBetweenReadingsIsNotDifferencedAndRestartForgetsTheWindows) {
  const PlausibilityLimits limits = Limits();
  const Motion motion(limits);
  PlausibilityMonitor m(limits);
  for (int k = 0; k < 300; ++k) ASSERT_EQ(m.Update(motion.At(k)), 0u);
  // 30 periods without a fresh reading (a late wake-up), the motion going on meanwhile.
  for (int k = 300; k < 330; ++k) {
    PlausibilityInput in = motion.At(k);
    in.fresh = false;
    ASSERT_EQ(m.Update(in), 0u);
  }
  for (int k = 330; k < 600; ++k) ASSERT_EQ(m.Update(motion.At(k)), 0u) << k;
  // Noise latched, then cleared: the window starts again from zero.
  std::mt19937 gen(1);
  std::normal_distribution<double> noise(0.0, 0.003);
  std::uint32_t faults = 0;
  for (int k = 600; k < 700 && faults == 0; ++k) {
    PlausibilityInput in = motion.At(k);
    in.q_rad[0] += noise(gen);
    faults = m.Update(in);
  }
  ASSERT_EQ(faults, static_cast<std::uint32_t>(kFaultEncoderNoise));
  m.Restart();
  EXPECT_EQ(m.noise_rms_rad(0), 0.0);
  EXPECT_EQ(m.suspect_shaft(), -1);
}

TEST(PlausibilityMonitorTest, AfterAStallTheSensorsAreNotJudgedForTheHoldOffALateWakeUpIsNoStall) {
  const PlausibilityLimits limits = Limits();
  const Motion motion(limits);
  std::mt19937 gen(4);
  std::normal_distribution<double> noise(0.0, 0.003);
  auto noisy = [&](int, PlausibilityInput& in) { in.q_rad[0] += noise(gen); };
  std::uint32_t seen = 0;
  const int holdoff = static_cast<int>(PlausibilityMonitor::kStallHoldoff_s / kDt_s);
  {
    // A 200 ms stall (one cycle that long), then readings that look noisy (a motor left unheld):
    // nothing judged for the hold-off, then judged again. The readings' time as on CAN (not the
    // loop's: no reading age, which a stall's readings would not show anyway).
    PlausibilityMonitor m(limits);
    m.SetReadingClockComparable(false);
    ASSERT_EQ(CyclesToFault(m, motion, 0, 300, [](int, PlausibilityInput&) {}, &seen), -1);
    PlausibilityInput stall = motion.At(300);
    stall.period_s = 0.2;
    ASSERT_EQ(m.Update(stall), 0u);
    EXPECT_EQ(CyclesToFault(m, motion, 301, holdoff - 2, noisy, &seen), -1);
    const int cycles = CyclesToFault(m, motion, 301 + holdoff, 100, noisy, &seen);
    EXPECT_EQ(seen, static_cast<std::uint32_t>(kFaultEncoderNoise));
    EXPECT_GE(cycles, 0);
    EXPECT_LE(cycles, 20);
  }
  // A wake-up 5 periods late is no stall: the noise is judged at once.
  PlausibilityMonitor m(limits);
  m.SetReadingClockComparable(false);
  ASSERT_EQ(CyclesToFault(m, motion, 0, 300, [](int, PlausibilityInput&) {}, &seen), -1);
  PlausibilityInput late = motion.At(300);
  late.period_s = 5 * kDt_s;
  ASSERT_EQ(m.Update(late), 0u);
  const int cycles = CyclesToFault(m, motion, 301, 100, noisy, &seen);
  EXPECT_EQ(seen, static_cast<std::uint32_t>(kFaultEncoderNoise));
  EXPECT_GE(cycles, 0);
  EXPECT_LE(cycles, 20);
}

// On CAN the readings carry no time of their own: a loop that runs late at its own period (it
// stalled in its read, or keeps missing deadlines) uses every third reading, each two periods
// further on than the period says. The master marks those (skipped); across them nothing is
// differenced. The same readings unmarked look like a noisy encoder.
TEST(PlausibilityMonitorTest, ReadingsMarkedSkippedAreNotDifferencedUnmarkedTheyLookNoisy) {
  const PlausibilityLimits limits = Limits();
  const Motion motion(limits);
  for (const bool marked : {true, false}) {
    PlausibilityMonitor m(limits);
    m.SetReadingClockComparable(false);
    std::uint32_t seen = 0;
    ASSERT_EQ(CyclesToFault(m, motion, 0, 300, [](int, PlausibilityInput&) {}, &seen), -1);
    std::uint32_t faults = 0;
    for (int k = 300; k < 600 && faults == 0; k += 3) {
      PlausibilityInput in = motion.At(k);
      in.skipped = marked;
      faults = m.Update(in);
    }
    if (marked) {
      EXPECT_EQ(faults, 0u);
      EXPECT_EQ(CyclesToFault(m, motion, 601, 300, [](int, PlausibilityInput&) {}, &seen), -1) << seen;
    } else {
      EXPECT_EQ(faults, static_cast<std::uint32_t>(kFaultEncoderNoise));
    }
  }
}

}  // namespace
}  // namespace vsa
