// SPDX-License-Identifier: Apache-2.0
#include "vsa/sim/plant_faults.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "plant_test_util.h"
#include "vsa/sim/small_deflection_spring.h"

namespace vsa::sim {
namespace {

SensorReadings Reading(std::int64_t cycle) {
  // Cycle c reads q = c / 1000 on every shaft at utime c ms: easy to tell apart.
  SensorReadings r;
  r.utime_us = static_cast<std::uint64_t>(cycle) * 1000u;
  r.motor1 = {0.001 * static_cast<double>(cycle), 1.0};
  r.motor2 = {0.002 * static_cast<double>(cycle), 2.0};
  r.link = {0.003 * static_cast<double>(cycle), 3.0};
  return r;
}

FaultSchedule Parse(const std::string& text) {
  FaultSchedule s;
  std::string error;
  EXPECT_TRUE(ParseFaultSchedule(text, &s, &error)) << error;
  return s;
}

TEST(FaultScheduleTest, ParsesKindsWindowsTargetsAndTheSeed) {
  const FaultSchedule s = Parse("# a comment\nseed 42\nstuck_encoder 10 20 link 0\nimpact 5 0 all 3.5 # trailing\n");
  EXPECT_EQ(s.seed, 42u);
  ASSERT_EQ(s.size(), 2);
  EXPECT_EQ(s.event(0).kind, FaultKind::kStuckEncoder);
  EXPECT_EQ(s.event(0).target, 2);
  EXPECT_EQ(s.Active(FaultKind::kStuckEncoder, 9, 2), nullptr);   // before the window
  EXPECT_NE(s.Active(FaultKind::kStuckEncoder, 10, 2), nullptr);  // first cycle of it
  EXPECT_EQ(s.Active(FaultKind::kStuckEncoder, 20, 2), nullptr);  // until is exclusive
  EXPECT_EQ(s.Active(FaultKind::kStuckEncoder, 15, 0), nullptr);  // another shaft
  EXPECT_NE(s.Active(FaultKind::kImpact, 1000000, 1), nullptr);   // until 0: to the end, all
  EXPECT_DOUBLE_EQ(s.event(1).value, 3.5);
}

TEST(FaultScheduleTest, RefusesBadLinesNamingTheLineAndWhatIsAllowed) {
  struct Row {
    const char* text;
    const char* expected;
  };
  const Row rows[] = {
      {"jam 1 2 all 0\nmeltdown 1 2 all 0", "line 2: unknown fault kind 'meltdown' (allowed: death, silent"},
      {"drop 1 2 wheel 5", "line 1: drop: unknown target 'wheel' (allowed: all, motor1, motor2, link)"},
      {"drop 5 5 all 5", "line 1: drop: cycles must be whole numbers >= 0, UNTIL after FROM"},
      {"drop -1 5 all 5", "line 1: drop: cycles must be whole numbers"},
      {"drop 1 5 all", "line 1: drop: want KIND FROM_CYCLE UNTIL_CYCLE TARGET VALUE"},
      {"drop 1 5 all nan", "line 1: drop: value must be a finite number, got 'nan'"},
      {"delay 1 5 all 65", "line 1: delay: value is cycles, 0..64"},
      {"leaf_break 1 0 all 0.5", "line 1: leaf_break: value is the leaves broken, a whole number >= 1"},
      {"leaf_break 1 0 all 0", "line 1: leaf_break: value is the leaves broken"},
      {"seed 1\nseed 2", "line 2: seed: one line"},
  };
  for (const Row& row : rows) {
    FaultSchedule s;
    std::string error;
    EXPECT_FALSE(ParseFaultSchedule(row.text, &s, &error)) << row.text;
    EXPECT_EQ(error.rfind(row.expected, 0), 0u) << row.text << "\n -> " << error;
  }
}

TEST(FaultScheduleTest, KindNamesRoundTrip) {
  for (int i = 0; i < kFaultKinds; ++i) {
    const std::string name = FaultKindName(static_cast<FaultKind>(i));
    const FaultSchedule s = Parse(name + " 1 0 all 1\n");
    ASSERT_EQ(s.size(), 1) << name;
    EXPECT_EQ(static_cast<int>(s.event(0).kind), i) << name;
  }
}

TEST(FaultChanceTest, IsDeterministicPerCycleAndHitsItsRate) {
  int hits = 0;
  for (std::int64_t c = 0; c < 20000; ++c) {
    const bool a = FaultChance(7, 1, c, 10.0);
    EXPECT_EQ(a, FaultChance(7, 1, c, 10.0));  // the same question, the same answer
    hits += a ? 1 : 0;
  }
  // 10 % of 20,000 = 2,000; binomial std = sqrt(20000 * 0.1 * 0.9) = 42: within 5 std.
  EXPECT_NEAR(hits, 2000, 210);
  EXPECT_FALSE(FaultChance(7, 1, 3, 0.0));
  EXPECT_TRUE(FaultChance(7, 1, 3, 100.0));
}

TEST(PlantFaultsTest, WithoutFaultsTheReadingsAreUnchanged) {
  const FaultSchedule none;
  PlantFaults dut(none);
  for (std::int64_t c = 1; c < 50; ++c) {
    const SensorReadings r = dut.Apply(c, Reading(c));
    EXPECT_EQ(r.utime_us, Reading(c).utime_us);
    EXPECT_EQ(r.link.position_rad, Reading(c).link.position_rad);
  }
}

TEST(PlantFaultsTest, StuckDelayedStalledAndCorruptReadings) {
  const FaultSchedule s = Parse("stuck_encoder 10 20 link 0\ndelay 30 40 all 3\nclock_stall 50 55 all 0\n"
                                "corrupt 60 61 motor2 100\n");
  PlantFaults dut(s);
  for (std::int64_t c = 1; c < 70; ++c) {
    const SensorReadings r = dut.Apply(c, Reading(c));
    SCOPED_TRACE("cycle " + std::to_string(c));
    if (c >= 10 && c < 20) {
      EXPECT_DOUBLE_EQ(r.link.position_rad, 0.030);   // held at cycle 10's
      EXPECT_DOUBLE_EQ(r.motor1.position_rad, 0.001 * static_cast<double>(c));  // others move
    } else if (c >= 30 && c < 40) {
      EXPECT_EQ(r.utime_us, static_cast<std::uint64_t>(c - 3) * 1000u);  // 3 cycles old
      EXPECT_DOUBLE_EQ(r.motor2.position_rad, 0.002 * static_cast<double>(c - 3));
    } else if (c >= 50 && c < 55) {
      EXPECT_EQ(r.utime_us, 50000u);                  // the clock stands at cycle 50's
      EXPECT_DOUBLE_EQ(r.link.position_rad, 0.003 * static_cast<double>(c));
    } else if (c == 60) {
      EXPECT_TRUE(std::isnan(r.motor2.position_rad));
      EXPECT_FALSE(std::isnan(r.motor1.position_rad));
    } else {
      EXPECT_EQ(r.utime_us, static_cast<std::uint64_t>(c) * 1000u);
      EXPECT_DOUBLE_EQ(r.link.position_rad, 0.003 * static_cast<double>(c));
    }
  }
}

TEST(PlantFaultsTest, NoisyEncoderIsSeededAndOnItsShaftOnly) {
  const FaultSchedule s = Parse("seed 5\nnoisy_encoder 1 0 motor1 0.01\n");
  PlantFaults a(s), b(s);
  double sum_sq = 0.0;
  const int n = 4000;
  for (std::int64_t c = 1; c <= n; ++c) {
    const SensorReadings ra = a.Apply(c, Reading(0)), rb = b.Apply(c, Reading(0));
    EXPECT_EQ(ra.motor1.position_rad, rb.motor1.position_rad);  // the same seed, the same noise
    EXPECT_EQ(ra.link.position_rad, 0.0);
    sum_sq += ra.motor1.position_rad * ra.motor1.position_rad;
  }
  EXPECT_NEAR(std::sqrt(sum_sq / n), 0.01, 0.0005);  // std 0.01 rad; the estimate's std is 1.1 %
}

class PlantDisturbanceTest : public ::testing::Test {
 protected:
  ActuatorConfig actuator_;
  PlantSimConfig sim_ = testing::QuietSimConfig();
  SmallDeflectionSpring small_{SpringParamsFromConfig(actuator_)};
  Plant dut_{actuator_, sim_, small_};
};

TEST_F(PlantDisturbanceTest, AJammedScrewHoldsMotor2AgainstItsTorque) {
  const FaultSchedule s = Parse("jam 1 0 all 0\n");
  const PlantFaults faults(s);
  const double q0 = dut_.state().q_m2_rad;
  for (std::int64_t c = 1; c <= 100; ++c) {
    faults.BeforeStep(c, &dut_);
    dut_.Step(1e-3, DriveInput{0.0, 0.05, true});
  }
  EXPECT_EQ(dut_.state().q_m2_rad, q0);
  EXPECT_EQ(dut_.state().dq_m2_rad_per_s, 0.0);
}

TEST_F(PlantDisturbanceTest, AnImpactAcceleratesTheLinkAsTauOverJ) {
  // 1 N m for one 1 ms cycle on the free link at rest: dq_l ~ tau dt / J_l (the spring's
  // reaction over 1 ms is second order), the sign of the torque.
  const FaultSchedule s = Parse("impact 1 2 all 1.0\n");
  const PlantFaults faults(s);
  faults.BeforeStep(1, &dut_);
  dut_.Step(1e-3, DriveInput{});
  EXPECT_NEAR(dut_.state().dq_l_rad_per_s, 1e-3 / actuator_.link.inertia_kgm2,
              0.05 * 1e-3 / actuator_.link.inertia_kgm2);
  faults.BeforeStep(2, &dut_);  // over: no torque
  EXPECT_EQ(dut_.disturbance().link_torque_Nm, 0.0);
}

TEST_F(PlantDisturbanceTest, ABrokenLeafCarriesNothingFromItsCycleOn) {
  const FaultSchedule s = Parse("leaf_break 3 0 all 1\n");
  const PlantFaults faults(s);
  faults.BeforeStep(2, &dut_);
  EXPECT_EQ(dut_.disturbance().broken_leaves, 0);
  faults.BeforeStep(3, &dut_);
  EXPECT_EQ(dut_.disturbance().broken_leaves, 1);
  EXPECT_EQ(dut_.SpringShare(dut_.state().time_s), 7.0 / 8.0);
  faults.BeforeStep(1000000, &dut_);  // until 0: for good
  EXPECT_EQ(dut_.disturbance().broken_leaves, 1);
}

}  // namespace
}  // namespace vsa::sim
