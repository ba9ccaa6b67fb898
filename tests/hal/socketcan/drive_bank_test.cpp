// SPDX-License-Identifier: Apache-2.0
// The three-node drive bank (sim_plant/can_drives), kept beside the master's tests for now.
#include "vsa/can_drives/drive_bank.h"

#include <gtest/gtest.h>

#include <string>

#include "fake_plant.h"
#include "in_process_bus.h"

namespace vsa {
namespace {

using testing_can::FakePlant;

int Count(const DriveFrames& out, odrive::Cmd cmd) {
  int n = 0;
  for (const CanFrame& f : out) n += odrive::CmdOf(f.id) == static_cast<std::uint8_t>(cmd);
  return n;
}

class DriveBankTest : public ::testing::Test {
 protected:
  void Arm(DriveBank* bank) {
    DriveFrames out;
    for (std::uint8_t node : {std::uint8_t{1}, std::uint8_t{2}}) {
      bank->OnFrame(odrive::Encode(node, odrive::SetControllerMode{1, 1}), now_us_, &out);
      bank->OnFrame(odrive::Encode(node, odrive::SetAxisState{8}), now_us_, &out);
    }
  }
  void Torques(DriveBank* bank, float tau1, float tau2, DriveFrames* out) {
    bank->OnFrame(odrive::Encode(1, odrive::SetInputTorque{tau1}), now_us_, out);
    bank->OnFrame(odrive::Encode(2, odrive::SetInputTorque{tau2}), now_us_, out);
  }

  CanBusConfig config_ = testing_can::TorqueModeBus();
  FakePlant plant_;
  std::uint64_t now_us_ = 1000000;
};

TEST_F(DriveBankTest, LockstepStepsOncePerPairAndAnswersWithEveryNodesEstimates) {
  DriveBank dut(config_, DriveTiming::kLockstep, 0.001, &plant_);
  dut.Reset(now_us_);
  Arm(&dut);
  DriveFrames out;
  dut.OnFrame(odrive::Encode(1, odrive::SetInputTorque{1.0f}), now_us_, &out);
  dut.OnFrame(odrive::Encode(1, odrive::SetInputTorque{2.0f}), now_us_, &out);
  EXPECT_EQ(plant_.steps, 0);  // motor 2 has not had its torque yet
  dut.OnFrame(odrive::Encode(2, odrive::SetInputTorque{0.05f}), now_us_, &out);
  EXPECT_EQ(plant_.steps, 1);
  EXPECT_DOUBLE_EQ(plant_.last_command.motor1_torque_Nm, 2.0);
  EXPECT_TRUE(plant_.last_command.enable);
  EXPECT_EQ(Count(out, odrive::Cmd::kGetEncoderEstimates), 3);
  EXPECT_EQ(dut.stats().steps, 1u);
}

TEST_F(DriveBankTest, LockstepSendsTorquesAtTheirRate) {
  DriveBank dut(config_, DriveTiming::kLockstep, 0.001, &plant_);  // 100 Hz torques: every 10th step
  dut.Reset(now_us_);
  Arm(&dut);
  DriveFrames out;
  for (int i = 0; i < 20; ++i) {
    Torques(&dut, 0.0f, 0.0f, &out);
    out.Clear();
  }
  int torque_frames = 0;
  for (int i = 0; i < 10; ++i) {
    Torques(&dut, 0.0f, 0.0f, &out);
    torque_frames += Count(out, odrive::Cmd::kGetTorques);
    out.Clear();
  }
  EXPECT_EQ(torque_frames, 2);  // one per motor node
}

TEST_F(DriveBankTest, RealTimeFollowsTheClockWithEstimatesAtTheEncoderRate) {
  config_.drives.encoder_rate_hz = 500.0;
  config_.drives.motor2_encoder_rate_hz = 125.0;  // motor 2 at its own rate
  DriveBank dut(config_, DriveTiming::kRealTime, 0.001, &plant_);
  dut.Reset(now_us_);
  DriveFrames out;
  int estimates = 0, motor2_estimates = 0;
  for (int i = 0; i < 100; ++i) {
    now_us_ += 1000;
    dut.Advance(now_us_, &out);
    estimates += Count(out, odrive::Cmd::kGetEncoderEstimates);
    for (const CanFrame& f : out) {
      motor2_estimates += f.id == odrive::MakeId(2, odrive::Cmd::kGetEncoderEstimates);
    }
    out.Clear();
  }
  EXPECT_EQ(plant_.steps, 100);
  EXPECT_NEAR(estimates, 2 * 50 + 12.5, 3);  // 0.1 s: motor 1 and the link at 500 Hz, motor 2 at 125 Hz
  EXPECT_NEAR(motor2_estimates, 12.5, 1);
  EXPECT_NEAR(plant_.time_s, 0.1, 1e-12);
}

TEST_F(DriveBankTest, RealTimeCatchUpIsBoundedAndCounted) {
  DriveBank dut(config_, DriveTiming::kRealTime, 0.001, &plant_);
  dut.Reset(now_us_);
  DriveFrames out;
  now_us_ += 200000;  // woke 200 ticks late
  dut.Advance(now_us_, &out);
  EXPECT_EQ(plant_.steps, 50);
  EXPECT_GT(dut.stats().late_ticks, 100u);
  EXPECT_EQ(Count(out, odrive::Cmd::kGetEncoderEstimates), 3);  // the latest only
}

TEST_F(DriveBankTest, SilentNodesNeitherHearNorSpeak) {
  DriveBank dut(config_, DriveTiming::kLockstep, 0.001, &plant_);
  dut.Reset(now_us_);
  Arm(&dut);
  dut.SetSilent(2, true);  // the link encoder
  DriveFrames out;
  Torques(&dut, 0.0f, 0.0f, &out);
  EXPECT_EQ(Count(out, odrive::Cmd::kGetEncoderEstimates), 2);
  out.Clear();
  dut.SetSilent(-1, true);
  Torques(&dut, 0.0f, 0.0f, &out);
  dut.Advance(now_us_ + 1000000, &out);
  EXPECT_EQ(out.count, 0);
  EXPECT_EQ(plant_.steps, 1);
  // Unheard, the watchdogs still run: the motors fell back to idle.
  EXPECT_FALSE(dut.node(0).closed_loop());
  dut.SetSilent(-1, false);
  dut.Advance(now_us_ + 1200000, &out);
  EXPECT_EQ(Count(out, odrive::Cmd::kHeartbeat), 3);
}

TEST_F(DriveBankTest, FramesForOtherNodesAreCounted) {
  DriveBank dut(config_, DriveTiming::kLockstep, 0.001, &plant_);
  dut.Reset(now_us_);
  DriveFrames out;
  dut.OnFrame(odrive::Encode(7, odrive::SetInputTorque{1.0f}), now_us_, &out);
  CanFrame ext = odrive::Encode(1, odrive::SetInputTorque{1.0f});
  ext.id |= kCanEffFlag;
  dut.OnFrame(ext, now_us_, &out);
  EXPECT_EQ(dut.stats().unknown_node, 2u);
  EXPECT_EQ(dut.frames_ignored(), 2u);
  EXPECT_EQ(dut.IndexOfNode(3), 2);
  EXPECT_EQ(dut.IndexOfNode(9), -1);
}

// Faults on purpose from a schedule, keyed to the cycle = motor 1's Set_Input_Torque frames.
TEST_F(DriveBankTest, AScheduleSilencesNodesForItsWindowKeyedToMotor1sTorqueFrames) {
  sim::FaultSchedule faults;
  std::string error;
  ASSERT_TRUE(sim::ParseFaultSchedule("silent 5 8 motor2 0\n", &faults, &error)) << error;
  DriveBank dut(config_, DriveTiming::kLockstep, 0.001, &plant_);
  dut.SetFaults(&faults);
  dut.Reset(now_us_);
  Arm(&dut);
  DriveFrames out;
  for (int cycle = 1; cycle <= 10; ++cycle) {
    Torques(&dut, 0.0f, 0.0f, &out);
    SCOPED_TRACE("cycle " + std::to_string(cycle));
    EXPECT_EQ(dut.fault_cycle(), cycle);
    const bool silent = cycle >= 5 && cycle < 8;
    EXPECT_EQ(dut.silent(1), silent);
    EXPECT_FALSE(dut.silent(0));
    // Motor 2 silent: motor 1 alone steps the plant, motor 2's estimates are not sent.
    EXPECT_EQ(Count(out, odrive::Cmd::kGetEncoderEstimates), silent ? 2 : 3);
    out.Clear();
  }
  EXPECT_EQ(plant_.steps, 10);
}

TEST_F(DriveBankTest, AScheduleRaisesAnAxisErrorOnceAndRefusesClosedLoopForItsWindow) {
  sim::FaultSchedule faults;
  std::string error;
  ASSERT_TRUE(sim::ParseFaultSchedule("axis_error 3 0 motor1 4096\nrefuse_closed_loop 6 9 motor2 1\n", &faults,
                                      &error)) << error;
  DriveBank dut(config_, DriveTiming::kLockstep, 0.001, &plant_);
  dut.SetFaults(&faults);
  dut.Reset(now_us_);
  Arm(&dut);
  DriveFrames out;
  for (int cycle = 1; cycle <= 10; ++cycle) {
    Torques(&dut, 0.0f, 0.0f, &out);
    SCOPED_TRACE("cycle " + std::to_string(cycle));
    // Raised at 3, latched until Clear_Errors (sent in cycle 4), and not raised again.
    EXPECT_EQ(dut.node(0).axis_error() != 0, cycle == 3 || cycle == 4);
    EXPECT_EQ(dut.node(0).closed_loop(), cycle < 3);
    if (cycle == 4) dut.OnFrame(odrive::Encode(1, odrive::ClearErrors{}), now_us_, &out);  // cleared: once only
    if (cycle >= 6 && cycle < 9) {
      EXPECT_NE(dut.node(1).axis_error() & 1u, 0u);
      dut.OnFrame(odrive::Encode(2, odrive::ClearErrors{}), now_us_, &out);  // persists through it
      dut.OnFrame(odrive::Encode(2, odrive::SetAxisState{8}), now_us_, &out);
      EXPECT_FALSE(dut.node(1).closed_loop());
    }
    if (cycle == 9) {
      dut.OnFrame(odrive::Encode(2, odrive::ClearErrors{}), now_us_, &out);  // the window over: it clears
      EXPECT_EQ(dut.node(1).axis_error(), 0u);
    }
    out.Clear();
  }
}

TEST_F(DriveBankTest, ADropScheduleLosesEstimateFramesAtItsSeededRate) {
  sim::FaultSchedule faults;
  std::string error;
  ASSERT_TRUE(sim::ParseFaultSchedule("seed 4\ndrop 1 0 link 50\n", &faults, &error)) << error;
  DriveBank dut(config_, DriveTiming::kLockstep, 0.001, &plant_);
  dut.SetFaults(&faults);
  dut.Reset(now_us_);
  Arm(&dut);
  DriveFrames out;
  int link_estimates = 0;
  for (int cycle = 1; cycle <= 400; ++cycle) {
    Torques(&dut, 0.0f, 0.0f, &out);
    for (const CanFrame& f : out) {
      link_estimates += odrive::NodeOf(f.id) == 3 &&
                        odrive::CmdOf(f.id) == static_cast<std::uint8_t>(odrive::Cmd::kGetEncoderEstimates);
    }
    out.Clear();
  }
  // 50 % of 400: 200, binomial std 10; within 5 std.
  EXPECT_NEAR(link_estimates, 200, 50);
}

}  // namespace
}  // namespace vsa
