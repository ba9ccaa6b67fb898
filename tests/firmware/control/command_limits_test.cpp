// SPDX-License-Identifier: Apache-2.0
// The operator's command limits (ComputeCommandLimits): hand-worked values of the closed-form
// spring, and the controller accepting a command at exactly each limit and clamping or refusing
// it one step (one ulp) past.
#include "vsa/control/command_limits.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "control_test_util.h"

namespace vsa {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

class CommandLimitsTest : public ::testing::Test, protected testing::ControllerFixture {
 protected:
  void SetUp() override {
    Cycle(1);  // at rest: delta = 0, rollers at 35 mm
    ASSERT_EQ(Send(Position(0.0, 200.0)), CommandReason::kAccepted);
    Cycle(1);
  }
  static ActuatorCommand Torque(double k_Nm_per_rad, double torque_Nm) {
    ActuatorCommand c = OfMode(Mode::kTorque);
    c.stiffness_Nm_per_rad = k_Nm_per_rad;
    c.torque_Nm = torque_Nm;
    return c;
  }
  static ActuatorCommand Sweep(double period_s) {
    ActuatorCommand c = OfMode(Mode::kSweep);
    c.sweep_k_min_Nm_per_rad = 30.0;
    c.sweep_k_max_Nm_per_rad = 500.0;
    c.sweep_period_s = period_s;
    return c;
  }

  const CommandLimits dut_limits_ = ComputeCommandLimits(config_, model_, 250.0);
};

TEST_F(CommandLimitsTest, StiffnessRangeIsTheSpringAtRestOverTheRollerTravel) {
  // Small model at delta = 0: k = 3 n E I r^2 / x_r^3, I = b h^3 / 12. Default actuator: n = 8,
  // E = 200 GPa, b = 10 mm, h = 1 mm, r = 30 mm: 3 * 8 * (200e9 * 0.01 * 1e-9 / 12) * 0.03^2 = 0.0036.
  EXPECT_NEAR(dut_limits_.k_max_Nm_per_rad, 0.0036 / std::pow(0.015, 3), 1e-9);  // 1066.67
  EXPECT_NEAR(dut_limits_.k_min_Nm_per_rad, 0.0036 / std::pow(0.055, 3), 1e-11);  // 21.638
  EXPECT_EQ(dut_limits_.x_r_min_m, 0.015);
  EXPECT_EQ(dut_limits_.x_r_max_m, 0.055);
  EXPECT_EQ(dut_limits_.equilibrium_min_rad, -3.0);
  EXPECT_EQ(dut_limits_.equilibrium_max_rad, 3.0);
  EXPECT_EQ(dut_limits_.sweep_period_min_s, config_.control.sweep_period_min_s);
  EXPECT_EQ(dut_limits_.sweep_period_max_s, config_.control.sweep_period_max_s);
  EXPECT_EQ(dut_limits_.deflection_use_fraction, 0.9);
  // ... and exactly the range the controller reports at rest.
  EXPECT_EQ(dut_.status().k_lo_Nm_per_rad, dut_limits_.k_min_Nm_per_rad);
  EXPECT_EQ(dut_.status().k_hi_Nm_per_rad, dut_limits_.k_max_Nm_per_rad);
}

TEST_F(CommandLimitsTest, TorqueLimitIsTheSpringAtTheUsableDeflection) {
  EXPECT_EQ(dut_limits_.stiffness_Nm_per_rad, 250.0);
  // At the stiffest position the usable deflection is 0.9 delta_max there (the first node).
  const CommandLimits stiffest = ComputeCommandLimits(config_, model_, 1e9);
  EXPECT_EQ(stiffest.stiffness_Nm_per_rad, stiffest.k_max_Nm_per_rad);  // clamped into the range first
  const double x_r = 0.015;
  EXPECT_NEAR(stiffest.torque_max_Nm, std::fabs(model_.Evaluate(0.9 * model_.DeltaMax(x_r), x_r).tau_Nm), 1e-9);
  // Softer is weaker: more deflection allowed, much less stiffness.
  EXPECT_GT(stiffest.torque_max_Nm, dut_limits_.torque_max_Nm);
  EXPECT_GT(dut_limits_.torque_max_Nm, ComputeCommandLimits(config_, model_, 0.0).torque_max_Nm);
}

// Each row: a command at a limit (accepted as it is), and the same one ulp past it.
struct Row {
  const char* what;
  ActuatorCommand at_limit;
  ActuatorCommand past_limit;
  CommandReason past_reason;
};

TEST_F(CommandLimitsTest, TheControllerHoldsCommandsToExactlyTheseLimits) {
  const CommandLimits& l = dut_limits_;
  const auto up = [](double v) { return std::nextafter(v, kInf); };
  const auto down = [](double v) { return std::nextafter(v, -kInf); };
  const Row rows[] = {
      {"equilibrium max", Position(l.equilibrium_max_rad, 200.0), Position(up(l.equilibrium_max_rad), 200.0),
       CommandReason::kEquilibriumOutOfRange},
      {"equilibrium min", Position(l.equilibrium_min_rad, 200.0), Position(down(l.equilibrium_min_rad), 200.0),
       CommandReason::kEquilibriumOutOfRange},
      {"stiffness max", Position(0.0, l.k_max_Nm_per_rad), Position(0.0, up(l.k_max_Nm_per_rad)),
       CommandReason::kStiffnessOutOfRange},
      {"stiffness min", Position(0.0, l.k_min_Nm_per_rad), Position(0.0, down(l.k_min_Nm_per_rad)),
       CommandReason::kStiffnessOutOfRange},
      {"torque max", Torque(250.0, l.torque_max_Nm), Torque(250.0, up(l.torque_max_Nm)),
       CommandReason::kTorqueOutOfRange},
      {"torque min", Torque(250.0, -l.torque_max_Nm), Torque(250.0, down(-l.torque_max_Nm)),
       CommandReason::kTorqueOutOfRange},
      {"sweep period min", Sweep(l.sweep_period_min_s), Sweep(down(l.sweep_period_min_s)),
       CommandReason::kSweepPeriodOutOfRange},
      {"sweep period max", Sweep(l.sweep_period_max_s), Sweep(up(l.sweep_period_max_s)),
       CommandReason::kSweepPeriodOutOfRange},
  };
  for (const Row& row : rows) {
    SCOPED_TRACE(row.what);
    EXPECT_EQ(Send(row.at_limit), CommandReason::kAccepted);
    Cycle(1);
    EXPECT_EQ(Send(row.past_limit), row.past_reason);
    Cycle(1);
    ASSERT_EQ(Send(Position(0.0, 200.0)), CommandReason::kAccepted);  // back to the start
    Cycle(1);
  }
}

TEST_F(CommandLimitsTest, AStiffnessPastTheRangeIsClampedToExactlyItsEnd) {
  EXPECT_EQ(Send(Position(0.0, 5000.0)), CommandReason::kStiffnessOutOfRange);
  Cycle(1);
  EXPECT_EQ(dut_.status().stiffness_target_Nm_per_rad, dut_limits_.k_max_Nm_per_rad);
  EXPECT_EQ(Send(Position(0.0, 3.0)), CommandReason::kStiffnessOutOfRange);
  Cycle(1);
  EXPECT_EQ(dut_.status().stiffness_target_Nm_per_rad, dut_limits_.k_min_Nm_per_rad);
}

}  // namespace
}  // namespace vsa
