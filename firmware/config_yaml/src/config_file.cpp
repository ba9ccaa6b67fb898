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

namespace {

// The optional top-level `name:` (plain text, the rule of CheckActuatorName).
bool ReadName(const YAML::Node& root, const std::string& file, ActuatorName* out, std::string* error) {
  const YAML::Node node = root["name"];
  if (!node.IsDefined()) return true;  // no name: today's unprefixed channels
  int line = node.Mark().line + 1;
  for (const auto& kv : root) {  // the key's line (an empty value has none of its own)
    if (kv.first.IsScalar() && kv.first.Scalar() == "name") line = kv.first.Mark().line + 1;
  }
  const std::string where = file + ":" + std::to_string(line) + ": name: ";
  if (!node.IsScalar()) {
    *error = where + "must be text (" + kActuatorNameRule + "), got " +
             (node.IsMap() ? "a mapping" : node.IsSequence() ? "a list" : "nothing");
    return false;
  }
  const std::string& text = node.Scalar();
  if (!SetActuatorName(text.data(), static_cast<int>(text.size()), out)) {
    *error = where + "must be " + kActuatorNameRule + ", got '" + text + "'";
    return false;
  }
  return true;
}

}  // namespace

ConfigLoad ParseActuatorConfig(const std::string& yaml_text, const std::string& name) {
  ConfigLoad result;
  YAML::Node root;
  if (!ParseYamlConfig(yaml_text, name, &result.config, &result.error, &root, {"name"})) return result;
  if (!ReadName(root, name, &result.config.name, &result.error)) return result;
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

std::string ActuatorConfigToYaml(const ActuatorConfig& config) {
  std::string yaml = ConfigToYaml(config);
  if (!config.name.empty()) yaml = std::string("name: ") + config.name.c_str() + "\n" + yaml;
  return yaml;
}

}  // namespace vsa
