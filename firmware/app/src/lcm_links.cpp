// SPDX-License-Identifier: Apache-2.0
#include "vsa/app/lcm_links.h"

#include <poll.h>

#include <vsa_lcm/actuator_command_t.hpp>
#include <vsa_lcm/event_t.hpp>
#include <vsa_lcm/identity_t.hpp>
#include <vsa_lcm/telemetry_t.hpp>

#include <algorithm>

#include "vsa/app/lcm/channels.h"
#include "vsa/app/lcm/translate.h"
#include "vsa/rt/clock.h"

namespace vsa::app {
namespace {

// How often an idle helper looks at its stop flag.
constexpr int kIdlePollMs = 100;
constexpr double kIdleWaitS = 0.1;
// Identity: once a second, and a request answered at most this often (10 a second).
constexpr std::int64_t kIdentityPeriodNs = 1'000'000'000;
constexpr std::int64_t kIdentityMinGapNs = 100'000'000;

}  // namespace

CommandReceiver::CommandReceiver(const std::string& lcm_url, AppQueues& queues, const CommandGateOptions& gate,
                                 const std::string& actuator)
    : lcm_(lcm_url),
      url_(lcm_url),
      channel_(ChannelName(actuator, lcm_bridge::kCommandChannel)),
      identity_request_channel_(ChannelName(actuator, lcm_bridge::kIdentityRequestChannel)),
      queues_(queues),
      gate_(gate) {
  queues_.commands_signed = gate.have_key;
}

CommandReceiver::~CommandReceiver() { Stop(); }

bool CommandReceiver::Start(std::string* error) {
  if (!lcm_.good()) {
    *error = "cannot open LCM on '" + url_ + "' for commands (check --lcm-url)";
    return false;
  }
  subscription_ = lcm_.subscribe(channel_, &CommandReceiver::OnCommand, this);
  if (subscription_ == nullptr) {
    *error = "cannot subscribe to " + channel_;
    return false;
  }
  subscription_->setQueueCapacity(256);
  // Identity requests come in here too (this thread's LCM already hears the network); the
  // publisher thread answers them.
  if (lcm_.subscribe(identity_request_channel_, &CommandReceiver::OnIdentityRequest, this) == nullptr) {
    *error = "cannot subscribe to " + identity_request_channel_;
    return false;
  }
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

void CommandReceiver::OnIdentityRequest(const lcm::ReceiveBuffer*, const std::string&) {
  // Any message is a request (its content is ignored); the publisher rate-limits the answers.
  identity_requests_.fetch_add(1, std::memory_order_relaxed);
  queues_.identity_requested.store(true, std::memory_order_release);
  queues_.publisher_bell.Ring();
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
    // Full (a burst faster than the loop publishes them): the event is lost, counted as dropped;
    // the count above stays exact.
    if (!queues_.link_refusals.TryPush(note)) queues_.refusal_events_dropped.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  received_.fetch_add(1, std::memory_order_relaxed);
  if (!queues_.commands.TryPush(lcm_bridge::FromLcm(message))) {
    queues_.commands_dropped.fetch_add(1, std::memory_order_relaxed);
  }
}

TelemetryPublisher::TelemetryPublisher(const std::string& lcm_url, AppQueues& queues, const std::string& actuator)
    : lcm_(lcm_url),
      url_(lcm_url),
      telemetry_channel_(ChannelName(actuator, lcm_bridge::kTelemetryChannel)),
      event_channel_(ChannelName(actuator, lcm_bridge::kEventChannel)),
      identity_channel_(ChannelName(actuator, lcm_bridge::kIdentityChannel)),
      queues_(queues) {}

void TelemetryPublisher::KeepCalibration(CalibrationKeeper* keeper) { calibration_ = keeper; }

void TelemetryPublisher::EnableIdentity(const lcm_bridge::IdentityInfo& info, double stall_after_s) {
  identity_enabled_ = true;
  identity_ = info;
  stall_after_ns_ = static_cast<std::int64_t>(stall_after_s * 1e9);
}

TelemetryPublisher::~TelemetryPublisher() { Stop(); }

bool TelemetryPublisher::Start(std::string* error) {
  if (!lcm_.good()) {
    *error = "cannot open LCM on '" + url_ + "' for telemetry (check --lcm-url)";
    return false;
  }
  start_ns_ = rt::MonotonicNs();
  last_identity_ns_ = start_ns_;  // the first unasked one after a second, with the loop running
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
    // Rung by the control thread or the command receiver (an identity request); or the
    // identity falls due.
    queues_.publisher_bell.Wait(identity_enabled_ ? IdentityWaitS(rt::MonotonicNs()) : kIdleWaitS);
    Drain();
    if (!identity_enabled_) continue;
    if (queues_.identity_requested.exchange(false, std::memory_order_acq_rel)) identity_requested_ = true;
    MaybePublishIdentity(rt::MonotonicNs());
  }
  Drain();  // what the control thread queued last
}

double TelemetryPublisher::IdentityWaitS(std::int64_t now_ns) const {
  const std::int64_t due_ns = last_identity_ns_ + (identity_requested_ ? kIdentityMinGapNs : kIdentityPeriodNs);
  // At least a millisecond (no spinning on a due identity), at most the idle poll.
  return 1e-9 * static_cast<double>(std::clamp<std::int64_t>(due_ns - now_ns, 1'000'000, kIdlePollMs * 1'000'000));
}

void TelemetryPublisher::MaybePublishIdentity(std::int64_t now_ns) {
  const std::int64_t since = now_ns - last_identity_ns_;
  if (!(identity_requested_ ? since >= kIdentityMinGapNs : since >= kIdentityPeriodNs)) return;
  identity_requested_ = false;
  last_identity_ns_ = now_ns;
  lcm_bridge::IdentityLive live;
  live.uptime_us = (now_ns - start_ns_) / 1000;
  if (have_sample_) {
    live.cycles = last_sample_.status.cycle;
    live.mode = last_sample_.status.mode;
    live.faults = last_sample_.status.faults;
    live.overruns = last_sample_.loop.overruns;
    live.lateness_max_s = last_sample_.loop.lateness_max_s;
    live.since_sample_s = 1e-9 * static_cast<double>(now_ns - last_sample_ns_);
    live.running = now_ns - last_sample_ns_ <= stall_after_ns_;
  }
  const vsa_lcm::identity_t message = lcm_bridge::ToLcm(identity_, live, WallClockUs());
  const int size = message.getEncodedSize();
  identity_bytes_.resize(static_cast<std::size_t>(size));
  if (message.encode(identity_bytes_.data(), 0, size) != size ||
      lcm_publish(lcm_.getUnderlyingLCM(), identity_channel_.c_str(), identity_bytes_.data(),
                  static_cast<unsigned>(size)) != 0) {
    send_failures_.fetch_add(1, std::memory_order_relaxed);
  } else {
    identity_sent_.fetch_add(1, std::memory_order_relaxed);
  }
}

void TelemetryPublisher::Drain() {
  lcm_t* lcm = lcm_.getUnderlyingLCM();
  const int capacity = static_cast<int>(buffer_.size());
  // Events first: a fault must not wait behind a backlog of telemetry.
  lcm_bridge::Event event;
  while (queues_.events.TryPop(&event)) {
    const int size = lcm_bridge::ToLcm(event).encode(buffer_.data(), 0, capacity);
    if (size <= 0 || lcm_publish(lcm, event_channel_.c_str(), buffer_.data(), static_cast<unsigned>(size)) != 0) {
      send_failures_.fetch_add(1, std::memory_order_relaxed);
    } else {
      events_sent_.fetch_add(1, std::memory_order_relaxed);
    }
  }
  lcm_bridge::TelemetrySample sample;
  while (queues_.telemetry.TryPop(&sample)) {
    if (identity_enabled_) {  // the identity's live part: the newest sample
      last_sample_ = sample;
      last_sample_ns_ = rt::MonotonicNs();
      have_sample_ = true;
    }
    if (calibration_ != nullptr && calibration_->Observe(sample.status)) {
      identity_.calibration_hash = calibration_->sha256();
      identity_.calibration_status = "kept";
      identity_requested_ = true;  // the new hash goes out at once
    }
    const int size = lcm_bridge::ToLcm(sample).encode(buffer_.data(), 0, capacity);
    if (size <= 0 ||
        lcm_publish(lcm, telemetry_channel_.c_str(), buffer_.data(), static_cast<unsigned>(size)) != 0) {
      send_failures_.fetch_add(1, std::memory_order_relaxed);
    } else {
      telemetry_sent_.fetch_add(1, std::memory_order_relaxed);
    }
  }
}

}  // namespace vsa::app
