// SPDX-License-Identifier: Apache-2.0
// The `socketcan` HAL against vsa_can_drives (the plant as three ODrive nodes) over vcan0:
// bring-up, cycles, a silent plant, an axis error, the drives' watchdog, garbage on the bus.
// Needs vcan0: run through host_tools/vm/vcan-run (ctest label vcan). Behaviour only: every
// wait is bounded generously, nothing asserts how long it took.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <string>

#include "drives_process.h"
#include "vsa/can/odrive_codec.h"
#include "vsa/hal/socketcan/can_bus_config_file.h"
#include "vsa/hal/socketcan/can_socket.h"
#include "vsa/hal/socketcan/socketcan_hal.h"

namespace vsa {
namespace {

using vcan_test::DrivesProcess;

constexpr const char* kIface = "vcan0";
constexpr double kWaitS = 30.0;  // bound on any wait; the VM is slow

std::string ConfigPath() { return std::string(VSA_SOURCE_DIR) + "/tests/vcan/can_bus_vcan.yaml"; }

bool Has(std::uint32_t health, std::uint32_t bit) { return (health & bit) != 0; }
// Healthy but for staleness: a late Read is the VM's timing, not the behaviour under test.
bool Sound(const Feedback& fb) { return (fb.health & ~kHealthFeedbackStale) == 0; }

class VcanDrivesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const CanBusConfigLoad load = LoadCanBusConfig(ConfigPath());
    ASSERT_TRUE(load.ok) << load.error;
    config_ = load.config;
    std::string error;
    ASSERT_TRUE(drives_.Start(std::string(VSA_BINARY_DIR) + "/sim_plant/can_drives/vsa_can_drives",
                              {"--iface", kIface, "--lockstep", "--small-spring", "--control-stdin", "--can-config",
                               ConfigPath()},
                              kWaitS, &error))
        << error;
    dut_ = std::make_unique<SocketCanHal>(kIface, config_, CanDriveSetup{});
  }
  void TearDown() override {
    if (dut_) dut_->Stop();
    drives_.Stop();
  }

  void Start() {
    const char* reason = nullptr;
    ASSERT_TRUE(dut_->Start(&reason)) << reason;
  }
  Feedback Cycle(const MotorCommand& command) {
    dut_->Write(command);
    Feedback fb;
    dut_->Read(&fb);
    return fb;
  }
  std::string Control(const std::string& line, const std::string& expect = "ok") {
    std::string answer;
    EXPECT_TRUE(drives_.Command(line, expect, kWaitS, &answer)) << line << " -> " << answer;
    return answer;
  }
  // Cycles until `done(feedback)` or the bound; the feedback that satisfied it.
  template <typename Pred>
  bool CycleUntil(const MotorCommand& command, Pred done, Feedback* fb) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(kWaitS);
    while (std::chrono::steady_clock::now() < deadline) {
      *fb = Cycle(command);
      if (done(*fb)) return true;
    }
    return false;
  }

  CanBusConfig config_;
  DrivesProcess drives_;
  std::unique_ptr<SocketCanHal> dut_;
  const MotorCommand hold_{0.0, 0.0, true};
};

TEST_F(VcanDrivesTest, BringsTheDrivesUpAndRunsCycles) {
  Start();
  EXPECT_NE(Control("stats", "stats").find("node1=CLOSED_LOOP_CONTROL/0x00000000"), std::string::npos);
  Feedback fb;
  ASSERT_TRUE(CycleUntil(hold_, [](const Feedback& f) { return f.health == 0; }, &fb)) << fb.health;
  int sound = 0, fresh = 0;
  for (int i = 0; i < 200; ++i) {
    fb = Cycle(MotorCommand{0.5, 0.0, true});
    sound += Sound(fb);
    fresh += !Has(fb.health, kHealthFeedbackStale);
    ASSERT_TRUE(std::isfinite(fb.motor1.position_rad) && std::isfinite(fb.link.position_rad));
  }
  EXPECT_EQ(sound, 200);
  EXPECT_GT(fresh, 0);  // lockstep: a Read finds the step's estimates (unless the VM stalled past read_timeout_s)
  EXPECT_GT(fb.motor1.velocity_rad_per_s, 0.0);  // positive torque turns motor 1 forward
  EXPECT_EQ(fb.frames_ignored, 0u);
  for (std::uint32_t e : fb.drive_error) EXPECT_EQ(e, 0u);
  dut_->Stop();
  Feedback after;
  ASSERT_TRUE(CycleUntil(MotorCommand{}, [](const Feedback&) { return true; }, &after));
  const std::string stats = Control("stats", "stats");
  EXPECT_NE(stats.find("node1=IDLE"), std::string::npos) << stats;
  EXPECT_NE(stats.find("node2=IDLE"), std::string::npos) << stats;
}

TEST_F(VcanDrivesTest, BringUpWithoutDrivesFailsNamingTheNode) {
  Control("silence motor2");
  CanBusConfig quick = config_;
  quick.master.bringup_timeout_s = 1.0;
  SocketCanHal dut(kIface, quick, CanDriveSetup{});
  const char* reason = nullptr;
  ASSERT_FALSE(dut.Start(&reason));
  EXPECT_NE(std::string(reason).find("node 2 (motor2): no heartbeat"), std::string::npos) << reason;
}

TEST_F(VcanDrivesTest, APlantThatStopsAnsweringShowsInHealthWithinThreeCycles) {
  Start();
  Feedback fb;
  ASSERT_TRUE(CycleUntil(hold_, [](const Feedback& f) { return f.health == 0; }, &fb));
  Control("silence all");
  int cycles = 0;
  for (; cycles < 3; ++cycles) {
    fb = Cycle(hold_);
    if (fb.health != 0) break;
  }
  EXPECT_LT(cycles, 3) << "no health bit in 3 cycles";
  EXPECT_TRUE(Has(fb.health, kHealthFeedbackStale)) << fb.health;
  // Long enough silent, the nodes are lost.
  ASSERT_TRUE(CycleUntil(hold_, [](const Feedback& f) { return Has(f.health, kHealthFeedbackLost); }, &fb));
}

TEST_F(VcanDrivesTest, ADrivesAxisErrorIsReportedWithItsBits) {
  Start();
  Feedback fb;
  ASSERT_TRUE(CycleUntil(hold_, [](const Feedback& f) { return f.health == 0; }, &fb));
  Control("error motor2 0x1000");  // CURRENT_LIMIT_VIOLATION
  ASSERT_TRUE(CycleUntil(hold_, [](const Feedback& f) { return f.drive_error[kMotor2Node] != 0; }, &fb));
  EXPECT_EQ(fb.drive_error[kMotor2Node], odrive::kErrorCurrentLimitViolation);
  EXPECT_EQ(fb.drive_error[kMotor1Node], 0u);
  EXPECT_TRUE(Has(fb.health, kHealthDriveFault));
  ASSERT_TRUE(CycleUntil(hold_, [](const Feedback& f) { return Has(f.health, kHealthDriveNotReady); }, &fb));
  // Disable and enable again: errors cleared, closed loop again.
  Cycle(MotorCommand{});
  ASSERT_TRUE(CycleUntil(hold_, [](const Feedback& f) { return f.health == 0; }, &fb)) << fb.health;
  EXPECT_EQ(fb.drive_error[kMotor2Node], 0u);  // cleared by the re-enable
}

TEST_F(VcanDrivesTest, TheDrivesWatchdogTripsWhenTheFirmwareStopsSending) {
  Start();
  Feedback fb;
  ASSERT_TRUE(CycleUntil(hold_, [](const Feedback& f) { return f.health == 0; }, &fb));
  // No more Write(): the drives fall back to idle by themselves.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(kWaitS);
  bool tripped = false;
  while (!tripped && std::chrono::steady_clock::now() < deadline) {
    dut_->Read(&fb);
    tripped = (fb.drive_error[kMotor1Node] & odrive::kErrorWatchdogTimerExpired) != 0 &&
              (fb.drive_error[kMotor2Node] & odrive::kErrorWatchdogTimerExpired) != 0;
  }
  ASSERT_TRUE(tripped) << std::hex << fb.drive_error[0] << " " << fb.drive_error[1];
  EXPECT_TRUE(Has(fb.health, kHealthDriveNotReady));
  EXPECT_EQ(fb.drive_error[kLinkNode], 0u);  // the encoder node has no watchdog to trip
  const std::string stats = Control("stats", "stats");
  EXPECT_NE(stats.find("node1=IDLE/0x01000000"), std::string::npos) << stats;
  EXPECT_NE(stats.find("node2=IDLE/0x01000000"), std::string::npos) << stats;
}

TEST_F(VcanDrivesTest, GarbageOnTheBusChangesNothingAndIsCounted) {
  Start();
  Feedback fb;
  ASSERT_TRUE(CycleUntil(hold_, [](const Feedback& f) { return f.health == 0; }, &fb));
  const Feedback before = fb;
  CanSocket garbage;
  std::string error;
  ASSERT_TRUE(garbage.Open(kIface, nullptr, 0, &error)) << error;
  using namespace odrive;
  CanFrame short_estimate = Encode(1, EncoderEstimates{1000.0f, 1000.0f});
  short_estimate.len = 5;
  CanFrame long_clear = Encode(2, ClearErrors{});
  long_clear.len = 8;
  CanFrame short_torque = Encode(2, SetInputTorque{25.0f});
  short_torque.len = 2;
  CanFrame unknown = Encode(3, SetInputTorque{1.0f});
  unknown.id = MakeId(3, static_cast<Cmd>(0x1E));
  CanFrame short_heartbeat = Encode(3, Heartbeat{0xFFFFFFFFu, 1, 0, false});
  short_heartbeat.len = 3;
  const CanFrame other_node = Encode(9, SetInputTorque{25.0f});  // filtered by the kernel
  const CanFrame ours[] = {short_estimate, long_clear, short_torque, unknown, short_heartbeat};
  for (const CanFrame& f : ours) ASSERT_EQ(garbage.Send(f), CanSocket::SendResult::kSent);
  ASSERT_EQ(garbage.Send(other_node), CanSocket::SendResult::kSent);
  const std::uint32_t expected = before.frames_ignored + 5;
  ASSERT_TRUE(CycleUntil(hold_, [&](const Feedback& f) { return f.frames_ignored >= expected; }, &fb));
  for (int i = 0; i < 20; ++i) fb = Cycle(hold_);
  EXPECT_EQ(fb.frames_ignored, expected);
  EXPECT_TRUE(Sound(fb)) << fb.health;
  for (std::uint32_t e : fb.drive_error) EXPECT_EQ(e, 0u);
  EXPECT_NEAR(fb.motor1.position_rad, before.motor1.position_rad, 0.01);  // held, not thrown by 1000 rev
  // The drives ignored and counted them too (all five carry our node ids).
  const std::string stats = Control("stats", "stats");
  EXPECT_NE(stats.find("ignored=5 "), std::string::npos) << stats;
  EXPECT_NE(stats.find("node1=CLOSED_LOOP_CONTROL/0x00000000"), std::string::npos) << stats;
  EXPECT_NE(stats.find("node2=CLOSED_LOOP_CONTROL/0x00000000"), std::string::npos) << stats;
}

}  // namespace
}  // namespace vsa
