// SPDX-License-Identifier: Apache-2.0
#include "vsa/sim/plant_config_file.h"

#include "vsa/config_yaml/yaml_config.h"

namespace vsa::sim {
namespace {

// Line (1-based) of the dotted `field` in the document, or of its deepest existing parent.
int LineOf(const YAML::Node& root, const std::string& field) {
  YAML::Node node = root;
  int line = node.Mark().line + 1;
  std::size_t from = 0;
  while (from <= field.size()) {
    const std::size_t dot = field.find('.', from);
    const std::string key = field.substr(from, dot == std::string::npos ? std::string::npos : dot - from);
    if (!node.IsMap() || !node[key].IsDefined()) break;
    node = node[key];
    line = node.Mark().line + 1;
    if (dot == std::string::npos) break;
    from = dot + 1;
  }
  return line;
}

}  // namespace

PlantSimConfigLoad ParsePlantSimConfig(const std::string& yaml_text, const std::string& name,
                                       const ActuatorConfig& actuator) {
  PlantSimConfigLoad result;
  YAML::Node root;
  if (!ParseYamlConfig(yaml_text, name, &result.config, &result.error, &root)) return result;
  const ConfigError consistency = CheckPlantSimConfig(result.config, actuator);
  if (!consistency.ok()) {
    const std::string field(consistency.field);
    result.error = name + ":" + std::to_string(LineOf(root, field)) + ": " + field + ": " + consistency.message;
    return result;
  }
  result.ok = true;
  return result;
}

PlantSimConfigLoad LoadPlantSimConfig(const std::string& path, const ActuatorConfig& actuator) {
  std::string text;
  if (!ReadTextFile(path, &text)) {
    PlantSimConfigLoad result;
    result.error = path + ": cannot open the sim config file";
    return result;
  }
  return ParsePlantSimConfig(text, path, actuator);
}

}  // namespace vsa::sim
