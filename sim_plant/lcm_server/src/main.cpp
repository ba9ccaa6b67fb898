// SPDX-License-Identifier: Apache-2.0
// vsa_sim_plant: the simulated actuator on LCM. Reads the actuator and sim configs (refusing bad
// ones before anything runs), builds the plant, and serves motor commands until SIGINT/SIGTERM.
#include <atomic>
#include <csignal>
#include <cstdio>
#include <memory>
#include <string>

#include <lcm/lcm-cpp.hpp>

#include "vsa/config_yaml/config_file.h"
#include "vsa/lcmtypes/default_url.h"
#include "vsa/plant_server/plant_server.h"
#include "vsa/plant_server/server_args.h"
#include "vsa/sim/plant.h"
#include "vsa/sim/plant_config_file.h"
#include "vsa/sim/plant_faults.h"
#include "vsa/sim/plant_spring_factory.h"

namespace {

std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the signal handler needs a lock-free flag");

extern "C" void OnSignal(int) { g_stop.store(true); }

int Fail(const std::string& message) {
  std::fprintf(stderr, "vsa_sim_plant: error: %s\n", message.c_str());
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace vsa;
  const plant_server::ServerArgsParse parsed = plant_server::ParseServerArgs(argc, argv);
  if (!parsed.ok) return Fail(parsed.error + "\n" + plant_server::ServerUsage());
  const plant_server::ServerArgs& args = parsed.args;
  if (args.help) {
    std::fputs(plant_server::ServerUsage().c_str(), stdout);
    return 0;
  }

  const ConfigLoad actuator = LoadActuatorConfig(args.config_path);
  if (!actuator.ok) return Fail(actuator.error);
  sim::PlantSimConfigLoad sim = sim::LoadPlantSimConfig(args.sim_config_path, actuator.config);
  if (!sim.ok) return Fail(sim.error);
  std::string error;
  if (!plant_server::ApplyEnvironmentOverrides(args, &sim.config.environment, &error)) return Fail(error);

  std::unique_ptr<sim::PlantSpring> spring = sim::MakePlantSpring(actuator.config, sim.config.spring, &error);
  if (!spring) return Fail(args.sim_config_path + ": spring: " + error);
  if (sim.config.spring.truth_seed > 0) {  // not the nominal spring the firmware's table assumes: say which
    const sim::SpringTruthPerturbation truth = sim::DrawSpringTruth(sim.config.spring, actuator.config.spring.n_leaves);
    std::fprintf(stderr, "vsa_sim_plant: %s\n", sim::DescribeSpringTruth(sim.config.spring, truth).c_str());
  }
  sim::Plant plant(actuator.config, sim.config, *spring);
  const ConfigError environment = plant.SetEnvironment(sim.config.environment);
  if (!environment.ok()) {
    return Fail(std::string(environment.field) + ": " + environment.message +
                " (after --wall-angle / --external-torque)");
  }

  plant_server::PlantServerOptions options;
  options.clock = args.clock;
  options.rate_hz = args.rate_hz > 0.0 ? args.rate_hz : actuator.config.control.rate_hz;
  options.state_rate_hz = args.state_rate_hz;
  options.duration_s = args.duration_s;
  options.actuator = actuator.config.name.c_str();
  options.watchdog_timeout_s = sim.config.drives.watchdog_timeout_s;
  if (options.state_rate_hz > options.rate_hz) {
    return Fail("--state-rate-hz: must be at most the control rate " + std::to_string(options.rate_hz) + " Hz");
  }

  sim::FaultSchedule faults;
  if (!args.faults_path.empty()) {
    if (args.clock != plant_server::Clock::kLockstep) return Fail("--faults: only with --clock lockstep");
    if (!sim::LoadFaultSchedule(args.faults_path, &faults, &error)) return Fail(error);
    options.faults = &faults;
  }

  const std::string url = args.lcm_url.empty() ? kDefaultLcmUrl : args.lcm_url;
  lcm::LCM lcm(url);
  if (!lcm.good()) return Fail("cannot open LCM on '" + url + "' (check --lcm-url)");
  plant_server::PlantServer server(lcm, plant, options);
  if (!server.Start(&error)) return Fail(error);

  struct sigaction action {};
  action.sa_handler = OnSignal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);

  std::fprintf(stderr, "vsa_sim_plant: %s clock, %.0f Hz, spring %s, environment kind %d, LCM %s\n",
               args.clock == plant_server::Clock::kLockstep ? "lockstep" : "realtime", options.rate_hz,
               spring->Name(), plant.environment().kind, url.c_str());
  server.Run(g_stop);

  const plant_server::PlantServerStats& s = server.stats();
  std::fprintf(stderr,
               "vsa_sim_plant: stopped after %llu steps (%.3f s plant time), %llu commands, %llu feedback, "
               "%llu states, %llu overruns, worst lateness %.3f ms\n",
               static_cast<unsigned long long>(s.steps), plant.state().time_s,
               static_cast<unsigned long long>(s.commands), static_cast<unsigned long long>(s.feedback_sent),
               static_cast<unsigned long long>(s.states_sent), static_cast<unsigned long long>(s.overruns),
               s.lateness_max_s * 1e3);
  return 0;
}
