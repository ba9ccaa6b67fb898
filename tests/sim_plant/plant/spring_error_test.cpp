// SPDX-License-Identifier: Apache-2.0
// The nominal table's error against the plant's truth (vsa spring error): what it reads on the
// nominal truth (the two tables' own interpolation error) and on a stiffness that is off by f.
#include "vsa/sim/spring_error.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <sstream>
#include <string>

#include "vsa/sim/plant_spring_factory.h"
#include "vsa/spring/spring_table.h"
#include "vsa/table_gen/spring_table_builder.h"

namespace vsa::sim {
namespace {

// What the nominal truth reads, measured (81 x 201 points, default actuator): max 2.3e-8 in T and
// 1.5e-6 in k (RMS 5.9e-9 and 5.1e-7): the two tables' interpolation error inside the envelope,
// mostly the plant's 161 x 257 truth table (the firmware's reads about 1e-7 against the elastica).
// The bounds leave a factor of about 5 above that, not room for a truth that is not the nominal.
constexpr double kNominalTauBound = 1e-7;
constexpr double kNominalKBound = 1e-5;

std::string Text(double value) {
  std::ostringstream os;
  os.precision(6);
  os << value;
  return os.str();
}

class SpringErrorTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    build_ = new SpringTableBuild(BuildSpringTable(SpringParamsFromConfig(ActuatorConfig{}), "spring_error_test"));
  }
  static void TearDownTestSuite() {
    delete build_;
    build_ = nullptr;
  }
  void SetUp() override {
    if (!ElasticaAvailable()) GTEST_SKIP() << "this build has no elastica model (sim_plant/spring)";
    ASSERT_NE(build_->table, nullptr) << build_->error;
    table_ = std::make_unique<SpringTable>(build_->table->data());
  }
  SpringErrorReport Measure(double factor, double offset_m = 0.0) {
    SpringTruthPerturbation truth;
    truth.eh3_factor = factor;
    truth.roller_offset_m = offset_m;
    std::string error;
    const auto spring = MakePlantSpring(actuator_, SpringSimConfig{}, truth, &error);
    EXPECT_NE(spring, nullptr) << error;
    return MeasureSpringError(*table_, table_->params(), *spring);
  }

  static inline SpringTableBuild* build_ = nullptr;
  ActuatorConfig actuator_;
  std::unique_ptr<SpringTable> table_;
};

TEST_F(SpringErrorTest, NominalTruthReadsOnlyTheTablesInterpolationError) {
  const SpringErrorReport r = Measure(1.0);
  RecordProperty("nominal_tau_max_rel_err", Text(r.tau.max_abs));
  RecordProperty("nominal_tau_rms_rel_err", Text(r.tau.rms));
  RecordProperty("nominal_k_max_rel_err", Text(r.k.max_abs));
  RecordProperty("nominal_k_rms_rel_err", Text(r.k.rms));
  EXPECT_EQ(r.points, 81 * 201);
  EXPECT_EQ(r.invalid, 0);
  EXPECT_EQ(r.k.compared, r.points);
  // T is not compared at delta = 0 (0 / 0) nor where |T| is below 0.1 % of the largest torque.
  EXPECT_LT(r.tau.compared, r.points);
  EXPECT_GT(r.tau.compared, r.points * 9 / 10);
  EXPECT_LT(r.tau.max_abs, kNominalTauBound);
  EXPECT_LT(r.k.max_abs, kNominalKBound);
  EXPECT_LE(r.tau.rms, r.tau.max_abs);
  EXPECT_LE(r.k.rms, r.k.max_abs);
  EXPECT_GT(r.k.max_abs, 0.0);  // two different tables: something to measure
}

// A truth stiffer by f: the table reads 1 / f of it everywhere, so e = 1 / f - 1, max and RMS alike,
// up to the nominal error (e = (1 + e_nominal) / f - 1).
TEST_F(SpringErrorTest, APureFactorReadsOneOverFMinusOne) {
  for (double f : {0.8, 0.9, 1.16, 1.2}) {
    const SpringErrorReport r = Measure(f);
    const double expected = 1.0 / f - 1.0;
    EXPECT_NEAR(r.tau.at_max, expected, kNominalTauBound / f) << f;
    EXPECT_NEAR(r.tau.max_abs, std::fabs(expected), kNominalTauBound / f) << f;
    EXPECT_NEAR(r.tau.rms, std::fabs(expected), kNominalTauBound / f) << f;
    EXPECT_NEAR(r.k.at_max, expected, kNominalKBound / f) << f;
    EXPECT_NEAR(r.k.max_abs, std::fabs(expected), kNominalKBound / f) << f;
    EXPECT_NEAR(r.k.rms, std::fabs(expected), kNominalKBound / f) << f;
  }
}

// A roller offset o: k ~ x_r^-3, so the table (at x_r) over the truth (at x_r + o) is about
// (1 + o / x_r)^3 - 1, largest at the stiff end, x_r_min.
TEST_F(SpringErrorTest, AnOffsetIsWorstAtTheStiffEnd) {
  const double o = 0.0005;
  const SpringErrorReport r = Measure(1.0, o);
  const double x_min = actuator_.spring.x_r_min_m;
  EXPECT_NEAR(r.k.max_x_r_m, x_min, 1e-12);
  EXPECT_NEAR(r.k.at_max, std::pow(1.0 + o / x_min, 3.0) - 1.0, 0.01);
  EXPECT_GT(r.k.at_max, 0.0);  // the rollers really stand softer: the table overestimates k
}

}  // namespace
}  // namespace vsa::sim
