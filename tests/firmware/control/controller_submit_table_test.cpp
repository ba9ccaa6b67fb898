// SPDX-License-Identifier: Apache-2.0
// Controller::Submit's refusal and clamp rules as one table: each row a state, a command, and what
// must come of it, with expectations worked by hand from the default actuator and the closed-form
// spring model (the fixture's estimate), never by running the code under test:
//   C = 3 n E I r^2 = 3 * 8 * (200e9 * 0.010 * 0.001^3 / 12) * 0.030^2 = 3.6e-3 N m^3,
//   k(delta = 0, x_r) = C / x_r^3: k_hi = C / 0.015^3 = 1066.667, k_lo = C / 0.055^3 = 21.6379 N m/rad;
//   link range -3 .. 3 rad; sweep period 0.5 .. 3600 s (control section of the config).
//   Torque limit at k = 200: x_r = (C / 200)^(1/3) = 26.2074 mm; the root-stress force
//   F = sigma b h^2 / (6 x_r) = 63.595 N gives y = F x_r^3 / (3 E I) = 2.2894 mm and
//   delta_max = 2 asin(y / (2 r)) = 0.076333 rad; at 0.9 of it, T = 2 k sin(0.9 delta_max / 2) = 13.737 N m.
#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "control_test_util.h"

namespace vsa {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kKHi = 1066.6666666666667;
constexpr double kKLo = 21.63786626596544;
constexpr double kTorqueMaxAt200 = 13.737204621895435;

enum class Start : std::uint8_t { kIdle, kEnabled };  // enabled: position mode at 0 rad, 200 N m/rad

struct Row {
  const char* name;
  Start start;
  Mode mode;  // the command's
  double equilibrium_rad, stiffness_Nm_per_rad, torque_Nm;
  double sweep_min, sweep_max, sweep_period_s;
  CommandReason reason;  // expected
  Mode mode_after;       // expected
  double equilibrium_target_rad = kNaN;  // expected after one cycle (NaN: not checked)
  double stiffness_target = kNaN;
  double torque_max_Nm = kNaN;
};

using R = CommandReason;
const Row kRows[] = {
    {"position accepted", Start::kIdle, Mode::kPosition, 0.2, 300.0, 0, 0, 0, 0, R::kAccepted, Mode::kPosition, 0.2, 300.0},
    {"equilibrium above the range", Start::kIdle, Mode::kPosition, 3.5, 300.0, 0, 0, 0, 0, R::kEquilibriumOutOfRange, Mode::kPosition, 3.0, 300.0},
    {"equilibrium below the range", Start::kIdle, Mode::kPosition, -4.0, 300.0, 0, 0, 0, 0, R::kEquilibriumOutOfRange, Mode::kPosition, -3.0, 300.0},
    {"stiffness above the range", Start::kIdle, Mode::kPosition, 0.1, 5000.0, 0, 0, 0, 0, R::kStiffnessOutOfRange, Mode::kPosition, 0.1, kKHi},
    {"stiffness below the range", Start::kIdle, Mode::kPosition, 0.1, 5.0, 0, 0, 0, 0, R::kStiffnessOutOfRange, Mode::kPosition, 0.1, kKLo},
    {"both clamped: the first names it", Start::kIdle, Mode::kPosition, 4.0, 5000.0, 0, 0, 0, 0, R::kEquilibriumOutOfRange, Mode::kPosition, 3.0, kKHi},
    {"hold from idle", Start::kIdle, Mode::kHold, 0, 0, 0, 0, 0, 0, R::kAccepted, Mode::kHold},
    {"torque from idle", Start::kIdle, Mode::kTorque, 0, 200.0, 2.0, 0, 0, 0, R::kInvalidInState, Mode::kIdle},
    {"sweep from idle", Start::kIdle, Mode::kSweep, 0, 0, 0, 30.0, 900.0, 4.0, R::kInvalidInState, Mode::kIdle},
    {"unknown mode", Start::kIdle, static_cast<Mode>(7), 0, 0, 0, 0, 0, 0, R::kUnknownMode, Mode::kIdle},
    {"NaN stiffness", Start::kIdle, Mode::kPosition, 0.1, kNaN, 0, 0, 0, 0, R::kNotFinite, Mode::kIdle},
    {"NaN in an unused field", Start::kEnabled, Mode::kPosition, 0.1, 200.0, 0, 0, 0, kNaN, R::kNotFinite, Mode::kPosition},
    {"torque accepted", Start::kEnabled, Mode::kTorque, 0, 200.0, 5.0, 0, 0, 0, R::kAccepted, Mode::kTorque, kNaN, 200.0, kTorqueMaxAt200},
    {"torque past the stress limit", Start::kEnabled, Mode::kTorque, 0, 200.0, 50.0, 0, 0, 0, R::kTorqueOutOfRange, Mode::kTorque, kNaN, 200.0, kTorqueMaxAt200},
    {"negative torque past the limit", Start::kEnabled, Mode::kTorque, 0, 200.0, -50.0, 0, 0, 0, R::kTorqueOutOfRange, Mode::kTorque, kNaN, 200.0, kTorqueMaxAt200},
    {"torque: stiffness clamped first", Start::kEnabled, Mode::kTorque, 0, 5000.0, 2.0, 0, 0, 0, R::kStiffnessOutOfRange, Mode::kTorque, kNaN, kKHi},
    {"sweep accepted", Start::kEnabled, Mode::kSweep, 0, 0, 0, 30.0, 900.0, 4.0, R::kAccepted, Mode::kSweep},
    {"sweep ends clamped", Start::kEnabled, Mode::kSweep, 0, 0, 0, 5.0, 5000.0, 4.0, R::kStiffnessOutOfRange, Mode::kSweep},
    {"sweep period too short", Start::kEnabled, Mode::kSweep, 0, 0, 0, 30.0, 900.0, 0.4, R::kSweepPeriodOutOfRange, Mode::kPosition},
    {"sweep period too long", Start::kEnabled, Mode::kSweep, 0, 0, 0, 30.0, 900.0, 3601.0, R::kSweepPeriodOutOfRange, Mode::kPosition},
    {"sweep min above max", Start::kEnabled, Mode::kSweep, 0, 0, 0, 900.0, 30.0, 4.0, R::kSweepRangeInvalid, Mode::kPosition},
    {"sweep collapses when both clamp low", Start::kEnabled, Mode::kSweep, 0, 0, 0, 5.0, 10.0, 4.0, R::kSweepRangeInvalid, Mode::kPosition},
    {"idle from position", Start::kEnabled, Mode::kIdle, 0, 0, 0, 0, 0, 0, R::kAccepted, Mode::kIdle},
};

class ControllerSubmitTableTest : public ::testing::TestWithParam<Row>, protected testing::ControllerFixture {};

TEST_P(ControllerSubmitTableTest, RefusesOrClampsAsWorkedByHand) {
  const Row& row = GetParam();
  Cycle(1);
  if (row.start == Start::kEnabled) {
    ASSERT_EQ(Send(Position(0.0, 200.0)), R::kAccepted);
    Cycle(1);
  }
  ActuatorCommand c;
  c.mode = static_cast<std::uint8_t>(row.mode);
  c.equilibrium_rad = row.equilibrium_rad;
  c.stiffness_Nm_per_rad = row.stiffness_Nm_per_rad;
  c.torque_Nm = row.torque_Nm;
  c.sweep_k_min_Nm_per_rad = row.sweep_min;
  c.sweep_k_max_Nm_per_rad = row.sweep_max;
  c.sweep_period_s = row.sweep_period_s;
  const ControllerStatus before = dut_.status();

  EXPECT_EQ(Send(c), row.reason);
  Cycle(1);
  const ControllerStatus& s = dut_.status();
  EXPECT_EQ(s.last_command_reason, row.reason);
  EXPECT_EQ(s.mode, row.mode_after);
  const bool refused = IsRefusal(row.reason);
  EXPECT_EQ(s.commands_refused, before.commands_refused + (refused ? 1u : 0u));
  EXPECT_EQ(s.commands_accepted, before.commands_accepted + (refused ? 0u : 1u));
  EXPECT_EQ(s.commands_clamped, before.commands_clamped + (!refused && row.reason != R::kAccepted ? 1u : 0u));
  if (!std::isnan(row.equilibrium_target_rad)) {
    EXPECT_DOUBLE_EQ(s.equilibrium_target_rad, row.equilibrium_target_rad);
  }
  if (!std::isnan(row.stiffness_target)) {
    EXPECT_NEAR(s.stiffness_target_Nm_per_rad, row.stiffness_target, 1e-9 * row.stiffness_target);
  }
  // The torque limit the command was clamped to is the one at the commanded stiffness's roller
  // position: the status reports it once the roller reference has arrived there (1 s). The usable
  // deflection is interpolated over the travel: within 0.5 % of the closed form.
  if (!std::isnan(row.torque_max_Nm)) {
    Cycle(1000);
    EXPECT_NEAR(dut_.status().torque_max_Nm, row.torque_max_Nm, 5e-3 * row.torque_max_Nm);
    EXPECT_EQ(dut_.status().faults, 0u);
  }
}

INSTANTIATE_TEST_SUITE_P(Rules, ControllerSubmitTableTest, ::testing::ValuesIn(kRows),
                         [](const ::testing::TestParamInfo<Row>& param) {
                           std::string name;
                           for (const char* p = param.param.name; *p != '\0'; ++p) {
                             if (std::isalnum(static_cast<unsigned char>(*p))) name += *p;
                           }
                           return name;
                         });

}  // namespace
}  // namespace vsa
