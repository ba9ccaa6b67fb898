// SPDX-License-Identifier: Apache-2.0
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <string>

#include <lcm/lcm-cpp.hpp>
#include <optional>

#include "vsa/control/io.h"
#include "vsa/sim/plant.h"
#include "vsa/sim/plant_faults.h"
#include "vsa/sim/plant_io.h"

namespace vsa::plant_server {

/// How plant time advances.
enum class Clock : std::uint8_t {
  kLockstep,  ///< exactly one control period per motor command, then the answer: deterministic
  kRealtime,  ///< paced to CLOCK_MONOTONIC, holding the last command received
};

struct PlantServerOptions {
  Clock clock = Clock::kRealtime;
  double rate_hz = 1000.0;        ///< lockstep: 1 / the period a command advances; real time: step rate
  double state_rate_hz = 100.0;   ///< the true state's publication rate (decimated from the steps)
  double beacon_period_s = 0.05;  ///< lockstep: while no command comes, the last feedback is re-sent
                                  ///< this often (how a firmware that starts later finds the plant)
  double duration_s = 0.0;        ///< Run returns once plant time reaches this; 0: only on stop
  /// Real time: the drives' watchdog (sim drives.watchdog_timeout_s). No motor command for this
  /// long while enabled and both drives idle, reporting WATCHDOG_TIMER_EXPIRED in drive_error,
  /// until a command with enable false arrives. 0: off. Lockstep: plant time waits for commands.
  double watchdog_timeout_s = 0.0;
  /// Lockstep: faults on purpose, keyed to the command's cycle (borrowed; null: none). The
  /// plant-level ones through sim::PlantFaults; death, silence, dropped answers, axis errors and
  /// a refused closed loop here (the sim wire's health bits and drive errors).
  const sim::FaultSchedule* faults = nullptr;
  /// The actuator's name (its config's `name:`): every channel is prefixed with it, as the
  /// firmware's sim HAL does (vsa::ChannelName).
  std::string actuator;
};

/// What the server has done; read it from the thread that runs it, or after Run returns.
struct PlantServerStats {
  std::uint64_t commands = 0;       ///< motor commands received
  std::uint64_t undecodable = 0;    ///< messages on the command channel that did not decode
  std::uint64_t repeats = 0;        ///< lockstep: commands repeating the last cycle, answered from cache
  std::uint64_t steps = 0;          ///< control periods simulated
  std::uint64_t feedback_sent = 0;  ///< feedback messages, beacons included
  std::uint64_t beacons = 0;
  std::uint64_t states_sent = 0;
  std::uint64_t overruns = 0;       ///< real time: periods that had to be caught up
  std::uint64_t dropped_periods = 0;///< real time: periods not simulated (more behind than kMaxCatchUp)
  std::int64_t last_cycle = 0;      ///< cycle of the last motor command applied
  double lateness_max_s = 0.0;      ///< real time: worst wake-up lateness
  std::uint64_t answers_withheld = 0;  ///< faults: answers not sent (silent, dropped)
  std::uint64_t watchdog_trips = 0;    ///< real time: the drives' watchdog expired
  bool dead = false;                ///< faults: death reached; Run returns
};

/// The plant's LCM front end: motor commands in on VSA_MOTOR_COMMAND, feedback out on
/// VSA_PLANT_FEEDBACK (echoing the command's cycle), the true state on VSA_PLANT_STATE. The
/// stepping and publishing allocate nothing: messages are encoded into buffers it owns.
class PlantServer {
 public:
  /// A real-time server catches up at most this many periods after a late wake-up.
  static constexpr int kMaxCatchUp = 20;

  /// `lcm` and `plant` are borrowed and must outlive the server.
  PlantServer(lcm::LCM& lcm, sim::Plant& plant, const PlantServerOptions& options);
  ~PlantServer();
  PlantServer(const PlantServer&) = delete;
  PlantServer& operator=(const PlantServer&) = delete;

  /// Subscribes, senses the initial state and publishes it. False with `error` when it cannot.
  bool Start(std::string* error);
  /// Serves until `stop` becomes true (checked at least every beacon period / step).
  void Run(const std::atomic<bool>& stop);
  /// The stepping core, also for in-process use: lockstep applies the command for one period
  /// and answers (a command repeating the last cycle, re-sent by a firmware that missed the
  /// answer, is answered again without stepping); real time holds it for the next step.
  void Apply(const sim::DriveInput& input, std::int64_t cycle);

  const PlantServerStats& stats() const { return stats_; }
  std::int64_t state_decimation() const { return state_decimation_; }

 private:
  void OnCommand(const lcm::ReceiveBuffer* buffer, const std::string& channel);
  void RunLockstep(const std::atomic<bool>& stop);
  void RunRealtime(const std::atomic<bool>& stop);
  // Simulates `periods` control periods with `command`, then senses and publishes.
  void StepAndPublish(int periods, const sim::DriveInput& input, bool publish = true);
  // Faults: the front end's own (health bits, drive errors) on a cycle's feedback.
  void ApplyTransportFaults(std::int64_t cycle, bool enable, Feedback* feedback) const;
  bool Withheld(std::int64_t cycle) const;
  void SendFeedback();
  void SendState();
  bool DurationReached() const;

  lcm::LCM& lcm_;
  sim::Plant& plant_;
  const PlantServerOptions options_;
  const std::string command_channel_;   // [NAME/]VSA_MOTOR_COMMAND
  const std::string feedback_channel_;  // [NAME/]VSA_PLANT_FEEDBACK
  const std::string state_channel_;     // [NAME/]VSA_PLANT_STATE
  const double period_s_;
  const std::int64_t state_decimation_;
  lcm::Subscription* subscription_ = nullptr;

  sim::DriveInput held_;          // real time: the last command received
  bool applied_ = false;          // a command has been applied (last_cycle means something)
  std::array<std::uint8_t, 512> feedback_bytes_{};
  int feedback_size_ = 0;         // the last feedback, encoded (beacons repeat it)
  std::array<std::uint8_t, 1024> state_bytes_{};
  PlantServerStats stats_;
  std::optional<sim::PlantFaults> plant_faults_;
  bool enable_requested_ = false;  // faults: the firmware asked for the drives this cycle
  sim::DriveWatchdog watchdog_;
  bool watchdog_tripped_ = false;  // real time: drives idle until a command disables them
  std::uint64_t PlantUs() const;
  void CheckWatchdog();
};

}  // namespace vsa::plant_server
