// SPDX-License-Identifier: Apache-2.0
// The sim backend's wire: the control core's ports -> LCM message -> bytes -> message -> ports.
#include "vsa/hal/sim/plant_wire.h"

#include <gtest/gtest.h>

#include <random>

#include "vsa/testing/lcm_bytes.h"

namespace vsa::lcm_bridge {
namespace {

using testing::SameBits;
using testing::ThroughBytes;

class PlantWireTest : public ::testing::Test {
 protected:
  double Real() { return std::uniform_real_distribution<double>(-100.0, 100.0)(rng_); }
  std::uint32_t Bits32() { return static_cast<std::uint32_t>(rng_()); }
  std::mt19937 rng_{20261213};
};

TEST_F(PlantWireTest, MotorCommandRoundTrips) {
  for (int i = 0; i < 100; ++i) {
    MotorCommand command{Real(), Real(), i % 2 == 0};
    const auto message = ThroughBytes(ToLcm(command, 1000 + i, 123456789 + i));
    EXPECT_EQ(message.cycle, 1000 + i);
    EXPECT_EQ(message.utime, 123456789 + i);
    const MotorCommand dut = FromLcm(message);
    EXPECT_TRUE(SameBits(dut.motor1_torque_Nm, command.motor1_torque_Nm));
    EXPECT_TRUE(SameBits(dut.motor2_torque_Nm, command.motor2_torque_Nm));
    EXPECT_EQ(dut.enable, command.enable);
  }
}

TEST_F(PlantWireTest, FeedbackRoundTripsWithEveryBit) {
  for (int i = 0; i < 100; ++i) {
    Feedback feedback;
    feedback.utime = 1'000'000ull * static_cast<std::uint64_t>(i);
    feedback.motor1 = {Real(), Real()};
    feedback.motor2 = {Real(), Real()};
    feedback.link = {Real(), Real()};
    feedback.motor1_torque_Nm = Real();
    feedback.motor2_torque_Nm = Real();
    feedback.health = Bits32();
    for (auto& e : feedback.drive_error) e = Bits32();
    feedback.frames_ignored = Bits32();
    const auto message = ThroughBytes(ToLcm(feedback, 7 + i));
    EXPECT_EQ(message.cycle, 7 + i);
    const Feedback dut = FromLcm(message);
    EXPECT_EQ(dut.utime, feedback.utime);
    EXPECT_TRUE(SameBits(dut.motor1.position_rad, feedback.motor1.position_rad));
    EXPECT_TRUE(SameBits(dut.motor1.velocity_rad_per_s, feedback.motor1.velocity_rad_per_s));
    EXPECT_TRUE(SameBits(dut.motor2.position_rad, feedback.motor2.position_rad));
    EXPECT_TRUE(SameBits(dut.motor2.velocity_rad_per_s, feedback.motor2.velocity_rad_per_s));
    EXPECT_TRUE(SameBits(dut.link.position_rad, feedback.link.position_rad));
    EXPECT_TRUE(SameBits(dut.link.velocity_rad_per_s, feedback.link.velocity_rad_per_s));
    EXPECT_TRUE(SameBits(dut.motor1_torque_Nm, feedback.motor1_torque_Nm));
    EXPECT_TRUE(SameBits(dut.motor2_torque_Nm, feedback.motor2_torque_Nm));
    EXPECT_EQ(dut.health, feedback.health);
    for (int j = 0; j < 3; ++j) EXPECT_EQ(dut.drive_error[j], feedback.drive_error[j]);
    EXPECT_EQ(dut.frames_ignored, feedback.frames_ignored);
  }
}

}  // namespace
}  // namespace vsa::lcm_bridge
