// SPDX-License-Identifier: Apache-2.0
#include "vsa/control/energy_meter.h"

#include <gtest/gtest.h>

namespace vsa {
namespace {

// Motor 1 of the default actuator: K_t = 2 N m/A, R = 0.5 Ohm.
class EnergyMeterTest : public ::testing::Test {
 protected:
  EnergyMeter dut_{2.0, 0.5};
};

TEST_F(EnergyMeterTest, ConstantTorqueAndSpeedIntegrateToRoundOff) {
  // 4 N m at 3 rad/s for 1 s: 12 W of work; 2 A through 0.5 Ohm: 2 W of copper loss.
  for (int i = 0; i < 1000; ++i) dut_.Add(4.0, 3.0, 0.001);
  EXPECT_DOUBLE_EQ(dut_.energy().power_W, 12.0);
  EXPECT_DOUBLE_EQ(dut_.energy().electrical_W, 14.0);
  EXPECT_NEAR(dut_.energy().work_J, 12.0, 1e-9);
  EXPECT_NEAR(dut_.energy().energy_J, 14.0, 1e-9);
  EXPECT_NEAR(dut_.energy().drawn_J, 14.0, 1e-9);
}

TEST_F(EnergyMeterTest, HoldingTorqueAtRestCostsCopperLossButNoWork) {
  for (int i = 0; i < 500; ++i) dut_.Add(-4.0, 0.0, 0.002);
  EXPECT_DOUBLE_EQ(dut_.energy().work_J, 0.0);
  EXPECT_NEAR(dut_.energy().energy_J, 2.0, 1e-9);
}

TEST_F(EnergyMeterTest, RegenerationIsNegativeButNotDrawn) {
  // Braking: torque against the motion. -4 N m at 3 rad/s: -12 W mechanical, -10 W electrical.
  dut_.Add(-4.0, 3.0, 1.0);
  EXPECT_DOUBLE_EQ(dut_.energy().energy_J, -10.0);
  EXPECT_DOUBLE_EQ(dut_.energy().drawn_J, 0.0);
  dut_.Add(4.0, 3.0, 1.0);
  EXPECT_DOUBLE_EQ(dut_.energy().energy_J, 4.0);
  EXPECT_DOUBLE_EQ(dut_.energy().drawn_J, 14.0);
}

TEST_F(EnergyMeterTest, NothingOnNothing) {
  dut_.Add(0.0, 100.0, 1.0);
  EXPECT_EQ(dut_.energy().energy_J, 0.0);
  EXPECT_EQ(dut_.energy().work_J, 0.0);
}

}  // namespace
}  // namespace vsa
