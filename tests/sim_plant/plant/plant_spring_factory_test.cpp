// SPDX-License-Identifier: Apache-2.0
#include "vsa/sim/plant_spring_factory.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <sstream>
#include <string>
#include <memory>
#include <vector>

#include "plant_test_util.h"
#include "vsa/sim/plant.h"
#include "vsa/sim/small_deflection_spring.h"
#include "vsa/sim/tabulated_spring.h"

namespace vsa::sim {
namespace {

// A number for RecordProperty, with its digits (std::to_string would print 1e-9 as 0.000000).
std::string Text(double value) {
  std::ostringstream os;
  os.precision(6);
  os << value;
  return os.str();
}

class PlantSpringFactoryTest : public ::testing::Test {
 protected:
  // The elastica table, built once for the whole suite (it takes up to ~1 s).
  static void SetUpTestSuite() {
    if (!ElasticaAvailable()) return;
    const auto start = std::chrono::steady_clock::now();
    std::string error;
    elastica_ = MakePlantSpring(ActuatorConfig{}, SpringSimConfig{}, &error).release();
    build_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    build_error_ = error;
  }
  static void TearDownTestSuite() {
    delete elastica_;
    elastica_ = nullptr;
  }
  void RequireElastica() {
    if (!ElasticaAvailable()) GTEST_SKIP() << "this build has no elastica model (sim_plant/spring)";
    ASSERT_NE(elastica_, nullptr) << build_error_;
    RecordProperty("elastica_table_build_s", Text(build_s_));
  }

  static inline PlantSpring* elastica_ = nullptr;
  static inline double build_s_ = 0.0;
  static inline std::string build_error_;
  ActuatorConfig actuator_;
  SmallDeflectionSpring small_{SpringParamsFromConfig(actuator_)};
};

TEST_F(PlantSpringFactoryTest, SmallDeflectionModelIsTheClosedFormLaw) {
  SpringSimConfig config;
  config.model = static_cast<int>(SpringTruth::kSmallDeflection);
  std::string error;
  const auto dut = MakePlantSpring(actuator_, config, &error);
  ASSERT_NE(dut, nullptr) << error;
  EXPECT_STREQ(dut->Name(), "small_deflection");
  EXPECT_EQ(dut->Evaluate(0.05, 0.03).tau_Nm, small_.Evaluate(0.05, 0.03).tau_Nm);
}

TEST_F(PlantSpringFactoryTest, UnknownModelIsRefused) {
  SpringSimConfig config;
  config.model = 7;
  std::string error;
  EXPECT_EQ(MakePlantSpring(actuator_, config, &error), nullptr);
  EXPECT_NE(error.find("spring.model"), std::string::npos) << error;
}

TEST_F(PlantSpringFactoryTest, WithoutTheElasticaTheTruthIsRefusedWithAReason) {
  if (ElasticaAvailable()) GTEST_SKIP() << "this build has the elastica";
  std::string error;
  EXPECT_EQ(MakePlantSpring(actuator_, SpringSimConfig{}, &error), nullptr);
  EXPECT_NE(error.find("spring.model 2"), std::string::npos) << error;
}

TEST_F(PlantSpringFactoryTest, ElasticaTableAgreesWithTheSmallLawAtSmallDeflection) {
  RequireElastica();
  EXPECT_STREQ(elastica_->Name(), "elastica_table");
  for (double x : {0.015, 0.025, 0.035, 0.045, 0.055}) {
    const double k_small = small_.Evaluate(0.0, x).k_Nm_per_rad;
    EXPECT_NEAR(elastica_->Evaluate(0.0, x).k_Nm_per_rad, k_small, 2e-3 * k_small) << x;
    const double delta = 0.02 * (x / 0.055) * (x / 0.055);  // about 6 % of the stress limit
    const double T_small = small_.Evaluate(delta, x).tau_Nm;
    EXPECT_NEAR(elastica_->Evaluate(delta, x).tau_Nm, T_small, 5e-3 * std::abs(T_small)) << x;
    EXPECT_NEAR(elastica_->Evaluate(-delta, x).tau_Nm, -elastica_->Evaluate(delta, x).tau_Nm, 1e-12) << x;
  }
}

TEST_F(PlantSpringFactoryTest, ElasticaTableKeepsPushingPastTheStressLimit) {
  RequireElastica();
  const auto* table = dynamic_cast<const TabulatedSpring*>(elastica_);
  ASSERT_NE(table, nullptr);
  RecordProperty("continued_nodes", table->continued_nodes());
  for (double x : {0.015, 0.035, 0.055}) {
    const double reach = table->grid().Reach_rad(x);
    double previous = 0.0;
    for (double delta = 0.0; delta <= 3.0 * reach; delta += reach / 50.0) {
      const PlantSpringForces f = elastica_->Evaluate(delta, x);
      ASSERT_TRUE(std::isfinite(f.tau_Nm) && std::isfinite(f.F_ax_N) && std::isfinite(f.k_Nm_per_rad)) << delta;
      ASSERT_GE(f.tau_Nm, previous) << x << " " << delta;  // restoring torque grows with deflection
      ASSERT_GE(f.F_ax_N, 0.0) << x << " " << delta;
      previous = f.tau_Nm;
    }
  }
}

TEST_F(PlantSpringFactoryTest, PlantOnTheElasticaOscillatesAtSqrtKOverJ) {
  RequireElastica();
  ActuatorConfig actuator;
  actuator.motor1.inertia_kgm2 = 1e6;
  actuator.motor2.inertia_kgm2 = 1e6;
  actuator.link.damping_Nms_per_rad = 0.0;
  PlantSimConfig sim = testing::QuietSimConfig();
  Plant dut(actuator, sim, *elastica_);
  for (double x_r : {0.055, 0.015}) {
    ASSERT_TRUE(dut.Reset(InitialStateConfig{x_r, 0.0, 1e-3}).ok());
    std::vector<double> crossings;
    double prev = dut.state().delta_rad;
    for (int i = 0; i < 10000; ++i) {
      dut.Step(1e-4, DriveInput{});
      const double now = dut.state().delta_rad;
      if (prev < 0.0 && now >= 0.0) crossings.push_back(dut.state().time_s - 1e-4 * now / (now - prev));
      prev = now;
    }
    ASSERT_GE(crossings.size(), 3u);
    const double hz = static_cast<double>(crossings.size() - 1) / (crossings.back() - crossings.front());
    const double expected = std::sqrt(small_.Evaluate(0.0, x_r).k_Nm_per_rad / 0.005) / testing::kTwoPi;
    RecordProperty(x_r > 0.03 ? "elastica_soft_hz" : "elastica_stiff_hz", Text(hz));
    EXPECT_NEAR(hz, expected, 2e-3 * expected) << x_r;
  }
}

}  // namespace
}  // namespace vsa::sim
