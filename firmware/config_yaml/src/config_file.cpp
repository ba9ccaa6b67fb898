// SPDX-License-Identifier: Apache-2.0
#include "vsa/config_yaml/config_file.h"

#include <fstream>
#include <sstream>

#include "vsa/config_yaml/yaml_config.h"

namespace vsa {

bool ReadTextFile(const std::string& path, std::string* text) {
  std::ifstream in(path);
  if (!in) return false;
  std::stringstream s;
  s << in.rdbuf();
  *text = s.str();
  return true;
}

ConfigLoad ParseActuatorConfig(const std::string& yaml_text, const std::string& name) {
  ConfigLoad result;
  YAML::Node root;
  if (!ParseYamlConfig(yaml_text, name, &result.config, &result.error, &root)) return result;
  const ConfigError consistency = CheckConsistency(result.config);
  if (!consistency.ok()) {
    // Point at the line of the field the rule names.
    const std::string field(consistency.field);
    const std::string section = field.substr(0, field.find('.'));
    const std::string key = field.substr(field.find('.') + 1);
    const int line = root[section][key].Mark().line + 1;
    result.error = name + ":" + std::to_string(line) + ": " + field + ": " + consistency.message;
    return result;
  }
  result.ok = true;
  return result;
}

ConfigLoad LoadActuatorConfig(const std::string& path) {
  std::string text;
  if (!ReadTextFile(path, &text)) {
    ConfigLoad result;
    result.error = path + ": cannot open the config file";
    return result;
  }
  return ParseActuatorConfig(text, path);
}

std::string ActuatorConfigToYaml(const ActuatorConfig& config) { return ConfigToYaml(config); }

}  // namespace vsa
