// SPDX-License-Identifier: Apache-2.0
#pragma once

#include <cstdint>
#include <string>

namespace vsa::app {

/// vsa_firmware's command line.
struct AppOptions {
  std::string config_path;          ///< --config: the actuator config (required)
  std::string hal = "sim";          ///< --hal: backend name (see HalBackends)
  std::string lcm_url;              ///< --lcm-url: commands, telemetry and the sim HAL (default: udpm ttl=0)
  bool lockstep = false;            ///< --lockstep: period from the config, paced by the HAL's Read
  std::uint64_t cycles = 0;         ///< --cycles N: run N cycles, then exit 0 (0: no limit)
  double duration_s = 0.0;          ///< --duration S: run S seconds (simulated in lockstep), then exit 0
  double telemetry_rate_hz = 0.0;   ///< --telemetry-rate-hz; 0: control.telemetry_rate_hz
  int rt_priority = -1;             ///< --rt-priority N (SCHED_FIFO 1..99, 0 off); -1: 80, off in lockstep
  bool mlock = true;                ///< --no-mlockall clears it
  double lockstep_timeout_s = 0.25; ///< --lockstep-timeout S: the longest wait for the plant's answer
  double start_timeout_s = 5.0;     ///< --start-timeout S: the longest wait for the HAL to come up
  std::string iface;                ///< --iface NAME (--hal can)
  std::string can_config;           ///< --can-config FILE (--hal can)
  std::string replay;               ///< --replay LOG: operator commands keyed to their cycles
  std::string command_key;          ///< --command-key FILE: only commands signed with it pass
  std::string calibration;          ///< --calibration FILE: the zeros and homed offset kept ("" none)
  std::string spring_table;         ///< --spring-table FILE: the table file to run ("" compiled-in)
  bool spring_table_if_present = false;  ///< --spring-table-if-present FILE: the same, only if it exists
  double command_window_s = 2.0;    ///< --command-window S: a signed command's utime vs the wall clock
  bool help = false;                ///< --help
};

struct AppOptionsParse {
  bool ok = false;
  AppOptions options;
  std::string error;  ///< what was wrong and what is allowed
};

AppOptionsParse ParseAppOptions(int argc, const char* const* argv);
/// The --help text.
std::string AppUsage();

/// Telemetry every `decimation` cycles: rate_hz / telemetry_rate_hz must be a whole number >= 1.
/// 0 with `error` otherwise.
int TelemetryDecimation(double rate_hz, double telemetry_rate_hz, std::string* error);

}  // namespace vsa::app
