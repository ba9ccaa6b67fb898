// SPDX-License-Identifier: Apache-2.0
#include "vsa/sim/plant_config_file.h"

#include <gtest/gtest.h>

#include <string>

#include "vsa/config_yaml/yaml_config.h"
#include "vsa/testing/config_text.h"

namespace vsa::sim {
namespace {

constexpr const char* kDefaultFile = "config/sim_plant.yaml";

std::string DefaultPath() { return testing::SourcePath(kDefaultFile); }
std::string DefaultText() { return testing::SourceText(kDefaultFile); }
// The default file with `from` (which must occur exactly once) replaced.
std::string With(const std::string& from, const std::string& to) {
  return testing::ReplaceOnce(DefaultText(), from, to);
}
using testing::LineOf;

class PlantConfigFileTest : public ::testing::Test {
 protected:
  PlantSimConfigLoad Parse(const std::string& text) { return ParsePlantSimConfig(text, "bad.yaml", actuator_); }
  // Expects a refusal at `line` naming `field`, whose message contains `what`.
  void ExpectRefused(const std::string& text, int line, const std::string& field, const std::string& what) {
    const PlantSimConfigLoad dut = Parse(text);
    EXPECT_FALSE(dut.ok);
    const std::string prefix = "bad.yaml:" + std::to_string(line) + ": " + field + ": ";
    EXPECT_EQ(dut.error.rfind(prefix, 0), 0u) << dut.error << "\n expected prefix: " << prefix;
    EXPECT_NE(dut.error.find(what), std::string::npos) << dut.error;
  }

  ActuatorConfig actuator_;
};

TEST_F(PlantConfigFileTest, DefaultFileLoads) {
  const PlantSimConfigLoad dut = LoadPlantSimConfig(DefaultPath(), actuator_);
  ASSERT_TRUE(dut.ok) << dut.error;
  const PlantSimConfig defaults;
  EXPECT_EQ(dut.config.integrator.substep_hz, 10000.0);
  EXPECT_EQ(dut.config.drives.lag_s, defaults.drives.lag_s);
  EXPECT_EQ(dut.config.sensors.seed, 1);
  EXPECT_EQ(dut.config.sensors.motor2_encoder_absolute, 0);  // the shipped plant: incremental, homed at start-up
  EXPECT_EQ(dut.config.sensors.encoder_offset_seed, 1);
  EXPECT_EQ(dut.config.spring.model, static_cast<int>(SpringTruth::kElasticaTable));
  EXPECT_EQ(dut.config.mechanism.roller_stop_stiffness_N_per_m, defaults.mechanism.roller_stop_stiffness_N_per_m);
  EXPECT_EQ(dut.config.initial.x_r_m, 0.035);
  EXPECT_EQ(dut.config.initial.x_r_seed, 0);
  EXPECT_EQ(dut.config.environment.kind, static_cast<int>(EnvironmentKind::kFree));
  EXPECT_EQ(dut.config.environment.wall.direction, 1.0);
  ASSERT_EQ(dut.config.environment.torque_profile.point_count, 4);
  EXPECT_EQ(dut.config.environment.torque_profile.points[2].t_s, 0.6);
  EXPECT_EQ(dut.config.environment.torque_profile.points[2].torque_Nm, 1.0);
}

TEST_F(PlantConfigFileTest, MissingFileIsNamed) {
  const PlantSimConfigLoad dut = LoadPlantSimConfig("/nonexistent/sim.yaml", actuator_);
  EXPECT_FALSE(dut.ok);
  EXPECT_NE(dut.error.find("/nonexistent/sim.yaml: cannot open"), std::string::npos) << dut.error;
}

TEST_F(PlantConfigFileTest, MissingKeyIsNamed) {
  const std::string text = With("  position_noise_counts: 0.0 ", "  ");
  const PlantSimConfigLoad dut = Parse(text);
  EXPECT_FALSE(dut.ok);
  EXPECT_NE(dut.error.find("sensors.position_noise_counts: missing (required)"), std::string::npos) << dut.error;
}

TEST_F(PlantConfigFileTest, UnknownKeyIsRefusedAtItsLine) {
  const std::string text = With("  seed: 1 ", "  seed: 1\n  sead: 2 ");
  ExpectRefused(text, LineOf(text, "sead"), "sensors.sead", "unknown field (known here: seed,");
}

TEST_F(PlantConfigFileTest, FieldRuleIsEnforced) {
  const std::string text = With("substep_hz: 10000.0", "substep_hz: -5");
  ExpectRefused(text, LineOf(text, "substep_hz"), "integrator.substep_hz", "must be a number > 0, got -5");
}

TEST_F(PlantConfigFileTest, UnknownEnvironmentKindIsRefused) {
  const std::string text = With("  kind: 1 ", "  kind: 4 ");
  ExpectRefused(text, LineOf(text, "kind: 4"), "environment.kind", "1 (free link), 2 (wall) or 3 (torque profile)");
}

TEST_F(PlantConfigFileTest, FractionalSeedIsRefused) {
  const std::string text = With("  seed: 1 ", "  seed: 1.5 ");
  ExpectRefused(text, LineOf(text, "  seed:"), "sensors.seed", "an integer >= 1");
}

TEST_F(PlantConfigFileTest, LatencyMustBeWholeSubsteps) {
  const std::string text = With("feedback_latency_s: 0.0 ", "feedback_latency_s: 0.00015 ");
  ExpectRefused(text, LineOf(text, "feedback_latency_s"), "sensors.feedback_latency_s", "whole number of substeps");
  const std::string long_text = With("feedback_latency_s: 0.0 ", "feedback_latency_s: 0.1 ");
  ExpectRefused(long_text, LineOf(long_text, "feedback_latency_s"), "sensors.feedback_latency_s", "at most 512");
}

TEST_F(PlantConfigFileTest, UnknownSpringModelIsRefused) {
  const std::string text = With("  model: 1 ", "  model: 3 ");
  ExpectRefused(text, LineOf(text, "model: 3"), "spring.model", "1 (elastica table");
}

TEST_F(PlantConfigFileTest, TooStiffAStopIsRefused) {
  const std::string text = With("roller_stop_stiffness_N_per_m: 1.0e8", "roller_stop_stiffness_N_per_m: 1.0e11");
  ExpectRefused(text, LineOf(text, "roller_stop_stiffness"), "mechanism.roller_stop_stiffness_N_per_m",
                "too stiff for the integrator");
}

TEST_F(PlantConfigFileTest, InitialRollerOutsideTravelIsRefused) {
  const std::string text = With("  x_r_m: 0.035", "  x_r_m: 0.058");
  ExpectRefused(text, LineOf(text, "x_r_m: 0.058"), "initial.x_r_m", "roller travel");
}

TEST_F(PlantConfigFileTest, Motor2EncoderIsAbsoluteOrIncremental) {
  const PlantSimConfigLoad absolute = Parse(With("motor2_encoder_absolute: 0 ", "motor2_encoder_absolute: 1 "));
  ASSERT_TRUE(absolute.ok) << absolute.error;
  EXPECT_EQ(absolute.config.sensors.motor2_encoder_absolute, 1);
  const std::string two = With("motor2_encoder_absolute: 0 ", "motor2_encoder_absolute: 2 ");
  ExpectRefused(two, LineOf(two, "motor2_encoder_absolute"), "sensors.motor2_encoder_absolute",
                "must be 1 (absolute: in the ball screw's frame) or 0 (incremental");
  for (const char* bad : {"0.5", "1.5"}) {  // the reader refuses a fraction for an int, never truncates it
    const std::string text = With("motor2_encoder_absolute: 0 ", std::string("motor2_encoder_absolute: ") + bad + " ");
    ExpectRefused(text, LineOf(text, "motor2_encoder_absolute"), "sensors.motor2_encoder_absolute",
                  "must be a whole number");
  }
  const std::string huge = With("motor2_encoder_absolute: 0 ", "motor2_encoder_absolute: 3.0e9 ");
  ExpectRefused(huge, LineOf(huge, "motor2_encoder_absolute"), "sensors.motor2_encoder_absolute", "at most");
  const std::string negative = With("motor2_encoder_absolute: 0 ", "motor2_encoder_absolute: -1 ");
  ExpectRefused(negative, LineOf(negative, "motor2_encoder_absolute"), "sensors.motor2_encoder_absolute",
                "must be a number >= 0, got -1");
  const std::string missing = With("  motor2_encoder_absolute: 0 ", "  ");
  const PlantSimConfigLoad dut = Parse(missing);
  EXPECT_FALSE(dut.ok);
  EXPECT_NE(dut.error.find("sensors.motor2_encoder_absolute: missing (required)"), std::string::npos) << dut.error;
}

TEST_F(PlantConfigFileTest, RollerSeedIsAWholeNumberFromZero) {
  const PlantSimConfigLoad seeded = Parse(With("x_r_seed: 0 ", "x_r_seed: 17 "));
  ASSERT_TRUE(seeded.ok) << seeded.error;
  EXPECT_EQ(seeded.config.initial.x_r_seed, 17);
  const std::string negative = With("x_r_seed: 0 ", "x_r_seed: -1 ");
  ExpectRefused(negative, LineOf(negative, "x_r_seed"), "initial.x_r_seed", "must be a number >= 0, got -1");
  for (const char* bad : {"1.5", "0.25"}) {
    const std::string text = With("x_r_seed: 0 ", std::string("x_r_seed: ") + bad + " ");
    ExpectRefused(text, LineOf(text, "x_r_seed"), "initial.x_r_seed", "must be a whole number");
  }
  const std::string huge = With("x_r_seed: 0 ", "x_r_seed: 3.0e9 ");
  ExpectRefused(huge, LineOf(huge, "x_r_seed"), "initial.x_r_seed", "at most");
  const std::string missing = With("  x_r_seed: 0 ", "  ");
  const PlantSimConfigLoad dut = Parse(missing);
  EXPECT_FALSE(dut.ok);
  EXPECT_NE(dut.error.find("initial.x_r_seed: missing (required)"), std::string::npos) << dut.error;
}

TEST_F(PlantConfigFileTest, TheNewKeysSurviveAWriteAndRead) {
  // Section by section: vsa::ConfigToYaml writes one level of sections.
  SensorSimConfig sensors;
  sensors.motor2_encoder_absolute = 0;
  SensorSimConfig sensors_again;
  std::string error;
  ASSERT_TRUE(ParseYamlConfig(ConfigToYaml(sensors), "sensors.yaml", &sensors_again, &error)) << error;
  EXPECT_EQ(sensors_again.motor2_encoder_absolute, 0);
  InitialStateConfig initial{0.02, 0.0, 0.0, 2147483647};
  InitialStateConfig initial_again;
  ASSERT_TRUE(ParseYamlConfig(ConfigToYaml(initial), "initial.yaml", &initial_again, &error)) << error;
  EXPECT_EQ(initial_again.x_r_seed, 2147483647);
  EXPECT_EQ(initial_again.x_r_m, 0.02);
}

TEST_F(PlantConfigFileTest, WallDirectionMustBeASide) {
  const std::string text = With("direction: 1 ", "direction: 0 ");
  ExpectRefused(text, LineOf(text, "direction: 0"), "environment.wall.direction", "must be 1");
}

TEST_F(PlantConfigFileTest, ProfileTimesMustIncrease) {
  const std::string text = With("point_2: {t_s: 0.6,", "point_2: {t_s: 0.4,");
  ExpectRefused(text, LineOf(text, "point_2"), "environment.torque_profile.point_2.t_s", "increase strictly");
}

TEST_F(PlantConfigFileTest, ProfileCountMustMatchThePoints) {
  const std::string more = With("point_count: 4 ", "point_count: 5 ");
  const PlantSimConfigLoad dut = Parse(more);
  EXPECT_FALSE(dut.ok);
  EXPECT_NE(dut.error.find("environment.torque_profile.point_4: missing (required)"), std::string::npos) << dut.error;
  const std::string fewer = With("point_count: 4 ", "point_count: 3 ");
  ExpectRefused(fewer, LineOf(fewer, "point_3"), "environment.torque_profile.point_3", "unknown field");
}

TEST_F(PlantConfigFileTest, NotYamlIsRefusedWithItsLine) {
  const PlantSimConfigLoad dut = Parse("integrator:\n  substep_hz: [1, 2\n");
  EXPECT_FALSE(dut.ok);
  EXPECT_EQ(dut.error.rfind("bad.yaml:", 0), 0u) << dut.error;
  EXPECT_NE(dut.error.find("not valid YAML"), std::string::npos) << dut.error;
}

TEST_F(PlantConfigFileTest, ADuplicatedKeyIsRefusedWithBothLines) {
  const std::string text = With("  seed: 1 ", "  seed: 1\n  seed: 2 ");
  const int first = LineOf(text, "seed:");
  ExpectRefused(text, first + 1, "sensors.seed", "given twice (first at line " + std::to_string(first) + ")");
}

TEST_F(PlantConfigFileTest, AQuotedNumberIsRefused) {
  const std::string text = With("  seed: 1 ", "  seed: '1' ");
  ExpectRefused(text, LineOf(text, "seed:"), "sensors.seed", "quoted string '1'");
}

}  // namespace
}  // namespace vsa::sim
