// SPDX-License-Identifier: Apache-2.0
#pragma once

// The scripted session the Cortex-M4F harness replays (mcu_session_main.cpp): a host closed-loop
// run's feedback, the operator's commands at their cycles and the host controller's MotorCommand
// each cycle. Written at build time by vsa_mcu_session_gen (session_gen.cpp), compiled into the image.

#include <cmath>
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

/// libm on the host for one argument x (in [0.01, 10]): exp(-x), log(100 x), sin(x), cos(x),
/// asin(x / 10.01), pow(x, 0.37 + x / 10), tan(x / 10), cbrt(x), sqrt(x): the functions the core calls.
struct LibmSample {
  double x;
  double values[9];
};
inline constexpr int kLibmFunctionCount = 9;
inline constexpr const char* kLibmFunctionNames[kLibmFunctionCount] = {"exp", "log", "sin", "cos", "asin",
                                                                     "pow", "tan", "cbrt", "sqrt"};
inline void EvaluateLibm(double x, double* out) {
  out[0] = std::exp(-x);
  out[1] = std::log(100.0 * x);
  out[2] = std::sin(x);
  out[3] = std::cos(x);
  out[4] = std::asin(x / 10.01);
  out[5] = std::pow(x, 0.37 + x / 10.0);
  out[6] = std::tan(x / 10.0);
  out[7] = std::cbrt(x);
  out[8] = std::sqrt(x);
}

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
extern const int kLibmSampleCount;
extern const LibmSample kLibm[];
/// What the session covers, one line (for the report).
extern const char kScript[];

}  // namespace vsa::mcu_session
