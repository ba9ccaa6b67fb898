// SPDX-License-Identifier: Apache-2.0
#pragma once

#include <cstdint>

#include "vsa/config/actuator_config.h"
#include "vsa/spring/spring_table.h"

namespace vsa {

/// Outcome of comparing the firmware's spring table with the actuator config it is asked to run.
struct SpringTableCheck {
  bool ok = false;
  std::uint64_t table_hash = 0;
  std::uint64_t config_hash = 0;
  const char* field = nullptr;  ///< first differing parameter ("spring.width_m"), or nullptr
  char message[640] = {};       ///< empty when ok, e.g. "config's spring parameters (hash 0x...)
                                ///< differ from the firmware's table (hash 0x...): rebuild with ..."
  /// The same as a ConfigError; it points into this object, so keep the check alive meanwhile.
  ConfigError error() const { return ok ? ConfigError{} : ConfigError{"spring", message}; }
};

/// The start-up check: the table was generated from the same spring parameters (SpringParamsHash of
/// SpringParamsFromConfig(config)), and is itself usable (CheckSpringTableData). No heap.
/// `remedy` ends the message of a mismatch: by default how to rebuild the compiled-in table; a table
/// loaded from a file names how to generate the file instead.
SpringTableCheck CheckSpringTableMatches(const SpringTableData& table, const ActuatorConfig& config,
                                         const char* remedy = nullptr);

}  // namespace vsa
