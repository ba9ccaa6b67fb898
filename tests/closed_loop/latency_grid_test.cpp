// SPDX-License-Identifier: Apache-2.0
// Motor 1 designed for the delay it has: a 0.5 rad equilibrium step with the plant's feedback 0, 1, 2
// and 3 ms late (sensors.feedback_latency_s) and the LQR designed for that latency
// (control.motor1_feedback_latency_s), at the softest, a middle and the stiffest setting. Each cell:
// stable, the link settled to 2 % within 0.35 s of the command, overshoot at most 2 % (settle time
// and overshoot as vsa_host.metrics defines them: step_metrics.h). Beside the grid, the default
// design (one period) against plants with less and more delay than it was designed for.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <tuple>
#include <vector>

#include "closed_loop_checks.h"
#include "closed_loop_rig.h"

namespace vsa {
namespace {

using Cell = testing::LatencyCell;
using CellResult = testing::LatencyCellResult;
using testing::ExpectStableAndSettled;

CellResult RunCell(const Cell& cell, bool expect_clean = true) {
  ActuatorConfig actuator = testing::DefaultActuator();
  sim::PlantSimConfig sim = testing::NoisySimConfig();
  testing::ConfigureLatencyCell(cell, &actuator, &sim);
  // A design that rings at motor 1's torque limit from the start (the unaware one): its sampled
  // equation no longer holds the spring's torque (bang-bang torques within a period), so the
  // stiffness ratio drifts and stiffness_mismatch would latch before the step this test is about.
  if (!expect_clean) actuator.control.stiffness_check_nominal_table = 0;
  testing::ClosedLoopRig rig(actuator, sim);
  return testing::RunLatencyStep(rig, cell.k_Nm_per_rad, expect_clean);
}

void Print(const Cell& cell, const CellResult& r) {
  std::printf("latency plant %.0f ms, design %.0f ms, k = %6.1f N m/rad: settled (2 %%) in %.3f s, overshoot %.2f %%, "
              "late error %.2f mrad, peak motor 1 torque %.2f N m, faults 0x%x\n",
              cell.plant_latency_s * 1e3, cell.design_latency_s * 1e3, r.k_Nm_per_rad, r.settle_s,
              100.0 * r.overshoot, r.late_error_rad * 1e3, r.peak_torque_Nm, r.faults);
}


class LatencyGridTest : public ::testing::TestWithParam<std::tuple<double, double>> {};

TEST_P(LatencyGridTest, DesignedForItsLatencyTheStepSettlesIn350msWithin2Percent) {
  const auto [latency_s, k] = GetParam();
  const Cell cell{latency_s, latency_s, k};
  const CellResult r = RunCell(cell);
  Print(cell, r);
  RecordProperty("settle_ms", static_cast<int>(std::lround(r.settle_s * 1e3)));
  ExpectStableAndSettled(r);
}

std::string CellName(const ::testing::TestParamInfo<std::tuple<double, double>>& info) {
  const auto [latency_s, k] = info.param;
  const char* stiffness = k < 50.0 ? "Softest" : (k < 500.0 ? "Middle" : "Stiffest");
  return std::to_string(static_cast<int>(std::lround(latency_s * 1e3))) + "ms" + stiffness;
}

// 22 and 1070 N m/rad are the travel's ends (clamped to what the table allows), 150 about their
// geometric mean.
INSTANTIATE_TEST_SUITE_P(Grid, LatencyGridTest,
                         ::testing::Combine(::testing::Values(0.0, 0.001, 0.002, 0.003),
                                            ::testing::Values(22.0, 150.0, 1070.0)),
                         CellName);

class LatencyMismatchTest : public ::testing::TestWithParam<std::tuple<double, double>> {};

TEST_P(LatencyMismatchTest, TheDefaultDesignRidesLessAndMoreDelayThanItAssumes) {
  const auto [plant_latency_s, k] = GetParam();
  const Cell cell{plant_latency_s, testing::DefaultActuator().control.motor1_feedback_latency_s, k};
  const CellResult r = RunCell(cell);
  Print(cell, r);
  ExpectStableAndSettled(r);
}

INSTANTIATE_TEST_SUITE_P(DefaultDesign, LatencyMismatchTest,
                         ::testing::Combine(::testing::Values(0.0, 0.002), ::testing::Values(22.0, 150.0, 1070.0)),
                         CellName);

// Why: the design that ignores the delay (0 ms) against 2 ms at the stiffest setting rings at the
// torque limit and never settles (measured: 30 N m peaks until the deflection fault latches).
// Kept as a test so docs/design.md's claim stays true.
TEST(LatencyUnawareTest, ADesignForNoDelayDoesNotSettleWithTwoMillisecondsAtTheStiffest) {
  const Cell cell{0.002, 0.0, 1070.0};
  const CellResult r = RunCell(cell, false);
  Print(cell, r);
  EXPECT_TRUE(r.settle_s < 0.0 || r.settle_s > 0.35 || r.overshoot > 0.02);
}

}  // namespace
}  // namespace vsa
