// SPDX-License-Identifier: Apache-2.0
#pragma once

#include <array>
#include <atomic>
#include <cstdint>

#include "vsa/app/loop_heartbeat.h"
#include "vsa/control/command.h"
#include "vsa/rt/doorbell.h"
#include "vsa/rt/spsc_ring.h"
#include "vsa/app/lcm/telemetry.h"

namespace vsa::app {

/// The hand-offs between the control thread and its two helpers, all lock-free and allocated
/// once, before the loop starts:
///   command thread --commands, link refusals--> control thread --telemetry, events--> publisher thread
struct AppQueues {
  rt::SpscRing<ActuatorCommand, 64> commands;
  /// What the command receiver refused, for the control thread to publish as events (a full ring
  /// loses the event, never the count below).
  rt::SpscRing<lcm_bridge::LinkRefusalNote, 256> link_refusals;
  rt::SpscRing<lcm_bridge::TelemetrySample, 1024> telemetry;
  rt::SpscRing<lcm_bridge::Event, 256> events;
  rt::Doorbell publisher_bell;                  ///< rung after pushing telemetry or events
  std::atomic<std::uint64_t> commands_dropped{0};       ///< the command ring was full
  std::atomic<std::uint64_t> refusal_events_dropped{0}; ///< the link-refusal ring was full: an event lost
  /// The command receiver's refusals by lcm_bridge::LinkRefusal (index 0 unused).
  std::array<std::atomic<std::uint64_t>, lcm_bridge::kLinkRefusalCount> link_refused{};
  LoopHeartbeat heartbeat;  ///< the control thread's cycle count and faults, for the service watchdog
  bool commands_signed = false;  ///< set before the threads start: a command key is configured
  /// The command receiver heard a message on [NAME/]VSA_IDENTITY_REQUEST (the publisher answers).
  std::atomic<bool> identity_requested{false};
};

}  // namespace vsa::app
