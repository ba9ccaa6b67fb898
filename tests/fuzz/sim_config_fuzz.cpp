// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: the plant simulator's config loader (ParsePlantSimConfig, checked against
// the default actuator) on arbitrary text. Invariants: it returns; a refusal names the file.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_input.h"
#include "vsa/sim/plant_config_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const vsa::ActuatorConfig actuator;
  const std::string text(reinterpret_cast<const char*>(data), size);
  const vsa::sim::PlantSimConfigLoad load = vsa::sim::ParsePlantSimConfig(text, "fuzz.yaml", actuator);
  if (!load.ok) VSA_FUZZ_CHECK(load.error.rfind("fuzz.yaml", 0) == 0);
  return 0;
}
