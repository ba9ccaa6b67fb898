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
  std::uint64_t events_dropped = 0;     ///< events lost because the publisher (or the loop, for refusals) fell behind
  // The command receiver's refusals (LinkRefusal), counted before the controller sees anything.
  bool commands_signed = false;             ///< a command key is configured: only signed commands pass
  std::uint64_t commands_undecodable = 0;   ///< not an actuator_command_t
  std::uint64_t commands_unsigned = 0;      ///< with a key: no tag
  std::uint64_t commands_bad_tag = 0;       ///< with a key: a tag that does not verify
  std::uint64_t commands_replayed = 0;      ///< with a key: sequence not newer than the last authenticated
  std::uint64_t commands_expired = 0;       ///< with a key: utime outside the window or before the start
  std::uint64_t commands_sequence_out_of_range = 0;  ///< with a key: sequence outside 0 .. 2^32 - 1
};

/// Why the command receiver refused a message (event_t.LINK_*); kNone: it passed.
enum class LinkRefusal : std::uint8_t {
  kNone = 0,
  kUndecodable = 1,
  kUnsigned = 2,
  kBadTag = 3,
  kReplayed = 4,
  kExpired = 5,
  kSequenceOutOfRange = 6,  ///< with a key: a sequence outside the uint32 range (0 .. 2^32 - 1)
};
inline constexpr int kLinkRefusalCount = 7;

/// A refusal as the receiver saw it, for the control thread to turn into an event.
struct LinkRefusalNote {
  LinkRefusal why = LinkRefusal::kNone;
  std::uint32_t command_sequence = 0;  ///< as received (0 when undecodable)
  std::uint8_t command_mode = 0;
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
  kLinkRefusal = 3,  ///< the command receiver refused a message (see link_refusal)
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
  LinkRefusal link_refusal = LinkRefusal::kNone;
};

}  // namespace vsa::lcm_bridge
