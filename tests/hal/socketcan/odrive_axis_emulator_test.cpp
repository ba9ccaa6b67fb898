// SPDX-License-Identifier: Apache-2.0
// The drive emulator (sim_plant/can_drives). Here, beside the master's tests, until
// tests/sim_plant/can_drives has an owner: the two sides of one protocol.
#include "vsa/can_drives/odrive_axis_emulator.h"

#include <gtest/gtest.h>

#include <cmath>

namespace vsa {
namespace {

using odrive::AxisState;

constexpr std::uint8_t kNode = 2;

class OdriveAxisEmulatorTest : public ::testing::Test {
 protected:
  void SetUp() override { dut_.Reset(now_us_); }

  bool Send(const CanFrame& frame) { return dut_.OnFrame(frame, now_us_, &out_); }
  void TorqueMode() {
    Send(odrive::Encode(kNode, odrive::SetControllerMode{static_cast<std::uint32_t>(odrive::ControlMode::kTorque),
                                                         static_cast<std::uint32_t>(odrive::InputMode::kPassthrough)}));
  }
  void Request(AxisState state) {
    Send(odrive::Encode(kNode, odrive::SetAxisState{static_cast<std::uint32_t>(state)}));
  }
  odrive::Heartbeat LastHeartbeat() const {
    odrive::Heartbeat hb;
    for (const CanFrame& f : out_) {
      if (odrive::CmdOf(f.id) == static_cast<std::uint8_t>(odrive::Cmd::kHeartbeat)) {
        EXPECT_EQ(odrive::Decode(f, &hb), odrive::DecodeStatus::kOk);
      }
    }
    return hb;
  }

  CanDrivesConfig drives_;
  OdriveAxisEmulator dut_{kNode, true, drives_};
  std::uint64_t now_us_ = 5000000;
  DriveFrames out_;
};

TEST_F(OdriveAxisEmulatorTest, StartsIdleAndSendsHeartbeatsAtItsRate) {
  dut_.Tick(now_us_, &out_);
  ASSERT_EQ(out_.count, 1);
  EXPECT_EQ(out_.frames[0].id, odrive::MakeId(kNode, odrive::Cmd::kHeartbeat));
  EXPECT_EQ(LastHeartbeat().axis_state, static_cast<std::uint8_t>(AxisState::kIdle));
  EXPECT_TRUE(LastHeartbeat().trajectory_done);
  out_.Clear();
  dut_.Tick(now_us_ + 50000, &out_);
  EXPECT_EQ(out_.count, 0);
  dut_.Tick(now_us_ + 100000, &out_);
  EXPECT_EQ(out_.count, 1);
  EXPECT_EQ(dut_.NextDeadlineUs(), now_us_ + 200000);
}

TEST_F(OdriveAxisEmulatorTest, RefusesClosedLoopInVelocityMode) {
  Send(odrive::Encode(kNode, odrive::SetControllerMode{static_cast<std::uint32_t>(odrive::ControlMode::kVelocity),
                                                       static_cast<std::uint32_t>(odrive::InputMode::kPassthrough)}));
  Request(AxisState::kClosedLoopControl);
  EXPECT_FALSE(dut_.closed_loop());
  EXPECT_EQ(dut_.axis_error(), odrive::kErrorBadConfig);
  dut_.Tick(now_us_, &out_);
  EXPECT_EQ(LastHeartbeat().procedure_result, static_cast<std::uint8_t>(odrive::ProcedureResult::kInvalidState));
}

TEST_F(OdriveAxisEmulatorTest, ClosedLoopInTorqueModeAppliesTheInputTorque) {
  Send(odrive::Encode(kNode, odrive::SetInputTorque{0.5f}));
  EXPECT_EQ(dut_.torque_setpoint_Nm(), 0.0);  // idle: input ignored
  TorqueMode();
  Request(AxisState::kClosedLoopControl);
  ASSERT_TRUE(dut_.closed_loop());
  Send(odrive::Encode(kNode, odrive::SetInputTorque{0.5f}));
  EXPECT_EQ(dut_.torque_setpoint_Nm(), 0.5);
  Request(AxisState::kIdle);
  EXPECT_EQ(dut_.torque_setpoint_Nm(), 0.0);
}

TEST_F(OdriveAxisEmulatorTest, WatchdogDisarmsWithoutTorqueInputsAndTorquesFeedIt) {
  TorqueMode();
  Request(AxisState::kClosedLoopControl);
  const auto watchdog_us = static_cast<std::uint64_t>(drives_.watchdog_timeout_s * 1e6);
  for (int i = 0; i < 10; ++i) {
    now_us_ += watchdog_us / 2;
    Send(odrive::Encode(kNode, odrive::SetInputTorque{0.1f}));
    dut_.Tick(now_us_, &out_);
    ASSERT_TRUE(dut_.closed_loop()) << i;
  }
  now_us_ += watchdog_us + 1;
  dut_.Tick(now_us_, &out_);
  EXPECT_FALSE(dut_.closed_loop());
  EXPECT_EQ(dut_.axis_error(), odrive::kErrorWatchdogTimerExpired);
}

TEST_F(OdriveAxisEmulatorTest, EstopAndInjectedErrorsDisarmUntilCleared) {
  TorqueMode();
  Request(AxisState::kClosedLoopControl);
  Send(odrive::Encode(kNode, odrive::Estop{}));
  EXPECT_FALSE(dut_.closed_loop());
  EXPECT_EQ(dut_.axis_error(), odrive::kErrorEstopRequested);
  Send(odrive::Encode(kNode, odrive::ClearErrors{}));
  EXPECT_EQ(dut_.axis_error(), 0u);

  Request(AxisState::kClosedLoopControl);
  dut_.InjectError(odrive::kErrorMotorOverTemp);
  EXPECT_FALSE(dut_.closed_loop());
  Request(AxisState::kClosedLoopControl);  // refused while the error is active
  EXPECT_FALSE(dut_.closed_loop());
  Send(odrive::Encode(kNode, odrive::ClearErrors{}));
  Request(AxisState::kClosedLoopControl);
  EXPECT_TRUE(dut_.closed_loop());
}

TEST_F(OdriveAxisEmulatorTest, APersistentFaultSurvivesClearErrorsUntilRepaired) {
  TorqueMode();
  dut_.SetPersistentError(odrive::kErrorDcBusUnderVoltage);
  Send(odrive::Encode(kNode, odrive::ClearErrors{}));
  EXPECT_EQ(dut_.axis_error(), odrive::kErrorDcBusUnderVoltage);
  Request(AxisState::kClosedLoopControl);
  EXPECT_FALSE(dut_.closed_loop());
  EXPECT_EQ(dut_.axis_error(), odrive::kErrorDcBusUnderVoltage);  // refused with the active error, not BAD_CONFIG
  dut_.SetPersistentError(0);
  Send(odrive::Encode(kNode, odrive::ClearErrors{}));
  EXPECT_EQ(dut_.axis_error(), 0u);
  Request(AxisState::kClosedLoopControl);
  EXPECT_TRUE(dut_.closed_loop());
}

TEST_F(OdriveAxisEmulatorTest, AnswersRemoteRequests) {
  dut_.SetMeasurement(sim::ShaftReading{2.0 * M_PI, -M_PI}, 0.25);
  Send(odrive::EncodeRequest(kNode, odrive::Cmd::kGetEncoderEstimates));
  Send(odrive::EncodeRequest(kNode, odrive::Cmd::kGetError));
  Send(odrive::EncodeRequest(kNode, odrive::Cmd::kGetTorques));
  Send(odrive::EncodeRequest(kNode, odrive::Cmd::kGetVersion));
  Send(odrive::EncodeRequest(kNode, odrive::Cmd::kHeartbeat));
  ASSERT_EQ(out_.count, 5);
  odrive::EncoderEstimates est;
  ASSERT_EQ(odrive::Decode(out_.frames[0], &est), odrive::DecodeStatus::kOk);
  EXPECT_FLOAT_EQ(est.pos_rev, 1.0f);
  EXPECT_FLOAT_EQ(est.vel_rev_per_s, -0.5f);
  odrive::Torques tq;
  ASSERT_EQ(odrive::Decode(out_.frames[2], &tq), odrive::DecodeStatus::kOk);
  EXPECT_FLOAT_EQ(tq.torque_estimate_Nm, 0.25f);
  odrive::Version version;
  ASSERT_EQ(odrive::Decode(out_.frames[3], &version), odrive::DecodeStatus::kOk);
  EXPECT_EQ(version.fw_major, 0);
  EXPECT_EQ(version.fw_minor, 6);
  EXPECT_EQ(dut_.frames_ignored(), 0u);
}

TEST_F(OdriveAxisEmulatorTest, IgnoresAndCountsWhatARealDriveWouldNotAct) {
  TorqueMode();
  Request(AxisState::kClosedLoopControl);
  CanFrame short_torque = odrive::Encode(kNode, odrive::SetInputTorque{1.0f});
  short_torque.len = 4;
  EXPECT_FALSE(Send(short_torque));
  EXPECT_FALSE(Send(odrive::Encode(kNode, odrive::SetInputTorque{std::nanf("")})));
  EXPECT_FALSE(Send(odrive::Encode(kNode, odrive::SetControllerMode{9, 1})));
  EXPECT_FALSE(Send(odrive::Encode(kNode, odrive::Heartbeat{})));  // drive -> host traffic
  EXPECT_FALSE(Send(odrive::Encode(kNode + 1, odrive::SetInputTorque{1.0f})));  // not ours
  EXPECT_FALSE(Send(odrive::EncodeRequest(kNode, odrive::Cmd::kSetInputTorque)));
  EXPECT_EQ(dut_.frames_ignored(), 6u);
  EXPECT_TRUE(dut_.closed_loop());
  EXPECT_EQ(dut_.torque_setpoint_Nm(), 0.0);
  EXPECT_EQ(dut_.torque_inputs(), 0u);
}

TEST(OdriveLinkEncoderEmulatorTest, HasNoMotorToArm) {
  const CanDrivesConfig drives;
  OdriveAxisEmulator dut(3, false, drives);
  dut.Reset(0);
  DriveFrames out;
  dut.OnFrame(odrive::Encode(3, odrive::SetControllerMode{1, 1}), 0, &out);
  dut.OnFrame(odrive::Encode(3, odrive::SetAxisState{8}), 0, &out);
  EXPECT_FALSE(dut.closed_loop());
  EXPECT_EQ(dut.axis_error(), odrive::kErrorBadConfig);
}

}  // namespace
}  // namespace vsa
