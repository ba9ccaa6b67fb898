// SPDX-License-Identifier: Apache-2.0
#pragma once

// The firmware's two LCM helper threads. Each owns its LCM instance; they talk to the control
// thread only through AppQueues.

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>

#include <lcm/lcm-cpp.hpp>

#include "vsa/app/app_queues.h"
#include "vsa/app/command_auth.h"
#include "vsa/rt/doorbell.h"

namespace vsa::app {

/// Receives actuator commands on VSA_COMMAND, puts each through the CommandGate (decoding; with
/// a key: tag, freshness, sequence) and queues those that pass for the control thread; refusals
/// are counted in AppQueues::link_refused and noted for events.
class CommandReceiver {
 public:
  CommandReceiver(const std::string& lcm_url, AppQueues& queues, const CommandGateOptions& gate = {});
  ~CommandReceiver();
  CommandReceiver(const CommandReceiver&) = delete;
  CommandReceiver& operator=(const CommandReceiver&) = delete;

  bool Start(std::string* error);
  void Stop();
  std::uint64_t received() const { return received_.load(std::memory_order_relaxed); }
  std::uint64_t undecodable() const { return undecodable_.load(std::memory_order_relaxed); }

 private:
  void Loop();
  void OnCommand(const lcm::ReceiveBuffer* buffer, const std::string& channel);

  lcm::LCM lcm_;
  std::string url_;
  AppQueues& queues_;
  CommandGate gate_;  // the receiver thread's alone
  lcm::Subscription* subscription_ = nullptr;
  rt::Doorbell stop_bell_;
  std::atomic<bool> stopping_{false};
  std::thread thread_;
  std::atomic<std::uint64_t> received_{0};
  std::atomic<std::uint64_t> undecodable_{0};
};

/// Translates, encodes and publishes the control thread's telemetry samples (VSA_TELEMETRY) and
/// events (VSA_EVENTS).
class TelemetryPublisher {
 public:
  TelemetryPublisher(const std::string& lcm_url, AppQueues& queues);
  ~TelemetryPublisher();
  TelemetryPublisher(const TelemetryPublisher&) = delete;
  TelemetryPublisher& operator=(const TelemetryPublisher&) = delete;

  bool Start(std::string* error);
  /// Publishes what is still queued, then stops.
  void Stop();
  std::uint64_t telemetry_sent() const { return telemetry_sent_.load(std::memory_order_relaxed); }
  std::uint64_t events_sent() const { return events_sent_.load(std::memory_order_relaxed); }
  /// Messages LCM refused to send (or that did not encode).
  std::uint64_t send_failures() const { return send_failures_.load(std::memory_order_relaxed); }

 private:
  void Loop();
  void Drain();

  lcm::LCM lcm_;
  std::string url_;
  AppQueues& queues_;
  std::atomic<bool> stopping_{false};
  std::thread thread_;
  std::array<std::uint8_t, 2048> buffer_{};
  std::atomic<std::uint64_t> telemetry_sent_{0};
  std::atomic<std::uint64_t> events_sent_{0};
  std::atomic<std::uint64_t> send_failures_{0};
};

}  // namespace vsa::app
