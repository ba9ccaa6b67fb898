// SPDX-License-Identifier: Apache-2.0
#include "vsa/spring/spring_table.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "spring_test_util.h"
#include "vsa/config_yaml/config_file.h"
#include "vsa/sim/elastica_spring_model.h"
#include "vsa/spring/default_spring_table.h"
#include "vsa/spring/small_spring_model.h"
#include "vsa/table_gen/spring_table_builder.h"

namespace vsa {
namespace {

using testing_util::CleanState;
using testing_util::RelativeError;

// The generated table of the build (VSA_ACTUATOR_CONFIG), checked against the elastica it
// tabulates. The build's config is the repository's default unless configured otherwise.
class SpringTableTest : public ::testing::Test {
 protected:
  const SpringTableData& data_ = DefaultSpringTableData();
  SpringTable dut_{data_};
  ElasticaSpringModel elastica_{data_.params};
  const SpringParams& params_ = data_.params;

  // Seeded random points of the valid envelope: x_r in travel, |delta| < delta_max(x_r).
  template <typename F>
  void ForRandomPoints(int count, std::uint64_t seed, F&& f) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> x_dist(params_.x_r_min_m, params_.x_r_max_m);
    std::uniform_real_distribution<double> u_dist(-1.0, 1.0);
    for (int i = 0; i < count; ++i) {
      const double x_r = x_dist(rng);
      const double delta = u_dist(rng) * (1.0 - 1e-7) * elastica_.DeltaMax(x_r);
      f(delta, x_r);
    }
  }
};

TEST_F(SpringTableTest, GeneratedTableIsUsableSmallAndFromTheDefaultConfig) {
  EXPECT_TRUE(CheckSpringTableData(data_).ok()) << CheckSpringTableData(data_).message;
  EXPECT_TRUE(dut_.usable());
  EXPECT_LE(SpringTableBytes(data_), 64u * 1024u);
  const ConfigLoad load = LoadActuatorConfig(testing_util::DefaultConfigPath());
  ASSERT_TRUE(load.ok) << load.error;
  EXPECT_EQ(data_.params_hash, SpringParamsHash(SpringParamsFromConfig(load.config)));
}

TEST_F(SpringTableTest, GeneratedTableEqualsOneBuiltAtRunTime) {
  // Generator -> C++ source -> compiler reproduces every double exactly.
  const SpringTableBuild build = BuildSpringTable(params_, data_.source);
  ASSERT_TRUE(build.table) << build.error;
  const SpringTableData& run = build.table->data();
  ASSERT_EQ(run.n_w, data_.n_w);
  ASSERT_EQ(run.n_X, data_.n_X);
  ASSERT_EQ(run.n_S, data_.n_S);
  const std::size_t grid = std::size_t{run.n_w} * (std::size_t{run.n_X} + 2);
  EXPECT_EQ(std::memcmp(run.ratios, data_.ratios, 2 * grid * sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(run.X_per_delta_max, data_.X_per_delta_max,
                        (std::size_t{run.n_X} + 2) * sizeof(double)),
            0);
  EXPECT_EQ(std::memcmp(run.arc_ratio, data_.arc_ratio, (std::size_t{run.n_S} + 2) * sizeof(double)),
            0);
  EXPECT_EQ(run.S_top, data_.S_top);
  EXPECT_EQ(run.params_hash, data_.params_hash);
}

TEST_F(SpringTableTest, MatchesTheElasticaOverTheEnvelope) {
  // Goal: 0.1 % in T and k wherever |T| > 0.1 % of its maximum; the table does about 1e-7.
  const double tau_max_Nm = static_cast<double>(params_.n_leaves) * params_.r_m *
                            params_.LeafForceLimit_N(params_.x_r_min_m);
  double worst_tau = 0.0;
  double worst_k = 0.0;
  double worst_other = 0.0;
  ForRandomPoints(20000, 7, [&](double delta, double x_r) {
    const SpringState e = elastica_.Evaluate(delta, x_r);
    const SpringState t = dut_.Evaluate(delta, x_r);
    ASSERT_TRUE(e.valid && t.valid) << delta << ", " << x_r;
    if (std::fabs(e.tau_Nm) > 1e-3 * tau_max_Nm) {
      worst_tau = std::fmax(worst_tau, RelativeError(t.tau_Nm, e.tau_Nm));
      worst_other = std::fmax(worst_other, RelativeError(t.phi_rad, e.phi_rad));
      worst_other = std::fmax(worst_other, RelativeError(t.F_ax_N, e.F_ax_N));
      worst_other = std::fmax(worst_other, RelativeError(t.tau_d_Nm, e.tau_d_Nm));
      worst_other = std::fmax(worst_other, RelativeError(t.tau_d_eq10_Nm, e.tau_d_eq10_Nm));
    }
    worst_k = std::fmax(worst_k, RelativeError(t.k_Nm_per_rad, e.k_Nm_per_rad));
    worst_other = std::fmax(worst_other, RelativeError(t.delta_max_rad, e.delta_max_rad));
  });
  EXPECT_LE(worst_tau, 1e-6);
  EXPECT_LE(worst_k, 1e-6);
  EXPECT_LE(worst_other, 1e-6);
  RecordProperty("max_rel_err_tau", std::to_string(worst_tau));
  RecordProperty("max_rel_err_k", std::to_string(worst_k));
}

TEST_F(SpringTableTest, ReducesToTheSmallModelAtZeroDeflection) {
  const SmallSpringModel small(params_);
  for (double x_r = params_.x_r_min_m; x_r <= params_.x_r_max_m; x_r += 0.0025) {
    const SpringState t = dut_.Evaluate(0.0, x_r);
    ASSERT_TRUE(CleanState(t, SpringReason::kOk));
    EXPECT_LE(RelativeError(t.k_Nm_per_rad, small.Evaluate(0.0, x_r).k_Nm_per_rad), 1e-12);
    EXPECT_EQ(t.tau_Nm, 0.0);
    EXPECT_EQ(t.tau_d_Nm, 0.0);
  }
}

TEST_F(SpringTableTest, TorqueIsOddAndStiffnessEven) {
  ForRandomPoints(200, 11, [&](double delta, double x_r) {
    const SpringState plus = dut_.Evaluate(delta, x_r);
    const SpringState minus = dut_.Evaluate(-delta, x_r);
    EXPECT_EQ(plus.tau_Nm, -minus.tau_Nm);
    EXPECT_EQ(plus.k_Nm_per_rad, minus.k_Nm_per_rad);
    EXPECT_EQ(plus.F_ax_N, minus.F_ax_N);
  });
}

TEST_F(SpringTableTest, MonotoneInRollerPosition) {
  for (const double delta : {0.0, 0.01, 0.024, -0.2}) {
    double k_before = std::numeric_limits<double>::infinity();
    double tau_before = std::numeric_limits<double>::infinity();
    double dmax_before = 0.0;
    for (double x_r = params_.x_r_min_m; x_r <= params_.x_r_max_m; x_r += 0.0001) {
      const SpringState s = dut_.Evaluate(delta, x_r);
      EXPECT_GT(dut_.DeltaMax(x_r), dmax_before);
      dmax_before = dut_.DeltaMax(x_r);
      if (!s.valid) continue;  // stiff end of a large deflection: past the stress limit
      EXPECT_LT(s.k_Nm_per_rad, k_before) << delta << ", " << x_r;
      if (delta != 0.0) {
        EXPECT_LT(std::fabs(s.tau_Nm), tau_before);
      }
      k_before = s.k_Nm_per_rad;
      tau_before = std::fabs(s.tau_Nm);
    }
  }
}

TEST_F(SpringTableTest, OutsideTheEnvelopeSaysWhyAndCarriesNoNaN) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(CleanState(dut_.Evaluate(nan, 0.03), SpringReason::kNotFinite));
  EXPECT_TRUE(CleanState(dut_.Evaluate(0.0, nan), SpringReason::kNotFinite));
  EXPECT_TRUE(CleanState(dut_.Evaluate(-inf, 0.03), SpringReason::kNotFinite));
  EXPECT_TRUE(CleanState(dut_.Evaluate(0.0, inf), SpringReason::kNotFinite));
  EXPECT_TRUE(CleanState(dut_.Evaluate(0.0, std::nextafter(params_.x_r_min_m, 0.0)),
                         SpringReason::kRollerOutOfTravel));
  EXPECT_TRUE(CleanState(dut_.Evaluate(0.0, std::nextafter(params_.x_r_max_m, 1.0)),
                         SpringReason::kRollerOutOfTravel));
  EXPECT_TRUE(CleanState(dut_.Evaluate(0.0, -0.03), SpringReason::kRollerOutOfTravel));
  EXPECT_TRUE(CleanState(dut_.Evaluate(0.0, params_.x_r_min_m), SpringReason::kOk));
  EXPECT_TRUE(CleanState(dut_.Evaluate(0.0, params_.x_r_max_m), SpringReason::kOk));
  for (const double x_r : {params_.x_r_min_m, 0.03, params_.x_r_max_m}) {
    const double delta_max = dut_.DeltaMax(x_r);
    EXPECT_TRUE(CleanState(dut_.Evaluate(delta_max, x_r), SpringReason::kOk));
    const SpringState past = dut_.Evaluate(-std::nextafter(delta_max, 1.0), x_r);
    EXPECT_TRUE(CleanState(past, SpringReason::kStressLimit));
    EXPECT_EQ(past.delta_max_rad, delta_max);
    EXPECT_TRUE(CleanState(dut_.Evaluate(3.0, x_r), SpringReason::kStressLimit));
  }
  EXPECT_EQ(dut_.DeltaMax(0.01), 0.0);
  EXPECT_EQ(dut_.DeltaMax(nan), 0.0);
}

TEST_F(SpringTableTest, PastTheLeafEndWhereTheConfigReachesIt) {
  // A leaf 55.8 mm long with rollers up to 55 mm: at large deflections the bent leaf needs more
  // arc than that to reach the roller.
  SpringParams p = params_;
  p.L_m = 0.0558;
  const SpringTableBuild build = BuildSpringTable(p, "leaf 55.8 mm");
  ASSERT_TRUE(build.table) << build.error;
  const SpringTable table(build.table->data());
  const ElasticaSpringModel elastica(p);
  int past = 0;
  int agree = 0;
  for (int i = 0; i <= 20; ++i) {
    const double x_r = p.x_r_max_m - 0.0001 * i;
    for (int j = 0; j <= 100; ++j) {
      // (Just inside the stress limit: the table's delta_max is good to ~2e-8, not to the ulp.)
      const double delta = 0.01 * j * elastica.DeltaMax(x_r) * (1.0 - 1e-7);
      const SpringState e = elastica.Evaluate(delta, x_r);
      const SpringState t = table.Evaluate(delta, x_r);
      const double arc_m = elastica.Solve(delta, x_r).arc_length_m;
      if (std::fabs(arc_m - p.L_m) < 1e-9) continue;  // on the edge either answer is right
      EXPECT_EQ(t.reason, e.reason) << delta << ", " << x_r;
      agree += t.reason == e.reason;
      if (e.reason == SpringReason::kPastLeafEnd) {
        ++past;
        EXPECT_TRUE(CleanState(t, SpringReason::kPastLeafEnd));
        EXPECT_GT(t.delta_max_rad, 0.0);
      }
    }
  }
  EXPECT_GT(past, 30);
  EXPECT_GT(agree, 2000);
  // The inverse stays within the leaf: at 0.34 rad the softest reachable roller is below x_r_max.
  const SpringInverse soft = table.InverseStiffness(1.0, 0.34);
  EXPECT_EQ(soft.reason, SpringReason::kRollerOutOfTravel);
  EXPECT_LT(soft.x_r_nearest_m, p.x_r_max_m);
  EXPECT_TRUE(table.Evaluate(0.34, soft.x_r_nearest_m).valid);
  const SpringInverse reach = table.InverseStiffness(soft.k_nearest_Nm_per_rad * 1.01, 0.34);
  EXPECT_TRUE(reach.valid) << SpringReasonName(reach.reason);
}

TEST_F(SpringTableTest, InverseRoundTripsAndMatchesTheElastica) {
  int checked_elastica = 0;
  ForRandomPoints(3000, 13, [&](double delta, double x_r) {
    const double k = dut_.Evaluate(delta, x_r).k_Nm_per_rad;
    const SpringInverse inv = dut_.InverseStiffness(k, delta);
    ASSERT_TRUE(inv.valid) << SpringReasonName(inv.reason) << " at " << delta << ", " << x_r;
    EXPECT_LE(RelativeError(inv.x_r_m, x_r), 1e-11);
    EXPECT_LE(RelativeError(inv.k_nearest_Nm_per_rad, k), 1e-11);
    if (checked_elastica++ < 100) {  // the elastica's inverse costs some tens of evaluations
      const SpringInverse e = elastica_.InverseStiffness(k, delta);
      ASSERT_TRUE(e.valid);
      EXPECT_LE(RelativeError(e.x_r_m, x_r), 1e-7);  // k ~ 1/x^3: a third of the k error
    }
  });
}

TEST_F(SpringTableTest, InverseSaysWhyAStiffnessIsOutOfReach) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(dut_.InverseStiffness(nan, 0.0).reason, SpringReason::kNotFinite);
  EXPECT_EQ(dut_.InverseStiffness(100.0, -nan).reason, SpringReason::kNotFinite);
  EXPECT_EQ(dut_.InverseStiffness(0.0, 0.0).reason, SpringReason::kRollerOutOfTravel);

  const SpringInverse soft = dut_.InverseStiffness(5.0, 0.1);
  EXPECT_EQ(soft.reason, SpringReason::kRollerOutOfTravel);
  EXPECT_EQ(soft.x_r_nearest_m, params_.x_r_max_m);
  EXPECT_LE(RelativeError(soft.k_nearest_Nm_per_rad, dut_.Evaluate(0.1, params_.x_r_max_m).k_Nm_per_rad),
            1e-14);

  const SpringInverse stiff = dut_.InverseStiffness(5000.0, 0.01);
  EXPECT_EQ(stiff.reason, SpringReason::kRollerOutOfTravel);
  EXPECT_EQ(stiff.x_r_nearest_m, params_.x_r_min_m);

  const SpringInverse stressed = dut_.InverseStiffness(500.0, -0.2);
  EXPECT_EQ(stressed.reason, SpringReason::kStressLimit);
  EXPECT_GE(dut_.DeltaMax(stressed.x_r_nearest_m), 0.2);
  EXPECT_LE(RelativeError(dut_.DeltaMax(stressed.x_r_nearest_m), 0.2), 1e-12);
  EXPECT_TRUE(dut_.Evaluate(-0.2, stressed.x_r_nearest_m).valid);
  EXPECT_LE(RelativeError(stressed.k_nearest_Nm_per_rad,
                          dut_.Evaluate(-0.2, stressed.x_r_nearest_m).k_Nm_per_rad),
            1e-14);

  const SpringInverse beyond = dut_.InverseStiffness(20.0, 0.4);
  EXPECT_EQ(beyond.reason, SpringReason::kStressLimit);
  EXPECT_EQ(beyond.x_r_m, 0.0);
  EXPECT_EQ(beyond.x_r_nearest_m, 0.0);
}

TEST_F(SpringTableTest, AnUnusableTableAnswersNoSolution) {
  SpringTableData broken = data_;
  broken.params.b_m *= 1.01;  // its hash no longer matches its parameters
  EXPECT_FALSE(CheckSpringTableData(broken).ok());
  const SpringTable table(broken);
  EXPECT_FALSE(table.usable());
  EXPECT_TRUE(CleanState(table.Evaluate(0.01, 0.03), SpringReason::kNoSolution));
  EXPECT_EQ(table.InverseStiffness(100.0, 0.0).reason, SpringReason::kNoSolution);
  EXPECT_EQ(table.DeltaMax(0.03), 0.0);
  SpringTableData empty;
  EXPECT_FALSE(CheckSpringTableData(empty).ok());
}

TEST_F(SpringTableTest, BuilderRefusesSpringsItCannotCover) {
  SpringParams p = params_;
  p.sigma_allow_Pa = 5e9;  // stress limit at sin(phi) = 1.375: never reached
  const SpringTableBuild build = BuildSpringTable(p, "too strong");
  EXPECT_FALSE(build.table);
  EXPECT_NE(build.error.find("90 degree"), std::string::npos) << build.error;
  EXPECT_FALSE(BuildSpringTable(params_, "tiny grid", SpringTableGrid{129, 3, 33}).table);
  EXPECT_FALSE(BuildSpringTable(params_, "tiny grid", SpringTableGrid{1, 17, 33}).table);
}

}  // namespace
}  // namespace vsa
