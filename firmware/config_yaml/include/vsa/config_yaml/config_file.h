// SPDX-License-Identifier: Apache-2.0
#pragma once

#include <string>

#include "vsa/config/actuator_config.h"

namespace vsa {

/// Outcome of reading a config file. On failure `error` names the file, the line and the field,
/// what was wrong and what is allowed, e.g.
/// "cfg.yaml:7: spring.length_m: must be a number > 0, got -0.06".
struct ConfigLoad {
  bool ok = false;
  ActuatorConfig config;
  std::string error;
};

/// Reads and checks a whole actuator config. Every key is required; unknown keys are refused.
ConfigLoad LoadActuatorConfig(const std::string& path);
/// The same from YAML text; `name` stands for the file in messages.
ConfigLoad ParseActuatorConfig(const std::string& yaml_text, const std::string& name);

/// The config as YAML that LoadActuatorConfig reads back to the same values.
std::string ActuatorConfigToYaml(const ActuatorConfig& config);

}  // namespace vsa
