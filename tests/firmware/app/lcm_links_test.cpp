// SPDX-License-Identifier: Apache-2.0
// The firmware's LCM helper threads against a producer on this thread (the control thread's
// part), over memq://: every sample and event handed over is published once, in order of the
// rings, and Stop publishes what was still queued. Run under TSan by `vsa test` (tier tsan).
#include "vsa/app/lcm_links.h"

#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <string>
#include <thread>

namespace vsa::app {
namespace {

TEST(TelemetryPublisherTest, PublishesEverySampleAndEventHandedOverAcrossThreads) {
  auto queues = std::make_unique<AppQueues>();
  TelemetryPublisher dut("memq://", *queues);
  std::string error;
  ASSERT_TRUE(dut.Start(&error)) << error;
  // Five times the telemetry ring: the producer waits for the publisher as the loop would not
  // (it drops instead), so every sample must come out.
  constexpr int kSamples = 5 * 1024;
  constexpr int kEvents = 200;
  int events_pushed = 0;
  for (int i = 0; i < kSamples; ++i) {
    lcm_bridge::TelemetrySample sample;
    sample.utime_us = static_cast<std::uint64_t>(i) * 1000;
    sample.status.cycle = static_cast<std::uint64_t>(i);
    while (!queues->telemetry.TryPush(sample)) queues->publisher_bell.Ring();
    if (i % (kSamples / kEvents) == 0 && events_pushed < kEvents) {
      lcm_bridge::Event event;
      event.cycle = static_cast<std::uint64_t>(i);
      while (!queues->events.TryPush(event)) queues->publisher_bell.Ring();
      ++events_pushed;
    }
    if (i % 16 == 0) queues->publisher_bell.Ring();
  }
  dut.Stop();  // publishes what is still queued
  EXPECT_EQ(dut.telemetry_sent(), static_cast<std::uint64_t>(kSamples));
  EXPECT_EQ(dut.events_sent(), static_cast<std::uint64_t>(events_pushed));
  EXPECT_EQ(dut.send_failures(), 0u);
}

TEST(TelemetryPublisherTest, AnswersAnIdentityRequestFromAnotherThread) {
  auto queues = std::make_unique<AppQueues>();
  TelemetryPublisher dut("memq://", *queues, "knee");
  lcm_bridge::IdentityInfo info;
  info.actuator = std::string("knee");
  info.version = std::string("v1.2-3-gabcdef0-dirty");
  dut.EnableIdentity(info, 0.5);
  std::string error;
  ASSERT_TRUE(dut.Start(&error)) << error;
  lcm_bridge::TelemetrySample sample;
  sample.status.cycle = 1;
  ASSERT_TRUE(queues->telemetry.TryPush(sample));
  // As the command receiver does on a request: the flag, then the bell.
  queues->identity_requested.store(true);
  queues->publisher_bell.Ring();
  for (int i = 0; i < 500 && dut.identity_sent() == 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  dut.Stop();
  EXPECT_GE(dut.identity_sent(), 1u);
  EXPECT_FALSE(queues->identity_requested.load());
  EXPECT_EQ(dut.send_failures(), 0u);
}

TEST(CommandReceiverTest, StartsAndStopsItsThreadPromptlyWithNothingReceived) {
  auto queues = std::make_unique<AppQueues>();
  for (int round = 0; round < 20; ++round) {
    CommandReceiver dut("memq://", *queues);
    std::string error;
    ASSERT_TRUE(dut.Start(&error)) << error;
    dut.Stop();
    EXPECT_EQ(dut.received(), 0u);
  }
  ActuatorCommand command;
  EXPECT_FALSE(queues->commands.TryPop(&command));
}

}  // namespace
}  // namespace vsa::app
