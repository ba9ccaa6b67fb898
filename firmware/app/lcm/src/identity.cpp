// SPDX-License-Identifier: Apache-2.0
#include "vsa/app/lcm/identity.h"

#include <cstdio>

namespace vsa::lcm_bridge {

std::string HexHash64(std::uint64_t hash) {
  char text[24];
  std::snprintf(text, sizeof text, "0x%016llx", static_cast<unsigned long long>(hash));
  return text;
}

std::string HealthLine(const IdentityLive& live) {
  std::string line;
  if (!live.running) {
    char text[96];
    if (live.cycles == 0) {
      std::snprintf(text, sizeof text, "loop not running yet (no cycle)");
    } else {
      std::snprintf(text, sizeof text, "loop stalled: no sample for %.1f s (at cycle %llu)", live.since_sample_s,
                    static_cast<unsigned long long>(live.cycles));
    }
    line = text;
  }
  if (live.faults != 0) {
    char hex[16];
    std::snprintf(hex, sizeof hex, "0x%x", live.faults);
    std::string names;
    for (int bit = 0; bit < 32; ++bit) {
      const std::uint32_t mask = 1u << bit;
      if ((live.faults & mask) == 0) continue;
      names += (names.empty() ? "" : ", ") + std::string(FaultBitName(mask));
    }
    line += (line.empty() ? "" : "; ") + std::string("faults ") + hex + " (" + names + ")";
  }
  return line.empty() ? "ok" : line;
}

vsa_lcm::identity_t ToLcm(const IdentityInfo& info, const IdentityLive& live, std::int64_t utime_us) {
  vsa_lcm::identity_t m;
  m.utime = utime_us;
  m.actuator = info.actuator;
  m.version = info.version;
  m.git_commit = info.git_commit;
  m.build_type = info.build_type;
  m.target = info.target;
  m.hal = info.hal;
  m.spring_table_hash = info.spring_table_hash;
  m.spring_table_source = info.spring_table_source;
  m.config_hash = info.config_hash;
  m.can_config_hash = info.can_config_hash;
  m.calibration_hash = info.calibration_hash;
  m.calibration_status = info.calibration_status;
  m.uptime_us = live.uptime_us;
  m.cycles = static_cast<std::int64_t>(live.cycles);
  m.mode = static_cast<std::int32_t>(live.mode);
  m.faults = static_cast<std::int32_t>(live.faults);
  m.overruns = static_cast<std::int64_t>(live.overruns);
  m.lateness_max_ms = live.lateness_max_s * 1e3;
  m.healthy = live.running && live.faults == 0;
  m.health = HealthLine(live);
  return m;
}

}  // namespace vsa::lcm_bridge
