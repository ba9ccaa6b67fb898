// SPDX-License-Identifier: Apache-2.0
#include "vsa/app/hal_registry.h"

#include "vsa/hal/sim_hal.h"
#if VSA_APP_HAVE_SOCKETCAN
#include "vsa/hal/socketcan/socketcan_hal.h"
#endif

namespace vsa::app {
namespace {

std::unique_ptr<Hal> MakeSim(const HalArgs& args, std::string* error) {
  SimHalOptions options;
  options.lockstep = args.lockstep;
  options.feedback_timeout_s = args.config->control.feedback_timeout_s;
  options.lockstep_timeout_s = args.lockstep_timeout_s;
  options.start_timeout_s = args.start_timeout_s;
  options.actuator = args.config->name.c_str();
  return MakeSimHal(args.lcm_url, options, error);
}

#if VSA_APP_HAVE_SOCKETCAN
std::unique_ptr<Hal> MakeCan(const HalArgs& args, std::string* error) {
  if (args.iface.empty()) {
    *error = "--hal can needs --iface NAME (a SocketCAN interface, e.g. vcan0)";
    return nullptr;
  }
  if (args.can_config.empty()) {
    *error = "--hal can needs --can-config FILE (the CAN bus config)";
    return nullptr;
  }
  return MakeSocketCanHal(args.iface, args.can_config, *args.config, error);
}
#endif

constexpr HalBackend kBackends[] = {
    {"sim", "the simulated plant over LCM (vsa_sim_plant)", &MakeSim},
#if VSA_APP_HAVE_SOCKETCAN
    {"can", "ODrive drives on SocketCAN (--iface NAME --can-config FILE)", &MakeCan},
#endif
};

}  // namespace

std::span<const HalBackend> HalBackends() { return kBackends; }

std::unique_ptr<Hal> MakeHal(std::string_view name, const HalArgs& args, std::string* error) {
  for (const HalBackend& backend : kBackends) {
    if (name == backend.name) return backend.make(args, error);
  }
  std::string allowed;
  for (const HalBackend& backend : kBackends) allowed += (allowed.empty() ? "" : ", ") + std::string(backend.name);
  *error = "--hal: unknown backend '" + std::string(name) + "' (allowed: " + allowed + ")";
  return nullptr;
}

}  // namespace vsa::app
