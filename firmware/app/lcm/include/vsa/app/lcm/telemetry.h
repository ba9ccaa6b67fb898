// SPDX-License-Identifier: Apache-2.0
#pragma once

// What the firmware publishes, as plain aggregates: the control thread copies these into
// lock-free rings; the publisher thread translates them to LCM (translate.h).

#include <cstdint>

#include "vsa/control/command.h"
#include "vsa/control/status.h"

namespace vsa::lcm_bridge {

/// The control loop's own statistics (times on CLOCK_MONOTONIC). The measured period passed to
/// the controller is ControllerStatus::period_s.
struct LoopStats {
  double read_s = 0.0;          ///< time in hal.Read (lockstep: the plant's round trip)
  double compute_s = 0.0;       ///< from the end of hal.Read to the end of hal.Write
  double compute_max_s = 0.0;
  double lateness_s = 0.0;      ///< wake-up lateness; 0 in lockstep
  double lateness_max_s = 0.0;
  std::uint64_t overruns = 0;           ///< deadlines missed (the loop rides through)
  std::uint64_t telemetry_dropped = 0;  ///< samples lost because the publisher fell behind
  std::uint64_t commands_dropped = 0;   ///< commands lost because the queue was full
};

/// One telemetry message's worth: the controller's status after a cycle, and the loop's stats.
struct TelemetrySample {
  std::uint64_t utime_us = 0;  ///< firmware's clock: simulated in lockstep, monotonic otherwise
  ControllerStatus status;
  LoopStats loop;
};

enum class EventKind : std::uint8_t {
  kFaults = 1,   ///< the latched faults changed
  kCommand = 2,  ///< a command was submitted (accepted or refused, see command_reason)
};

/// Something that must not be decimated away.
struct Event {
  std::uint64_t utime_us = 0;
  std::uint64_t cycle = 0;
  EventKind kind = EventKind::kFaults;
  std::uint32_t faults = 0;         ///< FaultBit, latched, after the event
  std::uint32_t faults_raised = 0;  ///< bits newly set
  std::uint32_t health = 0;
  std::uint32_t drive_error[3] = {0, 0, 0};
  std::uint32_t command_sequence = 0;
  std::uint8_t command_mode = 0;    ///< raw, as asked
  CommandReason command_reason = CommandReason::kAccepted;
};

}  // namespace vsa::lcm_bridge
