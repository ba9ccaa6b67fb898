// SPDX-License-Identifier: Apache-2.0
#include "vsa/app/control_loop.h"

#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cmath>

#include "vsa/rt/clock.h"

namespace vsa::app {
namespace {

using rt::MonotonicNs;

double Seconds(std::int64_t ns) { return static_cast<double>(ns) * 1e-9; }

}  // namespace

ControlLoop::ControlLoop(Hal& hal, Controller& controller, AppQueues& queues, const ControlLoopOptions& options)
    : hal_(hal), controller_(controller), queues_(queues), options_(options) {}

void ControlLoop::RunCycle(double dt_s, std::uint64_t now_us) {
  const std::int64_t start_ns = MonotonicNs();
  hal_.Read(&feedback_);
  const std::int64_t read_ns = MonotonicNs();
  SubmitCommands(now_us);
  const MotorCommand command = controller_.Update(feedback_, dt_s);
  hal_.Write(command);
  const std::int64_t done_ns = MonotonicNs();
  ++cycles_;
  stats_.read_s = Seconds(read_ns - start_ns);
  stats_.compute_s = Seconds(done_ns - read_ns);
  stats_.compute_max_s = std::max(stats_.compute_max_s, stats_.compute_s);
  Snapshot(now_us);
  queues_.heartbeat.Beat(cycles_, controller_.status().faults);
}

void ControlLoop::SubmitCommands(std::uint64_t now_us) {
  // The receiver's refusals never reach the controller; they become events, a bounded number a
  // cycle (the rest wait for the next cycles; the counts are exact regardless).
  lcm_bridge::LinkRefusalNote note;
  for (std::size_t i = 0; i < kRefusalEventsPerCycle && queues_.link_refusals.TryPop(&note); ++i) {
    PushLinkRefusal(note, now_us);
  }
  submitted_count_ = 0;
  if (schedule_ != nullptr) {
    const std::uint64_t cycle = controller_.status().cycle + 1;  // the Update about to run
    while (submitted_count_ < submitted_.size() && schedule_next_ < schedule_->size() &&
           (*schedule_)[schedule_next_].cycle <= cycle) {
      const ActuatorCommand& scheduled = (*schedule_)[schedule_next_++].command;
      submitted_[submitted_count_++] = {scheduled, controller_.Submit(scheduled, now_us)};
    }
  }
  ActuatorCommand command;
  while (submitted_count_ < submitted_.size() && queues_.commands.TryPop(&command)) {
    submitted_[submitted_count_++] = {command, controller_.Submit(command, now_us)};
  }
}

void ControlLoop::Snapshot(std::uint64_t now_us) {
  // Events first, completed from this cycle's status: what they did is visible with them.
  for (std::size_t i = 0; i < submitted_count_; ++i) {
    PushEvent(lcm_bridge::EventKind::kCommand, &submitted_[i].command, submitted_[i].reason, 0, now_us);
  }
  const ControllerStatus& status = controller_.status();
  if (status.faults != faults_) {
    PushEvent(lcm_bridge::EventKind::kFaults, nullptr, CommandReason::kAccepted, status.faults & ~faults_, now_us);
    faults_ = status.faults;
  }
  stats_.commands_dropped = queues_.commands_dropped.load(std::memory_order_relaxed);
  stats_.events_dropped = events_not_published_ + queues_.refusal_events_dropped.load(std::memory_order_relaxed);
  stats_.commands_signed = queues_.commands_signed;
  const auto refused = [this](lcm_bridge::LinkRefusal why) {
    return queues_.link_refused[static_cast<std::size_t>(why)].load(std::memory_order_relaxed);
  };
  stats_.commands_undecodable = refused(lcm_bridge::LinkRefusal::kUndecodable);
  stats_.commands_unsigned = refused(lcm_bridge::LinkRefusal::kUnsigned);
  stats_.commands_bad_tag = refused(lcm_bridge::LinkRefusal::kBadTag);
  stats_.commands_replayed = refused(lcm_bridge::LinkRefusal::kReplayed);
  stats_.commands_expired = refused(lcm_bridge::LinkRefusal::kExpired);
  stats_.commands_sequence_out_of_range = refused(lcm_bridge::LinkRefusal::kSequenceOutOfRange);
  if (cycles_ % static_cast<std::uint64_t>(options_.telemetry_decimation) == 0) {
    lcm_bridge::TelemetrySample sample;
    sample.utime_us = now_us;
    sample.status = status;
    sample.loop = stats_;
    if (!queues_.telemetry.TryPush(sample)) ++stats_.telemetry_dropped;
    queues_.publisher_bell.Ring();
  }
}

void ControlLoop::PushEvent(lcm_bridge::EventKind kind, const ActuatorCommand* command, CommandReason reason,
                            std::uint32_t faults_raised, std::uint64_t now_us) {
  const ControllerStatus& status = controller_.status();
  lcm_bridge::Event event;
  event.utime_us = now_us;
  event.cycle = status.cycle;
  event.kind = kind;
  event.faults = status.faults;
  event.faults_raised = faults_raised;
  event.health = status.health;
  for (int i = 0; i < 3; ++i) event.drive_error[i] = status.drive_error[i];
  if (command != nullptr) {
    event.command_sequence = command->sequence;
    event.command_mode = command->mode;
    event.command_reason = reason;
  }
  if (!queues_.events.TryPush(event)) ++events_not_published_;
  queues_.publisher_bell.Ring();
}

void ControlLoop::PushLinkRefusal(const lcm_bridge::LinkRefusalNote& note, std::uint64_t now_us) {
  const ControllerStatus& status = controller_.status();
  lcm_bridge::Event event;
  event.utime_us = now_us;
  event.cycle = status.cycle;
  event.kind = lcm_bridge::EventKind::kLinkRefusal;
  event.faults = status.faults;
  event.health = status.health;
  for (int i = 0; i < 3; ++i) event.drive_error[i] = status.drive_error[i];
  event.command_sequence = note.command_sequence;
  event.command_mode = note.command_mode;
  event.link_refusal = note.why;
  if (!queues_.events.TryPush(event)) ++events_not_published_;
  queues_.publisher_bell.Ring();
}

bool ControlLoop::LimitReached(double elapsed_s) const {
  if (options_.max_cycles != 0 && cycles_ >= options_.max_cycles) return true;
  return options_.duration_s > 0.0 && elapsed_s >= options_.duration_s - 0.5 * options_.period_s;
}

std::uint64_t ControlLoop::Run(const std::atomic<bool>& stop) {
  controller_.SetReadingClockComparable(hal_.ReadingsKeepLoopPace());
  if (options_.lockstep) {
    RunLockstep(stop);
  } else {
    RunRealtime(stop);
  }
  return cycles_;
}

void ControlLoop::RunLockstep(const std::atomic<bool>& stop) {
  // Simulated time: the firmware cannot tell it from a real clock except by its pace.
  const double period_us = options_.period_s * 1e6;
  while (!stop.load(std::memory_order_relaxed) &&
         !LimitReached(static_cast<double>(cycles_) * options_.period_s)) {
    RunCycle(options_.period_s, static_cast<std::uint64_t>(std::llround(static_cast<double>(cycles_) * period_us)));
  }
}

void ControlLoop::RunRealtime(const std::atomic<bool>& stop) {
  const auto period_ns = static_cast<std::int64_t>(std::llround(options_.period_s * 1e9));
  const std::int64_t start_ns = MonotonicNs();
  std::int64_t deadline_ns = start_ns;
  std::int64_t last_wake_ns = start_ns - period_ns;
  while (!stop.load(std::memory_order_relaxed) && !LimitReached(Seconds(deadline_ns - start_ns))) {
    const timespec wake = rt::MonotonicTimespec(deadline_ns);
    if (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &wake, nullptr) == EINTR) continue;
    const std::int64_t woke_ns = MonotonicNs();
    stats_.lateness_s = Seconds(std::max<std::int64_t>(0, woke_ns - deadline_ns));
    stats_.lateness_max_s = std::max(stats_.lateness_max_s, stats_.lateness_s);
    RunCycle(Seconds(woke_ns - last_wake_ns), static_cast<std::uint64_t>((woke_ns - start_ns) / 1000));
    last_wake_ns = woke_ns;
    // Ride through an overrun: count the deadlines missed and aim at the next one still ahead.
    deadline_ns += period_ns;
    const std::int64_t end_ns = MonotonicNs();
    if (end_ns > deadline_ns) {
      const std::int64_t missed = 1 + (end_ns - deadline_ns) / period_ns;
      stats_.overruns += static_cast<std::uint64_t>(missed);
      deadline_ns += missed * period_ns;
    }
  }
}

}  // namespace vsa::app
