// SPDX-License-Identifier: Apache-2.0
#pragma once

// The scripted session the Cortex-M4F harness replays (mcu_session_main.cpp): a host closed-loop
// run's feedback, the operator's commands at their cycles and the host controller's MotorCommand
// each cycle. Written at build time by vsa_mcu_session_gen (session_gen.cpp), compiled into the image.

#include <cstdint>

#include "vsa/control/command.h"
#include "vsa/control/io.h"

namespace vsa::mcu_session {

/// An operator command as the host submitted it, before the Update of `cycle`.
struct SessionCommand {
  int cycle;
  std::uint64_t now_us;
  ActuatorCommand command;
  CommandReason host_reason;
};

/// The host's output of one cycle (MotorCommand), compared with the target's.
struct HostCommand {
  double motor1_torque_Nm;
  double motor2_torque_Nm;
  bool enable;
};

/// Feeds ActuatorConfig::Visit the values in field order (all int or double), as the host loaded
/// them from the config file: the target has no YAML reader.
struct ConfigValues {
  const double* values;
  int count;
  int next = 0;
  template <typename S> void Section(const char*, S* section) { section->Visit(*this); }
  template <typename T, typename R> void Field(const char*, T* field, R) {
    *field = static_cast<T>(values[next < count ? next : count - 1]);
    ++next;
  }
};

extern const double kDt_s;
extern const double kConfigValues[];
extern const int kConfigValueCount;
extern const int kCycleCount;
extern const Feedback kFeedback[];
extern const HostCommand kHostCommand[];
extern const int kCommandCount;
extern const SessionCommand kCommands[];
/// What the session covers, one line (for the report).
extern const char kScript[];

}  // namespace vsa::mcu_session
