// SPDX-License-Identifier: Apache-2.0
#pragma once

#include <string>

#include "vsa/config/actuator_config.h"
#include "vsa/plant_server/plant_server.h"
#include "vsa/sim/plant_sim_config.h"

namespace vsa::plant_server {

/// vsa_sim_plant's command line.
struct ServerArgs {
  std::string config_path;      ///< --config: the actuator config (required)
  std::string sim_config_path;  ///< --sim-config: the plant simulator's config (required)
  std::string lcm_url;          ///< --lcm-url (default: LCM's own, udpm ttl=0)
  Clock clock = Clock::kRealtime;  ///< --clock lockstep|realtime
  double rate_hz = 0.0;         ///< --rate-hz; 0: control.rate_hz of the actuator config
  double state_rate_hz = 100.0; ///< --state-rate-hz; 0: never publish the true state
  double duration_s = 0.0;      ///< --duration: plant seconds, then exit 0; 0: until SIGINT/SIGTERM
  bool set_wall_angle = false;  ///< --wall-angle RAD: a wall there (environment kind 2)
  double wall_angle_rad = 0.0;
  bool set_external_torque = false;  ///< --external-torque NM: a constant torque on the link
  double external_torque_Nm = 0.0;
  std::string faults_path;      ///< --faults: a fault schedule (sim::ParseFaultSchedule), lockstep only
  bool help = false;            ///< --help
};

struct ServerArgsParse {
  bool ok = false;
  ServerArgs args;
  std::string error;  ///< what was wrong and what is allowed
};

ServerArgsParse ParseServerArgs(int argc, const char* const* argv);
/// The --help text.
std::string ServerUsage();

/// The sim config's environment with the command line's overrides applied; the plant checks it.
/// False with `error` when the overrides contradict each other.
bool ApplyEnvironmentOverrides(const ServerArgs& args, sim::EnvironmentConfig* environment, std::string* error);

}  // namespace vsa::plant_server
