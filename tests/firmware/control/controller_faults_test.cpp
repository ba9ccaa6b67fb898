// SPDX-License-Identifier: Apache-2.0
// Latched faults: what raises each, that the drives go off, and that only clear_faults clears them.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "control_test_util.h"
#include "vsa/control/screw_jam_monitor.h"

namespace vsa {
namespace {

class ControllerFaultsTest : public ::testing::Test, protected testing::ControllerFixture {
 protected:
  void SetUp() override {
    Cycle(1);
    ASSERT_EQ(Send(Position(0.0, 200.0)), CommandReason::kAccepted);
    ASSERT_TRUE(Cycle(1).enable);
  }
  CommandReason Clear() {
    ActuatorCommand c = OfMode(Mode::kIdle);
    c.clear_faults = true;
    return Send(c);
  }
  static void ExpectOff(const MotorCommand& out) {
    EXPECT_FALSE(out.enable);
    EXPECT_EQ(out.motor1_torque_Nm, 0.0);
    EXPECT_EQ(out.motor2_torque_Nm, 0.0);
  }
};

TEST_F(ControllerFaultsTest, FrozenFeedbackFaultsWithinThreeCyclesWithZeroTorque) {
  int cycles = 0;
  MotorCommand out;
  while (cycles < 10 && (dut_.status().faults & kFaultFeedbackTimeout) == 0) {
    out = dut_.Update(source_.Frozen(), kDt_s);
    ++cycles;
  }
  EXPECT_LE(cycles, 3);
  ExpectOff(out);
  EXPECT_EQ(dut_.status().mode, Mode::kIdle);
  EXPECT_EQ(dut_.status().stale_feedback_cycles, static_cast<std::uint32_t>(cycles));
}

TEST_F(ControllerFaultsTest, StaleFlaggedFeedbackFaultsToo) {
  source_.feedback().health = kHealthFeedbackStale;
  MotorCommand out = Cycle(3);
  EXPECT_NE(dut_.status().faults & kFaultFeedbackTimeout, 0u);
  ExpectOff(out);
}

TEST_F(ControllerFaultsTest, FaultsStayLatchedUntilCleared) {
  dut_.Update(source_.Frozen(), kDt_s);
  dut_.Update(source_.Frozen(), kDt_s);
  dut_.Update(source_.Frozen(), kDt_s);
  ASSERT_NE(dut_.status().faults, 0u);
  ExpectOff(Cycle(100));  // feedback is back: still latched
  EXPECT_EQ(dut_.status().faults, static_cast<std::uint32_t>(kFaultFeedbackTimeout));
  EXPECT_EQ(Clear(), CommandReason::kAccepted);
  EXPECT_EQ(dut_.status().faults, 0u);
  ExpectOff(Cycle(1));  // cleared into idle
  ASSERT_EQ(Send(Position(0.0, 200.0)), CommandReason::kAccepted);
  EXPECT_TRUE(Cycle(1).enable);
}

TEST_F(ControllerFaultsTest, ClearingWhileTheConditionPersistsRelatches) {
  source_.feedback().drive_error[2] = 0x8;
  Cycle(1);
  ASSERT_EQ(Clear(), CommandReason::kAccepted);
  ExpectOff(Cycle(1));
  EXPECT_EQ(dut_.status().faults, static_cast<std::uint32_t>(kFaultDrive));
}

TEST_F(ControllerFaultsTest, NonFiniteFeedbackFaultsAndNeverReachesTheOutputs) {
  source_.feedback().motor1.position_rad = std::numeric_limits<double>::quiet_NaN();
  const MotorCommand out = Cycle(1);
  ExpectOff(out);
  EXPECT_NE(dut_.status().faults & kFaultBadFeedback, 0u);
  EXPECT_TRUE(std::isfinite(dut_.status().delta_rad));
  EXPECT_TRUE(std::isfinite(dut_.status().k_Nm_per_rad));
  EXPECT_TRUE(std::isfinite(dut_.status().motor1_energy_J));
}

TEST_F(ControllerFaultsTest, DriveErrorsAreLatchedWithTheirBits) {
  source_.feedback().drive_error[1] = 0x21;
  ExpectOff(Cycle(1));
  EXPECT_EQ(dut_.status().faults, static_cast<std::uint32_t>(kFaultDrive));
  source_.feedback().drive_error[1] = 0;
  Cycle(5);
  EXPECT_EQ(dut_.status().drive_error[1], 0x21u);  // kept until cleared
  Clear();
  EXPECT_EQ(dut_.status().drive_error[1], 0u);
}

TEST_F(ControllerFaultsTest, BusErrorsFault) {
  source_.feedback().health = kHealthBusError;
  ExpectOff(Cycle(1));
  EXPECT_EQ(dut_.status().faults, static_cast<std::uint32_t>(kFaultBus));
}

TEST_F(ControllerFaultsTest, DeflectionPastTheStressLimitFaults) {
  const double delta_max = model_.DeltaMax(0.035);
  source_.At(0.0, 1.05 * delta_max, 0.035);  // inside the margin: a warning, not a fault
  Cycle(1);
  EXPECT_EQ(dut_.status().faults, 0u);
  source_.At(0.0, -(1.0 + config_.control.deflection_fault_margin) * delta_max * 1.01, 0.035);
  ExpectOff(Cycle(1));
  EXPECT_EQ(dut_.status().faults, static_cast<std::uint32_t>(kFaultDeflectionLimit));
}

TEST_F(ControllerFaultsTest, RollerOutsideItsTravelFaults) {
  source_.At(0.0, 0.0, config_.spring.x_r_max_m + 2.0 * config_.control.roller_fault_margin_m);
  ExpectOff(Cycle(1));
  EXPECT_NE(dut_.status().faults & kFaultRollerTravel, 0u);
}

TEST_F(ControllerFaultsTest, LinkOutsideItsRangeFaults) {
  source_.At(config_.link.position_min_rad - 2.0 * config_.control.link_fault_margin_rad, 0.0, 0.035);
  ExpectOff(Cycle(1));
  EXPECT_NE(dut_.status().faults & kFaultLinkRange, 0u);
}

TEST_F(ControllerFaultsTest, OverspeedFaults) {
  source_.feedback().motor2.velocity_rad_per_s = -1.5 * config_.motor2.speed_limit_rad_per_s;
  ExpectOff(Cycle(1));
  EXPECT_EQ(dut_.status().faults, static_cast<std::uint32_t>(kFaultOverspeed));
}

TEST_F(ControllerFaultsTest, ABadPeriodIsCountedAndReplaced) {
  const MotorCommand out = dut_.Update(source_.Next(), std::numeric_limits<double>::quiet_NaN());
  EXPECT_TRUE(out.enable);
  EXPECT_TRUE(std::isfinite(out.motor1_torque_Nm));
  EXPECT_EQ(dut_.status().bad_periods, 1u);
  EXPECT_DOUBLE_EQ(dut_.status().period_s, 1.0 / config_.control.rate_hz);
  dut_.Update(source_.Next(), -1.0);
  EXPECT_EQ(dut_.status().bad_periods, 2u);
}

TEST(ControllerConfigTest, ARefusedConfigFaultsForGood) {
  ActuatorConfig bad;
  bad.control.watchdog_mode = 3;
  EXPECT_STREQ(CheckControlConfig(bad).field, "control.watchdog_mode");
  testing::ControllerFixture f(bad);
  EXPECT_FALSE(f.dut_.config_ok());
  f.Cycle(1);
  EXPECT_EQ(f.dut_.status().faults, static_cast<std::uint32_t>(kFaultConfig));
  ActuatorCommand c = testing::ControllerFixture::OfMode(Mode::kIdle);
  c.clear_faults = true;
  EXPECT_EQ(f.Send(c), CommandReason::kFaulted);
  EXPECT_FALSE(f.Cycle(1).enable);
}

TEST(ControllerConfigTest, TheDefaultConfigIsAccepted) {
  EXPECT_TRUE(CheckControlConfig(ActuatorConfig{}).ok());
  ActuatorConfig c;
  c.control.sweep_period_min_s = c.control.sweep_period_max_s;
  EXPECT_STREQ(CheckControlConfig(c).field, "control.sweep_period_min_s");
  c = ActuatorConfig{};
  c.control.feedback_timeout_s = 0.5 / c.control.rate_hz;
  EXPECT_STREQ(CheckControlConfig(c).field, "control.feedback_timeout_s");
  c = ActuatorConfig{};
  c.control.motor1_feedback_latency_s = 4.5 / c.control.rate_hz;  // more torques in flight than designed for
  EXPECT_STREQ(CheckControlConfig(c).field, "control.motor1_feedback_latency_s");
  c.control.motor1_feedback_latency_s = 4.0 / c.control.rate_hz;
  EXPECT_TRUE(CheckControlConfig(c).ok());
}

TEST(FaultBitTest, BitsHaveNames) {
  for (std::uint32_t bit = 1; bit <= kFaultStiffnessMismatch; bit <<= 1) EXPECT_STRNE(FaultBitName(bit), "unknown") << bit;
  EXPECT_STREQ(FaultBitName(kFaultStiffnessMismatch << 1), "unknown");
}

TEST(ControllerJamTest, ARollerThatDoesNotFollowItsServoFaultsScrewJamAndDisables) {
  // The feedback never moves: the rollers stay at 35 mm while the stiffness asks them elsewhere.
  const ActuatorConfig config;  // the jam judged (the fixture's config turns it off)
  const SmallSpringModel model(SpringParamsFromConfig(config));
  Controller dut(config, model);
  testing::FeedbackSource source(config);
  dut.Update(source.Next(), testing::ControllerFixture::kDt_s);
  ActuatorCommand stiff = testing::ControllerFixture::Position(0.0, 1000.0);
  stiff.sequence = 1;
  ASSERT_EQ(dut.Submit(stiff, 1000), CommandReason::kAccepted);
  int cycles = 0;
  while (cycles < 1000 && (dut.status().faults & kFaultScrewJam) == 0) {
    dut.Update(source.Next(), testing::ControllerFixture::kDt_s);
    ++cycles;
  }
  EXPECT_EQ(dut.status().faults, kFaultScrewJam);
  EXPECT_EQ(dut.status().mode, Mode::kIdle);
  // The servo's profile needs a few cycles to run 1 mm ahead; then jam_time_s of standing still.
  EXPECT_LE(cycles, 60 + static_cast<int>(config.control.jam_time_s / testing::ControllerFixture::kDt_s));
  const MotorCommand out = dut.Update(source.Next(), testing::ControllerFixture::kDt_s);
  EXPECT_FALSE(out.enable);
  EXPECT_EQ(out.motor2_torque_Nm, 0.0);
  EXPECT_STREQ(FaultBitName(kFaultScrewJam), "screw_jam");
}

TEST(ScrewJamMonitorTest, BehindAndStillIsAJamBehindAndMovingIsNot) {
  ScrewJamMonitor dut(0.001, 0.05, 10.0);
  double q = 0.0;
  for (int i = 0; i < 200; ++i) {  // 2 mm behind, moving at 20 rad/s: catching up
    q += 0.02;
    EXPECT_FALSE(dut.Update(0.002, q, 0.001)) << i;
  }
  for (int i = 0; i < 200; ++i) EXPECT_FALSE(dut.Update(0.0005, q, 0.001));  // within the band, still
  int cycles = 0;
  while (!dut.Update(-0.002, q, 0.001) && cycles < 1000) ++cycles;  // behind the other way, still
  EXPECT_EQ(cycles, 50);
  dut.Reset();
  EXPECT_FALSE(dut.Update(-0.002, q, 0.001));
}

}  // namespace
}  // namespace vsa
