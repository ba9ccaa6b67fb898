// SPDX-License-Identifier: Apache-2.0
#pragma once

// What the firmware says it is (identity_t on [NAME/]VSA_IDENTITY): fixed facts gathered at
// start (build, hashes, HAL) and the loop's state as of its last telemetry sample. Translated on
// the publisher thread, never on the control thread (strings: this allocates).

#include <cstdint>
#include <string>

#include <vsa_lcm/identity_t.hpp>

#include "vsa/control/status.h"

namespace vsa::lcm_bridge {

/// Fixed at start. Empty strings are unknown.
struct IdentityInfo {
  std::string actuator;           ///< the config's `name:` ("" unnamed)
  std::string version;            ///< git describe --always --dirty --tags
  std::string git_commit;         ///< 40 hex digits
  std::string build_type;
  std::string target;             ///< e.g. "x86_64-linux-gnu"
  std::string hal;                ///< "sim", "can"
  std::string spring_table_hash;  ///< "0x%016llx"
  std::string spring_table_source;  ///< "compiled-in (from X.yaml)" or "file PATH (nominal, from X.yaml, sha256 ..)"
  std::string config_hash;        ///< sha256 hex of the actuator config file
  std::string can_config_hash;    ///< sha256 hex of the CAN config file, "" without
  std::string calibration_hash;   ///< sha256 hex of the calibration file in use, "" without
  std::string calibration_status; ///< "loaded", "none yet: uncalibrated", "refused: why", ...
};

/// The loop as of its last telemetry sample.
struct IdentityLive {
  std::int64_t uptime_us = 0;
  std::uint64_t cycles = 0;
  Mode mode = Mode::kIdle;
  std::uint32_t faults = 0;
  std::uint64_t overruns = 0;
  double lateness_max_s = 0.0;
  bool running = false;           ///< a sample came recently (the loop is not stalled)
  double since_sample_s = 0.0;    ///< age of the last sample (for the health line)
};

/// "ok", "faults 0x5 (feedback_timeout, bus)", "loop stalled: no sample for 2.1 s", ... one line.
std::string HealthLine(const IdentityLive& live);
/// The message; healthy = running and no latched fault.
vsa_lcm::identity_t ToLcm(const IdentityInfo& info, const IdentityLive& live, std::int64_t utime_us);

/// "0x%016llx".
std::string HexHash64(std::uint64_t hash);

}  // namespace vsa::lcm_bridge
