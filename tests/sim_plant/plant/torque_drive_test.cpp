// SPDX-License-Identifier: Apache-2.0
#include "vsa/sim/torque_drive.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace vsa::sim {
namespace {

constexpr double kLimit_Nm = 30.0;
constexpr double kLag_s = 0.2e-3;
constexpr double kSubstep_s = 1e-4;

class TorqueDriveTest : public ::testing::Test {
 protected:
  void SetUp() override { dut_.SetSubstep(kSubstep_s); }
  TorqueDrive dut_{kLimit_Nm, kLag_s};
};

TEST_F(TorqueDriveTest, SaturatesAtTheTorqueLimit) {
  dut_.Command(100.0, true);
  EXPECT_DOUBLE_EQ(dut_.target_Nm(), kLimit_Nm);
  dut_.Command(-100.0, true);
  EXPECT_DOUBLE_EQ(dut_.target_Nm(), -kLimit_Nm);
  dut_.Command(12.5, true);
  EXPECT_DOUBLE_EQ(dut_.target_Nm(), 12.5);
}

TEST_F(TorqueDriveTest, FollowsTheCommandWithAFirstOrderLag) {
  dut_.Command(10.0, true);
  DriveStages s = dut_.Advance();
  EXPECT_DOUBLE_EQ(s.start_Nm, 0.0);
  EXPECT_NEAR(s.mid_Nm, 10.0 * (1 - std::exp(-0.5 * kSubstep_s / kLag_s)), 1e-12);
  EXPECT_NEAR(s.end_Nm, 10.0 * (1 - std::exp(-kSubstep_s / kLag_s)), 1e-12);
  s = dut_.Advance();  // one time constant: 63 %
  EXPECT_NEAR(dut_.applied_Nm(), 10.0 * (1 - std::exp(-1.0)), 1e-12);
  for (int i = 0; i < 48; ++i) dut_.Advance();  // 5 ms = 25 time constants
  EXPECT_NEAR(dut_.applied_Nm(), 10.0, 1e-9);
}

TEST_F(TorqueDriveTest, DisabledOrNonFiniteMeansZeroTorqueAtOnce) {
  dut_.Command(10.0, true);
  for (int i = 0; i < 20; ++i) dut_.Advance();
  dut_.Command(10.0, false);
  EXPECT_EQ(dut_.applied_Nm(), 0.0);
  EXPECT_EQ(dut_.Advance().start_Nm, 0.0);
  dut_.Command(10.0, true);
  for (int i = 0; i < 20; ++i) dut_.Advance();
  dut_.Command(std::numeric_limits<double>::quiet_NaN(), true);
  const DriveStages s = dut_.Advance();
  EXPECT_EQ(s.start_Nm, 0.0);
  EXPECT_EQ(s.end_Nm, 0.0);
}

TEST_F(TorqueDriveTest, WithoutLagAppliesTheCommandAtOnce) {
  TorqueDrive instant(kLimit_Nm, 0.0);
  instant.SetSubstep(kSubstep_s);
  instant.Command(-7.0, true);
  const DriveStages s = instant.Advance();
  EXPECT_EQ(s.start_Nm, -7.0);
  EXPECT_EQ(s.mid_Nm, -7.0);
  EXPECT_EQ(s.end_Nm, -7.0);
}

// ------------------------------------------------------------------ the drive model's limits

DriveModelConfig Limited() {
  DriveModelConfig c;
  c.torque_limit_Nm = 1.0;
  c.vel_limit_rad_per_s = 100.0;
  c.vel_gain_Nm_per_rad_per_s = 0.01;  // full torque up to 100 - 1 / 0.01 = 0 rad/s: a hand-checkable roll-off
  c.vel_limit_tolerance = 1.2;
  return c;
}

TEST(TorqueDriveLimitsTest, TorqueModeRollsOffProportionallyNearTheVelocityLimit) {
  // Rows: shaft speed -> torque the drive allows for a command of +1 N·m (and of -1 N·m):
  // clamp(command, (-100 - v) 0.01, (100 - v) 0.01), then clamp to +-1.
  struct Row { double v, plus, minus; };
  const Row rows[] = {
      {0.0, 1.0, -1.0}, {50.0, 0.5, -1.0}, {95.0, 0.05, -1.0}, {100.0, 0.0, -1.0},
      {110.0, -0.1, -1.0}, {-60.0, 1.0, -0.4}, {-120.0, 1.0, 0.2}, {300.0, -1.0, -1.0},
  };
  for (const Row& row : rows) {
    DriveModelConfig c = Limited();
    c.vel_limit_tolerance = 0.0;  // no overspeed error here: the roll-off alone
    TorqueDrive dut(c);
    dut.SetSubstep(1e-4);
    dut.Command(1.0, true);
    dut.Advance(0.0, row.v);
    EXPECT_NEAR(dut.target_Nm(), row.plus, 1e-12) << "v = " << row.v;
    dut.Command(-1.0, true);
    dut.Advance(0.0, row.v);
    EXPECT_NEAR(dut.target_Nm(), row.minus, 1e-12) << "v = " << row.v;
  }
}

TEST(TorqueDriveLimitsTest, AFreeShaftUnderFullTorqueSettlesAtTheVelocityLimitNeverBeyond) {
  // Motor 2 of the default actuator, unloaded: J 5e-6, b 2e-6, 0.1 N·m would reach 600 rad/s in
  // 30 ms and keep going; the drive holds it at vel_limit * kv / (kv + b) = 599.4 rad/s.
  DriveModelConfig c;
  c.torque_limit_Nm = 0.1;
  c.vel_limit_rad_per_s = 600.0;
  c.vel_gain_Nm_per_rad_per_s = 2e-3;
  c.vel_limit_tolerance = 1.2;
  c.controller_rate_hz = 8000.0;
  TorqueDrive dut(c);
  const double h = 1e-4, J = 5e-6, b = 2e-6;
  dut.SetSubstep(h);
  double q = 0.0, v = 0.0, v_max = 0.0;
  for (int i = 0; i < 5000; ++i) {  // 0.5 s
    dut.Command(0.1, true);
    const DriveStages s = dut.Advance(q, v);
    v += h * (s.mid_Nm - b * v) / J;
    q += h * v;
    v_max = std::max(v_max, v);
  }
  EXPECT_EQ(dut.error(), 0u);
  EXPECT_LE(v_max, 600.0);
  EXPECT_NEAR(v, 600.0 * 2e-3 / (2e-3 + 2e-6), 0.5);
}

TEST(TorqueDriveLimitsTest, OverspeedDisarmsWithTheOdriveBitUntilEnabledAgain) {
  TorqueDrive dut(Limited());
  dut.SetSubstep(1e-4);
  dut.Command(-1.0, true);
  dut.Advance(0.0, 119.0);  // inside 1.2 * 100
  EXPECT_EQ(dut.error(), 0u);
  EXPECT_DOUBLE_EQ(dut.target_Nm(), -1.0);
  dut.Advance(0.0, 121.0);  // back-driven past the tolerance
  EXPECT_EQ(dut.error(), kDriveErrorVelocityLimitViolation);
  EXPECT_EQ(dut.error(), 0x8000u);  // ODrive's VELOCITY_LIMIT_VIOLATION
  EXPECT_EQ(dut.applied_Nm(), 0.0);
  dut.Command(-1.0, true);  // still enabled: stays disarmed
  dut.Advance(0.0, 0.0);
  EXPECT_EQ(dut.applied_Nm(), 0.0);
  dut.Command(0.0, false);
  dut.Command(-1.0, true);  // re-armed: cleared
  EXPECT_EQ(dut.error(), 0u);
  dut.Advance(0.0, 0.0);
  EXPECT_DOUBLE_EQ(dut.target_Nm(), -1.0);
}

TEST(TorqueDriveLimitsTest, SetLimitsTakesEffectAndRefusesNonsense) {
  TorqueDrive dut(Limited());
  dut.SetSubstep(1e-4);
  dut.SetLimits(50.0, 0.5);
  EXPECT_EQ(dut.config().vel_limit_rad_per_s, 50.0);
  EXPECT_EQ(dut.config().torque_limit_Nm, 0.5);
  dut.SetLimits(-1.0, std::numeric_limits<double>::quiet_NaN());
  EXPECT_EQ(dut.config().vel_limit_rad_per_s, 50.0);
  EXPECT_EQ(dut.config().torque_limit_Nm, 0.5);
  dut.Command(1.0, true);
  dut.Advance(0.0, 0.0);
  EXPECT_DOUBLE_EQ(dut.target_Nm(), 0.5);  // min(0.5, 50 * 0.01)
  dut.Advance(0.0, 40.0);
  EXPECT_NEAR(dut.target_Nm(), 0.1, 1e-12);  // (50 - 40) * 0.01
}

TEST(TorqueDriveLimitsTest, TheControllerRunsAtItsOwnRate) {
  // 8 kHz controller, 10 kHz substeps: a new input is acted on at once, then 80 more updates in
  // 10 ms. Seen through the position mode's integrator: each update adds ki * (1 / 8000) * v_err.
  DriveModelConfig c = Limited();
  c.vel_limit_tolerance = 0.0;
  c.vel_limit_rad_per_s = 1e6;
  c.vel_gain_Nm_per_rad_per_s = 0.0;
  c.vel_integrator_gain_Nm_per_rad = 8.0;
  c.controller_rate_hz = 8000.0;
  TorqueDrive dut(c);
  dut.SetSubstep(1e-4);
  dut.CommandPosition(0.0, 0.01, 0.0, true);  // v_err = 0.01 rad/s at rest, no position error
  for (int i = 0; i < 100; ++i) dut.Advance(0.0, 0.0);
  // integrator after n updates = n * 8 / 8000 * 0.01 = n * 1e-5; the target shows the one before:
  // 1 + 80 updates, so 80e-5 (the 80th at 10 ms exactly may fall either side of round-off: 79e-5).
  EXPECT_TRUE(std::abs(dut.target_Nm() - 80e-5) < 1e-12 || std::abs(dut.target_Nm() - 79e-5) < 1e-12)
      << dut.target_Nm();
}

TEST(TorqueDriveLimitsTest, PositionModeIsOdrivesCascade) {
  // pos_gain 20 /s, vel_gain 0.01, vel_integrator_gain 0.1, limits 100 rad/s and 1 N·m.
  // Target 1 rad at rest from 0 with vel_ff 2 rad/s and torque_ff 0.03 N·m:
  //   vel_des = 2 + 20 * 1 = 22 rad/s; torque = 0.03 + 0.01 * 22 = 0.25 N·m.
  DriveModelConfig c = Limited();
  c.pos_gain_per_s = 20.0;
  c.vel_integrator_gain_Nm_per_rad = 0.1;
  TorqueDrive dut(c);
  dut.SetSubstep(1e-4);
  dut.CommandPosition(1.0, 2.0, 0.03, true);
  dut.Advance(0.0, 0.0);
  EXPECT_NEAR(dut.target_Nm(), 0.25, 1e-12);
  // The integrator gained 0.1 * 1e-4 * 22 = 2.2e-4 N·m: it shows in the next update.
  dut.Advance(0.0, 0.0);
  EXPECT_NEAR(dut.target_Nm(), 0.25 + 2.2e-4, 1e-12);
  // 10 rad away: vel_des clamps at the velocity limit, 100 rad/s -> 0.03 + 1.0 + integ > 1: clamped.
  dut.CommandPosition(10.0, 0.0, 0.03, true);
  dut.Advance(0.0, 0.0);
  EXPECT_DOUBLE_EQ(dut.target_Nm(), 1.0);
  // Feed-forwards beyond the limits are clamped first: vel_ff 500 -> 100 rad/s.
  dut.CommandPosition(0.0, 500.0, 0.0, true);
  dut.Advance(0.0, 100.0);  // at the limit: no velocity error, torque = the integrator alone
  EXPECT_LT(std::abs(dut.target_Nm()), 1e-3);
}

TEST(DriveWatchdogTest, ExpiresOnlyAfterItsTimeoutWithoutFeeding) {
  DriveWatchdog dut(0.05);
  dut.Feed(1000);
  EXPECT_FALSE(dut.Expired(1000 + 50000));
  EXPECT_TRUE(dut.Expired(1000 + 50001));
  EXPECT_EQ(dut.ExpiryUs(), 1000u + 50001u);
  dut.Feed(60000);
  EXPECT_FALSE(dut.Expired(60000 + 50000));
  DriveWatchdog off(0.0);
  EXPECT_FALSE(off.enabled());
  EXPECT_FALSE(off.Expired(1000000000));
}

}  // namespace
}  // namespace vsa::sim
