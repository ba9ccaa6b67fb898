// SPDX-License-Identifier: Apache-2.0
#include "vsa/spring/spring_table_check.h"

#include <gtest/gtest.h>

#include <string>

#include "spring_test_util.h"
#include "vsa/config_yaml/config_file.h"
#include "vsa/spring/default_spring_table.h"

namespace vsa {
namespace {

class SpringTableCheckTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const ConfigLoad load = LoadActuatorConfig(testing_util::DefaultConfigPath());
    ASSERT_TRUE(load.ok) << load.error;
    config_ = load.config;
  }
  SpringTableCheck Check(const ActuatorConfig& c) const {
    return CheckSpringTableMatches(table_, c);
  }

  const SpringTableData& table_ = DefaultSpringTableData();
  ActuatorConfig config_;
};

TEST_F(SpringTableCheckTest, AcceptsTheConfigTheTableCameFrom) {
  const SpringTableCheck dut = Check(config_);
  EXPECT_TRUE(dut.ok) << dut.message;
  EXPECT_STREQ(dut.message, "");
  EXPECT_EQ(dut.field, nullptr);
  EXPECT_EQ(dut.table_hash, dut.config_hash);
  EXPECT_TRUE(dut.error().ok());
}

TEST_F(SpringTableCheckTest, IgnoresWhatTheSpringDoesNotDependOn) {
  config_.motor1.inertia_kgm2 *= 2.0;
  config_.ball_screw.efficiency = 0.5;
  config_.link.position_max_rad = 1.0;
  EXPECT_TRUE(Check(config_).ok);
}

TEST_F(SpringTableCheckTest, RefusesAChangedSpringParameterAndSaysHowToFixIt) {
  config_.spring.width_m = 0.011;
  const SpringTableCheck dut = Check(config_);
  EXPECT_FALSE(dut.ok);
  EXPECT_STREQ(dut.field, "spring.width_m");
  EXPECT_NE(dut.table_hash, dut.config_hash);
  const std::string message = dut.message;
  EXPECT_NE(message.find("config's spring parameters (hash 0x"), std::string::npos) << message;
  EXPECT_NE(message.find(") differ from the firmware's table (hash 0x"), std::string::npos)
      << message;
  EXPECT_NE(message.find("first difference: spring.width_m"), std::string::npos) << message;
  EXPECT_NE(message.find("rebuild with -DVSA_ACTUATOR_CONFIG=FILE"), std::string::npos) << message;
  EXPECT_NE(message.find(table_.source), std::string::npos) << message;
  const ConfigError error = dut.error();
  EXPECT_FALSE(error.ok());
  EXPECT_STREQ(error.field, "spring");
  EXPECT_EQ(error.message, dut.message);
}

TEST_F(SpringTableCheckTest, NamesEverySpringField) {
  const auto first_difference = [&](auto change) {
    ActuatorConfig c = config_;
    change(c);
    const SpringTableCheck dut = Check(c);
    EXPECT_FALSE(dut.ok);
    return std::string(dut.field == nullptr ? "(none)" : dut.field);
  };
  EXPECT_EQ(first_difference([](ActuatorConfig& c) { c.spring.n_leaves = 6; }), "spring.n_leaves");
  EXPECT_EQ(first_difference([](ActuatorConfig& c) { c.spring.youngs_modulus_Pa = 190e9; }),
            "spring.youngs_modulus_Pa");
  EXPECT_EQ(first_difference([](ActuatorConfig& c) { c.spring.thickness_m = 0.0011; }),
            "spring.thickness_m");
  EXPECT_EQ(first_difference([](ActuatorConfig& c) { c.spring.length_m = 0.058; }),
            "spring.length_m");
  EXPECT_EQ(first_difference([](ActuatorConfig& c) { c.spring.lever_radius_m = 0.031; }),
            "spring.lever_radius_m");
  EXPECT_EQ(first_difference([](ActuatorConfig& c) { c.spring.sigma_allow_Pa = 0.9e9; }),
            "spring.sigma_allow_Pa");
  EXPECT_EQ(first_difference([](ActuatorConfig& c) { c.spring.x_r_min_m = 0.016; }),
            "spring.x_r_min_m");
  EXPECT_EQ(first_difference([](ActuatorConfig& c) { c.spring.x_r_max_m = 0.05; }),
            "spring.x_r_max_m");
  EXPECT_EQ(first_difference([](ActuatorConfig& c) { c.ball_screw.lead_m_per_rev = 0.004; }),
            "ball_screw.lead_m_per_rev");
}

TEST_F(SpringTableCheckTest, RefusesAnUnusableTable) {
  SpringTableData broken = table_;
  broken.format = kSpringTableFormat + 1;
  const SpringTableCheck dut = CheckSpringTableMatches(broken, config_);
  EXPECT_FALSE(dut.ok);
  EXPECT_NE(std::string(dut.message).find("unusable"), std::string::npos) << dut.message;
}

}  // namespace
}  // namespace vsa
