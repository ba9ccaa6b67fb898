// SPDX-License-Identifier: Apache-2.0
#include "vsa/can_drives/drive_bank.h"

#include <algorithm>
#include <cmath>

namespace vsa {
namespace {

// Real time: at most this many plant ticks are run to catch up after a late wake-up; beyond
// that the plant's clock is resynchronised (and the dropped ticks counted).
constexpr int kMaxCatchUpTicks = 50;

std::uint64_t PeriodUs(double rate_hz) {
  return rate_hz > 0.0 ? static_cast<std::uint64_t>(std::llround(1e6 / rate_hz)) : 0;
}

// Lockstep: a message at `rate_hz` goes out every this many steps of `step_s` (0: never).
std::uint64_t StepsPerMessage(double step_s, double rate_hz) {
  if (!(rate_hz > 0.0)) return 0;
  return static_cast<std::uint64_t>(std::max(1.0, std::round(1.0 / (step_s * rate_hz))));
}

// Next time a periodic event is due after firing at `now_us`; resynchronised when behind.
std::uint64_t NextDue(std::uint64_t due_us, std::uint64_t period_us, std::uint64_t now_us) {
  due_us += period_us;
  return due_us <= now_us ? now_us + period_us : due_us;
}

}  // namespace

DriveBank::DriveBank(const CanBusConfig& bus, DriveTiming timing, double step_s, DrivenPlant* plant,
                     const DriveBankSettings& settings)
    : timing_(timing),
      step_s_(step_s),
      step_us_(static_cast<std::uint64_t>(std::llround(step_s * 1e6))),
      plant_(plant),
      nodes_{OdriveAxisEmulator(static_cast<std::uint8_t>(bus.nodes.motor1_node_id), true, settings.endpoints),
             OdriveAxisEmulator(static_cast<std::uint8_t>(bus.nodes.motor2_node_id), true, settings.endpoints),
             OdriveAxisEmulator(static_cast<std::uint8_t>(bus.nodes.link_node_id), false, settings.endpoints)} {
  if (step_us_ == 0) step_us_ = 1;
  if (settings.start == DriveSettingsStart::kConfigured) {
    const RequiredDriveSettings required = RequiredSettings(bus, settings.setup);
    for (int i = 0; i < kNodes; ++i) nodes_[i].ApplySettings(required, i);
  }
  UpdateSchedule(0);
}

void DriveBank::UpdateSchedule(std::uint64_t now_us) {
  for (int i = 0; i < kNodes; ++i) {
    if (schedule_known_ && nodes_[i].settings_changes() == settings_seen_[i]) continue;
    settings_seen_[i] = nodes_[i].settings_changes();
    const double ms[kKinds] = {nodes_[i].setting(DriveKey::kEncoderMs), nodes_[i].setting(DriveKey::kTorquesMs),
                               nodes_[i].setting(DriveKey::kErrorMs)};
    for (int k = 0; k < kKinds; ++k) {
      Cyclic& c = cyclic_[i][k];
      if (c.ms == ms[k]) continue;
      c.ms = ms[k];
      const double rate_hz = ms[k] > 0.0 ? 1000.0 / ms[k] : 0.0;
      c.period_us = PeriodUs(rate_hz);
      c.every_steps = StepsPerMessage(step_s_, rate_hz);
      c.next_us = now_us;  // switched on or re-timed: due at once
    }
  }
  // Lockstep: a drive's own errors reach the master with the step-keyed Get_Error, not with a
  // heartbeat that goes by the wall clock (OdriveAxisEmulator::DeferSpontaneousErrors). A node
  // without a Get_Error schedule of its own (the link, whose error_msg_rate_ms is 0) goes with the
  // motors', as it always has: its errors stay out of its heartbeats, deterministically.
  const bool lockstep = timing_ == DriveTiming::kLockstep;
  const bool motors_report = cyclic_[0][kErrors].every_steps != 0 || cyclic_[1][kErrors].every_steps != 0;
  for (int i = 0; i < kNodes; ++i) {
    const bool own = cyclic_[i][kErrors].every_steps != 0;
    nodes_[i].DeferSpontaneousErrors(lockstep && (own || (!nodes_[i].has_motor() && motors_report)));
  }
  schedule_known_ = true;
}

bool DriveBank::SetSetting(int index, std::string_view name, double value) {
  if (index < 0 || index >= kNodes || !nodes_[index].SetSetting(name, value)) return false;
  UpdateSchedule(last_now_us_);
  return true;
}

int DriveBank::IndexOfNode(std::uint8_t node_id) const {
  for (int i = 0; i < kNodes; ++i) {
    if (nodes_[i].node_id() == node_id) return i;
  }
  return -1;
}

void DriveBank::Reset(std::uint64_t now_us) {
  last_now_us_ = now_us;
  for (OdriveAxisEmulator& n : nodes_) n.Reset(now_us);
  UpdateSchedule(now_us);
  for (int i = 0; i < kNodes; ++i) torque_inputs_at_step_[i] = nodes_[i].torque_inputs();
  next_tick_us_ = now_us + step_us_;
  for (auto& node : cyclic_) {
    for (Cyclic& c : node) c.next_us = now_us;
  }
  const sim::SensorReadings fb = plant_->Sense();
  nodes_[0].SetMeasurement(fb.motor1, fb.motor1_torque_Nm);
  nodes_[1].SetMeasurement(fb.motor2, fb.motor2_torque_Nm);
  nodes_[2].SetMeasurement(fb.link, 0.0);
}

sim::DriveInput DriveBank::Command() const {
  sim::DriveInput command;
  command.motor1_torque_Nm = nodes_[0].torque_setpoint_Nm();
  command.motor2_torque_Nm = nodes_[1].torque_setpoint_Nm();
  command.enable = nodes_[0].closed_loop() || nodes_[1].closed_loop();
  if (nodes_[1].closed_loop() && nodes_[1].position_control()) {
    command.motor2_mode = sim::DriveMode::kPosition;
    command.motor2_pos_rad = nodes_[1].input_pos_rad();
    command.motor2_vel_ff_rad_per_s = nodes_[1].input_vel_rad_per_s();
  }
  return command;
}

// The axes' bus-level state and the plant's drive models kept in step: limits from Set_Limits go
// to the drive model; an error the model raised (overspeed) disarms its axis with those bits; an
// axis that is not armed leaves its model clear for the next closed-loop request.
void DriveBank::SyncDrives() {
  constexpr double kTwoPi = 6.283185307179586;
  for (int i = 0; i < 2; ++i) {
    OdriveAxisEmulator& n = nodes_[i];
    if (n.limits_changes() != limits_applied_[i]) {
      limits_applied_[i] = n.limits_changes();
      plant_->SetDriveLimits(i, static_cast<double>(n.limits().velocity_limit_rev_per_s) * kTwoPi,
                             static_cast<double>(n.limits().current_limit_A));
    }
    if (n.gains_changes() != gains_applied_[i]) {
      gains_applied_[i] = n.gains_changes();
      auto per_rad = [](float per_rev) { return per_rev < 0.0f ? -1.0 : static_cast<double>(per_rev) / kTwoPi; };
      plant_->SetDriveGains(i, static_cast<double>(n.pos_gain()), per_rad(n.vel_gains().vel_gain),
                            per_rad(n.vel_gains().vel_integrator_gain));
    }
    if (!n.closed_loop()) plant_->ClearDriveErrors(i);
  }
}

void DriveBank::StepPlant(double dt_s) {
  SyncDrives();
  plant_->Step(dt_s, Command());
  for (int i = 0; i < 2; ++i) {
    const std::uint32_t error = plant_->DriveError(i);
    if (error != 0 && nodes_[i].closed_loop()) nodes_[i].InjectError(error);
  }
  const sim::SensorReadings fb = plant_->Sense();
  nodes_[0].SetMeasurement(fb.motor1, fb.motor1_torque_Nm);
  nodes_[1].SetMeasurement(fb.motor2, fb.motor2_torque_Nm);
  nodes_[2].SetMeasurement(fb.link, 0.0);
  ++stats_.steps;
}

void DriveBank::PushCyclic(const bool (&due)[kNodes][kKinds], DriveFrames* out) {
  for (int i = 0; i < kNodes; ++i) {
    if (silent(i)) continue;
    const sim::FaultEvent* drop = faults_ != nullptr ? faults_->Active(sim::FaultKind::kDrop, fault_cycle_, i) : nullptr;
    const bool dropped = drop != nullptr && sim::FaultChance(faults_->seed, 1u + static_cast<std::uint64_t>(i),
                                                             fault_cycle_, drop->value);
    if (due[i][kEstimates] && !dropped) nodes_[i].PushEstimates(out);
    if (due[i][kTorques]) nodes_[i].PushTorques(out);
    if (due[i][kErrors]) nodes_[i].PushErrorStatus(out);
  }
}

void DriveBank::OnFrame(const CanFrame& frame, std::uint64_t now_us, DriveFrames* out) {
  ++stats_.frames_in;
  last_now_us_ = now_us;
  const int index = (frame.id & (kCanEffFlag | kCanErrFlag)) == 0 ? IndexOfNode(odrive::NodeOf(frame.id)) : -1;
  if (index < 0) {
    ++stats_.unknown_node;
    return;
  }
  if (faults_ != nullptr && index == 0 && odrive::CmdOf(frame.id) == static_cast<std::uint8_t>(odrive::Cmd::kSetInputTorque)) {
    ++fault_cycle_;  // one a cycle from the firmware, heard or not
    ApplyFaults();
  }
  if (silent(index)) return;  // unplugged: the frame never reaches it
  nodes_[index].OnFrame(frame, now_us, out);
  UpdateSchedule(now_us);  // an RxSdo write, a reboot: the cyclic messages follow
  if (timing_ != DriveTiming::kLockstep) return;
  // Lockstep: step once every listening motor node has a new torque input.
  bool any_motor = false;
  for (int i = 0; i < kNodes; ++i) {
    if (!nodes_[i].has_motor() || silent(i)) continue;
    // A motor in position control is fed at its own (lower) rate: it does not pace the steps, armed
    // or not (a disarmed one gets no torque inputs either, so it would stall the plant and with it
    // the step-keyed Get_Error that reports why it disarmed).
    if (nodes_[i].position_control()) continue;
    any_motor = true;
    if (nodes_[i].torque_inputs() == torque_inputs_at_step_[i]) return;
  }
  if (!any_motor) return;
  for (int i = 0; i < kNodes; ++i) torque_inputs_at_step_[i] = nodes_[i].torque_inputs();
  plant_->SetCycle(fault_cycle_);
  StepPlant(step_s_);
  auto every = [this](const Cyclic& c) { return c.every_steps != 0 && stats_.steps % c.every_steps == 0; };
  bool due[kNodes][kKinds];
  for (int i = 0; i < kNodes; ++i) {
    // Motor 1 and the link pace the master: their estimates follow every step (unless off);
    // motor 2's go at its own rate (the roller servo in the drive), like the other messages.
    due[i][kEstimates] = i == 1 ? every(cyclic_[i][kEstimates]) : cyclic_[i][kEstimates].period_us != 0;
    due[i][kTorques] = every(cyclic_[i][kTorques]);
    due[i][kErrors] = every(cyclic_[i][kErrors]);
  }
  PushCyclic(due, out);
}

void DriveBank::Advance(std::uint64_t now_us, DriveFrames* out) {
  last_now_us_ = now_us;
  if (timing_ == DriveTiming::kRealTime) {
    bool due[kNodes][kKinds];
    // A drive samples its encoder when it sends the estimate: each one that falls due goes out
    // with the step that reached its time, never the same state twice. A catch-up sends those
    // of its last two steps (a drive's burst to a late reader, cut to what one send holds): the
    // reader finds more than one and knows it skipped some.
    const std::uint64_t behind = now_us >= next_tick_us_ ? (now_us - next_tick_us_) / step_us_ + 1 : 0;
    const int steps = static_cast<int>(std::min<std::uint64_t>(behind, kMaxCatchUpTicks));
    if (behind > static_cast<std::uint64_t>(kMaxCatchUpTicks)) stats_.late_ticks += behind - kMaxCatchUpTicks;
    for (int step = 0; step < steps; ++step) {
      StepPlant(step_s_);
      const std::uint64_t tick_us = next_tick_us_;
      next_tick_us_ += step_us_;
      bool any = false;
      for (int i = 0; i < kNodes; ++i) {
        for (int k = 0; k < kKinds; ++k) due[i][k] = false;
        Cyclic& c = cyclic_[i][kEstimates];
        if (c.period_us == 0 || tick_us < c.next_us) continue;
        c.next_us = NextDue(c.next_us, c.period_us, tick_us);
        due[i][kEstimates] = step >= steps - 2;
        any = any || due[i][kEstimates];
      }
      if (any) PushCyclic(due, out);
    }
    if (behind > static_cast<std::uint64_t>(kMaxCatchUpTicks)) next_tick_us_ = now_us + step_us_;
    for (int i = 0; i < kNodes; ++i) {
      due[i][kEstimates] = false;
      for (int k = kEstimates + 1; k < kKinds; ++k) {
        Cyclic& c = cyclic_[i][k];
        due[i][k] = c.period_us != 0 && now_us >= c.next_us;
        if (due[i][k]) c.next_us = NextDue(c.next_us, c.period_us, now_us);
      }
    }
    PushCyclic(due, out);
  }
  for (int i = 0; i < kNodes; ++i) {
    if (silent(i)) {
      DriveFrames unheard;  // its heartbeats go nowhere
      nodes_[i].Tick(now_us, &unheard);
    } else {
      nodes_[i].Tick(now_us, out);
    }
  }
}

std::uint64_t DriveBank::NextDeadlineUs() const {
  std::uint64_t next = nodes_[0].NextDeadlineUs();
  for (const OdriveAxisEmulator& n : nodes_) {
    if (n.NextDeadlineUs() < next) next = n.NextDeadlineUs();
  }
  if (timing_ == DriveTiming::kRealTime) {
    if (next_tick_us_ < next) next = next_tick_us_;
    for (const auto& node : cyclic_) {
      for (int k = kEstimates + 1; k < kKinds; ++k) {  // the estimates go out with the steps
        const Cyclic& c = node[k];
        if (c.period_us != 0 && c.next_us < next) next = c.next_us;
      }
    }
  }
  return next;
}

void DriveBank::SetSilent(int index, bool silent) {
  for (int i = 0; i < kNodes; ++i) {
    if (index < 0 || index == i) silent_[i] = silent;
  }
  // A motor that comes back must not count torque inputs from before as a new pair.
  for (int i = 0; i < kNodes; ++i) torque_inputs_at_step_[i] = nodes_[i].torque_inputs();
}

void DriveBank::InjectError(int index, std::uint32_t bits) {
  if (index >= 0 && index < kNodes) nodes_[index].InjectError(bits);
}

void DriveBank::SetPersistentError(int index, std::uint32_t bits) {
  if (index >= 0 && index < kNodes) nodes_[index].SetPersistentError(bits);
}

void DriveBank::ApplyFaults() {
  const std::int64_t c = fault_cycle_;
  for (int i = 0; i < kNodes; ++i) {
    bool silent = false;
    for (sim::FaultKind kind : {sim::FaultKind::kDeath, sim::FaultKind::kBusOff, sim::FaultKind::kSilent}) {
      if (faults_->Active(kind, c, i) != nullptr) silent = true;
    }
    if (silent != fault_silent_[i]) {
      fault_silent_[i] = silent;
      // A node that comes back must not count torque inputs from before as a new pair.
      for (int j = 0; j < kNodes; ++j) torque_inputs_at_step_[j] = nodes_[j].torque_inputs();
    }
    const sim::FaultEvent* refuse = faults_->Active(sim::FaultKind::kRefuseClosedLoop, c, i);
    if ((refuse != nullptr) != refusing_[i]) {
      refusing_[i] = refuse != nullptr;
      nodes_[i].SetPersistentError(refuse != nullptr ? static_cast<std::uint32_t>(refuse->value) : 0u);
    }
  }
  for (int k = 0; k < faults_->size(); ++k) {
    const sim::FaultEvent& e = faults_->event(k);
    if (e.kind != sim::FaultKind::kAxisError || e.from_cycle != c) continue;
    for (int i = 0; i < kNodes; ++i) {
      if (e.Hits(i)) nodes_[i].InjectError(static_cast<std::uint32_t>(e.value));
    }
  }
}

std::uint32_t DriveBank::frames_ignored() const {
  std::uint32_t n = stats_.unknown_node;
  for (const OdriveAxisEmulator& node : nodes_) n += node.frames_ignored();
  return n;
}

}  // namespace vsa
