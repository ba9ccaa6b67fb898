// SPDX-License-Identifier: Apache-2.0
// The plant stopping (feedback frozen) faults within 3 cycles with zero torque; command silence
// makes the controller hold where it is.
#include <gtest/gtest.h>

#include <cmath>

#include "closed_loop_rig.h"

namespace vsa {
namespace {

TEST(SafetyTest, ThePlantStoppingFaultsWithinThreeCyclesWithZeroTorque) {
  testing::ClosedLoopRig rig;
  rig.EnableAt(200.0);
  rig.Position(0.4, 200.0);
  rig.Run(0.1);  // moving
  ASSERT_TRUE(rig.last_.enable);
  ASSERT_NE(rig.last_.motor1_torque_Nm, 0.0);
  // The plant stops stepping after its last feedback; the controller takes that one, then the
  // feedback no longer advances (its noise still changes the values).
  MotorCommand out = rig.dut_.Update(rig.feedback_, testing::ClosedLoopRig::kDt_s);
  ASSERT_TRUE(out.enable);
  int cycles = 0;
  while (cycles < 10 && (rig.status().faults & kFaultFeedbackTimeout) == 0) {
    out = rig.dut_.Update(sim::ToFeedback(rig.plant_.Sense()), testing::ClosedLoopRig::kDt_s);
    ++cycles;
  }
  EXPECT_LE(cycles, 3);
  EXPECT_FALSE(out.enable);
  EXPECT_EQ(out.motor1_torque_Nm, 0.0);
  EXPECT_EQ(out.motor2_torque_Nm, 0.0);
  EXPECT_EQ(rig.status().mode, Mode::kIdle);
}

TEST(SafetyTest, CommandSilenceHolds) {
  testing::ClosedLoopRig rig;
  rig.keep_alive_ = false;
  rig.EnableAt(200.0);
  rig.Position(0.4, 200.0);
  rig.Run(0.45);
  EXPECT_EQ(rig.status().mode, Mode::kPosition);
  rig.Run(0.5);
  EXPECT_EQ(rig.status().mode, Mode::kHold);
  EXPECT_TRUE(rig.status().watchdog_tripped);
  const double held = rig.truth().q_l_rad;
  rig.Run(1.0);
  EXPECT_TRUE(rig.last_.enable);
  EXPECT_NEAR(rig.truth().q_l_rad, held, 0.002);
  EXPECT_NEAR(held, 0.4, 0.01);
  EXPECT_NEAR(rig.status().k_Nm_per_rad, 200.0, 6.0);
  EXPECT_EQ(rig.status().faults, 0u);
}

}  // namespace
}  // namespace vsa
