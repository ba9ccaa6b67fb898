// SPDX-License-Identifier: Apache-2.0
#pragma once

#include <atomic>
#include <cstdint>

#include "vsa/control/command.h"
#include "vsa/rt/doorbell.h"
#include "vsa/rt/spsc_ring.h"
#include "vsa/app/lcm/telemetry.h"

namespace vsa::app {

/// The hand-offs between the control thread and its two helpers, all lock-free and allocated
/// once, before the loop starts:
///   command thread --commands--> control thread --telemetry, events--> publisher thread
struct AppQueues {
  rt::SpscRing<ActuatorCommand, 64> commands;
  rt::SpscRing<lcm_bridge::TelemetrySample, 1024> telemetry;
  rt::SpscRing<lcm_bridge::Event, 256> events;
  rt::Doorbell publisher_bell;                  ///< rung after pushing telemetry or events
  std::atomic<std::uint64_t> commands_dropped{0};       ///< the command ring was full
};

}  // namespace vsa::app
