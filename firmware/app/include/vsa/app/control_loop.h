// SPDX-License-Identifier: Apache-2.0
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "vsa/app/app_queues.h"
#include "vsa/control/controller.h"
#include "vsa/hal/hal.h"
#include "vsa/app/lcm/command_log.h"
#include "vsa/app/lcm/telemetry.h"

namespace vsa::app {

struct ControlLoopOptions {
  double period_s = 0.001;          ///< 1 / control.rate_hz
  bool lockstep = false;            ///< no sleeping: dt = period_s, the HAL's Read paces the loop
  int telemetry_decimation = 1;     ///< a telemetry sample every this many cycles
  std::uint64_t max_cycles = 0;     ///< Run returns after this many cycles; 0: no limit
  double duration_s = 0.0;          ///< ... or after this long (simulated in lockstep); 0: no limit
};

/// The firmware's fixed-rate loop. Everything it touches is allocated before Run(); a cycle
/// neither allocates nor locks. In real time it sleeps to absolute deadlines on CLOCK_MONOTONIC
/// and rides through overruns (counting them); in lockstep it never sleeps.
class ControlLoop {
 public:
  /// All borrowed; they must outlive the loop.
  ControlLoop(Hal& hal, Controller& controller, AppQueues& queues, const ControlLoopOptions& options);

  /// One cycle: hal.Read -> commands -> controller.Update(feedback, dt) -> hal.Write -> snapshot.
  /// `dt_s` is the measured period, `now_us` the firmware's clock.
  void RunCycle(double dt_s, std::uint64_t now_us);

  /// Commands to submit at given cycles (a replay, --replay), besides those from the queue:
  /// each before the Update that makes the controller's cycle equal its `cycle` (at once if that
  /// is past). Borrowed, sorted by cycle; set before Run().
  void SetSchedule(const std::vector<lcm_bridge::ScheduledCommand>* schedule) { schedule_ = schedule; }

  /// Cycles until `stop`, or the options' cycle or time limit. Returns the cycles run.
  std::uint64_t Run(const std::atomic<bool>& stop);

  const lcm_bridge::LoopStats& stats() const { return stats_; }
  std::uint64_t cycles() const { return cycles_; }

 private:
  void RunLockstep(const std::atomic<bool>& stop);
  void RunRealtime(const std::atomic<bool>& stop);
  bool LimitReached(double elapsed_s) const;
  void SubmitCommands(std::uint64_t now_us);
  void Snapshot(std::uint64_t now_us);
  void PushLinkRefusal(const lcm_bridge::LinkRefusalNote& note, std::uint64_t now_us);
  void PushEvent(lcm_bridge::EventKind kind, const ActuatorCommand* command, CommandReason reason,
                 std::uint32_t faults_raised, std::uint64_t now_us);

  Hal& hal_;
  Controller& controller_;
  AppQueues& queues_;
  const ControlLoopOptions options_;
  Feedback feedback_;
  lcm_bridge::LoopStats stats_;
  std::uint64_t cycles_ = 0;
  std::uint32_t faults_ = 0;  // as of the last cycle, for fault events
  std::uint64_t events_not_published_ = 0;  // the event ring was full (stats_.events_dropped adds the refusals')
  // This cycle's commands and what the controller said, published after the cycle's Update.
  struct Submitted {
    ActuatorCommand command;
    CommandReason reason = CommandReason::kAccepted;
  };
  std::array<Submitted, decltype(AppQueues::commands)::capacity()> submitted_{};
  std::size_t submitted_count_ = 0;
  const std::vector<lcm_bridge::ScheduledCommand>* schedule_ = nullptr;
  std::size_t schedule_next_ = 0;
  // The command receiver's refusals published as events per cycle (a flood of garbage must not
  // lengthen a cycle; the events ring takes 256).
  static constexpr std::size_t kRefusalEventsPerCycle = 16;
};

}  // namespace vsa::app
