// SPDX-License-Identifier: Apache-2.0
#include "vsa/hal/sim_hal.h"

#include <poll.h>

#include <algorithm>

#include <vsa_lcm/motor_command_t.hpp>
#include <vsa_lcm/plant_feedback_t.hpp>

#include "vsa/hal/sim/plant_wire.h"
#include "vsa/lcmtypes/channel_name.h"
#include "vsa/rt/clock.h"

namespace vsa {
namespace {

using rt::MonotonicNs;

std::int64_t Ns(double seconds) { return static_cast<std::int64_t>(seconds * 1e9); }

// How often the I/O thread looks at its stop flag when nothing arrives.
constexpr int kIoPollMs = 50;

}  // namespace

SimHal::SimHal(lcm::LCM& lcm, const SimHalOptions& options)
    : lcm_(lcm),
      options_(options),
      command_channel_(ChannelName(options.actuator, lcm_bridge::kMotorCommandChannel)),
      feedback_channel_(ChannelName(options.actuator, lcm_bridge::kPlantFeedbackChannel)),
      no_feedback_reason_("no feedback from the plant on " + feedback_channel_ +
                          " within the start timeout (is vsa_sim_plant running on the same LCM URL" +
                          (options.actuator.empty() ? std::string("?)")
                                                    : ", with the same actuator config (name: " +
                                                          options.actuator + ")?)")) {}

SimHal::~SimHal() { Stop(); }

bool SimHal::Start(const char** reason) {
  if (started_) return true;
  if (!lcm_.good()) {
    *reason = "LCM is not usable (check --lcm-url)";
    return false;
  }
  if (!tx_bell_.ok() || !rx_bell_.ok()) {
    *reason = "eventfd() failed: cannot wake the sim HAL's threads";
    return false;
  }
  subscription_ = lcm_.subscribe(feedback_channel_, &SimHal::OnFeedback, this);
  if (subscription_ == nullptr) {
    *reason = "cannot subscribe to the plant's feedback channel";
    return false;
  }
  stopping_.store(false);
  io_thread_ = std::thread(&SimHal::IoLoop, this);
  started_ = true;

  // The plant publishes feedback as soon as it runs (in lockstep, a beacon while no command
  // comes): wait for the first one, so that the first cycle has real feedback.
  const std::int64_t deadline = MonotonicNs() + Ns(options_.start_timeout_s);
  while (feedback_received_.load(std::memory_order_acquire) == 0) {
    const std::int64_t left = deadline - MonotonicNs();
    if (left <= 0) {
      Stop();
      *reason = no_feedback_reason_.c_str();
      return false;
    }
    rx_bell_.Wait(static_cast<double>(left) * 1e-9);
  }
  return true;
}

bool SimHal::TakeNewest() {
  Received newest;
  if (!rx_newest_.TakeNewest(&newest)) return false;
  last_ = newest;
  return true;
}

void SimHal::Read(Feedback* feedback) {
  bool answered = false;
  if (options_.lockstep && written_cycle_ > 0) {
    // Wait, bounded, for the feedback that answers the last command; re-send it now and then.
    const std::int64_t start = MonotonicNs();
    const std::int64_t deadline = start + Ns(options_.lockstep_timeout_s);
    std::int64_t resend_at = start + Ns(options_.lockstep_resend_s);
    for (;;) {
      TakeNewest();
      if (last_.serial != 0 && last_.cycle >= written_cycle_) {
        answered = true;
        break;
      }
      const std::int64_t now = MonotonicNs();
      if (now >= deadline) break;
      if (now >= resend_at) {
        Send(last_sent_);
        lockstep_resends_.fetch_add(1, std::memory_order_relaxed);
        resend_at = now + Ns(options_.lockstep_resend_s);
      }
      rx_bell_.Wait(static_cast<double>(std::min(deadline, resend_at) - now) * 1e-9);
    }
    if (!answered) lockstep_timeouts_.fetch_add(1, std::memory_order_relaxed);
  } else {
    TakeNewest();
    answered = last_.serial != 0;
  }

  const bool fresh = answered && last_.serial != delivered_serial_;
  delivered_serial_ = last_.serial;

  *feedback = last_.feedback;
  std::uint32_t health = last_.feedback.health;
  if (!fresh) health |= kHealthFeedbackStale;
  const bool lost = last_.serial == 0 || (options_.lockstep && written_cycle_ > 0 && !answered) ||
                    (!options_.lockstep && MonotonicNs() - last_.arrival_ns > Ns(options_.feedback_timeout_s));
  if (lost) health |= kHealthFeedbackStale | kHealthFeedbackLost;
  if (tx_overrun_) health |= kHealthTxOverrun;
  tx_overrun_ = false;
  feedback->health = health;
}

void SimHal::Write(const MotorCommand& command) {
  ++written_cycle_;
  const vsa_lcm::motor_command_t message = lcm_bridge::ToLcm(command, written_cycle_, MonotonicNs() / 1000);
  last_sent_.size = message.encode(last_sent_.bytes.data(), 0, static_cast<int>(last_sent_.bytes.size()));
  Send(last_sent_);
}

void SimHal::Send(const Encoded& encoded) {
  if (encoded.size < 0 || !tx_queue_.TryPush(encoded)) {
    tx_overrun_ = true;
    commands_dropped_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  tx_bell_.Ring();
}

void SimHal::Stop() {
  if (!started_) return;
  Write(MotorCommand{});  // disabled, zero torque
  stopping_.store(true);
  tx_bell_.Ring();
  if (io_thread_.joinable()) io_thread_.join();
  if (subscription_ != nullptr) lcm_.unsubscribe(subscription_);
  subscription_ = nullptr;
  started_ = false;
}

SimHalCounters SimHal::counters() const {
  SimHalCounters c;
  c.feedback_received = feedback_received_.load(std::memory_order_relaxed);
  c.feedback_undecodable = feedback_undecodable_.load(std::memory_order_relaxed);
  c.commands_sent = commands_sent_.load(std::memory_order_relaxed);
  c.commands_dropped = commands_dropped_.load(std::memory_order_relaxed);
  c.lockstep_timeouts = lockstep_timeouts_.load(std::memory_order_relaxed);
  c.lockstep_resends = lockstep_resends_.load(std::memory_order_relaxed);
  return c;
}

void SimHal::IoLoop() {
  const int lcm_fd = lcm_.getFileno();
  while (!stopping_.load(std::memory_order_acquire)) {
    pollfd fds[2] = {{tx_bell_.fd(), POLLIN, 0}, {lcm_fd, POLLIN, 0}};
    poll(fds, 2, kIoPollMs);
    if ((fds[0].revents & POLLIN) != 0) tx_bell_.Clear();
    SendQueued();
    if ((fds[1].revents & POLLIN) != 0) lcm_.handleTimeout(0);
  }
  SendQueued();  // the last, disabled command
}

void SimHal::SendQueued() {
  Encoded encoded;
  while (tx_queue_.TryPop(&encoded)) {
    // The C API takes the channel as a C string: no std::string to build per message.
    lcm_publish(lcm_.getUnderlyingLCM(), command_channel_.c_str(), encoded.bytes.data(),
                static_cast<unsigned>(encoded.size));
    commands_sent_.fetch_add(1, std::memory_order_relaxed);
  }
}

void SimHal::OnFeedback(const lcm::ReceiveBuffer* buffer, const std::string&) {
  vsa_lcm::plant_feedback_t message;
  if (message.decode(buffer->data, 0, static_cast<int>(buffer->data_size)) < 0) {
    feedback_undecodable_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  Received received;
  received.feedback = lcm_bridge::FromLcm(message);
  received.cycle = message.cycle;
  received.arrival_ns = MonotonicNs();
  received.serial = ++rx_serial_;
  rx_newest_.Publish(received);
  // Counted after publishing: whoever sees the count can take the feedback.
  feedback_received_.store(rx_serial_, std::memory_order_release);
  rx_bell_.Ring();
}

}  // namespace vsa

namespace vsa {
namespace {

// A SimHal that owns the LCM instance it talks over.
class OwningSimHal final : public Hal {
 public:
  OwningSimHal(const std::string& lcm_url, const SimHalOptions& options) : lcm_(lcm_url), hal_(lcm_, options) {}
  bool good() { return lcm_.good(); }
  bool Start(const char** reason) override { return hal_.Start(reason); }
  void Read(Feedback* feedback) override { hal_.Read(feedback); }
  void Write(const MotorCommand& command) override { hal_.Write(command); }
  void Stop() override { hal_.Stop(); }
  const char* Name() const override { return hal_.Name(); }

 private:
  lcm::LCM lcm_;
  SimHal hal_;
};

}  // namespace

std::unique_ptr<Hal> MakeSimHal(const std::string& lcm_url, const SimHalOptions& options, std::string* error) {
  auto hal = std::make_unique<OwningSimHal>(lcm_url, options);
  if (!hal->good()) {
    *error = "cannot open LCM on '" + lcm_url + "' (allowed: udpm://GROUP:PORT?ttl=N, memq://, ...)";
    return nullptr;
  }
  return hal;
}

}  // namespace vsa
