// SPDX-License-Identifier: Apache-2.0
// The online stiffness (PlausibilityMonitor's stiffness ratio) and the stiffness_mismatch fault:
// the ratio converges to the spring's true one, holds where |T| is small, trips after its time
// outside the margin, never within it, and never unarmed (a nominal table not trusted).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "vsa/control/controller.h"
#include "vsa/control/plausibility_monitor.h"
#include "vsa/control/status.h"
#include "vsa/spring/small_spring_model.h"

namespace vsa {
namespace {

constexpr double kDt_s = 0.001;

PlausibilityLimits Limits() {
  PlausibilityLimits l;  // the shipped config's values (control_config.h)
  l.motor1_inertia_kgm2 = 0.01;
  l.motor1_damping_Nms_per_rad = 0.05;
  l.residual_time_s = 3600.0;  // the torque residual not judged here (a ratio of 0.5 would trip it)
  l.stiffness_min_torque_Nm = 2.0;
  l.stiffness_tau_s = 0.05;
  l.stiffness_margin = 0.06;
  l.stiffness_time_s = 0.05;
  return l;
}

/// Motor 1 swings (3 Hz, 0.3 rad) with the link `offset_rad` ahead of it plus a slower wobble:
/// the table's T = 40 delta; the spring really gives ratio * T, and motor 1's drive reports the
/// torque its equation then needs, J a + b v - ratio T.
struct Motion {
  PlausibilityLimits limits;
  double offset_rad = 0.1;  // T about 4 N m, never below 3.2
  double ratio = 1.0;
  bool armed = true;

  PlausibilityInput At(int k) const {
    const double t = k * kDt_s;
    const double w1 = 2.0 * M_PI * 3.0, w2 = 2.0 * M_PI * 0.7;
    PlausibilityInput in;
    in.period_s = kDt_s;
    in.fresh = true;
    in.utime = static_cast<std::uint64_t>(std::llround(t * 1e6)) + 1'000'000;
    in.q_rad[0] = 0.3 * std::sin(w1 * t);
    in.dq_rad_per_s[0] = 0.3 * w1 * std::cos(w1 * t);
    const double a1 = -0.3 * w1 * w1 * std::sin(w1 * t);
    const double delta = offset_rad * (1.0 + 0.2 * std::sin(w2 * t));
    const double ddelta = offset_rad * 0.2 * w2 * std::cos(w2 * t);
    in.q_rad[2] = in.q_rad[0] + delta;
    in.dq_rad_per_s[2] = in.dq_rad_per_s[0] + ddelta;
    in.tau_spring_Nm = 40.0 * delta;
    in.motor1_torque_Nm = limits.motor1_inertia_kgm2 * a1 + limits.motor1_damping_Nms_per_rad * in.dq_rad_per_s[0] -
                          ratio * in.tau_spring_Nm;
    in.judge_torque = true;
    in.stiffness_armed = armed;
    return in;
  }
};

/// Runs cycles [from, to) of `motion`; the first cycle a fault came (-1: none), its bits in *seen.
int RunCycles(PlausibilityMonitor& m, const Motion& motion, int from, int to, std::uint32_t* seen = nullptr) {
  for (int k = from; k < to; ++k) {
    const std::uint32_t f = m.Update(motion.At(k));
    if (f != 0) {
      if (seen != nullptr) *seen = f;
      return k;
    }
  }
  return -1;
}

TEST(StiffnessEstimateTest, ConvergesToTheSpringsTrueRatio) {
  for (const double truth : {1.0, 0.875, 1.12, 0.5}) {
    PlausibilityMonitor m(Limits());
    Motion motion{Limits()};
    motion.ratio = truth;
    motion.armed = false;  // only the estimate here
    EXPECT_EQ(m.stiffness_ratio(), 1.0);
    ASSERT_EQ(RunCycles(m, motion, 0, 1000), -1) << truth;
    EXPECT_TRUE(m.stiffness_judged());
    // Motor 1 swings at 3 Hz with 27 rad/s^2 of J a: the low-passed torques' ratio still follows.
    EXPECT_NEAR(m.stiffness_ratio(), truth, 2e-3 * truth) << truth;
    // The residual is the same difference, (ratio - 1) T with T up to 4.8 N m.
    EXPECT_LE(std::fabs(m.residual_Nm()), 1.1 * std::fabs(1.0 - truth) * 4.8 + 1e-3) << truth;
  }
}

TEST(StiffnessEstimateTest, HoldsWhereTheTableTorqueIsSmall) {
  PlausibilityMonitor m(Limits());
  Motion motion{Limits()};
  motion.ratio = 0.9;
  motion.armed = true;
  std::uint32_t seen = 0;
  const int first = RunCycles(m, motion, 0, 1000, &seen);
  EXPECT_EQ(seen, std::uint32_t{kFaultStiffnessMismatch});  // 0.9 is outside the 6 % margin
  ASSERT_GE(first, 0);
  m.Restart();
  motion.armed = false;
  ASSERT_EQ(RunCycles(m, motion, 1000, 2000), -1);
  EXPECT_NEAR(m.stiffness_ratio(), 0.9, 2e-3);
  // |T| below stiffness_min_torque_Nm (0.8 N m at most; the low-passed T under it within a few
  // cycles): whatever motor 1's torque says from then on, the ratio is not judged and holds.
  motion.offset_rad = 0.02;
  ASSERT_EQ(RunCycles(m, motion, 2000, 2100), -1);
  const double held = m.stiffness_ratio();
  EXPECT_NEAR(held, 0.9, 2e-3);
  motion.ratio = 3.0;
  motion.armed = true;
  for (int k = 2100; k < 4000; ++k) {
    ASSERT_EQ(m.Update(motion.At(k)), 0u) << k;
    ASSERT_FALSE(m.stiffness_judged()) << k;
    ASSERT_EQ(m.stiffness_ratio(), held) << k;
  }
  // Not judged either where motor 1's equation is not meant (judge_torque false).
  PlausibilityInput in = motion.At(4000);
  in.judge_torque = false;
  EXPECT_EQ(m.Update(in), 0u);
  EXPECT_FALSE(m.stiffness_judged());
}

TEST(StiffnessEstimateTest, ABrokenLeafTripsStiffnessMismatchAfterItsTime) {
  const PlausibilityLimits limits = Limits();
  PlausibilityMonitor m(limits);
  Motion motion{limits};
  ASSERT_EQ(RunCycles(m, motion, 0, 2000), -1);
  EXPECT_NEAR(m.stiffness_ratio(), 1.0, 1e-3);
  // One leaf of eight breaks at cycle 2000: the spring gives 7/8 of the table's T.
  motion.ratio = 7.0 / 8.0;
  std::uint32_t seen = 0;
  const int at = RunCycles(m, motion, 2000, 3000, &seen);
  ASSERT_GE(at, 0);
  EXPECT_EQ(seen, std::uint32_t{kFaultStiffnessMismatch});
  const int cycles = at - 2000;
  // The ratio leaves the margin after tau ln(1 / (1 - 0.06 / 0.125)) = 33 ms (plus the torques'
  // 50 Hz low-pass), then stiffness_time_s 50 ms: ~86 cycles.
  EXPECT_GE(cycles, 80);
  EXPECT_LE(cycles, 95);
  EXPECT_LT(std::fabs(m.stiffness_ratio() - 1.0), 0.125);
  // Restart (clear_faults) forgets the ratio and its window: the same spring trips again.
  m.Restart();
  EXPECT_EQ(m.stiffness_ratio(), 1.0);
  EXPECT_GE(RunCycles(m, motion, 3000, 4000), 0);
}

TEST(StiffnessEstimateTest, ASpringWithinTheMarginNeverTrips) {
  for (const double truth : {1.05, 0.95}) {
    PlausibilityMonitor m(Limits());
    Motion motion{Limits()};
    motion.ratio = truth;
    ASSERT_EQ(RunCycles(m, motion, 0, 20000), -1) << truth;
    EXPECT_NEAR(m.stiffness_ratio(), truth, 2e-3);
  }
}

TEST(StiffnessEstimateTest, UnarmedItEstimatesButNeverTrips) {
  PlausibilityMonitor m(Limits());
  Motion motion{Limits()};
  motion.ratio = 0.5;
  motion.armed = false;
  ASSERT_EQ(RunCycles(m, motion, 0, 5000), -1);
  EXPECT_NEAR(m.stiffness_ratio(), 0.5, 2e-3);
  // Armed from here on (the table now identified): trips after its time.
  motion.armed = true;
  const int at = RunCycles(m, motion, 5000, 6000);
  EXPECT_EQ(at - 5000, 49);  // the ratio already outside: stiffness_time_s, 50 cycles
}

TEST(StiffnessEstimateTest, TheControllerArmsItOnAnIdentifiedTableOrATrustedNominalOne) {
  ActuatorConfig config = ActuatorConfig{};
  const SmallSpringModel model(SpringParamsFromConfig(config));
  config.control.stiffness_check_nominal_table = 0;
  {
    Controller c(config, model);
    ASSERT_TRUE(c.config_ok());
    EXPECT_FALSE(c.status().stiffness_check_armed);  // nominal (the default), not trusted
    c.SetSpringTableIdentified(true);
    EXPECT_TRUE(c.status().stiffness_check_armed);
    c.SetSpringTableIdentified(false);
    EXPECT_FALSE(c.status().stiffness_check_armed);
  }
  config.control.stiffness_check_nominal_table = 1;
  {
    Controller c(config, model);
    EXPECT_TRUE(c.status().stiffness_check_armed);
    c.SetSpringTableIdentified(false);
    EXPECT_TRUE(c.status().stiffness_check_armed);
    EXPECT_EQ(c.status().stiffness_ratio, 1.0);
    EXPECT_FALSE(c.status().stiffness_judged);
  }
  config.control.stiffness_check_nominal_table = 2;
  const Controller refused(config, model);
  EXPECT_FALSE(refused.config_ok());
  EXPECT_STREQ(CheckControlConfig(config).field, "control.stiffness_check_nominal_table");
}

TEST(StiffnessEstimateTest, TheFaultHasItsName) {
  EXPECT_STREQ(FaultBitName(kFaultStiffnessMismatch), "stiffness_mismatch");
  EXPECT_EQ(kFaultStiffnessMismatch, 1u << 15);
}

}  // namespace
}  // namespace vsa
