// SPDX-License-Identifier: Apache-2.0
#include "vsa/plant_server/plant_server.h"

#include <poll.h>
#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cmath>

#include <vsa_lcm/motor_command_t.hpp>
#include <vsa_lcm/plant_feedback_t.hpp>
#include <vsa_lcm/plant_state_t.hpp>

#include "vsa/hal/sim/plant_wire.h"
#include "vsa/lcmtypes/channel_name.h"
#include "vsa/rt/clock.h"
#include "vsa/sim/hal_link.h"
#include "vsa/plant_server/plant_state_lcm.h"

namespace vsa::plant_server {
namespace {

using rt::MonotonicNs;

std::int64_t Decimation(double rate_hz, double state_rate_hz) {
  if (!(state_rate_hz > 0.0)) return 0;  // never
  return std::max<std::int64_t>(1, std::llround(rate_hz / state_rate_hz));
}

}  // namespace

PlantServer::PlantServer(lcm::LCM& lcm, sim::Plant& plant, const PlantServerOptions& options)
    : lcm_(lcm),
      plant_(plant),
      options_(options),
      command_channel_(ChannelName(options.actuator, lcm_bridge::kMotorCommandChannel)),
      feedback_channel_(ChannelName(options.actuator, lcm_bridge::kPlantFeedbackChannel)),
      state_channel_(ChannelName(options.actuator, kPlantStateChannel)),
      period_s_(1.0 / options.rate_hz),
      state_decimation_(Decimation(options.rate_hz, options.state_rate_hz)),
      watchdog_(options.clock == Clock::kRealtime ? options.watchdog_timeout_s : 0.0) {
  if (options.faults != nullptr) plant_faults_.emplace(*options.faults);
}

PlantServer::~PlantServer() {
  if (subscription_ != nullptr) lcm_.unsubscribe(subscription_);
}

bool PlantServer::Start(std::string* error) {
  if (!lcm_.good()) {
    *error = "LCM is not usable (check --lcm-url)";
    return false;
  }
  subscription_ = lcm_.subscribe(command_channel_, &PlantServer::OnCommand, this);
  if (subscription_ == nullptr) {
    *error = "cannot subscribe to " + command_channel_;
    return false;
  }
  // A lockstep firmware sends one command per answer: never let LCM drop one.
  subscription_->setQueueCapacity(1000);
  StepAndPublish(0, sim::DriveInput{});  // the initial state, sensed once
  return true;
}

void PlantServer::OnCommand(const lcm::ReceiveBuffer* buffer, const std::string&) {
  vsa_lcm::motor_command_t message;
  if (message.decode(buffer->data, 0, static_cast<int>(buffer->data_size)) < 0) {
    ++stats_.undecodable;
    return;
  }
  ++stats_.commands;
  Apply(sim::ToDriveInput(lcm_bridge::FromLcm(message)), message.cycle);
}

void PlantServer::Apply(const sim::DriveInput& input, std::int64_t cycle) {
  const bool repeat = applied_ && cycle == stats_.last_cycle;
  applied_ = true;
  stats_.last_cycle = cycle;
  if (options_.clock == Clock::kLockstep) {
    const sim::FaultSchedule* f = options_.faults;
    if (f != nullptr && f->Active(sim::FaultKind::kDeath, cycle) != nullptr) {
      stats_.dead = true;  // no answer, ever again
      return;
    }
    const bool withheld = Withheld(cycle);
    if (repeat) {
      ++stats_.repeats;
      if (withheld) {
        ++stats_.answers_withheld;
      } else {
        SendFeedback();
      }
      return;
    }
    enable_requested_ = input.enable;
    sim::DriveInput applied = input;
    // A drive refusing closed loop stays idle: no torque from either.
    if (f != nullptr && f->Active(sim::FaultKind::kRefuseClosedLoop, cycle) != nullptr) applied.enable = false;
    if (plant_faults_) plant_faults_->BeforeStep(cycle, &plant_);
    if (withheld) ++stats_.answers_withheld;
    StepAndPublish(1, applied, !withheld);
  } else {
    watchdog_.Feed(PlantUs());
    if (!input.enable) watchdog_tripped_ = false;  // disabled: the drives' errors clear
    held_ = input;
  }
}

std::uint64_t PlantServer::PlantUs() const {
  return static_cast<std::uint64_t>(std::llround(plant_.state().time_s * 1e6));
}

void PlantServer::CheckWatchdog() {
  if (watchdog_tripped_ || !held_.enable || !watchdog_.Expired(PlantUs())) return;
  watchdog_tripped_ = true;
  ++stats_.watchdog_trips;
}

bool PlantServer::Withheld(std::int64_t cycle) const {
  const sim::FaultSchedule* f = options_.faults;
  if (f == nullptr) return false;
  if (f->Active(sim::FaultKind::kSilent, cycle) != nullptr) return true;
  const sim::FaultEvent* drop = f->Active(sim::FaultKind::kDrop, cycle);
  return drop != nullptr && sim::FaultChance(f->seed, 1, cycle, drop->value);
}

void PlantServer::ApplyTransportFaults(std::int64_t cycle, bool enable, Feedback* feedback) const {
  const sim::FaultSchedule* f = options_.faults;
  if (f == nullptr) return;
  for (int i = 0; i < 3; ++i) {
    if (const sim::FaultEvent* e = f->Active(sim::FaultKind::kAxisError, cycle, i)) {
      feedback->drive_error[i] |= static_cast<std::uint32_t>(e->value);
      feedback->health |= kHealthDriveFault;
    }
  }
  if (enable && f->Active(sim::FaultKind::kRefuseClosedLoop, cycle) != nullptr) {
    feedback->health |= kHealthDriveNotReady;
  }
}

void PlantServer::StepAndPublish(int periods, const sim::DriveInput& input, bool publish) {
  for (int i = 0; i < periods; ++i) {
    plant_.Step(period_s_, input);
    ++stats_.steps;
    if (state_decimation_ > 0 && stats_.steps % static_cast<std::uint64_t>(state_decimation_) == 0) SendState();
  }
  // Sense exactly once per answer: the sensors' noise and latency advance with each call.
  sim::SensorReadings readings = plant_.Sense();
  Feedback feedback;
  if (plant_faults_ && applied_) {
    feedback = sim::ToFeedback(plant_faults_->Apply(stats_.last_cycle, readings));
    ApplyTransportFaults(stats_.last_cycle, enable_requested_, &feedback);
  } else {
    feedback = sim::ToFeedback(readings);
  }
  // The drives' own errors: overspeed (the drive model), the watchdog (this front end's).
  for (int m = 0; m < 2; ++m) {
    const std::uint32_t error = plant_.drive_error(m) | (watchdog_tripped_ ? sim::kDriveErrorWatchdogTimerExpired : 0u);
    if (error == 0) continue;
    feedback.drive_error[m] |= error;
    feedback.health |= kHealthDriveFault;
  }
  const vsa_lcm::plant_feedback_t message = lcm_bridge::ToLcm(feedback, stats_.last_cycle);
  feedback_size_ = message.encode(feedback_bytes_.data(), 0, static_cast<int>(feedback_bytes_.size()));
  if (publish) SendFeedback();
}

void PlantServer::SendFeedback() {
  if (feedback_size_ <= 0) return;
  lcm_publish(lcm_.getUnderlyingLCM(), feedback_channel_.c_str(), feedback_bytes_.data(),
              static_cast<unsigned>(feedback_size_));
  ++stats_.feedback_sent;
}

void PlantServer::SendState() {
  const vsa_lcm::plant_state_t message = ToLcm(plant_.state(), plant_.environment(), stats_.last_cycle);
  const int size = message.encode(state_bytes_.data(), 0, static_cast<int>(state_bytes_.size()));
  if (size <= 0) return;
  lcm_publish(lcm_.getUnderlyingLCM(), state_channel_.c_str(), state_bytes_.data(),
              static_cast<unsigned>(size));
  ++stats_.states_sent;
}

void PlantServer::Run(const std::atomic<bool>& stop) {
  if (options_.clock == Clock::kLockstep) {
    RunLockstep(stop);
  } else {
    RunRealtime(stop);
  }
}

bool PlantServer::DurationReached() const {
  return options_.duration_s > 0.0 && plant_.state().time_s >= options_.duration_s - 0.5 * period_s_;
}

void PlantServer::RunLockstep(const std::atomic<bool>& stop) {
  const int beacon_ms = std::max(1, static_cast<int>(std::lround(options_.beacon_period_s * 1e3)));
  pollfd fd{lcm_.getFileno(), POLLIN, 0};
  while (!stop.load(std::memory_order_relaxed) && !DurationReached() && !stats_.dead) {
    const int ready = poll(&fd, 1, beacon_ms);
    if (ready > 0) {
      lcm_.handleTimeout(0);  // a command: one step and its answer, in OnCommand
    } else if (ready == 0 && !(applied_ && Withheld(stats_.last_cycle))) {
      SendFeedback();  // nobody is driving: say where the plant is
      ++stats_.beacons;
    }
    // ready < 0: a signal (EINTR); the loop condition decides.
  }
}

void PlantServer::RunRealtime(const std::atomic<bool>& stop) {
  const auto period_ns = static_cast<std::int64_t>(std::llround(period_s_ * 1e9));
  std::int64_t next_ns = MonotonicNs() + period_ns;
  while (!stop.load(std::memory_order_relaxed) && !DurationReached()) {
    const timespec wake = rt::MonotonicTimespec(next_ns);
    if (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &wake, nullptr) == EINTR) continue;
    while (lcm_.handleTimeout(0) > 0) {
    }  // the newest command wins (OnCommand holds it)
    const std::int64_t late_ns = MonotonicNs() - next_ns;
    stats_.lateness_max_s = std::max(stats_.lateness_max_s, static_cast<double>(late_ns) * 1e-9);
    // Every deadline passed is a period to simulate: plant time keeps up with the wall clock.
    const std::int64_t due = 1 + std::max<std::int64_t>(0, late_ns / period_ns);
    stats_.overruns += static_cast<std::uint64_t>(due - 1);
    const int periods = static_cast<int>(std::min<std::int64_t>(due, kMaxCatchUp));
    stats_.dropped_periods += static_cast<std::uint64_t>(due - periods);
    CheckWatchdog();
    sim::DriveInput input = held_;
    if (watchdog_tripped_) input.enable = false;
    StepAndPublish(periods, input);
    next_ns += due * period_ns;
  }
}

}  // namespace vsa::plant_server
