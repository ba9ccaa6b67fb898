// SPDX-License-Identifier: Apache-2.0
#include "vsa/sim/sensor_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <tuple>

#include "vsa/sim/gaussian_noise.h"

namespace vsa::sim {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kSubstep_hz = 10000.0;

SensorSample At(double t_s, double q_rad) {
  SensorSample s;
  s.time_s = t_s;
  s.q_m1_rad = q_rad;
  s.q_m2_rad = 10.0 * q_rad;
  s.q_l_rad = q_rad + 0.001;
  s.dq_m1_rad_per_s = 1.0;
  s.dq_m2_rad_per_s = 2.0;
  s.dq_l_rad_per_s = 3.0;
  s.motor1_torque_Nm = 4.0;
  s.motor2_torque_Nm = 0.05;
  return s;
}

class SensorModelTest : public ::testing::Test {
 protected:
  EncoderConfig encoders_;
  SensorSimConfig config_;
};

TEST_F(SensorModelTest, PositionsAreQuantisedDownToWholeCounts) {
  SensorModel dut(encoders_, config_, kSubstep_hz);
  const double step_link = kTwoPi / 131072, step_m1 = kTwoPi / 16384, step_m2 = kTwoPi / 4096;
  for (double q : {0.0, 0.1234567, -0.7654321, 12.345}) {
    dut.Reset(At(0.0, q));
    const SensorReadings fb = dut.Sense();
    for (const auto& [reported, truth, step] :
         {std::tuple{fb.motor1.position_rad, q, step_m1}, std::tuple{fb.motor2.position_rad, 10.0 * q, step_m2},
          std::tuple{fb.link.position_rad, q + 0.001, step_link}}) {
      const double counts = reported / step;
      EXPECT_NEAR(counts, std::round(counts), 1e-6) << q;  // a whole number of counts
      EXPECT_LE(reported, truth + 1e-12) << q;
      EXPECT_GT(reported, truth - step) << q;
    }
  }
  // One count apart: the smallest step each encoder reports.
  dut.Reset(At(0.0, 0.0));
  const double zero = dut.Sense().motor2.position_rad;
  dut.Reset(At(0.0, step_m2 / 10.0 * 1.0000001));
  EXPECT_NEAR(dut.Sense().motor2.position_rad - zero, step_m2, 1e-15);
}

TEST_F(SensorModelTest, VelocitiesTorquesAndTimeAreReportedAsIs) {
  SensorModel dut(encoders_, config_, kSubstep_hz);
  dut.Reset(At(1.25, 0.0));
  const SensorReadings fb = dut.Sense();
  EXPECT_EQ(fb.utime_us, 1250000u);
  EXPECT_EQ(fb.motor1.velocity_rad_per_s, 1.0);
  EXPECT_EQ(fb.motor2.velocity_rad_per_s, 2.0);
  EXPECT_EQ(fb.link.velocity_rad_per_s, 3.0);
  EXPECT_EQ(fb.motor1_torque_Nm, 4.0);
  EXPECT_EQ(fb.motor2_torque_Nm, 0.05);
}

TEST_F(SensorModelTest, NoiseIsGaussianAndDeterministicForASeed) {
  config_.motor1_velocity_noise_rad_per_s = 0.5;
  config_.position_noise_counts = 2.0;
  config_.seed = 42;
  SensorModel a(encoders_, config_, kSubstep_hz), b(encoders_, config_, kSubstep_hz);
  config_.seed = 43;
  SensorModel c(encoders_, config_, kSubstep_hz);
  a.Reset(At(0.0, 0.5));
  b.Reset(At(0.0, 0.5));
  c.Reset(At(0.0, 0.5));
  double sum = 0, sum2 = 0;
  int differ = 0;
  constexpr int kN = 20000;
  for (int i = 0; i < kN; ++i) {
    const SensorReadings fa = a.Sense(), fb = b.Sense(), fc = c.Sense();
    ASSERT_EQ(fa.motor1.velocity_rad_per_s, fb.motor1.velocity_rad_per_s);
    ASSERT_EQ(fa.link.position_rad, fb.link.position_rad);
    differ += fa.motor1.velocity_rad_per_s != fc.motor1.velocity_rad_per_s;
    const double e = fa.motor1.velocity_rad_per_s - 1.0;
    sum += e;
    sum2 += e * e;
  }
  EXPECT_EQ(differ, kN);
  EXPECT_NEAR(sum / kN, 0.0, 0.02);
  EXPECT_NEAR(std::sqrt(sum2 / kN), 0.5, 0.01);
  // Reset restarts the same noise.
  a.Reset(At(0.0, 0.5));
  c.Reset(At(0.0, 0.5));
  SensorModel fresh(encoders_, config_, kSubstep_hz);
  fresh.Reset(At(0.0, 0.5));
  EXPECT_EQ(c.Sense().motor1.velocity_rad_per_s, fresh.Sense().motor1.velocity_rad_per_s);
}

TEST_F(SensorModelTest, LatencyReportsTheSampleFromThatLongAgo) {
  config_.feedback_latency_s = 0.0012;  // 12 substeps
  SensorModel dut(encoders_, config_, kSubstep_hz);
  EXPECT_EQ(dut.latency_substeps(), 12);
  dut.Reset(At(0.0, 0.0));
  for (int i = 1; i <= 11; ++i) dut.Record(At(i * 1e-4, i * 0.01));
  EXPECT_EQ(dut.Sense().utime_us, 0u);  // still the state at reset
  for (int i = 12; i <= 100; ++i) {
    dut.Record(At(i * 1e-4, i * 0.01));
    const SensorReadings fb = dut.Sense();
    const int from = i - 12;
    ASSERT_EQ(fb.utime_us, static_cast<std::uint64_t>(std::llround(from * 100.0))) << i;
    ASSERT_NEAR(fb.motor1.position_rad, from * 0.01, kTwoPi / 16384) << i;
  }
}

TEST_F(SensorModelTest, LatencyUpToTheRingCapacity) {
  config_.feedback_latency_s = kMaxLatencySubsteps / kSubstep_hz;
  SensorModel dut(encoders_, config_, kSubstep_hz);
  dut.Reset(At(0.0, 0.0));
  for (int i = 1; i <= 2000; ++i) dut.Record(At(i * 1e-4, 0.0));
  EXPECT_EQ(dut.Sense().utime_us, static_cast<std::uint64_t>(std::llround((2000 - kMaxLatencySubsteps) * 100.0)));
}

TEST(GaussianNoiseTest, SameSeedSameSequenceAndUnitMoments) {
  GaussianNoise a(7), b(7);
  double sum = 0, sum2 = 0, sum4 = 0;
  constexpr int kN = 200000;
  for (int i = 0; i < kN; ++i) {
    const double x = a.Next();
    ASSERT_EQ(x, b.Next());
    sum += x;
    sum2 += x * x;
    sum4 += x * x * x * x;
  }
  EXPECT_NEAR(sum / kN, 0.0, 0.01);
  EXPECT_NEAR(sum2 / kN, 1.0, 0.01);
  EXPECT_NEAR(sum4 / kN, 3.0, 0.05);  // a normal's kurtosis
  for (int i = 0; i < 1000; ++i) {
    const double u = a.Uniform();
    ASSERT_GT(u, 0.0);
    ASSERT_LE(u, 1.0);
  }
}

}  // namespace
}  // namespace vsa::sim
