// SPDX-License-Identifier: Apache-2.0
#include "vsa/app/lcm_links.h"

#include <poll.h>

#include <vsa_lcm/actuator_command_t.hpp>
#include <vsa_lcm/event_t.hpp>
#include <vsa_lcm/telemetry_t.hpp>

#include "vsa/app/lcm/channels.h"
#include "vsa/app/lcm/translate.h"

namespace vsa::app {
namespace {

// How often an idle helper looks at its stop flag.
constexpr int kIdlePollMs = 100;
constexpr double kIdleWaitS = 0.1;

}  // namespace

CommandReceiver::CommandReceiver(const std::string& lcm_url, AppQueues& queues, const CommandGateOptions& gate)
    : lcm_(lcm_url), url_(lcm_url), queues_(queues), gate_(gate) {
  queues_.commands_signed = gate.have_key;
}

CommandReceiver::~CommandReceiver() { Stop(); }

bool CommandReceiver::Start(std::string* error) {
  if (!lcm_.good()) {
    *error = "cannot open LCM on '" + url_ + "' for commands (check --lcm-url)";
    return false;
  }
  subscription_ = lcm_.subscribe(lcm_bridge::kCommandChannel, &CommandReceiver::OnCommand, this);
  if (subscription_ == nullptr) {
    *error = "cannot subscribe to VSA_COMMAND";
    return false;
  }
  subscription_->setQueueCapacity(256);
  thread_ = std::thread(&CommandReceiver::Loop, this);
  return true;
}

void CommandReceiver::Stop() {
  if (!thread_.joinable()) return;
  stopping_.store(true);
  stop_bell_.Ring();
  thread_.join();
}

void CommandReceiver::Loop() {
  pollfd fds[2] = {{lcm_.getFileno(), POLLIN, 0}, {stop_bell_.fd(), POLLIN, 0}};
  while (!stopping_.load()) {
    if (poll(fds, 2, kIdlePollMs) > 0 && (fds[0].revents & POLLIN) != 0) lcm_.handleTimeout(0);
  }
}

void CommandReceiver::OnCommand(const lcm::ReceiveBuffer* buffer, const std::string&) {
  // Everything that is refused is refused here, before the control core sees it; the loop goes on.
  vsa_lcm::actuator_command_t message{};
  const lcm_bridge::LinkRefusal why = gate_.Check(buffer->data, buffer->data_size, WallClockUs(), &message);
  if (why != lcm_bridge::LinkRefusal::kNone) {
    if (why == lcm_bridge::LinkRefusal::kUndecodable) undecodable_.fetch_add(1, std::memory_order_relaxed);
    queues_.link_refused[static_cast<std::size_t>(why)].fetch_add(1, std::memory_order_relaxed);
    lcm_bridge::LinkRefusalNote note;
    note.why = why;
    if (why != lcm_bridge::LinkRefusal::kUndecodable) {
      const ActuatorCommand as_received = lcm_bridge::FromLcm(message);
      note.command_sequence = as_received.sequence;
      note.command_mode = as_received.mode;
    }
    queues_.link_refusals.TryPush(note);  // full: the count above stays exact
    return;
  }
  received_.fetch_add(1, std::memory_order_relaxed);
  if (!queues_.commands.TryPush(lcm_bridge::FromLcm(message))) {
    queues_.commands_dropped.fetch_add(1, std::memory_order_relaxed);
  }
}

TelemetryPublisher::TelemetryPublisher(const std::string& lcm_url, AppQueues& queues)
    : lcm_(lcm_url), url_(lcm_url), queues_(queues) {}

TelemetryPublisher::~TelemetryPublisher() { Stop(); }

bool TelemetryPublisher::Start(std::string* error) {
  if (!lcm_.good()) {
    *error = "cannot open LCM on '" + url_ + "' for telemetry (check --lcm-url)";
    return false;
  }
  thread_ = std::thread(&TelemetryPublisher::Loop, this);
  return true;
}

void TelemetryPublisher::Stop() {
  if (!thread_.joinable()) return;
  stopping_.store(true);
  queues_.publisher_bell.Ring();
  thread_.join();
}

void TelemetryPublisher::Loop() {
  while (!stopping_.load()) {
    queues_.publisher_bell.Wait(kIdleWaitS);
    Drain();
  }
  Drain();  // what the control thread queued last
}

void TelemetryPublisher::Drain() {
  lcm_t* lcm = lcm_.getUnderlyingLCM();
  const int capacity = static_cast<int>(buffer_.size());
  // Events first: a fault must not wait behind a backlog of telemetry.
  lcm_bridge::Event event;
  while (queues_.events.TryPop(&event)) {
    const int size = lcm_bridge::ToLcm(event).encode(buffer_.data(), 0, capacity);
    if (size <= 0 || lcm_publish(lcm, lcm_bridge::kEventChannel, buffer_.data(), static_cast<unsigned>(size)) != 0) {
      send_failures_.fetch_add(1, std::memory_order_relaxed);
    } else {
      events_sent_.fetch_add(1, std::memory_order_relaxed);
    }
  }
  lcm_bridge::TelemetrySample sample;
  while (queues_.telemetry.TryPop(&sample)) {
    const int size = lcm_bridge::ToLcm(sample).encode(buffer_.data(), 0, capacity);
    if (size <= 0 ||
        lcm_publish(lcm, lcm_bridge::kTelemetryChannel, buffer_.data(), static_cast<unsigned>(size)) != 0) {
      send_failures_.fetch_add(1, std::memory_order_relaxed);
    } else {
      telemetry_sent_.fetch_add(1, std::memory_order_relaxed);
    }
  }
}

}  // namespace vsa::app
