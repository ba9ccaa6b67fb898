// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: the actuator config loader (vsa::config_yaml's ParseActuatorConfig) on
// arbitrary text. Invariants: it returns (no crash, no exception escapes, no sanitizer report);
// a refusal says why, naming the file; what it accepts it writes back (ActuatorConfigToYaml)
// as text it accepts again and writes identically.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_input.h"
#include "vsa/config_yaml/config_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const vsa::ConfigLoad load = vsa::ParseActuatorConfig(text, "fuzz.yaml");
  if (!load.ok) {
    VSA_FUZZ_CHECK(load.error.rfind("fuzz.yaml", 0) == 0);
    return 0;
  }
  const std::string yaml = vsa::ActuatorConfigToYaml(load.config);
  const vsa::ConfigLoad again = vsa::ParseActuatorConfig(yaml, "again.yaml");
  VSA_FUZZ_CHECK(again.ok);
  VSA_FUZZ_CHECK(vsa::ActuatorConfigToYaml(again.config) == yaml);
  return 0;
}
