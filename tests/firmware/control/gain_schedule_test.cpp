// SPDX-License-Identifier: Apache-2.0
#include "vsa/control/gain_schedule.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>

namespace vsa {
namespace {

constexpr double kDt_s = 0.001;

double SpectralRadius(const LqrA& m) {
  return Eigen::EigenSolver<Eigen::MatrixXd>(Eigen::MatrixXd(m), false).eigenvalues().cwiseAbs().maxCoeff();
}

// The design model without delay.
void DiscreteTwoMassModel(const TwoMassParams& p, double k, double dt_s, LqrA* a, LqrB* b) {
  ASSERT_TRUE(DelayedTwoMassModel(p, k, dt_s, 0.0, a, b));
}

class GainScheduleTest : public ::testing::Test {
 protected:
  TwoMassParams params_;
  LqrWeights weights_;
  GainSchedule dut_{params_, weights_, 10.0, 2000.0, kDt_s};
};

TEST_F(GainScheduleTest, DiscreteModelOfAFreeMotorIsADampedInertia) {
  LqrA a;
  LqrB b;
  DiscreteTwoMassModel(params_, 0.0, kDt_s, &a, &b);
  const double pole = std::exp(-params_.motor_damping_Nms_per_rad / params_.motor_inertia_kgm2 * kDt_s);
  EXPECT_NEAR(a(1, 1), pole, 1e-12);
  EXPECT_NEAR(b(1), (1.0 - pole) / params_.motor_damping_Nms_per_rad, 1e-12);
  EXPECT_DOUBLE_EQ(a(4, 0), kDt_s);
  EXPECT_DOUBLE_EQ(a(4, 4), 1.0);
}

TEST_F(GainScheduleTest, SpringModeOfTheDesignModelHasTheLinkFrequency) {
  // With motor 1 held (its row zeroed) the link rings at sqrt(k / J_l): 10 Hz at k = 20.
  const double k = 20.0;
  LqrA a;
  LqrB b;
  DiscreteTwoMassModel(params_, k, kDt_s, &a, &b);
  const Eigen::Matrix2d link = a.block<2, 2>(2, 2);
  const auto z = Eigen::EigenSolver<Eigen::Matrix2d>(link, false).eigenvalues()(0);
  EXPECT_NEAR(std::abs(std::arg(z)) / kDt_s, std::sqrt(k / params_.link_inertia_kgm2), 0.01);
}

TEST_F(GainScheduleTest, EveryGridDesignConvergesAndStabilises) {
  ASSERT_TRUE(dut_.ok());
  for (int i = 0; i < GainSchedule::kPoints; ++i) {
    const double k = 10.0 * std::pow(200.0, static_cast<double>(i) / (GainSchedule::kPoints - 1));
    LqrA a;
    LqrB b;
    DiscreteTwoMassModel(params_, k, kDt_s, &a, &b);
    EXPECT_LT(SpectralRadius(a - b * dut_.GridGain(i)), 0.999) << "k = " << k;
  }
}

TEST_F(GainScheduleTest, InterpolatedGainsStabiliseBetweenGridPoints) {
  for (double k = 11.0; k < 2000.0; k *= 1.07) {
    LqrA a;
    LqrB b;
    DiscreteTwoMassModel(params_, k, kDt_s, &a, &b);
    EXPECT_LT(SpectralRadius(a - b * dut_.At(k)), 0.999) << "k = " << k;
  }
}

TEST_F(GainScheduleTest, DoublingAgreesWithPlainRiccatiIteration) {
  LqrA a;
  LqrB b;
  DiscreteTwoMassModel(params_, 300.0, kDt_s, &a, &b);
  LqrGain k_sda;
  ASSERT_TRUE(SolveDiscreteLqr(a, b, weights_, &k_sda));
  // The obvious (slow) value iteration of the same Riccati equation (plain dynamic matrices).
  const Eigen::MatrixXd ad = a, bd = b;
  Eigen::MatrixXd q = Eigen::MatrixXd::Zero(5, 5);
  q.diagonal() << 1.0 / (weights_.motor_error_rad * weights_.motor_error_rad),
      1.0 / (weights_.motor_speed_rad_per_s * weights_.motor_speed_rad_per_s),
      1.0 / (weights_.link_error_rad * weights_.link_error_rad),
      1.0 / (weights_.link_speed_rad_per_s * weights_.link_speed_rad_per_s),
      1.0 / (weights_.integral_rad_s * weights_.integral_rad_s);
  const double r = 1.0 / (weights_.torque_Nm * weights_.torque_Nm);
  Eigen::MatrixXd p = q;
  for (int i = 0; i < 200000; ++i) {
    const double s = r + (bd.transpose() * p * bd)(0, 0);
    const Eigen::MatrixXd pb = ad.transpose() * p * bd;
    const Eigen::MatrixXd next = q + ad.transpose() * p * ad - pb * pb.transpose() / s;
    if ((next - p).cwiseAbs().maxCoeff() <= 1e-10 * next.cwiseAbs().maxCoeff()) break;
    p = next;
  }
  const Eigen::MatrixXd k_iter = (bd.transpose() * p * ad) / (r + (bd.transpose() * p * bd)(0, 0));
  for (int j = 0; j < 5; ++j) EXPECT_NEAR(k_sda(j), k_iter(j), 1e-5 * std::fabs(k_iter(j)) + 1e-9) << j;
}

TEST_F(GainScheduleTest, ClampsToTheGridEnds) {
  EXPECT_EQ(dut_.At(1.0), dut_.GridGain(0));
  EXPECT_EQ(dut_.At(1e6), dut_.GridGain(GainSchedule::kPoints - 1));
  EXPECT_EQ(dut_.At(std::nan("")), dut_.GridGain(0));
  EXPECT_EQ(dut_.At(10.0), dut_.GridGain(0));
}

TEST_F(GainScheduleTest, RefusesAnEmptyStiffnessRange) {
  EXPECT_FALSE(GainSchedule(params_, weights_, 100.0, 100.0, kDt_s).ok());
  EXPECT_FALSE(GainSchedule(params_, weights_, -1.0, 100.0, kDt_s).ok());
  EXPECT_FALSE(GainSchedule(params_, weights_, 10.0, 100.0, 0.0).ok());
}


TEST(DelayStatesTest, CountsTheTorquesInFlight) {
  EXPECT_EQ(DelayStates(0.0, 0.001), 0);
  EXPECT_EQ(DelayStates(0.001, 0.001), 1);
  EXPECT_EQ(DelayStates(0.0015, 0.001), 2);  // a part period still needs the older torque
  EXPECT_EQ(DelayStates(0.003, 0.001), 3);
  EXPECT_EQ(DelayStates(0.004, 0.001), kMaxDelayPeriods);
  EXPECT_EQ(DelayStates(0.0041, 0.001), -1);
  EXPECT_EQ(DelayStates(-0.001, 0.001), -1);
  EXPECT_EQ(DelayStates(std::nan(""), 0.001), -1);
}

TEST_F(GainScheduleTest, ADelayedTorqueReachesThePlantOnlyThroughTheTorquesInFlight) {
  // Two periods: the input goes into the newest in-flight state, which shifts into the older one,
  // which drives motor 1 as the undelayed input would.
  LqrA a0, a2;
  LqrB b0, b2;
  const double k = 0.0;  // no feedforward coupling: the columns are the ZOH's
  ASSERT_TRUE(DelayedTwoMassModel(params_, k, kDt_s, 0.0, &a0, &b0));
  ASSERT_TRUE(DelayedTwoMassModel(params_, k, kDt_s, 2 * kDt_s, &a2, &b2));
  ASSERT_EQ(a2.rows(), 7);
  EXPECT_EQ(b2.head(5).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(b2(5), 1.0);
  EXPECT_EQ(a2(6, 5), 1.0);
  for (int i = 0; i < 4; ++i) EXPECT_DOUBLE_EQ(a2(i, 6), b0(i)) << i;
  EXPECT_EQ(a2.col(5).head(4).cwiseAbs().maxCoeff(), 0.0);
}

TEST_F(GainScheduleTest, APartPeriodSplitsTheTorqueBetweenTwoInFlight) {
  // Half a period: the plant feels the last torque for the first half, this one for the second;
  // together they are the whole period's ZOH column.
  LqrA a0, ah;
  LqrB b0, bh;
  ASSERT_TRUE(DelayedTwoMassModel(params_, 0.0, kDt_s, 0.0, &a0, &b0));
  ASSERT_TRUE(DelayedTwoMassModel(params_, 0.0, kDt_s, 0.5 * kDt_s, &ah, &bh));
  ASSERT_EQ(ah.rows(), 6);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(bh(i) + ah(i, 5), b0(i), 1e-15) << i;
  EXPECT_GT(bh(1), 0.0);
  EXPECT_GT(ah(1, 5), 0.0);
}

TEST_F(GainScheduleTest, DesignsForOneToThreePeriodsStabiliseTheirDelayedModels) {
  for (double delay_s : {0.001, 0.002, 0.003, 0.0025}) {
    const GainSchedule dut(params_, weights_, 10.0, 2000.0, kDt_s, delay_s);
    ASSERT_TRUE(dut.ok()) << delay_s;
    EXPECT_EQ(dut.states(), 5 + DelayStates(delay_s, kDt_s));
    for (double k = 11.0; k < 2000.0; k *= 1.3) {
      LqrA a;
      LqrB b;
      ASSERT_TRUE(DelayedTwoMassModel(params_, k, kDt_s, delay_s, &a, &b));
      EXPECT_LT(SpectralRadius(a - b * dut.At(k)), 0.999) << "delay " << delay_s << " s, k = " << k;
    }
  }
}

TEST_F(GainScheduleTest, RefusesADelayBeyondWhatItDesignsFor) {
  EXPECT_FALSE(GainSchedule(params_, weights_, 10.0, 100.0, kDt_s, 0.0045).ok());
  EXPECT_FALSE(GainSchedule(params_, weights_, 10.0, 100.0, kDt_s, -0.001).ok());
  EXPECT_EQ(GainSchedule(params_, weights_, 10.0, 100.0, kDt_s, 0.0045).At(50.0).size(), 5);
}

}  // namespace
}  // namespace vsa
