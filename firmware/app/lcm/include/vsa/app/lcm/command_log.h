// SPDX-License-Identifier: Apache-2.0
#pragma once

// Operator commands keyed to the control cycle that took them, read from an LCM log: the input of
// `vsa_firmware --replay LOG`, which makes a lockstep run deterministic. A log recorded from a run
// (lcm-logger, `vsa record`, `vsa demo --record`) holds both halves: each command on VSA_COMMAND
// and, on VSA_EVENTS, the event the firmware published when it took it (its cycle, by sequence).
// A scripted session (vsa_host.script) writes its commands in the same form.

#include <cstdint>
#include <string>
#include <vector>

#include "vsa/control/command.h"

namespace vsa::lcm_bridge {

/// A command and the control cycle it is submitted in: before the Update that makes
/// ControllerStatus::cycle equal `cycle` (the cycle its event names).
struct ScheduledCommand {
  std::uint64_t cycle = 0;
  ActuatorCommand command;
};

struct CommandLogLoad {
  bool ok = false;
  std::vector<ScheduledCommand> commands;  ///< by cycle, in the order they were taken
  std::size_t unmatched = 0;               ///< commands on VSA_COMMAND with no event (never taken)
  std::size_t undecodable = 0;             ///< messages on the two channels that did not decode
  std::string error;                       ///< what was wrong (no such file, not a log, no commands)
};

/// Reads `path`. A command whose sequence has several command events (a repeated sequence the
/// firmware refused as stale) is scheduled once per event, as the firmware saw it. `actuator`: the
/// config's name; its channels are read (ChannelName(actuator, VSA_COMMAND), ...).
CommandLogLoad LoadCommandLog(const std::string& path, const std::string& actuator = "");

}  // namespace vsa::lcm_bridge
