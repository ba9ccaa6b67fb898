// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: the CAN bus config loader (ParseCanBusConfig) on arbitrary text.
// Invariants: it returns; a refusal names the file; what it accepts passes CheckConsistency and
// builds a bus master (which requires it) that can run a bring-up step.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_input.h"
#include "vsa/can/odrive_master.h"
#include "vsa/hal/socketcan/can_bus_config_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const vsa::CanBusConfigLoad load = vsa::ParseCanBusConfig(text, "fuzz.yaml");
  if (!load.ok) {
    VSA_FUZZ_CHECK(load.error.rfind("fuzz.yaml", 0) == 0);
    return 0;
  }
  VSA_FUZZ_CHECK(vsa::CheckConsistency(load.config).ok());
  vsa::OdriveMaster master(load.config);
  vsa::OdriveMaster::Frames out;
  master.BeginBringup(0);
  VSA_FUZZ_CHECK(master.StepBringup(1000, &out) == vsa::OdriveMaster::BringupStatus::kRunning);
  return 0;
}
