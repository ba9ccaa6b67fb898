// SPDX-License-Identifier: Apache-2.0
// A plant spring that is not the nominal one (spring.truth_*): the draws, what they do to the
// truth, and the config's refusals.
#include "vsa/sim/spring_truth.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "vsa/sim/elastica_spring_model.h"
#include "vsa/sim/plant_config_file.h"
#include "vsa/sim/plant_spring_factory.h"
#include "vsa/sim/small_deflection_spring.h"
#include "vsa/sim/tabulated_spring.h"
#include "vsa/testing/config_text.h"

namespace vsa::sim {
namespace {

constexpr const char* kDefaultFile = "config/sim_plant.yaml";
constexpr const char* kPerturbedFile = "config/sim_plant_perturbed.yaml";

SpringSimConfig Drawn(int seed, double eh3, double leaf, double offset_m) {
  SpringSimConfig spring;
  spring.truth_seed = seed;
  spring.truth_eh3_spread = eh3;
  spring.truth_leaf_spread = leaf;
  spring.truth_roller_offset_m = offset_m;
  return spring;
}

SpringTruthPerturbation Pure(double factor, double offset_m = 0.0) {
  SpringTruthPerturbation truth;
  truth.eh3_factor = factor;
  truth.roller_offset_m = offset_m;
  return truth;
}

// (delta, x_r) inside and past the table's reach, both signs, at both ends of the travel.
std::vector<std::pair<double, double>> SamplePoints() {
  std::vector<std::pair<double, double>> points;
  for (double x : {0.015, 0.0213, 0.035, 0.0487, 0.055}) {
    const double reach = 0.02 * (x / 0.015) * (x / 0.015);  // about the stress limit at x
    for (double u : {-1.7, -0.9, -0.31, 0.0, 0.013, 0.5, 0.97, 2.5}) points.emplace_back(u * reach, x);
  }
  return points;
}

class SpringTruthTest : public ::testing::Test {
 protected:
  void RequireElastica() {
    if (!ElasticaAvailable()) GTEST_SKIP() << "this build has no elastica model (sim_plant/spring)";
  }
  std::unique_ptr<PlantSpring> Make(const SpringSimConfig& spring, const SpringTruthPerturbation& truth) {
    std::string error;
    auto dut = MakePlantSpring(actuator_, spring, truth, &error);
    EXPECT_NE(dut, nullptr) << error;
    return dut;
  }
  PlantSimConfigLoad Parse(const std::string& text) { return ParsePlantSimConfig(text, "bad.yaml", actuator_); }
  // Expects `from` -> `to` in the shipped file refused at its line, naming `field` and `what`.
  void ExpectRefused(const std::string& from, const std::string& to, const std::string& field,
                     const std::string& what) {
    const std::string text = testing::ReplaceOnce(testing::SourceText(kDefaultFile), from, to);
    const PlantSimConfigLoad dut = Parse(text);
    EXPECT_FALSE(dut.ok) << to;
    const std::string prefix = "bad.yaml:" + std::to_string(testing::LineOf(text, to)) + ": " + field + ": ";
    EXPECT_EQ(dut.error.rfind(prefix, 0), 0u) << dut.error << "\n expected prefix: " << prefix;
    EXPECT_NE(dut.error.find(what), std::string::npos) << dut.error;
  }

  ActuatorConfig actuator_;
  SpringParams params_ = SpringParamsFromConfig(actuator_);
};

TEST_F(SpringTruthTest, SeedZeroIsTodaysElasticaTableBitForBit) {
  RequireElastica();
  // Today's truth, written out as plant_spring_factory.cpp built it before spring.truth_*.
  const SpringSimConfig spring;  // truth_seed 0
  const ElasticaSpringModel elastica(params_);
  const SpringGrid grid = SpringGrid::ForSpring(params_, spring.table_x_r_points, spring.table_delta_points,
                                                spring.table_delta_range);
  auto law = [&elastica](double delta_rad, double x_r_m) {
    const SpringState s = elastica.EvaluateUnlimited(delta_rad, x_r_m);
    return SpringSample{s.valid, PlantSpringForces{s.tau_Nm, s.k_Nm_per_rad, s.F_ax_N, s.phi_rad, s.F_leaf_N}};
  };
  std::string error;
  const auto before = TabulatedSpring::Build(grid, law, "elastica_table", &error);
  ASSERT_NE(before, nullptr) << error;
  // Even with spreads set: seed 0 draws nothing.
  const auto now = MakePlantSpring(actuator_, Drawn(0, 0.2, 0.05, 0.0005), &error);
  ASSERT_NE(now, nullptr) << error;
  for (const auto& [delta, x] : SamplePoints()) {
    const PlantSpringForces a = before->Evaluate(delta, x);
    const PlantSpringForces b = now->Evaluate(delta, x);
    EXPECT_EQ(a.tau_Nm, b.tau_Nm) << delta << " " << x;
    EXPECT_EQ(a.k_Nm_per_rad, b.k_Nm_per_rad) << delta << " " << x;
    EXPECT_EQ(a.F_ax_N, b.F_ax_N) << delta << " " << x;
    EXPECT_EQ(a.phi_rad, b.phi_rad) << delta << " " << x;
    EXPECT_EQ(a.F_leaf_N, b.F_leaf_N) << delta << " " << x;
  }
}

TEST_F(SpringTruthTest, SeedZeroIsTheClosedFormLawItself) {
  SpringSimConfig spring = Drawn(0, 0.2, 0.05, 0.0005);
  spring.model = static_cast<int>(SpringTruth::kSmallDeflection);
  std::string error;
  const auto dut = MakePlantSpring(actuator_, spring, &error);
  ASSERT_NE(dut, nullptr) << error;
  ASSERT_NE(dynamic_cast<const SmallDeflectionSpring*>(dut.get()), nullptr);
  const SmallDeflectionSpring small(params_);
  for (const auto& [delta, x] : SamplePoints()) {
    EXPECT_EQ(dut->Evaluate(delta, x).tau_Nm, small.Evaluate(delta, x).tau_Nm);
    EXPECT_EQ(dut->Evaluate(delta, x).k_Nm_per_rad, small.Evaluate(delta, x).k_Nm_per_rad);
  }
}

TEST_F(SpringTruthTest, APureEh3FactorScalesTAndKByIt) {
  RequireElastica();
  const SpringSimConfig spring;
  const auto nominal = Make(spring, Pure(1.0));
  for (double f : {0.8, 0.93, 1.2}) {
    const auto dut = Make(spring, Pure(f));
    ASSERT_NE(dut, nullptr);
    for (const auto& [delta, x] : SamplePoints()) {
      const PlantSpringForces n = nominal->Evaluate(delta, x);
      const PlantSpringForces d = dut->Evaluate(delta, x);
      // The table's nodes are scaled by f and its interpolation is linear in them: round-off only.
      EXPECT_NEAR(d.tau_Nm, f * n.tau_Nm, 1e-12 * std::fabs(f * n.tau_Nm)) << f << " " << delta << " " << x;
      EXPECT_NEAR(d.k_Nm_per_rad, f * n.k_Nm_per_rad, 1e-12 * f * n.k_Nm_per_rad) << f << " " << delta << " " << x;
      EXPECT_NEAR(d.F_ax_N, f * n.F_ax_N, 1e-12 * f * n.F_ax_N + 1e-300) << f;
      EXPECT_EQ(d.phi_rad, n.phi_rad) << f;  // the leaves' shape does not depend on E I
    }
  }
}

TEST_F(SpringTruthTest, ThePureFactorHoldsForTheClosedFormToo) {
  SpringSimConfig spring;
  spring.model = static_cast<int>(SpringTruth::kSmallDeflection);
  const SmallDeflectionSpring small(params_);
  const auto dut = Make(spring, Pure(1.15));
  for (const auto& [delta, x] : SamplePoints()) {
    EXPECT_NEAR(dut->Evaluate(delta, x).tau_Nm, 1.15 * small.Evaluate(delta, x).tau_Nm,
                1e-12 * std::fabs(small.Evaluate(delta, x).tau_Nm));
    EXPECT_NEAR(dut->Evaluate(delta, x).k_Nm_per_rad, 1.15 * small.Evaluate(delta, x).k_Nm_per_rad,
                1e-12 * small.Evaluate(delta, x).k_Nm_per_rad);
  }
}

TEST_F(SpringTruthTest, LeavesAllAlikeAreThePureFactor) {
  RequireElastica();
  const SpringSimConfig spring;
  SpringTruthPerturbation alike = Pure(1.1);
  alike.leaf_factors.assign(static_cast<std::size_t>(params_.n_leaves), 1.1);
  EXPECT_NEAR(alike.StiffnessFactor(), 1.1, 1e-15);
  const auto a = Make(spring, alike);
  const auto b = Make(spring, Pure(1.1));
  for (const auto& [delta, x] : SamplePoints()) {
    EXPECT_NEAR(a->Evaluate(delta, x).tau_Nm, b->Evaluate(delta, x).tau_Nm, 1e-14 * std::fabs(b->Evaluate(delta, x).tau_Nm));
    EXPECT_NEAR(a->Evaluate(delta, x).k_Nm_per_rad, b->Evaluate(delta, x).k_Nm_per_rad,
                1e-14 * b->Evaluate(delta, x).k_Nm_per_rad);
  }
  // And a seeded draw without leaf spread: every leaf exactly at the drawn factor.
  const SpringTruthPerturbation drawn = DrawSpringTruth(Drawn(4, 0.2, 0.0, 0.0), params_.n_leaves);
  ASSERT_EQ(drawn.leaf_factors.size(), static_cast<std::size_t>(params_.n_leaves));
  for (double f : drawn.leaf_factors) EXPECT_EQ(f, drawn.eh3_factor);
}

// The claim the mean rests on: the leaves take the same y at the same x_r, the elastica's shape is
// fixed by y / x_r alone, so the sum of per-leaf torques (each leaf its own E) is the mean factor
// times the nominal torque. Checked on the elastica itself, leaf by leaf.
TEST_F(SpringTruthTest, PerLeafTorquesSumToTheMeanFactor) {
  RequireElastica();
  const std::vector<double> leaves = {0.83, 1.12, 0.97, 1.05, 1.19, 0.88, 1.01, 0.94};
  ASSERT_EQ(leaves.size(), static_cast<std::size_t>(params_.n_leaves));
  SpringTruthPerturbation truth = Pure(1.0);
  truth.leaf_factors = leaves;
  const double mean = truth.StiffnessFactor();
  const ElasticaSpringModel all(params_);
  for (double x : {0.015, 0.035, 0.055}) {
    for (double delta : {0.004, -0.05, 0.2 * (x / 0.015) * (x / 0.015) * 0.05}) {
      double T = 0.0, k = 0.0, F_ax = 0.0;
      for (double f : leaves) {
        SpringParams one = params_;
        one.n_leaves = 1;
        one.E_Pa = params_.E_Pa * f;
        const SpringState s = ElasticaSpringModel(one).EvaluateUnlimited(delta, x);
        ASSERT_TRUE(s.valid);
        T += s.tau_Nm;
        k += s.k_Nm_per_rad;
        F_ax += s.F_ax_N;
      }
      const SpringState n = all.EvaluateUnlimited(delta, x);
      EXPECT_NEAR(T, mean * n.tau_Nm, 1e-12 * std::fabs(T)) << x << " " << delta;
      EXPECT_NEAR(k, mean * n.k_Nm_per_rad, 1e-12 * k) << x << " " << delta;
      EXPECT_NEAR(F_ax, mean * n.F_ax_N, 1e-12 * F_ax) << x << " " << delta;
    }
  }
}

TEST_F(SpringTruthTest, TheOffsetShiftsWhereTheTruthIsEvaluated) {
  // Closed form: exactly the law at x_r + offset.
  SpringSimConfig small_config;
  small_config.model = static_cast<int>(SpringTruth::kSmallDeflection);
  const SmallDeflectionSpring small(params_);
  const auto shifted_small = Make(small_config, Pure(1.0, 0.0005));
  for (const auto& [delta, x] : SamplePoints()) {
    EXPECT_EQ(shifted_small->Evaluate(delta, x).tau_Nm, small.Evaluate(delta, x + 0.0005).tau_Nm);
    EXPECT_EQ(shifted_small->Evaluate(delta, x).k_Nm_per_rad, small.Evaluate(delta, x + 0.0005).k_Nm_per_rad);
  }
  if (!ElasticaAvailable()) return;
  // The elastica table: the elastica at x_r + offset within the table's accuracy (4e-5 in T, 2e-4
  // in k), and far from the unshifted spring (k goes as x_r^-3: 0.5 mm is 10 % at 15 mm).
  const ElasticaSpringModel elastica(params_);
  const SpringSimConfig spring;
  const auto nominal = Make(spring, Pure(1.0));
  for (double offset : {-0.0005, 0.0005, 0.002}) {
    const auto dut = Make(spring, Pure(1.0, offset));
    for (double x : {0.015, 0.0213, 0.035, 0.0487, 0.055}) {
      const double delta = 0.5 * elastica.StressLimitedDelta(x + offset);
      const SpringState e = elastica.EvaluateUnlimited(delta, x + offset);
      ASSERT_TRUE(e.valid);
      EXPECT_NEAR(dut->Evaluate(delta, x).tau_Nm, e.tau_Nm, 1e-4 * e.tau_Nm) << offset << " " << x;
      EXPECT_NEAR(dut->Evaluate(delta, x).k_Nm_per_rad, e.k_Nm_per_rad, 5e-4 * e.k_Nm_per_rad) << offset << " " << x;
      const double k_ratio = dut->Evaluate(0.0, x).k_Nm_per_rad / nominal->Evaluate(0.0, x).k_Nm_per_rad;
      const double expected = std::pow(x / (x + offset), 3.0);  // small-deflection k ~ x_r^-3 at delta = 0
      EXPECT_NEAR(k_ratio, expected, 3e-3) << offset << " " << x;
    }
  }
}

TEST_F(SpringTruthTest, DrawsAreReproduciblePerSeedAndWithinTheirBounds) {
  const SpringSimConfig spring = Drawn(3, 0.2, 0.05, 0.0005);
  const SpringTruthPerturbation a = DrawSpringTruth(spring, 8);
  const SpringTruthPerturbation b = DrawSpringTruth(spring, 8);
  EXPECT_EQ(a.eh3_factor, b.eh3_factor);
  EXPECT_EQ(a.leaf_factors, b.leaf_factors);
  EXPECT_EQ(a.roller_offset_m, b.roller_offset_m);
  EXPECT_FALSE(a.Nominal());
  const SpringTruthPerturbation other = DrawSpringTruth(Drawn(4, 0.2, 0.05, 0.0005), 8);
  EXPECT_NE(a.eh3_factor, other.eh3_factor);
  EXPECT_NE(a.roller_offset_m, other.roller_offset_m);
  double lowest = 2.0, highest = 0.0;
  for (int seed = 1; seed <= 500; ++seed) {
    const SpringTruthPerturbation d = DrawSpringTruth(Drawn(seed, 0.2, 0.05, 0.0005), 8);
    ASSERT_EQ(d.leaf_factors.size(), 8u);
    EXPECT_LE(std::fabs(d.eh3_factor - 1.0), 0.2 + 1e-15) << seed;
    for (double f : d.leaf_factors) {
      EXPECT_GE(f, d.eh3_factor * (1.0 - 0.05) * (1.0 - 1e-15)) << seed;
      EXPECT_LE(f, d.eh3_factor * (1.0 + 0.05) * (1.0 + 1e-15)) << seed;
    }
    EXPECT_LE(std::fabs(d.roller_offset_m), 0.0005) << seed;
    lowest = std::fmin(lowest, d.eh3_factor);
    highest = std::fmax(highest, d.eh3_factor);
  }
  // Uniform over the whole band, not a corner of it.
  EXPECT_LT(lowest, 0.81);
  EXPECT_GT(highest, 1.19);
  // Seed 0: nominal whatever the spreads.
  const SpringTruthPerturbation zero = DrawSpringTruth(Drawn(0, 0.2, 0.05, 0.0005), 8);
  EXPECT_TRUE(zero.Nominal());
  EXPECT_TRUE(zero.leaf_factors.empty());
  EXPECT_EQ(zero.StiffnessFactor(), 1.0);
}

TEST_F(SpringTruthTest, TheTruthIsDescribedWithItsDraws) {
  const SpringSimConfig spring = Drawn(3, 0.2, 0.05, 0.0005);
  const SpringTruthPerturbation truth = DrawSpringTruth(spring, 8);
  const std::string text = DescribeSpringTruth(spring, truth);
  std::ostringstream factor;
  factor.precision(6);
  factor << std::fixed << truth.StiffnessFactor();
  EXPECT_NE(text.find("seed 3"), std::string::npos) << text;
  EXPECT_NE(text.find("stiffness x" + factor.str()), std::string::npos) << text;
  EXPECT_NE(text.find("roller offset"), std::string::npos) << text;
  EXPECT_EQ(DescribeSpringTruth(SpringSimConfig{}, DrawSpringTruth(SpringSimConfig{}, 8)),
            "spring truth: nominal (spring.truth_seed 0)");
}

TEST_F(SpringTruthTest, AGivenTruthOutsideItsBoundsIsRefused) {
  std::string error;
  EXPECT_EQ(MakePlantSpring(actuator_, SpringSimConfig{}, Pure(0.0), &error), nullptr);
  EXPECT_NE(error.find("factor"), std::string::npos) << error;
  EXPECT_EQ(MakePlantSpring(actuator_, SpringSimConfig{}, Pure(1.0, 0.003), &error), nullptr);
  EXPECT_NE(error.find("[-0.002, 0.002] m"), std::string::npos) << error;
}

TEST_F(SpringTruthTest, ShippedFilesLoad) {
  const PlantSimConfigLoad nominal = LoadPlantSimConfig(testing::SourcePath(kDefaultFile), actuator_);
  ASSERT_TRUE(nominal.ok) << nominal.error;
  EXPECT_EQ(nominal.config.spring.truth_seed, 0);  // every test, the golden replay and the demo: nominal
  const PlantSimConfigLoad perturbed = LoadPlantSimConfig(testing::SourcePath(kPerturbedFile), actuator_);
  ASSERT_TRUE(perturbed.ok) << perturbed.error;
  EXPECT_EQ(perturbed.config.spring.truth_seed, 3);
  EXPECT_EQ(perturbed.config.spring.truth_eh3_spread, 0.2);
  EXPECT_EQ(perturbed.config.spring.truth_leaf_spread, 0.05);
  EXPECT_EQ(perturbed.config.spring.truth_roller_offset_m, 0.0005);
}

// The perturbed copy differs from the shipped file only in spring.truth_* (and comments).
TEST_F(SpringTruthTest, PerturbedFileIsACopyBesidesTheTruthKeys) {
  auto kept = [](const std::string& text) {
    std::istringstream in(text);
    std::string line, out;
    while (std::getline(in, line)) {
      const auto first = line.find_first_not_of(' ');
      if (first == std::string::npos || line[first] == '#' || line.find("truth_") != std::string::npos) continue;
      out += line + "\n";
    }
    return out;
  };
  EXPECT_EQ(kept(testing::SourceText(kPerturbedFile)), kept(testing::SourceText(kDefaultFile)));
}

TEST_F(SpringTruthTest, BadValuesAreRefusedNamingTheKeyAndTheRange) {
  ExpectRefused("truth_eh3_spread: 0.0 ", "truth_eh3_spread: -0.1 ", "spring.truth_eh3_spread", "must be in [0, 1)");
  ExpectRefused("truth_eh3_spread: 0.0 ", "truth_eh3_spread: 1.0 ", "spring.truth_eh3_spread", "must be in [0, 1)");
  ExpectRefused("truth_leaf_spread: 0.0 ", "truth_leaf_spread: -0.01 ", "spring.truth_leaf_spread",
                "must be in [0, 1)");
  ExpectRefused("truth_leaf_spread: 0.0 ", "truth_leaf_spread: 1.5 ", "spring.truth_leaf_spread", "must be in [0, 1)");
  ExpectRefused("truth_roller_offset_m: 0.0 ", "truth_roller_offset_m: 0.0025 ", "spring.truth_roller_offset_m",
                "must be in [0, 0.002] m");
  ExpectRefused("truth_roller_offset_m: 0.0 ", "truth_roller_offset_m: -0.0001 ", "spring.truth_roller_offset_m",
                "must be in [0, 0.002] m");
  ExpectRefused("truth_seed: 0 ", "truth_seed: -1 ", "spring.truth_seed", "must be a number >= 0, got -1");
  ExpectRefused("truth_seed: 0 ", "truth_seed: 1.5 ", "spring.truth_seed", "whole number");
  ExpectRefused("leaf_break_s: 0.0 ", "leaf_break_s: -1.0 ", "spring.leaf_break_s", "must be a finite number >= 0");
  ExpectRefused("leaf_break_count: 1 ", "leaf_break_count: 9 ", "spring.leaf_break_count",
                "must be a whole number in [1, spring.n_leaves");
  ExpectRefused("leaf_break_count: 1 ", "leaf_break_count: 0 ", "spring.leaf_break_count", "must be an integer >= 1");
  ExpectRefused("leaf_break_count: 1 ", "leaf_break_count: 1.5 ", "spring.leaf_break_count", "must be an integer >= 1");
}

TEST_F(SpringTruthTest, AnOffsetThatWouldPushTheRollerOffTheLeafIsRefused) {
  ActuatorConfig near_end;
  near_end.spring.x_r_max_m = 0.0595;  // 0.5 mm from the leaf's end
  PlantSimConfig sim;
  sim.spring = Drawn(1, 0.0, 0.0, 0.001);
  const ConfigError e = CheckPlantSimConfig(sim, near_end);
  ASSERT_FALSE(e.ok());
  EXPECT_STREQ(e.field, "spring.truth_roller_offset_m");
  EXPECT_NE(std::string(e.message).find("spring.x_r_max_m + this < spring.length_m"), std::string::npos) << e.message;
  sim.spring.truth_roller_offset_m = 0.0004;
  EXPECT_TRUE(CheckPlantSimConfig(sim, near_end).ok());
}

TEST_F(SpringTruthTest, TheTruthKeysAreRequired) {
  const std::string text = testing::ReplaceOnce(testing::SourceText(kDefaultFile), "  truth_leaf_spread: 0.0 ", "  # ");
  const PlantSimConfigLoad dut = Parse(text);
  EXPECT_FALSE(dut.ok);
  EXPECT_NE(dut.error.find("spring.truth_leaf_spread: missing (required)"), std::string::npos) << dut.error;
}

}  // namespace
}  // namespace vsa::sim
