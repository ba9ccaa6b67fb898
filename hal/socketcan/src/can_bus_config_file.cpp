// SPDX-License-Identifier: Apache-2.0
#include "vsa/hal/socketcan/can_bus_config_file.h"

#include <string>

#include "vsa/config_yaml/yaml_config.h"

namespace vsa {

CanBusConfigLoad ParseCanBusConfig(const std::string& yaml_text, const std::string& name) {
  CanBusConfigLoad load;
  YAML::Node root;
  if (!ParseYamlConfig(yaml_text, name, &load.config, &load.error, &root)) return load;
  const ConfigError check = CheckConsistency(load.config);
  if (!check.ok()) {
    // "section.key" -> the line of that key in the file.
    const std::string field = check.field;
    const auto dot = field.find('.');
    int line = 1;
    if (dot != std::string::npos) {
      const YAML::Node& document = root;  // const: looking up must not add keys
      const YAML::Node node = document[field.substr(0, dot)][field.substr(dot + 1)];
      if (node.IsDefined()) line = node.Mark().line + 1;
    }
    load.error = name + ":" + std::to_string(line) + ": " + field + ": " + check.message;
    return load;
  }
  load.ok = true;
  return load;
}

CanBusConfigLoad LoadCanBusConfig(const std::string& path) {
  std::string text;
  if (!ReadTextFile(path, &text)) {
    CanBusConfigLoad load;
    load.error = path + ": cannot read the CAN bus config (no such file, or not readable)";
    return load;
  }
  return ParseCanBusConfig(text, path);
}

}  // namespace vsa
