// SPDX-License-Identifier: Apache-2.0
// The three-node drive bank (sim_plant/can_drives), kept beside the master's tests for now.
#include "vsa/can_drives/drive_bank.h"

#include <gtest/gtest.h>

#include "sdo_frame.h"

#include <cstdio>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>

#include "fake_plant.h"
#include "in_process_bus.h"
#include "vsa/can_drives/drive_nvm.h"
#include "vsa/hal/socketcan/drive_endpoints.h"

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

TEST_F(DriveBankTest, LockstepSendsEachMotorsErrorStatusAtTheErrorRate) {
  config_.drives.error_rate_hz = 50.0;  // every 20th 1 ms step
  DriveBank dut(config_, DriveTiming::kLockstep, 0.001, &plant_);
  dut.Reset(now_us_);
  Arm(&dut);
  DriveFrames out;
  int error_frames = 0;
  for (int i = 0; i < 100; ++i) {
    Torques(&dut, 0.0f, 0.0f, &out);
    for (const CanFrame& f : out) {
      if (odrive::CmdOf(f.id) != static_cast<std::uint8_t>(odrive::Cmd::kGetError)) continue;
      ++error_frames;
      EXPECT_NE(static_cast<int>(odrive::NodeOf(f.id)), static_cast<int>(config_.nodes.link_node_id));  // the link encoder has no axis to fault
      EXPECT_EQ((dut.stats().steps) % 20, 0u);
    }
    out.Clear();
  }
  EXPECT_EQ(error_frames, 2 * 5);
}

TEST_F(DriveBankTest, WithoutAnErrorRateNoErrorStatusIsSent) {
  config_.drives.error_rate_hz = 0.0;
  DriveBank dut(config_, DriveTiming::kLockstep, 0.001, &plant_);
  dut.Reset(now_us_);
  Arm(&dut);
  DriveFrames out;
  int error_frames = 0;
  for (int i = 0; i < 100; ++i) {
    Torques(&dut, 0.0f, 0.0f, &out);
    error_frames += Count(out, odrive::Cmd::kGetError);
    out.Clear();
  }
  EXPECT_EQ(error_frames, 0);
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
  EXPECT_EQ(Count(out, odrive::Cmd::kGetEncoderEstimates), 6);  // those of the last two steps: a reader sees it skipped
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

// ------------------------------------------------------------------ the drives' settings over CAN

int CountOf(const DriveFrames& out, std::uint8_t node, odrive::Cmd cmd) {
  int n = 0;
  for (const CanFrame& f : out) n += f.id == odrive::MakeId(node, cmd);
  return n;
}

using testing_can::Sdo;

class DriveBankSettingsTest : public DriveBankTest {
 protected:
  void SetUp() override {
    const DriveEndpointsLoad load =
        LoadDriveEndpoints(std::string(VSA_SOURCE_DIR) + "/config/odrive_endpoints_emulated_0.6.10.json");
    ASSERT_TRUE(load.ok) << load.error;
    file_ = load.endpoints;
    endpoints_ = EmulatedEndpointsFrom(file_);
    setup_.vel_limit_rev_per_s[0] = 3.25f;
    setup_.vel_limit_rev_per_s[1] = 95.5f;
  }
  DriveBankSettings Settings(DriveSettingsStart start) const { return DriveBankSettings{start, setup_, &endpoints_}; }
  std::uint16_t Id(const std::string& name) const { return file_.endpoints.at(name).id; }
  EndpointType Type(const std::string& name) const {
    EndpointType type = EndpointType::kFloat;
    EXPECT_TRUE(ParseEndpointType(file_.endpoints.at(name).type.c_str(), &type));
    return type;
  }
  std::optional<double> Read(DriveBank* bank, std::uint8_t node, const std::string& name) {
    DriveFrames out;
    bank->OnFrame(Sdo(node, odrive::RxSdo::kRead, Id(name)), now_us_, &out);
    if (out.count != 1 || out.frames[0].id != odrive::MakeId(node, odrive::Cmd::kTxSdo)) return std::nullopt;
    odrive::TxSdo answer;
    EXPECT_EQ(odrive::Decode(out.frames[0], &answer), odrive::DecodeStatus::kOk);
    EXPECT_EQ(answer.endpoint_id, Id(name));
    return DecodeEndpointValue(Type(name), answer.value_bits);
  }
  void Write(DriveBank* bank, std::uint8_t node, const std::string& name, double value, DriveFrames* out) {
    bank->OnFrame(Sdo(node, odrive::RxSdo::kWrite, Id(name), EncodeEndpointValue(Type(name), value)), now_us_, out);
  }
  std::uint8_t NodeId(int index) const {
    const int ids[3] = {config_.nodes.motor1_node_id, config_.nodes.motor2_node_id, config_.nodes.link_node_id};
    return static_cast<std::uint8_t>(ids[index]);
  }

  DriveEndpoints file_;
  EmulatedEndpoints endpoints_;
  CanDriveSetup setup_;
};

TEST_F(DriveBankSettingsTest, ConfiguredDrivesHoldEveryRequiredSettingOverCan) {
  DriveBank dut(config_, DriveTiming::kLockstep, 0.001, &plant_, Settings(DriveSettingsStart::kConfigured));
  dut.Reset(now_us_);
  const RequiredDriveSettings required = RequiredSettings(config_, setup_);
  DriveCheckPlan plan;
  std::string error;
  ASSERT_TRUE(ResolveDriveCheck(required, file_, &plan, &error)) << error;
  ASSERT_GT(plan.count, 20);
  for (int i = 0; i < plan.count; ++i) {
    const DriveSettingCheck& c = plan.items[i];
    SCOPED_TRACE(std::string(c.setting.path) + " on node index " + std::to_string(c.setting.node_index));
    const std::optional<double> value = Read(&dut, NodeId(c.setting.node_index), c.setting.path);
    ASSERT_TRUE(value.has_value());
    EXPECT_TRUE(EndpointValueMatches(c.type, c.setting.value, *value)) << "read " << *value << ", wanted " << c.setting.value;
  }
  EXPECT_EQ(dut.frames_ignored(), 0u);
}

TEST_F(DriveBankSettingsTest, FactoryDrivesHoldTheVendorsDefaultsWhereTheFirmwareNeedsOthers) {
  DriveBank dut(config_, DriveTiming::kLockstep, 0.001, &plant_, Settings(DriveSettingsStart::kFactory));
  dut.Reset(now_us_);
  const std::map<std::string, double> factory = {
      {"axis0.config.can.heartbeat_msg_rate_ms", 100.0}, {"axis0.config.can.encoder_msg_rate_ms", 10.0},
      {"axis0.config.can.torques_msg_rate_ms", 0.0},     {"axis0.config.can.error_msg_rate_ms", 0.0},
      {"axis0.config.can.input_vel_scale", 1000.0},      {"axis0.config.can.input_torque_scale", 1000.0},
      {"axis0.config.enable_watchdog", 0.0},             {"axis0.config.watchdog_timeout", 0.0},
      {"axis0.controller.config.vel_limit", 2.0},
  };
  const RequiredDriveSettings required = RequiredSettings(config_, setup_);
  int differ = 0;
  for (int i = 0; i < required.count; ++i) {
    const DriveSetting& s = required.items[i];
    SCOPED_TRACE(std::string(s.path) + " on node index " + std::to_string(s.node_index));
    const std::optional<double> value = Read(&dut, NodeId(s.node_index), s.path);
    ASSERT_TRUE(value.has_value());
    const double wanted = std::string(s.path) == "axis0.config.can.node_id" ? NodeId(s.node_index) : factory.at(s.path);
    EXPECT_EQ(*value, wanted);
    differ += !EndpointValueMatches(Type(s.path), s.value, *value);
  }
  // On each motor all but node_id and the heartbeat rate (100 ms either way); on the link the
  // encoder rate (its torques and error rates are 0 either way).
  EXPECT_EQ(differ, 2 * 8 + 1);
}

TEST_F(DriveBankSettingsTest, ConfiguredDrivesKeepTheBusConfigsSchedule) {
  // The same traffic as a bank of the CanBusConfig's rates: 1 kHz estimates of motor 1 and the
  // link, motor 2's at 250 Hz, torques 10 Hz, errors 50 Hz, heartbeats 10 Hz (real time, 100 ms
  // after power-on: each message once at the first wake-up, then at its period).
  CanBusConfig bus;  // the shipped defaults
  DriveBank dut(bus, DriveTiming::kRealTime, 0.001, &plant_, Settings(DriveSettingsStart::kConfigured));
  dut.Reset(now_us_);
  DriveFrames out;
  int est[3] = {0, 0, 0}, torques = 0, errors = 0, heartbeats = 0;
  for (int i = 0; i < 100; ++i) {
    now_us_ += 1000;
    dut.Advance(now_us_, &out);
    for (int n = 0; n < 3; ++n) est[n] += CountOf(out, NodeId(n), odrive::Cmd::kGetEncoderEstimates);
    torques += Count(out, odrive::Cmd::kGetTorques);
    errors += Count(out, odrive::Cmd::kGetError);
    heartbeats += Count(out, odrive::Cmd::kHeartbeat);
    out.Clear();
  }
  EXPECT_EQ(est[0], 100);
  EXPECT_EQ(est[1], 1 + 25);
  EXPECT_EQ(est[2], 100);
  EXPECT_EQ(torques, 2 * (1 + 1));
  EXPECT_EQ(errors, 2 * (1 + 5));
  EXPECT_EQ(heartbeats, 3 * (1 + 1));
}

TEST_F(DriveBankSettingsTest, FactoryDrivesSendTheVendorsSchedule) {
  DriveBank dut(config_, DriveTiming::kRealTime, 0.001, &plant_, Settings(DriveSettingsStart::kFactory));
  dut.Reset(now_us_);
  DriveFrames out;
  int estimates = 0, others = 0;
  for (int i = 0; i < 100; ++i) {  // 100 ms: estimates every 10 ms, no torques or errors
    now_us_ += 1000;
    dut.Advance(now_us_, &out);
    estimates += Count(out, odrive::Cmd::kGetEncoderEstimates);
    others += Count(out, odrive::Cmd::kGetTorques) + Count(out, odrive::Cmd::kGetError);
    out.Clear();
  }
  EXPECT_EQ(estimates, 3 * (1 + 10));
  EXPECT_EQ(others, 0);
}

TEST_F(DriveBankSettingsTest, AnEncoderRateOfZeroStopsThatNodesEstimates) {
  DriveBank dut(config_, DriveTiming::kLockstep, 0.001, &plant_, Settings(DriveSettingsStart::kConfigured));
  dut.Reset(now_us_);
  Arm(&dut);
  DriveFrames out;
  Write(&dut, 1, "axis0.config.can.encoder_msg_rate_ms", 0.0, &out);
  EXPECT_EQ(out.count, 0);
  for (int i = 0; i < 10; ++i) {
    Torques(&dut, 0.0f, 0.0f, &out);
    EXPECT_EQ(CountOf(out, 1, odrive::Cmd::kGetEncoderEstimates), 0);
    EXPECT_EQ(CountOf(out, 2, odrive::Cmd::kGetEncoderEstimates), 1);  // TorqueModeBus: every step
    EXPECT_EQ(CountOf(out, 3, odrive::Cmd::kGetEncoderEstimates), 1);
    out.Clear();
  }
  Write(&dut, 1, "axis0.config.can.encoder_msg_rate_ms", 1.0, &out);  // back on
  Torques(&dut, 0.0f, 0.0f, &out);
  EXPECT_EQ(CountOf(out, 1, odrive::Cmd::kGetEncoderEstimates), 1);

  // Real time likewise, motor 2's own rate.
  DriveBank rt(config_, DriveTiming::kRealTime, 0.001, &plant_, Settings(DriveSettingsStart::kConfigured));
  rt.Reset(now_us_);
  out.Clear();
  Write(&rt, 2, "axis0.config.can.encoder_msg_rate_ms", 0.0, &out);
  int motor2 = 0, link = 0;
  for (int i = 0; i < 50; ++i) {
    now_us_ += 1000;
    rt.Advance(now_us_, &out);
    motor2 += CountOf(out, 2, odrive::Cmd::kGetEncoderEstimates);
    link += CountOf(out, 3, odrive::Cmd::kGetEncoderEstimates);
    out.Clear();
  }
  EXPECT_EQ(motor2, 0);
  EXPECT_EQ(link, 50);
}

TEST_F(DriveBankSettingsTest, TheLockstepScheduleFollowsAWrittenRateDeterministically) {
  DriveBank dut(config_, DriveTiming::kLockstep, 0.001, &plant_, Settings(DriveSettingsStart::kConfigured));
  dut.Reset(now_us_);
  Arm(&dut);
  DriveFrames out;
  Write(&dut, 1, "axis0.config.can.torques_msg_rate_ms", 5.0, &out);  // motor 1: every 5th step (motor 2: 10th)
  Write(&dut, 2, "axis0.config.can.error_msg_rate_ms", 0.0, &out);    // motor 2: no Get_Error
  int torques1 = 0, torques2 = 0, errors1 = 0, errors2 = 0;
  for (int i = 1; i <= 40; ++i) {
    Torques(&dut, 0.0f, 0.0f, &out);
    torques1 += CountOf(out, 1, odrive::Cmd::kGetTorques);
    torques2 += CountOf(out, 2, odrive::Cmd::kGetTorques);
    errors1 += CountOf(out, 1, odrive::Cmd::kGetError);
    errors2 += CountOf(out, 2, odrive::Cmd::kGetError);
    if (CountOf(out, 1, odrive::Cmd::kGetTorques) != 0) {
      EXPECT_EQ(dut.stats().steps % 5, 0u);
    }
    out.Clear();
  }
  EXPECT_EQ(torques1, 8);
  EXPECT_EQ(torques2, 4);
  EXPECT_EQ(errors1, 2);  // error_msg_rate_ms 20
  EXPECT_EQ(errors2, 0);
}

TEST_F(DriveBankSettingsTest, SaveConfigurationIsReportedForItsNodeAndRebootsIt) {
  DriveBank dut(config_, DriveTiming::kRealTime, 0.001, &plant_, Settings(DriveSettingsStart::kFactory));
  dut.Reset(now_us_);
  DriveFrames out;
  Write(&dut, 2, "axis0.config.can.input_torque_scale", 100000.0, &out);
  Write(&dut, 2, "axis0.config.can.encoder_msg_rate_ms", 4.0, &out);
  now_us_ += 50000;
  dut.Advance(now_us_, &out);  // mid heartbeat period
  out.Clear();
  dut.OnFrame(odrive::Encode(2, odrive::Reboot{odrive::Reboot::kSaveConfiguration}), now_us_, &out);
  EXPECT_EQ(dut.saves(0), 0u);
  EXPECT_EQ(dut.saves(1), 1u);
  EXPECT_EQ(dut.saves(2), 0u);
  const EndpointStore& store = dut.node(1).settings();
  EXPECT_EQ(store.entry(store.IndexOf("axis0.config.can.input_torque_scale")).boot_value, 100000.0);
  EXPECT_EQ(store.entry(store.IndexOf("axis0.config.can.encoder_msg_rate_ms")).boot_value, 4.0);
  EXPECT_EQ(dut.node(1).reboots(), 1u);
  dut.Advance(now_us_, &out);
  EXPECT_EQ(CountOf(out, 2, odrive::Cmd::kHeartbeat), 1);  // rebooted: its heartbeats start again
  EXPECT_EQ(CountOf(out, 1, odrive::Cmd::kHeartbeat), 0);
  // Not while armed.
  Arm(&dut);
  ASSERT_TRUE(dut.node(1).closed_loop());
  dut.OnFrame(odrive::Encode(2, odrive::Reboot{odrive::Reboot::kSaveConfiguration}), now_us_, &out);
  EXPECT_EQ(dut.saves(1), 1u);
  EXPECT_TRUE(dut.node(1).closed_loop());
}

TEST_F(DriveBankSettingsTest, SettingsLoadedInProcessAreInEffectAtBoot) {
  DriveBank dut(config_, DriveTiming::kLockstep, 0.001, &plant_, Settings(DriveSettingsStart::kConfigured));
  EXPECT_TRUE(dut.SetSetting(0, "axis0.config.can.encoder_msg_rate_ms", 0.0));  // an NVM file's value
  EXPECT_FALSE(dut.SetSetting(0, "axis0.no.such.endpoint", 1.0));
  EXPECT_FALSE(dut.SetSetting(3, "axis0.config.can.encoder_msg_rate_ms", 1.0));
  dut.Reset(now_us_);
  Arm(&dut);
  DriveFrames out;
  Torques(&dut, 0.0f, 0.0f, &out);
  EXPECT_EQ(CountOf(out, 1, odrive::Cmd::kGetEncoderEstimates), 0);
  EXPECT_EQ(CountOf(out, 3, odrive::Cmd::kGetEncoderEstimates), 1);
  EXPECT_EQ(Read(&dut, 1, "axis0.config.can.encoder_msg_rate_ms"), 0.0);
}

// The NVM file (vsa_can_drives --nvm): what save_configuration wrote, a later power-on loads.
TEST_F(DriveBankSettingsTest, ASavedConfigurationIsWrittenToTheNvmFileAndLoadedAtTheNextPowerOn) {
  const std::string path = ::testing::TempDir() + "drive_bank_test_nvm.json";
  std::remove(path.c_str());
  {
    DriveBank dut(config_, DriveTiming::kLockstep, 0.001, &plant_, Settings(DriveSettingsStart::kFactory));
    DriveNvm nvm(path);
    std::string error;
    ASSERT_TRUE(nvm.Load(&dut, &error)) << error;  // none yet: no error
    dut.Reset(now_us_);
    DriveFrames out;
    Write(&dut, 2, "axis0.config.can.input_torque_scale", 100000.0, &out);
    Write(&dut, 2, "axis0.config.can.encoder_msg_rate_ms", 0.0, &out);
    dut.OnFrame(odrive::Encode(2, odrive::Reboot{odrive::Reboot::kSaveConfiguration}), now_us_, &out);
    ASSERT_EQ(dut.saves(1), 1u);
    ASSERT_TRUE(nvm.Save(dut, 1, &error)) << error;
    EXPECT_FALSE(std::ifstream(path + ".tmp").good());  // renamed over the file
  }
  std::ifstream in(path);
  ASSERT_TRUE(in.good());
  std::ostringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find("\"2\""), std::string::npos) << text.str();
  EXPECT_EQ(text.str().find("\"1\""), std::string::npos) << text.str();  // node 1 never saved
  EXPECT_EQ(text.str().find("vbus_voltage"), std::string::npos) << text.str();  // read-only: not configuration

  DriveBank next(config_, DriveTiming::kLockstep, 0.001, &plant_, Settings(DriveSettingsStart::kFactory));
  DriveNvm nvm(path);
  std::string error;
  ASSERT_TRUE(nvm.Load(&next, &error)) << error;
  next.Reset(now_us_);
  EXPECT_EQ(Read(&next, 2, "axis0.config.can.input_torque_scale"), 100000.0);
  EXPECT_EQ(Read(&next, 2, "axis0.config.can.encoder_msg_rate_ms"), 0.0);
  EXPECT_EQ(Read(&next, 1, "axis0.config.can.input_torque_scale"), 1000.0);  // factory
  std::remove(path.c_str());
}

TEST_F(DriveBankSettingsTest, ABadNvmFileIsRefusedNamingTheFileAndTheEntry) {
  DriveBank dut(config_, DriveTiming::kLockstep, 0.001, &plant_, Settings(DriveSettingsStart::kConfigured));
  DriveNvm nvm("nvm.json");
  std::string error;
  EXPECT_FALSE(nvm.Parse("[1, 2]", "nvm.json", &dut, &error));
  EXPECT_NE(error.find("nvm.json: not a drives' NVM file"), std::string::npos) << error;
  EXPECT_FALSE(nvm.Parse(R"({"nodes": {"9": {}}})", "nvm.json", &dut, &error));
  EXPECT_NE(error.find("nodes.9: no such node on this bus (node ids 1, 2, 3)"), std::string::npos) << error;
  EXPECT_FALSE(nvm.Parse(R"({"nodes": {"1": {"axis0.config.can.input_vel_scale": "fast"}}})", "nvm.json", &dut, &error));
  EXPECT_NE(error.find("nodes.1.axis0.config.can.input_vel_scale: must be a number"), std::string::npos) << error;
  EXPECT_FALSE(nvm.Parse(R"({"nodes": {"1": {"vbus_voltage": 24}}})", "nvm.json", &dut, &error));
  EXPECT_NE(error.find("vbus_voltage: not writable"), std::string::npos) << error;
  // Nothing of a refused file is applied, even what came before the bad entry.
  EXPECT_FALSE(nvm.Parse(R"({"nodes": {"1": {"axis0.config.can.input_vel_scale": 5, "axis0.nope": 1}}})", "nvm.json",
                         &dut, &error));
  EXPECT_NE(error.find("nodes.1.axis0.nope: no such endpoint"), std::string::npos) << error;
  EXPECT_EQ(dut.node(0).setting(DriveKey::kInputVelScale), config_.drives.input_vel_scale);
  EXPECT_TRUE(nvm.Parse(R"({"nodes": {"1": {"axis0.config.can.input_vel_scale": 5}}})", "nvm.json", &dut, &error));
  EXPECT_EQ(dut.node(0).setting(DriveKey::kInputVelScale), 5.0);
}

// The firmware's bring-up check (OdriveMaster with the plan of the endpoint file) against the bank.
TEST_F(DriveBankSettingsTest, TheFirmwaresBringUpCheckPassesOnConfiguredDrivesAndRefusesFactoryOnes) {
  setup_.current_limit_A[0] = 15.0f;
  setup_.current_limit_A[1] = 5.0f;
  DriveCheckPlan plan;
  std::string error;
  ASSERT_TRUE(ResolveDriveCheck(RequiredSettings(config_, setup_), file_, &plan, &error)) << error;
  for (DriveSettingsStart start : {DriveSettingsStart::kConfigured, DriveSettingsStart::kFactory}) {
    SCOPED_TRACE(start == DriveSettingsStart::kFactory ? "factory" : "configured");
    FakePlant plant;
    OdriveMaster master(config_, setup_, plan);
    DriveBank bank(config_, DriveTiming::kLockstep, 0.001, &plant, Settings(start));
    std::uint64_t now = now_us_;
    bank.Reset(now);
    master.BeginBringup(now);
    OdriveMaster::BringupStatus status = OdriveMaster::BringupStatus::kRunning;
    for (int i = 0; i < 5000 && status == OdriveMaster::BringupStatus::kRunning; ++i) {
      OdriveMaster::Frames frames;
      status = master.StepBringup(now, &frames);
      for (const CanFrame& f : frames) {
        DriveFrames answers;
        bank.OnFrame(f, now, &answers);
        for (const CanFrame& a : answers) master.OnFrame(a, now);
      }
      now += 1000;
      DriveFrames out;
      bank.Advance(now, &out);
      for (const CanFrame& a : out) master.OnFrame(a, now);
    }
    if (start == DriveSettingsStart::kConfigured) {
      EXPECT_EQ(status, OdriveMaster::BringupStatus::kDone) << master.bringup_failure();
      EXPECT_GT(master.node(0).sdo_replies, 5u);
      EXPECT_TRUE(bank.node(0).closed_loop());
    } else {
      ASSERT_EQ(status, OdriveMaster::BringupStatus::kFailed);
      EXPECT_NE(std::string(master.bringup_failure()).find("input_torque_scale"), std::string::npos)
          << master.bringup_failure();
      EXPECT_FALSE(bank.node(0).closed_loop());
    }
  }
}

}  // namespace
}  // namespace vsa
