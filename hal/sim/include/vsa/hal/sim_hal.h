// SPDX-License-Identifier: Apache-2.0
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>

#include <lcm/lcm-cpp.hpp>

#include "vsa/hal/hal.h"
#include "vsa/rt/doorbell.h"
#include "vsa/rt/latest_value.h"
#include "vsa/rt/spsc_ring.h"

namespace vsa {

/// How the sim backend meets the plant (vsa_sim_plant) over LCM.
struct SimHalOptions {
  /// Lockstep: Read() waits for the feedback that answers the last Write() (the plant advances
  /// one control period per command). Otherwise Read() returns the newest feedback at once.
  bool lockstep = false;
  /// Real time: no feedback for longer than this sets kHealthFeedbackLost.
  double feedback_timeout_s = 0.003;
  /// Lockstep: the longest Read() waits for the answer; past it: kHealthFeedbackStale | Lost.
  double lockstep_timeout_s = 0.1;
  /// Lockstep: re-send the last command when its answer has not come this long (a datagram
  /// lost under load). The plant answers a repeated cycle from its cache, without stepping.
  double lockstep_resend_s = 0.02;
  /// Start(): the longest wait for the plant's first feedback.
  double start_timeout_s = 2.0;
  /// The actuator's name (its config's `name:`): the plant link's channels are prefixed with it
  /// (vsa::ChannelName), so plants of two named actuators on one LCM network do not cross.
  std::string actuator;
};

/// What the backend has seen, for tests and diagnostics (any thread may read).
struct SimHalCounters {
  std::uint64_t feedback_received = 0;
  std::uint64_t feedback_undecodable = 0;  ///< messages on the feedback channel that did not decode
  std::uint64_t commands_sent = 0;
  std::uint64_t commands_dropped = 0;      ///< the send queue was full (kHealthTxOverrun)
  std::uint64_t lockstep_timeouts = 0;
  std::uint64_t lockstep_resends = 0;
};

/// The `sim` HAL backend: motor commands out on [NAME/]VSA_MOTOR_COMMAND, feedback in on
/// [NAME/]VSA_PLANT_FEEDBACK. Read() and Write() run on the control thread and neither allocates nor
/// locks: Write() encodes into a buffer of a lock-free ring, and this backend's own I/O thread
/// sends it and receives feedback. The Feedback it returns is the same in lockstep and real
/// time; only the timing differs.
class SimHal final : public Hal {
 public:
  /// `lcm` is borrowed and must outlive this object; after Start() only the I/O thread uses it.
  SimHal(lcm::LCM& lcm, const SimHalOptions& options);
  ~SimHal() override;
  SimHal(const SimHal&) = delete;
  SimHal& operator=(const SimHal&) = delete;

  /// Starts the I/O thread and waits (start_timeout_s) for the plant's first feedback.
  bool Start(const char** reason) override;
  void Read(Feedback* feedback) override;
  void Write(const MotorCommand& command) override;
  /// Sends a last, disabled command (zero torque) and stops the I/O thread.
  void Stop() override;
  const char* Name() const override { return "sim"; }

  SimHalCounters counters() const;

 private:
  struct Received {
    Feedback feedback;
    std::int64_t cycle = 0;       ///< the command it answers
    std::int64_t arrival_ns = 0;  ///< CLOCK_MONOTONIC
    std::uint64_t serial = 0;     ///< 1 for the first feedback received
  };
  struct Encoded {
    std::array<std::uint8_t, 128> bytes{};
    int size = 0;
  };

  void IoLoop();
  void SendQueued();
  void OnFeedback(const lcm::ReceiveBuffer* buffer, const std::string& channel);
  bool TakeNewest();
  void Send(const Encoded& encoded);

  lcm::LCM& lcm_;
  const SimHalOptions options_;
  const std::string command_channel_;   // [NAME/]VSA_MOTOR_COMMAND
  const std::string feedback_channel_;  // [NAME/]VSA_PLANT_FEEDBACK
  const std::string no_feedback_reason_;
  lcm::Subscription* subscription_ = nullptr;
  std::thread io_thread_;
  std::atomic<bool> stopping_{false};
  bool started_ = false;

  // Control thread -> I/O thread.
  rt::SpscRing<Encoded, 16> tx_queue_;
  rt::Doorbell tx_bell_;
  // I/O thread -> control thread.
  rt::LatestValue<Received> rx_newest_;
  rt::Doorbell rx_bell_;
  std::uint64_t rx_serial_ = 0;  // the I/O thread's

  // The control thread's own.
  Received last_;
  std::uint64_t delivered_serial_ = 0;
  std::int64_t written_cycle_ = 0;
  bool tx_overrun_ = false;
  Encoded last_sent_;  // lockstep: what a resend repeats

  std::atomic<std::uint64_t> feedback_received_{0};
  std::atomic<std::uint64_t> feedback_undecodable_{0};
  std::atomic<std::uint64_t> commands_sent_{0};
  std::atomic<std::uint64_t> commands_dropped_{0};
  std::atomic<std::uint64_t> lockstep_timeouts_{0};
  std::atomic<std::uint64_t> lockstep_resends_{0};
};

/// For the firmware application's backend registry (`--hal sim`): a SimHal with its own LCM
/// instance on `lcm_url`. nullptr with `error` set when LCM cannot be opened on that URL.
std::unique_ptr<Hal> MakeSimHal(const std::string& lcm_url, const SimHalOptions& options, std::string* error);

}  // namespace vsa
