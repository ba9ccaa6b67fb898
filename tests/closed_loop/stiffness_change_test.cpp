// SPDX-License-Identifier: Apache-2.0
// A full-range stiffness change (softest <-> stiffest) takes at most 0.25 s when the stiffness slew
// limit allows it; with a tighter slew limit the limit sets the pace.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "closed_loop_checks.h"
#include "closed_loop_rig.h"

namespace vsa {
namespace {

class StiffnessChangeTest : public ::testing::Test {
 protected:
  // Seconds from the command until the plant's true stiffness is within 2 % of the target.
  static double ChangeTime(testing::ClosedLoopRig& rig, double from_k, double to_k) {
    return testing::StiffnessChangeTime(rig, from_k, to_k);
  }
};

TEST_F(StiffnessChangeTest, SoftestToStiffestWithinAQuarterSecond) {
  testing::ClosedLoopRig rig;
  const double t = ChangeTime(rig, 1.0, 1e4);  // both ends clamped to the achievable range
  std::printf("softest -> stiffest: %.3f s\n", t);
  RecordProperty("change_ms", static_cast<int>(t * 1000.0));
  EXPECT_GT(t, 0.0);
  EXPECT_LE(t, 0.25);
  EXPECT_EQ(rig.status().faults, 0u);
  // Motor 2 stayed within its limits on the way.
  EXPECT_LE(std::fabs(rig.status().motor2_torque_Nm), rig.actuator_.motor2.torque_limit_Nm);
}

TEST_F(StiffnessChangeTest, StiffestToSoftestWithinAQuarterSecond) {
  testing::ClosedLoopRig rig;
  const double t = ChangeTime(rig, 1e4, 1.0);
  std::printf("stiffest -> softest: %.3f s\n", t);
  EXPECT_GT(t, 0.0);
  EXPECT_LE(t, 0.25);
  EXPECT_EQ(rig.status().faults, 0u);
}

TEST_F(StiffnessChangeTest, ATighterSlewLimitSetsThePace) {
  ActuatorConfig slow = testing::DefaultActuator();
  slow.control.stiffness_slew_Nm_per_rad_per_s = 2000.0;
  testing::ClosedLoopRig rig(slow);
  const double t = ChangeTime(rig, 1.0, 1e4);
  const double range = rig.status().k_hi_Nm_per_rad - rig.status().k_lo_Nm_per_rad;
  EXPECT_NEAR(t, 0.98 * range / 2000.0, 0.05);
}

TEST_F(StiffnessChangeTest, TheEquilibriumStaysPutWhileTheStiffnessChanges) {
  testing::ClosedLoopRig rig;
  rig.EnableAt(30.0, 0.2);
  rig.Position(0.2, 1000.0);
  double worst = 0.0;
  for (int i = 0; i < testing::ClosedLoopRig::Cycles(0.5); ++i) {
    rig.Tick();
    worst = std::fmax(worst, std::fabs(rig.truth().q_l_rad - 0.2));
  }
  EXPECT_LT(worst, 0.005);
}

}  // namespace
}  // namespace vsa
