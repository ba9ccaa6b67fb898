// SPDX-License-Identifier: Apache-2.0
// The sim HAL against a fake plant on an in-process LCM (memq://). The fake plant answers on
// the HAL's own I/O thread, as a real plant answers over the network.
#include "vsa/hal/sim_hal.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>
#include <vsa_lcm/motor_command_t.hpp>

#include "alloc_counter.h"
#include "vsa/hal/sim/plant_wire.h"

namespace vsa {
namespace {

// Answers each motor command with feedback that echoes its cycle; link position = cycle / 1000.
// Its handler runs on the HAL's I/O thread (the only thread that handles this LCM).
class FakePlant {
 public:
  explicit FakePlant(lcm::LCM& lcm) : lcm_(lcm) {
    lcm_.subscribe(lcm_bridge::kMotorCommandChannel, &FakePlant::OnCommand, this);
    // memq:// drops messages nobody subscribes to: this keeps feedback published before the
    // HAL subscribes (in Start) queued for it.
    lcm_.subscribeFunction(lcm_bridge::kPlantFeedbackChannel, &Ignore, static_cast<void*>(nullptr));
  }

  void PublishFeedback(std::int64_t cycle) {
    Feedback feedback;
    feedback.utime = static_cast<std::uint64_t>(cycle) * 1000;
    feedback.link.position_rad = 0.001 * static_cast<double>(cycle);
    feedback.health = health.load();
    const vsa_lcm::plant_feedback_t message = lcm_bridge::ToLcm(feedback, cycle);
    lcm_.publish(lcm_bridge::kPlantFeedbackChannel, &message);
  }

  std::vector<vsa_lcm::motor_command_t> Received() {
    std::lock_guard<std::mutex> lock(mutex_);
    return received_;
  }

  std::atomic<bool> answering{true};
  std::atomic<int> drop_next{0};  // lose this many commands, as a busy network would
  std::atomic<std::uint32_t> health{0};

 private:
  static void Ignore(const lcm::ReceiveBuffer*, const std::string&, void*) {}

  void OnCommand(const lcm::ReceiveBuffer*, const std::string&, const vsa_lcm::motor_command_t* message) {
    if (drop_next.load() > 0) {
      drop_next.fetch_sub(1);
      return;
    }
    {
      // Like the real plant: a resent command (the same cycle again) is answered, not re-applied.
      std::lock_guard<std::mutex> lock(mutex_);
      if (received_.empty() || received_.back().cycle != message->cycle) received_.push_back(*message);
    }
    if (answering.load()) PublishFeedback(message->cycle);
  }

  lcm::LCM& lcm_;
  std::mutex mutex_;
  std::vector<vsa_lcm::motor_command_t> received_;
};

SimHalOptions Lockstep() {
  SimHalOptions options;
  options.lockstep = true;
  options.lockstep_timeout_s = 10.0;  // a bound only: answers come at once
  options.start_timeout_s = 10.0;
  return options;
}

class SimHalTest : public ::testing::Test {
 protected:
  lcm::LCM lcm_{"memq://"};
  FakePlant plant_{lcm_};
};

TEST_F(SimHalTest, StartRefusesWithAReasonWhenNoPlantAnswers) {
  SimHalOptions options;
  options.start_timeout_s = 0.02;
  SimHal dut(lcm_, options);
  const char* reason = nullptr;
  EXPECT_FALSE(dut.Start(&reason));
  ASSERT_NE(reason, nullptr);
  EXPECT_NE(std::string(reason).find("VSA_PLANT_FEEDBACK"), std::string::npos) << reason;
}

TEST_F(SimHalTest, LockstepReadReturnsTheAnswerToTheLastWrite) {
  plant_.PublishFeedback(0);  // the plant's beacon before any command
  SimHal dut(lcm_, Lockstep());
  const char* reason = nullptr;
  ASSERT_TRUE(dut.Start(&reason)) << reason;

  Feedback feedback;
  dut.Read(&feedback);
  EXPECT_EQ(feedback.health, 0u);
  EXPECT_EQ(feedback.link.position_rad, 0.0);
  for (int cycle = 1; cycle <= 300; ++cycle) {
    dut.Write({0.01 * cycle, -0.001 * cycle, true});
    dut.Read(&feedback);
    ASSERT_EQ(feedback.health, 0u) << "cycle " << cycle;
    ASSERT_DOUBLE_EQ(feedback.link.position_rad, 0.001 * cycle);
    ASSERT_EQ(feedback.utime, 1000u * static_cast<std::uint64_t>(cycle));
  }
  const auto received = plant_.Received();
  ASSERT_EQ(received.size(), 300u);
  for (int i = 0; i < 300; ++i) {
    EXPECT_EQ(received[i].cycle, i + 1);
    EXPECT_DOUBLE_EQ(received[i].motor1_torque_Nm, 0.01 * (i + 1));
    EXPECT_DOUBLE_EQ(received[i].motor2_torque_Nm, -0.001 * (i + 1));
    EXPECT_TRUE(received[i].enable);
  }
  EXPECT_EQ(dut.counters().lockstep_timeouts, 0u);
}

TEST_F(SimHalTest, LockstepWithoutAnAnswerReportsStaleAndLostAndKeepsTheLastValues) {
  plant_.PublishFeedback(0);
  SimHalOptions options = Lockstep();
  options.lockstep_timeout_s = 0.01;
  SimHal dut(lcm_, options);
  const char* reason = nullptr;
  ASSERT_TRUE(dut.Start(&reason)) << reason;
  Feedback feedback;
  dut.Read(&feedback);
  dut.Write({1.0, 0.0, true});
  dut.Read(&feedback);
  ASSERT_EQ(feedback.health, 0u);

  plant_.answering = false;  // the plant is gone
  for (int i = 0; i < 3; ++i) {
    dut.Write({1.0, 0.0, true});
    dut.Read(&feedback);
    EXPECT_EQ(feedback.health & (kHealthFeedbackStale | kHealthFeedbackLost),
              kHealthFeedbackStale | kHealthFeedbackLost);
    EXPECT_DOUBLE_EQ(feedback.link.position_rad, 0.001);  // the last feedback it had
  }
  EXPECT_EQ(dut.counters().lockstep_timeouts, 3u);

  plant_.answering = true;  // back: the next answer is fresh again
  dut.Write({1.0, 0.0, true});
  dut.Read(&feedback);
  EXPECT_EQ(feedback.health, 0u);
  EXPECT_DOUBLE_EQ(feedback.link.position_rad, 0.005);
}

TEST_F(SimHalTest, LockstepResendsACommandWhoseAnswerDoesNotCome) {
  plant_.PublishFeedback(0);
  SimHalOptions options = Lockstep();
  // Resends every 10 ms: at 1 ms a slow I/O thread (qemu-user, a loaded host) let them fill the
  // send ring, and the answer came with kHealthTxOverrun (seen on the aarch64 tier).
  options.lockstep_resend_s = 0.01;
  SimHal dut(lcm_, options);
  const char* reason = nullptr;
  ASSERT_TRUE(dut.Start(&reason)) << reason;
  Feedback feedback;
  dut.Read(&feedback);
  plant_.drop_next = 2;  // the first send and the first resend are lost
  dut.Write({0.5, 0.0, true});
  dut.Read(&feedback);
  EXPECT_EQ(feedback.health, 0u);
  EXPECT_DOUBLE_EQ(feedback.link.position_rad, 0.001);
  EXPECT_GE(dut.counters().lockstep_resends, 2u);
  const auto received = plant_.Received();
  ASSERT_FALSE(received.empty());
  EXPECT_EQ(received.front().cycle, 1);  // the same command, repeated
  EXPECT_DOUBLE_EQ(received.front().motor1_torque_Nm, 0.5);
}

TEST_F(SimHalTest, RealTimeReadMarksRepeatedFeedbackStale) {
  plant_.PublishFeedback(0);
  SimHalOptions options;
  options.feedback_timeout_s = 1000.0;  // never lost in this test
  options.start_timeout_s = 10.0;
  SimHal dut(lcm_, options);
  const char* reason = nullptr;
  ASSERT_TRUE(dut.Start(&reason)) << reason;
  plant_.answering = false;  // real time: this test publishes feedback itself
  Feedback feedback;
  dut.Read(&feedback);
  EXPECT_EQ(feedback.health, 0u);
  dut.Read(&feedback);  // nothing new arrived
  EXPECT_EQ(feedback.health, static_cast<std::uint32_t>(kHealthFeedbackStale));
}

TEST_F(SimHalTest, RealTimeReadMarksOldFeedbackLost) {
  plant_.PublishFeedback(0);
  SimHalOptions options;
  options.feedback_timeout_s = 1e-9;  // anything is older than this
  options.start_timeout_s = 10.0;
  SimHal dut(lcm_, options);
  const char* reason = nullptr;
  ASSERT_TRUE(dut.Start(&reason)) << reason;
  Feedback feedback;
  dut.Read(&feedback);
  EXPECT_NE(feedback.health & kHealthFeedbackLost, 0u);
}

TEST_F(SimHalTest, PlantHealthBitsPassThrough) {
  plant_.health = kHealthDriveFault;
  plant_.PublishFeedback(0);
  SimHal dut(lcm_, Lockstep());
  const char* reason = nullptr;
  ASSERT_TRUE(dut.Start(&reason)) << reason;
  Feedback feedback;
  dut.Write({});
  dut.Read(&feedback);
  EXPECT_EQ(feedback.health, static_cast<std::uint32_t>(kHealthDriveFault));
}

TEST_F(SimHalTest, StopSendsADisabledZeroTorqueCommand) {
  plant_.PublishFeedback(0);
  {
    SimHal dut(lcm_, Lockstep());
    const char* reason = nullptr;
    ASSERT_TRUE(dut.Start(&reason)) << reason;
    Feedback feedback;
    dut.Write({5.0, 0.05, true});
    dut.Read(&feedback);
    dut.Stop();
    EXPECT_GE(dut.counters().commands_sent, 2u);  // more if a slow answer made it resend
  }
  // The I/O thread sent it; the plant sees it when LCM next dispatches (bounded: 5 s).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (plant_.Received().size() < 2 && std::chrono::steady_clock::now() < deadline) lcm_.handleTimeout(100);
  const auto received = plant_.Received();
  ASSERT_GE(received.size(), 2u) << "the plant never received the stop command within 5 s";
  EXPECT_FALSE(received.back().enable);
  EXPECT_EQ(received.back().motor1_torque_Nm, 0.0);
  EXPECT_EQ(received.back().motor2_torque_Nm, 0.0);
}

TEST_F(SimHalTest, ReadAndWriteDoNotAllocate) {
  plant_.PublishFeedback(0);
  SimHal dut(lcm_, Lockstep());
  const char* reason = nullptr;
  ASSERT_TRUE(dut.Start(&reason)) << reason;
  Feedback feedback;
  dut.Read(&feedback);
  testing::StartCountingAllocations();
  for (int cycle = 1; cycle <= 2000; ++cycle) {
    dut.Write({0.1, 0.0, true});
    dut.Read(&feedback);
  }
  EXPECT_EQ(testing::StopCountingAllocations(), 0);
  EXPECT_EQ(feedback.health, 0u);
}

}  // namespace
}  // namespace vsa
