// SPDX-License-Identifier: Apache-2.0
// After calibration, the stiffness step test and the latency grid still pass on the perturbed plant.
//
// The plant runs the drawn truth of config/sim_plant_perturbed.yaml (seed 3: leaves E h^3 x1.0774,
// rollers 0.305 mm short, T_true(delta, x_r) = c T_nom(delta, x_r + o)); the controller runs an
// identified table (the table builder's BuildIdentifiedSpringTable, as vsa_table_gen --table-out
// with --stiffness-factor/--roller-offset-m writes it) made from the truth's own (c, o) made
// WORSE than `vsa calibrate spring` leaves it, with the stiffness check armed by the table's
// origin (Controller::SetSpringTableIdentified). Every check is run on the nominal rig (the
// nominal spring and the compiled-in table, closed_loop_rig.h) too, and the times compared.
// Beside it, the same plant with the nominal table: why the calibration matters.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include "closed_loop_checks.h"
#include "closed_loop_rig.h"
#include "vsa/sim/plant_config_file.h"
#include "vsa/sim/spring_truth.h"
#include "vsa/table_gen/spring_table_builder.h"

namespace vsa {
namespace {

using testing::ClosedLoopRig;

// The calibration's error, made worse. On this plant `vsa calibrate spring` leaves c 0.25-0.4 %
// high and o 0.05-0.06 mm high (docs/calibration-spring.md, Measured: fit c 1.0800-1.0819 and
// o -0.246..-0.261 mm against the truth's 1.0774 and -0.305 mm). The table here takes the same
// direction, larger: c x 1.01 (2.5-4 times the fit's error) and o + 0.1 mm (about twice it). A
// positive offset error is the unsafe side of the stress limit (the table puts the rollers farther
// out than they stand, where delta_max is larger than the leaves' really is); a high c makes the
// table's k above the truth's, so the achieved stiffness falls short of the command. (At the
// stiff end the two partly cancel in k: +1 % and about -3 o / x_r = -2 % at 15 mm.)
constexpr double kFactorError = 1.01;
constexpr double kOffsetError_m = 1.0e-4;

// How close the identified rig's times must be to the nominal rig's. Measured within 1 %: the
// link's settle time hardly depends on the stiffness (0.234-0.242 s over 22-1070 N m/rad on the
// nominal rig), and a full-range stiffness change is the roller's travel at motor 2's pace (the
// truth's 8-14 % larger axial force on the rollers a small part of its load). 5 % catches a loop
// that the table's error slows and leaves room for the noise.
constexpr double kTimeTolerance = 0.05;

enum class RigSetup {
  kNominal,       // the nominal spring, the compiled-in (nominal) table: closed_loop_rig.h as is
  kIdentified,    // the perturbed truth, the (worsened) identified table, the check armed by it
  kNominalTable,  // the perturbed truth, the compiled-in table (a spring not yet identified)
};

const char* Name(RigSetup s) {
  switch (s) {
    case RigSetup::kNominal: return "nominal plant, nominal table";
    case RigSetup::kIdentified: return "perturbed plant, identified table";
    case RigSetup::kNominalTable: return "perturbed plant, nominal table";
  }
  return "?";
}

// The perturbed plant's spring section, from the shipped file; its truth_* fields are all that
// differ from config/sim_plant.yaml, so they are all that is taken onto the rig's plant.
const sim::SpringSimConfig& PerturbedSpring() {
  static const sim::SpringSimConfig spring = [] {
    const sim::PlantSimConfigLoad load = sim::LoadPlantSimConfig(
        std::string(VSA_SOURCE_DIR) + "/config/sim_plant_perturbed.yaml", testing::DefaultActuator());
    EXPECT_TRUE(load.ok) << load.error;
    return load.config.spring;
  }();
  return spring;
}

sim::PlantSimConfig PerturbedSim(sim::PlantSimConfig sim) {
  const sim::SpringSimConfig& p = PerturbedSpring();
  sim.spring.truth_seed = p.truth_seed;
  sim.spring.truth_eh3_spread = p.truth_eh3_spread;
  sim.spring.truth_leaf_spread = p.truth_leaf_spread;
  sim.spring.truth_roller_offset_m = p.truth_roller_offset_m;
  return sim;
}

// The truth the plant draws (the same draw MakePlantSpring makes) and the identified table.
struct Identified {
  sim::SpringTruthPerturbation truth;
  SpringCorrection correction;
  SpringTableBuild build;
};

const Identified& IdentifiedTable() {
  static const Identified* const id = [] {
    auto* out = new Identified;
    const ActuatorConfig actuator = testing::DefaultActuator();
    out->truth = sim::DrawSpringTruth(PerturbedSim(testing::NoisySimConfig()).spring, actuator.spring.n_leaves);
    out->correction.stiffness_factor = out->truth.StiffnessFactor() * kFactorError;
    out->correction.roller_offset_m = out->truth.roller_offset_m + kOffsetError_m;
    char source[128];
    std::snprintf(source, sizeof source, "fit c %.5f, offset %.4f mm (test), on default_actuator.yaml",
                  out->correction.stiffness_factor, out->correction.roller_offset_m * 1e3);
    out->build = BuildIdentifiedSpringTable(SpringParamsFromConfig(actuator), out->correction, source);
    EXPECT_TRUE(out->build.table) << out->build.error;
    return out;
  }();
  return *id;
}

// The rig of a setup, on top of the given actuator and plant (a latency cell's, say). The perturbed
// setups run the actuator as a board whose spring is not nominal: stiffness_check_nominal_table 0,
// so the check is armed only by an identified table, as the firmware arms it from the file's origin.
std::unique_ptr<ClosedLoopRig> MakeRig(RigSetup setup, ActuatorConfig actuator = testing::DefaultActuator(),
                                       sim::PlantSimConfig sim = testing::NoisySimConfig()) {
  if (setup == RigSetup::kNominal) return std::make_unique<ClosedLoopRig>(actuator, sim);
  actuator.control.stiffness_check_nominal_table = 0;
  sim = PerturbedSim(sim);
  if (setup == RigSetup::kNominalTable) return std::make_unique<ClosedLoopRig>(actuator, sim);
  const Identified& id = IdentifiedTable();
  if (!id.build.table) {
    ADD_FAILURE() << "no identified table: " << id.build.error;
    return std::make_unique<ClosedLoopRig>(actuator, sim);
  }
  auto rig = std::make_unique<ClosedLoopRig>(actuator, sim, id.build.table->data());
  rig->dut_.SetSpringTableIdentified(true);
  EXPECT_TRUE(rig->status().stiffness_check_armed);
  return rig;
}

void ExpectWithin(double got, double nominal, double tolerance, const char* what) {
  EXPECT_LE(std::fabs(got - nominal), tolerance * nominal)
      << what << ": " << got << " s on the perturbed plant with the identified table, " << nominal
      << " s on the nominal rig (allowed +-" << 100.0 * tolerance << " %)";
}

// ---------------------------------------------------------------- the rig itself
TEST(PerturbedSpringTest, ThePlantRunsTheShippedDrawAndTheTableItsWorsenedFit) {
  const Identified& id = IdentifiedTable();
  ASSERT_TRUE(id.build.table) << id.build.error;
  EXPECT_EQ(PerturbedSpring().truth_seed, 3);
  // docs/calibration-spring.md: seed 3 is 7.74 % stiffer, the rollers 0.305 mm short.
  EXPECT_NEAR(id.truth.StiffnessFactor(), 1.0774, 5e-4);
  EXPECT_NEAR(id.truth.roller_offset_m, -0.305e-3, 5e-6);
  std::printf("truth c %.5f, o %.4f mm; identified table c %.5f, o %.4f mm\n", id.truth.StiffnessFactor(),
              id.truth.roller_offset_m * 1e3, id.correction.stiffness_factor, id.correction.roller_offset_m * 1e3);
  const auto rig = MakeRig(RigSetup::kIdentified);
  EXPECT_TRUE(rig->dut_.config_ok());
  EXPECT_STREQ(rig->table_.data().source, id.build.table->data().source);
  // The plant's truth is the draw: at a point, c T_nom(delta, x_r + o) against the nominal rig's.
  const auto nominal = MakeRig(RigSetup::kNominal);
  const double delta = 0.01, x_r = 0.035;
  EXPECT_NEAR(rig->truth_->Evaluate(delta, x_r).tau_Nm,
              id.truth.StiffnessFactor() * nominal->truth_->Evaluate(delta, x_r + id.truth.roller_offset_m).tau_Nm,
              1e-3 * std::fabs(nominal->truth_->Evaluate(delta, x_r).tau_Nm));
}

// ---------------------------------------------------------------- the stiffness step test
struct Change {
  const char* name;
  double from_k, to_k;
};

class PerturbedStiffnessChangeTest : public ::testing::TestWithParam<Change> {};

TEST_P(PerturbedStiffnessChangeTest, WithinAQuarterSecondAsOnTheNominalRig) {
  const Change change = GetParam();
  const auto nominal = MakeRig(RigSetup::kNominal);
  const double t_nominal = testing::StiffnessChangeTime(*nominal, change.from_k, change.to_k);
  const auto rig = MakeRig(RigSetup::kIdentified);
  const double t = testing::StiffnessChangeTime(*rig, change.from_k, change.to_k);
  std::printf("%s: nominal rig %.3f s (faults 0x%x), perturbed + identified %.3f s (faults 0x%x)\n", change.name,
              t_nominal, nominal->status().faults, t, rig->status().faults);
  RecordProperty("change_ms", static_cast<int>(std::lround(t * 1e3)));
  RecordProperty("nominal_change_ms", static_cast<int>(std::lround(t_nominal * 1e3)));
  EXPECT_GT(t, 0.0);
  EXPECT_LE(t, 0.25);
  EXPECT_EQ(rig->status().faults, 0u);
  EXPECT_LE(std::fabs(rig->status().motor2_torque_Nm), rig->actuator_.motor2.torque_limit_Nm);
  ASSERT_GT(t_nominal, 0.0);
  ExpectWithin(t, t_nominal, kTimeTolerance, change.name);
}

std::string ChangeName(const ::testing::TestParamInfo<Change>& param) { return param.param.name; }

INSTANTIATE_TEST_SUITE_P(Perturbed, PerturbedStiffnessChangeTest,
                         ::testing::Values(Change{"SoftestToStiffest", 1.0, 1e4}, Change{"StiffestToSoftest", 1e4, 1.0}),
                         ChangeName);

TEST(PerturbedStiffnessChangeTest, ATighterSlewLimitSetsThePace) {
  ActuatorConfig slow = testing::DefaultActuator();
  slow.control.stiffness_slew_Nm_per_rad_per_s = 2000.0;
  const auto rig = MakeRig(RigSetup::kIdentified, slow);
  const double t = testing::StiffnessChangeTime(*rig, 1.0, 1e4);
  const double range = rig->status().k_hi_Nm_per_rad - rig->status().k_lo_Nm_per_rad;
  std::printf("slew 2000 N m/rad/s over %.0f N m/rad: %.3f s\n", range, t);
  EXPECT_NEAR(t, 0.98 * range / 2000.0, 0.05);
  EXPECT_EQ(rig->status().faults, 0u);
}

TEST(PerturbedStiffnessChangeTest, TheEquilibriumStaysPutWhileTheStiffnessChanges) {
  const auto rig = MakeRig(RigSetup::kIdentified);
  rig->EnableAt(30.0, 0.2);
  rig->Position(0.2, 1000.0);
  double worst = 0.0;
  for (int i = 0; i < ClosedLoopRig::Cycles(0.5); ++i) {
    rig->Tick();
    worst = std::fmax(worst, std::fabs(rig->truth().q_l_rad - 0.2));
  }
  EXPECT_LT(worst, 0.005);
  EXPECT_EQ(rig->status().faults, 0u);
}

// ---------------------------------------------------------------- the latency grid
class PerturbedLatencyGridTest : public ::testing::TestWithParam<std::tuple<double, double, double>> {};

TEST_P(PerturbedLatencyGridTest, SettlesAsOnTheNominalRig) {
  const auto [plant_latency_s, design_latency_s, k] = GetParam();
  const testing::LatencyCell cell{plant_latency_s, design_latency_s, k};
  testing::LatencyCellResult r[2];
  const RigSetup setups[2] = {RigSetup::kNominal, RigSetup::kIdentified};
  for (int i = 0; i < 2; ++i) {
    ActuatorConfig actuator = testing::DefaultActuator();
    sim::PlantSimConfig sim = testing::NoisySimConfig();
    testing::ConfigureLatencyCell(cell, &actuator, &sim);
    const auto rig = MakeRig(setups[i], actuator, sim);
    r[i] = testing::RunLatencyStep(*rig, cell.k_Nm_per_rad);
    std::printf("latency plant %.0f ms, design %.0f ms, %-34s k = %6.1f N m/rad: settled (2 %%) in %.3f s, "
                "overshoot %.2f %%, late error %.2f mrad, peak motor 1 torque %.2f N m, stiffness judged %d "
                "cycles, max |ratio - 1| %.4f, faults 0x%x\n",
                cell.plant_latency_s * 1e3, cell.design_latency_s * 1e3, Name(setups[i]), r[i].k_Nm_per_rad,
                r[i].settle_s, 100.0 * r[i].overshoot, r[i].late_error_rad * 1e3, r[i].peak_torque_Nm,
                r[i].stiffness_judged_cycles, r[i].stiffness_ratio_error, r[i].faults);
    testing::ExpectStableAndSettled(r[i]);
  }
  RecordProperty("settle_ms", static_cast<int>(std::lround(r[1].settle_s * 1e3)));
  RecordProperty("nominal_settle_ms", static_cast<int>(std::lround(r[0].settle_s * 1e3)));
  ExpectWithin(r[1].settle_s, r[0].settle_s, kTimeTolerance, "settle time");
}

std::string CellName(const ::testing::TestParamInfo<std::tuple<double, double, double>>& info) {
  const auto [plant_latency_s, design_latency_s, k] = info.param;
  const char* stiffness = k < 50.0 ? "Softest" : (k < 500.0 ? "Middle" : "Stiffest");
  return "Plant" + std::to_string(static_cast<int>(std::lround(plant_latency_s * 1e3))) + "msDesign" +
         std::to_string(static_cast<int>(std::lround(design_latency_s * 1e3))) + "ms" + stiffness;
}

// latency_grid_test.cpp's grid (each design for its own latency) and its default design (1 ms)
// against 0 and 2 ms; 22 and 1070 N m/rad are the travel's ends, clamped to what the table allows.
INSTANTIATE_TEST_SUITE_P(Grid, PerturbedLatencyGridTest,
                         ::testing::Values(std::make_tuple(0.0, 0.0, 22.0), std::make_tuple(0.0, 0.0, 150.0),
                                           std::make_tuple(0.0, 0.0, 1070.0), std::make_tuple(0.001, 0.001, 22.0),
                                           std::make_tuple(0.001, 0.001, 150.0), std::make_tuple(0.001, 0.001, 1070.0),
                                           std::make_tuple(0.002, 0.002, 22.0), std::make_tuple(0.002, 0.002, 150.0),
                                           std::make_tuple(0.002, 0.002, 1070.0), std::make_tuple(0.003, 0.003, 22.0),
                                           std::make_tuple(0.003, 0.003, 150.0), std::make_tuple(0.003, 0.003, 1070.0)),
                         CellName);
INSTANTIATE_TEST_SUITE_P(DefaultDesign, PerturbedLatencyGridTest,
                         ::testing::Combine(::testing::Values(0.0, 0.002), ::testing::Values(0.001),
                                            ::testing::Values(22.0, 150.0, 1070.0)),
                         CellName);

// ---------------------------------------------------------------- why the calibration matters
struct Achieved {
  double k_true = 0.0;   // the plant's true stiffness at rest
  double k_table = 0.0;  // the controller's (its table's) at the same point
  std::uint32_t faults = 0;
};

Achieved AchievedStiffness(RigSetup setup, double k_command) {
  const auto rig = MakeRig(setup);
  rig->EnableAt(k_command);
  rig->Run(0.3);
  return {rig->truth().k_Nm_per_rad, rig->status().k_Nm_per_rad, rig->status().faults};
}

TEST(PerturbedSpringTest, TheIdentifiedTableAchievesTheCommandedStiffnessWhereTheNominalDoesNot) {
  // Inside every table's range (identified: about 24..1210 N m/rad; nominal: 22..1070).
  const double commands[] = {30.0, 100.0, 300.0, 900.0};
  double worst[3] = {0.0, 0.0, 0.0};
  for (const double k : commands) {
    const RigSetup setups[3] = {RigSetup::kNominal, RigSetup::kIdentified, RigSetup::kNominalTable};
    double error[3];
    for (int i = 0; i < 3; ++i) {
      const Achieved a = AchievedStiffness(setups[i], k);
      error[i] = a.k_true / k - 1.0;
      worst[i] = std::fmax(worst[i], std::fabs(error[i]));
      std::printf("k commanded %6.1f N m/rad, %-34s true k %7.2f (%+6.2f %%), table's k %7.2f, faults 0x%x\n", k,
                  Name(setups[i]), a.k_true, 100.0 * error[i], a.k_table, a.faults);
      EXPECT_EQ(a.faults, 0u) << Name(setups[i]);
    }
    EXPECT_LE(std::fabs(error[1]), 0.02) << "identified table at " << k << " N m/rad";
    EXPECT_GT(std::fabs(error[2]), 0.02) << "nominal table at " << k << " N m/rad";
  }
  std::printf("largest |achieved k / commanded - 1|: nominal rig %.2f %%, identified %.2f %%, nominal table %.2f %%\n",
              100.0 * worst[0], 100.0 * worst[1], 100.0 * worst[2]);
  RecordProperty("identified_k_error_permille", static_cast<int>(std::lround(worst[1] * 1e3)));
  RecordProperty("nominal_table_k_error_permille", static_cast<int>(std::lround(worst[2] * 1e3)));
}

// The check is armed on the identified table and judges it: under a steady load (|T| well above
// stiffness_min_torque_Nm, the deflection some tens of motor 1's encoder counts) its ratio stays
// inside the margin. The nominal table on the same plant, with the check armed
// (stiffness_check_nominal_table 1), latches stiffness_mismatch, and it is the first fault.
struct Loaded {
  int judged_cycles = 0;
  double ratio = 1.0;
  double worst_ratio_error = 0.0;  // largest |ratio - 1| while no fault was latched
  std::uint32_t first_faults = 0;  // the faults of the first cycle that had any
  std::uint32_t faults = 0;
};

Loaded UnderLoad(RigSetup setup, double k_command, double torque_Nm, bool arm_nominal = false) {
  ActuatorConfig actuator = testing::DefaultActuator();
  std::unique_ptr<ClosedLoopRig> rig;
  if (arm_nominal) {
    actuator.control.stiffness_check_nominal_table = 1;
    rig = std::make_unique<ClosedLoopRig>(actuator, PerturbedSim(testing::NoisySimConfig()));
  } else {
    rig = MakeRig(setup, actuator);
  }
  rig->EnableAt(k_command);
  rig->Push(torque_Nm);
  Loaded l;
  for (int i = 0; i < ClosedLoopRig::Cycles(1.0); ++i) {
    rig->Tick();
    if (rig->status().faults != 0 && l.first_faults == 0) l.first_faults = rig->status().faults;
    if (rig->status().stiffness_judged) ++l.judged_cycles;
    if (rig->status().faults == 0) {
      l.worst_ratio_error = std::fmax(l.worst_ratio_error, std::fabs(rig->status().stiffness_ratio - 1.0));
    }
  }
  l.ratio = rig->status().stiffness_ratio;
  l.faults = rig->status().faults;
  return l;
}

TEST(PerturbedSpringTest, TheArmedCheckHoldsTheIdentifiedTableUnderLoadAndCatchesTheNominal) {
  // About 30 mrad and 11 mrad of deflection: 80 and 30 counts of motor 1's encoder.
  const double loads[][2] = {{100.0, 3.0}, {900.0, 10.0}};
  for (const auto& load : loads) {
    const double k = load[0], torque = load[1];
    const Loaded ref = UnderLoad(RigSetup::kNominal, k, torque);
    const Loaded id = UnderLoad(RigSetup::kIdentified, k, torque);
    const Loaded nom = UnderLoad(RigSetup::kNominalTable, k, torque, true);
    std::printf("%4.1f N m on the link at k %5.0f: nominal rig judged %d cycles, ratio %.4f (worst %.4f), faults 0x%x; "
                "identified table judged %d, ratio %.4f (worst %.4f), faults 0x%x; nominal table (check armed) "
                "judged %d, ratio %.4f, first faults 0x%x\n",
                torque, k, ref.judged_cycles, ref.ratio, ref.worst_ratio_error, ref.faults, id.judged_cycles, id.ratio,
                id.worst_ratio_error, id.faults, nom.judged_cycles, nom.ratio, nom.first_faults);
    EXPECT_EQ(ref.faults, 0u);
    EXPECT_GT(id.judged_cycles, 500);
    EXPECT_EQ(id.faults, 0u);
    EXPECT_EQ(nom.first_faults, static_cast<std::uint32_t>(kFaultStiffnessMismatch));
  }
}

}  // namespace
}  // namespace vsa
